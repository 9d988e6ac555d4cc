//! PNG charts for every scene and analysis, one module per kind: multi-panel line charts
//! ([`line`](mod@line): figs 5, 9, 12, 14 and x-y paths), a heat map with its zero contour
//! ([`heat`]: fig 8, chatter maps), a stability map with analytic bounds overlaid ([`map`]),
//! and labelled scatter panels ([`scatter`]: accuracy against speed). This module holds what
//! they share: the font, the palette, grid axes and overlays, tick labels.
//!
//! Drawn with plotters' bitmap backend; the only font is egui's Ubuntu Light, embedded and
//! registered at first use, so no system font library is needed. Log axes are drawn in
//! `log10` coordinates with tick labels written back in linear units.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

pub mod heat;
pub mod line;
pub mod map;
pub mod scatter;
pub mod zwidth;

pub use heat::{heat_map, HeatMap};
pub use line::{
    line_layout, line_layout_labelled, line_panels, line_panels_labelled, LineLayout, Panel,
    PanelLayout, PixelRect, Series, Stroke,
};
pub use map::{stability_map, StabilityMap};
pub use scatter::{scatter_panels, LabeledPoint, PointSeries, ScatterPanel};
pub use zwidth::{
    envelope_chart, zwidth_chart, EnvelopeChart, EnvelopeSeries, ZwidthChart, ZwidthPanel,
};

/// Why a chart could not be drawn or written. The caller knows the file and names it.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ChartError {
    /// A panel chart was given no panel.
    NoPanels,
    /// A grid chart was given an axis with no value.
    EmptyGrid,
    /// A grid's cells do not match its axes.
    GridShape {
        /// Cells along x and y.
        cells: (usize, usize),
        /// Values of the x and y axes.
        axes: (usize, usize),
    },
    /// The drawing backend failed (the file cannot be written, or the PNG encoder failed).
    Backend {
        /// The backend's own message.
        message: String,
    },
}

impl std::fmt::Display for ChartError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ChartError::NoPanels => f.write_str("no panels"),
            ChartError::EmptyGrid => f.write_str("grid has zero cells"),
            ChartError::GridShape { cells, axes } => write!(
                f,
                "grid is {}x{} but the axes have {}x{} values",
                cells.0, cells.1, axes.0, axes.1
            ),
            ChartError::Backend { message } => write!(f, "drawing failed: {message}"),
        }
    }
}

impl std::error::Error for ChartError {}

/// A linear `f64` axis (plot coordinates) with the tick positions it is given.
struct Ticked {
    inner: plotters::coord::types::RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

/// A grid chart's coordinates: plot coordinates with the ticks of [`Axis::ticks`].
type CellCoord = Cartesian2d<Ticked, Ticked>;

/// The axes of a map of cells (heat map, stability map): cell edges as the ranges, the axes'
/// own tick labels, no mesh.
fn cell_chart<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    caption_size: u32,
    x: &Axis,
    y: &Axis,
) -> Result<ChartContext<'a, DB, CellCoord>, ChartError> {
    let xe = x.edges();
    let ye = y.edges();
    let (xr, yr) = (xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1]);
    let (xt, yt) = (x.ticks(&xr), y.ticks(&yr));
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, caption_size))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            Ticked {
                inner: xr.into(),
                ticks: xt,
            },
            Ticked {
                inner: yr.into(),
                ticks: yt,
            },
        )
        .map_err(err)?;
    let fx = |v: &f64| x.format(*v);
    let fy = |v: &f64| y.format(*v);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&x.label)
        .y_desc(&y.label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// A grid chart (heat map, stability map) drawn in memory: its pixels and where its parts went.
#[derive(Clone, Debug)]
pub struct GridLayout {
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// RGB bytes, row by row from the top.
    pub pixels: Vec<u8>,
    /// Chart title as drawn.
    pub title: String,
    /// X-axis description as drawn.
    pub x_label: String,
    /// Y-axis description as drawn.
    pub y_label: String,
    /// The plotting area (inside the axes).
    pub plot: PixelRect,
    /// The colour bar's plotting area and its axis description, when there is one.
    pub bar: Option<(PixelRect, String)>,
    /// Entries the legend holds.
    pub legend_entries: usize,
    /// A legend box was drawn.
    pub legend_drawn: bool,
}

impl GridLayout {
    /// A chart of `size` titled `title` on axes `x`, `y` with its plotting area at `plot`; no
    /// pixels yet, no colour bar, no legend.
    fn drawn(size: (u32, u32), title: String, x: &Axis, y: &Axis, plot: PixelRect) -> Self {
        Self {
            size,
            pixels: Vec::new(),
            title,
            x_label: x.label.clone(),
            y_label: y.label.clone(),
            plot,
            bar: None,
            legend_entries: 0,
            legend_drawn: false,
        }
    }

    /// The colour of pixel `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> (u8, u8, u8) {
        let i = 3 * (y as usize * self.size.0 as usize + x as usize);
        (self.pixels[i], self.pixels[i + 1], self.pixels[i + 2])
    }
}

/// The root area grid charts draw on.
type GridRoot<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

mod sealed {
    /// What a grid chart tells the drawing code: kept private, so that only this module's
    /// charts are [`super::CellChart`]s.
    pub trait Drawn {
        /// Image size, pixels.
        const SIZE: (u32, u32);
        /// The axes and the cells along each.
        fn shape(&self) -> (&super::Axis, &super::Axis, usize, usize);
        /// Draws the chart on `root` and says where its parts went.
        fn draw(&self, root: &super::GridRoot<'_>) -> Result<super::GridLayout, super::ChartError>;
    }
}
use sealed::Drawn;

/// A chart of cells on two axes: [`HeatMap`] or [`StabilityMap`].
pub trait CellChart: Drawn {}
impl<T: Drawn> CellChart for T {}

fn check_shape(c: &impl Drawn) -> Result<(), ChartError> {
    init_fonts();
    let (x, y, nx, ny) = c.shape();
    check_grid(x, y, nx, ny)
}

/// Checks a grid chart against its axes, then draws it into a PNG at `path`, under a temporary
/// name renamed once complete.
fn grid_to_file<D: Drawn>(path: &std::path::Path, c: &D) -> Result<(), ChartError> {
    check_shape(c)?;
    let tmp = device_sim::atomic::partial_path(path).map_err(err)?;
    let root = BitMapBackend::new(&tmp, D::SIZE).into_drawing_area();
    c.draw(&root)?;
    root.present().map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// Draws the grid chart [`heat_map`] or [`stability_map`] would write, in memory, and returns
/// it with its layout.
pub fn grid_layout<C: CellChart>(c: &C) -> Result<GridLayout, ChartError> {
    check_shape(c)?;
    let size = C::SIZE;
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
    let mut layout = c.draw(&root)?;
    root.present().map_err(err)?;
    drop(root);
    layout.pixels = pixels;
    Ok(layout)
}

/// The plotting area of a chart in image pixels.
fn plot_rect<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    chart: &ChartContext<'_, DB, CT>,
) -> PixelRect {
    let (px, py) = chart.plotting_area().get_pixel_range();
    PixelRect {
        x0: px.start,
        y0: py.start,
        x1: px.end - 1,
        y1: py.end - 1,
    }
}

/// The legend of a line or scatter panel: upper right, on a translucent box.
fn panel_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<(), ChartError> {
    chart
        .configure_series_labels()
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)
}

fn err<E: std::fmt::Display>(e: E) -> ChartError {
    ChartError::Backend {
        message: e.to_string(),
    }
}

const FONT: &str = "sans-serif";
static FONT_ONCE: Once = Once::new();

/// Registers the embedded font under `sans-serif` (idempotent).
pub fn init_fonts() {
    FONT_ONCE.call_once(|| {
        // The font is a constant compiled into the binary; failing to parse it is impossible
        // in practice and would only make text invisible, never abort a run.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// The palette used for series, in order.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Splits points into maximal runs of finite values.
fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// Axis ranges with a margin, safe for constant or empty data.
fn bounds(points: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    (pad(x0, x1, 0.0), pad(y0, y1, 0.06))
}

fn pad(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - d, hi + d);
    }
    (lo - span * frac, hi + span * frac)
}

/// Compact tick label: plain for moderate magnitudes, engineering exponent otherwise.
pub fn short(v: f64) -> String {
    let a = v.abs();
    // Tick values that are zero up to round-off print as 0.
    let s = if a < 1e-12 {
        return "0".into();
    } else if !(1e-2..1e4).contains(&a) {
        return format!("{v:.1e}");
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    };
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// One axis of a grid chart: label, and whether the grid values are log-spaced.
#[derive(Clone, Debug)]
pub struct Axis {
    /// Axis description with units.
    pub label: String,
    /// Grid coordinates (cell centres), increasing.
    pub values: Vec<f64>,
    /// Draw on a log10 scale.
    pub log: bool,
}

impl Axis {
    fn to_plot(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }

    /// Cell edges in plot coordinates: midpoints between centres, extended by half a cell.
    fn edges(&self) -> Vec<f64> {
        let c: Vec<f64> = self.values.iter().map(|&v| self.to_plot(v)).collect();
        let n = c.len();
        let mut e = Vec::with_capacity(n + 1);
        if n == 1 {
            return vec![c[0] - 0.5, c[0] + 0.5];
        }
        e.push(c[0] - (c[1] - c[0]) / 2.0);
        for i in 0..n - 1 {
            e.push((c[i] + c[i + 1]) / 2.0);
        }
        e.push(c[n - 1] + (c[n - 1] - c[n - 2]) / 2.0);
        e
    }

    /// Tick positions (plot coordinates) in `range`: 1, 2 and 5 times the powers of ten on a log
    /// axis (every integer multiple when the range holds fewer than three of those), plotters'
    /// own choice on a linear one.
    fn ticks(&self, range: &std::ops::Range<f64>) -> Vec<f64> {
        if !self.log {
            let linear: plotters::coord::types::RangedCoordf64 = range.clone().into();
            return linear.key_points(10usize);
        }
        let within = |m: &[f64]| -> Vec<f64> {
            let (lo, hi) = (range.start.floor() as i32, range.end.ceil() as i32);
            (lo..=hi)
                .flat_map(|k| m.iter().map(move |m| (m * 10f64.powi(k)).log10()))
                .filter(|p| range.contains(p))
                .collect()
        };
        let ticks = within(&[1.0, 2.0, 5.0]);
        if ticks.len() >= 3 {
            ticks
        } else {
            within(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
        }
    }

    fn format(&self, v: f64) -> String {
        if self.log {
            short(10f64.powf(v))
        } else {
            short(v)
        }
    }
}

/// A straight line drawn over a grid chart, in data units.
#[derive(Clone, Debug)]
pub enum Overlay {
    /// Vertical line at this x, with a legend label.
    Vertical(f64, String),
    /// Horizontal line at this y, with a legend label.
    Horizontal(f64, String),
    /// A polyline in data units, with a legend label.
    Path(Vec<(f64, f64)>, String),
}

fn check_grid(x: &Axis, y: &Axis, nx: usize, ny: usize) -> Result<(), ChartError> {
    if x.values.is_empty() || y.values.is_empty() {
        return Err(ChartError::EmptyGrid);
    }
    if nx != x.values.len() || ny != y.values.len() {
        return Err(ChartError::GridShape {
            cells: (nx, ny),
            axes: (x.values.len(), y.values.len()),
        });
    }
    Ok(())
}

type GridChart<'a> = ChartContext<'a, BitMapBackend<'a>, CellCoord>;

/// Overlays with a legend label.
fn labelled_overlays(overlays: &[Overlay]) -> usize {
    overlays
        .iter()
        .filter(|o| {
            let (Overlay::Vertical(_, l) | Overlay::Horizontal(_, l) | Overlay::Path(_, l)) = o;
            !l.is_empty()
        })
        .count()
}

/// The legend box of a grid chart at `position`.
fn grid_legend(chart: &mut GridChart<'_>, position: SeriesLabelPosition) -> Result<(), ChartError> {
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(err)
}

fn draw_overlays(
    chart: &mut GridChart<'_>,
    x: &Axis,
    y: &Axis,
    overlays: &[Overlay],
) -> Result<(), ChartError> {
    let (xr, yr) = (chart.x_range(), chart.y_range());
    // Pixel rows (horizontal lines) and columns (vertical ones) of the value tags drawn so far.
    let (mut rows, mut cols): (Vec<i32>, Vec<i32>) = (Vec::new(), Vec::new());
    let mut tags = Vec::new();
    for (k, o) in overlays.iter().enumerate() {
        let color = [BLACK, RGBColor(90, 90, 90), PALETTE[4], PALETTE[5]][k % 4];
        let style = color.stroke_width(2);
        let (pts, label) = match o {
            Overlay::Vertical(v, l) => {
                let p = x.to_plot(*v);
                if p.is_finite() {
                    let at = chart.backend_coord(&(p, yr.end)).0;
                    // A tag right of the line, or left of it when another tag is that close.
                    let right = !cols.iter().any(|c| (0..60).contains(&(c - at)));
                    cols.push(at);
                    tags.push(((p, yr.end), short(*v), right, false, color));
                }
                (vec![(p, yr.start), (p, yr.end)], l)
            }
            Overlay::Horizontal(v, l) => {
                let p = y.to_plot(*v);
                if p.is_finite() {
                    let at = chart.backend_coord(&(xr.end, p)).1;
                    // A tag above the line, or below it when another tag is that close.
                    let above = !rows.iter().any(|r| (0..20).contains(&(at - r)));
                    rows.push(at);
                    tags.push(((xr.end, p), short(*v), above, true, color));
                }
                (vec![(xr.start, p), (xr.end, p)], l)
            }
            Overlay::Path(p, l) => (
                p.iter()
                    .map(|&(a, b)| (x.to_plot(a), y.to_plot(b)))
                    .collect(),
                l,
            ),
        };
        let pts: Vec<(f64, f64)> = pts
            .into_iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        if pts.len() < 2 {
            continue;
        }
        // A dash pattern of its own, so that lines a pixel or two apart stay told apart.
        let (dash, gap) = [(8, 5), (16, 6), (4, 4), (12, 3)][k % 4];
        let dashed = plotters::element::DashedPathElement::new(pts, dash, gap, style);
        let drawn = chart.draw_series(std::iter::once(dashed)).map_err(err)?;
        if !label.is_empty() {
            drawn
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
    }
    // Tags over every line.
    for (at, text, first, horizontal, color) in tags {
        value_tag(chart, at, text, first, horizontal, color)?;
    }
    Ok(())
}

/// The value of a straight overlay written on the plot at `at` (its end, in plot
/// coordinates), on a white box: for a horizontal line at the right end above (`first`) or
/// below it, for a vertical one at the top right (`first`) or left of it.
fn value_tag(
    chart: &mut GridChart<'_>,
    at: (f64, f64),
    text: String,
    first: bool,
    horizontal: bool,
    color: RGBColor,
) -> Result<(), ChartError> {
    let (w, h) = (7 * text.chars().count() as i32 + 8, 17);
    let (dx, dy) = match (horizontal, first) {
        (true, true) => (-w - 4, -h - 2),
        (true, false) => (-w - 4, 3),
        (false, true) => (4, 4),
        (false, false) => (-w - 4, 4),
    };
    let tag = EmptyElement::at(at)
        + Rectangle::new([(dx, dy), (dx + w, dy + h)], WHITE.mix(0.85).filled())
        + Text::new(text, (dx + 4, dy + 1), (FONT, 14).into_font().color(&color));
    chart.draw_series(std::iter::once(tag)).map_err(err)?;
    Ok(())
}
