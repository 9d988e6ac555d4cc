//! PNG charts for every scene and analysis: multi-panel line charts (figs 5, 9, 12, 14), a heat
//! map with its zero contour (fig 8), a stability map with analytic bounds overlaid, and labelled
//! scatter panels (accuracy against speed).
//!
//! Drawn with plotters' bitmap backend; the only font is egui's Ubuntu Light, embedded and
//! registered at first use, so no system font library is needed. Log axes are drawn in
//! `log10` coordinates with tick labels written back in linear units.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// A chart could not be drawn or written (bad path, empty data, encoder failure).
#[derive(Debug, Clone, PartialEq)]
pub struct ChartError(pub String);

impl std::fmt::Display for ChartError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "chart: {}", self.0)
    }
}

impl std::error::Error for ChartError {}

/// The axes of a map of cells (heat map, stability map): cell edges as the ranges, the axes'
/// own tick labels, no mesh.
fn cell_chart<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    caption_size: u32,
    x: &Axis,
    y: &Axis,
) -> Result<
    ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    ChartError,
> {
    let xe = x.edges();
    let ye = y.edges();
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, caption_size))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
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
    ChartError(e.to_string())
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

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub name: String,
    /// Points `(x, y)`; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series from a name and two equally long slices.
    pub fn new(name: impl Into<String>, xs: &[f64], ys: &[f64]) -> Self {
        Self {
            name: name.into(),
            points: xs.iter().copied().zip(ys.iter().copied()).collect(),
        }
    }
}

/// One panel of a line chart: its title, y-axis label and lines.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Panel caption.
    pub title: String,
    /// Y-axis description with units.
    pub y_label: String,
    /// The lines drawn in this panel.
    pub series: Vec<Series>,
}

/// Draws `panels` on a grid with `columns` columns, sharing the x-axis label, into a PNG.
pub fn line_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    columns: usize,
) -> Result<(), ChartError> {
    init_fonts();
    if panels.is_empty() {
        return Err(ChartError("no panels".into()));
    }
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let size = (520 * columns as u32, 300 * rows as u32 + 40);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FONT, 22)).map_err(err)?;
    let areas = root.split_evenly((rows, columns));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let (xr, yr) = bounds(panel.series.iter().flat_map(|s| s.points.iter().copied()));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FONT, 17))
            .margin(8)
            .x_label_area_size(38)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(&panel.y_label)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .light_line_style(RGBColor(235, 235, 235))
            .y_label_formatter(&|v| short(*v))
            .x_label_formatter(&|v| short(*v))
            .draw()
            .map_err(err)?;
        let mut legend = false;
        for (i, s) in panel.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            for (r, run) in finite_runs(&s.points).into_iter().enumerate() {
                let drawn = chart
                    .draw_series(LineSeries::new(run, color.stroke_width(2)))
                    .map_err(err)?;
                // A series broken by non-finite values gets one legend entry, on its first run.
                if !s.name.is_empty() && r == 0 {
                    drawn.label(s.name.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
                    legend = true;
                }
            }
        }
        if legend {
            panel_legend(&mut chart)?;
        }
    }
    root.present().map_err(err)
}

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

/// A scalar field on a grid, drawn as a heat map with its contour at `contour` (e.g. Q = 0).
#[derive(Clone, Debug)]
pub struct HeatMap {
    /// Chart title.
    pub title: String,
    /// Horizontal axis (the field's first index).
    pub x: Axis,
    /// Vertical axis (the field's second index).
    pub y: Axis,
    /// `z[i][j]` at `(x.values[i], y.values[j])`.
    pub z: Vec<Vec<f64>>,
    /// Colour scale is clipped to `[-clip, clip]` and diverges at 0 (blue below, red above).
    pub clip: f64,
    /// Label of the colour bar.
    pub z_label: String,
    /// Level of the contour line drawn in black.
    pub contour: f64,
    /// Lines drawn over the map.
    pub overlays: Vec<Overlay>,
}

/// Diverging colour: blue for negative, white at 0, red for positive, saturating at |z| = clip.
fn diverging(z: f64, clip: f64) -> RGBColor {
    if !z.is_finite() {
        return RGBColor(120, 120, 120);
    }
    let s = (z / clip).clamp(-1.0, 1.0);
    let mix = |a: u8, b: u8, t: f64| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    if s < 0.0 {
        let t = -s;
        RGBColor(mix(255, 33, t), mix(255, 102, t), mix(255, 172, t))
    } else {
        RGBColor(mix(255, 178, s), mix(255, 24, s), mix(255, 43, s))
    }
}

/// Draws a [`HeatMap`] into a PNG, with a colour bar and the zero (or `contour`) line.
pub fn heat_map(path: &Path, map: &HeatMap) -> Result<(), ChartError> {
    init_fonts();
    check_grid(
        &map.x,
        &map.y,
        map.z.len(),
        map.z.first().map_or(0, |r| r.len()),
    )?;
    let root = BitMapBackend::new(path, (1000, 680)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (main, bar) = root.split_horizontally(880);
    let (xe, ye) = (map.x.edges(), map.y.edges());
    let mut chart = cell_chart(&main, &map.title, 20, &map.x, &map.y)?;
    let clip = map.clip;
    chart
        .draw_series((0..map.x.values.len()).flat_map(|i| {
            let (xe, ye) = (&xe, &ye);
            (0..map.y.values.len()).map(move |j| {
                Rectangle::new(
                    [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                    diverging(map.z[i][j], clip).filled(),
                )
            })
        }))
        .map_err(err)?;
    let segs = contour_segments(&map.x, &map.y, &map.z, map.contour);
    if !segs.is_empty() {
        chart
            .draw_series(
                segs.into_iter()
                    .map(|(a, b)| PathElement::new(vec![a, b], BLACK.stroke_width(3))),
            )
            .map_err(err)?
            .label(format!("{} = {}", map.z_label, short(map.contour)))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(3)));
    }
    draw_overlays(&mut chart, &map.x, &map.y, &map.overlays)?;
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(57)
        .margin_right(10)
        .y_label_area_size(55)
        .caption(&map.z_label, (FONT, 15))
        .build_cartesian_2d(0.0..1.0, -clip..clip)
        .map_err(err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style((FONT, 13))
        .y_label_formatter(&|v| short(*v))
        .draw()
        .map_err(err)?;
    let steps = 100;
    cb.draw_series((0..steps).map(|k| {
        let a = -clip + 2.0 * clip * k as f64 / steps as f64;
        let b = -clip + 2.0 * clip * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            diverging((a + b) / 2.0, clip).filled(),
        )
    }))
    .map_err(err)?;
    root.present().map_err(err)
}

fn check_grid(x: &Axis, y: &Axis, nx: usize, ny: usize) -> Result<(), ChartError> {
    if x.values.is_empty() || y.values.is_empty() {
        return Err(ChartError("grid has zero cells".into()));
    }
    if nx != x.values.len() || ny != y.values.len() {
        return Err(ChartError(format!(
            "grid is {nx}x{ny} but the axes have {}x{} values",
            x.values.len(),
            y.values.len()
        )));
    }
    Ok(())
}

/// Marching squares over cell centres: line segments (in plot coordinates) where `z = level`.
fn contour_segments(
    x: &Axis,
    y: &Axis,
    z: &[Vec<f64>],
    level: f64,
) -> Vec<((f64, f64), (f64, f64))> {
    let xs: Vec<f64> = x.values.iter().map(|&v| x.to_plot(v)).collect();
    let ys: Vec<f64> = y.values.iter().map(|&v| y.to_plot(v)).collect();
    let mut out = Vec::new();
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ys.len().saturating_sub(1) {
            // Corners counter-clockwise: (i,j), (i+1,j), (i+1,j+1), (i,j+1).
            let c = [
                (xs[i], ys[j], z[i][j]),
                (xs[i + 1], ys[j], z[i + 1][j]),
                (xs[i + 1], ys[j + 1], z[i + 1][j + 1]),
                (xs[i], ys[j + 1], z[i][j + 1]),
            ];
            if c.iter().any(|p| !p.2.is_finite()) {
                continue;
            }
            let mut pts = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (c[e], c[(e + 1) % 4]);
                let (da, db) = (a.2 - level, b.2 - level);
                if (da < 0.0) != (db < 0.0) {
                    let t = da / (da - db);
                    pts.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            if pts.len() >= 2 {
                out.push((pts[0], pts[1]));
            }
            if pts.len() == 4 {
                out.push((pts[2], pts[3]));
            }
        }
    }
    out
}

type GridChart<'a> = ChartContext<
    'a,
    BitMapBackend<'a>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn draw_overlays(
    chart: &mut GridChart<'_>,
    x: &Axis,
    y: &Axis,
    overlays: &[Overlay],
) -> Result<(), ChartError> {
    let (xr, yr) = (chart.x_range(), chart.y_range());
    for (k, o) in overlays.iter().enumerate() {
        let color = [BLACK, RGBColor(90, 90, 90), PALETTE[4], PALETTE[5]][k % 4];
        let style = color.stroke_width(2);
        let (pts, label) = match o {
            Overlay::Vertical(v, l) => {
                let p = x.to_plot(*v);
                (vec![(p, yr.start), (p, yr.end)], l)
            }
            Overlay::Horizontal(v, l) => {
                let p = y.to_plot(*v);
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
        let dashed = plotters::element::DashedPathElement::new(pts, 8, 5, style);
        let drawn = chart.draw_series(std::iter::once(dashed)).map_err(err)?;
        if !label.is_empty() {
            drawn
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
    }
    Ok(())
}

/// Category of one cell of a stability map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Both judges (simulation and spectral radius) say stable, or simulation only when no radius exists.
    Stable,
    /// Both judges say unstable, or simulation only when no radius exists.
    Unstable,
    /// Simulation stable, spectral radius >= 1.
    SimStableRadiusUnstable,
    /// Simulation unstable, spectral radius < 1.
    SimUnstableRadiusStable,
}

impl Verdict {
    fn color(self) -> RGBColor {
        match self {
            Verdict::Stable => RGBColor(171, 221, 164),
            Verdict::Unstable => RGBColor(244, 165, 130),
            Verdict::SimStableRadiusUnstable => RGBColor(254, 224, 80),
            Verdict::SimUnstableRadiusStable => RGBColor(128, 100, 162),
        }
    }

    /// Legend text.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Stable => "stable",
            Verdict::Unstable => "unstable",
            Verdict::SimStableRadiusUnstable => "sim stable, radius >= 1",
            Verdict::SimUnstableRadiusStable => "sim unstable, radius < 1",
        }
    }
}

/// A categorical map of stability verdicts with analytic bounds overlaid.
#[derive(Clone, Debug)]
pub struct StabilityMap {
    /// Chart title.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// `cells[i][j]` at `(x.values[i], y.values[j])`.
    pub cells: Vec<Vec<Verdict>>,
    /// Bounds drawn over the map (e.g. the passivity band of eq. (29)).
    pub overlays: Vec<Overlay>,
}

/// Draws a [`StabilityMap`] into a PNG.
pub fn stability_map(path: &Path, map: &StabilityMap) -> Result<(), ChartError> {
    init_fonts();
    check_grid(
        &map.x,
        &map.y,
        map.cells.len(),
        map.cells.first().map_or(0, |r| r.len()),
    )?;
    let root = BitMapBackend::new(path, (900, 680)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (xe, ye) = (map.x.edges(), map.y.edges());
    let mut chart = cell_chart(&root, &map.title, 19, &map.x, &map.y)?;
    let all = [
        Verdict::Stable,
        Verdict::Unstable,
        Verdict::SimStableRadiusUnstable,
        Verdict::SimUnstableRadiusStable,
    ];
    for verdict in all {
        let present = map.cells.iter().flatten().any(|&c| c == verdict);
        if !present {
            continue;
        }
        let (xe, ye) = (&xe, &ye);
        let cells = &map.cells;
        let color = verdict.color();
        chart
            .draw_series((0..map.x.values.len()).flat_map(move |i| {
                (0..cells[i].len())
                    .filter(move |&j| cells[i][j] == verdict)
                    .map(move |j| {
                        Rectangle::new([(xe[i], ye[j]), (xe[i + 1], ye[j + 1])], color.filled())
                    })
            }))
            .map_err(err)?
            .label(verdict.label())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], color.filled()));
    }
    draw_overlays(&mut chart, &map.x, &map.y, &map.overlays)?;
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// A labelled point of a scatter panel.
#[derive(Clone, Debug)]
pub struct LabeledPoint {
    /// Horizontal value (data units).
    pub x: f64,
    /// Vertical value (data units); non-finite points are left out.
    pub y: f64,
    /// Short text drawn beside the point (empty for none).
    pub label: String,
}

/// One method's points, joined by a line in the order given.
#[derive(Clone, Debug)]
pub struct PointSeries {
    /// Legend text.
    pub name: String,
    /// The points.
    pub points: Vec<LabeledPoint>,
}

/// A scatter panel with log or linear axes.
#[derive(Clone, Debug)]
pub struct ScatterPanel {
    /// Panel caption.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// Log10 horizontal axis.
    pub x_log: bool,
    /// Log10 vertical axis.
    pub y_log: bool,
    /// One series per method.
    pub series: Vec<PointSeries>,
}

/// Draws scatter panels side by side (one row) into a PNG, with a note line under the title.
pub fn scatter_panels(
    path: &Path,
    title: &str,
    note: &str,
    panels: &[ScatterPanel],
) -> Result<(), ChartError> {
    init_fonts();
    if panels.is_empty() {
        return Err(ChartError("no panels".into()));
    }
    let root = BitMapBackend::new(path, (560 * panels.len() as u32, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FONT, 22)).map_err(err)?;
    let (note_area, body) = root.split_vertically(24);
    note_area
        .draw_text(note, &(FONT, 14).into_text_style(&note_area), (10, 4))
        .map_err(err)?;
    let areas = body.split_evenly((1, panels.len()));
    for (p, area) in panels.iter().zip(areas.iter()) {
        let tx = |v: f64| if p.x_log { v.log10() } else { v };
        let ty = |v: f64| if p.y_log { v.log10() } else { v };
        let mapped: Vec<Vec<(f64, f64, &str)>> = p
            .series
            .iter()
            .map(|s| {
                s.points
                    .iter()
                    .map(|q| (tx(q.x), ty(q.y), q.label.as_str()))
                    .filter(|q| q.0.is_finite() && q.1.is_finite())
                    .collect()
            })
            .collect();
        let (xr, yr) = bounds(mapped.iter().flatten().map(|q| (q.0, q.1)));
        let xr = pad(xr.0, xr.1, 0.08);
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, (FONT, 16))
            .margin(10)
            .x_label_area_size(42)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(err)?;
        let (xl, yl) = (p.x_log, p.y_log);
        let fx = move |v: &f64| short(if xl { 10f64.powf(*v) } else { *v });
        let fy = move |v: &f64| short(if yl { 10f64.powf(*v) } else { *v });
        chart
            .configure_mesh()
            .x_desc(&p.x_label)
            .y_desc(&p.y_label)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .light_line_style(RGBColor(235, 235, 235))
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()
            .map_err(err)?;
        for (i, (s, pts)) in p.series.iter().zip(mapped.iter()).enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|q| (q.0, q.1)),
                    color.mix(0.5).stroke_width(1),
                ))
                .map_err(err)?;
            chart
                .draw_series(
                    pts.iter()
                        .map(|q| Circle::new((q.0, q.1), 5, color.filled())),
                )
                .map_err(err)?
                .label(s.name.clone())
                .legend(move |(x, y)| Circle::new((x + 7, y), 5, color.filled()));
            // Labels sit up and right of their point, in pixels, so the marker never hides them.
            chart
                .draw_series(pts.iter().filter(|q| !q.2.is_empty()).map(|q| {
                    EmptyElement::at((q.0, q.1))
                        + Text::new(
                            q.2.to_string(),
                            (7, -14),
                            (FONT, 12).into_font().color(&color),
                        )
                }))
                .map_err(err)?;
        }
        panel_legend(&mut chart)?;
    }
    root.present().map_err(err)
}
