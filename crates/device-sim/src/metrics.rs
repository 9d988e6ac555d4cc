//! Measurements of a recorded `wall1d` run (a [`Table`] with the columns of
//! [`crate::wall1d::COLUMNS`]): energy, penetration, steady force and waves, settling time.

use crate::table::Table;

/// Measurements of one figure run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FigureMetrics {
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
pub fn metrics(table: &Table, wall_position: f64) -> FigureMetrics {
    let col = |n: &str| table.column(n).unwrap_or(&[]);
    let (t, x, f, e) = (table.t(), col("x"), col("f"), col("energy"));
    let dt = if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    let tail = ((0.1 / dt).round() as usize).clamp(1, t.len().max(1));
    fn last(c: &[f64], tail: usize) -> &[f64] {
        &c[c.len().saturating_sub(tail)..]
    }
    let mean = |c: &[f64]| last(c, tail).iter().sum::<f64>() / last(c, tail).len().max(1) as f64;
    let fl = last(f, tail);
    FigureMetrics {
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
