//! Multi-panel line charts: the time histories of figs. 5, 9, 12 and 14, and x-y paths.

use super::{bounds, err, finite_runs, init_fonts, panel_legend, short, ChartError, FONT, PALETTE};
use plotters::prelude::*;
use std::path::Path;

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
        return Err(ChartError::NoPanels);
    }
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let size = (520 * columns as u32, 300 * rows as u32 + 40);
    // Drawn under a temporary name and renamed once complete, as every output file.
    let tmp = device_sim::atomic::partial_path(path).map_err(err)?;
    let root = BitMapBackend::new(&tmp, size).into_drawing_area();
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
    root.present().map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}
