//! Multi-panel line charts: the time histories of figs. 5, 9, 12 and 14, and x-y paths.
//!
//! Each line is clipped to its panel's ranges and thinned to the pixel columns it covers,
//! keeping in every column the first, lowest, highest and last point ([`decimate`]), so the
//! drawn envelope of a long trace is the trace's own. Legends go in the corner or edge of the
//! plotting area that the drawn lines cover least.

use super::{bounds, err, finite_runs, init_fonts, short, ChartError, FONT, PALETTE};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;

/// How a line is stroked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Stroke {
    /// Solid, 2 px.
    #[default]
    Solid,
    /// Solid, 4 px: for a line that another one may cover.
    Wide,
    /// Dashed, 2 px: for a line drawn over another one.
    Dashed,
}

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub name: String,
    /// Points `(x, y)`; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// How the line is stroked.
    pub stroke: Stroke,
}

impl Series {
    /// A series from a name and two equally long slices.
    pub fn new(name: impl Into<String>, xs: &[f64], ys: &[f64]) -> Self {
        Self {
            name: name.into(),
            points: xs.iter().copied().zip(ys.iter().copied()).collect(),
            stroke: Stroke::Solid,
        }
    }

    /// The same series, stroked as `stroke`.
    pub fn stroked(self, stroke: Stroke) -> Self {
        Self { stroke, ..self }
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

impl Panel {
    /// A panel with a caption, a y-axis description with units, and its lines.
    pub fn new(title: impl Into<String>, y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Self {
            title: title.into(),
            y_label: y_label.into(),
            series,
        }
    }
}

/// A rectangle of the image in pixels, `x0..=x1` by `y0..=y1` (y down).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRect {
    /// Left column.
    pub x0: i32,
    /// Top row.
    pub y0: i32,
    /// Right column.
    pub x1: i32,
    /// Bottom row.
    pub y1: i32,
}

impl PixelRect {
    /// True when the pixel lies in the rectangle.
    pub fn contains(&self, (x, y): (i32, i32)) -> bool {
        (self.x0..=self.x1).contains(&x) && (self.y0..=self.y1).contains(&y)
    }
}

/// Where one panel of a line chart was drawn, as the chart code laid it out.
#[derive(Clone, Debug)]
pub struct PanelLayout {
    /// Panel caption as drawn.
    pub title: String,
    /// X-axis description as drawn.
    pub x_label: String,
    /// Y-axis description as drawn.
    pub y_label: String,
    /// The plotting area (inside the axes).
    pub plot: PixelRect,
    /// The x range of the axes, data units.
    pub x_range: (f64, f64),
    /// The y range of the axes, data units.
    pub y_range: (f64, f64),
    /// For every series, its drawn vertices in image pixels.
    pub drawn: Vec<Vec<(i32, i32)>>,
    /// The legend box, when the panel has one.
    pub legend: Option<PixelRect>,
}

/// The image size of a chart of `n` panels on `columns` columns.
fn image_size(n: usize, columns: usize) -> (usize, (u32, u32)) {
    let columns = columns.clamp(1, n.max(1));
    let rows = n.div_ceil(columns);
    (columns, (520 * columns as u32, 300 * rows as u32 + 40))
}

/// Draws `panels` on a grid with `columns` columns, sharing the x-axis label, into a PNG.
pub fn line_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    columns: usize,
) -> Result<(), ChartError> {
    line_panels_labelled(path, title, &[x_label.to_string()], panels, columns)
}

/// [`line_panels`] with an x-axis label per panel: `x_labels[k]` under panel `k` (the last one
/// under any panel beyond them).
pub fn line_panels_labelled(
    path: &Path,
    title: &str,
    x_labels: &[String],
    panels: &[Panel],
    columns: usize,
) -> Result<(), ChartError> {
    init_fonts();
    if panels.is_empty() {
        return Err(ChartError::NoPanels);
    }
    let (columns, size) = image_size(panels.len(), columns);
    // Drawn under a temporary name and renamed once complete, as every output file.
    let tmp = device_sim::atomic::partial_path(path).map_err(err)?;
    let root = BitMapBackend::new(&tmp, size).into_drawing_area();
    draw_panels(&root, title, x_labels, panels, columns)?;
    root.present().map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// A line chart drawn in memory: its pixels and where each panel and each line went.
#[derive(Clone, Debug)]
pub struct LineLayout {
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// RGB bytes, row by row from the top.
    pub pixels: Vec<u8>,
    /// The panels, in the order given.
    pub panels: Vec<PanelLayout>,
}

impl LineLayout {
    /// The colour of pixel `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> (u8, u8, u8) {
        let i = 3 * (y as usize * self.size.0 as usize + x as usize);
        (self.pixels[i], self.pixels[i + 1], self.pixels[i + 2])
    }
}

/// Draws the chart [`line_panels`] would write, in memory, and returns it with its layout.
pub fn line_layout(
    title: &str,
    x_label: &str,
    panels: &[Panel],
    columns: usize,
) -> Result<LineLayout, ChartError> {
    line_layout_labelled(title, &[x_label.to_string()], panels, columns)
}

/// [`line_layout`] with an x-axis label per panel, as [`line_panels_labelled`] draws it.
pub fn line_layout_labelled(
    title: &str,
    x_labels: &[String],
    panels: &[Panel],
    columns: usize,
) -> Result<LineLayout, ChartError> {
    init_fonts();
    if panels.is_empty() {
        return Err(ChartError::NoPanels);
    }
    let (columns, size) = image_size(panels.len(), columns);
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
    let panels = draw_panels(&root, title, x_labels, panels, columns)?;
    root.present().map_err(err)?;
    drop(root);
    Ok(LineLayout {
        size,
        pixels,
        panels,
    })
}

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_labels: &[String],
    panels: &[Panel],
    columns: usize,
) -> Result<Vec<PanelLayout>, ChartError> {
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FONT, 22)).map_err(err)?;
    let rows = panels.len().div_ceil(columns);
    let areas = root.split_evenly((rows, columns));
    let mut layouts = Vec::with_capacity(panels.len());
    for (k, (panel, area)) in panels.iter().zip(areas.iter()).enumerate() {
        let x_label = x_labels
            .get(k)
            .or(x_labels.last())
            .map_or("", |s| s.as_str());
        let (xr, yr) = bounds(panel.series.iter().flat_map(|s| s.points.iter().copied()));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FONT, 17))
            .margin(8)
            // Room for half of the last x tick label, centred on the right edge.
            .margin_right(22)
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
        let (px, py) = chart.plotting_area().get_pixel_range();
        let plot = PixelRect {
            x0: px.start,
            y0: py.start,
            x1: px.end - 1,
            y1: py.end - 1,
        };
        let width = (px.end - px.start).max(1) as usize;
        let mut drawn = Vec::with_capacity(panel.series.len());
        let mut names = Vec::new();
        for (i, s) in panel.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let (style, dashed) = match s.stroke {
                Stroke::Solid => (color.stroke_width(2), false),
                Stroke::Wide => (color.stroke_width(4), false),
                Stroke::Dashed => (color.stroke_width(2), true),
            };
            let mut pixels = Vec::new();
            for run in finite_runs(&s.points) {
                for piece in clip_path(&run, xr, yr) {
                    let piece = decimate(&piece, xr, width);
                    pixels.extend(piece.iter().map(|p| chart.backend_coord(p)));
                    if dashed {
                        chart
                            .draw_series(std::iter::once(DashedPathElement::new(
                                piece, 9, 6, style,
                            )))
                            .map_err(err)?;
                    } else if piece.len() == 1 {
                        chart
                            .draw_series(std::iter::once(Circle::new(piece[0], 2, style.filled())))
                            .map_err(err)?;
                    } else {
                        // Segment by segment: plotters joins the segments of a thick path by
                        // mitres without a limit, and a trace that turns back on itself (a
                        // chattering current) sends those mitres across the neighbouring panels.
                        chart
                            .draw_series(
                                piece
                                    .windows(2)
                                    .map(|s| PathElement::new(vec![s[0], s[1]], style)),
                            )
                            .map_err(err)?;
                    }
                }
            }
            if !s.name.is_empty() {
                names.push((s.name.as_str(), style, dashed));
            }
            drawn.push(pixels);
        }
        let legend = if names.is_empty() {
            None
        } else {
            Some(draw_legend(&chart, &names, plot, &drawn)?)
        };
        layouts.push(PanelLayout {
            title: panel.title.clone(),
            x_label: x_label.to_string(),
            y_label: panel.y_label.clone(),
            plot,
            x_range: xr,
            y_range: yr,
            drawn,
            legend,
        });
    }
    Ok(layouts)
}

/// Draws the legend box of a panel where the drawn lines cover it least (upper right first
/// among equals), and returns its rectangle in image pixels.
fn draw_legend<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    chart: &ChartContext<'_, DB, CT>,
    names: &[(&str, ShapeStyle, bool)],
    plot: PixelRect,
    drawn: &[Vec<(i32, i32)>],
) -> Result<PixelRect, ChartError> {
    let area = chart.plotting_area().strip_coord_spec();
    let font: TextStyle = (FONT, 13).into_font().into();
    let (margin, sample, line) = (6, 26, 17);
    let mut text_w = 0;
    for (name, _, _) in names {
        let (w, _) = area.estimate_text_size(name, &font).map_err(err)?;
        text_w = text_w.max(w as i32);
    }
    let w = text_w + sample + 2 * margin;
    let h = line * names.len() as i32 + 2 * margin - 4;
    let (aw, ah) = (plot.x1 - plot.x0 + 1, plot.y1 - plot.y0 + 1);
    let (left, mid_x, right) = (4, (aw - w) / 2, aw - w - 4);
    let (top, mid_y, bottom) = (4, (ah - h) / 2, ah - h - 4);
    // Candidates in order of preference: corners, then edge middles.
    let spots = [
        (right, top),
        (left, top),
        (right, bottom),
        (left, bottom),
        (mid_x, top),
        (mid_x, bottom),
        (right, mid_y),
        (left, mid_y),
    ];
    let cost = |&(x, y): &(i32, i32)| {
        let r = PixelRect {
            x0: plot.x0 + x,
            y0: plot.y0 + y,
            x1: plot.x0 + x + w,
            y1: plot.y0 + y + h,
        };
        drawn.iter().map(|line| covered(line, r)).sum::<f64>()
    };
    // The first of the least covered spots.
    let (x, y) = spots
        .iter()
        .map(|s| (cost(s), *s))
        .fold(None, |best: Option<(f64, (i32, i32))>, c| match best {
            Some(b) if b.0 <= c.0 => Some(b),
            _ => Some(c),
        })
        .map_or((right, top), |(_, s)| s);
    area.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        WHITE.mix(0.85).filled(),
    ))
    .map_err(err)?;
    area.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        RGBColor(160, 160, 160),
    ))
    .map_err(err)?;
    for (k, (name, style, dashed)) in names.iter().enumerate() {
        let cy = y + margin + line * k as i32 + line / 2 - 2;
        let sx = x + margin;
        let pts = vec![(sx, cy), (sx + sample - 6, cy)];
        if *dashed {
            area.draw(&DashedPathElement::new(pts, 5, 3, *style))
                .map_err(err)?;
        } else {
            area.draw(&PathElement::new(pts, *style)).map_err(err)?;
        }
        area.draw(&Text::new(
            name.to_string(),
            (sx + sample, cy - 7),
            font.clone(),
        ))
        .map_err(err)?;
    }
    Ok(PixelRect {
        x0: plot.x0 + x,
        y0: plot.y0 + y,
        x1: plot.x0 + x + w,
        y1: plot.y0 + y + h,
    })
}

/// How much of the polyline `line` (image pixels) lies in the rectangle `r`: the length of
/// its segments there, in pixels (a lone vertex inside counts 1).
fn covered(line: &[(i32, i32)], r: PixelRect) -> f64 {
    let f = |p: (i32, i32)| (f64::from(p.0), f64::from(p.1));
    let (xr, yr) = (
        (f64::from(r.x0), f64::from(r.x1)),
        (f64::from(r.y0), f64::from(r.y1)),
    );
    match line {
        [] => 0.0,
        [p] => f64::from(u8::from(r.contains(*p))),
        _ => line
            .windows(2)
            .filter_map(|s| clip_segment(f(s[0]), f(s[1]), xr, yr))
            .map(|(a, b)| (b.0 - a.0).hypot(b.1 - a.1).max(1.0))
            .sum(),
    }
}

/// The part of the segment `a`-`b` inside the rectangle `xr` x `yr` (Liang-Barsky), if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - xr.0),
        (dx, xr.1 - a.0),
        (-dy, a.1 - yr.0),
        (dy, yr.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    Some((
        if t0 > 0.0 { at(t0) } else { a },
        if t1 < 1.0 { at(t1) } else { b },
    ))
}

/// The pieces of the polyline `run` that lie inside the ranges `xr` x `yr`: the line is cut
/// where it leaves the rectangle and resumes where it comes back.
pub fn clip_path(run: &[(f64, f64)], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| (xr.0..=xr.1).contains(&p.0) && (yr.0..=yr.1).contains(&p.1);
    let mut pieces = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    if let [p] = run {
        if inside(*p) {
            pieces.push(vec![*p]);
        }
        return pieces;
    }
    for s in run.windows(2) {
        match clip_segment(s[0], s[1], xr, yr) {
            Some((a, b)) => {
                if cur.last() != Some(&a) {
                    if cur.len() > 1 {
                        pieces.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(a);
                }
                cur.push(b);
            }
            None => {
                if cur.len() > 1 {
                    pieces.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() > 1 {
        pieces.push(cur);
    }
    pieces
}

/// Thins a polyline to the `columns` pixel columns of the x range `xr`: each maximal stretch
/// of consecutive points in one column is replaced by its first, lowest, highest and last
/// points, in their order along the line. Within a column the drawn line then spans exactly
/// the stretch's lowest to highest value, so the envelope is the full line's; from one column
/// to the next the line joins the same points as before.
pub fn decimate(points: &[(f64, f64)], xr: (f64, f64), columns: usize) -> Vec<(f64, f64)> {
    let span = xr.1 - xr.0;
    if points.len() <= 4
        || columns == 0
        || span.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
    {
        return points.to_vec();
    }
    let column = |x: f64| {
        let c = ((x - xr.0) / span * columns as f64).floor();
        c.clamp(0.0, (columns - 1) as f64) as usize
    };
    let mut out = Vec::with_capacity(points.len().min(4 * columns + 4));
    let mut start = 0;
    while start < points.len() {
        let c = column(points[start].0);
        let mut end = start + 1;
        while end < points.len() && column(points[end].0) == c {
            end += 1;
        }
        let stretch = &points[start..end];
        let (mut lo, mut hi) = (0, 0);
        for (k, p) in stretch.iter().enumerate() {
            if p.1 < stretch[lo].1 {
                lo = k;
            }
            if p.1 > stretch[hi].1 {
                hi = k;
            }
        }
        let mut keep = [0, lo.min(hi), lo.max(hi), stretch.len() - 1];
        keep.sort_unstable();
        let mut last = None;
        for k in keep {
            if last != Some(k) {
                out.push(stretch[k]);
                last = Some(k);
            }
        }
        start = end;
    }
    out
}
