//! Multi-panel line charts: the time histories of figs. 5, 9, 12 and 14, and x-y paths.

use super::{
    bounds, err, finite_runs, frame, panel_legend, panel_mesh, png, short, ChartError, FONT,
    PALETTE,
};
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

impl Panel {
    /// A panel from its title, y-axis label and lines.
    pub fn new(title: impl Into<String>, y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Self {
            title: title.into(),
            y_label: y_label.into(),
            series,
        }
    }
}

/// Draws `panels` on a grid with `columns` columns, sharing the x-axis label, into a PNG.
pub fn line_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    columns: usize,
) -> Result<(), ChartError> {
    if panels.is_empty() {
        return Err(ChartError::NoPanels);
    }
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let size = (520 * columns as u32, 300 * rows as u32 + 40);
    png(path, size, |root| {
        let root = root.titled(title, (FONT, 22)).map_err(err)?;
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let (xr, yr) = bounds(panel.series.iter().flat_map(|s| s.points.iter().copied()));
            let mut chart = frame(area, &panel.title, 17, 8, 38, xr, yr)?;
            let ticks = |v: &f64| short(*v);
            panel_mesh(&mut chart, (x_label, &panel.y_label), &ticks, &ticks)?;
            let mut legend = false;
            for (i, s) in panel.series.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                for (r, run) in finite_runs(&s.points).into_iter().enumerate() {
                    let drawn = chart
                        .draw_series(LineSeries::new(run, color.stroke_width(2)))
                        .map_err(err)?;
                    // A series broken by non-finite values gets one legend entry, on its first
                    // run.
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
        Ok(())
    })
}
