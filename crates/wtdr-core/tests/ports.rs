//! The implemented WTDR ports against the paper's algebra: eq. (22) impulse responses,
//! eq. (1)/(2) round trip and eq. (7) power, and the delay line's energy, eqs. (8)-(9).

use proptest::prelude::*;
use wtdr_core::wave::{
    port_power, wave_power, AdmittancePort, ImpedancePort, TransmissionLine, WaveImpedance,
};

/// Series expansion of `num(z⁻¹) / (1 + z⁻²)`, computed by long division in the test:
/// `y(n) = num(n) − y(n−2)`.
fn series_over_one_plus_z2(num: &[f64], len: usize) -> Vec<f64> {
    let mut y = vec![0.0; len];
    for n in 0..len {
        let num_n = num.get(n).copied().unwrap_or(0.0);
        y[n] = num_n - if n >= 2 { y[n - 2] } else { 0.0 };
    }
    y
}

/// Device port (eq. 15) facing admittance port (eq. 16), no delay; the environment force `f_r`
/// is given as an input, so the pair is the two-port of eq. (22).
/// Returns `(f_l, ẋ_r)` for inputs `ẋ_l(n)`, `f_r(n)`.
fn two_port(b: f64, xl: &[f64], fr: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let z = WaveImpedance::new(b).unwrap();
    let mut dev = ImpedancePort::<f64>::default();
    let mut env = AdmittancePort::<f64>::default();
    let (mut fl, mut xr) = (vec![], vec![]);
    for (&x, &f) in xl.iter().zip(fr) {
        let u = dev.wave_out(&z, x);
        let a = env.free_velocity(&z, u);
        xr.push(a - env.compliance(&z) * f);
        let v = env.wave_out(&z, u, f);
        fl.push(dev.force(&z, x, v));
    }
    (fl, xr)
}

fn impulse(len: usize) -> Vec<f64> {
    let mut v = vec![0.0; len];
    v[0] = 1.0;
    v
}

#[test]
fn impulse_responses_match_eq22_series() {
    let b = 35.0;
    let len = 40;
    let zero = vec![0.0; len];
    // Row 1 of eq. (22): f_l = b(1 − z⁻¹)²/(1 + z⁻²)·ẋ_l + 2/(1 + z⁻²)·f_r.
    let (fl_x, xr_x) = two_port(b, &impulse(len), &zero);
    let (fl_f, xr_f) = two_port(b, &zero, &impulse(len));
    let want_fl_x = series_over_one_plus_z2(&[b, -2.0 * b, b], len);
    let want_fl_f = series_over_one_plus_z2(&[2.0], len);
    // Row 2: −ẋ_r = −2/(1 + z⁻²)·ẋ_l + (1 − z⁻¹)²/(b(1 + z⁻²))·f_r.
    let want_xr_x = series_over_one_plus_z2(&[2.0], len);
    let want_xr_f: Vec<f64> = series_over_one_plus_z2(&[1.0 / b, -2.0 / b, 1.0 / b], len)
        .into_iter()
        .map(|y| -y)
        .collect();
    for n in 0..len {
        assert!((fl_x[n] - want_fl_x[n]).abs() < 1e-9, "f_l/ẋ_l at {n}");
        assert!((fl_f[n] - want_fl_f[n]).abs() < 1e-12, "f_l/f_r at {n}");
        assert!((xr_x[n] - want_xr_x[n]).abs() < 1e-12, "ẋ_r/ẋ_l at {n}");
        assert!((xr_f[n] - want_xr_f[n]).abs() < 1e-12, "ẋ_r/f_r at {n}");
    }
    // The signature DESIGN.md names: 2/(1+z⁻²) → 2, 0, −2, 0, …
    assert_eq!(&fl_f[..4], &[2.0, 0.0, -2.0, 0.0]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Eqs. (1)-(2) are inverse to each other, and eq. (7) equals eq. (6).
    #[test]
    fn transform_round_trip_and_power(b in 0.01f64..1e4, f in -1e3f64..1e3, xd in -10.0f64..10.0) {
        let z = WaveImpedance::new(b).unwrap();
        let (u, v) = z.to_waves(f, xd);
        let (f2, x2) = z.to_power(u, v);
        prop_assert!((f2 - f).abs() <= 1e-9 * (1.0 + f.abs()));
        prop_assert!((x2 - xd).abs() <= 1e-9 * (1.0 + xd.abs()));
        let p = port_power(f, xd);
        prop_assert!((wave_power(u, v) - p).abs() <= 1e-9 * (1.0 + p.abs()));
    }

    /// Eqs. (8)-(9): the power that enters the line, summed, is the energy in flight, which is
    /// never negative, for any waves and any delay.
    #[test]
    fn delay_line_conserves_energy(
        n in 0usize..20,
        waves in prop::collection::vec((-5.0f64..5.0, -5.0f64..5.0), 1..200),
    ) {
        let t = 1e-3;
        let mut line = TransmissionLine::<f64, 32>::new(n).unwrap();
        let mut inflow = 0.0;
        for &(u_l, v_r) in &waves {
            let u_r = line.forward(u_l);
            let v_l = line.backward(v_r);
            // Eq. (7) at both ports: left in, right out (sign of eq. 6).
            inflow += t * (wave_power(u_l, v_l) - wave_power(u_r, v_r));
            let stored = line.stored_energy(t);
            prop_assert!(stored >= 0.0);
            prop_assert!((inflow - stored).abs() <= 1e-12 * (1.0 + stored));
        }
        if n == 0 {
            prop_assert_eq!(line.stored_energy(t), 0.0);
        }
    }
}

#[test]
fn delay_line_delays_by_n_samples() {
    let mut line = TransmissionLine::<f64, 8>::new(3).unwrap();
    let out: Vec<f64> = (1..=6).map(|n| line.forward(n as f64)).collect();
    assert_eq!(out, vec![0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
}
