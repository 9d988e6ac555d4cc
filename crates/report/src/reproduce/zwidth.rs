//! The Z-width chart of every method (`wtdr zwidth`, and its step of `wtdr reproduce`): the
//! PNG of the stable and passive sets over `(B, k)` with Colgate's bound and eq. (29) drawn
//! over them, the passive-impedance envelope against frequency, the edges as CSV, the fixed
//! parameters and counts as JSON, and the REPORT.md section.

use super::one_dof::maps::{fixed_json, fixed_title};
use crate::chart::{self, Axis, EnvelopeChart, EnvelopeSeries, Overlay, ZwidthChart, ZwidthPanel};
use crate::error::{chart_error, model_error, write_error, Error};
use crate::markdown::Report;
use crate::reproduce::{create_out_dir, Progress};
use crate::summary::{num, write_summary};
use device_sim::grid_fixed::FixedParam;
use device_sim::stability::{Category, GridAxis, SweepParam};
use device_sim::table::Column;
use device_sim::wall1d::{Wall1dMethod, Wall1dParams};
use device_sim::zwidth::{MethodZwidth, WtdrRule, Zwidth, ZwidthResult};
use device_sim::Table;
use serde_json::{json, Value};
use std::path::Path;
use wtdr_core::passivity::colgate_max_stiffness;

/// Stiffness range of the default chart, N/m: two decades either side of the paper's 10 kN/m.
pub const STIFFNESS_RANGE: (f64, f64) = (1e2, 1e6);
/// Virtual damping range of the default chart, N·s/m: up to four times the paper's kT/2 =
/// 5 N·s/m. The controller refuses B < 0 (an active damper), so Colgate's |B| is B here.
pub const DAMPING_RANGE: (f64, f64) = (0.0, 20.0);
/// Frequencies of the default envelope, Hz (up to 0.95 of the Nyquist frequency at 1 kHz).
pub const FREQUENCY_RANGE: (f64, f64) = (1.0, 475.0);
/// Frequencies in the envelope.
pub const FREQUENCIES: usize = 48;

/// The chart at the paper's device (m_d = 1 kg, no device damping, T = 1 ms, the Tustin
/// estimate, f_h = 3 N) on `cells = (n_k, n_B)` cells, `damped` adding `wall1d`'s default
/// device damping.
pub fn paper_zwidth(cells: (usize, usize), duration: f64) -> Zwidth {
    let base = Wall1dParams::paper(Wall1dMethod::Conventional);
    Zwidth {
        base,
        stiffness: GridAxis {
            param: SweepParam::Stiffness,
            lo: STIFFNESS_RANGE.0,
            hi: STIFFNESS_RANGE.1,
            n: cells.0,
            log: true,
        },
        damping: GridAxis {
            param: SweepParam::Stiffness,
            lo: DAMPING_RANGE.0,
            hi: DAMPING_RANGE.1,
            n: cells.1,
            log: false,
        },
        added_damping: device_sim::wall1d::DEFAULT_DAMPED_DAMPING,
        duration,
        rule: WtdrRule::default(),
        frequencies: GridAxis {
            param: SweepParam::Period,
            lo: FREQUENCY_RANGE.0,
            hi: FREQUENCY_RANGE.1,
            n: FREQUENCIES,
            log: true,
        },
    }
}

/// What every cell shares: the device and scene, without the chart's own axes and method.
pub fn fixed(z: &Zwidth) -> Vec<FixedParam> {
    let Ok(g) = z.row_grid(Wall1dMethod::Conventional, 0) else {
        return Vec::new();
    };
    g.fixed()
        .into_iter()
        .filter(|f| !matches!(f.key, "method" | "wall_damping"))
        .collect()
}

/// The fixed parameters of the envelope: those of [`fixed`] that the passive set depends on.
/// Eq. (13) (`wtdr_core::analysis::required_damping`) reads the implemented controller and the
/// device damping only, not the device's mass, the run length or the hand, so those are left
/// out.
pub fn envelope_fixed(z: &Zwidth) -> Vec<FixedParam> {
    fixed(z)
        .into_iter()
        .filter(|f| f.key != "mass" && f.key != "duration" && !f.key.starts_with("hand_"))
        .collect()
}

/// The edges of every method's sets, one row per method and `B`.
pub fn edges_table(r: &ZwidthResult) -> Table {
    let z = &r.spec;
    let t = z.base.controller.period as f64;
    let (mut method, mut bw, mut bd, mut stable, mut passive, mut colgate) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for m in &r.methods {
        for j in 0..z.damping.n {
            let b = z.damping.value(j);
            method.push(m.method.name().to_string());
            bw.push(b);
            bd.push(m.device_damping);
            stable.push(m.stable_edge(z, j).unwrap_or(f64::NAN));
            passive.push(m.passive_edge(z, j).unwrap_or(f64::NAN));
            colgate.push(colgate_max_stiffness(m.device_damping, t, b).unwrap_or(f64::NAN));
        }
    }
    let columns = [
        ("method", Column::Text(method)),
        ("wall_damping", Column::Number(bw)),
        ("device_damping", Column::Number(bd)),
        ("stable_k_max", Column::Number(stable)),
        ("passive_k_max", Column::Number(passive)),
        ("colgate_k_max", Column::Number(colgate)),
    ];
    // Equal lengths, method names without commas: always a valid table.
    Table::from_columns(columns).unwrap_or_default()
}

/// The passive-impedance envelope, one row per linear method and frequency.
pub fn envelope_table(r: &ZwidthResult) -> Table {
    let z = &r.spec;
    let (mut method, mut freq, mut lo, mut hi) = (vec![], vec![], vec![], vec![]);
    for m in r.methods.iter().filter(|m| m.required.is_some()) {
        for f in 0..z.frequencies.n {
            let e = m.envelope(z, f);
            method.push(m.method.name().to_string());
            freq.push(z.frequencies.value(f));
            lo.push(e.map_or(f64::NAN, |e| e.0));
            hi.push(e.map_or(f64::NAN, |e| e.1));
        }
    }
    let columns = [
        ("method", Column::Text(method)),
        ("frequency", Column::Number(freq)),
        ("impedance_min", Column::Number(lo)),
        ("impedance_max", Column::Number(hi)),
    ];
    Table::from_columns(columns).unwrap_or_default()
}

/// Panel title of a method: its name and the device damping it runs on.
fn panel_title(z: &Zwidth, m: &MethodZwidth) -> String {
    let tail = match m.method {
        Wall1dMethod::Wtdr => format!(", b = {:.3} kT", z.rule.ratio().unwrap_or(f64::NAN)),
        Wall1dMethod::Tdpa | Wall1dMethod::TdpaVelocity => ", no eq. (13): nonlinear".into(),
        _ => String::new(),
    };
    format!(
        "{}: b_d = {} N·s/m{tail}",
        m.method.name(),
        chart::short(m.device_damping)
    )
}

/// The Z-width PNG's content.
pub fn chart_of(r: &ZwidthResult, title: &str) -> ZwidthChart {
    let z = &r.spec;
    let t = z.base.controller.period as f64;
    let x = Axis {
        label: "virtual wall damping B (N·s/m)".into(),
        values: z.damping.values(),
        log: false,
    };
    let y = Axis {
        label: "wall stiffness k (N/m)".into(),
        values: z.stiffness.values(),
        log: true,
    };
    let k_lo = z.stiffness.lo.min(z.stiffness.hi);
    let panels = r
        .methods
        .iter()
        .map(|m| {
            let (nb, nk) = (z.damping.n, z.stiffness.n);
            let cells = (0..nb)
                .map(|j| (0..nk).map(|i| m.cells[j][i].category()).collect())
                .collect();
            let passive = if m.required.is_some() {
                (0..nb)
                    .map(|j| (0..nk).map(|i| m.passive(j, i) == Some(true)).collect())
                    .collect()
            } else {
                Vec::new()
            };
            // Colgate's line, sampled finely in B; points below the axis are left out.
            let (b0, b1) = (z.damping.lo, z.damping.hi);
            let colgate: Vec<(f64, f64)> = (0..=400)
                .map(|s| b0 + (b1 - b0) * s as f64 / 400.0)
                .filter_map(|b| colgate_max_stiffness(m.device_damping, t, b).map(|k| (b, k)))
                .filter(|&(_, k)| k >= k_lo)
                .collect();
            let mut overlays = vec![Overlay::Path(
                colgate.clone(),
                "Colgate: b_d > kT/2 + |B| (below the line)".into(),
            )];
            if m.method == Wall1dMethod::Wtdr && b0 <= 0.0 && b1 >= 0.0 {
                overlays.push(Overlay::Vertical(
                    0.0,
                    format!(
                        "eq. (29) applies at B = 0: passive for every k ({})",
                        z.rule.text()
                    ),
                ));
            }
            let mut title = panel_title(z, m);
            if colgate.is_empty() {
                title.push_str(", Colgate: no k");
            }
            ZwidthPanel {
                title,
                cells,
                passive,
                overlays,
            }
        })
        .collect();
    ZwidthChart {
        title: format!("{title} ({})", fixed_title(&fixed(z))),
        x,
        y,
        panels,
    }
}

/// The envelope PNG's content.
pub fn envelope_of(r: &ZwidthResult) -> EnvelopeChart {
    let z = &r.spec;
    let freqs = z.frequencies.values();
    let mut series = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for m in r.methods.iter().filter(|m| m.required.is_some()) {
        let points: Vec<(f64, f64, f64)> = (0..freqs.len())
            .filter_map(|f| m.envelope(z, f).map(|(a, b)| (freqs[f], a, b)))
            .collect();
        for p in &points {
            if p.1 > 0.0 {
                lo = lo.min(p.1);
            }
            hi = hi.max(p.2);
        }
        let name = if points.is_empty() {
            format!("{}: no passive cell", m.method.name())
        } else {
            m.method.name().to_string()
        };
        series.push(EnvelopeSeries { name, points });
    }
    if !(lo.is_finite() && hi > lo) {
        (lo, hi) = (1.0, 10.0);
    }
    let y = GridAxis {
        param: SweepParam::Stiffness,
        lo,
        hi,
        n: 40,
        log: true,
    };
    EnvelopeChart {
        title: format!(
            "Passive impedance |Z| = |H(e^jωT)|/ω over each method's passive (k, B) set ({})",
            fixed_title(&envelope_fixed(z))
        ),
        x: Axis {
            label: "frequency (Hz)".into(),
            values: freqs,
            log: true,
        },
        y: Axis {
            label: "|Z| (N·s/m)".into(),
            values: y.values(),
            log: true,
        },
        series,
    }
}

/// The JSON of a chart: fixed parameters, axes, the WTDR rule, and per method the device
/// damping, the counts and the edges.
pub fn summary(r: &ZwidthResult) -> Value {
    let z = &r.spec;
    let t = z.base.controller.period as f64;
    let axis = |a: &GridAxis| json!({"lo": a.lo, "hi": a.hi, "n": a.n, "log": a.log});
    let methods: serde_json::Map<String, Value> = r
        .methods
        .iter()
        .map(|m| {
            let nb = z.damping.n;
            let edge = |e: &dyn Fn(usize) -> Option<f64>| -> Vec<Value> {
                (0..nb).map(|j| e(j).map_or(Value::Null, num)).collect()
            };
            let stable: usize = m.stable.iter().flatten().filter(|&&s| s).count();
            let passive = m.required.as_ref().map(|_| m.passive_cells(z).len());
            (
                m.method.name().to_string(),
                json!({
                    "device_damping": num(m.device_damping),
                    "stable_cells": stable,
                    "passive_cells": passive,
                    "stable_k_max": edge(&|j| m.stable_edge(z, j)),
                    "passive_k_max": edge(&|j| m.passive_edge(z, j)),
                    "colgate_k_max": edge(&|j| colgate_max_stiffness(m.device_damping, t, z.damping.value(j))),
                }),
            )
        })
        .collect();
    json!({
        "stiffness": axis(&z.stiffness),
        "wall_damping": axis(&z.damping),
        "wall_damping_values": z.damping.values(),
        "frequency": axis(&z.frequencies),
        "duration": z.duration,
        "added_damping_damped": z.added_damping,
        "wtdr_rule": z.rule.text(),
        "wtdr_ratio": num(z.rule.ratio().unwrap_or(f64::NAN)),
        "fixed": fixed_json(&fixed(z)),
        "methods": methods,
    })
}

/// Computes `z` and writes `DIR/NAME.png` (the chart), `NAME_envelope.png`, `NAME.csv` (the
/// edges), `NAME_envelope.csv` and `NAME.json`.
pub fn zwidth_to_files(
    dir: &Path,
    name: &str,
    title: &str,
    z: &Zwidth,
    progress: Progress<'_>,
) -> Result<ZwidthResult, Error> {
    z.validate().map_err(model_error("zwidth"))?;
    create_out_dir(dir)?;
    let r = z.run(progress).map_err(model_error("zwidth"))?;
    let path = |s: &str| dir.join(format!("{name}{s}"));
    for (table, suffix) in [
        (edges_table(&r), ".csv"),
        (envelope_table(&r), "_envelope.csv"),
    ] {
        let p = path(suffix);
        table.write_csv_file(&p).map_err(write_error(&p))?;
    }
    let png = path(".png");
    chart::zwidth_chart(&png, &chart_of(&r, title)).map_err(chart_error(&png))?;
    let env = path("_envelope.png");
    chart::envelope_chart(&env, &envelope_of(&r)).map_err(chart_error(&env))?;
    let json_path = path(".json");
    write_summary(&json_path, &summary(&r)).map_err(write_error(&json_path))?;
    Ok(r)
}

/// The `wtdr zwidth` command line that computes `z` (a chart of [`paper_zwidth`]) into `DIR`.
pub fn zwidth_command(z: &Zwidth) -> String {
    format!(
        "wtdr zwidth --k-range {},{} --nk {} --b-range {},{} --nb {} --duration {} --out DIR",
        z.stiffness.lo,
        z.stiffness.hi,
        z.stiffness.n,
        z.damping.lo,
        z.damping.hi,
        z.damping.n,
        z.duration
    )
}

/// Title of the default chart.
pub const TITLE: &str = "Z-width: stable and passive walls";

/// Largest stiffness of the stable (passive) set at the row of `B` nearest to 0, and over
/// every row: `(at B = 0, any B)`, N/m.
fn widest(m: &MethodZwidth, z: &Zwidth, passive: bool) -> (Option<f64>, Option<f64>) {
    let edge = |j| {
        if passive {
            m.passive_edge(z, j)
        } else {
            m.stable_edge(z, j)
        }
    };
    let j0 = (0..z.damping.n)
        .min_by(|&a, &b| {
            z.damping
                .value(a)
                .abs()
                .total_cmp(&z.damping.value(b).abs())
        })
        .unwrap_or(0);
    let any = (0..z.damping.n).filter_map(edge).reduce(f64::max);
    (edge(j0), any)
}

/// The `wtdr reproduce` step: the chart at the paper's device on `cells`, written as
/// `zwidth.*` into `out`, its section added to `report`; returns the JSON summary.
pub fn reproduce(
    out: &Path,
    cells: (usize, usize),
    report: &mut Report,
    progress: Progress<'_>,
) -> Result<Value, Error> {
    let z = paper_zwidth(cells, device_sim::presets::MAP_DURATION);
    let r = zwidth_to_files(out, "zwidth", TITLE, &z, progress)?;
    let text = |v: Option<f64>| {
        v.map_or("none on the grid".to_string(), |k| {
            format!("{} N/m", chart::short(k))
        })
    };
    let mut rows = String::from(
        "| method | b_d (N·s/m) | stable k_max at B = 0 | stable k_max, any B | passive k_max at B = 0 | passive k_max, any B |\n|---|---|---|---|---|---|\n",
    );
    for m in &r.methods {
        let (s0, sa) = widest(m, &z, false);
        let (p0, pa) = if m.required.is_some() {
            let (a, b) = widest(m, &z, true);
            (text(a), text(b))
        } else {
            ("n/a (nonlinear)".into(), "n/a (nonlinear)".into())
        };
        rows.push_str(&format!(
            "| {} | {} | {} | {} | {p0} | {pa} |\n",
            m.method.name(),
            chart::short(m.device_damping),
            text(s0),
            text(sa)
        ));
    }
    let (conv, wtdr) = (
        r.method(Wall1dMethod::Conventional),
        r.method(Wall1dMethod::Wtdr),
    );
    let ratio_line = match (conv, wtdr) {
        (Some(c), Some(w)) => {
            let (_, cs) = widest(c, &z, false);
            let (_, ws) = widest(w, &z, false);
            let (w0, _) = widest(w, &z, true);
            match (cs, ws) {
                (Some(c), Some(w)) => format!(
                    "Over every B of the grid the conventional wall renders stably up to k = {} N/m, \
                     WTDR up to k = {} N/m: {:.3}× the stiffness{}. ",
                    chart::short(c),
                    chart::short(w),
                    w / c,
                    if w0.is_some() {
                        ", and WTDR is passive at B = 0 where the conventional wall on this undamped device never is"
                    } else {
                        ""
                    }
                ),
                _ => String::new(),
            }
        }
        _ => String::new(),
    };
    let k_top = z.stiffness.lo.max(z.stiffness.hi);
    // How far the disagreeing cells of the damped wall lie outside the unit circle.
    let excess = r
        .method(Wall1dMethod::Damped)
        .into_iter()
        .flat_map(|m| m.cells.iter().flatten())
        .filter(|c| c.category() == Category::SimStableRadiusUnstable)
        .filter_map(|c| c.radius)
        .map(|rho| rho - 1.0)
        .fold(0.0, f64::max);
    report.section(
        "Z-width: the walls each method renders",
        format!(
            "The Z-width chart (Colgate and Brown) at the paper's device: m_d = 1 kg, b_d = 0, \
             T = 1 ms, Tustin velocity, f_h = 3 N; k from {} to {} N/m (log, {} values), virtual \
             wall damping B from {} to {} N·s/m ({} values); `damped` adds b_d = {} N·s/m; WTDR's b \
             per k: {} = {:.4}·kT. Two sets per method (Colonnese and Chan's Z-qualities): \
             **stable** (both judges of the stability maps, {} s runs, for this mass) and **passive** \
             (eq. (13) on the implemented controller with spring k and damper B: b_d above its \
             largest right-hand side; no mass enters, so it holds for any device mass). \
             TDPA is not linear and has no eq. (13) set. A k_max equal to {} N/m is the top of the grid: the set \
             reaches beyond it.\n\n{rows}\n{ratio_line}\
             With the Tustin estimate the damper's own discretisation is passive: eq. (13) gives \
             b_d > kT/2 − B where Colgate's bound says b_d > kT/2 + B, so the conventional and damped passive edges \
             lie on Colgate's line only at B = 0 and above it for B > 0; with the backward \
             difference they lie on it for every B (`tests/zwidth.rs`). The controller refuses B < 0 \
             (an active damper), so the chart starts at B = 0. Cells where the two judges disagree are drawn \
             in the stability maps' colours: with device damping and B > 0 the Tustin estimate's pole at \
             z = −1 moves just outside the unit circle (the damped method's spectral radius exceeds 1 by at \
             most {:.1e} on this grid), a growth far too slow for a {} s run to show, so its \
             simulations are stable where its spectral radius is not.\n\n\
             ![](zwidth.png)\n\n![](zwidth_envelope.png)\n\n{}",
            chart::short(z.stiffness.lo),
            chart::short(z.stiffness.hi),
            z.stiffness.n,
            chart::short(z.damping.lo),
            chart::short(z.damping.hi),
            z.damping.n,
            chart::short(z.added_damping),
            z.rule.text(),
            z.rule.ratio().unwrap_or(f64::NAN),
            z.duration,
            chart::short(k_top),
            excess,
            z.duration,
            super::regenerate(&zwidth_command(&z)),
        ),
    );
    Ok(summary(&r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use device_sim::wall1d::Hand;

    #[test]
    fn the_envelope_title_names_only_what_the_passive_set_depends_on() {
        // Two charts that differ in the device's mass, the run length and the hand force: their
        // stable sets may differ, their passive sets (eq. (13)'s required damping of every
        // cell) must not, and neither may the envelope's title.
        let a = paper_zwidth((3, 2), 0.05);
        let mut b = paper_zwidth((3, 2), 0.08);
        b.base.mass = 7.5;
        b.base.hand = Hand::Force(11.0);
        let (ra, rb) = (a.run(&|_, _| ()).unwrap(), b.run(&|_, _| ()).unwrap());
        for (ma, mb) in ra.methods.iter().zip(&rb.methods) {
            assert_eq!(ma.required, mb.required, "{}", ma.method.name());
        }
        assert!(ra.methods.iter().any(|m| m.required.is_some()));
        let (ta, tb) = (fixed_title(&fixed(&a)), fixed_title(&fixed(&b)));
        assert_ne!(
            ta, tb,
            "the stable chart's title names the mass and the run length"
        );
        let (ea, eb) = (
            fixed_title(&envelope_fixed(&a)),
            fixed_title(&envelope_fixed(&b)),
        );
        assert_eq!(ea, eb);
        // What it does depend on stays: the period and the velocity estimate.
        assert!(
            ea.contains("T = 1 ms") && ea.contains("tustin velocity"),
            "{ea}"
        );
        assert!(
            !ea.contains("m_d") && !ea.contains("runs") && !ea.contains("f_h"),
            "{ea}"
        );
    }
}
