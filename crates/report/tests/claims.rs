//! The report's 1-DOF claims against an independent model: the WTDR recurrences of DESIGN.md
//! (eqs. (15)-(18) with the Tustin velocity, a trapezoidal wall and an optional transmission
//! delay), written out here in f64 with exact measurements, and the exact zero-order hold of a
//! free mass. Its spectral radius is found by power iteration of the sampled loop, its
//! impedance by a discrete Fourier sum, so neither uses the simulator's probes.

use std::collections::VecDeque;

use device_sim::accuracy::{impedance_error, params_at, BAND_HZ};
use device_sim::wall1d::Wall1dMethod;
use wtdr_report::reproduce::one_dof::light_device_mode;

/// The paper's wall: k = 10 kN/m, T = 1 ms (fig. 5's caption).
const K: f64 = 1e4;
const T: f64 = 1e-3;

/// WTDR's environment as seen from the device: sampled position in, force f_d out. The wall's
/// surface is at x = 0, contact for x > 0; bilateral unless `unilateral`.
#[derive(Clone)]
struct Wtdr {
    b: f64,
    k: f64,
    t: f64,
    unilateral: bool,
    x_prev: f64,
    xd_prev: f64,
    v_l_prev: f64,
    u_r_prev: f64,
    xe_prev: f64,
    xe_dot_prev: f64,
    /// The line's forward and backward waves in flight, oldest first (N = T_d / T of each).
    forward: VecDeque<f64>,
    backward: VecDeque<f64>,
    /// Last environment force f_e.
    f_e: f64,
}

impl Wtdr {
    fn new(b: f64, k: f64, t: f64, x0: f64) -> Self {
        Self::delayed(b, k, t, x0, 0)
    }

    /// As [`Wtdr::new`] with a transmission delay of `n` samples.
    fn delayed(b: f64, k: f64, t: f64, x0: f64, n: usize) -> Self {
        Self {
            b,
            k,
            t,
            unilateral: false,
            x_prev: x0,
            xd_prev: 0.0,
            v_l_prev: 0.0,
            u_r_prev: 0.0,
            xe_prev: x0,
            xe_dot_prev: 0.0,
            forward: VecDeque::from(vec![0.0; n]),
            backward: VecDeque::from(vec![0.0; n]),
            f_e: 0.0,
        }
    }

    fn state(&self) -> Vec<f64> {
        let mut s = vec![
            self.x_prev,
            self.xd_prev,
            self.v_l_prev,
            self.u_r_prev,
            self.xe_prev,
            self.xe_dot_prev,
        ];
        s.extend(self.forward.iter().chain(&self.backward));
        s
    }

    fn scale(&mut self, s: f64) {
        for q in [
            &mut self.x_prev,
            &mut self.xd_prev,
            &mut self.v_l_prev,
            &mut self.u_r_prev,
            &mut self.xe_prev,
            &mut self.xe_dot_prev,
        ]
        .into_iter()
        .chain(self.forward.iter_mut())
        .chain(self.backward.iter_mut())
        {
            *q *= s;
        }
    }

    /// The anchor as the report describes it: the environment at position `x` moving at `v`,
    /// every wave at its value in steady free motion, eq. (1) with f = 0: u = v = b v/√(2b).
    fn anchor(&mut self, x: f64, v: f64) {
        let w = (self.b / 2.0).sqrt() * v;
        self.xe_prev = x;
        self.xe_dot_prev = v;
        self.v_l_prev = w;
        self.u_r_prev = w;
        for q in self.forward.iter_mut().chain(self.backward.iter_mut()) {
            *q = w;
        }
    }

    fn step(&mut self, x: f64) -> f64 {
        let (b, k, t) = (self.b, self.k, self.t);
        let s2b = (2.0 * b).sqrt();
        // Tustin: xd(n) = 2/T (x(n) - x(n-1)) - xd(n-1).
        let xd = 2.0 / t * (x - self.x_prev) - self.xd_prev;
        // Eq. (15), device side: the delayed reflection; the line delays it by N samples.
        self.forward.push_back(s2b * xd - self.v_l_prev);
        let u_r = self.forward.pop_front().unwrap();
        // Eq. (16), environment side, with the spring f_e = k x_e integrated trapezoidally:
        // x_e(n) = x_e(n-1) + T/2 (xe_dot(n) + xe_dot(n-1)), xe_dot = (s2b u_r - f_e)/b.
        let a = self.xe_prev + 0.5 * t * self.xe_dot_prev;
        let free = a + t / (2.0 * b) * s2b * u_r;
        let f_e = if self.unilateral && free <= 0.0 {
            0.0
        } else {
            k * free / (1.0 + k * t / (2.0 * b))
        };
        let xe_dot = (s2b * u_r - f_e) / b;
        self.backward
            .push_back(self.u_r_prev - (2.0 / b).sqrt() * f_e);
        let v_l = self.backward.pop_front().unwrap();
        let f_d = b * xd - s2b * v_l;
        self.x_prev = x;
        self.xd_prev = xd;
        self.v_l_prev = v_l;
        self.u_r_prev = u_r;
        self.xe_prev = a + 0.5 * t * xe_dot;
        self.xe_dot_prev = xe_dot;
        self.f_e = f_e;
        f_d
    }
}

/// The closed loop of a free mass `m` and WTDR with `b`: its largest eigenvalue modulus by
/// power iteration (renormalised every sample, geometric mean growth over the second half of
/// `n` samples), and the share of sign changes of f_d over the last 50 samples.
fn closed_loop(m: f64, b: f64, n: usize) -> (f64, f64) {
    let mut env = Wtdr::new(b, K, T, 0.0);
    // An arbitrary start that excites every mode.
    let (mut x, mut v) = (1e-3, 0.3);
    env.xd_prev = 0.7;
    env.v_l_prev = -0.2;
    env.u_r_prev = 0.1;
    env.xe_prev = -4e-4;
    env.xe_dot_prev = 0.05;
    let norm = |x: f64, v: f64, e: &Wtdr| {
        let s = e.state();
        (x * x + v * v + s.iter().map(|q| q * q).sum::<f64>()).sqrt()
    };
    let (mut log_growth, mut forces) = (0.0, Vec::new());
    for i in 0..n {
        let before = norm(x, v, &env);
        let f = env.step(x);
        // Exact zero-order hold of m xddot = -f over one period.
        x += v * T - f * T * T / (2.0 * m);
        v -= f * T / m;
        let after = norm(x, v, &env);
        if i >= n / 2 {
            log_growth += (after / before).ln();
        }
        forces.push(f);
        let s = 1.0 / after;
        x *= s;
        v *= s;
        env.scale(s);
    }
    let w = &forces[n - 50..];
    let flips = w.windows(2).filter(|p| p[0] * p[1] < 0.0).count();
    (
        (log_growth / (n - n / 2) as f64).exp(),
        flips as f64 / (w.len() - 1) as f64,
    )
}

/// Force over position, H(e^{jωT}) as (re, im), of `env` driven by x = x0 + amp sin(ω n) with
/// ω = 2π/`per` per sample, by a Fourier sum over the samples from `skip` to `total` periods.
fn frequency_response(
    env: &mut Wtdr,
    x0: f64,
    amp: f64,
    per: usize,
    skip: usize,
    total: usize,
) -> (f64, f64) {
    let w = std::f64::consts::TAU / per as f64;
    let (mut fr, mut fi, mut xr, mut xi) = (0.0, 0.0, 0.0, 0.0);
    for n in 0..total * per {
        let x = x0 + amp * (w * n as f64).sin();
        let f = env.step(x);
        if n >= skip * per {
            let (sn, cs) = (w * n as f64).sin_cos();
            fr += f * cs;
            fi -= f * sn;
            xr += (x - x0) * cs;
            xi -= (x - x0) * sn;
        }
    }
    let d = xr * xr + xi * xi;
    ((fr * xr + fi * xi) / d, (fi * xr - fr * xi) / d)
}

/// Displayed impedance of the independent WTDR, as `device_sim::accuracy` defines it: RMS over
/// `n_freq` log-spaced frequencies of |H · ZOH − k| / k, with H the force over the position by
/// a Fourier sum over four whole periods after two.
fn independent_impedance_error(b: f64, k: f64, t: f64, n_freq: usize) -> f64 {
    let fs = 1.0 / t;
    let (amp, offset) = (0.5e-3, 1.0e-3);
    let mut sum = 0.0;
    for i in 0..n_freq {
        let s = i as f64 / (n_freq - 1) as f64;
        let f_req = BAND_HZ.0 * (BAND_HZ.1 / BAND_HZ.0).powf(s);
        let per = (fs / f_req).round().max(4.0) as usize;
        let w = std::f64::consts::TAU / per as f64;
        let (hr, hi) = frequency_response(&mut Wtdr::new(b, k, t, offset), offset, amp, per, 2, 6);
        let (zr, zi) = (w.sin() / w, (w.cos() - 1.0) / w);
        let (gr, gi) = (hr * zr - hi * zi - k, hr * zi + hi * zr);
        sum += (gr * gr + gi * gi) / (k * k);
    }
    (sum / n_freq as f64).sqrt()
}

#[test]
fn the_band_is_not_necessary_at_one_kilogram() {
    // Inside eq. (29) and far above its upper edge 3.58 kT the loop is at most marginal (the
    // Tustin pole at z = -1 has modulus 1); below kT/3, where Q(b, 0) of eq. (27a) is positive,
    // it grows.
    let kt = K * T;
    for ratio in [0.4, 1.0, 3.5, 10.0, 30.0] {
        let (rho, _) = closed_loop(1.0, ratio * kt, 20_000);
        assert!(rho < 1.0 + 1e-5, "b/(kT) = {ratio}: radius {rho}");
    }
    for ratio in [0.2, 0.3] {
        let (rho, _) = closed_loop(1.0, ratio * kt, 20_000);
        assert!(rho > 1.0 + 1e-4, "b/(kT) = {ratio}: radius {rho}");
    }
}

#[test]
fn a_five_gram_device_is_unstable_at_half_the_sample_rate() {
    // b = kT lies inside eq. (29); with m_d = 5 g the loop grows, and its dominant mode
    // alternates sign every sample (fs/2).
    let (rho, flips) = closed_loop(0.005, K * T, 4_000);
    assert!(rho > 1.5, "radius {rho}");
    assert!(flips > 0.9, "sign changes {flips}");
    // The report's numbers (simulator's radius, its force sign changes) agree.
    let (report_rho, report_flips) = light_device_mode(0.005, 1.0).unwrap();
    assert!(
        (report_rho / rho - 1.0).abs() < 1e-3,
        "{report_rho} vs {rho}"
    );
    assert!(report_flips > 0.9, "{report_flips}");
}

#[test]
fn wtdr_impedance_error_of_the_accuracy_table() {
    // The accuracy table's WTDR rows (b = 3.5 kT at every rate) against the independent model;
    // the simulator's quantised f32 step may differ from the exact f64 recurrences by a little.
    for rate in [1000.0, 10_000.0] {
        let p = params_at(Wall1dMethod::Wtdr, rate);
        let (b, t) = (
            p.controller.wave_impedance as f64,
            p.controller.period as f64,
        );
        let mine = independent_impedance_error(b, p.controller.stiffness as f64, t, 4);
        let theirs = impedance_error(&p, 4).unwrap();
        assert!(
            (theirs / mine - 1.0).abs() < 0.02,
            "{rate} Hz: simulator {theirs}, independent {mine}"
        );
    }
}

#[test]
fn wtdr_contact_damping_with_tustin_fits_its_closed_form() {
    // Im H(e^{jωT}) / ω of the independent model at 5 Hz, the damping the report quotes,
    // against 2kT - (kT)^2/(2b) and the simulator's least-squares fit.
    use device_sim::wall_follow::{contact_damping, WallFollowParams};
    use wtdr_core::controller::Method;
    use wtdr_core::velocity::Estimator;
    let kt = K * T;
    for b in [5.0, 10.0, 35.0, 100.0] {
        let per = 200;
        let w = std::f64::consts::TAU / per as f64;
        let (x0, amp) = (5e-4, 1e-4);
        let (_, h_im) = frequency_response(&mut Wtdr::new(b, K, T, x0), x0, amp, per, 10, 20);
        let damping = h_im / (w / T);
        let fit = 2.0 * kt - kt * kt / (2.0 * b);
        assert!(
            (damping / fit - 1.0).abs() < 0.02,
            "b = {b}: {damping} vs {fit}"
        );
        let sim = contact_damping(&WallFollowParams {
            method: Method::Wtdr,
            estimator: Estimator::Tustin,
            wave_impedance: b,
            ..WallFollowParams::default()
        })
        .unwrap();
        assert!((sim / fit - 1.0).abs() < 0.02, "b = {b}: {sim} vs {fit}");
    }
}

#[test]
fn the_tdpa_damper_is_capped_at_kt() {
    // A wall pressed 1 mm for a few samples, then released by 0.5 mm in one period. The
    // observer W(n) = Σ f(k)(x(k+1) - x(k)) reads -k·1 mm·0.5 mm = -5 mJ at the release; the
    // damper that returns it in one period, -W/(T xd²) with the backward velocity
    // xd = -0.5 m/s, is 2kT = 20 N·s/m, above the cap kT (twice Colgate's kT/2, eq. (14)), so
    // the damper force is kT·xd = -5 N.
    use wtdr_core::controller::{Config, Device, Method, OneDofParams, Params, Sample};
    use wtdr_core::velocity::Estimator;
    let p = Params {
        estimator: Estimator::Backward,
        device: Device::OneDof(OneDofParams {
            counts_per_metre: 1e9,
            position_limit: 1e-2,
        }),
        ..Params::default()
    };
    let cfg = Config::new(Method::Tdpa, &p).unwrap();
    let mut st = cfg.new_state();
    let mut last = None;
    for x in [0.0, 1e-3, 1e-3, 1e-3, 0.5e-3] {
        cfg.step(
            &mut st,
            &Sample {
                counts: [(x * 1e9) as i32, 0],
                hand: [0.0; 2],
            },
        );
        last = Some(st.telemetry());
    }
    let t = last.unwrap();
    let kt = p.stiffness as f64 * p.period as f64;
    let damper = t.force as f64 - t.env_force as f64;
    assert!((t.velocity as f64 + 0.5).abs() < 1e-4, "{t:?}");
    assert!(
        (damper - kt * -0.5).abs() < 1e-3,
        "damper force {damper} N: {t:?}"
    );
}

/// Runs `wall1d` with TDPA and no device damping at mass `m` from the stability maps' start
/// (rest position with a velocity kick) for 3 s; true when the device stays in the wall over
/// the last second and its peak-to-peak position there has not grown by more than 5 % over the
/// second before. (TDPA removes generated energy but adds no damping, so the kick's
/// oscillation stays.)
fn tdpa_holds_the_wall(m: f64) -> bool {
    use device_sim::stability::perturbed_equilibrium;
    use device_sim::wall1d::{Wall1d, Wall1dParams};
    let mut p = Wall1dParams::paper(Wall1dMethod::Tdpa);
    p.mass = m;
    perturbed_equilibrium(&mut p);
    let mut s = Wall1d::new(&p).unwrap();
    let xs: Vec<f64> = (0..3000).map(|_| s.step_sample().x).collect();
    let range = |w: &[f64]| {
        w.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            })
    };
    let (lo, hi) = range(&xs[2000..]);
    let (lo1, hi1) = range(&xs[1000..2000]);
    lo > p.controller.wall_position as f64 && hi - lo <= 1.05 * (hi1 - lo1)
}

#[test]
fn tdpa_without_damping_holds_the_wall_only_above_a_few_tens_of_grams() {
    // The report's lightest stable mass for undamped TDPA (about 0.03 kg on the full map) lies
    // between the first two devices, by a criterion read off the position alone.
    assert!(!tdpa_holds_the_wall(0.02));
    assert!(tdpa_holds_the_wall(0.04));
    assert!(tdpa_holds_the_wall(1.0));
}

/// Contact/non-contact switches of a `wall_follow` run after its first contact, counted on the
/// exact penetration with a hysteresis of ±`h`: in contact above `h`, out below `-h`.
fn switches(t: &device_sim::Table, h: f64) -> usize {
    let mut inside: Option<bool> = None;
    let mut n = 0;
    for &p in t.column("penetration").unwrap() {
        let now = if p > h {
            Some(true)
        } else if p < -h {
            Some(false)
        } else {
            inside
        };
        if let (Some(a), Some(b)) = (inside, now) {
            n += (a != b) as usize;
        }
        if inside.is_some() || now == Some(true) {
            inside = now;
        }
    }
    n
}

#[test]
fn the_conventional_wall_chatters_with_2kt_of_damping_not_with_k_times_the_brake_lag() {
    // The report's default two-link scene (figs. 12 and 14): damping 2kT, the bound of WTDR's
    // contact damping with the Tustin estimate, leaves the conventional wall chattering; the
    // damping k x brake lag, which spans the brake's torque lag, stops it.
    use device_sim::wall_follow::{run, WallFollowParams, CHATTER_TRANSITIONS, CONTACT_HYSTERESIS};
    use wtdr_core::controller::Method;
    let base = WallFollowParams {
        method: Method::Conventional,
        ..WallFollowParams::default()
    };
    let with = |wall_damping: f64| {
        let t = run(&WallFollowParams {
            wall_damping,
            ..base
        })
        .unwrap();
        switches(&t, CONTACT_HYSTERESIS)
    };
    let two_kt = with(2.0 * base.stiffness * base.period);
    let lag = with(base.stiffness * base.brake_lag);
    assert!(two_kt >= CHATTER_TRANSITIONS, "2kT: {two_kt} switches");
    assert!(lag < CHATTER_TRANSITIONS, "k x lag: {lag} switches");
}

#[test]
fn fig9a_ripple_comes_from_the_encoder_counts() {
    // Once the position settles, the only input left to the Tustin estimate's marginal pole at
    // z = -1 is the quantisation of the position: a ten times coarser encoder leaves a ripple
    // several times larger, and the two-sample mean stays flat.
    use device_sim::wall1d::{Wall1d, Wall1dParams};
    let ripple = |counts_per_metre: f32| {
        let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
        p.controller.device =
            wtdr_core::controller::Device::OneDof(wtdr_core::controller::OneDofParams {
                counts_per_metre,
                position_limit: p.position_limit(),
            });
        let mut s = Wall1d::new(&p).unwrap();
        let f: Vec<f64> = (0..2000).map(|_| s.step_sample().f).collect();
        let tail = &f[1900..];
        let pp = |v: &[f64]| {
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().copied().fold(f64::INFINITY, f64::min)
        };
        let mean2: Vec<f64> = tail.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        (pp(tail), pp(&mean2))
    };
    let fine = Wall1dParams::paper(Wall1dMethod::Wtdr).counts_per_metre();
    let (r_fine, m_fine) = ripple(fine);
    let (r_coarse, m_coarse) = ripple(fine / 10.0);
    assert!(r_coarse > 3.0 * r_fine, "{r_coarse} vs {r_fine}");
    assert!(m_fine < 0.2 * r_fine && m_coarse < 0.2 * r_coarse);
}

/// Fig. 9a's row: "the Tustin estimate's pole at z = -1 is marginal". The bilinear map
/// s -> (2/T)(1 - z^-1)/(1 + z^-1) puts the pole of the differentiator at 1 + z^-1 = 0, z = -1,
/// which is the frequency fs/2. A pole on the unit circle means: after one encoder count step
/// (then the position holds), the estimate keeps alternating at fs/2 with the same magnitude
/// 2d/T, never decaying; the backward difference, with no pole, returns to zero.
#[test]
fn tustin_estimate_rings_undamped_at_fs2_after_one_count_step() {
    use wtdr_core::velocity::{Estimator, EstimatorState, VelocityFilter};
    let d = 1e-7; // one count at 10^7 counts per metre
    let run = |e: Estimator| -> Vec<f64> {
        let f = VelocityFilter::new(e, T).unwrap();
        let mut s = EstimatorState::default();
        let mut out = Vec::new();
        f.step(&mut s, 0.0);
        f.step(&mut s, 0.0);
        for _ in 0..200 {
            out.push(f.step(&mut s, d));
        }
        out
    };
    let tustin = run(Estimator::Tustin);
    let amplitude = 2.0 * d / T;
    for (n, v) in tustin.iter().enumerate() {
        let expected = if n % 2 == 0 { amplitude } else { -amplitude };
        assert!(
            (v - expected).abs() < 1e-9 * amplitude,
            "sample {n}: {v} against {expected}"
        );
    }
    let backward = run(Estimator::Backward);
    assert!((backward[0] - d / T).abs() < 1e-9 * d / T);
    assert!(backward[1..].iter().all(|v| *v == 0.0));
}

/// A free mass `m` pushed by a constant hand force `f_h` toward the wall through `env`,
/// starting at rest on the surface; `n` samples, exact zero-order hold of
/// m xddot = f_h - f_d. Returns the mean over the last two samples of x - x_e (the Tustin
/// estimate's mode at fs/2 cancels in that mean).
fn pushed_offset(env: &mut Wtdr, m: f64, f_h: f64, n: usize) -> f64 {
    let (mut x, mut v) = (0.0, 0.0);
    let mut last = [0.0; 2];
    for i in 0..n {
        let f = f_h - env.step(x);
        last[i % 2] = x - env.xe_prev;
        x += v * T + f * T * T / (2.0 * m);
        v += f * T / m;
    }
    0.5 * (last[0] + last[1])
}

/// Fig. 9b's row: "wave variables transmit velocity, not position: the delay integrates into a
/// constant offset". Summed over a run from rest, with X = Σ xd and X_e = Σ xe_dot, the device
/// side of eq. (15) gives b X = F_d + b X_e - F_e + (N - 1) f once everything has settled at the
/// force f, and the environment side of eq. (16) gives b X_e = b X + F_d - F_e - (N + 1) f (F_d,
/// F_e the summed forces; each wave is N samples late at the other end). Subtracting,
/// X - X_e = N f / b; the Tustin estimate and the trapezoidal environment both turn such a sum
/// into a position (x = T X at rest), so x - x_e = N T f / b = T_d f / b: zero without delay, and
/// the same for any environment and device, since neither entered the sums. A channel that sent
/// positions would end with x_e = x.
#[test]
fn the_delay_leaves_a_position_offset_of_td_f_over_b() {
    let b = 35.0;
    for n in [0usize, 5, 10, 20] {
        for f_h in [3.0, 1.5] {
            let mut env = Wtdr::delayed(b, K, T, 0.0, n);
            let offset = pushed_offset(&mut env, 1.0, f_h, 40_000);
            let expected = n as f64 * T * f_h / b;
            assert!(
                (offset - expected).abs() < 1e-3 * expected.max(1e-6),
                "N = {n}, f_h = {f_h}: x - x_e = {offset} m, T_d f/b = {expected} m"
            );
            // The offset is constant: the environment holds the hand force as in the case
            // without delay, f_e = f_h.
            assert!((env.f_e - f_h).abs() < 1e-4 * f_h, "f_e = {}", env.f_e);
        }
    }
    // The report's fig. 9b run (quantised encoder, unilateral wall, its own delay line) ends
    // with the same offset; fig. 9a, without delay, with none.
    use device_sim::presets::{fig9a, fig9b, FIG9B_DELAY};
    use wtdr_report::reproduce::one_dof::F_H;
    let end = |t: &device_sim::Table| t.last("x") - t.last("x_env");
    let nine_b = end(&fig9b().record().unwrap());
    let n = (f64::from(FIG9B_DELAY) / T).round() as usize;
    let model = pushed_offset(&mut Wtdr::delayed(b, K, T, 0.0, n), 1.0, F_H, 20_000);
    assert!(
        (nine_b / model - 1.0).abs() < 0.01,
        "fig. 9b: {nine_b} m, independent model {model} m"
    );
    let nine_a = end(&fig9a().record().unwrap());
    assert!(nine_a.abs() < 1e-3 * model, "fig. 9a: {nine_a} m");
}

/// The two-link section's anchor: "environment put at the measured position, waves at their
/// free-motion values, force zero outside the wall". That state is a fixed point of the
/// recurrences in free motion: at constant speed v, xd = v, u_l = √(2b) v - b v/√(2b) = b v/√(2b),
/// the environment moves at √(2b) u_r / b = v, v_r = u_r and f_d = b v - √(2b) v_l = 0. Started
/// from rest instead (waves zero), the same motion rings through the lossless loop 1 + z⁻² of
/// eq. (22) at fs/4 (no delay) without decaying, a force a brake device cannot push back against.
#[test]
fn the_anchor_is_wtdrs_steady_free_motion() {
    // 10 mm/s from 5 mm outside the wall: 4 mm in 400 samples, never in contact.
    let (b, v) = (35.0, 0.01);
    let x0 = -5e-3;
    let run = |anchored: bool, delay: usize| {
        let mut env = Wtdr::delayed(b, K, T, x0 - v * T, delay);
        env.unilateral = true;
        // The estimate has seen the motion already: xd(n-1) = v.
        env.xd_prev = v;
        if anchored {
            env.anchor(x0 - v * T, v);
        }
        let mut out = Vec::new();
        for n in 0..400 {
            let x = x0 + v * T * n as f64;
            let f = env.step(x);
            out.push((f, x - env.xe_prev));
        }
        out
    };
    for (n, (f, gap)) in run(true, 0).into_iter().chain(run(true, 3)).enumerate() {
        assert!(
            f.abs() < 1e-9 && gap.abs() < 1e-12,
            "sample {n}: f_d = {f}, x - x_e = {gap}"
        );
    }
    let pure: Vec<f64> = run(false, 0).into_iter().map(|(f, _)| f).collect();
    let rms = |w: &[f64]| (w.iter().map(|f| f * f).sum::<f64>() / w.len() as f64).sqrt();
    let (early, late) = (rms(&pure[100..200]), rms(&pure[300..400]));
    assert!(
        late > 0.3 * b * v && late > 0.9 * early,
        "{early} then {late}"
    );
    let period4 = pure[300..396]
        .iter()
        .zip(&pure[304..400])
        .all(|(a, c)| (a - c).abs() < 1e-6 * late);
    assert!(period4, "not periodic in 4 samples");
}

/// The controller's anchor (`Renderer::anchor`, as `Anchor::FreeSpace` applies it after every
/// sample outside the wall) against the independent model anchored the same way, through a
/// free approach, a contact and a withdrawal: the same force and environment position at every
/// sample, so the renderer's anchored state is the free-motion state of the test above.
#[test]
fn the_renderers_anchor_matches_the_independent_anchor() {
    use wtdr_core::controller::Method;
    use wtdr_core::renderer::{Renderer, RendererParams};
    let p = RendererParams::default();
    let r = Renderer::<f64>::new(Method::Wtdr, &p).unwrap();
    let mut st = r.new_state();
    let t = f64::from(p.period);
    let mut env = Wtdr::new(
        f64::from(p.wave_impedance),
        f64::from(p.stiffness),
        t,
        -2e-3,
    );
    env.unilateral = true;
    let path = |n: usize| {
        let s = n as f64 * t;
        // In at 10 mm/s to 0.5 mm, held, out at 10 mm/s.
        (-2e-3 + 1e-2 * s).min(5e-4).min(5e-4 + 1e-2 * (0.5 - s))
    };
    let mut contact = 0;
    for n in 0..800 {
        let x = path(n);
        let mine = env.step(x);
        let theirs = r.render(&mut st, x);
        assert!(
            (theirs.force - mine).abs() < 1e-6 && (theirs.env_position - env.xe_prev).abs() < 1e-10,
            "sample {n}: renderer {theirs:?}, model f_d = {mine}, x_e = {}",
            env.xe_prev
        );
        if x <= 0.0 {
            r.anchor(&mut st, x, theirs.velocity);
            env.anchor(x, env.xd_prev);
        } else {
            contact += 1;
        }
    }
    assert!(contact > 100, "{contact} samples in contact");
}

/// The two-link section: "WTDR's environment integrates the estimated velocity", which is why
/// it drifts from the measured position unless anchored. Summing eqs. (15)-(16) without delay
/// over a run from rest as in the fig. 9b test, but keeping every term, gives at every sample
/// X - X_e = (f_d - f_e)/(2b) - (xd + xe_dot)/2 for X = Σ xd, X_e = Σ xe_dot; with the
/// trapezoidal environment, x_e = x̂ - T (f_d - f_e)/(2b) + T xd, where x̂ is the trapezoidal
/// integral of the velocity estimate xd from the first measured position. So the environment
/// stays within T |f_d - f_e|/(2b) + T |xd| of x̂, whatever the device does, and its distance
/// from the measured position is the estimate's: none with the Tustin estimate (whose
/// trapezoidal integral is the measured position itself), the filter's lag with a filtered one.
#[test]
fn the_unanchored_environment_is_the_integral_of_the_velocity_estimate() {
    use wtdr_core::controller::Method;
    use wtdr_core::renderer::{Renderer, RendererParams};
    use wtdr_core::velocity::Estimator;
    for estimator in [Estimator::Tustin, Estimator::Filtered { cutoff_hz: 300.0 }] {
        let p = RendererParams {
            estimator,
            ..RendererParams::default()
        };
        let r = Renderer::<f64>::new(Method::Wtdr, &p).unwrap();
        let mut st = r.new_state();
        let (t, b) = (f64::from(p.period), f64::from(p.wave_impedance));
        // In and out of the wall, 0.8 mm deep, twice a second, with a slower drift inward.
        let path = |n: usize| {
            let s = n as f64 * t;
            -2e-4 + 1e-3 * (std::f64::consts::TAU * 2.0 * s).sin() + 1e-4 * s
        };
        let (mut integral, mut v_prev) = (path(0), 0.0);
        let (mut worst_gap, mut worst_drift, mut contact) = (0.0f64, 0.0f64, 0);
        for n in 0..3000 {
            let x = path(n);
            let o = r.render(&mut st, x);
            integral += 0.5 * t * (o.velocity + v_prev);
            v_prev = o.velocity;
            let predicted = integral - t * (o.force - o.env_force) / (2.0 * b) + t * o.velocity;
            worst_gap = worst_gap.max((o.env_position - predicted).abs());
            worst_drift = worst_drift.max((x - integral).abs());
            contact += usize::from(o.env_force > 0.0);
        }
        assert!(contact > 500, "{estimator:?}: {contact} samples in contact");
        assert!(
            worst_gap < 1e-12,
            "{estimator:?}: x_e off the integral by {worst_gap} m"
        );
        match estimator {
            Estimator::Tustin => assert!(worst_drift < 1e-12, "Tustin: {worst_drift} m"),
            _ => assert!(worst_drift > 1e-6, "filtered: {worst_drift} m"),
        }
    }
}
