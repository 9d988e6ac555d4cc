//! `wtdr reproduce`, 1-DOF part: every 1-DOF figure and number of the paper (figs. 5, 8, 9a,
//! 9b, eq. (29), the steady wave magnitude of sec. 4.2), the stability maps ([`maps`]) and
//! accuracy against speed ([`accuracy`]).
//!
//! Scenes are the paper's (DESIGN.md): m_d = 1 kg, f_h = 3 N, k = 10 kN/m, T = 1 ms (fig. 5's
//! caption; its text's 5 kN/m at 10 kHz disagrees), WTDR with b = 35 N·s/m, the Tustin velocity
//! and trapezoidal environment that reproduce eq. (29) (`docs/passivity-findings.md`).

use super::{Counter, Options, Progress};
use crate::chart::{self, Axis, HeatMap, Overlay, Panel, Series, Stroke};
use crate::error::{chart_error, model_error, write_error, Error};
use crate::markdown::{Report, Verdict};
use crate::summary::num;
use accuracy::AccuracyPoint;
use device_sim::metrics::{metrics, FigureMetrics};
use device_sim::presets::{self, Preset};
use device_sim::stability::{
    self, DisagreementSplit, Grid, GridAxis, ScanPoint, StableRange, SweepParam,
};
use device_sim::wall1d::{Wall1d, Wall1dMethod, Wall1dParams};
use device_sim::Table;
use maps::{
    default_maps, draw_map, lightest_stable_mass, lightest_stable_mass_in_band, sweep_table,
    RatioBand,
};
use serde_json::{json, Value};
use std::path::Path;
use wtdr_core::analysis::implemented_band;
use wtdr_core::passivity::{band_closed_form, colgate_min_damping, q, Band};
use wtdr_core::velocity::Estimator;

pub mod accuracy;
pub mod damping;
pub mod maps;

/// The paper's printed band, eq. (29).
pub const PAPER_BAND: (f64, f64) = (0.333, 3.579);
/// The paper's steady wave magnitude for fig. 9, √(N·m/s).
pub const PAPER_WAVE: f64 = 0.118;
/// Fig. 5's text: the wall "deformed at 0.01 m", m.
pub const PAPER_FIG5_DEFORMATION: f64 = 0.01;
/// The hand force of the paper's 1-DOF scenes, N.
pub const F_H: f64 = 3.0;
/// Device mass of the light-device finding, kg.
pub const LIGHT_MASS: f64 = 0.005;
/// b/(kT) of the light-device finding.
pub const LIGHT_RATIO: f64 = 1.0;
/// Ends of the b/(kT) scan and of the maps' ratio axis.
pub const RATIO_SCAN_LO: f64 = 0.05;
/// See [`RATIO_SCAN_LO`].
pub const RATIO_SCAN_HI: f64 = 30.0;
pub use device_sim::presets::MAP_DURATION;

/// The whole run of a figure preset, every sample kept.
fn run_figure(preset: &Preset) -> Result<Table, Error> {
    preset.record().map_err(model_error(preset.name))
}

fn scaled(t: &Table, name: &str, s: f64) -> Vec<f64> {
    t.column(name)
        .unwrap_or(&[])
        .iter()
        .map(|v| v * s)
        .collect()
}

/// The panels of a `wall1d` figure (figs. 5, 9a, 9b) for the run `t`, as a PNG; `waves` adds
/// the wave variables and the two-sample mean of the force (WTDR).
pub fn figure_chart(path: &Path, title: &str, t: &Table, waves: bool) -> Result<(), Error> {
    chart::line_panels(path, title, "t (s)", &figure_panels(t, waves), 2).map_err(chart_error(path))
}

/// The panels of a 1-DOF figure (figs. 5, 9a, 9b) of the run `t`: position, velocity, force,
/// stored energy, and with `waves` the environment, the two-sample mean force and the waves.
pub fn figure_panels(t: &Table, waves: bool) -> Vec<Panel> {
    let time = t.t();
    let f = t.column("f").unwrap_or(&[]);
    // x_e follows x closely, and the two-sample mean f_d: the first wide underneath, the
    // second dashed on top, so both stay visible.
    let x_stroke = if waves { Stroke::Wide } else { Stroke::Solid };
    let mut pos = vec![Series::new("device x", time, &scaled(t, "x", 1e3)).stroked(x_stroke)];
    let mut force = vec![Series::new("f_d", time, f).stroked(x_stroke)];
    if waves {
        pos.push(
            Series::new("environment x_e", time, &scaled(t, "x_env", 1e3)).stroked(Stroke::Dashed),
        );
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
        force.push(Series::new("f_d, two-sample mean", time, &mean2).stroked(Stroke::Dashed));
    }
    let mut panels = vec![
        Panel::new("Position", "x (mm)", pos),
        Panel::new(
            "Velocity",
            "xdot (m/s)",
            vec![Series::new("", time, t.column("xdot").unwrap_or(&[]))],
        ),
        Panel::new("Force", "f_d (N)", force),
        Panel::new(
            "Stored energy (plant side)",
            "E (mJ)",
            vec![Series::new("", time, &scaled(t, "energy", 1e3))],
        ),
    ];
    if waves {
        panels.push(Panel::new(
            "Wave variables",
            "sqrt(W)",
            vec![
                Series::new("u_l", time, t.column("u").unwrap_or(&[])),
                Series::new("v_l", time, t.column("v").unwrap_or(&[])),
            ],
        ));
    }
    panels
}

/// Fig. 8: Q(b, ω) of eq. (26) over frequency and b (log-spaced, 0.05 to 30 kT) as a heat map,
/// with the band edges of `band` and fig. 9's b = 35 drawn over it.
pub fn fig8_map(k: f64, period: f64, band: &Band) -> HeatMap {
    let kt = k * period;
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
    HeatMap {
        title: "Fig. 8: Q(b, w) of eq. (26), k = 10 kN/m, T = 1 ms (passive where Q < 0)".into(),
        x: Axis {
            label: "frequency w (rad/s)".into(),
            values: omegas,
            log: false,
        },
        y: Axis {
            label: "wave impedance b (N·s/m)".into(),
            values: bs,
            log: true,
        },
        z,
        clip: 2.0,
        z_label: "Q (dimensionless)".into(),
        contour: 0.0,
        overlays: vec![
            Overlay::Horizontal(band.lo, format!("band edge b = {:.3} kT", band.lo / kt)),
            Overlay::Horizontal(
                band.hi.unwrap_or(f64::NAN),
                format!("band edge b = {:.3} kT", band.hi.unwrap_or(f64::NAN) / kt),
            ),
            Overlay::Horizontal(35.0, "fig. 9: b = 35".into()),
        ],
        cell_text: None,
    }
}

/// Smallest device damping for which the conventional wall is stable by simulation
/// ([`stability::judge`] on an 8 s run from [`stability::perturbed_equilibrium`]), by
/// bisection on `[0, 2kT]`.
pub fn critical_damping(base: &Wall1dParams) -> Result<f64, Error> {
    let kt = base.controller.stiffness as f64 * base.controller.period as f64;
    let stable = |bd: f64| -> Result<bool, Error> {
        let mut p = *base;
        p.method = Wall1dMethod::Damped;
        p.device_damping = bd;
        stability::perturbed_equilibrium(&mut p);
        Ok(stability::judge(
            &stability::growth_stats(&p, 8.0).map_err(model_error("damped scene"))?,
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

/// The b/(kT) values (log-spaced in [`RATIO_SCAN_LO`, `RATIO_SCAN_HI`]) and their simulation verdicts at `base`
/// (runs from [`stability::perturbed_equilibrium`]).
pub fn ratio_scan(base: &Wall1dParams, n: usize) -> Result<Vec<ScanPoint>, Error> {
    let axis = GridAxis {
        param: SweepParam::ImpedanceRatio,
        lo: RATIO_SCAN_LO,
        hi: RATIO_SCAN_HI,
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
    let r = grid.run(&|| ()).map_err(model_error("wtdr scene"))?;
    Ok(r.cells
        .iter()
        .flatten()
        .map(|c| ScanPoint {
            value: c.x,
            stable: c.sim_stable,
        })
        .collect())
}

/// The fs/2 signature of an unstable light device: the force alternates sign every sample.
/// Returns `(spectral radius, share of sign changes over 50 samples after 0.1 s)`.
pub fn light_device_mode(mass: f64, ratio: f64) -> Result<(f64, f64), Error> {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.mass = mass;
    p.controller.wave_impedance = (ratio * 10.0) as f32;
    stability::perturbed_equilibrium(&mut p);
    let rho = stability::closed_loop_radius(&p)
        .map_err(model_error("light device"))?
        .unwrap_or(f64::NAN);
    let mut s = Wall1d::new(&p).map_err(model_error("light device"))?;
    let f: Vec<f64> = (0..150).map(|_| s.step_sample().f).collect();
    let w = &f[100..150];
    let flips = w.windows(2).filter(|p| p[0] * p[1] < 0.0).count();
    Ok((rho, flips as f64 / (w.len() - 1) as f64))
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("none".into(), |v| format!("{v:.4}"))
}

/// Runs the 1-DOF part into `opts.out`: its files, its summary keys and its report rows.
pub fn reproduce(opts: &Options, progress: Progress<'_>) -> Result<(Value, Report), Error> {
    let out = &opts.out;
    let file = |name: &str| out.join(name);
    let csv = |t: &Table, name: &str| {
        let path = file(name);
        t.write_csv_file(&path).map_err(write_error(&path))
    };
    // A figure of the paper: the run of `preset`, as `NAME.csv` and its panels as `NAME.png`.
    let figure = |preset: &Preset| {
        let t = run_figure(preset)?;
        csv(&t, &format!("{}.csv", preset.name))?;
        super::preset_chart(&file(&format!("{}.png", preset.name)), preset, &t)?;
        Ok::<_, Error>(t)
    };

    let base = Wall1dParams::paper(Wall1dMethod::Wtdr);
    let (k, period) = (
        base.controller.stiffness as f64,
        base.controller.period as f64,
    );
    let kt = k * period;
    let f_h = F_H;

    // Eq. (29): closed form, and eq. (13) on the implemented controller per estimator.
    let band = band_closed_form(k, period).map_err(model_error("band"))?;
    let ratio = band.ratio(k, period);
    let ratio_band: RatioBand = (ratio.lo, ratio.hi);
    let mut implemented = serde_json::Map::new();
    let mut implemented_bands = Vec::new();
    for est in [
        Estimator::Tustin,
        Estimator::Backward,
        Estimator::Filtered { cutoff_hz: 100.0 },
    ] {
        let p = wtdr_core::controller::Params {
            estimator: est,
            ..base.controller
        };
        let b = implemented_band(&p.renderer_params()).map_err(model_error("implemented band"))?;
        implemented_bands.push((est, b));
        implemented.insert(
            est.name().into(),
            json!({
                "b_min_ratio": b.map(|b| num(b.lo / kt)),
                "b_max_ratio": b.and_then(|b| b.hi).map(|h| num(h / kt)),
            }),
        );
    }

    // Fig. 5: the conventional wall.
    let fig5 = presets::fig5();
    let t5 = figure(&fig5)?;
    let m5 = metrics(&t5, 0.0);
    let m5_min_x = t5
        .column("x")
        .unwrap_or(&[])
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);

    // Fig. 8: Q(b, ω) of eq. (26).
    let map8 = fig8_map(k, period, &band);
    let (omegas, bs, z) = (&map8.x.values, &map8.y.values, &map8.z);
    let (nw, nb) = (omegas.len(), bs.len());
    // One row per (omega, b) point, omega outer; its index is the column `point`.
    let points = || (0..nw).flat_map(|i| (0..nb).map(move |j| (i, j)));
    let column = |f: &dyn Fn(usize, usize) -> f64| {
        device_sim::table::Column::Number(points().map(|(i, j)| f(i, j)).collect())
    };
    let t8 = Table::from_columns([
        ("point", column(&|i, j| (i * nb + j) as f64)),
        ("omega", column(&|i, _| omegas[i])),
        ("b", column(&|_, j| bs[j])),
        ("q", column(&|i, j| z[i][j])),
    ])
    .unwrap_or_default();
    csv(&t8, "fig8.csv")?;
    chart::heat_map(&file("fig8.png"), &map8).map_err(chart_error(&file("fig8.png")))?;

    // Figs. 9a and 9b.
    let (fig9a, fig9b) = (presets::fig9a(), presets::fig9b());
    let t9a = figure(&fig9a)?;
    let m9a = metrics(&t9a, 0.0);
    let mean2_ripple_9a = two_sample_mean_ripple(&t9a);
    let t9b = figure(&fig9b)?;
    let m9b = metrics(&t9b, 0.0);

    // Steady wave magnitude, eq. (1) with xdot = 0: |u| = |v| = f_h / sqrt(2b).
    let b = base.controller.wave_impedance as f64;
    let wave_eq1 = f_h / (2.0 * b).sqrt();
    let b_for_paper = f_h * f_h / (2.0 * PAPER_WAVE * PAPER_WAVE);
    let f_for_paper = PAPER_WAVE * (2.0 * b).sqrt();

    // Damping bound and WTDR's stable range, by simulation.
    let critical = critical_damping(&Wall1dParams::paper(Wall1dMethod::Damped))?;
    let scan = ratio_scan(&base, opts.ratio_points)?;
    let range = StableRange::of(&scan);
    let band_sufficient_1kg = scan
        .iter()
        .filter(|p| p.value > ratio_band.0 && p.value < ratio_band.1.unwrap_or(f64::INFINITY))
        .all(|p| p.stable);

    // Stability maps.
    let maps = default_maps(opts.map_cells);
    let total: usize = maps.iter().map(|m| m.2.len()).sum();
    let counter = Counter::new(total, progress);
    let mut map_summary = serde_json::Map::new();
    let mut map_notes = String::new();
    let mut map_figures = String::new();
    let mut tdpa_mass = f64::NAN;
    let mut tdpa_velocity_mass = f64::NAN;
    let mut tdpa_velocity_any_stable = false;
    let mut light_band_sufficient = None;
    let mut damping_split = None;
    for (name, title, grid) in &maps {
        let r = grid.run(&|| counter.tick()).map_err(model_error(name))?;
        if grid.base.method == Wall1dMethod::Tdpa && grid.x.param == SweepParam::DampingRatio {
            tdpa_mass = lightest_stable_mass(&r, 0).unwrap_or(f64::NAN);
        }
        if grid.base.method == Wall1dMethod::TdpaVelocity
            && grid.x.param == SweepParam::DampingRatio
        {
            tdpa_velocity_mass = lightest_stable_mass(&r, 0).unwrap_or(f64::NAN);
            tdpa_velocity_any_stable = r
                .cells
                .first()
                .is_some_and(|c| c.iter().any(|c| c.sim_stable));
        }
        if grid.base.method == Wall1dMethod::Wtdr && grid.x.param == SweepParam::DampingRatio {
            let s = r
                .explain_disagreements(damping::LONGER)
                .map_err(model_error(name))?;
            damping_split = Some(s);
            let png = file("map_wtdr_damping_growth.png");
            chart::heat_map(&png, &damping::growth_map(&r)).map_err(chart_error(&png))?;
            map_figures.push_str(&format!(
                "![](map_wtdr_damping_growth.png)\n\n{}\n\n",
                super::REPRODUCE_ONLY
            ));
        }
        csv(&sweep_table(&r), &format!("{name}.csv"))?;
        map_figures.push_str(&format!(
            "![]({name}.png)\n\n{}\n\n",
            super::regenerate(&maps::sweep_command(name, title, grid))
        ));
        draw_map(&file(&format!("{name}.png")), title, &r, &ratio_band)?;
        let bvs = r.band_split(ratio_band.0, ratio_band.1);
        let light = lightest_stable_mass_in_band(&r, &ratio_band);
        if light.is_some() {
            light_band_sufficient = bvs.map(|b| b.sufficient());
        }
        map_summary.insert(
            (*name).into(),
            json!({
                "method": grid.base.method.name(),
                "x": grid.x.param.name(), "y": grid.y.param.name(),
                "fixed": maps::fixed_json(&grid.fixed()),
                "cells": grid.len(),
                "sim_stable": r.sim_stable(),
                "with_spectral_radius": r.with_radius(),
                "disagreements": r.disagreements(),
                "band_inside_stable": bvs.map(|b| json!({"stable": b.inside_stable, "of": b.inside})),
                "band_outside_unstable": bvs.map(|b| json!({"unstable": b.outside_unstable, "of": b.outside})),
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
        if let Some(b) = bvs {
            map_notes.push_str(&format!(
                " Inside the eq. (29) band {} of {} cells are stable (the band is {} here); outside it {} of {} are unstable (the band is {} for stability).",
                b.inside_stable,
                b.inside,
                if b.sufficient() { "sufficient" } else { "not sufficient" },
                b.outside_unstable,
                b.outside,
                if b.necessary() { "necessary" } else { "not necessary" }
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
    let (light_rho, light_flips) = light_device_mode(LIGHT_MASS, LIGHT_RATIO)?;
    let damping_finding = damping::DampingFinding::compute()?;

    // Accuracy against speed.
    let pts = accuracy::reproduce(out, opts.impedance_freqs, opts.timing_samples)?;

    let summary = json!({
        "scene": {"mass": 1.0, "hand_force": f_h, "stiffness": k, "period": period, "wave_impedance": b,
                  "estimator": base.controller.estimator.name(), "integrator": base.controller.integrator.name(),
                  "counts_per_metre": base.counts_per_metre()},
        "band": {
            "b_min_ratio": num(band.lo / kt),
            "b_max_ratio": band.hi.map(|h| num(h / kt)),
            "paper_b_min_ratio": PAPER_BAND.0, "paper_b_max_ratio": PAPER_BAND.1,
            "implemented": implemented,
        },
        "fig5": {"min_energy": num(m5.min_energy), "max_penetration": num(m5.max_penetration),
                 "min_position": num(m5_min_x),
                 "duration": fig5.duration},
        "fig9a": {"final_force": num(m9a.final_force), "final_force_ripple": num(m9a.final_force_ripple),
                  "steady_u": num(m9a.steady_u), "steady_v": num(m9a.steady_v),
                  "min_energy": num(m9a.min_energy), "settling_time": num(m9a.settling_time),
                  "max_penetration": num(m9a.max_penetration)},
        "fig9b": {"settling_time": num(m9b.settling_time), "position_error": num(m9b.position_error),
                  "min_energy": num(m9b.min_energy), "delay": f64::from(presets::FIG9B_DELAY), "duration": fig9b.duration},
        "wave_magnitude": {"paper": PAPER_WAVE, "eq1": num(wave_eq1),
                           "b_for_paper_value": num(b_for_paper), "force_for_paper_value": num(f_for_paper)},
        "damped": {"critical_damping": num(critical), "colgate_bound": num(colgate_min_damping(k, period, 0.0))},
        "wtdr": {"stable_ratio_range_m1": match range {
            Some(r) => json!({"lo": num(r.lo), "hi": r.hi.map(num), "hi_at_grid_edge": r.reaches_scan_end(),
                              "contiguous": r.contiguous, "grid_points": scan.len()}),
            None => json!({"lo": null, "hi": null, "hi_at_grid_edge": false, "contiguous": false, "grid_points": scan.len()}),
        }},
        "maps": map_summary,
        "tdpa": {"lightest_stable_mass_undamped": num(tdpa_mass)},
        "device_damping": damping_finding.summary(),
        "wtdr_damping_map_disagreements": damping_split.map(|s| json!({
            "disagree": s.disagree, "sim_stable_radius_unstable": s.sim_stable_radius_unstable,
            "sim_unstable_radius_stable": s.sim_unstable_radius_stable,
            "below_growth_threshold": s.below_growth, "longer": s.longer,
            "unstable_when_longer": s.unstable_when_longer,
            "under_floor_when_longer": s.under_floor_when_longer})),
        "light_device": {"mass": LIGHT_MASS, "ratio": LIGHT_RATIO, "spectral_radius": num(light_rho),
                         "force_sign_change_share": num(light_flips)},
        "accuracy": pts.iter().map(|p| json!({"method": p.method.name(), "rate_hz": p.rate_hz,
            "impedance_error": num(p.impedance_error), "penetration_error": num(p.penetration_error),
            "energy_injected": num(p.energy_injected), "step_ns": num(p.step_ns)})).collect::<Vec<_>>(),
    });

    let report = build_report(&ReportInputs {
        band,
        kt,
        base: &base,
        implemented: &implemented_bands,
        m5,
        m5_min_x,
        m9a,
        mean2_ripple_9a,
        m9b,
        wave_eq1,
        b_for_paper,
        f_for_paper,
        critical,
        range,
        band_sufficient_1kg,
        light_band_sufficient,
        map_notes,
        map_figures,
        light_rho,
        light_flips,
        tdpa_mass,
        tdpa_velocity_mass,
        tdpa_velocity_any_stable,
        colgate: colgate_min_damping(k, period, 0.0),
        pts: &pts,
        damping: &damping_finding,
        damping_split,
    });
    Ok((summary, report))
}

struct ReportInputs<'a> {
    band: Band,
    kt: f64,
    base: &'a Wall1dParams,
    implemented: &'a [(Estimator, Option<Band>)],
    m5: FigureMetrics,
    m5_min_x: f64,
    m9a: FigureMetrics,
    mean2_ripple_9a: f64,
    m9b: FigureMetrics,
    wave_eq1: f64,
    b_for_paper: f64,
    f_for_paper: f64,
    critical: f64,
    range: Option<StableRange>,
    band_sufficient_1kg: bool,
    light_band_sufficient: Option<bool>,
    map_notes: String,
    /// Each map's image with the command that regenerates it.
    map_figures: String,
    light_rho: f64,
    light_flips: f64,
    tdpa_mass: f64,
    tdpa_velocity_mass: f64,
    tdpa_velocity_any_stable: bool,
    colgate: f64,
    pts: &'a [AccuracyPoint],
    damping: &'a damping::DampingFinding,
    damping_split: Option<DisagreementSplit>,
}

/// Peak-to-peak of the two-sample mean of `f` over the last 0.1 s: what is left of the force
/// once its fs/2 alternation is averaged out.
fn two_sample_mean_ripple(t: &Table) -> f64 {
    let f = t.column("f").unwrap_or(&[]);
    let tail = f.len().min(101);
    let w = &f[f.len() - tail..];
    let means: Vec<f64> = w.windows(2).map(|p| 0.5 * (p[0] + p[1])).collect();
    means.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - means.iter().copied().fold(f64::INFINITY, f64::min)
}

/// `Matches` when `ok`, else `Differs`.
fn verdict(ok: bool) -> Verdict {
    if ok {
        Verdict::Matches
    } else {
        Verdict::Differs
    }
}

/// A band as `lo - hi` in units of kT, or the words for no band.
fn ratio_text(b: Option<Band>, kt: f64) -> String {
    match b {
        Some(b) => format!("{:.4} - {}", b.lo / kt, fmt_opt(b.hi.map(|h| h / kt))),
        None => "no passive b".into(),
    }
}

/// Relative closeness used by the report's sentences that compare two numbers.
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

fn build_report(i: &ReportInputs<'_>) -> Report {
    let c = &i.base.controller;
    let cpm = i.base.counts_per_metre() as f64;
    let mut r = Report::new(
        "WTDR reproduction report: the 1-DOF virtual wall and the two-link brake device",
        format!(
            "Lee, Cho, Kim, Song (2006), *Haptic interface through wave transformation using \
             delayed reflection*: the 1-DOF wall (figs. 5, 8, 9a, 9b, eq. (29), stability maps, \
             accuracy against speed) and the two-link passive brake device following a wall \
             (figs. 12 and 14, the anchoring, robustness). Every number below is in \
             `summary.json` (SI units) and every figure has its CSV beside it. 1-DOF scene: m_d = {} \
             kg, f_h = {F_H} N constant, wall k = {} kN/m at x = {} (fig. 5's caption; the text's \
             5 kN/m at 10 kHz disagrees with it), T = {} ms, device at rest on the surface at \
             t = 0, exact zero-order-hold integration, encoder {cpm:.1e} counts/m ({} nm) over \
             ±{} m, WTDR with the {} velocity and the {} environment, the pair that reproduces \
             eq. (29).",
            i.base.mass,
            c.stiffness as f64 / 1e3,
            c.wall_position,
            chart::short(c.period as f64 * 1e3),
            chart::short(1e9 / cpm),
            i.base.position_limit(),
            c.estimator.name(),
            c.integrator.name(),
        ),
    );
    let lo = i.band.lo / i.kt;
    let hi = i.band.hi.map(|h| h / i.kt);
    let (lo_band, hi_band) = (lo, hi.unwrap_or(f64::INFINITY));
    r.row(
        "eq. (29) passive band, b/(kT), lower edge",
        "0.333",
        format!("{lo:.4}"),
        verdict((lo - PAPER_BAND.0).abs() < 1e-3),
        format!(
            "closed-form max of eq. (26) with the corrected case split of eq. (28){}",
            if (lo - 1.0 / 3.0).abs() < 1e-9 {
                "; exactly 1/3".to_string()
            } else {
                format!("; {lo:.6}, not 1/3")
            }
        ),
    );
    r.row(
        "eq. (29) passive band, b/(kT), upper edge",
        "3.579",
        fmt_opt(hi),
        verdict(hi.is_some_and(|h| (h - PAPER_BAND.1).abs() < 1e-3)),
        match hi {
            Some(h) if (h * 1e3).trunc() / 1e3 == PAPER_BAND.1 => {
                format!("{h:.4} is printed truncated as {}", PAPER_BAND.1)
            }
            Some(h) => format!("{h:.4} against the printed {}", PAPER_BAND.1),
            None => "no upper edge".to_string(),
        },
    );
    let implemented = |e: Estimator| {
        i.implemented
            .iter()
            .find(|(est, _)| *est == e)
            .and_then(|(_, b)| *b)
    };
    let tustin = implemented(Estimator::Tustin);
    let others: Vec<String> = i
        .implemented
        .iter()
        .filter(|(e, _)| *e != Estimator::Tustin)
        .map(|(e, b)| {
            let name = match e {
                Estimator::Filtered { cutoff_hz } => format!("a {cutoff_hz} Hz filtered estimate"),
                _ => format!("the {} estimate", e.name()),
            };
            format!("{name}: {}", ratio_text(*b, i.kt))
        })
        .collect();
    r.row(
        "band of the implemented controller (eq. (13) probed from its step), Tustin velocity",
        format!("{} - {}", PAPER_BAND.0, PAPER_BAND.1),
        ratio_text(tustin, i.kt),
        verdict(tustin.is_some_and(|b| {
            (b.lo / i.kt - PAPER_BAND.0).abs() < 1e-3
                && b.hi.is_some_and(|h| (h / i.kt - PAPER_BAND.1).abs() < 1e-3)
        })),
        format!(
            "the paper's algebra assumes this estimator; {} (summary.json band.implemented)",
            others.join("; ")
        ),
    );
    r.row(
        "fig. 5: the conventional wall is active (stored energy goes negative)",
        "negative energy, highly oscillatory",
        format!(
            "min E = {:.3e} J, max penetration {:.2} mm in 2 s",
            i.m5.min_energy,
            i.m5.max_penetration * 1e3
        ),
        verdict(i.m5.min_energy < 0.0),
        format!(
            "eq. (14): the sampled spring behaves as negative damping kT/2 = {} N·s/m; {}",
            chart::short(i.kt / 2.0),
            if i.m5_min_x < c.wall_position as f64 {
                "contact is lost and regained"
            } else {
                "the device stays in contact"
            }
        ),
    );
    r.row(
        "fig. 5: penetration",
        "text: \"deformed the wall at 0.01 m\"",
        format!(
            "{:.2} mm deepest penetration; the device bounces out to x = {:.2} mm within 2 s",
            i.m5.max_penetration * 1e3,
            i.m5_min_x * 1e3
        ),
        verdict(close(i.m5.max_penetration, PAPER_FIG5_DEFORMATION, 0.2)),
        {
            let out = (c.wall_position as f64 - i.m5_min_x).max(0.0);
            let growth = if i.m5.min_energy < 0.0 {
                "the wall generates energy (fig. 5 row above), so any amplitude depends on the run length; "
            } else {
                ""
            };
            let scale = if (out - PAPER_FIG5_DEFORMATION).abs()
                < (i.m5.max_penetration - PAPER_FIG5_DEFORMATION).abs()
            {
                format!(
                    "the {PAPER_FIG5_DEFORMATION} m scale is nearer the excursion out of the wall ({:.2} mm) than the penetration ({:.2} mm)",
                    out * 1e3,
                    i.m5.max_penetration * 1e3
                )
            } else {
                format!(
                    "the penetration ({:.2} mm) is nearer the {PAPER_FIG5_DEFORMATION} m scale than the excursion out of the wall ({:.2} mm)",
                    i.m5.max_penetration * 1e3,
                    out * 1e3
                )
            };
            format!("{growth}{scale}")
        },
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
        {
            let b = c.wave_impedance as f64;
            let inside = b > i.band.lo && i.band.hi.is_none_or(|h| b < h);
            format!(
                "b = {b} lies {} the band of eq. (29)",
                if inside { "inside" } else { "outside" }
            )
        },
    );
    r.row(
        "fig. 9a: steady force",
        "3 N (balances the hand)",
        format!("{:.4} N (mean of the last 0.1 s; fs/2 ripple {:.3} N peak to peak)", i.m9a.final_force, i.m9a.final_force_ripple),
        verdict((i.m9a.final_force - F_H).abs() < 0.05),
        if i.mean2_ripple_9a < 0.5 * i.m9a.final_force_ripple {
            format!(
                "the ripple alternates at fs/2: the two-sample mean of f_d varies by {:.1e} N only; the Tustin estimate's pole at z = -1 is marginal and encoder count steps excite it; the position {}",
                i.mean2_ripple_9a,
                if i.m9a.settling_time.is_finite() { "settles" } else { "does not settle" }
            )
        } else {
            format!(
                "the ripple is not an fs/2 alternation: the two-sample mean varies by {:.3} N",
                i.mean2_ripple_9a
            )
        },
    );
    r.row(
        "fig. 9a: u = -v in steady state",
        "same magnitude, opposite sign",
        format!(
            "u = {:.4}, v = {:.4} sqrt(W)",
            i.m9a.steady_u, i.m9a.steady_v
        ),
        verdict((i.m9a.steady_u + i.m9a.steady_v).abs() < 1e-2 * i.m9a.steady_u.abs()),
        "with xdot = 0 eq. (1) gives u = f/sqrt(2b) = -v",
    );
    r.row(
        "fig. 9: steady wave magnitude",
        "0.118 sqrt(N·m/s)",
        format!(
            "{:.4} (simulated), {:.4} from eq. (1) with f = {F_H} N, b = {}",
            i.m9a.steady_u.abs(),
            i.wave_eq1,
            c.wave_impedance
        ),
        verdict(close(i.m9a.steady_u.abs(), PAPER_WAVE, 0.05)),
        {
            let b = c.wave_impedance as f64;
            let fits = |a: f64, b: f64| if close(a, b, 0.05) { "matches" } else { "does not match" };
            format!(
                "{PAPER_WAVE} would need b = {:.0} N·s/m at {F_H} N, which {} the scene's b = {b}, or a steady force of {:.3} N at b = {b}, which {} its f_h = {F_H} N",
                i.b_for_paper,
                fits(i.b_for_paper, b),
                i.f_for_paper,
                fits(i.f_for_paper, F_H)
            )
        },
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
        verdict(i.m9b.settling_time > i.m9a.settling_time),
        format!(
            "the wave round trip adds 2 T_d = {} ms of lag to the loop",
            chart::short(2e3 * f64::from(presets::FIG9B_DELAY))
        ),
    );
    r.row(
        "fig. 9b: position error between device and environment",
        "a position error occurs",
        format!("{:.3e} m at the end", i.m9b.position_error),
        verdict(i.m9b.position_error.abs() > 1e-7),
        "wave variables transmit velocity, not position: the delay integrates into a constant offset (position drift)",
    );
    r.row(
        "conventional wall: damping needed for stability (simulation)",
        "b_d > kT/2 = 5 N·s/m (eq. (14), Colgate)",
        format!("{:.3} N·s/m", i.critical),
        verdict(close(i.critical, i.colgate, 0.05)),
        format!(
            "bisection on b_d with the simulation rule of the stability maps (8 s runs); Colgate's bound kT/2 = {} N·s/m is for passivity; the stability edge of a {} kg device lies {}",
            chart::short(i.colgate),
            i.base.mass,
            if close(i.critical, i.colgate, 0.05) {
                "at it within 5 %"
            } else if i.critical < i.colgate {
                "below it"
            } else {
                "above it"
            }
        ),
    );
    let range_text = match i.range {
        Some(StableRange { lo, hi, contiguous }) => format!(
            "{lo:.3} - {}{}{}",
            fmt_opt(hi),
            if hi.is_none() {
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
        Some(StableRange { lo, hi, .. }) => {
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
    let light_unstable = i.light_rho > 1.0 + stability::RADIUS_TOLERANCE;
    let heading = match (i.band_sufficient_1kg, i.light_band_sufficient) {
        (true, Some(false)) => {
            "The passive band is sufficient at the paper's mass, not for light devices."
        }
        (true, _) => "The passive band is sufficient at the paper's mass.",
        (false, _) => "The passive band is not sufficient even at the paper's mass.",
    };
    let light =
        format!(
        "At m_d = {} g and b/(kT) = {} ({} eq. (29)) the closed loop's spectral radius is {:.3} \
         and the force changes sign in {:.0} % of consecutive samples{}",
        LIGHT_MASS * 1e3,
        LIGHT_RATIO,
        if LIGHT_RATIO > lo_band && LIGHT_RATIO < hi_band { "inside" } else { "outside" },
        i.light_rho,
        100.0 * i.light_flips,
        if light_unstable && i.light_flips > 0.9 {
            ": the instability sits at fs/2, the one frequency eq. (13) leaves out (a 0/0 point), \
             where the Tustin estimator that reproduces eq. (29) has its pole"
        } else if light_unstable {
            ": unstable, though not by an fs/2 alternation"
        } else {
            ": stable"
        }
    );
    let necessary = match i.range {
        Some(StableRange { lo, hi, .. }) => {
            let upper = if hi.is_none() {
                format!(
                    "the grid edge {RATIO_SCAN_HI} ({})",
                    if RATIO_SCAN_HI > hi_band {
                        "beyond the passive band: the band is not necessary"
                    } else {
                        "inside the passive band"
                    }
                )
            } else {
                fmt_opt(hi)
            };
            let lower = if close(lo, lo_band, 0.05) {
                "the lower edge lies at b = kT/3, where Q(b, 0) of eq. (27a) changes sign"
            } else {
                "the lower edge is away from b = kT/3, where Q(b, 0) of eq. (27a) changes sign"
            };
            format!("b/(kT) from {lo:.3} to {upper}; {lower}")
        }
        None => "empty".into(),
    };
    let tustin_ripple = if i.mean2_ripple_9a < 0.5 * i.m9a.final_force_ripple {
        format!(
            "in fig. 9a f_d keeps an fs/2 alternation of {:.3} N peak to peak driven by encoder \
             count steps, while its two-sample mean varies by {:.1e} N only",
            i.m9a.final_force_ripple, i.mean2_ripple_9a
        )
    } else {
        format!(
            "in fig. 9a the force ripple ({:.3} N) is not an fs/2 alternation",
            i.m9a.final_force_ripple
        )
    };
    let mass_text = |m: f64, any_stable: bool| {
        if m.is_finite() {
            format!("only for devices heavier than {} kg", chart::short(m))
        } else if any_stable {
            "not for the heaviest device of the map".to_string()
        } else {
            "for no device mass of the map".to_string()
        }
    };
    r.section(
        "Findings beyond the paper",
        format!(
            "- **{heading}** {light}. See `map_wtdr_mass.png`.\n\
             - **Necessary?** At m_d = {} kg the stable range found by simulation is {necessary}.\n\
             - **Tustin's marginal pole:** {tustin_ripple}.\n\
             - **TDPA:** the observer here sums the held force times the measured displacement, \
             the energy a zero-order hold really delivers. Hannaford & Ryu's `T·Σ f(n)ẋ(n)`, paired \
             with the previous period's velocity (method `tdpa-velocity`), reports the sampled \
             spring's generated energy with the wrong sign: its observed energy stays >= 0 after \
             every sample by construction, and without device damping it keeps the wall stable \
             {} (`map_tdpa_velocity_mass.png`). The damper is capped at kT = {} N·s/m (twice \
             Colgate's bound; `wtdr_core::tdpa` says why), so the observed energy can dip below \
             zero for a sample before the controller pulls it back; TDPA without device damping \
             keeps the wall stable {} (`map_tdpa_mass.png`).\n\
             - **Fig. 5's text and caption disagree** (5 kN/m at 10 kHz vs 10 kN/m at 1 ms): the \
             caption's values are used.\n{}\n{}",
            i.base.mass,
            mass_text(i.tdpa_velocity_mass, i.tdpa_velocity_any_stable),
            chart::short(i.kt),
            mass_text(i.tdpa_mass, true),
            i.damping
                .wtdr_text(i.damping_split.as_ref(), c.period as f64),
            i.damping.tdpa_text(),
        ),
    );
    r.section(
        "Figures",
        format!(
            "![fig 5](fig5.png)\n\n{}\n\n![fig 8](fig8.png)\n\n{}\n\n\
             ![fig 9a](fig9a.png)\n\n{}\n\n![fig 9b](fig9b.png)\n\n{}\n\n\
             Fig. 8 is drawn as a heat map of Q over frequency and impedance with its zero contour \
             (black): between the horizontal lines Q < 0 at every frequency.",
            super::regenerate_preset("fig5"),
            super::REPRODUCE_ONLY,
            super::regenerate_preset("fig9a"),
            super::regenerate_preset("fig9b"),
        ),
    );
    r.section(
        "Stability maps: where each method fails",
        format!(
            "Each cell is a {MAP_DURATION} s run that starts in contact at the rest position \
             x* = f_h/k with velocity ω x*/2 (ω = √(k/m_d)), judged by one rule \
             (`device_sim::stability::judge`): unstable iff a value diverged, the device left the \
             wall in the last quarter of the run (chatter), or between the second and the last quarter \
             the peak-to-peak position grew by more than {growth} %, or the energy generated by the wall \
             and dampers (hand work minus kinetic energy, when negative) grew by more than {growth} %. Where the closed loop \
             is linear (all but TDPA) the spectral radius of its state matrix, probed from the \
             implemented step with a bilateral wall, is compared: radius < 1 + {:.0e} counts as \
             stable (the Tustin pole at z = -1 is marginal). A cell *disagrees* when the two \
             verdicts, by simulation and by spectral radius, differ.\n\n{}\n{}",
            stability::RADIUS_TOLERANCE,
            i.map_notes,
            i.map_figures.trim_end(),
            growth = chart::short((stability::GROWTH - 1.0) * 100.0),
        ),
    );
    let mut acc = format!(
        "Each method at {} with b/(kT) = {} (WTDR) and b_d/(kT) = {} (damped) kept. \
         The impedance error is the RMS over {}-{} Hz of |H(jω) − k|/k, the displayed \
         impedance's distance from the ideal spring; the penetration error is the RMS of \
         x − f_h/k over the last second of a 3 s run, relative to f_h/k; the energy injected \
         is max(0, −min E) of the plant-side energy over that run. Cost is the wall-clock time of one controller step \
         measured during this run, times the rate (criterion's numbers: `cargo bench --bench \
         sim`).\n\n\
         | method | rate (Hz) | impedance error | penetration error | energy injected (J) | ns/step |\n|---|---|---|---|---|---|\n",
        accuracy::rates_text(),
        device_sim::accuracy::WTDR_RATIO,
        device_sim::accuracy::DAMPED_RATIO,
        chart::short(device_sim::accuracy::BAND_HZ.0),
        chart::short(device_sim::accuracy::BAND_HZ.1),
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
    acc.push_str(&accuracy::conclusion(i.pts));
    acc.push_str("\n\n![](accuracy_speed.png)\n\n");
    acc.push_str(super::REPRODUCE_ONLY);
    r.section("Accuracy against speed", acc);
    r
}
