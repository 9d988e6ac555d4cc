//! The device's parameter validation against the core's own analysis: the closed-form band the
//! device checks (eqs. 26-29) equals eq. (13) applied to the implemented controller for the
//! Tustin estimator and trapezoidal integrator; other WTDR settings of the 1-DOF device are
//! refused, the two-link brake device is not band-checked.

mod common;

use firmware_link::convert::{required_damping_closed_form, validate};
use firmware_link::device::Controller;
use firmware_link::wire::{ErrorCode, WireDevice, WireParam, WireParams};
use wtdr_core::analysis::{implemented_band, required_damping_undelayed};
use wtdr_core::controller::{Config, Device, Method, OneDofParams, Params};
use wtdr_core::two_link::TwoLinkParams;
use wtdr_core::velocity::Estimator;
use wtdr_core::wall::Integrator;
use wtdr_core::Param;

#[test]
fn closed_form_equals_eq13_of_the_implemented_controller() {
    // Tustin + trapezoidal: RHS(13)/b = Q(b, w) at every frequency (docs/passivity-findings.md),
    // so the numeric eq. (13) maximum over the probed controller must equal b max Q in closed
    // form, from b/(kT) = 0.1 to 20 across both band edges (kT = 10). Tolerance: the numeric
    // test leaves out w = 0 and w = pi/T, where the maximum can sit, refines a finite grid and
    // solves (e^{jwT} I - A) near its pole at z = 1 for small w, so it agrees to a relative few
    // 1e-6, well inside 1e-5; the accept/refuse edges are tested below.
    // The wall surface is a change of coordinates that the closed form does not see: a wall at
    // 0.2 m gives the same margin.
    for wall_position in [0.0, 0.2] {
        for i in 0..=40 {
            let b = 10.0 * 0.1 * 200f64.powf(i as f64 / 40.0);
            let p = Params {
                wave_impedance: b as f32,
                wall_position,
                ..Params::default()
            };
            let closed = required_damping_closed_form(&p);
            let numeric = required_damping_undelayed(&p.renderer_params()).unwrap();
            assert!(
                (closed - numeric).abs() <= 1e-5 * closed.abs().max(f64::from(p.wave_impedance)),
                "b = {b}, wall at {wall_position} m: closed form {closed} vs eq. (13) {numeric}"
            );
        }
    }
}

#[test]
fn validation_refuses_exactly_outside_the_band() {
    // The band of the implemented controller, found by the core's numeric eq. (13) scan.
    let base = Params::default();
    let band = implemented_band(&base.renderer_params()).unwrap().unwrap();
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
        match validate(Method::Wtdr, &p) {
            Ok(_) => assert!(ok, "b = {b} accepted"),
            Err(ErrorCode::NotPassive { .. }) => assert!(!ok, "b = {b} refused"),
            Err(e) => panic!("{e:?}"),
        }
    }
}

#[test]
fn wtdr_settings_without_a_checked_band_are_refused() {
    // Tustin + backward Euler has a band (0.25-4.64 kT) but not eq. (29)'s; backward difference
    // and the filtered estimator have none; a wall damper leaves eq. (26). b = 35 lies inside
    // the Tustin + backward Euler band, so only the unchecked setting can be the reason.
    let base = Params::default();
    for p in [
        Params {
            integrator: Integrator::BackwardEuler,
            ..base
        },
        Params {
            estimator: Estimator::Backward,
            ..base
        },
        Params {
            estimator: Estimator::Filtered { cutoff_hz: 100.0 },
            ..base
        },
        Params {
            wall_damping: 1.0,
            ..base
        },
    ] {
        assert_eq!(
            validate(Method::Wtdr, &p).err(),
            Some(ErrorCode::BandNotChecked),
            "{p:?}"
        );
        assert!(validate(Method::Conventional, &p).is_ok(), "{p:?}");
    }
}

#[test]
fn two_link_device_is_not_band_checked() {
    // Brakes only take energy out of the arm (device-sim's `brakes_only_absorb`): the two-link
    // device accepts WTDR with the filtered estimator, which has no band on the 1-DOF device.
    let p = Params {
        estimator: Estimator::Filtered { cutoff_hz: 100.0 },
        wall_position: 0.2,
        force_limit: 100.0,
        device: Device::TwoLink(common::two_link()),
        ..Params::default()
    };
    assert!(validate(Method::Wtdr, &p).is_ok());
    let one_dof = Params {
        device: Device::OneDof(OneDofParams {
            position_limit: 0.1,
            ..OneDofParams::default()
        }),
        ..p
    };
    assert_eq!(
        validate(Method::Wtdr, &one_dof).err(),
        Some(ErrorCode::BandNotChecked)
    );
}

#[test]
fn every_core_parameter_has_its_own_wire_name() {
    // One wire variant per core parameter, with the core's name, and no two on one index.
    let mut seen = std::collections::HashSet::new();
    for &p in Param::ALL {
        let w = WireParam::from(p);
        assert_ne!(w, WireParam::Unnamed, "{p:?}");
        assert_eq!(w.param(), Some(p));
        assert_eq!(w.name(), p.name());
        let mut buf = [0u8; 8];
        let bytes = postcard::to_slice(&w, &mut buf).unwrap().to_vec();
        assert!(seen.insert(bytes), "{p:?} shares a wire index");
    }
}

#[test]
fn a_bad_two_link_parameter_names_itself_over_the_wire() {
    // The device's configure path: wire parameters in, a wire error out that names the
    // two-link parameter (protocol 2 sent "a parameter" for every one of them).
    let wire = |tl: TwoLinkParams| -> WireParams {
        (
            Method::Wtdr,
            Params {
                wall_position: 0.2,
                device: Device::TwoLink(tl),
                ..Params::default()
            },
        )
            .into()
    };
    type Change = fn(&mut TwoLinkParams);
    let cases: [(Change, ErrorCode); 4] = [
        (
            |t| t.tendon.k2 = 0.0,
            ErrorCode::NonPositive(WireParam::ReductionRatio2),
        ),
        (
            |t| t.arm.l1 = f32::NAN,
            ErrorCode::NonFinite(WireParam::LinkLength1),
        ),
        (
            |t| t.wall_normal = glam::Vec2::new(0.6, 0.6),
            ErrorCode::OutOfRange(WireParam::WallNormal),
        ),
        (
            |t| t.counts_per_radian = 0.0,
            ErrorCode::NonPositive(WireParam::CountsPerRadian),
        ),
    ];
    for (set, want) in cases {
        let mut tl = TwoLinkParams::default();
        set(&mut tl);
        let p = wire(tl);
        assert!(matches!(p.device, WireDevice::TwoLink(_)));
        assert_eq!(<Config as Controller>::configure(&p).err(), Some(want));
    }
    assert_eq!(WireParam::ReductionRatio2.name(), "reduction ratio k2");
}
