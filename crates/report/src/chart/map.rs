//! Stability maps: one category per cell (simulation and spectral radius), analytic bounds
//! drawn over them.

use super::{
    cell_chart, draw_overlays, err, grid_legend, grid_to_file, labelled_overlays, plot_rect, Axis,
    ChartError, Drawn, GridLayout, GridRoot, Overlay,
};
use device_sim::stability::Category;
use plotters::prelude::*;
use std::path::Path;

/// Fill colour of a cell category.
pub(super) fn color(v: Category) -> RGBColor {
    match v {
        Category::Stable => RGBColor(171, 221, 164),
        Category::Unstable => RGBColor(244, 165, 130),
        Category::SimStableRadiusUnstable => RGBColor(254, 224, 80),
        Category::SimUnstableRadiusStable => RGBColor(128, 100, 162),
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
    pub cells: Vec<Vec<Category>>,
    /// Bounds drawn over the map (e.g. the passivity band of eq. (29)).
    pub overlays: Vec<Overlay>,
}

/// Draws a [`StabilityMap`] into a PNG.
pub fn stability_map(path: &Path, map: &StabilityMap) -> Result<(), ChartError> {
    grid_to_file(path, map)
}

impl Drawn for StabilityMap {
    const SIZE: (u32, u32) = (900, 680);

    fn shape(&self) -> (&Axis, &Axis, usize, usize) {
        let cells = &self.cells;
        (
            &self.x,
            &self.y,
            cells.len(),
            cells.first().map_or(0, Vec::len),
        )
    }

    fn draw(&self, root: &GridRoot<'_>) -> Result<GridLayout, ChartError> {
        let map = self;
        root.fill(&WHITE).map_err(err)?;
        let (xe, ye) = (map.x.edges(), map.y.edges());
        let mut chart = cell_chart(root, &map.title, 19, &map.x, &map.y)?;
        for verdict in Category::ALL {
            let present = map.cells.iter().flatten().any(|&c| c == verdict);
            if !present {
                continue;
            }
            let (xe, ye) = (&xe, &ye);
            let cells = &map.cells;
            let color = color(verdict);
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
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 14, y + 6)], color.filled())
                });
        }
        draw_overlays(&mut chart, &map.x, &map.y, &map.overlays)?;
        let plot = plot_rect(&chart);
        let mut legend_entries = Category::ALL
            .iter()
            .filter(|v| map.cells.iter().flatten().any(|c| c == *v))
            .count();
        legend_entries += labelled_overlays(&map.overlays);
        grid_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        Ok(GridLayout {
            legend_entries,
            legend_drawn: true,
            ..GridLayout::drawn(Self::SIZE, map.title.clone(), &map.x, &map.y, plot)
        })
    }
}
