//! Labelled scatter panels on log or linear axes: accuracy against speed.

use super::{bounds, err, init_fonts, pad, panel_legend, short, ChartError, FONT, PALETTE};
use plotters::prelude::*;
use std::path::Path;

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
        return Err(ChartError::NoPanels);
    }
    // Drawn under a temporary name and renamed once complete, as every output file.
    let tmp = device_sim::atomic::partial_path(path).map_err(err)?;
    let root = BitMapBackend::new(&tmp, (560 * panels.len() as u32, 560)).into_drawing_area();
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
    root.present().map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}
