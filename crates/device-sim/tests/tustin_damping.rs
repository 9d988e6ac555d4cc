//! Physical device damping and the Tustin velocity estimate, checked against a closed-loop
//! characteristic polynomial built here by hand from the discrete equations.
//!
//! The Tustin estimate `ẋ = 2(z − 1)/(T(z + 1))·x` has its pole at z = −1. A pure mass under a
//! zero-order hold, `T²(z + 1)/(2m(z − 1)²)`, has its zero there: the two cancel and the
//! closed loop keeps a root exactly at z = −1 (marginal). A device damper `b_d` moves the
//! plant's zero off z = −1, and the root moves with it. With `L(z) = P(z)·G(z)·2(z − 1)/(T(z + 1))`
//! (`G` the controller's velocity-to-force map), the root `z = −1 − ε` of `1 + L = 0` has, to
//! first order in `b_d`, `ε = 4P(−1)G(−1)/T / (1 − F'(−1))` with `P(−1) = −b_d T³/(24m²)` and
//! `F'(−1) = G(−1)·T/(2m)`:
//!
//! `|z| − 1 ≈ b_d·G(−1)·T² / (6m(m − G(−1)T/2))`,
//!
//! outside the unit circle for every `b_d > 0` as long as `m > G(−1)T/2`. At z = −1 the
//! trapezoidal environment's spring has no gain, so WTDR's environment is free there and its
//! two-port gives `f_d = 2b·ẋ_d`: `G(−1) = 2b`. A damper `B` on the estimated velocity (the
//! conventional wall with `B`, and the TDPA's variable damper frozen at its cap) has `G(−1) = B`.
//!
//! Scene: k = 10 kN/m, T = 1 ms, b = 35 N·s/m, no delay, bilateral wall (the linear loop whose
//! spectral radius `device_sim::stability::closed_loop_radius` probes from the implemented step).

use device_sim::stability::{closed_loop_radius, growth_stats, judge, perturbed_equilibrium};
use device_sim::wall1d::{Wall1d, Wall1dMethod, Wall1dParams};
use wtdr_core::velocity::Estimator;

const K: f64 = 10_000.0;
/// The controller runs in `f32`: its period is 1 ms rounded to `f32`.
const T: f64 = 1e-3_f32 as f64;
const B: f64 = 35.0;

/// Polynomial in z, ascending coefficients.
type Poly = Vec<f64>;

fn mul(a: &[f64], b: &[f64]) -> Poly {
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    c
}

fn add(a: &[f64], b: &[f64]) -> Poly {
    let mut c = vec![0.0; a.len().max(b.len())];
    for (i, x) in a.iter().enumerate() {
        c[i] += x;
    }
    for (i, y) in b.iter().enumerate() {
        c[i] += y;
    }
    c
}

fn scale(a: &[f64], s: f64) -> Poly {
    a.iter().map(|x| x * s).collect()
}

fn eval(a: &[f64], z: f64) -> f64 {
    a.iter().rev().fold(0.0, |acc, c| acc * z + c)
}

fn deriv(a: &[f64]) -> Poly {
    a.iter()
        .enumerate()
        .skip(1)
        .map(|(i, c)| i as f64 * c)
        .collect()
}

/// The real root nearest z = −1, by Newton's method from z = −1.
fn root_near_minus_one(p: &[f64]) -> f64 {
    let dp = deriv(p);
    let mut z = -1.0;
    for _ in 0..100 {
        let step = eval(p, z) / eval(&dp, z);
        z -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    z
}

/// Zero-order-hold transfer function of `1/(s(ms + c))`, from the partial fractions of
/// `1/(s²(s + a))`, `a = c/m`: `(n1 z + n0)/(m(z − 1)(z − E))`, `E = e^{−aT}`,
/// `n1 = T/a − (1 − E)/a²`, `n0 = (1 − E)/a² − TE/a` (both `T²/2` for c = 0).
/// Returns (numerator, denominator).
fn zoh_plant(m: f64, c: f64) -> (Poly, Poly) {
    if c == 0.0 {
        let n = T * T / (2.0 * m);
        return (vec![n, n], vec![1.0, -2.0, 1.0]);
    }
    let a = c / m;
    // 1 − E by expm1: at aT ~ 1e-5 the difference 1 − E loses the digits n0 − n1 lives on.
    let one_minus_e = -(-a * T).exp_m1();
    let e = 1.0 - one_minus_e;
    let n1 = T / a - one_minus_e / (a * a);
    let n0 = one_minus_e / (a * a) - T * e / a;
    (vec![n0 / m, n1 / m], vec![e, -(1.0 + e), 1.0])
}

/// WTDR's velocity-to-force map `G(z) = f_d/ẋ_d` (no delay, bilateral trapezoidal spring),
/// from DESIGN.md's recurrences: environment `ẋ_e = (√(2b)u_r − f_e)/b`, `f_e = k·x_e`,
/// `x_e = T(z + 1)/(2(z − 1))·ẋ_e`, `v_r = z⁻¹u_r − √(2/b)f_e`, so `v_r = ρ_e·u_r` with
/// `ρ_e = z⁻¹ − 2kT(z + 1)/D_e`, `D_e = 2b(z − 1) + kT(z + 1)`; device `u_l = √(2b)ẋ_d − z⁻¹v_l`,
/// `f_d = bẋ_d − √(2b)v_l` with `u_r = u_l`, `v_l = v_r`:
/// `G = b(1 + z⁻¹ρ_e − 2ρ_e)/(1 + z⁻¹ρ_e) = b(z²D_e + N(1 − 2z))/(z²D_e + N)`,
/// `N = D_e − 2kT·z(z + 1)` (`ρ_e = N/(z·D_e)`). Returns (numerator, denominator).
fn wtdr_velocity_to_force() -> (Poly, Poly) {
    let kt = K * T;
    let de = vec![kt - 2.0 * B, 2.0 * B + kt];
    let n = add(&de, &scale(&[0.0, 1.0, 1.0], -2.0 * kt));
    let z2de = mul(&[0.0, 0.0, 1.0], &de);
    let num = scale(&add(&z2de, &mul(&n, &[1.0, -2.0])), B);
    let den = add(&z2de, &n);
    (num, den)
}

/// Characteristic polynomial `Dp·Dc + Np·Nc` of the plant `m, c` in feedback with the velocity
/// map `g = (num, den)` behind the Tustin estimate, plus `stiffness·x` in parallel (the
/// conventional wall; 0 for WTDR, whose spring sits inside `g`).
fn characteristic(m: f64, c: f64, g: &(Poly, Poly), stiffness: f64) -> Poly {
    let (np, dp) = zoh_plant(m, c);
    // C = stiffness + g·2(z − 1)/(T(z + 1)) = (stiffness·T(z + 1)·den + 2(z − 1)·num) / (T(z + 1)·den).
    let tz1 = [T, T];
    let nc = add(
        &scale(&mul(&tz1, &g.1), stiffness),
        &mul(&[-2.0, 2.0], &g.0),
    );
    let dc = mul(&tz1, &g.1);
    add(&mul(&dp, &dc), &mul(&np, &nc))
}

fn wtdr_scene(mass: f64, damping: f64) -> Wall1dParams {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.mass = mass;
    p.device_damping = damping;
    assert_eq!(p.controller.stiffness as f64, K);
    assert_eq!(p.controller.period as f64, T);
    assert_eq!(p.controller.wave_impedance as f64, B);
    assert_eq!(p.controller.estimator, Estimator::Tustin);
    p
}

fn radius(p: &Wall1dParams) -> f64 {
    closed_loop_radius(p).unwrap().unwrap()
}

/// First-order growth of the root near z = −1 per N·s/m of device damping (module doc).
fn slope(mass: f64, g_at_minus_one: f64) -> f64 {
    g_at_minus_one * T * T / (6.0 * mass * (mass - g_at_minus_one * T / 2.0))
}

#[test]
fn wtdr_two_port_is_2b_at_the_nyquist_frequency() {
    let (num, den) = wtdr_velocity_to_force();
    assert!((eval(&num, -1.0) / eval(&den, -1.0) - 2.0 * B).abs() < 1e-9);
}

#[test]
fn without_device_damping_the_zoh_zero_cancels_the_tustin_pole() {
    let g = wtdr_velocity_to_force();
    for m in [0.1, 1.0] {
        let ch = characteristic(m, 0.0, &g, 0.0);
        let scale_ = ch.iter().fold(0.0f64, |a, c| a.max(c.abs()));
        assert!(eval(&ch, -1.0).abs() < 1e-12 * scale_, "m = {m}");
        assert!(radius(&wtdr_scene(m, 0.0)) < 1.0 + 1e-9, "m = {m}");
    }
}

#[test]
fn device_damping_pushes_the_tustin_root_out_of_the_unit_circle() {
    let g = wtdr_velocity_to_force();
    for m in [0.1, 1.0] {
        let mut last = 1.0;
        for bd in [0.5, 1.0, 5.0] {
            let z = root_near_minus_one(&characteristic(m, bd, &g, 0.0));
            assert!(z < -1.0, "m = {m}, b_d = {bd}: root {z}");
            assert!(-z > last, "the root moves out as b_d grows");
            last = -z;
            // The implemented loop's spectral radius is this root's modulus.
            let rho = radius(&wtdr_scene(m, bd));
            assert!(
                ((rho - 1.0) / (-z - 1.0) - 1.0).abs() < 1e-4,
                "m = {m}, b_d = {bd}: radius {rho}, root {z}"
            );
        }
    }
}

#[test]
fn the_root_grows_as_bd_b_t2_over_3m_m_minus_bt() {
    let g = wtdr_velocity_to_force();
    let bd = 0.01;
    for m in [0.1, 0.3, 1.0] {
        let expect = bd * slope(m, 2.0 * B);
        let z = root_near_minus_one(&characteristic(m, bd, &g, 0.0));
        assert!(
            ((-z - 1.0) / expect - 1.0).abs() < 1e-2,
            "m = {m}: root {z}"
        );
        let rho = radius(&wtdr_scene(m, bd));
        assert!(((rho - 1.0) / expect - 1.0).abs() < 1e-2, "m = {m}: {rho}");
    }
}

/// The conventional wall with a virtual damper `B = kT` on the Tustin velocity: the TDPA's
/// passivity controller frozen at its cap.
fn frozen_tdpa(mass: f64, damping: f64) -> Wall1dParams {
    let mut p = Wall1dParams::paper(Wall1dMethod::Conventional);
    p.mass = mass;
    p.device_damping = damping;
    p.controller.wall_damping = (K * T) as f32;
    p
}

#[test]
fn a_damper_on_the_tustin_velocity_meets_the_same_root() {
    let cap = K * T;
    let g = (vec![cap], vec![1.0]);
    for (m, bd) in [(0.1, 3.0), (0.05, 1.0)] {
        let z = root_near_minus_one(&characteristic(m, bd, &g, K));
        assert!(z < -1.0);
        let rho = radius(&frozen_tdpa(m, bd));
        assert!(((rho - 1.0) / (-z - 1.0) - 1.0).abs() < 1e-4, "m = {m}");
        assert!(((-z - 1.0) / (bd * slope(m, cap)) - 1.0).abs() < 0.05);
        assert!(radius(&frozen_tdpa(m, 0.0)) < 1.0 + 1e-9);
    }
}

/// Share of the force's sample-to-sample steps that reverse the previous step, over the last
/// 100 samples of 3 s: 1 for a pure fs/2 alternation.
fn force_alternation(p: &Wall1dParams) -> f64 {
    let mut s = Wall1d::new(p).unwrap();
    let f: Vec<f64> = (0..3000).map(|_| s.step_sample().f).collect();
    let d: Vec<f64> = f[2900..].windows(2).map(|w| w[1] - w[0]).collect();
    d.windows(2).filter(|p| p[0] * p[1] < 0.0).count() as f64 / (d.len() - 1) as f64
}

#[test]
fn tdpa_with_device_damping_fails_by_the_tustin_mode_and_not_with_the_backward_difference() {
    let tdpa = |mass: f64, bd_ratio: f64, est: Estimator| {
        let mut p = Wall1dParams::paper(Wall1dMethod::Tdpa);
        p.mass = mass;
        p.device_damping = bd_ratio * K * T;
        p.controller.estimator = est;
        perturbed_equilibrium(&mut p);
        p
    };
    let stable = |p: &Wall1dParams| judge(&growth_stats(p, 3.0).unwrap());
    for m in [0.05, 0.1] {
        assert!(
            stable(&tdpa(m, 0.0, Estimator::Tustin)),
            "m = {m}, no damping"
        );
        let damped = tdpa(m, 0.3, Estimator::Tustin);
        assert!(!stable(&damped), "m = {m}, b_d = 0.3 kT");
        // The failure is the fs/2 mode: the force alternates sign from sample to sample.
        assert!(force_alternation(&damped) > 0.9, "m = {m}");
        assert!(stable(&tdpa(m, 0.3, Estimator::Backward)), "m = {m}");
    }
}

#[test]
fn a_heavy_damped_cell_disagrees_because_its_growth_is_below_the_judges_threshold() {
    use device_sim::stability::{Grid, GridAxis, SweepParam, GROWTH};
    // 1 kg, b_d = 0.1 kT = 1 N·s/m: by the first-order growth the radius exceeds 1, but over the
    // 1500 samples between the quarters the judge compares (3 s runs) it grows by less than 5 %.
    let (m, bd) = (1.0, 0.1 * K * T);
    let growth = (1500.0 * bd * slope(m, 2.0 * B)).exp();
    assert!(growth > 1.0 && growth < GROWTH);
    let one = |param, v| GridAxis {
        param,
        lo: v,
        hi: v,
        n: 1,
        log: false,
    };
    let grid = Grid {
        base: wtdr_scene(m, 0.0),
        x: one(SweepParam::DampingRatio, 0.1),
        y: one(SweepParam::Mass, m),
        duration: 3.0,
    };
    let r = grid.run(&|| ()).unwrap();
    let s = r.explain_disagreements(10.0).unwrap();
    assert_eq!(
        (s.disagree, s.sim_stable_radius_unstable, s.below_growth),
        (1, 1, 1)
    );
}
