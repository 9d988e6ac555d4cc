//! The Z-width chart: one panel per method over virtual damping `B` (horizontal) and wall
//! stiffness `k` (vertical, log), its stable cells filled (and those where the two judges
//! disagree, in the stability maps' colours), its passive cells dotted, analytic
//! bounds drawn over it; and the passive-impedance envelope against frequency (Weir, Colgate and
//! Peshkin). The legend is a strip under the panels, so it never covers data.

use super::{cell_chart, draw_overlays, err, Axis, ChartError, Overlay, FONT, PALETTE};
use device_sim::stability::Category;
use plotters::prelude::*;
use std::path::Path;

/// Dot of a passive cell.
const PASSIVE: RGBColor = RGBColor(31, 80, 180);

/// One method's panel.
#[derive(Clone, Debug)]
pub struct ZwidthPanel {
    /// Panel title (the method and its device damping).
    pub title: String,
    /// `cells[i][j]` at `(x.values[i], y.values[j])`: both judges' verdicts; the stable set is
    /// [`Category::Stable`]. Unstable cells stay white.
    pub cells: Vec<Vec<Category>>,
    /// `passive[i][j]`; empty when the method has no passive set.
    pub passive: Vec<Vec<bool>>,
    /// Bounds drawn over the panel, in data units.
    pub overlays: Vec<Overlay>,
}

/// The Z-width chart of every method.
#[derive(Clone, Debug)]
pub struct ZwidthChart {
    /// Title over all panels.
    pub title: String,
    /// Virtual damping axis (cell centres).
    pub x: Axis,
    /// Stiffness axis (cell centres).
    pub y: Axis,
    /// The panels, in order, three to a row.
    pub panels: Vec<ZwidthPanel>,
}

/// Draws a [`ZwidthChart`] into a PNG.
pub fn zwidth_chart(path: &Path, c: &ZwidthChart) -> Result<(), ChartError> {
    super::init_fonts();
    if c.x.values.is_empty() || c.y.values.is_empty() {
        return Err(ChartError::EmptyGrid);
    }
    if c.panels.is_empty() {
        return Err(ChartError::NoPanels);
    }
    for p in &c.panels {
        let (nx, ny) = (p.cells.len(), p.cells.first().map_or(0, Vec::len));
        if nx != c.x.values.len() || ny != c.y.values.len() {
            return Err(ChartError::GridShape {
                cells: (nx, ny),
                axes: (c.x.values.len(), c.y.values.len()),
            });
        }
    }
    let cols = 3usize;
    let rows = c.panels.len().div_ceil(cols);
    let size = (1500u32, 560 * rows as u32 + 110);
    to_file(path, size, |root| {
        root.fill(&WHITE).map_err(err)?;
        let (top, rest) = root.split_vertically(44);
        top.draw(&Text::new(
            c.title.clone(),
            (12, 12),
            (FONT, 20).into_font().color(&BLACK),
        ))
        .map_err(err)?;
        let (body, strip) = rest.split_vertically(560 * rows as u32);
        let areas = body.split_evenly((rows, cols));
        let (xe, ye) = (c.x.edges(), c.y.edges());
        for (p, area) in c.panels.iter().zip(&areas) {
            let mut chart = cell_chart(area, &p.title, 17, &c.x, &c.y)?;
            let (xe, ye) = (&xe, &ye);
            let st = &p.cells;
            chart
                .draw_series((0..st.len()).flat_map(move |i| {
                    (0..st[i].len())
                        .filter(move |&j| st[i][j] != Category::Unstable)
                        .map(move |j| {
                            let fill = super::map::color(st[i][j]).filled();
                            Rectangle::new([(xe[i], ye[j]), (xe[i + 1], ye[j + 1])], fill)
                        })
                }))
                .map_err(err)?;
            let (xc, yc): (Vec<f64>, Vec<f64>) = (
                c.x.values.iter().map(|&v| c.x.to_plot(v)).collect(),
                c.y.values.iter().map(|&v| c.y.to_plot(v)).collect(),
            );
            let pa = &p.passive;
            let (xc, yc) = (&xc, &yc);
            chart
                .draw_series((0..pa.len()).flat_map(move |i| {
                    (0..pa[i].len())
                        .filter(move |&j| pa[i][j])
                        .map(move |j| Circle::new((xc[i], yc[j]), 2, PASSIVE.filled()))
                }))
                .map_err(err)?;
            draw_overlays(&mut chart, &c.x, &c.y, &p.overlays)?;
        }
        // The legend strip: the two sets, then every labelled overlay of the first panel that
        // has it (a label names the same bound in every panel).
        let mut labels: Vec<String> = Vec::new();
        for p in &c.panels {
            for o in &p.overlays {
                let (Overlay::Vertical(_, l) | Overlay::Horizontal(_, l) | Overlay::Path(_, l)) = o;
                if !l.is_empty() && !labels.contains(l) {
                    labels.push(l.clone());
                }
            }
        }
        let font = (FONT, 15).into_font().color(&BLACK);
        let mut x = 14i32;
        let mut y = 14i32;
        let mut place = |w: i32| {
            if x + w > size.0 as i32 - 10 {
                x = 14;
                y += 26;
            }
            let at = (x, y);
            x += w + 24;
            at
        };
        for (v, text) in [
            (Category::Stable, "stable (both judges)"),
            (Category::SimStableRadiusUnstable, "sim stable, radius >= 1"),
            (
                Category::SimUnstableRadiusStable,
                "sim unstable, radius < 1",
            ),
        ] {
            if !c
                .panels
                .iter()
                .any(|p| p.cells.iter().flatten().any(|&x| x == v))
            {
                continue;
            }
            let at = place(7 * text.chars().count() as i32 + 30);
            let fill = super::map::color(v).filled();
            strip
                .draw(&Rectangle::new([at, (at.0 + 16, at.1 + 14)], fill))
                .map_err(err)?;
            strip
                .draw(&Text::new(text, (at.0 + 22, at.1), font.clone()))
                .map_err(err)?;
        }
        let at = place(250);
        strip
            .draw(&Circle::new((at.0 + 8, at.1 + 7), 3, PASSIVE.filled()))
            .map_err(err)?;
        strip
            .draw(&Text::new(
                "passive (eq. (13), any mass)",
                (at.0 + 22, at.1),
                font.clone(),
            ))
            .map_err(err)?;
        for (k, l) in labels.iter().enumerate() {
            let color = [BLACK, RGBColor(90, 90, 90), PALETTE[4], PALETTE[5]][k % 4];
            let at = place(7 * l.chars().count() as i32 + 30);
            strip
                .draw(&PathElement::new(
                    vec![(at.0, at.1 + 7), (at.0 + 18, at.1 + 7)],
                    color.stroke_width(2),
                ))
                .map_err(err)?;
            strip
                .draw(&Text::new(l.clone(), (at.0 + 24, at.1), font.clone()))
                .map_err(err)?;
        }
        Ok(())
    })
}

/// One method's envelope: `|Z|` (N·s/m) at each frequency, lowest and highest over its
/// passive set (`None` where the set is empty).
#[derive(Clone, Debug)]
pub struct EnvelopeSeries {
    /// Legend text.
    pub name: String,
    /// `(frequency, min, max)`.
    pub points: Vec<(f64, f64, f64)>,
}

/// The passive-impedance envelope against frequency, log-log.
#[derive(Clone, Debug)]
pub struct EnvelopeChart {
    /// Chart title.
    pub title: String,
    /// Frequency axis (the grid of frequencies).
    pub x: Axis,
    /// Impedance axis (a log grid spanning the values).
    pub y: Axis,
    /// One band per method.
    pub series: Vec<EnvelopeSeries>,
}

/// Draws an [`EnvelopeChart`] into a PNG: per method a translucent band from its smallest to
/// its largest passive `|Z|`, its edges drawn, the legend in a strip under the plot.
pub fn envelope_chart(path: &Path, c: &EnvelopeChart) -> Result<(), ChartError> {
    super::init_fonts();
    if c.x.values.len() < 2 || c.y.values.len() < 2 {
        return Err(ChartError::EmptyGrid);
    }
    let size = (1000u32, 720u32);
    to_file(path, size, |root| {
        root.fill(&WHITE).map_err(err)?;
        let (body, strip) = root.split_vertically(660);
        let mut chart = cell_chart(&body, &c.title, 18, &c.x, &c.y)?;
        let font = (FONT, 15).into_font().color(&BLACK);
        let mut x = 80i32;
        for (k, s) in c.series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let pts: Vec<(f64, f64, f64)> = s
                .points
                .iter()
                .filter(|p| p.1 > 0.0 && p.2 > 0.0)
                .map(|&(f, lo, hi)| (c.x.to_plot(f), c.y.to_plot(lo), c.y.to_plot(hi)))
                .collect();
            if pts.len() >= 2 {
                let mut poly: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.2)).collect();
                poly.extend(pts.iter().rev().map(|p| (p.0, p.1)));
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        poly,
                        color.mix(0.18).filled(),
                    )))
                    .map_err(err)?;
                for edge in [1usize, 2] {
                    let line: Vec<(f64, f64)> = pts
                        .iter()
                        .map(|p| (p.0, if edge == 1 { p.1 } else { p.2 }))
                        .collect();
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            line,
                            color.stroke_width(2),
                        )))
                        .map_err(err)?;
                }
            }
            strip
                .draw(&Rectangle::new(
                    [(x, 18), (x + 18, 32)],
                    color.mix(0.5).filled(),
                ))
                .map_err(err)?;
            strip
                .draw(&Text::new(s.name.clone(), (x + 24, 17), font.clone()))
                .map_err(err)?;
            x += 7 * s.name.chars().count() as i32 + 60;
        }
        Ok(())
    })
}

/// Draws into a PNG at `path` under a temporary name, renamed once complete.
fn to_file(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), ChartError>,
) -> Result<(), ChartError> {
    let tmp = device_sim::atomic::partial_path(path).map_err(err)?;
    let root = BitMapBackend::new(&tmp, size).into_drawing_area();
    draw(&root)?;
    root.present().map_err(err)?;
    drop(root);
    std::fs::rename(&tmp, path).map_err(err)
}
