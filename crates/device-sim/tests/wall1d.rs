//! Physics of the `wall1d` scene: the paper's figs. 5 and 9, Colgate's damping bound, TDPA's
//! observer, free space and release per estimator, and the simulation vs spectral-radius verdicts.

use device_sim::metrics::{metrics, settling_time};
use device_sim::record;
use device_sim::stability::{closed_loop_radius, growth_stats, judge, perturbed_equilibrium};
use device_sim::wall1d::{Hand, Wall1d, Wall1dMethod, Wall1dParams};
use device_sim::Table;
use wtdr_core::velocity::Estimator;

fn run(p: &Wall1dParams, seconds: f64) -> Table {
    record(&mut Wall1d::new(p).unwrap(), seconds, 1)
}

fn col<'a>(t: &'a Table, name: &str) -> &'a [f64] {
    t.column(name).unwrap()
}

fn peak_to_peak(x: &[f64]) -> f64 {
    x.iter().copied().fold(f64::MIN, f64::max) - x.iter().copied().fold(f64::MAX, f64::min)
}

#[test]
fn fig5_conventional_wall_generates_energy_and_does_not_settle() {
    // Eq. (14): the sampled spring acts as a negative damper kT/2, so the stored energy of
    // DESIGN.md goes negative and the oscillation grows (paper fig. 5).
    let t = run(&Wall1dParams::paper(Wall1dMethod::Conventional), 2.0);
    let e = col(&t, "energy");
    assert!(e.iter().copied().fold(f64::MAX, f64::min) < 0.0);
    let x = col(&t, "x");
    let (first, last) = (peak_to_peak(&x[..500]), peak_to_peak(&x[1500..]));
    assert!(last > 3.0 * first, "no growth: {first} -> {last}");
    // It leaves the wall (x < 0) instead of resting at f_h/k.
    assert!(x[1500..].iter().any(|&v| v < 0.0));
}

/// The rate at which fig. 5's oscillation grows is the one eq. (14) predicts: the sampled spring
/// is a negative damper of kT/2, so in contact the amplitude grows as exp(σt) with
/// σ = (kT/2)/(2 m_d) = 2.5 /s (k = 10 kN/m, T = 1 ms, m_d = 1 kg). Measured on the peaks of a
/// run that starts in contact with a small oscillation (so that it stays in contact for a second),
/// and from the closed loop's spectral radius, σ = ln(ρ)/T. Eq. (14) is first order in T
/// (ωT = 0.1 here): 2 % for the simulation, 1 % for the radius.
#[test]
fn fig5_grows_at_the_rate_of_eq14s_negative_damping() {
    let p = Wall1dParams::paper(Wall1dMethod::Conventional);
    let (k, t, m) = (10_000.0, 1e-3, 1.0);
    let sigma = (k * t / 2.0) / (2.0 * m);
    let rho = closed_loop_radius(&p).unwrap().unwrap();
    let from_radius = rho.ln() / t;
    assert!(
        (from_radius / sigma - 1.0).abs() < 0.01,
        "{from_radius} vs {sigma}"
    );

    let mut q = p;
    perturbed_equilibrium(&mut q);
    q.xdot0 *= 0.1;
    let rest = q.x0;
    let mut s = Wall1d::new(&q).unwrap();
    let x: Vec<f64> = (0..1100).map(|_| s.step_sample().x - rest).collect();
    assert!(x.iter().all(|&e| e + rest > 0.0), "left the wall");
    let peaks: Vec<(usize, f64)> = (1..x.len() - 1)
        .filter(|&i| x[i] > 0.0 && x[i] > x[i - 1] && x[i] >= x[i + 1])
        .map(|i| (i, x[i]))
        .collect();
    let ((i0, a0), (i1, a1)) = (peaks[1], peaks[peaks.len() - 1]);
    let measured = (a1 / a0).ln() / ((i1 - i0) as f64 * t);
    assert!(peaks.len() > 15);
    assert!(
        (measured / sigma - 1.0).abs() < 0.02,
        "{measured} vs {sigma}"
    );
}

#[test]
fn fig9a_settles_with_nonnegative_energy_and_eq1_waves() {
    let p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    let t = run(&p, 2.0);
    // Passive environment (b = 35 inside eq. (29)): E >= 0 at every sample.
    assert!(col(&t, "energy").iter().all(|&e| e >= -1e-12));
    let m = metrics(&t, 0.0);
    // Settles at the spring's rest penetration f_h/k = 0.3 mm (eq. (12) at rest).
    let ideal = 3.0 / 10_000.0;
    assert!((t.last("x") - ideal).abs() < 0.01 * ideal);
    assert!(m.settling_time < 1.5, "settling {}", m.settling_time);
    // Eq. (1) with xdot = 0: u = f/sqrt(2b) = -v, with f = 3 N, b = 35 N·s/m.
    let u_eq1 = 3.0 / (2.0f64 * 35.0).sqrt();
    assert!(
        (m.steady_u - u_eq1).abs() < 0.01 * u_eq1,
        "u = {}",
        m.steady_u
    );
    assert!(
        (m.steady_v + u_eq1).abs() < 0.01 * u_eq1,
        "v = {}",
        m.steady_v
    );
    assert!((m.final_force - 3.0).abs() < 0.01);
}

/// Paper sec. 4.2: with T_d = 10 ms the interface is stable, settles later than without delay,
/// and the device and the environment end at different positions. The offset has a closed form:
/// by eq. (1) at both ends, `b(ẋ_d − ẋ_e) = √(2b)(u_l − u_r) − (f_d − f_e)` and
/// `f_d − f_e = b(ẋ_d − ẋ_e) − √(2b)(v_l − v_r)`; the line delays each wave by T_d, so summed
/// over the run `Σ(u_l − u_r)` and `Σ(v_r − v_l)` are T_d times the steady waves
/// u = −v = f/√(2b) (eq. (1) at rest), and the offset is `x_d − x_e = T_d·f/b`
/// = 0.01 · 3 / 35 = 0.857 mm.
#[test]
fn fig9b_settles_later_with_a_position_error() {
    let a = metrics(&run(&Wall1dParams::paper(Wall1dMethod::Wtdr), 10.0), 0.0);
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.controller.delay = 0.01;
    let t = run(&p, 10.0);
    let b = metrics(&t, 0.0);
    assert!(b.min_energy >= -1e-12);
    assert!(b.settling_time > a.settling_time);
    assert!(b.settling_time < 9.0, "9b never settled");
    let offset = 0.01 * 3.0 / 35.0;
    assert!(
        (b.position_error / offset - 1.0).abs() < 0.01,
        "error {} vs T_d f/b = {offset}",
        b.position_error
    );
    assert!(a.position_error.abs() < 1e-6);
}

#[test]
fn damped_wall_turns_stable_across_colgates_bound() {
    // Eq. (14) / Colgate: the conventional wall needs b_d > kT/2 = 5 N·s/m.
    let kt2 = 0.5 * 10_000.0 * 1e-3;
    let stable = |bd: f64| {
        let mut p = Wall1dParams::paper(Wall1dMethod::Damped);
        p.device_damping = bd;
        perturbed_equilibrium(&mut p);
        judge(&growth_stats(&p, 8.0).unwrap())
    };
    assert!(!stable(0.0));
    assert!(!stable(0.9 * kt2));
    assert!(stable(1.1 * kt2));
    assert!(stable(3.0 * kt2));
}

#[test]
fn tdpa_observer_sees_the_plant_energy_and_bounds_the_generated_energy() {
    // The observer sums held force x measured displacement: with a fine encoder it is the
    // plant-side energy of DESIGN.md. The passivity controller keeps what the wall generates
    // below one compression's worth, f_h^2/(2k), while the plain sampled spring keeps generating.
    let p = Wall1dParams::paper(Wall1dMethod::Tdpa);
    let t = run(&p, 3.0);
    let (w, e) = (col(&t, "tdpa_energy"), col(&t, "energy"));
    let scale = 9.0 / (2.0 * 10_000.0);
    for (a, b) in w.iter().zip(e) {
        assert!((a - b).abs() < 1e-3 * scale + 1e-9, "{a} vs {b}");
    }
    let w_min = w.iter().copied().fold(f64::MAX, f64::min);
    assert!(w_min > -scale, "observed energy {w_min}");
    let c = run(&Wall1dParams::paper(Wall1dMethod::Conventional), 3.0);
    let e_conv = col(&c, "energy").iter().copied().fold(f64::MAX, f64::min);
    assert!(e_conv < -10.0 * scale);
}

#[test]
fn original_tdpa_keeps_its_observed_energy_non_negative_yet_the_wall_stays_active() {
    // Hannaford & Ryu's original observer W = T·Σ f(k)·ẋ(k), with the controller acting in the
    // same sample, keeps W >= 0 after every sample by construction (unless the output clips).
    // It does not see the energy the zero-order hold generates (eq. 14), so the plant-side
    // energy of DESIGN.md still goes negative, as for the plain sampled spring.
    let p = Wall1dParams::paper(Wall1dMethod::TdpaVelocity);
    let t = run(&p, 3.0);
    let (w, f, e) = (col(&t, "tdpa_energy"), col(&t, "f"), col(&t, "energy"));
    let limit = p.controller.force_limit as f64;
    for (k, (&wk, &fk)) in w.iter().zip(f).enumerate() {
        if fk.abs() < limit {
            // f32 arithmetic of the observer: rounding of one sample's T·f·ẋ at most.
            assert!(wk >= -1e-9, "observed energy {wk} at sample {k}");
        }
    }
    let scale = 9.0 / (2.0 * 10_000.0);
    assert!(e.iter().copied().fold(f64::MAX, f64::min) < -scale);
}

fn free_space(est: Estimator) -> Wall1dParams {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.controller.estimator = est;
    p.controller.wall_position = 0.09;
    p.hand = Hand::Force(0.0);
    p.xdot0 = 0.01;
    p
}

/// Largest |f_d| in a window of samples.
fn force_peak(t: &Table, from: usize, to: usize) -> f64 {
    col(t, "f")[from..to]
        .iter()
        .map(|f| f.abs())
        .fold(0.0, f64::max)
}

#[test]
fn free_space_ring_per_estimator() {
    // DESIGN.md, free space: out of contact f_d = b(1 - z^-1)^2/(1 + z^-2) xdot (eq. 22), a
    // lossless loop at fs/4. With backward difference it grows; with Tustin the fs/4 ring decays
    // but the estimator's own pole at z = -1 is marginal. The spectral radius of the probed free-
    // space loop (wall far away, stiffness tiny) must tell the same as the simulation.
    let radius = |est| {
        let mut p = free_space(est);
        p.controller.stiffness = 1e-6;
        closed_loop_radius(&p).unwrap().unwrap()
    };
    let b = run(&free_space(Estimator::Backward), 4.0);
    let (early, late) = (force_peak(&b, 200, 400), force_peak(&b, 3800, 4000));
    assert!(late > 1.5 * early, "backward: {early} -> {late}");
    assert!(radius(Estimator::Backward) > 1.0 + 1e-5);
    let f = run(&free_space(Estimator::Filtered { cutoff_hz: 100.0 }), 2.0);
    assert!(force_peak(&f, 1800, 2000) > 2.0 * force_peak(&f, 200, 400));
    assert!(radius(Estimator::Filtered { cutoff_hz: 100.0 }) > 1.0 + 1e-4);
    let t = run(&free_space(Estimator::Tustin), 4.0);
    let (early, late) = (force_peak(&t, 200, 400), force_peak(&t, 3800, 4000));
    assert!(
        late < 2.0 * early && late > 0.0,
        "tustin: {early} -> {late}"
    );
    let rt = radius(Estimator::Tustin);
    assert!((rt - 1.0).abs() < 1e-5, "tustin radius {rt}");
    // Free motion: the device keeps moving at about its initial speed.
    assert!((t.last("xdot") - 0.01).abs() < 0.005);
}

#[test]
fn release_from_the_wall_leaves_at_the_springs_speed() {
    // Start compressed by x0 with no hand: an ideal spring returns all of ½ k x0², so the device
    // leaves at v = -x0 sqrt(k/m) = -0.03 m/s. The wall gives back stored energy it never
    // received in this run, so E ends near -½ k x0² (for WTDR with Tustin or backward difference).
    for est in [Estimator::Tustin, Estimator::Backward] {
        let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
        p.controller.estimator = est;
        p.hand = Hand::Force(0.0);
        p.x0 = 3e-4;
        let t = run(&p, 1.0);
        let v_ideal = -3e-4 * (10_000.0f64).sqrt();
        assert!(t.last("x") < 0.0, "{est:?} still in the wall");
        assert!(
            (t.last("xdot") - v_ideal).abs() < 0.15 * v_ideal.abs(),
            "{est:?}: {}",
            t.last("xdot")
        );
        let e_spring = 0.5 * 10_000.0 * 3e-4 * 3e-4;
        assert!((t.last("energy") + e_spring).abs() < 0.25 * e_spring);
    }
}

#[test]
fn simulation_and_spectral_radius_agree_away_from_the_boundary() {
    // Deep inside and far outside the passive band, at the paper's mass.
    for (ratio, want) in [(0.1, false), (1.0, true), (3.0, true)] {
        let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
        p.controller.wave_impedance = (ratio * 10.0) as f32;
        perturbed_equilibrium(&mut p);
        let sim = judge(&growth_stats(&p, 3.0).unwrap());
        let rho = closed_loop_radius(&p).unwrap().unwrap();
        assert_eq!(sim, want, "ratio {ratio}");
        assert_eq!(rho < 1.0 + 1e-9, want, "ratio {ratio}: radius {rho}");
    }
    // Conventional without damping: eq. (14) says active; the radius exceeds 1.
    let p = Wall1dParams::paper(Wall1dMethod::Conventional);
    assert!(closed_loop_radius(&p).unwrap().unwrap() > 1.0);
    assert!(closed_loop_radius(&Wall1dParams::paper(Wall1dMethod::Tdpa))
        .unwrap()
        .is_none());
}

#[test]
fn settling_time_is_the_last_exit_from_the_2_percent_band() {
    // x = 1 + e^{-t} on [0, 10] s, final value c = 1 + e^{-10}: |x - c| > 0.02 c until
    // e^{-t} = 0.02 c + e^{-10}, i.e. t = -ln(0.02 c + e^{-10}) = 3.91 s.
    let t: Vec<f64> = (0..=10_000).map(|i| i as f64 * 1e-3).collect();
    let x: Vec<f64> = t.iter().map(|t| 1.0 + (-t).exp()).collect();
    let end = x[x.len() - 1];
    let want = -(0.02 * end + (-10.0f64).exp()).ln();
    assert!((settling_time(&t, &x) - want).abs() < 1.5e-3);
}

#[test]
fn bad_parameters_name_the_parameter() {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.mass = 0.0;
    assert!(Wall1d::new(&p).unwrap_err().to_string().contains("mass"));
    let mut p = Wall1dParams::paper(Wall1dMethod::Damped);
    p.device_damping = -1.0;
    assert!(Wall1d::new(&p).unwrap_err().to_string().contains("damping"));
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.controller.delay = 0.0105;
    assert!(Wall1d::new(&p).is_err());
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.hand = Hand::Force(f64::NAN);
    assert!(Wall1d::new(&p)
        .unwrap_err()
        .to_string()
        .contains("hand force"));
}

#[test]
fn a_diverging_run_faults_instead_of_panicking() {
    // A 1 g device with the conventional wall diverges within a fraction of a second: the
    // encoder leaves the position range, the controller returns FAULT and zero force.
    let mut p = Wall1dParams::paper(Wall1dMethod::Conventional);
    p.mass = 1e-3;
    let t = run(&p, 1.0);
    assert!(col(&t, "status").iter().any(|&s| s as u8 & 1 == 1));
    let s = growth_stats(&p, 1.0).unwrap();
    assert!(!judge(&s));
}

#[test]
fn a_passive_hand_settles_where_the_two_springs_balance() {
    // Hand spring k_h to a set point s in series with the wall k: at rest k_h (s - x) = k x,
    // x = k_h s / (k_h + k). With k_h = 500 N/m, s = 6 mm: x = 3/10500 m = 0.2857 mm.
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.hand = Hand::Impedance {
        mass: 0.2,
        damping: 2.0,
        stiffness: 500.0,
        setpoint: 6e-3,
    };
    let t = run(&p, 3.0);
    let want = 500.0 * 6e-3 / (500.0 + 10_000.0);
    assert!((t.last("x") - want).abs() < 1e-3 * want, "{}", t.last("x"));
    assert!((p.ideal_penetration() - want).abs() < 1e-15);
    assert!((t.last("f_hand") - 10_000.0 * want).abs() < 1e-2);
    assert!(col(&t, "energy").iter().all(|&e| e >= -1e-12));
}

#[test]
fn the_encoder_reads_the_nearest_count_ties_away_from_zero() {
    use device_sim::wall1d::encoder_counts;
    // `f64::round` is the nearest integer, ties away from zero (std docs); a position of n·res
    // and of (n ± ½)·res, with res a power of two so that every product is exact.
    let cpu = 1024.0;
    for n in -3000i32..3000 {
        let at = n as f64 / cpu;
        assert_eq!(encoder_counts(at, cpu), n);
        let half = (n as f64 + 0.5) / cpu;
        let want = (n as f64 + 0.5).round() as i32;
        assert_eq!(encoder_counts(half, cpu), want, "{n} + 1/2 counts");
        assert_eq!(want, if n >= 0 { n + 1 } else { n });
    }
    assert_eq!(encoder_counts(-0.0, cpu), 0);
    assert_eq!(encoder_counts(-0.49 / cpu, cpu), 0);
    // The f64s either side of ½ and of 1½ (½ − 2⁻⁵⁴ is the one where `c + ½` rounds up to 1).
    let next =
        |x: f64, up: bool| f64::from_bits(if up { x.to_bits() + 1 } else { x.to_bits() - 1 });
    let cases = [
        (next(0.5, false), 0),
        (next(0.5, true), 1),
        (next(1.5, false), 1),
        (next(1.5, true), 2),
    ];
    for (c, want) in cases {
        assert_eq!(c.round() as i32, want);
        assert_eq!(encoder_counts(c / cpu, cpu), want, "{c} counts");
        assert_eq!(encoder_counts(-c / cpu, cpu), -want, "-{c} counts");
    }
    // Beyond the i32 range the reading saturates; NaN reads as the largest count.
    assert_eq!(encoder_counts(1e300, cpu), i32::MAX);
    assert_eq!(encoder_counts(f64::NEG_INFINITY, cpu), i32::MIN);
    assert_eq!(encoder_counts(f64::NAN, cpu), i32::MAX);
}
