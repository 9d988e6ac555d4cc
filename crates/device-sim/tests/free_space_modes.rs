//! The free-space loop of DESIGN.md and docs/passivity-findings.md: out of contact the WTDR
//! two-port is `f_d = b(1 − z⁻¹)²/(1 + z⁻²)·ẋ_d` (eq. 22), a lossless loop at fs/4 that only the
//! device and the velocity estimate can damp. 1 kg mass, exact zero-order hold, b = 35 N·s/m,
//! T = 1 ms, the wall far out of reach.

use device_sim::stability::ClosedLoop;
use device_sim::wall1d::{Hand, Wall1d, Wall1dMethod, Wall1dParams};
use wtdr_core::controller::{Device, OneDofParams, Params, Status};
use wtdr_core::passivity::{probe, LinearSampled, StateSpace};
use wtdr_core::velocity::Estimator;

const FILTERED: Estimator = Estimator::Filtered { cutoff_hz: 100.0 };

/// The paper's 1 kg device under WTDR with `estimator`, the wall far out of reach.
fn params(estimator: Estimator) -> Wall1dParams {
    Wall1dParams {
        method: Wall1dMethod::Wtdr,
        controller: Params {
            estimator,
            wall_position: 0.9,
            ..Params::default()
        },
        mass: 1.0,
        ..Wall1dParams::default()
    }
}

/// Mass + controller in free space; linear because the unilateral wall is never reached.
fn free_loop(estimator: Estimator) -> ClosedLoop {
    ClosedLoop::free_space(&params(estimator)).unwrap().unwrap()
}

fn radius(estimator: Estimator) -> f64 {
    let ss: StateSpace<16> = probe(&mut free_loop(estimator)).unwrap();
    ss.spectral_radius()
}

/// Amplitude of the fs/4 component of `f` over `w` samples from `start`: |Σ f(n)·(−j)ⁿ| · 2/w.
fn quarter_rate_amplitude(f: &[f64], start: usize, w: usize) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for (n, &y) in f[start..start + w].iter().enumerate() {
        match n % 4 {
            0 => re += y,
            1 => im -= y,
            2 => re -= y,
            _ => im += y,
        }
    }
    2.0 * (re * re + im * im).sqrt() / w as f64
}

/// Force trace of the linear free loop after a 10 ms, 3 N push from rest (exact positions).
fn pushed(estimator: Estimator, samples: usize) -> Vec<f64> {
    let mut l = free_loop(estimator);
    (0..samples)
        .map(|n| l.step_linear(if n < 10 { 3.0 } else { 0.0 }))
        .collect()
}

#[test]
fn lagging_estimators_make_the_free_loop_grow() {
    // Backward difference and the low-pass add phase lag at fs/4: a mode outside the unit circle.
    assert!(radius(Estimator::Backward) > 1.0 + 1e-5);
    assert!(radius(FILTERED) > 1.0 + 1e-4);
    assert!(radius(FILTERED) > radius(Estimator::Backward));
    // The fs/4 ring grows in a simulation too.
    for e in [Estimator::Backward, FILTERED] {
        let f = pushed(e, 3000);
        assert!(
            quarter_rate_amplitude(&f, 2800, 200) > quarter_rate_amplitude(&f, 100, 200),
            "{e:?}"
        );
    }
}

#[test]
fn tustin_damps_the_quarter_rate_ring_and_keeps_a_marginal_nyquist_mode() {
    // Spectral radius exactly on the unit circle: the Tustin pole at z = −1 (and free motion).
    let r = radius(Estimator::Tustin);
    assert!((r - 1.0).abs() < 1e-9, "{r}");
    // The fs/4 ring itself dies out: for a mass under a held force the Tustin estimate is the
    // exact velocity (x(k) − x(k−1) = T(v(k−1) + v(k))/2), so the device damps the loop.
    let f = pushed(Estimator::Tustin, 1200);
    let early = quarter_rate_amplitude(&f, 20, 200);
    let late = quarter_rate_amplitude(&f, 1000, 200);
    assert!(early > 1e-3, "the push excites the ring: {early}");
    assert!(late < 1e-3 * early, "{early} -> {late}");
}

#[test]
fn quantised_filtered_estimate_drives_the_force_to_its_limit() {
    // With a 0.1 µm encoder the filtered estimator's growing fs/4 mode saturates the force within 5 s.
    let mut p = params(FILTERED);
    p.controller.device = Device::OneDof(OneDofParams {
        counts_per_metre: 1e7,
        position_limit: p.position_limit(),
    });
    p.hand = Hand::Force(3.0);
    let mut scene = Wall1d::new(&p).unwrap();
    let mut saturated_at = None;
    for n in 0..5000 {
        if n == 10 {
            scene.set_hand_force(Some(0.0)).unwrap();
        }
        let out = scene.step_sample();
        if out.status.contains(Status::SATURATED) && saturated_at.is_none() {
            saturated_at = Some(n);
        }
    }
    assert!(saturated_at.is_some(), "force never reached its limit");
}
