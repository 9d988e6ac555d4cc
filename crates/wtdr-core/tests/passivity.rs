//! The passivity analysis against the paper and against independent computations.

use proptest::prelude::*;
use wtdr_core::analysis::{implemented_band, required_damping, state_space};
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

#[test]
fn delayed_wtdr_is_not_passive_by_eq13() {
    // With T_d > 0 the unit-delayed reflections at the two ports no longer combine into the
    // passive two-port of eq. (22): no b in [0.05, 30]·kT passes eq. (13), although the continuous
    // wave line of eq. (9) is lossless for any delay. (Fig. 9b is stable in simulation with a
    // 1 kg device; it is not guaranteed by passivity.)
    for n in [1.0f32, 3.0] {
        let p = RendererParams {
            delay: n * 1e-3,
            ..RendererParams::default()
        };
        assert!(implemented_band(&p).unwrap().is_none(), "T_d = {n} ms");
    }
    let p = RendererParams {
        delay: 0.01,
        ..RendererParams::default()
    };
    assert!(required_damping(Method::Wtdr, &p).unwrap() > 0.0);
}

#[test]
fn passivity_does_not_depend_on_where_the_wall_is() {
    // Moving the surface is a change of coordinates: the same eq. (13) margin.
    let at_zero = required_damping(Method::Wtdr, &RendererParams::default()).unwrap();
    let moved = required_damping(
        Method::Wtdr,
        &RendererParams {
            wall_position: 0.2,
            ..RendererParams::default()
        },
    )
    .unwrap();
    assert!(
        (at_zero - moved).abs() < 1e-9 * at_zero.abs(),
        "{at_zero} vs {moved}"
    );
}
