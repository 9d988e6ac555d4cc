//! Accuracy of the rendered wall against its cost, per method and sample rate.
//!
//! Accuracy, three ways:
//! (a) displayed impedance: the controller (the `f32` step, encoder counts in) is driven with a
//!     sinusoidal penetration `x = x0 + A sin ωt` in contact; the force's fundamental by a
//!     discrete Fourier sum over whole periods gives `H(jω) = F/X`, times the zero-order hold's
//!     `(1 − e^{−jωT})/(jωT)` (what the hand feels between samples), plus `jω b_d` for the
//!     physical damper of the `damped` method. The error is the RMS over [`BAND_HZ`] of
//!     `|H(jω) − k|/k`, the relative distance from the ideal spring `k/(jω)` as an impedance;
//! (b) steady penetration error: RMS of `x − f_h/k` over the last second of a 3 s `wall1d` run,
//!     relative to `f_h/k` (offset and residual oscillation together);
//! (c) energy injected: `max(0, −min E)` of the plant-side energy over that run, J.
//!
//! Cost: nanoseconds per controller step measured here with a wall clock (the criterion bench
//! `benches/sim.rs` gives the authoritative numbers), times the sample rate: CPU time per
//! second of rendering. Every method keeps its parameters scaled with `T`: WTDR at the same
//! `b/(kT)`, the damped device at the same `b_d/(kT)`.

use crate::wall1d::{Wall1d, Wall1dMethod, Wall1dParams};
use std::time::Instant;
use wtdr_core::controller::{Config, Sample};
use wtdr_core::Error;

/// Frequency band of the impedance error, Hz (where a hand explores a wall).
pub const BAND_HZ: (f64, f64) = (1.0, 100.0);

/// `b/(kT)` of WTDR at every rate (the paper's 35 N·s/m at kT = 10 N·s/m).
pub const WTDR_RATIO: f64 = 3.5;

/// `b_d/(kT)` of the damped device at every rate (1.2 × Colgate's 0.5).
pub const DAMPED_RATIO: f64 = 0.6;

/// Parameters of `method` at sample rate `rate_hz`, scaled as the module doc says.
pub fn params_at(method: Wall1dMethod, rate_hz: f64) -> Wall1dParams {
    let mut p = Wall1dParams::paper(method);
    p.controller.period = (1.0 / rate_hz) as f32;
    let kt = p.controller.stiffness as f64 * p.controller.period as f64;
    p.controller.wave_impedance = (WTDR_RATIO * kt) as f32;
    if method == Wall1dMethod::Damped {
        p.device_damping = DAMPED_RATIO * kt;
    }
    p
}

/// (a) for `p`: RMS over `n_freq` log-spaced frequencies in [`BAND_HZ`] of `|H − k|/k`.
pub fn impedance_error(p: &Wall1dParams, n_freq: usize) -> Result<f64, Error> {
    let c = p.controller;
    let cfg = Config::new(p.method.controller_method(), &c)?;
    let fs = 1.0 / c.period as f64;
    let k = c.stiffness as f64;
    let (amp, offset) = (0.5e-3, 1.0e-3);
    let cpu = p.counts_per_metre() as f64;
    let n_freq = n_freq.max(1);
    let mut sum = 0.0;
    for i in 0..n_freq {
        let s = if n_freq == 1 {
            0.0
        } else {
            i as f64 / (n_freq - 1) as f64
        };
        let f_req = BAND_HZ.0 * (BAND_HZ.1 / BAND_HZ.0).powf(s);
        // A whole number of samples per period, so the Fourier sum has no leakage.
        let per = (fs / f_req).round().max(4.0) as usize;
        let w = std::f64::consts::TAU / per as f64;
        let mut st = cfg.new_state();
        let (warm, meas) = (2 * per, 4 * per);
        let (mut fr, mut fi, mut xr, mut xi) = (0.0, 0.0, 0.0, 0.0);
        for n in 0..warm + meas {
            let x = offset + amp * (w * n as f64).sin();
            let counts = (x * cpu).round() as i32;
            let cmd = cfg.step(
                &mut st,
                &Sample {
                    counts: [counts, 0],
                    hand: [0.0; 2],
                },
            );
            if n >= warm {
                let xq = counts as f64 / cpu;
                let (sn, cs) = (w * n as f64).sin_cos();
                let f = cmd.output[0] as f64;
                fr += f * cs;
                fi -= f * sn;
                xr += xq * cs;
                xi -= xq * sn;
            }
        }
        // H = F / X as complex numbers.
        let d = xr * xr + xi * xi;
        let (hr, hi) = ((fr * xr + fi * xi) / d, (fi * xr - fr * xi) / d);
        // Zero-order hold (1 − e^{−jθ})/(jθ), θ = ωT = w.
        let (zr, zi) = (w.sin() / w, (w.cos() - 1.0) / w);
        let (mut gr, mut gi) = (hr * zr - hi * zi, hr * zi + hi * zr);
        let omega = w * fs;
        gi += omega * p.device_damping;
        gr -= k;
        sum += (gr * gr + gi * gi) / (k * k);
    }
    Ok((sum / n_freq as f64).sqrt())
}

/// (b) and (c) for `p`: a 3 s `wall1d` run from the scene's initial state.
pub fn steady_errors(p: &Wall1dParams) -> Result<(f64, f64), Error> {
    let mut scene = Wall1d::new(p)?;
    let t = p.controller.period as f64;
    let steps = crate::scene::steps_for(3.0, t);
    let last = crate::scene::steps_for(1.0, t);
    let ideal = p.controller.wall_position as f64 + p.ideal_penetration();
    let (mut sq, mut emin) = (0.0, 0.0f64);
    for i in 0..steps {
        let o = scene.step_sample();
        emin = emin.min(o.energy);
        if i >= steps - last {
            sq += (o.x - ideal) * (o.x - ideal);
        }
    }
    let rms = (sq / last as f64).sqrt() / p.ideal_penetration().abs();
    Ok((
        if rms.is_finite() { rms } else { f64::INFINITY },
        (-emin).max(0.0),
    ))
}

/// Wall-clock time of one `Config::step` per method, ns, over a press-and-release trajectory:
/// the methods are timed in turn, seven rounds, and each keeps its fastest round (the one least
/// disturbed by other load on the machine).
pub fn step_costs_ns(params: &[Wall1dParams], samples: usize) -> Result<Vec<f64>, Error> {
    let mut cfgs = Vec::new();
    for p in params {
        cfgs.push(Config::new(p.method.controller_method(), &p.controller)?);
    }
    let traj: Vec<Sample> = (0..1000i32)
        .map(|i| Sample {
            counts: [((i % 500) - 250).abs() * 400 - 20_000, 0],
            hand: [3.0, 0.0],
        })
        .collect();
    let n = samples.max(1000);
    let mut best = vec![f64::INFINITY; cfgs.len()];
    for _ in 0..7 {
        for (cfg, b) in cfgs.iter().zip(best.iter_mut()) {
            let mut st = cfg.new_state();
            let start = Instant::now();
            let mut acc = 0.0f32;
            for s in traj.iter().cycle().take(n) {
                acc += cfg.step(&mut st, std::hint::black_box(s)).output[0];
            }
            std::hint::black_box(acc);
            *b = b.min(start.elapsed().as_secs_f64() * 1e9 / n as f64);
        }
    }
    Ok(best)
}
