//! The controller API: validation names the bad parameter, faults fail safe and restart clean,
//! and the WTDR controller reaches the steady state eq. (1) predicts.

use wtdr_core::controller::{Config, Device, Method, OneDofParams, Params, Sample, Status};
use wtdr_core::velocity::Estimator;
use wtdr_core::{Error, Param};

fn sample(counts: i32) -> Sample {
    Sample {
        counts: [counts, 0],
        hand: [0.0; 2],
    }
}

/// The 1-DOF device's parameters of `p` (the default device).
fn one_dof(p: &mut Params) -> &mut OneDofParams {
    match &mut p.device {
        Device::OneDof(o) => o,
        Device::TwoLink(_) => panic!("not the 1-DOF device"),
    }
}

/// Sets one parameter of a [`Params`].
type Set = fn(&mut Params, f32);

/// A configuration of `method` with the default parameters changed by `change`.
fn config(method: Method, change: impl FnOnce(&mut Params)) -> Config {
    let mut p = Params::default();
    change(&mut p);
    Config::new(method, &p).unwrap()
}

#[test]
fn bad_parameters_are_named() {
    let d = Params::default();
    let with = |set: Set, v: f32| {
        let mut p = d;
        set(&mut p, v);
        p
    };
    // Every parameter that must be finite and > 0, and every one that must be finite and >= 0.
    let positive: [(Param, Set); 6] = [
        (Param::WaveImpedance, |p, v| p.wave_impedance = v),
        (Param::Period, |p, v| p.period = v),
        (Param::Stiffness, |p, v| p.stiffness = v),
        (Param::ForceLimit, |p, v| p.force_limit = v),
        (Param::CountsPerMetre, |p, v| {
            one_dof(p).counts_per_metre = v
        }),
        (Param::PositionLimit, |p, v| one_dof(p).position_limit = v),
    ];
    let non_negative: [(Param, Set); 2] = [
        (Param::WallDamping, |p, v| p.wall_damping = v),
        (Param::Delay, |p, v| p.delay = v),
    ];
    let mut cases = Vec::new();
    for (param, set) in positive {
        for v in [0.0, -3.0] {
            cases.push((with(set, v), Error::NonPositive(param)));
        }
        for v in [f32::NAN, f32::INFINITY] {
            cases.push((with(set, v), Error::NonFinite(param)));
        }
    }
    for (param, set) in non_negative {
        cases.push((with(set, -1e-3), Error::Negative(param)));
        cases.push((with(set, f32::NAN), Error::NonFinite(param)));
    }
    let delay: Set = |p, v| p.delay = v;
    let position_limit: Set = |p, v| one_dof(p).position_limit = v;
    cases.extend([
        (with(delay, 1.5e-3), Error::DelayNotWholeSamples),
        (
            with(delay, 0.1),
            Error::DelayTooLong {
                needed: 100,
                capacity: wtdr_core::controller::MAX_DELAY_SAMPLES,
            },
        ),
        // 2^24 counts at 1e6 counts/m is 16.8 m: beyond it an f32 drops counts.
        (
            with(position_limit, 17.0),
            Error::OutOfRange(Param::PositionLimit),
        ),
        (
            Params {
                estimator: Estimator::Filtered { cutoff_hz: 600.0 },
                ..d
            },
            Error::OutOfRange(Param::FilterCutoff),
        ),
    ]);
    for (p, want) in cases {
        assert_eq!(Config::new(Method::Wtdr, &p).err(), Some(want), "{p:?}");
        // The message names the parameter.
        let msg = want.to_string();
        assert!(!msg.is_empty());
    }
    assert!(Error::NonPositive(Param::WaveImpedance)
        .to_string()
        .contains("wave impedance b"));
    assert!(Error::NonPositive(Param::Stiffness)
        .to_string()
        .contains("stiffness k"));
    assert!(Error::NonPositive(Param::Period)
        .to_string()
        .contains("period T"));
    // A whole number of samples is accepted: 10 ms at 1 kHz.
    assert!(Config::new(Method::Wtdr, &Params { delay: 0.01, ..d }).is_ok());
}

/// Runs a constant-velocity press into the wall for `n` samples, returning the outputs.
fn press(cfg: &Config, st: &mut wtdr_core::controller::State, from: i32, n: i32) -> Vec<f32> {
    (0..n)
        .map(|i| cfg.step(st, &sample(from + 20 * i)).output[0])
        .collect()
}

#[test]
fn bad_samples_fail_safe_and_restart_clean() {
    for method in [Method::Conventional, Method::Wtdr] {
        let cfg = config(method, |p| one_dof(p).position_limit = 0.5);
        let mut st = cfg.new_state();
        press(&cfg, &mut st, 0, 50);
        // Out of range: 0.6 m > 0.5 m.
        let c = cfg.step(&mut st, &sample(600_000));
        assert_eq!(c.output, [0.0, 0.0]);
        assert!(c.status.is_fault());
        // Non-finite hand channel.
        let c = cfg.step(
            &mut st,
            &Sample {
                counts: [1000, 0],
                hand: [f32::NAN, 0.0],
            },
        );
        assert_eq!(c.output, [0.0, 0.0]);
        assert!(c.status.is_fault());
        // The next good samples behave exactly as a fresh controller's first samples.
        let after: Vec<f32> = press(&cfg, &mut st, 1000, 30);
        let mut fresh = cfg.new_state();
        let want: Vec<f32> = press(&cfg, &mut fresh, 1000, 30);
        assert_eq!(after, want, "{method:?}");
    }
}

#[test]
fn change_of_impedance_resets_waves() {
    // Waves scale with √b: carrying them over a change of b would inject energy, so the step
    // that first sees a new b starts from zero waves (estimator and environment kept).
    let a = Config::new(Method::Wtdr, &Params::default()).unwrap();
    let b = config(Method::Wtdr, |p| p.wave_impedance = 20.0);
    let mut st = a.new_state();
    press(&a, &mut st, 0, 40);
    let mut zeroed = st;
    zeroed.reset_waves();
    let mut carried = st;
    let f_carried = b.step(&mut carried, &sample(800)).output[0];
    let f_zeroed = b.step(&mut zeroed, &sample(800)).output[0];
    assert_eq!(f_carried, f_zeroed);
    // The waves were not zero before the change, so the reset is what made them equal.
    let mut kept = st;
    assert_ne!(a.step(&mut kept, &sample(800)).output[0], {
        let mut z = st;
        z.reset_waves();
        a.step(&mut z, &sample(800)).output[0]
    });
}

#[test]
fn wtdr_steady_state_matches_eq1() {
    // Device held at rest 0.3 mm into the wall (fig. 9's steady state, f = k·x = 3 N): the
    // environment settles where f_e = f_d, and the waves satisfy eq. (1) with ẋ = 0:
    // u = f/√(2b), v = −f/√(2b).
    let p = Params::default();
    let cfg = Config::new(Method::Wtdr, &p).unwrap();
    let mut st = cfg.new_state();
    // Approach from the surface to 0.3 mm in 30 samples, then hold.
    for i in 0..=30 {
        cfg.step(&mut st, &sample(10 * i));
    }
    let mut last = 0.0;
    for _ in 0..20_000 {
        last = cfg.step(&mut st, &sample(300)).output[0];
    }
    let tel = st.telemetry();
    let b = p.wave_impedance;
    assert!(
        (last - tel.env_force).abs() < 1e-3,
        "{last} vs {}",
        tel.env_force
    );
    let f = tel.env_force;
    // The spring at rest: f = k·x = 10 kN/m · 0.3 mm = 3 N, the paper's hand force f_h.
    assert!((f - 3.0).abs() < 1e-3, "steady force {f} vs f_h = 3 N");
    assert!((tel.forward_wave - f / (2.0 * b).sqrt()).abs() < 1e-3);
    assert!((tel.backward_wave + f / (2.0 * b).sqrt()).abs() < 1e-3);
    assert!(tel.status.contains(Status::CONTACT));
}

#[test]
fn conventional_wall_force_is_k_times_penetration() {
    // Eq. (11) with a static penetration: f = k·x.
    let cfg = Config::new(Method::Conventional, &Params::default()).unwrap();
    let mut st = cfg.new_state();
    cfg.step(&mut st, &sample(250));
    let f = cfg.step(&mut st, &sample(250)).output[0];
    assert!((f - 10_000.0 * 250e-6).abs() < 1e-4);
    // Out of the wall: no pull.
    let f = cfg.step(&mut st, &sample(-250)).output[0];
    assert_eq!(f, 0.0);
}

#[test]
fn force_limit_saturates_with_flag() {
    let cfg = config(Method::Conventional, |p| p.force_limit = 1.0);
    let mut st = cfg.new_state();
    cfg.step(&mut st, &sample(1000));
    let c = cfg.step(&mut st, &sample(1000));
    assert_eq!(c.output[0], 1.0);
    assert!(c.status.contains(Status::SATURATED));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// The per-sample contract on the 1-DOF device, for every method, with and without delay,
    /// over any sequence of samples (counts anywhere in `i32`, hand channels of any bits,
    /// NaN and infinities included): `step` returns (never panics), every output is finite and
    /// within the force limit, axis 1 stays zero, a refused sample gives the safe state (zero
    /// output), and the energy account stays finite.
    #[test]
    fn step_is_total_bounded_and_fails_safe(
        method in proptest::sample::select(vec![
            Method::Conventional, Method::Wtdr, Method::Tdpa, Method::TdpaVelocity,
        ]),
        delay in proptest::sample::select(vec![0.0f32, 0.005]),
        seq in proptest::collection::vec(
            (
                proptest::prop_oneof![-3000i32..3000, proptest::prelude::any::<i32>()],
                proptest::num::f32::ANY,
                proptest::num::f32::ANY,
            ),
            1..60,
        ),
    ) {
        let p = Params { delay, force_limit: 20.0, ..Params::default() };
        let cfg = Config::new(method, &p).unwrap();
        let mut st = cfg.new_state();
        for (counts, h0, h1) in seq {
            let c = cfg.step(&mut st, &Sample { counts: [counts, 0], hand: [h0, h1] });
            proptest::prop_assert!(c.output[0].is_finite());
            proptest::prop_assert!(c.output[0].abs() <= p.force_limit);
            proptest::prop_assert_eq!(c.output[1], 0.0);
            if c.status.is_fault() {
                proptest::prop_assert_eq!(c.output, [0.0, 0.0]);
            }
            if !(h0.is_finite() && h1.is_finite()) {
                proptest::prop_assert!(c.status.is_fault());
            }
            proptest::prop_assert!(st.telemetry().energy.is_finite());
        }
    }
}
