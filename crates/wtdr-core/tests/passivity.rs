//! The passivity analysis against the paper and against independent computations.

use proptest::prelude::*;
use wtdr_core::analysis::{implemented_band, required_damping, state_space, wtdr_band, BandSource};
use wtdr_core::passivity::{
    band_closed_form, colgate_min_damping, critical_points, eq13_max, eq13_rhs, q,
    q_max_closed_form, q_max_numeric, spectral_radius, TransferFunction,
};
use wtdr_core::renderer::{Method, RendererParams};
use wtdr_core::velocity::Estimator;
use wtdr_core::wall::Integrator;

const K: f64 = 10_000.0;
const T: f64 = 1e-3;

fn log_grid(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| lo * (hi / lo).powf((i as f64 + 0.5) / n as f64))
}

#[test]
fn q_max_closed_form_equals_numeric_maximum() {
    // Over b/(kT) ∈ (0.05, 30), the corrected eqs. (27)-(28) agree with a dense numeric maximum
    // of eq. (26).
    for r in log_grid(0.05, 30.0, 400) {
        let b = r * K * T;
        let closed = q_max_closed_form(b, K, T);
        let numeric = q_max_numeric(b, K, T, 4000);
        assert!(
            (closed - numeric).abs() < 1e-9 * (1.0 + closed.abs()),
            "b/(kT) = {r}: closed {closed}, numeric {numeric}"
        );
    }
}

#[test]
fn critical_values_are_q_at_their_critical_cosines() {
    // Eq. (27b)/(27c) as printed equal eq. (26) evaluated at the cosines where ∂Q/∂ω = 0.
    for r in [0.7, 1.0, 2.0, 3.0, 3.579, 10.0] {
        let b = r * K * T;
        let cp = critical_points(b, K, T);
        for (value, c) in [cp.b_point, cp.c_point] {
            if c.abs() <= 1.0 {
                let omega = c.acos() / T;
                assert!((q(b, K, T, omega) - value).abs() < 1e-9, "r = {r}");
            }
        }
        assert!((q(b, K, T, 0.0) - cp.at_zero).abs() < 1e-12);
        assert!((q(b, K, T, std::f64::consts::PI / T) - cp.at_nyquist).abs() < 1e-12);
    }
}

#[test]
fn eq28_case_split_is_wrong_between_half_and_golden_ratio() {
    // For 0.5 < b/(kT) < (1+√5)/2 the maximum is eq. (27a) at ω = 0, although eq. (28) assigns
    // 2b > kT to the interior point (27b): (27b) is not admissible there (|cos ωT| > 1).
    let golden = 0.5 * (1.0 + 5f64.sqrt());
    for r in [0.6, 1.0, 1.5, 1.6] {
        assert!(r > 0.5 && r < golden);
        let b = r * K * T;
        let cp = critical_points(b, K, T);
        assert!(cp.b_point.1.abs() > 1.0, "r = {r}");
        assert!((q_max_closed_form(b, K, T) - cp.at_zero).abs() < 1e-12);
        assert!((q_max_numeric(b, K, T, 4000) - cp.at_zero).abs() < 1e-9);
    }
}

#[test]
fn band_matches_eq29() {
    // Eq. (29): 0.333 < b/(kT) < 3.579 (printed to three decimals).
    let band = band_closed_form(K, T).unwrap().ratio(K, T);
    let (lo, hi) = (band.lo, band.hi.unwrap());
    assert!((lo - 1.0 / 3.0).abs() < 1e-9, "lo {lo}");
    assert!((hi - 3.579).abs() < 1e-3, "hi {hi}");
    // The upper edge solves eq. (27b) = 0: 4r² − 8r − 1 = 4√(r(2r+1)).
    assert!((4.0 * hi * hi - 8.0 * hi - 1.0 - 4.0 * (hi * (2.0 * hi + 1.0)).sqrt()).abs() < 1e-6);
    // Q scales with b/(kT) only: another wall gives the same ratios.
    let other = band_closed_form(3.0e3, 2.5e-4).unwrap();
    assert!((other.lo / (3.0e3 * 2.5e-4) - lo).abs() < 1e-9);
    assert_eq!(other.ratio(3.0e3, 2.5e-4).lo, other.lo / (3.0e3 * 2.5e-4));
}

#[test]
fn eq13_of_implemented_wtdr_over_b_is_q() {
    // The implemented WTDR (Tustin velocity, trapezoidal wall) probed from its step: the
    // right-hand side of eq. (13) divided by b equals Q(b, ω) of eq. (26) at every frequency.
    for b in [2.0f32, 5.0, 20.0, 35.0, 60.0] {
        let p = RendererParams {
            wave_impedance: b,
            ..RendererParams::default()
        };
        let ss = state_space(Method::Wtdr, &p).unwrap();
        let t = p.period as f64;
        let k = p.stiffness as f64;
        for i in 1..200 {
            let th = std::f64::consts::PI * i as f64 / 200.0;
            let lhs = eq13_rhs(ss.response(th), th, t) / b as f64;
            let rhs = q(b as f64, k, t, th / t);
            assert!(
                (lhs - rhs).abs() < 1e-6 * (1.0 + rhs.abs()),
                "b {b} θ {th}: {lhs} vs {rhs}"
            );
        }
    }
}

#[test]
fn implemented_band_reproduces_eq29_only_with_tustin_and_trapezoid() {
    let closed = band_closed_form(K, T).unwrap();
    let with = |estimator, integrator| {
        implemented_band(&RendererParams {
            estimator,
            integrator,
            ..RendererParams::default()
        })
        .unwrap()
    };
    let tt = with(Estimator::Tustin, Integrator::Trapezoidal).unwrap();
    assert!((tt.lo / closed.lo - 1.0).abs() < 1e-5);
    assert!((tt.hi.unwrap() / closed.hi.unwrap() - 1.0).abs() < 1e-5);
    // Backward difference: no b passes (its phase lag makes the loop active near Nyquist).
    assert!(with(Estimator::Backward, Integrator::Trapezoidal).is_none());
    // Backward-Euler wall: a band exists but it is not eq. (29).
    let be = with(Estimator::Tustin, Integrator::BackwardEuler).unwrap();
    assert!((be.lo / closed.lo - 1.0).abs() > 0.05);
}

/// The closed form of eq. (29) is given only where it is the implemented WTDR's band (no wall
/// damping, Tustin, trapezoid, no delay); a damped wall gets eq. (13) on the implementation.
#[test]
fn wtdr_band_gives_the_closed_form_only_where_it_holds() {
    let p = RendererParams::default();
    let (source, band) = wtdr_band(&p, false).unwrap();
    assert_eq!(source, BandSource::ClosedForm);
    let (k, t) = (p.stiffness as f64, p.period as f64);
    assert_eq!(band, Some(band_closed_form(k, t).unwrap()));
    assert_eq!(wtdr_band(&p, true).unwrap().0, BandSource::Eq13);
    let damped = RendererParams {
        wall_damping: 10.0,
        ..p
    };
    let (source, band) = wtdr_band(&damped, false).unwrap();
    assert_eq!(source, BandSource::Eq13);
    assert_eq!(band, implemented_band(&damped).unwrap());
    assert_ne!(band, implemented_band(&p).unwrap());
    let bad = RendererParams {
        wall_damping: -1.0,
        ..p
    };
    assert!(wtdr_band(&bad, false).is_err());
}

#[test]
fn conventional_wall_needs_colgate_damping() {
    // Eq. (14): for H = k the right-hand side of eq. (13) is kT/2 at every frequency, computed
    // here from the transfer function given by its coefficient...
    let tf = TransferFunction {
        num: &[K],
        den: &[1.0],
    };
    for i in 1..50 {
        let th = std::f64::consts::PI * i as f64 / 50.0;
        assert!((eq13_rhs(tf.response(th), th, T) - K * T / 2.0).abs() < 1e-9);
    }
    // ...and from the implemented conventional controller, probed.
    let p = RendererParams::default();
    let need = required_damping(Method::Conventional, &p).unwrap();
    let colgate = colgate_min_damping(K, p.period as f64, 0.0);
    assert!(
        (need - colgate).abs() < 1e-6 * colgate,
        "{need} vs {colgate}"
    );
    // With a virtual damper B read through a backward difference, the bound is kT/2 + B.
    let pb = RendererParams {
        wall_damping: 3.0,
        estimator: Estimator::Backward,
        ..p
    };
    let need_b = required_damping(Method::Conventional, &pb).unwrap();
    let colgate_b = colgate_min_damping(K, pb.period as f64, 3.0);
    assert!(
        (need_b - colgate_b).abs() < 1e-6 * colgate_b,
        "{need_b} vs {colgate_b}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Eq. (14): with no device damping the conventional wall fails eq. (13) for every k, T > 0.
    #[test]
    fn undamped_conventional_wall_is_never_passive(k in 1.0f32..1e6, t in 1e-5f32..1e-1) {
        let p = RendererParams { stiffness: k, period: t, ..RendererParams::default() };
        let need = required_damping(Method::Conventional, &p).unwrap();
        prop_assert!(need > 0.0);
        prop_assert!((need - 0.5 * k as f64 * t as f64).abs() < 1e-5 * need);
    }
}

#[test]
fn eq13_max_of_a_known_transfer_function() {
    // H = k + B(1 − z⁻¹)/T (spring + backward-difference damper): eq. (13) gives
    // kT/2 + B·T/2·|1 − e^{−jθ}|²/(T(1 − cos θ)) = kT/2 + B exactly.
    let (k, b, t) = (2000.0, 4.0, 1e-3);
    let tf = TransferFunction {
        num: &[k + b / t, -b / t],
        den: &[1.0],
    };
    // = kT/2 − B·cos θ, whose sup kT/2 + B is approached as θ → π (left out as a 0/0 point).
    let m = eq13_max(|th| tf.response(th), t, 500);
    assert!((m - (k * t / 2.0 + b)).abs() < 1e-6 * (k * t / 2.0 + b));
}

#[test]
fn spectral_radius_of_known_matrices() {
    let mut a = [[0.0; 4]; 4];
    // Rotation by 0.3 rad scaled by 0.9: ρ = 0.9.
    a[0] = [0.9 * 0.3f64.cos(), -0.9 * 0.3f64.sin(), 0.0, 0.0];
    a[1] = [0.9 * 0.3f64.sin(), 0.9 * 0.3f64.cos(), 0.0, 0.0];
    assert!((spectral_radius(&a, 2) - 0.9).abs() < 1e-9);
    // Jordan block with eigenvalue 1: ρ = 1 though ‖Aⁿ‖ grows like n.
    let j = [[1.0, 1.0], [0.0, 1.0]];
    assert!((spectral_radius(&j, 2) - 1.0).abs() < 1e-9);
    // Companion matrix of (z − 1.1)(z + 0.5)(z − 0.2) = z³ − 0.8z² − 0.43z + 0.11: ρ = 1.1.
    let c = [[0.8, 0.43, -0.11], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    assert!((spectral_radius(&c, 3) - 1.1).abs() < 1e-9);
}

#[test]
fn probed_state_space_reproduces_the_implemented_step() {
    // The probe is exact: simulating (A, B, C, D) gives the same forces as stepping the
    // renderer itself, for any input sequence, with and without a transmission delay.
    use wtdr_core::analysis::Linearised;
    use wtdr_core::passivity::LinearSampled;
    use wtdr_core::renderer::Renderer;
    for (delay, estimator) in [
        (0.0, Estimator::Tustin),
        (0.005, Estimator::Tustin),
        (0.01, Estimator::Backward),
    ] {
        let p = RendererParams {
            delay,
            estimator,
            ..RendererParams::default()
        };
        let ss = state_space(Method::Wtdr, &p).unwrap();
        let mut sys = Linearised::new(Renderer::<f64>::new(Method::Wtdr, &p).unwrap().bilateral());
        let n = ss.n;
        let mut x = vec![0.0; n];
        for sample in 0..300 {
            let input = ((sample * 7919) % 13) as f64 * 1e-4 - 6e-4;
            let y_ref = sys.step_linear(input);
            let y: f64 = (0..n).map(|i| ss.c[i] * x[i]).sum::<f64>() + ss.d * input;
            let next: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| ss.a[i][j] * x[j]).sum::<f64>() + ss.b[i] * input)
                .collect();
            x = next;
            assert!(
                (y - y_ref).abs() < 1e-9 * (1.0 + y_ref.abs()),
                "T_d {delay} sample {sample}: {y} vs {y_ref}"
            );
        }
    }
}

/// An independent frequency-domain model of the implemented WTDR, written out in this test from
/// the recurrences of DESIGN.md "The discrete-time WTDR, written out" (bilateral wall at the
/// origin, no wall damping, trapezoidal environment), and eq. (13) evaluated on it. Nothing
/// here calls the core's probe, state space or eq. (13) code.
mod reference {
    use std::f64::consts::PI;

    /// A complex number as `(re, im)`.
    #[derive(Clone, Copy, Debug)]
    pub struct Cx(pub f64, pub f64);

    impl std::ops::Add for Cx {
        type Output = Cx;
        fn add(self, o: Cx) -> Cx {
            Cx(self.0 + o.0, self.1 + o.1)
        }
    }
    impl std::ops::Sub for Cx {
        type Output = Cx;
        fn sub(self, o: Cx) -> Cx {
            Cx(self.0 - o.0, self.1 - o.1)
        }
    }
    impl std::ops::Mul for Cx {
        type Output = Cx;
        fn mul(self, o: Cx) -> Cx {
            Cx(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
        }
    }
    impl std::ops::Div for Cx {
        type Output = Cx;
        fn div(self, o: Cx) -> Cx {
            let d = o.0 * o.0 + o.1 * o.1;
            Cx(
                (self.0 * o.0 + self.1 * o.1) / d,
                (self.1 * o.0 - self.0 * o.1) / d,
            )
        }
    }
    fn re(x: f64) -> Cx {
        Cx(x, 0.0)
    }
    /// `z^{-m}` on the unit circle, `z = e^{jθ}`.
    fn zi(theta: f64, m: f64) -> Cx {
        Cx((m * theta).cos(), -(m * theta).sin())
    }
    /// `1 − z⁻ᵐ = 2 sin²(mθ/2) + j sin mθ`, exact to rounding even where `cos mθ ≈ 1`.
    fn one_minus(theta: f64, m: f64) -> Cx {
        let s = (0.5 * m * theta).sin();
        Cx(2.0 * s * s, (m * theta).sin())
    }
    fn one_minus_z1(theta: f64) -> Cx {
        one_minus(theta, 1.0)
    }
    /// `1 + z⁻¹ = 2 cos²(θ/2) − j sin θ`, exact to rounding even where `cos θ ≈ −1`.
    fn one_plus_z1(theta: f64) -> Cx {
        let c = (0.5 * theta).cos();
        Cx(2.0 * c * c, -theta.sin())
    }

    /// The velocity estimator `E(z) = ẋ_d/x` (the table of `velocity.rs`' module doc).
    #[derive(Clone, Copy, Debug)]
    pub enum Est {
        /// `(1 − z⁻¹)/T`.
        Backward,
        /// `2(1 − z⁻¹)/(T(1 + z⁻¹))`.
        Tustin,
        /// `(1 − α)(1 − z⁻¹)/(T(1 − α z⁻¹))`, `α = e^{−2π f_c T}`.
        Filtered(f64),
    }

    /// `H(e^{jθ})`, position to force, of WTDR with `N` samples of delay each way.
    ///
    /// With `s = √(2b)`, `G = f_e/(s·u_r)` of the trapezoidal wall and `u_r = z⁻ᴺu_l`,
    /// `v_l = z⁻ᴺv_r`: the environment gives `f_e = k·x_e`, `x_e = I(z)·ẋ_e`,
    /// `ẋ_e = (s·u_r − f_e)/b` with `I = T(1 + z⁻¹)/(2(1 − z⁻¹))`, so `G = kI/(b + kI)`;
    /// `v_r = z⁻¹u_r − (2/s)f_e = (z⁻¹ − 2G)u_r`; the device port `u_l = s·ẋ_d − z⁻¹v_l`,
    /// `f_d = b·ẋ_d − s·v_l`. Eliminating the waves (`s² = 2b`):
    /// `f_d/ẋ_d = b(1 + z⁻⁽²ᴺ⁺²⁾ − 2(1 + G)z⁻⁽²ᴺ⁺¹⁾ + 4G·z⁻²ᴺ) / (1 + z⁻⁽²ᴺ⁺²⁾ − 2G·z⁻⁽²ᴺ⁺¹⁾)`,
    /// which for `N = 0, G = 0` is eq. (22)'s free-space `b(1 − z⁻¹)²/(1 + z⁻²)`. The
    /// denominator vanishes at `z = 1` (`G → 1`, the spring holds), where the estimator's zero
    /// cancels it; to keep that cancellation exact in floating point it is evaluated as
    /// `(1 − z⁻⁽²ᴺ⁺¹⁾) − z⁻⁽²ᴺ⁺¹⁾(1 − z⁻¹) + 2(1 − G)z⁻⁽²ᴺ⁺¹⁾` with
    /// `1 − G = b(1 − z⁻¹)/(b(1 − z⁻¹) + kT/2·(1 + z⁻¹))`.
    pub fn wtdr(b: f64, k: f64, t: f64, delay: usize, est: Est, theta: f64) -> Cx {
        let z1 = zi(theta, 1.0);
        let d = one_minus_z1(theta);
        let one = re(1.0);
        let e = match est {
            Est::Backward => d / re(t),
            Est::Tustin => re(2.0) * d / (re(t) * one_plus_z1(theta)),
            Est::Filtered(fc) => {
                let alpha = (-2.0 * PI * fc * t).exp();
                re(1.0 - alpha) * d / (re(t) * (one - re(alpha) * z1))
            }
        };
        // 1 − G, G = kI/(b + kI), I = T(1 + z⁻¹)/(2(1 − z⁻¹)).
        let h1 = re(b) * d / (re(b) * d + re(k * t / 2.0) * one_plus_z1(theta));
        let g = one - h1;
        let n = 2.0 * delay as f64;
        let (z2n, z2n1, z2n2) = (zi(theta, n), zi(theta, n + 1.0), zi(theta, n + 2.0));
        let num = one + z2n2 - re(2.0) * (one + g) * z2n1 + re(4.0) * g * z2n;
        let den = one_minus(theta, n + 1.0) - z2n1 * d + re(2.0) * h1 * z2n1;
        e * re(b) * num / den
    }

    /// Eq. (13)'s right-hand side `T/2·Re{(1 − e^{−jθ})H}/(1 − cos θ)`, with `1 − cos θ`
    /// written `2 sin²(θ/2)`.
    pub fn eq13(h: Cx, theta: f64, t: f64) -> f64 {
        let s = (0.5 * theta).sin();
        0.5 * t * (one_minus_z1(theta) * h).0 / (2.0 * s * s)
    }

    /// The largest eq. (13) right-hand side on a uniform grid of `n` interior points of
    /// `(0, π)` and points `1e-6·π` inside each end, then on a grid of `n` points across the
    /// two cells around the best one: a lower bound of the supremum.
    pub fn eq13_max(h: impl Fn(f64) -> Cx, t: f64, n: usize) -> f64 {
        let f = |th: f64| eq13(h(th), th, t);
        let step = PI / n as f64;
        let (mut best, mut at) = (f64::NEG_INFINITY, 0.5 * step);
        let ends = [1e-6 * PI, PI - 1e-6 * PI];
        let grid = (0..n).map(|i| step * (i as f64 + 0.5));
        for th in grid.chain(ends) {
            let y = f(th);
            if y > best {
                (best, at) = (y, th);
            }
        }
        let lo = (at - step).max(0.5 * step);
        let hi = (at + step).min(PI - 0.5 * step);
        for i in 0..=n {
            best = best.max(f(lo + (hi - lo) * i as f64 / n as f64));
        }
        best
    }
}

#[test]
fn undelayed_wtdr_eq13_matches_its_transfer_function_written_out() {
    // `required_damping_undelayed` probes the implemented renderer; the reference writes the
    // undelayed WTDR's H(z) out by hand for each estimator. Both search a grid and refine it
    // (the reference on a second grid, the core by golden section); the core solves
    // (e^{jθ}I − A) near its pole at z = 1 where the maximum sits at θ → 0 (b below the band),
    // which costs it a relative few 1e-6: they agree to 1e-5.
    use reference::Est;
    use wtdr_core::analysis::required_damping_undelayed;
    let (k, t) = (K, T);
    for (estimator, est) in [
        (Estimator::Tustin, Est::Tustin),
        (Estimator::Backward, Est::Backward),
        (
            Estimator::Filtered { cutoff_hz: 100.0 },
            Est::Filtered(100.0),
        ),
    ] {
        for b in [2.0f32, 5.0, 20.0, 35.0, 40.0] {
            let p = RendererParams {
                estimator,
                wave_impedance: b,
                ..RendererParams::default()
            };
            let core = required_damping_undelayed(&p).unwrap();
            let b = b as f64;
            let want = reference::eq13_max(|th| reference::wtdr(b, k, t, 0, est, th), t, 4000);
            assert!(
                (core - want).abs() <= 1e-5 * want.abs().max(b),
                "{estimator:?} b = {b}: core {core} vs written out {want}"
            );
        }
    }
}

#[test]
fn delayed_wtdr_is_not_passive_by_eq13() {
    // With T_d > 0 the unit-delayed reflections at the two ports no longer combine into the
    // passive two-port of eq. (22): no b in [0.05, 30]·kT passes eq. (13), although the continuous
    // wave line of eq. (9) is lossless for any delay. (Fig. 9b is stable in simulation with a
    // 1 kg device; it is not guaranteed by passivity.) Checked twice: on the H(z) written out
    // from the recurrences (a grid maximum, a lower bound of the supremum, so > 0 is proof), and
    // on the implemented renderer by the core's probe.
    let kt = K * T;
    for n in [1usize, 3] {
        for i in 0..=48 {
            let b = kt * 0.05 * (30.0f64 / 0.05).powf(i as f64 / 48.0);
            let h = |th| reference::wtdr(b, K, T, n, reference::Est::Tustin, th);
            let need = reference::eq13_max(h, T, 4000);
            assert!(need > 0.0, "T_d = {n} ms, b = {b}: {need}");
        }
        let p = RendererParams {
            delay: n as f32 * 1e-3,
            ..RendererParams::default()
        };
        assert!(implemented_band(&p).unwrap().is_none(), "T_d = {n} ms");
        // The written-out H(z) is the implemented one: the same eq. (13) maximum at b = 35.
        let core = required_damping(Method::Wtdr, &p).unwrap();
        let want = reference::eq13_max(
            |th| reference::wtdr(35.0, K, T, n, reference::Est::Tustin, th),
            T,
            4000,
        );
        assert!(
            (core - want).abs() <= 1e-5 * want.abs(),
            "T_d = {n} ms: core {core} vs written out {want}"
        );
    }
    let p = RendererParams {
        delay: 0.01,
        ..RendererParams::default()
    };
    assert!(required_damping(Method::Wtdr, &p).unwrap() > 0.0);
    let h = |th| reference::wtdr(35.0, K, T, 10, reference::Est::Tustin, th);
    assert!(reference::eq13_max(h, T, 4000) > 0.0);
}
#[test]
fn passivity_does_not_depend_on_where_the_wall_is() {
    // Moving the surface is a change of coordinates: the renderer with its wall at x_w, driven
    // by x(n) + x_w, renders the very forces of the renderer with its wall at 0 driven by x(n),
    // so its position-to-force map, and with it the eq. (13) margin, is the same. Stepped here
    // (not through `state_space`, which moves the wall to the origin itself), bilateral and
    // unilateral, for every method, with and without delay, from a clean start.
    use wtdr_core::renderer::Renderer;
    let x_w = 0.2;
    for method in [
        Method::Conventional,
        Method::Wtdr,
        Method::Tdpa,
        Method::TdpaVelocity,
    ] {
        for (delay, estimator) in [(0.0, Estimator::Tustin), (0.003, Estimator::Backward)] {
            for bilateral in [false, true] {
                let p = RendererParams {
                    delay,
                    estimator,
                    ..RendererParams::default()
                };
                let moved = RendererParams {
                    wall_position: x_w as f32,
                    ..p
                };
                let build = |q: &RendererParams| {
                    let r = Renderer::<f64>::new(method, q).unwrap();
                    if bilateral {
                        r.bilateral()
                    } else {
                        r
                    }
                };
                let (a, b) = (build(&p), build(&moved));
                let x_w = moved.wall_position as f64;
                let (mut sa, mut sb) = (a.new_state(), b.new_state());
                let mut touched = 0;
                for n in 0..400 {
                    // In and out of the wall: a 1.5 mm press with a ripple.
                    let x = 1.5e-3 * (n as f64 * 0.03).sin() + 2e-5 * (n as f64 * 1.7).cos();
                    let fa = a.render(&mut sa, x).force;
                    let fb = b.render(&mut sb, x + x_w).force;
                    assert!(
                        (fa - fb).abs() <= 1e-9 * (1.0 + fa.abs()),
                        "{method:?} T_d {delay} bilateral {bilateral} sample {n}: {fa} vs {fb}"
                    );
                    touched += usize::from(fa.abs() > 1.0);
                }
                assert!(touched > 50, "the press reaches the wall");
            }
        }
    }
}
