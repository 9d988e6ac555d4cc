//! Stability maps of `wall1d`: the default grids of `wtdr reproduce`, a sweep's CSV and PNG,
//! the analytic bounds drawn over a map, and what a map says about the eq. (29) band.

use super::{MAP_DURATION, RATIO_SCAN_HI, RATIO_SCAN_LO};
use crate::chart::{self, Axis, Overlay, StabilityMap};
use crate::error::{chart_error, model_error, write_error, Error};
use crate::reproduce::{create_out_dir, Counter, Progress};
use crate::summary::{num, write_summary};
use device_sim::grid_fixed::{FixedParam, FixedValue};
use device_sim::stability::{Grid, GridAxis, SweepParam, SweepResult};
use device_sim::table::Column;
use device_sim::wall1d::{Wall1dMethod, Wall1dParams};
use device_sim::Table;
use serde_json::json;
use std::path::Path;
use wtdr_core::passivity::band_closed_form;

/// The default stability maps: name, title, grid.
pub fn default_maps(cells: (usize, usize)) -> Vec<(&'static str, String, Grid)> {
    let (nx, ny) = cells;
    let ratio = GridAxis {
        param: SweepParam::ImpedanceRatio,
        lo: RATIO_SCAN_LO,
        hi: RATIO_SCAN_HI,
        n: nx,
        log: true,
    };
    let damping = GridAxis {
        param: SweepParam::DampingRatio,
        lo: 0.0,
        hi: 1.5,
        n: nx,
        log: false,
    };
    let mass = GridAxis {
        param: SweepParam::Mass,
        lo: 1e-3,
        hi: 10.0,
        n: ny,
        log: true,
    };
    let stiffness = GridAxis {
        param: SweepParam::Stiffness,
        lo: 1e3,
        hi: 1e5,
        n: ny,
        log: true,
    };
    let grid = |m: Wall1dMethod, x: GridAxis, y: GridAxis| Grid {
        base: Wall1dParams::paper(m),
        x,
        y,
        duration: MAP_DURATION,
    };
    vec![
        (
            "map_wtdr_mass",
            "WTDR: b/(kT) against device mass".into(),
            grid(Wall1dMethod::Wtdr, ratio, mass),
        ),
        (
            "map_wtdr_stiffness",
            "WTDR: b/(kT) against wall stiffness".into(),
            grid(Wall1dMethod::Wtdr, ratio, stiffness),
        ),
        (
            "map_wtdr_damping_mass",
            "WTDR + device damping: b_d/(kT) against mass".into(),
            grid(Wall1dMethod::Wtdr, damping, mass),
        ),
        (
            "map_damped_mass",
            "Conventional + device damping: b_d/(kT) against mass".into(),
            grid(Wall1dMethod::Damped, damping, mass),
        ),
        (
            "map_tdpa_mass",
            "TDPA (simulation only): b_d/(kT) against mass".into(),
            grid(Wall1dMethod::Tdpa, damping, mass),
        ),
        (
            "map_tdpa_velocity_mass",
            "TDPA, velocity observer: b_d/(kT) against mass".into(),
            grid(Wall1dMethod::TdpaVelocity, damping, mass),
        ),
    ]
}

/// A sweep's grid as a table, one row per cell: its index `cell` (x outer, y inner), the two
/// axis values, the verdicts and the growth statistics.
pub fn sweep_table(r: &SweepResult) -> Table {
    let cells: Vec<&device_sim::stability::Cell> = r.cells.iter().flatten().collect();
    let num = |f: &dyn Fn(&device_sim::stability::Cell) -> f64| {
        Column::Number(cells.iter().map(|c| f(c)).collect())
    };
    let index = Column::Number((0..cells.len()).map(|i| i as f64).collect());
    let columns = [
        ("cell", index),
        (r.grid.x.param.name(), num(&|c| c.x)),
        (r.grid.y.param.name(), num(&|c| c.y)),
        ("sim_stable", num(&|c| c.sim_stable as u8 as f64)),
        ("spectral_radius", num(&|c| c.radius.unwrap_or(f64::NAN))),
        ("amplitude_2", num(&|c| c.stats.amplitude_2)),
        ("amplitude_4", num(&|c| c.stats.amplitude_4)),
        ("generated_2", num(&|c| c.stats.generated_2)),
        ("generated_4", num(&|c| c.stats.generated_4)),
        ("min_energy", num(&|c| c.stats.min_energy)),
        ("max_penetration", num(&|c| c.stats.max_penetration)),
    ];
    // Every column is as long as `cells` and none holds text: the table is always valid.
    Table::from_columns(columns).unwrap_or_default()
}

/// The passive band as `b/(kT)`: lower edge and upper edge (`None`: beyond the search).
pub type RatioBand = (f64, Option<f64>);

/// Overlays of a map: eq. (29) on ratio axes, Colgate's bound on damping axes, m_d = 1 kg.
pub fn map_overlays(r: &SweepResult, band: &RatioBand) -> Vec<Overlay> {
    let mut o = Vec::new();
    for (axis, vertical) in [(r.grid.x, true), (r.grid.y, false)] {
        let line = |v: f64, l: String| {
            if vertical {
                Overlay::Vertical(v, l)
            } else {
                Overlay::Horizontal(v, l)
            }
        };
        match axis.param {
            SweepParam::ImpedanceRatio => {
                o.push(line(band.0, "eq. (29) passive band".into()));
                if let Some(hi) = band.1 {
                    o.push(line(hi, String::new()));
                }
            }
            SweepParam::DampingRatio => o.push(line(0.5, "Colgate: b_d = kT/2".into())),
            SweepParam::Mass => o.push(line(1.0, "paper: m_d = 1 kg".into())),
            SweepParam::Stiffness => o.push(line(1e4, "paper: k = 10 kN/m".into())),
            SweepParam::Period => o.push(line(1e-3, "paper: T = 1 ms".into())),
        }
    }
    o
}

/// The `wtdr sweep` command line that runs `grid` (a grid of [`default_maps`], whose base is the
/// CLI's default scene for its method) and writes `NAME.csv` and `NAME.png`, titled `title`,
/// into `maps/`. `title` is single-quoted for a shell, so it holds no single quote.
pub fn sweep_command(name: &str, title: &str, grid: &Grid) -> String {
    let axis = |flag: &str, a: &GridAxis| {
        format!(
            "--{flag} {} --{flag}-range {},{} --{flag}-scale {} --n{flag} {}",
            a.param.name(),
            a.lo,
            a.hi,
            if a.log { "log" } else { "lin" },
            a.n
        )
    };
    format!(
        "wtdr sweep --method {} {} {} --duration {} --name {name} --title '{title}' --out maps",
        grid.base.method.name(),
        axis("x", &grid.x),
        axis("y", &grid.y),
        grid.duration
    )
}

/// A map's fixed parameters (e.g. [`Grid::fixed`]: all but its axes) as a JSON object, key to
/// value.
pub fn fixed_json(fixed: &[FixedParam]) -> serde_json::Value {
    let map = fixed
        .iter()
        .map(|f| {
            let v = match f.value {
                FixedValue::Number(x) => num(x),
                FixedValue::Text(t) => json!(t),
            };
            (f.key.to_string(), v)
        })
        .collect();
    serde_json::Value::Object(map)
}

/// The fixed parameters a map's title shows (those marked `in_title`), e.g.
/// `m_d = 1 kg, k = 10 kN/m, T = 1 ms, b = 35 N·s/m, tustin velocity, f_h = 3 N, 3 s runs`.
pub fn fixed_title(fixed: &[FixedParam]) -> String {
    let parts: Vec<String> = fixed
        .iter()
        .filter(|f| f.in_title)
        .map(|f| match (f.key, f.value) {
            ("duration", FixedValue::Number(x)) => format!("{} s runs", chart::short(x)),
            ("estimator", FixedValue::Text(t)) => format!("{t} velocity"),
            (_, FixedValue::Text(t)) => t.to_string(),
            (_, FixedValue::Number(x)) => format!("{} = {}", f.symbol, with_unit(x, f.unit)),
        })
        .collect();
    parts.join(", ")
}

/// `x` in `unit`, in kN/m or ms where that reads shorter.
fn with_unit(x: f64, unit: &str) -> String {
    let (x, unit) = match unit {
        "N/m" if x.abs() >= 1e3 => (x / 1e3, "kN/m"),
        "s" if x != 0.0 && x.abs() < 1.0 => (x * 1e3, "ms"),
        u => (x, u),
    };
    // Six significant digits: what a title needs, and no f64 expansion of a scaled decimal.
    let v: f64 = format!("{x:.6e}").parse().unwrap_or(x);
    if unit.is_empty() {
        format!("{v}")
    } else {
        format!("{v} {unit}")
    }
}

/// Draws a sweep as a stability map PNG, titled `title` and the grid's fixed parameters.
pub fn draw_map(path: &Path, title: &str, r: &SweepResult, band: &RatioBand) -> Result<(), Error> {
    chart::stability_map(path, &stability_chart(title, r, band)).map_err(chart_error(path))
}

/// A sweep as the stability map [`draw_map`] draws: each cell's category, the bounds overlaid.
pub fn stability_chart(title: &str, r: &SweepResult, band: &RatioBand) -> StabilityMap {
    let axis = |a: &GridAxis| Axis {
        label: a.param.label().into(),
        values: a.values(),
        log: a.log,
    };
    StabilityMap {
        title: format!("{title} ({})", fixed_title(&r.grid.fixed())),
        x: axis(&r.grid.x),
        y: axis(&r.grid.y),
        cells: r
            .cells
            .iter()
            .map(|col| col.iter().map(|c| c.category()).collect())
            .collect(),
        overlays: map_overlays(r, band),
    }
}

/// For a ratio-against-mass map: over the columns inside the passive band, the lightest mass
/// above which every cell is stable by simulation, as `(smallest, largest)` over those columns.
pub fn lightest_stable_mass_in_band(r: &SweepResult, band: &RatioBand) -> Option<(f64, f64)> {
    if r.grid.x.param != SweepParam::ImpedanceRatio || r.grid.y.param != SweepParam::Mass {
        return None;
    }
    let (lo, hi) = (band.0, band.1.unwrap_or(f64::INFINITY));
    let mut out: Option<(f64, f64)> = None;
    for col in r.cells.iter().filter(|c| c[0].x > lo && c[0].x < hi) {
        // Cells run from light to heavy; find the lightest start of an all-stable tail.
        let first = col.iter().rposition(|c| !c.sim_stable).map_or(0, |i| i + 1);
        let m = col.get(first).map_or(f64::INFINITY, |c| c.y);
        out = Some(out.map_or((m, m), |(a, b)| (a.min(m), b.max(m))));
    }
    out
}

/// The lightest mass above which every cell of column `i` is stable by simulation (`None` for
/// maps whose vertical axis is not the mass).
pub fn lightest_stable_mass(r: &SweepResult, i: usize) -> Option<f64> {
    if r.grid.y.param != SweepParam::Mass {
        return None;
    }
    let col = r.cells.get(i)?;
    let first = col.iter().rposition(|c| !c.sim_stable).map_or(0, |k| k + 1);
    Some(col.get(first).map_or(f64::INFINITY, |c| c.y))
}

/// Runs one sweep and writes `DIR/NAME.png`, `NAME.csv` and `NAME.json` (verdict counts).
pub fn sweep_to_files(
    dir: &Path,
    name: &str,
    title: &str,
    grid: &Grid,
    progress: Progress<'_>,
) -> Result<SweepResult, Error> {
    grid.validate().map_err(model_error("sweep"))?;
    create_out_dir(dir)?;
    let counter = Counter::new(grid.len(), progress);
    let r = grid.run(&|| counter.tick()).map_err(model_error("sweep"))?;
    let (k, t) = (
        grid.base.controller.stiffness as f64,
        grid.base.controller.period as f64,
    );
    let band = band_closed_form(k, t).map_err(model_error("band"))?;
    let ratio = band.ratio(k, t);
    let ratio_band: RatioBand = (ratio.lo, ratio.hi);
    let csv_path = dir.join(format!("{name}.csv"));
    sweep_table(&r)
        .write_csv_file(&csv_path)
        .map_err(write_error(&csv_path))?;
    draw_map(&dir.join(format!("{name}.png")), title, &r, &ratio_band)?;
    let bvs = r.band_split(ratio_band.0, ratio_band.1);
    let summary = json!({
        "method": grid.base.method.name(),
        "x": {"param": grid.x.param.name(), "lo": grid.x.lo, "hi": grid.x.hi, "n": grid.x.n, "log": grid.x.log},
        "y": {"param": grid.y.param.name(), "lo": grid.y.lo, "hi": grid.y.hi, "n": grid.y.n, "log": grid.y.log},
        "duration": grid.duration,
        "fixed": fixed_json(&grid.fixed()),
        "cells": grid.len(),
        "sim_stable": r.sim_stable(),
        "with_spectral_radius": r.with_radius(),
        "disagreements": r.disagreements(),
        "band_ratio": {"lo": num(ratio_band.0), "hi": ratio_band.1.map(num)},
        "band_inside_stable": bvs.map(|b| json!({"stable": b.inside_stable, "of": b.inside})),
        "band_outside_unstable": bvs.map(|b| json!({"unstable": b.outside_unstable, "of": b.outside})),
    });
    let json_path = dir.join(format!("{name}.json"));
    write_summary(&json_path, &summary).map_err(write_error(&json_path))?;
    Ok(r)
}
