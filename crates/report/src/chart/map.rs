//! Stability maps: one category per cell (simulation and spectral radius), analytic bounds
//! drawn over them.

use super::{
    cell_chart, check_grid, draw_overlays, err, init_fonts, plot_rect, Axis, ChartError,
    GridLayout, Overlay, FONT,
};
use device_sim::stability::Category;
use plotters::prelude::*;
use std::path::Path;

/// Fill colour of a cell category.
fn color(v: Category) -> RGBColor {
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
    init_fonts();
    check_grid(
        &map.x,
        &map.y,
        map.cells.len(),
        map.cells.first().map_or(0, |r| r.len()),
    )?;
    // Drawn under a temporary name and renamed once complete, as every output file.
    let tmp = device_sim::atomic::partial_path(path).map_err(err)?;
    let root = BitMapBackend::new(&tmp, MAP_SIZE).into_drawing_area();
    draw_map(&root, map)?;
    root.present().map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// Image size of a stability map, pixels.
const MAP_SIZE: (u32, u32) = (900, 680);

/// Draws the chart [`stability_map`] would write, in memory, and returns it with its layout.
pub fn stability_layout(map: &StabilityMap) -> Result<GridLayout, ChartError> {
    init_fonts();
    check_grid(
        &map.x,
        &map.y,
        map.cells.len(),
        map.cells.first().map_or(0, |r| r.len()),
    )?;
    let mut pixels = vec![0u8; MAP_SIZE.0 as usize * MAP_SIZE.1 as usize * 3];
    let root = BitMapBackend::with_buffer(&mut pixels, MAP_SIZE).into_drawing_area();
    let mut layout = draw_map(&root, map)?;
    root.present().map_err(err)?;
    drop(root);
    layout.pixels = pixels;
    Ok(layout)
}

fn draw_map(
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    map: &StabilityMap,
) -> Result<GridLayout, ChartError> {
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
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], color.filled()));
    }
    draw_overlays(&mut chart, &map.x, &map.y, &map.overlays)?;
    let plot = plot_rect(&chart);
    let mut legend_entries = Category::ALL
        .iter()
        .filter(|v| map.cells.iter().flatten().any(|c| c == *v))
        .count();
    for o in &map.overlays {
        let (Overlay::Vertical(_, l) | Overlay::Horizontal(_, l) | Overlay::Path(_, l)) = o;
        legend_entries += usize::from(!l.is_empty());
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(err)?;
    Ok(GridLayout {
        size: MAP_SIZE,
        pixels: Vec::new(),
        title: map.title.clone(),
        x_label: map.x.label.clone(),
        y_label: map.y.label.clone(),
        plot,
        bar: None,
        legend_entries,
        legend_drawn: true,
    })
}
