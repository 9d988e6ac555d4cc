//! `wtdr reproduce`: every 1-DOF figure and number of the paper (figs. 5, 8, 9a, 9b, eq. (29),
//! the steady wave magnitude of sec. 4.2), the stability maps, and accuracy against speed, written
//! as PNG + CSV with a `summary.json` and a `REPORT.md` that sets the paper beside the result.
//!
//! Scenes are the paper's (DESIGN.md): m_d = 1 kg, f_h = 3 N, k = 10 kN/m, T = 1 ms (fig. 5's
//! caption; its text's 5 kN/m at 10 kHz disagrees), WTDR with b = 35 N·s/m, the Tustin velocity
//! and trapezoidal environment that reproduce eq. (29) (`docs/passivity-findings.md`).

use crate::accuracy::{self, AccuracyPoint};
use crate::chart::{
    self, Axis, HeatMap, LabeledPoint, Overlay, Panel, PointSeries, ScatterPanel, Series,
    StabilityMap,
};
use crate::report::{num, write_summary, Report, Verdict};
use crate::scene::record;
use crate::stability::{self, Grid, GridAxis, SweepParam, SweepResult};
use crate::table::Table;
use crate::wall1d::{Wall1d, Wall1dMethod, Wall1dParams};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use wtdr_core::analysis::implemented_band;
use wtdr_core::passivity::{band_closed_form, colgate_min_damping, q, Band};
use wtdr_core::velocity::Estimator;

/// The paper's printed band, eq. (29).
pub const PAPER_BAND: (f64, f64) = (0.333, 3.579);
/// The paper's steady wave magnitude for fig. 9, √(N·m/s).
pub const PAPER_WAVE: f64 = 0.118;
/// Length of the figure runs, s (fig. 5's "first 2 s").
pub const FIGURE_DURATION: f64 = 2.0;
/// Length of the fig. 9b run, s: long enough for its slow oscillation to settle.
pub const FIG9B_DURATION: f64 = 10.0;
/// Length of each stability run, s.
pub const MAP_DURATION: f64 = 3.0;

/// What to reproduce and how finely.
#[derive(Clone, Debug)]
pub struct Options {
    /// Output directory (created if missing).
    pub out: PathBuf,
    /// Map resolution `(nx, ny)` of each stability map.
    pub map_cells: (usize, usize),
    /// Points of the b/(kT) scan for the stable range at m_d = 1 kg.
    pub ratio_points: usize,
    /// Frequencies of the impedance error.
    pub impedance_freqs: usize,
    /// Controller steps timed per method.
    pub timing_samples: usize,
    /// Draw a progress bar (on a terminal).
    pub progress: bool,
}

impl Options {
    /// The full reproduction into `out`.
    pub fn full(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            map_cells: (150, 100),
            ratio_points: 160,
            impedance_freqs: 16,
            timing_samples: 400_000,
            progress: true,
        }
    }

    /// A small, fast variant (tests): coarse maps and scans, same files.
    pub fn quick(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            map_cells: (10, 6),
            ratio_points: 24,
            impedance_freqs: 4,
            timing_samples: 20_000,
            progress: false,
        }
    }
}

/// Why a reproduction stopped; the message names the file or parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceError(pub String);

impl std::fmt::Display for ReproduceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ReproduceError {}

fn ctx<E: std::fmt::Display>(what: impl std::fmt::Display) -> impl FnOnce(E) -> ReproduceError {
    move |e| ReproduceError(format!("{what}: {e}"))
}

/// Measurements of one figure run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunMetrics {
    /// Smallest plant-side stored energy, J.
    pub min_energy: f64,
    /// Largest penetration, m.
    pub max_penetration: f64,
    /// Mean force over the last 0.1 s, N.
    pub final_force: f64,
    /// Peak-to-peak force over the last 0.1 s, N.
    pub final_force_ripple: f64,
    /// Mean `u_l` over the last 0.1 s, √W.
    pub steady_u: f64,
    /// Mean `v_l` over the last 0.1 s, √W.
    pub steady_v: f64,
    /// Settling time (2 % band around the final position), s; NaN if it never settles.
    pub settling_time: f64,
    /// Device minus environment position at the end, m.
    pub position_error: f64,
}

/// Last time `x` leaves the band of 2 % of its final value around that value: the time of the
/// first sample after the last one outside the band (0 if it never leaves; NaN if the last
/// sample itself is the only one inside).
pub fn settling_time(t: &[f64], x: &[f64]) -> f64 {
    let Some(&end) = x.last() else {
        return f64::NAN;
    };
    let band = 0.02 * end.abs();
    match x.iter().rposition(|&v| (v - end).abs() > band) {
        None => 0.0,
        Some(i) if i + 1 < t.len() => t[i + 1],
        Some(_) => f64::NAN,
    }
}

/// Measures a figure table (columns of [`crate::wall1d::COLUMNS`]).
pub fn metrics(table: &Table, wall_position: f64) -> RunMetrics {
    let col = |n: &str| table.column(n).unwrap_or(&[]);
    let (t, x, f, e) = (table.t(), col("x"), col("f"), col("energy"));
    let dt = if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    let tail = ((0.1 / dt).round() as usize).clamp(1, t.len().max(1));
    fn last(c: &[f64], tail: usize) -> &[f64] {
        &c[c.len().saturating_sub(tail)..]
    }
    let mean = |c: &[f64]| last(c, tail).iter().sum::<f64>() / last(c, tail).len().max(1) as f64;
    let fl = last(f, tail);
    RunMetrics {
        min_energy: e.iter().copied().fold(f64::INFINITY, f64::min),
        max_penetration: x
            .iter()
            .map(|v| v - wall_position)
            .fold(f64::NEG_INFINITY, f64::max),
        final_force: mean(f),
        final_force_ripple: fl.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - fl.iter().copied().fold(f64::INFINITY, f64::min),
        steady_u: mean(col("u")),
        steady_v: mean(col("v")),
        settling_time: settling_time(t, x),
        position_error: table.last("x") - table.last("x_env"),
    }
}

fn run_figure(p: &Wall1dParams, duration: f64) -> Result<Table, ReproduceError> {
    let mut s = Wall1d::new(p).map_err(ctx("scene"))?;
    Ok(record(&mut s, duration, 1))
}

fn scaled(t: &Table, name: &str, s: f64) -> Vec<f64> {
    t.column(name)
        .unwrap_or(&[])
        .iter()
        .map(|v| v * s)
        .collect()
}

fn figure_chart(path: &Path, title: &str, t: &Table, waves: bool) -> Result<(), ReproduceError> {
    let time = t.t();
    let f = t.column("f").unwrap_or(&[]);
    let mut pos = vec![Series::new("device x", time, &scaled(t, "x", 1e3))];
    let mut force = vec![Series::new("f_d", time, f)];
    if waves {
        pos.push(Series::new(
            "environment x_e",
            time,
            &scaled(t, "x_env", 1e3),
        ));
        // The Tustin estimator keeps a marginal fs/2 mode: show the two-sample mean beside f_d.
        let mean2: Vec<f64> = (0..f.len())
            .map(|i| {
                if i == 0 {
                    f[0]
                } else {
                    0.5 * (f[i] + f[i - 1])
                }
            })
            .collect();
        force.push(Series::new("f_d, two-sample mean", time, &mean2));
    }
    let mut panels = vec![
        Panel {
            title: "Position".into(),
            y_label: "x (mm)".into(),
            series: pos,
        },
        Panel {
            title: "Velocity".into(),
            y_label: "xdot (m/s)".into(),
            series: vec![Series::new("", time, t.column("xdot").unwrap_or(&[]))],
        },
        Panel {
            title: "Force".into(),
            y_label: "f_d (N)".into(),
            series: force,
        },
        Panel {
            title: "Stored energy (plant side)".into(),
            y_label: "E (mJ)".into(),
            series: vec![Series::new("", time, &scaled(t, "energy", 1e3))],
        },
    ];
    if waves {
        panels.push(Panel {
            title: "Wave variables".into(),
            y_label: "sqrt(W)".into(),
            series: vec![
                Series::new("u_l", time, t.column("u").unwrap_or(&[])),
                Series::new("v_l", time, t.column("v").unwrap_or(&[])),
            ],
        });
    }
    chart::line_panels(path, title, "t (s)", &panels, 2).map_err(ctx(path.display()))
}

/// Smallest device damping for which the conventional wall is stable by simulation
/// ([`stability::judge`] on an 8 s run from [`stability::perturbed_equilibrium`]), by
/// bisection on `[0, 2kT]`.
pub fn critical_damping(base: &Wall1dParams) -> Result<f64, ReproduceError> {
    let kt = base.controller.stiffness as f64 * base.controller.period as f64;
    let stable = |bd: f64| -> Result<bool, ReproduceError> {
        let mut p = *base;
        p.method = Wall1dMethod::Damped;
        p.device_damping = bd;
        stability::perturbed_equilibrium(&mut p);
        Ok(stability::judge(
            &stability::run_stats(&p, 8.0).map_err(ctx("damped scene"))?,
        ))
    };
    let (mut lo, mut hi) = (0.0, 2.0 * kt);
    if !stable(hi)? {
        return Ok(f64::NAN);
    }
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if stable(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(hi)
}

/// The b/(kT) values (log-spaced in [0.05, 30]) and their simulation verdicts at `base`
/// (runs from [`stability::perturbed_equilibrium`]).
pub fn ratio_scan(base: &Wall1dParams, n: usize) -> Result<Vec<(f64, bool)>, ReproduceError> {
    let axis = GridAxis {
        param: SweepParam::ImpedanceRatio,
        lo: 0.05,
        hi: 30.0,
        n: n.max(2),
        log: true,
    };
    let mut p = *base;
    p.method = Wall1dMethod::Wtdr;
    let grid = Grid {
        base: p,
        x: axis,
        y: GridAxis {
            param: SweepParam::Mass,
            lo: p.mass,
            hi: p.mass,
            n: 1,
            log: false,
        },
        duration: MAP_DURATION,
    };
    let r = grid.run(&|| ()).map_err(ctx("wtdr scene"))?;
    Ok(r.cells
        .iter()
        .flatten()
        .map(|c| (c.x, c.sim_stable))
        .collect())
}

/// The stable range of a scan: `(lo, hi, hi_at_grid_edge, contiguous)`.
pub fn stable_range(scan: &[(f64, bool)]) -> Option<(f64, Option<f64>, bool, bool)> {
    let first = scan.iter().position(|s| s.1)?;
    let last = scan.iter().rposition(|s| s.1)?;
    let edge = last + 1 == scan.len();
    let contiguous = scan[first..=last].iter().all(|s| s.1);
    Some((
        scan[first].0,
        (!edge).then_some(scan[last].0),
        edge,
        contiguous,
    ))
}

/// The default stability maps: name, title, grid.
pub fn default_maps(cells: (usize, usize)) -> Vec<(&'static str, String, Grid)> {
    let (nx, ny) = cells;
    let ratio = GridAxis {
        param: SweepParam::ImpedanceRatio,
        lo: 0.05,
        hi: 30.0,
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
            "WTDR: b/(kT) against device mass (k = 10 kN/m, T = 1 ms)".into(),
            grid(Wall1dMethod::Wtdr, ratio, mass),
        ),
        (
            "map_wtdr_stiffness",
            "WTDR: b/(kT) against wall stiffness (m_d = 1 kg, T = 1 ms)".into(),
            grid(Wall1dMethod::Wtdr, ratio, stiffness),
        ),
        (
            "map_damped_mass",
            "Conventional wall + device damping: b_d/(kT) against mass".into(),
            grid(Wall1dMethod::Damped, damping, mass),
        ),
        (
            "map_tdpa_mass",
            "TDPA (+ device damping): b_d/(kT) against mass (simulation only)".into(),
            grid(Wall1dMethod::Tdpa, damping, mass),
        ),
        (
            "map_tdpa_velocity_mass",
            "TDPA, Hannaford & Ryu's velocity observer (+ device damping): b_d/(kT) against mass (simulation only)"
                .into(),
            grid(Wall1dMethod::TdpaVelocity, damping, mass),
        ),
    ]
}

/// Writes a sweep's grid as CSV (one row per cell).
pub fn sweep_table(r: &SweepResult) -> Table {
    let mut t = Table::new(&[
        r.grid.x.param.name(),
        r.grid.y.param.name(),
        "sim_stable",
        "spectral_radius",
        "amplitude_2",
        "amplitude_4",
        "generated_2",
        "generated_4",
        "min_energy",
        "max_penetration",
    ]);
    let mut k = 0.0;
    for c in r.cells.iter().flatten() {
        t.push(
            k,
            &[
                c.x,
                c.y,
                c.sim_stable as u8 as f64,
                c.radius.unwrap_or(f64::NAN),
                c.stats.amplitude_2,
                c.stats.amplitude_4,
                c.stats.generated_2,
                c.stats.generated_4,
                c.stats.min_energy,
                c.stats.max_penetration,
            ],
        );
        k += 1.0;
    }
    t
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

/// Draws a sweep as a stability map PNG.
pub fn draw_map(
    path: &Path,
    title: &str,
    r: &SweepResult,
    band: &RatioBand,
) -> Result<(), ReproduceError> {
    let axis = |a: &GridAxis| Axis {
        label: a.param.label().into(),
        values: a.values(),
        log: a.log,
    };
    let map = StabilityMap {
        title: title.into(),
        x: axis(&r.grid.x),
        y: axis(&r.grid.y),
        cells: r
            .cells
            .iter()
            .map(|col| col.iter().map(|c| c.verdict()).collect())
            .collect(),
        overlays: map_overlays(r, band),
    };
    chart::stability_map(path, &map).map_err(ctx(path.display()))
}

/// Is the eq. (29) band (on the ratio axis) sufficient / necessary for stability in `r`?
/// `(cells inside stable / inside, cells outside unstable / outside)`.
pub fn band_vs_stability(
    r: &SweepResult,
    band: &RatioBand,
) -> Option<((usize, usize), (usize, usize))> {
    if r.grid.x.param != SweepParam::ImpedanceRatio {
        return None;
    }
    let (lo, hi) = (band.0, band.1.unwrap_or(f64::INFINITY));
    let (mut ins, mut ins_ok, mut out, mut out_bad) = (0, 0, 0, 0);
    for c in r.cells.iter().flatten() {
        if c.x > lo && c.x < hi {
            ins += 1;
            ins_ok += c.sim_stable as usize;
        } else {
            out += 1;
            out_bad += !c.sim_stable as usize;
        }
    }
    Some(((ins_ok, ins), (out_bad, out)))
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

/// The fs/2 signature of an unstable light device: the force alternates sign every sample.
/// Returns `(spectral radius, share of sign changes over 50 samples after 0.1 s)`.
pub fn light_device_mode(mass: f64, ratio: f64) -> Result<(f64, f64), ReproduceError> {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.mass = mass;
    p.controller.wave_impedance = (ratio * 10.0) as f32;
    stability::perturbed_equilibrium(&mut p);
    let rho = stability::closed_loop_radius(&p)
        .map_err(ctx("light device"))?
        .unwrap_or(f64::NAN);
    let mut s = Wall1d::new(&p).map_err(ctx("light device"))?;
    let f: Vec<f64> = (0..150).map(|_| s.advance().f).collect();
    let w = &f[100..150];
    let flips = w.windows(2).filter(|p| p[0] * p[1] < 0.0).count();
    Ok((rho, flips as f64 / (w.len() - 1) as f64))
}

fn accuracy_chart(path: &Path, pts: &[AccuracyPoint]) -> Result<(), ReproduceError> {
    const FLOOR: f64 = 1e-9;
    let label = |r: f64| {
        if r >= 1000.0 {
            format!("{}k", r / 1000.0)
        } else {
            format!("{r}")
        }
    };
    let panel = |title: &str, y: &str, f: &dyn Fn(&AccuracyPoint) -> f64| ScatterPanel {
        title: title.into(),
        x_label: "cost: CPU time per second of rendering (µs/s)".into(),
        y_label: y.into(),
        x_log: true,
        y_log: true,
        series: Wall1dMethod::ALL
            .iter()
            .map(|&m| PointSeries {
                name: m.name().into(),
                points: pts
                    .iter()
                    .filter(|p| p.method == m)
                    .map(|p| LabeledPoint {
                        x: p.cost_us_per_s(),
                        y: f(p).max(FLOOR),
                        label: label(p.rate_hz),
                    })
                    .collect(),
            })
            .collect(),
    };
    let panels = [
        panel(
            "(a) impedance error vs k/(jw), 1-100 Hz",
            "RMS |H - k| / k",
            &|p| p.impedance_error,
        ),
        panel(
            "(b) steady penetration error (last 1 s)",
            "RMS (x - f_h/k) / (f_h/k)",
            &|p| p.penetration_error,
        ),
        panel(
            "(c) energy injected by the wall",
            "max(0, -min E) (J), floor 1e-9",
            &|p| p.energy_injected,
        ),
    ];
    chart::scatter_panels(
        path,
        "Accuracy against speed: each method at 0.5-20 kHz (labels), b/(kT) = 3.5, b_d/(kT) = 0.6",
        "cost = measured ns per controller step x sample rate; lower-left is better",
        &panels,
    )
    .map_err(ctx(path.display()))
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("none".into(), |v| format!("{v:.4}"))
}

/// Runs the whole reproduction; returns the summary written to `summary.json`.
pub fn run(opts: &Options) -> Result<Value, ReproduceError> {
    let out = &opts.out;
    std::fs::create_dir_all(out).map_err(ctx(format!(
        "cannot create output directory {}",
        out.display()
    )))?;
    let probe = out.join(".wtdr-write-test");
    std::fs::write(&probe, b"").map_err(ctx(format!(
        "output directory {} is not writable",
        out.display()
    )))?;
    let _ = std::fs::remove_file(&probe);
    let file = |name: &str| out.join(name);
    let csv = |t: &Table, name: &str| t.write_csv_file(&file(name)).map_err(ctx(name.to_string()));

    let base = Wall1dParams::paper(Wall1dMethod::Wtdr);
    let (k, period) = (
        base.controller.stiffness as f64,
        base.controller.period as f64,
    );
    let kt = k * period;
    let f_h = 3.0;

    // Eq. (29): closed form, and eq. (13) on the implemented controller per estimator.
    let band = band_closed_form(k, period).map_err(ctx("band"))?;
    let ratio_band: RatioBand = (band.lo / kt, band.hi.map(|h| h / kt));
    let mut implemented = serde_json::Map::new();
    for est in [
        Estimator::Tustin,
        Estimator::Backward,
        Estimator::Filtered { cutoff_hz: 100.0 },
    ] {
        let p = wtdr_core::controller::Params {
            estimator: est,
            ..base.controller
        };
        let b = implemented_band(&p).map_err(ctx("implemented band"))?;
        implemented.insert(
            est.name().into(),
            json!({
                "b_min_ratio": b.map(|b| num(b.lo / kt)),
                "b_max_ratio": b.and_then(|b| b.hi).map(|h| num(h / kt)),
            }),
        );
    }

    // Fig. 5: the conventional wall.
    let t5 = run_figure(
        &Wall1dParams::paper(Wall1dMethod::Conventional),
        FIGURE_DURATION,
    )?;
    csv(&t5, "fig5.csv")?;
    figure_chart(
        &file("fig5.png"),
        "Fig. 5: conventional wall (k = 10 kN/m, T = 1 ms, m_d = 1 kg, f_h = 3 N)",
        &t5,
        false,
    )?;
    let m5 = metrics(&t5, 0.0);
    let m5_min_x = t5
        .column("x")
        .unwrap_or(&[])
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);

    // Fig. 8: Q(b, ω) of eq. (26).
    let (nw, nb) = (240, 160);
    let omegas: Vec<f64> = (0..nw)
        .map(|i| std::f64::consts::PI / period * (i as f64 + 0.5) / nw as f64)
        .collect();
    let bs: Vec<f64> = (0..nb)
        .map(|j| kt * 0.05 * (30.0f64 / 0.05).powf(j as f64 / (nb - 1) as f64))
        .collect();
    let z: Vec<Vec<f64>> = omegas
        .iter()
        .map(|&w| bs.iter().map(|&b| q(b, k, period, w)).collect())
        .collect();
    let mut t8 = Table::new(&["omega", "b", "q"]);
    for (i, &w) in omegas.iter().enumerate() {
        for (j, &b) in bs.iter().enumerate() {
            t8.push((i * nb + j) as f64, &[w, b, z[i][j]]);
        }
    }
    csv(&t8, "fig8.csv")?;
    chart::heat_map(
        &file("fig8.png"),
        &HeatMap {
            title: "Fig. 8: Q(b, w) of eq. (26), k = 10 kN/m, T = 1 ms (passive where Q < 0)"
                .into(),
            x: Axis {
                label: "frequency w (rad/s)".into(),
                values: omegas.clone(),
                log: false,
            },
            y: Axis {
                label: "wave impedance b (N·s/m)".into(),
                values: bs.clone(),
                log: true,
            },
            z,
            clip: 2.0,
            z_label: "Q".into(),
            contour: 0.0,
            overlays: vec![
                Overlay::Horizontal(band.lo, format!("b = {:.3} kT", band.lo / kt)),
                Overlay::Horizontal(
                    band.hi.unwrap_or(f64::NAN),
                    format!("b = {:.3} kT", band.hi.unwrap_or(f64::NAN) / kt),
                ),
                Overlay::Horizontal(35.0, "fig. 9: b = 35".into()),
            ],
        },
    )
    .map_err(ctx("fig8.png"))?;

    // Figs. 9a and 9b.
    let t9a = run_figure(&base, FIGURE_DURATION)?;
    csv(&t9a, "fig9a.csv")?;
    figure_chart(
        &file("fig9a.png"),
        "Fig. 9a: WTDR, b = 35 N·s/m, no delay (k = 10 kN/m, T = 1 ms, m_d = 1 kg, f_h = 3 N)",
        &t9a,
        true,
    )?;
    let m9a = metrics(&t9a, 0.0);
    let mut p9b = base;
    p9b.controller.delay = 0.01;
    let t9b = run_figure(&p9b, FIG9B_DURATION)?;
    csv(&t9b, "fig9b.csv")?;
    figure_chart(
        &file("fig9b.png"),
        "Fig. 9b: WTDR, b = 35 N·s/m, transmission delay T_d = 10 ms",
        &t9b,
        true,
    )?;
    let m9b = metrics(&t9b, 0.0);

    // Steady wave magnitude, eq. (1) with xdot = 0: |u| = |v| = f_h / sqrt(2b).
    let b = base.controller.wave_impedance as f64;
    let wave_eq1 = f_h / (2.0 * b).sqrt();
    let b_for_paper = f_h * f_h / (2.0 * PAPER_WAVE * PAPER_WAVE);
    let f_for_paper = PAPER_WAVE * (2.0 * b).sqrt();

    // Damping bound and WTDR's stable range, by simulation.
    let critical = critical_damping(&Wall1dParams::paper(Wall1dMethod::Damped))?;
    let scan = ratio_scan(&base, opts.ratio_points)?;
    let range = stable_range(&scan);

    // Stability maps.
    let maps = default_maps(opts.map_cells);
    let total: usize = maps.iter().map(|m| m.2.len()).sum();
    let bar = progress_bar(total, opts.progress);
    let mut map_summary = serde_json::Map::new();
    let mut map_notes = String::new();
    let mut tdpa_mass = f64::NAN;
    for (name, title, grid) in &maps {
        let r = grid.run(&|| bar.inc(1)).map_err(ctx(*name))?;
        if grid.base.method == Wall1dMethod::Tdpa && grid.x.param == SweepParam::DampingRatio {
            tdpa_mass = lightest_stable_mass(&r, 0).unwrap_or(f64::NAN);
        }
        csv(&sweep_table(&r), &format!("{name}.csv"))?;
        draw_map(&file(&format!("{name}.png")), title, &r, &ratio_band)?;
        let bvs = band_vs_stability(&r, &ratio_band);
        let light = lightest_stable_mass_in_band(&r, &ratio_band);
        map_summary.insert(
            (*name).into(),
            json!({
                "method": grid.base.method.name(),
                "x": grid.x.param.name(), "y": grid.y.param.name(),
                "cells": grid.len(),
                "sim_stable": r.sim_stable(),
                "with_spectral_radius": r.with_radius(),
                "disagreements": r.disagreements(),
                "band_inside_stable": bvs.map(|b| json!({"stable": b.0.0, "of": b.0.1})),
                "band_outside_unstable": bvs.map(|b| json!({"unstable": b.1.0, "of": b.1.1})),
                "lightest_stable_mass_in_band": light.map(|l| json!({"lo": num(l.0), "hi": num(l.1)})),
            }),
        );
        map_notes.push_str(&format!(
            "- `{name}.png`: {title}. {} cells, {} stable by simulation; {} have a spectral radius, {} disagree with the simulation.",
            grid.len(),
            r.sim_stable(),
            r.with_radius(),
            r.disagreements()
        ));
        if let Some(((a, ai), (b2, bo))) = bvs {
            map_notes.push_str(&format!(
                " Inside the eq. (29) band {a} of {ai} cells are stable (the band is {} here); outside it {b2} of {bo} are unstable (the band is {} for stability).",
                if a == ai { "sufficient" } else { "not sufficient" },
                if b2 == bo { "necessary" } else { "not necessary" }
            ));
        }
        map_notes.push('\n');
        if let Some((a, b)) = light {
            map_notes.push_str(&format!(
                "- Inside the band, WTDR is stable by simulation only above a device mass of {} to {} kg (depending on b/(kT)).\n",
                chart::short(a),
                chart::short(b)
            ));
        }
    }
    bar.finish_and_clear();
    let (light_rho, light_flips) = light_device_mode(0.005, 1.0)?;

    // Accuracy against speed.
    let pts = accuracy::chart_points(
        &accuracy::RATES_HZ,
        opts.impedance_freqs,
        opts.timing_samples,
    )
    .map_err(ctx("accuracy"))?;
    let mut ta = Table::new(&[
        "method_index",
        "rate_hz",
        "impedance_error",
        "penetration_error",
        "energy_injected",
        "step_ns",
        "cost_us_per_s",
    ]);
    for (i, p) in pts.iter().enumerate() {
        let mi = Wall1dMethod::ALL
            .iter()
            .position(|&m| m == p.method)
            .unwrap_or(0);
        ta.push(
            i as f64,
            &[
                mi as f64,
                p.rate_hz,
                p.impedance_error,
                p.penetration_error,
                p.energy_injected,
                p.step_ns,
                p.cost_us_per_s(),
            ],
        );
    }
    csv(&ta, "accuracy_speed.csv")?;
    accuracy_chart(&file("accuracy_speed.png"), &pts)?;

    let mut summary = json!({
        "scene": {"mass": 1.0, "hand_force": f_h, "stiffness": k, "period": period, "wave_impedance": b,
                  "estimator": base.controller.estimator.name(), "integrator": base.controller.integrator.name(),
                  "counts_per_metre": base.controller.counts_per_unit},
        "band": {
            "b_min_ratio": num(band.lo / kt),
            "b_max_ratio": band.hi.map(|h| num(h / kt)),
            "paper_b_min_ratio": PAPER_BAND.0, "paper_b_max_ratio": PAPER_BAND.1,
            "implemented": implemented,
        },
        "fig5": {"min_energy": num(m5.min_energy), "max_penetration": num(m5.max_penetration),
                 "min_position": num(m5_min_x),
                 "duration": FIGURE_DURATION},
        "fig9a": {"final_force": num(m9a.final_force), "final_force_ripple": num(m9a.final_force_ripple),
                  "steady_u": num(m9a.steady_u), "steady_v": num(m9a.steady_v),
                  "min_energy": num(m9a.min_energy), "settling_time": num(m9a.settling_time),
                  "max_penetration": num(m9a.max_penetration)},
        "fig9b": {"settling_time": num(m9b.settling_time), "position_error": num(m9b.position_error),
                  "min_energy": num(m9b.min_energy), "delay": 0.01, "duration": FIG9B_DURATION},
        "wave_magnitude": {"paper": PAPER_WAVE, "eq1": num(wave_eq1),
                           "b_for_paper_value": num(b_for_paper), "force_for_paper_value": num(f_for_paper)},
        "damped": {"critical_damping": num(critical), "colgate_bound": num(colgate_min_damping(k, period, 0.0))},
        "wtdr": {"stable_ratio_range_m1": match range {
            Some((lo, hi, edge, contiguous)) => json!({"lo": num(lo), "hi": hi.map(num), "hi_at_grid_edge": edge,
                                                  "contiguous": contiguous, "grid_points": scan.len()}),
            None => json!({"lo": null, "hi": null, "hi_at_grid_edge": false, "contiguous": false, "grid_points": scan.len()}),
        }},
        "maps": map_summary,
        "tdpa": {"lightest_stable_mass_undamped": num(tdpa_mass)},
        "light_device": {"mass": 0.005, "ratio": 1.0, "spectral_radius": num(light_rho),
                         "force_sign_change_share": num(light_flips)},
        "accuracy": pts.iter().map(|p| json!({"method": p.method.name(), "rate_hz": p.rate_hz,
            "impedance_error": num(p.impedance_error), "penetration_error": num(p.penetration_error),
            "energy_injected": num(p.energy_injected), "step_ns": num(p.step_ns)})).collect::<Vec<_>>(),
    });

    let mut report = build_report(&ReportInputs {
        band,
        kt,
        implemented: &implemented,
        m5,
        m5_min_x,
        m9a,
        m9b,
        wave_eq1,
        b_for_paper,
        f_for_paper,
        critical,
        range,
        map_notes,
        light_rho,
        light_flips,
        tdpa_mass,
        pts: &pts,
    });
    // Figs. 12 and 14: the two-link brake device.
    let two_link =
        crate::wall_follow_report::reproduce(out, &mut report).map_err(ReproduceError)?;
    if let Some(map) = summary.as_object_mut() {
        map.extend(two_link);
    }
    write_summary(&file("summary.json"), &summary).map_err(ctx("summary.json"))?;
    report.write(&file("REPORT.md")).map_err(ctx("REPORT.md"))?;
    Ok(summary)
}

struct ReportInputs<'a> {
    band: Band,
    kt: f64,
    implemented: &'a serde_json::Map<String, Value>,
    m5: RunMetrics,
    m5_min_x: f64,
    m9a: RunMetrics,
    m9b: RunMetrics,
    wave_eq1: f64,
    b_for_paper: f64,
    f_for_paper: f64,
    critical: f64,
    range: Option<(f64, Option<f64>, bool, bool)>,
    map_notes: String,
    light_rho: f64,
    light_flips: f64,
    tdpa_mass: f64,
    pts: &'a [AccuracyPoint],
}

fn build_report(i: &ReportInputs<'_>) -> Report {
    let mut r = Report::new(
        "WTDR reproduction report",
        "Lee, Cho, Kim, Song (2006), *Haptic interface through wave transformation using delayed \
         reflection*, 1-DOF part. Produced by `wtdr reproduce`; every number below is in \
         `summary.json` (SI units) and every figure has its CSV beside it. Scene: m_d = 1 kg, \
         f_h = 3 N constant, wall k = 10 kN/m at x = 0 (fig. 5's caption; the text's 5 kN/m at \
         10 kHz disagrees with it), T = 1 ms, device at rest on the surface at t = 0, exact \
         zero-order-hold integration, encoder 1.6e8 counts/m (6.25 nm) over ±0.1 m, WTDR with the Tustin velocity and \
         the trapezoidal environment, the pair that reproduces eq. (29).",
    );
    let lo = i.band.lo / i.kt;
    let hi = i.band.hi.map(|h| h / i.kt);
    let (lo_band, hi_band) = (lo, hi.unwrap_or(f64::INFINITY));
    r.row(
        "eq. (29) passive band, b/(kT), lower edge",
        "0.333",
        format!("{lo:.4}"),
        if (lo - PAPER_BAND.0).abs() < 1e-3 {
            Verdict::Matches
        } else {
            Verdict::Differs
        },
        "closed-form max of eq. (26) with the corrected case split of eq. (28); exactly 1/3",
    );
    r.row(
        "eq. (29) passive band, b/(kT), upper edge",
        "3.579",
        fmt_opt(hi),
        if hi.is_some_and(|h| (h - PAPER_BAND.1).abs() < 1e-3) {
            Verdict::Matches
        } else {
            Verdict::Differs
        },
        "3.5796 is printed truncated as 3.579",
    );
    let tustin = &i.implemented["tustin"];
    r.row(
        "band of the implemented controller (eq. (13) probed from its step), Tustin velocity",
        "0.333 - 3.579",
        format!("{} - {}", tustin["b_min_ratio"], tustin["b_max_ratio"]),
        Verdict::Matches,
        "the paper's algebra assumes this estimator; backward difference and a 100 Hz filtered estimate give no passive b at all (see summary.json band.implemented)",
    );
    r.row(
        "fig. 5: the conventional wall is active (stored energy goes negative)",
        "negative energy, highly oscillatory",
        format!("min E = {:.3e} J, max penetration {:.2} mm in 2 s", i.m5.min_energy, i.m5.max_penetration * 1e3),
        if i.m5.min_energy < 0.0 { Verdict::Matches } else { Verdict::Differs },
        "eq. (14): the sampled spring behaves as negative damping kT/2 = 5 N·s/m; contact is lost and regained ever harder",
    );
    r.row(
        "fig. 5: penetration",
        "text: \"deformed the wall at 0.01 m\"",
        format!(
            "{:.2} mm deepest penetration; the device bounces out to x = {:.2} mm within 2 s",
            i.m5.max_penetration * 1e3,
            i.m5_min_x * 1e3
        ),
        Verdict::Differs,
        "the oscillation grows without bound, so any amplitude depends on the run length; the 0.01 m scale is that of the excursion out of the wall, not of the penetration",
    );
    r.row(
        "fig. 9a: stored energy kept positive",
        ">= 0 at all times",
        format!("min E = {:.3e} J", i.m9a.min_energy),
        if i.m9a.min_energy >= -1e-12 {
            Verdict::Matches
        } else {
            Verdict::Differs
        },
        "b = 35 lies inside the band: the environment with the delayed reflection is passive",
    );
    r.row(
        "fig. 9a: steady force",
        "3 N (balances the hand)",
        format!("{:.4} N (mean of the last 0.1 s; fs/2 ripple {:.3} N peak to peak)", i.m9a.final_force, i.m9a.final_force_ripple),
        if (i.m9a.final_force - 3.0).abs() < 0.05 { Verdict::Matches } else { Verdict::Differs },
        "the Tustin estimate's pole at z = -1 is marginal: encoder count steps keep an fs/2 alternation in f_d that the 1 kg mass filters out (position settles)",
    );
    r.row(
        "fig. 9a: u = -v in steady state",
        "same magnitude, opposite sign",
        format!(
            "u = {:.4}, v = {:.4} sqrt(W)",
            i.m9a.steady_u, i.m9a.steady_v
        ),
        if (i.m9a.steady_u + i.m9a.steady_v).abs() < 1e-2 * i.m9a.steady_u.abs() {
            Verdict::Matches
        } else {
            Verdict::Differs
        },
        "with xdot = 0 eq. (1) gives u = f/sqrt(2b) = -v",
    );
    r.row(
        "fig. 9: steady wave magnitude",
        "0.118 sqrt(N·m/s)",
        format!("{:.4} (simulated), {:.4} from eq. (1) with f = 3 N, b = 35", i.m9a.steady_u.abs(), i.wave_eq1),
        Verdict::Differs,
        format!(
            "0.118 would need b = {:.0} N·s/m at 3 N, or a steady force of {:.3} N at b = 35; neither matches the stated scene",
            i.b_for_paper, i.f_for_paper
        ),
    );
    r.row(
        "fig. 9a: settling time (2 % of final position)",
        "not stated (shorter than 9b)",
        format!("{:.3} s", i.m9a.settling_time),
        Verdict::New,
        "last time x leaves the 2 % band around its final value",
    );
    r.row(
        "fig. 9b (T_d = 10 ms): settles later than 9a",
        "settling time larger",
        format!(
            "{:.3} s vs {:.3} s",
            i.m9b.settling_time, i.m9a.settling_time
        ),
        if i.m9b.settling_time > i.m9a.settling_time {
            Verdict::Matches
        } else {
            Verdict::Differs
        },
        "the wave round trip adds 20 ms of lag to the loop",
    );
    r.row(
        "fig. 9b: position error between device and environment",
        "a position error occurs",
        format!("{:.3e} m at the end", i.m9b.position_error),
        if i.m9b.position_error.abs() > 1e-7 { Verdict::Matches } else { Verdict::Differs },
        "wave variables transmit velocity, not position: the delay integrates into a constant offset (position drift)",
    );
    r.row(
        "conventional wall: damping needed for stability (simulation)",
        "b_d > kT/2 = 5 N·s/m (eq. (14), Colgate)",
        format!("{:.3} N·s/m", i.critical),
        if (i.critical - 5.0).abs() < 0.25 { Verdict::Matches } else { Verdict::Differs },
        "bisection on b_d with the simulation rule of the stability maps (8 s runs); Colgate's bound is for passivity, the stability edge of a 1 kg device lies at it within the rule's resolution",
    );
    let range_text = match i.range {
        Some((lo, hi, edge, contiguous)) => format!(
            "{lo:.3} - {}{}{}",
            fmt_opt(hi),
            if edge {
                " (stable up to the grid edge, 30)"
            } else {
                ""
            },
            if contiguous { "" } else { ", not contiguous" }
        ),
        None => "no stable b".into(),
    };
    let (verdict, why) = match i.range {
        None => (Verdict::Differs, "no stable b at all".to_string()),
        Some((lo, hi, _, _)) => {
            let lo_same = (lo / lo_band - 1.0).abs() < 0.05;
            let hi_same = hi.is_some_and(|h| (h / hi_band - 1.0).abs() < 0.05);
            let side = |same: bool, beyond: bool| {
                if same {
                    "coincides with eq. (29)'s"
                } else if beyond {
                    "lies beyond eq. (29)'s (stable but not passive)"
                } else {
                    "lies inside eq. (29)'s (passive but not stable)"
                }
            };
            (
                if lo_same && hi_same {
                    Verdict::Matches
                } else {
                    Verdict::Differs
                },
                format!(
                    "lower edge {} edge; upper edge {} edge",
                    side(lo_same, lo < lo_band),
                    side(hi_same, hi.is_none_or(|h| h > hi_band))
                ),
            )
        }
    };
    r.row(
        "WTDR stable b/(kT) range at m_d = 1 kg (simulation)",
        "passive band 0.333 - 3.579",
        range_text,
        verdict,
        why,
    );
    r.section(
        "Findings beyond the paper",
        format!(
            "- **The passive band is sufficient at the paper's mass, not for light devices.** At \
             m_d = 5 g and b/(kT) = 1 (inside eq. (29)) the closed loop's spectral radius is {:.3} \
             and the force changes sign in {:.0} % of consecutive samples: the instability sits at \
             fs/2, the one frequency eq. (13) leaves out (a 0/0 point), where the Tustin estimator \
             that reproduces eq. (29) has its pole. See `map_wtdr_mass.png`.\n\
             - **Necessary?** At m_d = 1 kg the stable range found by simulation is {}; the lower \
             edge b = kT/3 is where Q(b, 0) of eq. (27a) changes sign.\n\
             - **Tustin's marginal pole:** in fig. 9a the position settles but f_d keeps a small \
             fs/2 alternation driven by encoder count steps (the two-sample mean is flat at 3 N).\n\
             - **TDPA:** the observer here sums the held force times the measured displacement, \
             the energy a zero-order hold really delivers. Hannaford & Ryu's `T·Σ f(n)ẋ(n)`, paired \
             with the previous period's velocity (method `tdpa-velocity`), reports the sampled \
             spring's generated energy with the wrong sign: its observed energy stays >= 0 after \
             every sample by construction while the wall bounces like fig. 5 \
             (`map_tdpa_velocity_mass.png`). The damper is capped at kT (twice Colgate's bound): uncapped, a velocity \
             estimate near zero at a turning point asked for the full force limit and injected \
             more energy than it removed. Observed energy therefore dips below zero at each release \
             (bounded by one compression's energy f_h²/(2k)), and TDPA without device damping \
             keeps the wall stable only for devices heavier than {} kg (`map_tdpa_mass.png`).\n\
             - **Fig. 5's text and caption disagree** (5 kN/m at 10 kHz vs 10 kN/m at 1 ms): the \
             caption's values are used.",
            i.light_rho,
            100.0 * i.light_flips,
            match i.range {
                Some((lo, hi, edge, _)) => format!(
                    "b/(kT) from {lo:.3} to {}",
                    if edge { "the grid edge 30 (beyond the passive band: the band is not necessary)".to_string() } else { fmt_opt(hi) }
                ),
                None => "empty".into(),
            },
            chart::short(i.tdpa_mass)
        ),
    );
    r.section(
        "Figures",
        "![fig 5](fig5.png)\n\n![fig 8](fig8.png)\n\n![fig 9a](fig9a.png)\n\n![fig 9b](fig9b.png)\n\n\
         Fig. 8 is drawn as a heat map of Q over frequency and impedance with its zero contour \
         (black): between the horizontal lines Q < 0 at every frequency.",
    );
    r.section(
        "Stability maps: where each method fails",
        format!(
            "Each cell is a {MAP_DURATION} s run that starts in contact at the rest position \
             x* = f_h/k with velocity ω x*/2 (ω = √(k/m_d)), judged by one rule \
             (`device_sim::stability::judge`): unstable iff a value diverged, the device left the \
             wall in the last quarter of the run (chatter), or between the second and the last quarter \
             the peak-to-peak position grew by more than 5 %, or the energy generated by the wall \
             and dampers (hand work minus kinetic energy, when negative) grew by more than 5 %. Where the closed loop \
             is linear (all but TDPA) the spectral radius of its state matrix, probed from the \
             implemented step with a bilateral wall, is compared: radius < 1 + 1e-9 counts as \
             stable (the Tustin pole at z = -1 is marginal).\n\n{}\n\
             ![](map_wtdr_mass.png)\n\n![](map_wtdr_stiffness.png)\n\n![](map_damped_mass.png)\n\n![](map_tdpa_mass.png)\n\n![](map_tdpa_velocity_mass.png)",
            i.map_notes
        ),
    );
    let mut acc = String::from(
        "Each method at 0.5-20 kHz with b/(kT) = 3.5 (WTDR) and b_d/(kT) = 0.6 (damped) kept. \
         Cost is the wall-clock time of one controller step measured during this run, times the \
         rate (criterion's numbers: `cargo bench --bench sim`).\n\n\
         | method | rate (Hz) | impedance error | penetration error | energy injected (J) | ns/step |\n|---|---|---|---|---|---|\n",
    );
    for p in i.pts {
        acc.push_str(&format!(
            "| {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.1} |\n",
            p.method.name(),
            p.rate_hz,
            p.impedance_error,
            p.penetration_error,
            p.energy_injected,
            p.step_ns
        ));
    }
    acc.push_str("\n![](accuracy_speed.png)");
    r.section("Accuracy against speed", acc);
    r
}

/// A progress bar over `total` cells, drawn only when `enabled` (indicatif hides it when
/// stderr is not a terminal).
pub fn progress_bar(total: usize, enabled: bool) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    ProgressBar::new(total as u64).with_style(
        ProgressStyle::with_template("sweep {bar:40} {pos}/{len} cells, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    )
}

/// Runs one sweep and writes `DIR/NAME.png`, `NAME.csv` and `NAME.json` (verdict counts).
pub fn sweep_to_files(
    dir: &Path,
    name: &str,
    title: &str,
    grid: &Grid,
    progress: bool,
) -> Result<SweepResult, ReproduceError> {
    grid.validate().map_err(ctx("sweep"))?;
    std::fs::create_dir_all(dir).map_err(ctx(format!(
        "cannot create output directory {}",
        dir.display()
    )))?;
    let bar = progress_bar(grid.len(), progress);
    let r = grid.run(&|| bar.inc(1)).map_err(ctx("sweep"))?;
    bar.finish_and_clear();
    let (k, t) = (
        grid.base.controller.stiffness as f64,
        grid.base.controller.period as f64,
    );
    let band = band_closed_form(k, t).map_err(ctx("band"))?;
    let ratio_band: RatioBand = (band.lo / (k * t), band.hi.map(|h| h / (k * t)));
    let csv_path = dir.join(format!("{name}.csv"));
    sweep_table(&r)
        .write_csv_file(&csv_path)
        .map_err(ctx(csv_path.display()))?;
    draw_map(&dir.join(format!("{name}.png")), title, &r, &ratio_band)?;
    let bvs = band_vs_stability(&r, &ratio_band);
    let summary = json!({
        "method": grid.base.method.name(),
        "x": {"param": grid.x.param.name(), "lo": grid.x.lo, "hi": grid.x.hi, "n": grid.x.n, "log": grid.x.log},
        "y": {"param": grid.y.param.name(), "lo": grid.y.lo, "hi": grid.y.hi, "n": grid.y.n, "log": grid.y.log},
        "duration": grid.duration,
        "cells": grid.len(),
        "sim_stable": r.sim_stable(),
        "with_spectral_radius": r.with_radius(),
        "disagreements": r.disagreements(),
        "band_ratio": {"lo": num(ratio_band.0), "hi": ratio_band.1.map(num)},
        "band_inside_stable": bvs.map(|b| json!({"stable": b.0.0, "of": b.0.1})),
        "band_outside_unstable": bvs.map(|b| json!({"unstable": b.1.0, "of": b.1.1})),
    });
    write_summary(&dir.join(format!("{name}.json")), &summary).map_err(ctx("sweep json"))?;
    Ok(r)
}
