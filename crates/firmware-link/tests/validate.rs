//! The device's parameter validation against the core's own analysis: eq. (13) for the
//! implemented controller, with and without transmission delay.

use firmware_link::convert::{required_damping_undelayed, validate};
use firmware_link::wire::ErrorCode;
use wtdr_core::analysis::{implemented_band, required_damping};
use wtdr_core::controller::Params;
use wtdr_core::velocity::Estimator;
use wtdr_core::wall::Integrator;

#[test]
fn undelayed_check_equals_the_core_analysis_without_delay() {
    for estimator in [
        Estimator::Tustin,
        Estimator::Backward,
        Estimator::Filtered { cutoff_hz: 100.0 },
    ] {
        for b in [2.0f32, 5.0, 20.0, 35.0, 40.0] {
            let p = Params {
                estimator,
                wave_impedance: b,
                ..Params::default()
            };
            let ours = required_damping_undelayed(&p).unwrap();
            let core = required_damping(&p).unwrap();
            assert!(
                (ours - core).abs() <= 1e-12 * core.abs().max(1.0),
                "{ours} vs {core}"
            );
        }
    }
}

#[test]
fn validation_refuses_exactly_outside_the_band() {
    for integrator in [Integrator::Trapezoidal, Integrator::BackwardEuler] {
        let base = Params {
            integrator,
            ..Params::default()
        };
        let band = implemented_band(&base).unwrap().unwrap();
        let hi = band.hi.unwrap();
        for (b, ok) in [
            (0.95 * band.lo, false),
            (1.05 * band.lo, true),
            (0.95 * hi, true),
            (1.05 * hi, false),
        ] {
            let p = Params {
                wave_impedance: b as f32,
                ..base
            };
            match validate(&p) {
                Ok(_) => assert!(ok, "b = {b} accepted"),
                Err(ErrorCode::NotPassive { .. }) => assert!(!ok, "b = {b} refused"),
                Err(e) => panic!("{e:?}"),
            }
        }
    }
}
