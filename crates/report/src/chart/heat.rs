//! Heat maps of a scalar field on a grid with one contour line: fig. 8's Q(b, ω) and the
//! chatter maps of the two-link device.

use super::{
    cell_chart, draw_overlays, err, grid_legend, grid_to_file, labelled_overlays, plot_rect, short,
    Axis, ChartError, Drawn, GridLayout, GridRoot, Overlay, FONT,
};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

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
    /// Colour scale is clipped to `[-clip, clip]` and diverges at 0 (blue below, red above);
    /// the colour bar says so.
    pub clip: f64,
    /// Label of the colour bar (the quantity).
    pub z_label: String,
    /// Level of the contour line drawn in black.
    pub contour: f64,
    /// Lines drawn over the map.
    pub overlays: Vec<Overlay>,
    /// Text written in each cell (`cell_text[i][j]`), e.g. its value, so that a value of 0
    /// (white) and a cell without data (grey) read apart; `None` for fine grids.
    pub cell_text: Option<Vec<Vec<String>>>,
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
    grid_to_file(path, map)
}

impl Drawn for HeatMap {
    const SIZE: (u32, u32) = (1000, 680);

    fn shape(&self) -> (&Axis, &Axis, usize, usize) {
        (
            &self.x,
            &self.y,
            self.z.len(),
            self.z.first().map_or(0, Vec::len),
        )
    }

    fn draw(&self, root: &GridRoot<'_>) -> Result<GridLayout, ChartError> {
        let map = self;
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
        let segs_empty = segs.is_empty();
        if !segs_empty {
            chart
                .draw_series(
                    segs.into_iter()
                        .map(|(a, b)| PathElement::new(vec![a, b], BLACK.stroke_width(3))),
                )
                .map_err(err)?
                // The quantity without its unit: "Q = 0".
                .label(format!(
                    "{} = {}",
                    map.z_label.split(" (").next().unwrap_or(&map.z_label),
                    short(map.contour)
                ))
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(3))
                });
        }
        draw_overlays(&mut chart, &map.x, &map.y, &map.overlays)?;
        // Cell text last, over the contour and the overlays.
        if let Some(text) = &map.cell_text {
            let centre = Pos::new(HPos::Center, VPos::Center);
            chart
                .draw_series((0..map.x.values.len()).flat_map(|i| {
                    let (xe, ye) = (&xe, &ye);
                    (0..map.y.values.len()).filter_map(move |j| {
                        let t = text.get(i)?.get(j)?;
                        // Dark text on light cells, white on saturated or grey ones.
                        let z = map.z[i][j];
                        let light = z.is_finite() && (z / clip).abs() < 0.6;
                        let color = if light { BLACK } else { WHITE };
                        let at = ((xe[i] + xe[i + 1]) / 2.0, (ye[j] + ye[j + 1]) / 2.0);
                        // On a patch of the cell's own colour, so that a line through the cell
                        // does not hide the text.
                        let w = 8 * t.chars().count() as i32 + 6;
                        Some(
                            EmptyElement::at(at)
                                + Rectangle::new(
                                    [(-w / 2, -10), (w / 2, 10)],
                                    diverging(z, clip).filled(),
                                )
                                + Text::new(
                                    t.clone(),
                                    (0, 0),
                                    (FONT, 15).into_font().color(&color).pos(centre),
                                ),
                        )
                    })
                }))
                .map_err(err)?;
        }
        let legend_entries = usize::from(!segs_empty) + labelled_overlays(&map.overlays);
        let plot = plot_rect(&chart);
        if legend_entries > 0 {
            grid_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        // Colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(50)
            .margin_bottom(57)
            .margin_right(10)
            .y_label_area_size(65)
            .build_cartesian_2d(0.0..1.0, -clip..clip)
            .map_err(err)?;
        let clipped = format!(
            "{}: colours clipped to [-{c}, {c}]",
            map.z_label,
            c = short(clip)
        );
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(&clipped)
            .axis_desc_style((FONT, 14))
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
        Ok(GridLayout {
            bar: Some((plot_rect(&cb), clipped)),
            legend_entries,
            legend_drawn: legend_entries > 0,
            ..GridLayout::drawn(Self::SIZE, map.title.clone(), &map.x, &map.y, plot)
        })
    }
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
