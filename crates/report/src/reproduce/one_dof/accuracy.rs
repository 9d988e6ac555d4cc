//! Accuracy against speed: every method at every sample rate of [`RATES_HZ`], measured by
//! `device_sim::accuracy` (impedance error, steady penetration error, energy injected) and
//! timed per controller step; written as `accuracy_speed.csv` and `accuracy_speed.png`.

use crate::chart::{self, LabeledPoint, PointSeries, ScatterPanel};
use crate::error::{chart_error, model_error, write_error, Error};
use device_sim::accuracy::{impedance_error, params_at, steady_errors, step_costs_ns};
use device_sim::table::Column;
use device_sim::wall1d::{Wall1dMethod, Wall1dParams};
use device_sim::Table;
use std::path::Path;

/// Sample rates of the chart, Hz.
pub const RATES_HZ: [f64; 6] = [500.0, 1000.0, 2000.0, 5000.0, 10_000.0, 20_000.0];

/// One point of the chart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccuracyPoint {
    /// Method.
    pub method: Wall1dMethod,
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// (a) RMS relative impedance error over [`device_sim::accuracy::BAND_HZ`].
    pub impedance_error: f64,
    /// (b) RMS relative penetration error over the last second.
    pub penetration_error: f64,
    /// (c) energy injected, J.
    pub energy_injected: f64,
    /// Wall-clock cost of one controller step, ns.
    pub step_ns: f64,
}

impl AccuracyPoint {
    /// CPU time per second of rendering, µs/s.
    pub fn cost_us_per_s(&self) -> f64 {
        self.step_ns * self.rate_hz * 1e-3
    }
}

/// Every method at every rate of `rates`.
pub fn chart_points(
    rates: &[f64],
    n_freq: usize,
    timing_samples: usize,
) -> Result<Vec<AccuracyPoint>, wtdr_core::Error> {
    let mut out = Vec::new();
    let at_1k: Vec<Wall1dParams> = Wall1dMethod::ALL
        .iter()
        .map(|&m| params_at(m, 1000.0))
        .collect();
    let costs = step_costs_ns(&at_1k, timing_samples)?;
    for (method, ns) in Wall1dMethod::ALL.into_iter().zip(costs) {
        for &rate in rates {
            let p = params_at(method, rate);
            let (pen, inj) = steady_errors(&p)?;
            out.push(AccuracyPoint {
                method,
                rate_hz: rate,
                impedance_error: impedance_error(&p, n_freq)?,
                penetration_error: pen,
                energy_injected: inj,
                step_ns: ns,
            });
        }
    }
    Ok(out)
}

/// The span of [`RATES_HZ`] in kHz, e.g. `0.5-20 kHz`.
pub fn rates_text() -> String {
    let (lo, hi) = (RATES_HZ[0], RATES_HZ[RATES_HZ.len() - 1]);
    format!("{}-{} kHz", chart::short(lo / 1e3), chart::short(hi / 1e3))
}

/// The sentence the accuracy table supports, chosen from its numbers: WTDR against the
/// conventional wall at 1 kHz (the paper's rate), and the methods that inject no energy at any
/// rate.
pub fn conclusion(pts: &[AccuracyPoint]) -> String {
    let at = |m: Wall1dMethod| pts.iter().find(|p| p.method == m && p.rate_hz == 1e3);
    let mut s = String::new();
    if let (Some(w), Some(c)) = (at(Wall1dMethod::Wtdr), at(Wall1dMethod::Conventional)) {
        let relation = |a: f64, b: f64| if a < b { "below" } else { "above" };
        s.push_str(&format!(
            "At 1 kHz, the paper's rate, WTDR injects {:.3e} J against the conventional wall's \
             {:.3e} J, with a penetration error of {:.3e} against {:.3e}; its impedance error, \
             {:.3e}, lies {} the conventional wall's {:.3e}.",
            w.energy_injected,
            c.energy_injected,
            w.penetration_error,
            c.penetration_error,
            w.impedance_error,
            relation(w.impedance_error, c.impedance_error),
            c.impedance_error,
        ));
    }
    let energy = |m: Wall1dMethod| {
        pts.iter()
            .filter(move |p| p.method == m)
            .map(|p| p.energy_injected)
    };
    let wtdr_max = energy(Wall1dMethod::Wtdr).fold(f64::NAN, f64::max);
    let conv_min = energy(Wall1dMethod::Conventional).fold(f64::NAN, f64::min);
    if wtdr_max.is_finite() && conv_min.is_finite() {
        s.push_str(&format!(
            " Over every rate WTDR injects at most {wtdr_max:.1e} J, the conventional wall at \
             least {conv_min:.1e} J."
        ));
    }
    s
}

fn accuracy_chart(path: &Path, pts: &[AccuracyPoint]) -> Result<(), Error> {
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
        &format!(
            "Accuracy against speed: each method at {} (labels), b/(kT) = {}, b_d/(kT) = {}",
            rates_text(),
            device_sim::accuracy::WTDR_RATIO,
            device_sim::accuracy::DAMPED_RATIO
        ),
        "cost = measured ns per controller step x sample rate; lower-left is better",
        &panels,
    )
    .map_err(chart_error(path))
}

/// The points as a table, one row per method and rate: the method by name, then its
/// measurements.
pub fn accuracy_table(pts: &[AccuracyPoint]) -> Table {
    let num = |f: &dyn Fn(&AccuracyPoint) -> f64| Column::Number(pts.iter().map(f).collect());
    // No method name holds a comma and every column has one value per point: always valid.
    Table::from_columns([
        (
            "method",
            Column::Text(pts.iter().map(|p| p.method.name().to_string()).collect()),
        ),
        ("rate_hz", num(&|p| p.rate_hz)),
        ("impedance_error", num(&|p| p.impedance_error)),
        ("penetration_error", num(&|p| p.penetration_error)),
        ("energy_injected", num(&|p| p.energy_injected)),
        ("step_ns", num(&|p| p.step_ns)),
        ("cost_us_per_s", num(&|p| p.cost_us_per_s())),
    ])
    .unwrap_or_default()
}

/// Measures every point, writes `accuracy_speed.csv` and `accuracy_speed.png` into `out`, and
/// returns the points.
pub fn reproduce(
    out: &Path,
    impedance_freqs: usize,
    timing_samples: usize,
) -> Result<Vec<AccuracyPoint>, Error> {
    let pts = chart_points(&RATES_HZ, impedance_freqs, timing_samples)
        .map_err(model_error("accuracy"))?;
    let ta = accuracy_table(&pts);
    let csv = out.join("accuracy_speed.csv");
    ta.write_csv_file(&csv).map_err(write_error(&csv))?;
    accuracy_chart(&out.join("accuracy_speed.png"), &pts)?;
    Ok(pts)
}
