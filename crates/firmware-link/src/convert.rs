//! One-to-one mapping between the wire messages and `wtdr_core::controller` (and
//! `wtdr_core::two_link`), and the device's parameter validation: `Config::new`, then for WTDR on
//! the 1-DOF device the band of eqs. (27)-(29) in closed form, which for the Tustin estimator and
//! the trapezoidal integrator is exactly eq. (13) applied to the implemented controller
//! (`wtdr_core::analysis`; `tests/validate.rs` checks the two agree).
//!
//! The wire's parameter message carries the method with the parameters; the core keeps them
//! apart (`Config::new(method, &params)`), so they map as a pair.

use crate::device::Controller;
use crate::wire::*;
use wtdr_core::brake::{BrakeDrive, Mode, StickSlip};
use wtdr_core::controller::{
    Command, Config, Device, Method, OneDofParams, Params, Sample, State, Telemetry,
};
use wtdr_core::kinematics::{CoupledTendon, TwoLink};
use wtdr_core::passivity::q_max_closed_form;
use wtdr_core::two_link::{Anchor, TwoLinkParams, TwoLinkTelemetry};
use wtdr_core::velocity::Estimator;
use wtdr_core::wall::Integrator;
use wtdr_core::Error;

/// `From` both ways between a core enum and its wire mirror with the same variants: unit
/// variants, variants with one value (`Variant(binding)`) and variants with named fields
/// (`Variant { field }`), each value converting with `Into`. The exhaustive matches make a
/// variant added on one side a compile error until it is mirrored.
macro_rules! mirror_enum {
    ($core:ident <=> $wire:ident {
        $($v:ident $(($t:ident))? $({ $($s:ident),+ })?),+ $(,)?
    }) => {
        mirror_enum!(@one $core => $wire { $($v $(($t))? $({ $($s),+ })?),+ });
        mirror_enum!(@one $wire => $core { $($v $(($t))? $({ $($s),+ })?),+ });
    };
    (@one $from:ident => $to:ident { $($v:ident $(($t:ident))? $({ $($s:ident),+ })?),+ }) => {
        impl From<$from> for $to {
            fn from(x: $from) -> Self {
                match x {
                    $($from::$v $(($t))? $({ $($s),+ })? =>
                        $to::$v $(($t.into()))? $({ $($s: $s.into()),+ })?,)+
                }
            }
        }
    };
}

/// `From` both ways between a core struct and its wire mirror with the same field names, each
/// field converting with `Into` (the identity where both sides have the same type) or, marked
/// `via f`, with `f`. The struct literals name every field, so a field added on one side is a
/// compile error until it is mirrored. `(extra: E, Core) <=> Wire` pairs the core struct with a
/// value that the wire carries as a field of its own.
macro_rules! mirror_struct {
    ($core:ident <=> $wire:ident { $($f:ident $(via $via:path)?),+ $(,)? }) => {
        mirror_struct!(@one $core => $wire { $($f $(via $via)?),+ });
        mirror_struct!(@one $wire => $core { $($f $(via $via)?),+ });
    };
    (($extra:ident: $et:ident, $core:ident) <=> $wire:ident { $($f:ident),+ $(,)? }) => {
        impl From<($et, $core)> for $wire {
            fn from(($extra, x): ($et, $core)) -> Self {
                Self { $extra: $extra.into(), $($f: x.$f.into(),)+ }
            }
        }

        impl From<$wire> for ($et, $core) {
            fn from(x: $wire) -> Self {
                (x.$extra.into(), $core { $($f: x.$f.into(),)+ })
            }
        }
    };
    (@one $from:ident => $to:ident { $($f:ident $(via $via:path)?),+ }) => {
        impl From<$from> for $to {
            fn from(x: $from) -> Self {
                Self { $($f: mirror_struct!(@field x.$f $(, $via)?),)+ }
            }
        }
    };
    (@field $e:expr) => { $e.into() };
    (@field $e:expr, $via:path) => { $via($e) };
}

/// A pair converted element by element (written out: `array::map` is a loop through an
/// out-of-line `try_map`).
fn each<T: Into<U>, U>([a, b]: [T; 2]) -> [U; 2] {
    [a.into(), b.into()]
}

mirror_enum!(Method <=> WireMethod { Conventional, Wtdr, Tdpa, TdpaVelocity });
mirror_enum!(Integrator <=> WireIntegrator { Trapezoidal, BackwardEuler });
mirror_enum!(Anchor <=> WireAnchor { None, FreeSpace, Released });
mirror_enum!(Mode <=> WireMode { Slip, Stick });
mirror_enum!(Estimator <=> WireEstimator { Backward, Tustin, Filtered { cutoff_hz } });
mirror_enum!(Device <=> WireDevice { OneDof(p), TwoLink(p) });

mirror_struct!((method: Method, Params) <=> WireParams {
    wave_impedance, delay, stiffness, wall_damping, wall_position, period, estimator,
    integrator, force_limit, device,
});
mirror_struct!(OneDofParams <=> WireOneDofParams { counts_per_metre, position_limit });
mirror_struct!(TwoLinkTelemetry <=> WireTwoLinkTelemetry {
    joints, handle, brake_speed, desired, approximated, brake_torque, mode via each, currents,
});
mirror_struct!(Sample <=> WireSample { counts, hand });
mirror_struct!(Command <=> WireCommand { output, status });
mirror_struct!(Telemetry <=> WireTelemetry {
    position, velocity, force, forward_wave, backward_wave, env_position, env_force, energy,
    status,
});

impl From<TwoLinkParams> for WireTwoLinkParams {
    fn from(p: TwoLinkParams) -> Self {
        Self {
            counts_per_radian: p.counts_per_radian,
            shaft_angle_limit: p.shaft_angle_limit,
            link_lengths: [p.arm.l1, p.arm.l2],
            reduction: [p.tendon.k1, p.tendon.k2],
            home: p.home.to_array(),
            wall_normal: p.wall_normal.to_array(),
            brake_max_torque: p.brake.max_torque,
            brake_torque_per_amp: p.brake.torque_per_amp,
            stick_dead_band: p.stick_slip.dead_band,
            stick_hand_threshold: p.stick_slip.hand_threshold,
            shaft_estimator: p.shaft_estimator.into(),
            min_sin_elbow: p.min_sin_elbow,
            anchor: p.anchor.into(),
        }
    }
}

impl From<WireTwoLinkParams> for TwoLinkParams {
    fn from(p: WireTwoLinkParams) -> Self {
        let [l1, l2] = p.link_lengths;
        let [k1, k2] = p.reduction;
        Self {
            counts_per_radian: p.counts_per_radian,
            shaft_angle_limit: p.shaft_angle_limit,
            arm: TwoLink { l1, l2 },
            tendon: CoupledTendon { k1, k2 },
            home: p.home.into(),
            wall_normal: p.wall_normal.into(),
            brake: BrakeDrive {
                max_torque: p.brake_max_torque,
                torque_per_amp: p.brake_torque_per_amp,
            },
            stick_slip: StickSlip {
                dead_band: p.stick_dead_band,
                hand_threshold: p.stick_hand_threshold,
            },
            shaft_estimator: p.shaft_estimator.into(),
            min_sin_elbow: p.min_sin_elbow,
            anchor: p.anchor.into(),
        }
    }
}

impl From<Error> for ErrorCode {
    fn from(e: Error) -> Self {
        let n = |x: usize| u32::try_from(x).unwrap_or(u32::MAX);
        match e {
            Error::NonFinite(p) => ErrorCode::NonFinite(p.into()),
            Error::NonPositive(p) => ErrorCode::NonPositive(p.into()),
            Error::Negative(p) => ErrorCode::Negative(p.into()),
            Error::OutOfRange(p) => ErrorCode::OutOfRange(p.into()),
            Error::DelayNotWholeSamples => ErrorCode::DelayNotWholeSamples,
            Error::DelayTooLong { needed, capacity } => ErrorCode::DelayTooLong {
                needed: n(needed),
                capacity: n(capacity),
            },
            _ => ErrorCode::Unsupported,
        }
    }
}

/// Eq. (13)'s largest right-hand side (N·s/m) for WTDR with the Tustin estimator, the
/// trapezoidal integrator, no wall damping and no delay, in closed form: `b · max_ω Q(b, ω)` of
/// eqs. (26)-(28), since for that pair RHS(13)/b equals Q at every frequency. Negative: `b`
/// lies inside the eq. (29) band. Computed in `f32`, as the device computes it (the MCU has no
/// `f64`); NaN on overflow.
pub fn required_damping_closed_form(p: &Params) -> f64 {
    f64::from(required_damping(p))
}

/// [`required_damping_closed_form`] in the `f32` the device checks.
fn required_damping(p: &Params) -> f32 {
    let b = p.wave_impedance;
    b * q_max_closed_form(b, p.stiffness, p.period)
}

/// Whether the device can check `p`'s band: the setting of eqs. (26)-(29), Tustin velocity,
/// trapezoidal environment and no wall damping. Other pairs have another band (Tustin with
/// backward Euler, docs/passivity-findings.md) or none (backward difference, filtered); the
/// device refuses them rather than run an unchecked WTDR on a force actuator.
pub fn band_checkable(p: &Params) -> bool {
    p.estimator == Estimator::Tustin
        && p.integrator == Integrator::Trapezoidal
        && p.wall_damping == 0.0
}

/// The device's validation: `Config::new` (every parameter finite and in range), then for
/// WTDR on the 1-DOF device the passivity of the controller at the requested `b`
/// ([`required_damping_closed_form`]; settings it cannot check are refused with
/// [`ErrorCode::BandNotChecked`]). The two-link device has no band check: its brakes only
/// take energy out of the arm, whatever `b`, so no choice of `b` makes it active.
pub fn validate(method: Method, p: &Params) -> Result<Config, ErrorCode> {
    let config = Config::new(method, p)?;
    if method == Method::Wtdr && !p.device.is_two_link() {
        if !band_checkable(p) {
            return Err(ErrorCode::BandNotChecked);
        }
        let need = required_damping(p);
        if need.is_nan() || need >= 0.0 {
            return Err(ErrorCode::NotPassive {
                b: p.wave_impedance,
                required_damping: need,
            });
        }
    }
    Ok(config)
}

/// The core's method and parameters of a wire parameter set. Out of line: a field-by-field
/// copy is smaller on its own than inlined into the request handler (the firmware's flash).
#[inline(never)]
fn core_params(p: &WireParams) -> (Method, Params) {
    (*p).into()
}

impl Controller for Config {
    type State = State;

    fn configure(p: &WireParams) -> Result<Self, ErrorCode> {
        let (method, params) = core_params(p);
        validate(method, &params)
    }

    fn params(&self) -> WireParams {
        (self.method(), *Config::params(self)).into()
    }

    fn new_state(&self) -> State {
        Config::new_state(self)
    }

    fn step(&self, state: &mut State, sample: &WireSample) -> WireCommand {
        Config::step(self, state, &Sample::from(*sample)).into()
    }

    fn telemetry(state: &State) -> WireTelemetry {
        state.telemetry().into()
    }

    fn two_link_telemetry(&self, state: &State) -> Option<WireTwoLinkTelemetry> {
        match Config::params(self).device {
            Device::OneDof(_) => None,
            Device::TwoLink(_) => Some((*state.two_link()).into()),
        }
    }
}
