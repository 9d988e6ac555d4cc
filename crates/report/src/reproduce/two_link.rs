//! `wtdr reproduce`, two-link part: figs. 12 and 14 (the wall-following task with the passive
//! brake device, conventional and through WTDR), the anchoring of the WTDR environment (without
//! an anchor it drifts from the measured position once the hand lets go), and the robustness
//! sweep over the parameters the paper does not give.
//!
//! Files: `fig12.csv`, `fig14.csv` (every column of [`device_sim::wall_follow::COLUMNS`]),
//! `fig12.png`, `fig14.png`, `fig12_14_path.png` (the handle's path in the x-y plane with the
//! wall), `fig14_anchor.png` and `fig14_anchor.csv` (environment against measured position with
//! and without the anchor, hand letting go at 2 s; the CSV holds the three runs one after the
//! other, its text column `run` naming each), `wall_follow_sweep.csv` and
//! `wall_follow_sweep_penetration.png`, `wall_follow_sweep_switches.png`, and the chatter map over brake lag and press force
//! (`wall_follow_chatter.csv`, `wall_follow_chatter_conv.png`, `wall_follow_chatter_diff.png`).

use std::path::Path;

use serde_json::{json, Map, Value};
use wtdr_core::controller::Method;
use wtdr_core::passivity::Band;
use wtdr_core::two_link::Anchor;
use wtdr_core::velocity::Estimator;

use device_sim::{Column, Table, TableError};

use crate::chart::{self, Axis, HeatMap, Panel, Series, Stroke};
use crate::error::{chart_error, model_error, write_error, Error};
use crate::markdown::{Report, Verdict};
use crate::reproduce::one_dof::maps::{fixed_json, fixed_title};
use crate::summary::{num, write_atomic};
use device_sim::wall_follow::{
    chatter_coordinates, contact_damping, metrics, normal_passivity, run, ContactMetrics,
    SweepPoint, WallFollowParams, WallFollowSweep, CHATTER_TRANSITIONS, CLEARLY_SMOOTHER,
    CONTACT_HYSTERESIS, MAP_LAGS, MAP_PRESS, SETTLE,
};

/// Cut-off of the filtered estimate the report sets beside Tustin's, Hz.
const FILTER_HZ: f64 = 100.0;

/// Relative closeness used by the sentences that compare two numbers.
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

fn col<'a>(t: &'a Table, name: &str) -> &'a [f64] {
    t.column(name).unwrap_or(&[])
}

fn scaled(t: &Table, name: &str, s: f64) -> Vec<f64> {
    col(t, name).iter().map(|v| v * s).collect()
}

/// `band` in a sentence: `text` of its lower and upper edges (N·s/m, two decimals; `any` for no
/// upper edge), or `none` for no band.
fn band_text(band: Option<Band>, text: impl Fn(String, String) -> String, none: &str) -> String {
    band.map_or(none.to_string(), |b| {
        let hi = b.hi.map_or("any".to_string(), |h| format!("{h:.2}"));
        text(format!("{:.2}", b.lo), hi)
    })
}

fn metrics_json(m: &ContactMetrics) -> Value {
    json!({
        "contact_transitions": m.contact_transitions,
        "penetration_std": num(m.penetration_std),
        "penetration_mean": num(m.penetration_mean),
        "penetration_max": num(m.penetration_max),
        "y_velocity_rms": num(m.y_velocity_rms),
        "first_contact": num(m.first_contact),
        "x_travel": num(m.x_travel),
        "brake_dissipated_min": num(m.dissipated_min),
    })
}

/// A line of a panel: legend, column of the scene's table, scale, stroke.
type Line = (&'static str, &'static str, f64, Stroke);

/// The panels of figs. 12 and 14: title, y-axis label, and the legend, column, scale and stroke
/// of each line (the first panel also draws the wall). The three lines of the first panel lie
/// within an encoder count of one another: wide, plain, dashed.
const FIGURE_PANELS: [(&str, &str, &[Line]); 6] = [
    (
        "Handle y (exact, measured) and the WTDR environment",
        "y (mm)",
        &[
            ("y", "y", 1e3, Stroke::Wide),
            ("y measured", "y_measured", 1e3, Stroke::Solid),
            ("environment", "env_position", 1e3, Stroke::Dashed),
        ],
    ),
    (
        "y velocity",
        "ydot (m/s)",
        &[("ydot", "ydot", 1.0, Stroke::Solid)],
    ),
    (
        "Normal force: desired, displayed by the brakes, hand",
        "force along -y (N)",
        &[
            ("desired f_d", "f", 1.0, Stroke::Solid),
            ("displayed", "fy_displayed", -1.0, Stroke::Solid),
            ("hand", "hand_fy", 1.0, Stroke::Solid),
        ],
    ),
    (
        "Brake currents",
        "i (A)",
        &[
            ("brake 1", "current1", 1.0, Stroke::Solid),
            ("brake 2", "current2", 1.0, Stroke::Solid),
        ],
    ),
    (
        "Energy of the desired force; work absorbed by the brakes",
        "E (J)",
        &[
            ("stored energy", "energy", 1.0, Stroke::Solid),
            ("brakes absorbed", "brake_dissipated", 1.0, Stroke::Solid),
        ],
    ),
    (
        "Wave variables (WTDR)",
        "sqrt(W)",
        &[
            ("u", "u", 1.0, Stroke::Solid),
            ("v", "v", 1.0, Stroke::Solid),
        ],
    ),
];

/// The panels of figs. 12 and 14 for one run of the scene, as a PNG.
pub fn figure_chart(
    path: &Path,
    title: &str,
    t: &Table,
    p: &WallFollowParams,
) -> Result<(), Error> {
    chart::line_panels(path, title, "t (s)", &figure_panels(t, p), 2).map_err(chart_error(path))
}

/// The panels of figs. 12 and 14 for one run `t` of the scene with parameters `p`.
pub fn figure_panels(t: &Table, p: &WallFollowParams) -> Vec<Panel> {
    let time = t.t();
    let mut panels: Vec<Panel> = FIGURE_PANELS
        .iter()
        .map(|&(title, y_label, lines)| {
            let series = lines
                .iter()
                .map(|&(name, column, s, stroke)| {
                    Series::new(name, time, &scaled(t, column, s)).stroked(stroke)
                })
                .collect();
            Panel::new(title, y_label, series)
        })
        .collect();
    let wall: Vec<f64> = time.iter().map(|_| p.wall_y * 1e3).collect();
    panels[0].series.push(Series::new("wall", time, &wall));
    panels
}

fn path_chart(path: &Path, runs: &[(&str, &Table)], p: &WallFollowParams) -> Result<(), Error> {
    let mut series: Vec<Series> = runs
        .iter()
        .map(|(name, t)| Series::new(*name, &scaled(t, "x", 1e3), &scaled(t, "y", 1e3)))
        .collect();
    let xs: Vec<f64> = runs
        .iter()
        .flat_map(|(_, t)| col(t, "x").iter().copied())
        .collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    series.push(Series::new(
        "wall",
        &[lo * 1e3, hi * 1e3],
        &[p.wall_y * 1e3, p.wall_y * 1e3],
    ));
    let panels = [Panel::new(
        "Handle path (figs. 12 and 14, top left)",
        "y (mm)",
        series,
    )];
    chart::line_panels(path, "End-effector path", "x (mm)", &panels, 1).map_err(chart_error(path))
}

/// When the hand lets go in the runs of `fig14_anchor` (s).
pub const RELEASE_TIME: f64 = 2.0;

/// The title of `fig14_anchor.png`.
pub const ANCHOR_TITLE: &str =
    "WTDR environment after the hand lets go at 2 s: drift without an anchor";

/// The three runs of `fig14_anchor`: WTDR with the hand letting go at 2 s, without an anchor,
/// anchored once released, anchored in free space; each with its name.
pub fn anchor_runs(base: &WallFollowParams) -> Result<[(&'static str, Table); 3], Error> {
    let e = model_error("wall_follow scene");
    let release = WallFollowParams {
        method: Method::Wtdr,
        release_time: RELEASE_TIME,
        ..*base
    };
    let with = |anchor| run(&WallFollowParams { anchor, ..release }).map_err(e);
    Ok([
        ("no anchor", with(Anchor::None)?),
        ("anchored once released", with(Anchor::Released)?),
        ("anchored in free space", with(Anchor::FreeSpace)?),
    ])
}

/// The panels of `fig14_anchor.png` for `runs` (as from [`anchor_runs`]).
pub fn anchor_panels(runs: &[(&str, &Table)]) -> Vec<Panel> {
    let drift = |t: &Table| -> Vec<f64> {
        col(t, "env_position")
            .iter()
            .zip(col(t, "y_measured"))
            .map(|(e, m)| (e - m) * 1e3)
            .collect()
    };
    let current = |t: &Table| -> Vec<f64> {
        col(t, "current1")
            .iter()
            .zip(col(t, "current2"))
            .map(|(a, b)| a + b)
            .collect()
    };
    let panel = |title: &str, y: &str, f: &dyn Fn(&Table) -> Vec<f64>| {
        let series = runs
            .iter()
            .map(|(n, t)| Series::new(*n, t.t(), &f(t)))
            .collect();
        Panel::new(title, y, series)
    };
    vec![
        panel(
            "Environment minus measured position",
            "x_e - y (mm)",
            &drift,
        ),
        panel(
            "Penetration of the handle (hand lets go at 2 s)",
            "y - wall (mm)",
            &|t| scaled(t, "penetration", 1e3),
        ),
        panel("Desired normal force", "f_d (N)", &|t| col(t, "f").to_vec()),
        panel("Brake currents (sum)", "i (A)", &current),
    ]
}

fn anchor_chart(path: &Path, runs: &[(&str, &Table)]) -> Result<(), Error> {
    chart::line_panels(path, ANCHOR_TITLE, "t (s)", &anchor_panels(runs), 2)
        .map_err(chart_error(path))
}

/// The runs one after the other in one table: a text column `run` with each run's name, then
/// the runs' own columns (every run has the columns of the first).
fn runs_table(runs: &[(&str, &Table)]) -> Result<Table, TableError> {
    let names = runs.first().map_or(&[][..], |(_, t)| t.names());
    let run = Column::Text(
        runs.iter()
            .flat_map(|(n, t)| std::iter::repeat_n(n.to_string(), t.len()))
            .collect(),
    );
    let columns = names.iter().map(|name| {
        let values = runs.iter().flat_map(|(_, t)| col(t, name).iter().copied());
        (name.clone(), Column::Number(values.collect()))
    });
    Table::from_columns(std::iter::once(("run".to_string(), run)).chain(columns))
}

fn sweep_table(points: &[SweepPoint]) -> Result<Table, TableError> {
    let num = |f: &dyn Fn(&SweepPoint) -> f64| Column::Number(points.iter().map(f).collect());
    let flag = |f: &dyn Fn(&SweepPoint) -> bool| Column::Bool(points.iter().map(f).collect());
    Table::from_columns([
        (
            "parameter",
            Column::Text(points.iter().map(|p| p.parameter.to_string()).collect()),
        ),
        ("value", num(&|p| p.value)),
        (
            "conv_transitions",
            num(&|p| p.conventional.contact_transitions as f64),
        ),
        (
            "conv_penetration_std",
            num(&|p| p.conventional.penetration_std),
        ),
        (
            "conv_y_velocity_rms",
            num(&|p| p.conventional.y_velocity_rms),
        ),
        (
            "wtdr_transitions",
            num(&|p| p.wtdr.contact_transitions as f64),
        ),
        ("wtdr_penetration_std", num(&|p| p.wtdr.penetration_std)),
        ("wtdr_y_velocity_rms", num(&|p| p.wtdr.y_velocity_rms)),
        (
            "conventional_chatters",
            flag(&|p| p.conventional_chatters()),
        ),
        ("wtdr_follows", flag(&|p| p.wtdr_follows())),
        ("wtdr_smoother", flag(&|p| p.wtdr_smoother())),
        ("paper_holds", flag(&|p| p.paper_holds())),
    ])
}

/// Writes `table` as CSV to `path`, atomically (see [`write_atomic`]).
fn write_table(path: &Path, table: Result<Table, TableError>) -> Result<(), Error> {
    let table = table.map_err(|source| Error::Table {
        file: path.to_path_buf(),
        source,
    })?;
    let mut bytes = Vec::new();
    table.write_csv(&mut bytes).map_err(write_error(path))?;
    write_atomic(path, &bytes).map_err(write_error(path))
}

/// The chatter maps over brake lag × press force (`z[i][j]` at `MAP_LAGS[i]`, `MAP_PRESS[j]`,
/// NaN where a cell has no data): the conventional interface's contact switches against the
/// chatter threshold, and WTDR's minus the conventional one's, each cell labelled with its count.
/// `fixed` (e.g. [`fixed_title`] of [`WallFollowParams::chatter_map_fixed`]) ends each title.
pub fn chatter_heat_maps(conv_tr: &[Vec<f64>], wtdr_tr: &[Vec<f64>], fixed: &str) -> [HeatMap; 2] {
    let axes = || {
        (
            Axis {
                label: "brake lag (ms)".into(),
                values: MAP_LAGS.iter().map(|l| l * 1e3).collect(),
                log: false,
            },
            Axis {
                label: "press force (N)".into(),
                values: MAP_PRESS.to_vec(),
                log: false,
            },
        )
    };
    let (x, y) = axes();
    let threshold = CHATTER_TRANSITIONS as f64 - 0.5;
    let conv = HeatMap {
        title: format!("Conventional: contact switches ({fixed})"),
        x,
        y,
        z: conv_tr
            .iter()
            .map(|r| r.iter().map(|v| v - threshold).collect())
            .collect(),
        clip: 20.0,
        z_label: "contact switches - threshold (count)".into(),
        contour: 0.0,
        overlays: vec![],
        cell_text: Some(counts(conv_tr)),
    };
    let diff: Vec<Vec<f64>> = wtdr_tr
        .iter()
        .zip(conv_tr)
        .map(|(w, c)| w.iter().zip(c).map(|(w, c)| w - c).collect())
        .collect();
    let (x, y) = axes();
    let diff_map = HeatMap {
        title: format!("WTDR - conventional: contact switches ({fixed})"),
        x,
        y,
        z: diff.clone(),
        clip: 20.0,
        z_label: "WTDR - conventional contact switches (count)".into(),
        // Integer differences: a zero contour would only trace cell edges; none is drawn.
        contour: f64::MAX,
        overlays: vec![],
        cell_text: Some(counts(&diff)),
    };
    [conv, diff_map]
}

/// A grid of counts as cell text: the integer, or "no data".
fn counts(z: &[Vec<f64>]) -> Vec<Vec<String>> {
    z.iter()
        .map(|r| {
            r.iter()
                .map(|v| {
                    if v.is_finite() {
                        format!("{v:.0}")
                    } else {
                        "no data".into()
                    }
                })
                .collect()
        })
        .collect()
}

/// The x axis of a robustness-sweep panel: its label with units and the map from the sweep's
/// value (SI, as in [`WallFollowParams`]) to the axis.
fn sweep_axis(parameter: &str) -> (String, fn(f64) -> f64) {
    fn same(v: f64) -> f64 {
        v
    }
    fn milli(v: f64) -> f64 {
        v * 1e3
    }
    fn log10(v: f64) -> f64 {
        v.log10()
    }
    let (label, f): (&str, fn(f64) -> f64) = match parameter {
        "mass scale" => ("factor on every mass (× default)", same),
        "hand stiffness" => ("hand stiffness (N/m)", same),
        "press force" => ("press force (N)", same),
        "brake torque limit" => ("brake torque limit (N·m)", same),
        "brake lag" => ("brake lag (ms)", milli),
        "hand speed" => ("hand speed (m/s)", same),
        "k1" => ("first tendon stage ratio k1 (1 = direct)", same),
        "hand sensor (1 = read)" => ("hand sensor (0 = not read, 1 = read)", same),
        "wave impedance" => ("wave impedance b (N·s/m)", same),
        "filter cut-off" => ("velocity filter cut-off (Hz)", same),
        p if p.ends_with("counts per rev") => ("encoder, log10 (counts/rev)", log10),
        _ => ("value (SI)", same),
    };
    (label.to_string(), f)
}

/// One quantity of the robustness sweep, drawn as its own chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepQuantity {
    /// Standard deviation of the penetration, mm.
    PenetrationSpread,
    /// Contact switches (touch or leave the wall), count.
    Switches,
}

impl SweepQuantity {
    /// Both, in the order drawn.
    pub const ALL: [SweepQuantity; 2] = [SweepQuantity::PenetrationSpread, SweepQuantity::Switches];

    /// File name of its chart.
    pub fn file(self) -> &'static str {
        match self {
            SweepQuantity::PenetrationSpread => "wall_follow_sweep_penetration.png",
            SweepQuantity::Switches => "wall_follow_sweep_switches.png",
        }
    }

    /// Y-axis label with units.
    fn y_label(self) -> &'static str {
        match self {
            SweepQuantity::PenetrationSpread => "penetration std (mm)",
            SweepQuantity::Switches => "contact switches (count)",
        }
    }

    /// Chart title.
    pub fn title(self) -> &'static str {
        match self {
            SweepQuantity::PenetrationSpread => {
                "Robustness: penetration spread, one unstated parameter at a time \
                 (solid blue: conventional, dashed red: WTDR)"
            }
            SweepQuantity::Switches => {
                "Robustness: contact switches, one unstated parameter at a time \
                 (solid blue: conventional, dashed red: WTDR)"
            }
        }
    }

    fn of(self, m: &ContactMetrics) -> f64 {
        match self {
            SweepQuantity::PenetrationSpread => m.penetration_std * 1e3,
            SweepQuantity::Switches => m.contact_transitions as f64,
        }
    }
}

/// The panels of one quantity of the robustness sweep, one per parameter, with each panel's x
/// label. The title names the lines, so that no legend covers them.
pub fn sweep_panels(points: &[SweepPoint], q: SweepQuantity) -> (Vec<Panel>, Vec<String>) {
    let mut names: Vec<&str> = Vec::new();
    for p in points {
        if !names.contains(&p.parameter) {
            names.push(p.parameter);
        }
    }
    names
        .iter()
        .map(|name| {
            let pts: Vec<&SweepPoint> = points.iter().filter(|p| p.parameter == *name).collect();
            let (x_label, axis) = sweep_axis(name);
            let xs: Vec<f64> = pts.iter().map(|p| axis(p.value)).collect();
            let ys =
                |f: &dyn Fn(&SweepPoint) -> f64| -> Vec<f64> { pts.iter().map(|p| f(p)).collect() };
            let panel = Panel::new(
                *name,
                q.y_label(),
                vec![
                    Series::new("", &xs, &ys(&|p| q.of(&p.conventional))),
                    Series::new("", &xs, &ys(&|p| q.of(&p.wtdr))).stroked(Stroke::Dashed),
                ],
            );
            (panel, x_label)
        })
        .unzip()
}

fn sweep_charts(out: &Path, points: &[SweepPoint]) -> Result<(), Error> {
    for q in SweepQuantity::ALL {
        let path = out.join(q.file());
        let (panels, x_labels) = sweep_panels(points, q);
        chart::line_panels_labelled(&path, q.title(), &x_labels, &panels, 3)
            .map_err(chart_error(&path))?;
    }
    Ok(())
}

/// Runs figs. 12 and 14, the anchoring comparison and the sweep into `out`, adds rows and a
/// section to `report`, and returns the summary keys `fig12`, `fig14` and `wall_follow`.
pub fn reproduce(out: &Path, report: &mut Report) -> Result<Map<String, Value>, Error> {
    let file = |name: &str| out.join(name);
    let base = WallFollowParams::default();
    let e = model_error("wall_follow scene");
    let (fig12, fig14) = (device_sim::presets::fig12(), device_sim::presets::fig14());
    let t12 = fig12.record().map_err(e)?;
    let t14 = fig14.record().map_err(e)?;
    let (m12, m14) = (metrics(&t12), metrics(&t14));
    for (t, name) in [(&t12, "fig12.csv"), (&t14, "fig14.csv")] {
        let path = file(name);
        t.write_csv_file(&path).map_err(write_error(&path))?;
    }
    super::preset_chart(&file("fig12.png"), &fig12, &t12)?;
    super::preset_chart(&file("fig14.png"), &fig14, &t14)?;
    path_chart(
        &file("fig12_14_path.png"),
        &[("conventional (fig. 12)", &t12), ("WTDR (fig. 14)", &t14)],
        &base,
    )?;

    let [none, released, anchored] = anchor_runs(&base)?;
    let anchor_runs = [
        (none.0, &none.1),
        (released.0, &released.1),
        (anchored.0, &anchored.1),
    ];
    write_table(&file("fig14_anchor.csv"), runs_table(&anchor_runs))?;
    anchor_chart(&file("fig14_anchor.png"), &anchor_runs)?;
    let (none, released, anchored) = (none.1, released.1, anchored.1);
    let drift = |t: &Table| {
        col(t, "env_position")
            .iter()
            .zip(col(t, "y_measured"))
            .map(|(e, m)| (e - m).abs())
            .fold(0.0, f64::max)
    };
    let m_none = metrics(&none);
    let out_of_wall_force = |t: &Table| {
        col(t, "penetration")
            .iter()
            .zip(col(t, "f"))
            .filter(|(p, _)| **p < -2.0 * CONTACT_HYSTERESIS)
            .map(|(_, f)| *f)
            .fold(0.0, f64::max)
    };
    let (f_none, f_anchored) = (out_of_wall_force(&none), out_of_wall_force(&anchored));

    let (need, band) = normal_passivity(&base).map_err(e)?;

    let points: Vec<SweepPoint> = WallFollowSweep::robustness(&base).run().map_err(e)?;
    let sweep_csv = file("wall_follow_sweep.csv");
    write_table(&sweep_csv, sweep_table(&points))?;
    sweep_charts(out, &points)?;
    let count = |f: &dyn Fn(&SweepPoint) -> bool| points.iter().filter(|p| f(p)).count();
    let (n_paper, n_smoother, n_clearly, n_chatter) = (
        count(&|p| p.paper_holds()),
        count(&|p| p.wtdr_smoother()),
        count(&|p| p.wtdr_clearly_smoother()),
        count(&|p| p.conventional_chatters()),
    );

    // Chatter map over brake lag x press force, both methods.
    let cells: Vec<(usize, usize, SweepPoint)> = WallFollowSweep::chatter_map(&base)
        .run()
        .map_err(e)?
        .into_iter()
        .enumerate()
        .map(|(index, point)| {
            let (i, j) = chatter_coordinates(index);
            (i, j, point)
        })
        .collect();
    let grid = |f: &dyn Fn(&SweepPoint) -> f64| -> Vec<Vec<f64>> {
        let mut z = vec![vec![f64::NAN; MAP_PRESS.len()]; MAP_LAGS.len()];
        for (i, j, p) in &cells {
            z[*i][*j] = f(p);
        }
        z
    };
    let conv_tr = grid(&|p| p.conventional.contact_transitions as f64);
    let wtdr_tr = grid(&|p| p.wtdr.contact_transitions as f64);
    let cell = |f: &dyn Fn(usize, usize) -> f64| {
        let values = (0..MAP_LAGS.len()).flat_map(|i| (0..MAP_PRESS.len()).map(move |j| (i, j)));
        Column::Number(values.map(|(i, j)| f(i, j)).collect())
    };
    let chatter_csv = file("wall_follow_chatter.csv");
    write_table(
        &chatter_csv,
        Table::from_columns([
            ("brake_lag", cell(&|i, _| MAP_LAGS[i])),
            ("press_force", cell(&|_, j| MAP_PRESS[j])),
            ("conv_transitions", cell(&|i, j| conv_tr[i][j])),
            ("wtdr_transitions", cell(&|i, j| wtdr_tr[i][j])),
        ]),
    )?;
    let fixed = base.chatter_map_fixed();
    let [conv_map, diff_map] = chatter_heat_maps(&conv_tr, &wtdr_tr, &fixed_title(&fixed));
    for (name, map) in [
        ("wall_follow_chatter_conv.png", &conv_map),
        ("wall_follow_chatter_diff.png", &diff_map),
    ] {
        let png = file(name);
        chart::heat_map(&png, map).map_err(chart_error(&png))?;
    }
    let map_count = |f: &dyn Fn(&SweepPoint) -> bool| cells.iter().filter(|(_, _, p)| f(p)).count();
    let map_summary = json!({
        "brake_lags": MAP_LAGS.to_vec(), "press_forces": MAP_PRESS.to_vec(),
        "conventional_transitions": conv_tr, "wtdr_transitions": wtdr_tr,
        "cells": cells.len(),
        "fixed": fixed_json(&fixed),
        "conventional_chatters": map_count(&|p| p.conventional_chatters()),
        "wtdr_chatters": map_count(&|p| !p.wtdr_follows()),
        "paper_holds": map_count(&|p| p.paper_holds()),
    });

    let damping = |estimator| {
        contact_damping(&WallFollowParams {
            method: Method::Wtdr,
            estimator,
            ..base
        })
        .map_err(e)
    };
    let b_default = damping(base.estimator)?;
    let b_tustin = damping(Estimator::Tustin)?;
    let b_100 = damping(Estimator::Filtered {
        cutoff_hz: FILTER_HZ as f32,
    })?;
    // A first-order filter at fc delays a slow signal by tau_g = 1/(2 pi fc).
    let tau_g = 1.0 / (std::f64::consts::TAU * FILTER_HZ);
    let k_tau = base.stiffness * tau_g;
    let kt = base.stiffness * base.period;
    let fit = 2.0 * kt - kt * kt / (2.0 * base.wave_impedance);
    let (_, tustin_band) = normal_passivity(&WallFollowParams {
        estimator: Estimator::Tustin,
        ..base
    })
    .map_err(e)?;
    // WTDR's effect in contact is its damping: the conventional wall given the same damping,
    // the 2kT that bounds WTDR's contact damping with the Tustin estimate, and the damping
    // k * brake_lag that spans the brake's torque lag.
    let damped_wall = |wall_damping: f64| {
        run(&WallFollowParams {
            method: Method::Conventional,
            wall_damping,
            ..base
        })
        .map(|t| metrics(&t))
        .map_err(e)
    };
    let lag_damping = base.stiffness * base.brake_lag;
    let m_same = damped_wall(b_default)?;
    let m_lag = damped_wall(lag_damping)?;
    let two_kt = 2.0 * base.stiffness * base.period;
    let m_2kt = damped_wall(two_kt)?;
    let mut fig14 = metrics_json(&m14);
    fig14["contact_damping"] = num(b_default);
    fig14["contact_damping_tustin"] = num(b_tustin);
    fig14["contact_damping_filtered_100hz"] = num(b_100);
    fig14["required_damping"] = num(need);
    fig14["band"] = match band {
        Some(b) => json!({"b_min": num(b.lo), "b_max": b.hi.map(num)}),
        None => Value::Null,
    };
    let mut keys = Map::new();
    keys.insert("fig12".into(), metrics_json(&m12));
    keys.insert("fig14".into(), fig14);
    keys.insert(
        "wall_follow".into(),
        json!({
            "contact_hysteresis": CONTACT_HYSTERESIS,
            "conventional_with_wtdr_damping": {"wall_damping": num(b_default),
                                               "metrics": metrics_json(&m_same)},
            "conventional_with_2kt_damping": {"wall_damping": num(two_kt),
                                              "metrics": metrics_json(&m_2kt)},
            "conventional_with_lag_damping": {"wall_damping": num(lag_damping),
                                              "metrics": metrics_json(&m_lag)},
            "settle": SETTLE,
            "chatter_transitions": CHATTER_TRANSITIONS,
            "chatter_map": map_summary,
            "anchor": {"max_out_of_wall_force_unanchored": num(f_none),
                       "max_out_of_wall_force_anchored": num(f_anchored),
                       "first_contact_unanchored": num(m_none.first_contact),
                       "max_drift_unanchored": num(drift(&none)),
                       "max_drift_released": num(drift(&released)),
                       "max_drift_anchored": num(drift(&anchored))},
            "sweep": {"points": points.len(), "paper_holds": n_paper,
                      "wtdr_smoother": n_smoother, "wtdr_clearly_smoother": n_clearly,
                      "clearly_smoother_fraction": CLEARLY_SMOOTHER,
                      "conventional_chatters": n_chatter,
                      "rows": points.iter().map(|p| json!({
                          "parameter": p.parameter, "value": num(p.value),
                          "conventional": metrics_json(&p.conventional),
                          "wtdr": metrics_json(&p.wtdr),
                          "paper_holds": p.paper_holds(), "wtdr_smoother": p.wtdr_smoother(),
                          "wtdr_clearly_smoother": p.wtdr_clearly_smoother()})).collect::<Vec<_>>()},
        }),
    );

    let chatter = m12.contact_transitions >= CHATTER_TRANSITIONS;
    let chatter_points = points
        .iter()
        .filter(|p| p.conventional_chatters())
        .map(|p| format!("{} = {}", p.parameter, p.value))
        .collect::<Vec<_>>()
        .join(", ");
    let why12 = if chatter {
        format!(
            "at least {CHATTER_TRANSITIONS} switches count as chatter: the handle leaves the wall \
             and comes back"
        )
    } else {
        format!(
            "fewer than {CHATTER_TRANSITIONS} switches in the default scene; the sweep finds \
             chatter at: {chatter_points}"
        )
    };
    report.row(
        "Fig. 12: conventional interface, contact/non-contact switches after first contact",
        "repeated (chatter)",
        format!("{} switches", m12.contact_transitions),
        if chatter {
            Verdict::Matches
        } else {
            Verdict::Differs
        },
        why12,
    );
    let fig = SweepPoint {
        parameter: "default",
        value: 1.0,
        conventional: m12,
        wtdr: m14,
    };
    let smoother = fig.wtdr_clearly_smoother();
    let quarter = chart::short((1.0 - CLEARLY_SMOOTHER) * 100.0);
    report.row(
        "Fig. 14: WTDR, penetration spread and y-velocity RMS against fig. 12",
        "smooth path, steady penetration, y velocity near zero",
        format!(
            "{} switches; std {:.3} mm (conv. {:.3}); ydot RMS {:.4} m/s (conv. {:.4})",
            m14.contact_transitions,
            m14.penetration_std * 1e3,
            m12.penetration_std * 1e3,
            m14.y_velocity_rms,
            m12.y_velocity_rms
        ),
        if smoother {
            Verdict::Matches
        } else {
            Verdict::Differs
        },
        if smoother {
            format!("spread and RMS at least {quarter} % below the conventional interface's")
        } else if fig.wtdr_smoother() {
            format!(
                "WTDR is smoother, but by less than {quarter} %{}",
                if m14.contact_transitions >= CHATTER_TRANSITIONS {
                    ": it leaves the wall too"
                } else {
                    ""
                }
            )
        } else {
            "WTDR is not smoother than the conventional interface here".to_string()
        },
    );
    report.row(
        "WTDR's damping along the normal in contact (fit of f_d to a sinusoid, device_sim::wall_follow::contact_damping)",
        "\"the effect of positive damping\" (section 4)",
        format!(
            "{b_default:.2} N·s/m with the scene's {} estimate; {b_tustin:.2} with Tustin, \
             {b_100:.2} with a 100 Hz filter",
            base.estimator.name()
        ),
        if b_default > 0.0 {
            Verdict::Matches
        } else {
            Verdict::Differs
        },
        format!(
            "the environment integrates the estimated velocity: an estimate delayed by tau_g takes \
             k tau_g from the damping; at {FILTER_HZ} Hz tau_g = {:.2} ms and k tau_g = {k_tau:.1} \
             N·s/m, against {:.1} N·s/m lost from Tustin's damping{}",
            tau_g * 1e3,
            b_tustin - b_100,
            if b_100 < 0.2 * b_tustin {
                ", so a heavily filtered estimate leaves WTDR almost a plain spring"
            } else {
                ""
            }
        ),
    );
    let brief = |m: &ContactMetrics| {
        format!(
            "{} switches, std {:.3} mm, ydot RMS {:.4} m/s",
            m.contact_transitions,
            m.penetration_std * 1e3,
            m.y_velocity_rms
        )
    };
    report.row(
        "Conventional wall given WTDR's contact damping (default scene)",
        "(not in paper)",
        format!(
            "B = {b_default:.2} N·s/m: {}; WTDR: {}; B = 2kT = {two_kt:.0} N·s/m: {}; \
             B = k x brake lag = {lag_damping:.0} N·s/m: {}",
            brief(&m_same),
            brief(&m14),
            brief(&m_2kt),
            brief(&m_lag)
        ),
        Verdict::New,
        format!(
            "with the Tustin estimate WTDR's contact damping is {b_tustin:.2} N·s/m against \
             2kT - (kT)^2/(2b) = {fit:.2} N·s/m ({}), below 2kT at any b; the conventional wall \
             with B = 2kT {}",
            if close(b_tustin, fit, 0.02) {
                "within 2 %"
            } else {
                "not within 2 %"
            },
            if m_2kt.contact_transitions >= CHATTER_TRANSITIONS {
                "still chatters here"
            } else {
                "does not chatter here"
            }
        ),
    );
    report.row(
        "Robustness of figs. 12/14 over unstated parameters",
        "(not in paper)",
        format!(
            "conventional chatters and WTDR does not at {n_paper} of {} points; WTDR smoother at {n_smoother}, by {quarter} % or more at {n_clearly}; conventional chatters at {n_chatter}",
            points.len()
        ),
        Verdict::New,
        "wall_follow_sweep.csv: masses, hand stiffness and press, brake torque and lag, encoder, hand speed, k1, hand sensor, wave impedance, velocity estimator",
    );
    report.row(
        "Chatter map: brake lag 0-30 ms x press force 0.5-6 N",
        "(not in paper)",
        format!(
            "conventional chatters in {} of {} cells, WTDR in {}; the paper's conclusion holds in {}",
            map_count(&|p| p.conventional_chatters()),
            cells.len(),
            map_count(&|p| !p.wtdr_follows()),
            map_count(&|p| p.paper_holds())
        ),
        Verdict::New,
        "wall_follow_chatter.csv, wall_follow_chatter_conv.png, wall_follow_chatter_diff.png",
    );
    report.section(
        "Two-link passive brake device (figs. 10-14)",
        format!(
            "Scene `wall_follow` (`wtdr scene wall_follow`): the two-link arm of fig. 10 \
             (l1 = l2 = 0.15 m, k2 = {k2}) with rigid links, two brakes whose torque follows the \
             current with a first-order lag and holds or slips as Karnopp's model says, \
             encoders on the brake shafts, a hand that moves the handle along +x while pressing \
             toward the wall y = {wall_y} m (k = {k_kn} kN/m, b = {b} N·s/m), {rate} kHz controller. Every \
             value the paper does not give is in `WallFollowParams` with its reason.\n\n\
             Contact switches are counted on the exact handle position with a hysteresis of \
             ±{hyst} mm; spreads and RMS are taken from the first contact + {SETTLE} s to the \
             end.\n\n\
             The normal direction runs the 1-DOF renderer with a {est} velocity estimate{cut}; \
             eq. (13) asks {need:.1} N·s/m of device damping from it ({band}). With the Tustin \
             estimate the band is {tustin_band}.\n\n\
             WTDR's environment integrates the estimated velocity, so the estimate's delay \
             tau_g lags its spring and takes k tau_g from the damping WTDR shows in contact: \
             {b_tustin:.2} N·s/m with Tustin, {b_default:.2} with the scene's estimate, \
             {b_100:.2} with a {FILTER_HZ} Hz filter. In this \
             task the conventional wall with that damping added gives {same_sw} switches and a \
             {same_std:.3} mm spread with B = {b_default:.2} N·s/m, against WTDR's {w_sw} and \
             {w_std:.3} mm ({same_verdict}); with the Tustin estimate WTDR's contact \
             damping is {b_tustin:.2} N·s/m against 2kT - (kT)^2/(2b) = {fit:.2}, below \
             2kT = {two_kt:.0} N·s/m at any b, and the conventional wall with B = 2kT {kt_verdict} \
             ({kt_sw} switches); with B = k x lag = {lag_damping:.0} N·s/m, the damping that spans \
             the brake's {lag_ms} ms torque lag, it {lag_verdict} ({lag_sw} switches, \
             {lag_std:.3} mm). docs/wall-follow-findings.md has the review behind these numbers.\n\n\
             Anchoring (`fig14_anchor.png`, the hand lets go at {release} s): without an anchor \
             up to {f_none:.1} N of desired force acts outside the wall and the environment \
             drifts up to {d_none:.2} mm from the measured position (first contact: {fc_none}). \
             Anchored in free space (environment put at the measured \
             position, waves at their free-motion values, force zero outside the wall) the \
             environment stays within {d_anch:.2} mm of the measured position in contact and \
             the out-of-wall force is {f_anchored:.1} N; the default scene {anchor_use} this anchor.\n\n\
             ![path](fig12_14_path.png)\n\n{reproduce_only}\n\n\
             ![fig. 12](fig12.png)\n\n{regen12}\n\n![fig. 14](fig14.png)\n\n{regen14}\n\n\
             ![anchor](fig14_anchor.png)\n\n\
             ![sweep, penetration spread](wall_follow_sweep_penetration.png)\n\n\
             ![sweep, contact switches](wall_follow_sweep_switches.png)\n\n\
             ![chatter, conventional](wall_follow_chatter_conv.png)\n\n\
             ![chatter, WTDR minus conventional](wall_follow_chatter_diff.png)\n\n\
             *Regenerate:* `wtdr reproduce --out DIR` (the anchoring, the sweep and the chatter \
             maps have no command of their own)",
            reproduce_only = super::REPRODUCE_ONLY,
            regen12 = super::regenerate_preset("fig12"),
            regen14 = super::regenerate_preset("fig14"),
            hyst = CONTACT_HYSTERESIS * 1e3,
            k2 = base.k2,
            wall_y = base.wall_y,
            k_kn = base.stiffness / 1e3,
            b = base.wave_impedance,
            rate = chart::short(1e-3 / base.period),
            est = base.estimator.name(),
            cut = match base.estimator {
                Estimator::Filtered { cutoff_hz } => format!(" ({cutoff_hz} Hz)"),
                _ => String::new(),
            },
            same_sw = m_same.contact_transitions,
            same_std = m_same.penetration_std * 1e3,
            w_sw = m14.contact_transitions,
            w_std = m14.penetration_std * 1e3,
            lag_ms = base.brake_lag * 1e3,
            lag_sw = m_lag.contact_transitions,
            lag_std = m_lag.penetration_std * 1e3,
            kt_sw = m_2kt.contact_transitions,
            band = band_text(
                band,
                |lo, hi| format!("passive b from {lo} to {hi} N·s/m"),
                "no passive b"
            ),
            tustin_band = band_text(
                tustin_band,
                |lo, hi| format!("{lo} - {hi} N·s/m: WTDR is passive in contact"),
                "empty"
            ),
            same_verdict = if m_same.contact_transitions.abs_diff(m14.contact_transitions) <= 2
                && close(m_same.penetration_std, m14.penetration_std, 0.25)
            {
                "WTDR behaves as the conventional wall with its contact damping added"
            } else {
                "WTDR does not behave as the conventional wall with its contact damping added"
            },
            kt_verdict = if m_2kt.contact_transitions >= CHATTER_TRANSITIONS {
                "still chatters"
            } else {
                "does not chatter"
            },
            lag_verdict = if m_lag.contact_transitions >= CHATTER_TRANSITIONS {
                "chatters"
            } else {
                "does not chatter"
            },
            release = RELEASE_TIME,
            anchor_use = if base.anchor == Anchor::FreeSpace { "uses" } else { "does not use" },
            d_none = drift(&none) * 1e3,
            d_anch = drift(&anchored) * 1e3,
            fc_none = if m_none.first_contact.is_finite() {
                format!("{:.3} s", m_none.first_contact)
            } else {
                "never".to_string()
            },
        ),
    );
    Ok(keys)
}
