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
    Command, Config, Device, Method, OneDofParams, Params, Sample, State, Status, Telemetry,
};
use wtdr_core::kinematics::{CoupledTendon, TwoLink};
use wtdr_core::passivity::q_max_closed_form;
use wtdr_core::two_link::{Anchor, TwoLinkParams, TwoLinkTelemetry};
use wtdr_core::velocity::Estimator;
use wtdr_core::wall::Integrator;
use wtdr_core::Error;

/// `From` both ways between a core enum and its wire mirror with the same unit variants: the
/// exhaustive matches make a variant added on one side a compile error until it is mirrored.
macro_rules! mirror_enum {
    ($core:ident <=> $wire:ident { $($v:ident),+ $(,)? }) => {
        impl From<$core> for $wire {
            fn from(x: $core) -> Self {
                match x {
                    $($core::$v => $wire::$v,)+
                }
            }
        }

        impl From<$wire> for $core {
            fn from(x: $wire) -> Self {
                match x {
                    $($wire::$v => $core::$v,)+
                }
            }
        }
    };
}

mirror_enum!(Method <=> WireMethod { Conventional, Wtdr, Tdpa, TdpaVelocity });
mirror_enum!(Integrator <=> WireIntegrator { Trapezoidal, BackwardEuler });
mirror_enum!(Anchor <=> WireAnchor { None, FreeSpace, Released });
mirror_enum!(Mode <=> WireMode { Slip, Stick });

impl From<Estimator> for WireEstimator {
    fn from(e: Estimator) -> Self {
        match e {
            Estimator::Backward => WireEstimator::Backward,
            Estimator::Tustin => WireEstimator::Tustin,
            Estimator::Filtered { cutoff_hz } => WireEstimator::Filtered { cutoff_hz },
        }
    }
}

impl From<WireEstimator> for Estimator {
    fn from(e: WireEstimator) -> Self {
        match e {
            WireEstimator::Backward => Estimator::Backward,
            WireEstimator::Tustin => Estimator::Tustin,
            WireEstimator::Filtered { cutoff_hz } => Estimator::Filtered { cutoff_hz },
        }
    }
}

impl From<(Method, Params)> for WireParams {
    fn from((method, p): (Method, Params)) -> Self {
        Self {
            method: method.into(),
            wave_impedance: p.wave_impedance,
            delay: p.delay,
            stiffness: p.stiffness,
            wall_damping: p.wall_damping,
            wall_position: p.wall_position,
            period: p.period,
            estimator: p.estimator.into(),
            integrator: p.integrator.into(),
            force_limit: p.force_limit,
            device: p.device.into(),
        }
    }
}

impl From<WireParams> for (Method, Params) {
    fn from(p: WireParams) -> Self {
        let params = Params {
            wave_impedance: p.wave_impedance,
            delay: p.delay,
            stiffness: p.stiffness,
            wall_damping: p.wall_damping,
            wall_position: p.wall_position,
            period: p.period,
            estimator: p.estimator.into(),
            integrator: p.integrator.into(),
            force_limit: p.force_limit,
            device: p.device.into(),
        };
        (p.method.into(), params)
    }
}

impl From<Device> for WireDevice {
    fn from(d: Device) -> Self {
        match d {
            Device::OneDof(o) => WireDevice::OneDof(o.into()),
            Device::TwoLink(t) => WireDevice::TwoLink(t.into()),
        }
    }
}

impl From<WireDevice> for Device {
    fn from(d: WireDevice) -> Self {
        match d {
            WireDevice::OneDof(o) => Device::OneDof(o.into()),
            WireDevice::TwoLink(t) => Device::TwoLink(t.into()),
        }
    }
}

impl From<OneDofParams> for WireOneDofParams {
    fn from(p: OneDofParams) -> Self {
        Self {
            counts_per_metre: p.counts_per_metre,
            position_limit: p.position_limit,
        }
    }
}

impl From<WireOneDofParams> for OneDofParams {
    fn from(p: WireOneDofParams) -> Self {
        Self {
            counts_per_metre: p.counts_per_metre,
            position_limit: p.position_limit,
        }
    }
}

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

impl From<TwoLinkTelemetry> for WireTwoLinkTelemetry {
    fn from(t: TwoLinkTelemetry) -> Self {
        Self {
            joints: t.joints.to_array(),
            handle: t.handle.to_array(),
            brake_speed: t.brake_speed.to_array(),
            desired: t.desired.to_array(),
            approximated: t.approximated.to_array(),
            brake_torque: t.brake_torque.to_array(),
            mode: t.mode.map(WireMode::from),
            currents: t.currents,
        }
    }
}

impl From<WireTwoLinkTelemetry> for TwoLinkTelemetry {
    fn from(t: WireTwoLinkTelemetry) -> Self {
        Self {
            joints: t.joints.into(),
            handle: t.handle.into(),
            brake_speed: t.brake_speed.into(),
            desired: t.desired.into(),
            approximated: t.approximated.into(),
            brake_torque: t.brake_torque.into(),
            mode: t.mode.map(Mode::from),
            currents: t.currents,
        }
    }
}

impl From<Sample> for WireSample {
    fn from(s: Sample) -> Self {
        Self {
            counts: s.counts,
            hand: s.hand,
        }
    }
}

impl From<WireSample> for Sample {
    fn from(s: WireSample) -> Self {
        Self {
            counts: s.counts,
            hand: s.hand,
        }
    }
}

impl From<Command> for WireCommand {
    fn from(c: Command) -> Self {
        Self {
            output: c.output,
            status: c.status.0,
        }
    }
}

impl From<WireCommand> for Command {
    fn from(c: WireCommand) -> Self {
        Self {
            output: c.output,
            status: Status(c.status),
        }
    }
}

impl From<Telemetry> for WireTelemetry {
    fn from(t: Telemetry) -> Self {
        Self {
            position: t.position,
            velocity: t.velocity,
            force: t.force,
            forward_wave: t.forward_wave,
            backward_wave: t.backward_wave,
            env_position: t.env_position,
            env_force: t.env_force,
            energy: t.energy,
            status: t.status.0,
        }
    }
}

impl From<WireTelemetry> for Telemetry {
    fn from(t: WireTelemetry) -> Self {
        Self {
            position: t.position,
            velocity: t.velocity,
            force: t.force,
            forward_wave: t.forward_wave,
            backward_wave: t.backward_wave,
            env_position: t.env_position,
            env_force: t.env_force,
            energy: t.energy,
            status: Status(t.status),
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
/// lies inside the eq. (29) band.
pub fn required_damping_closed_form(p: &Params) -> f64 {
    let b = f64::from(p.wave_impedance);
    b * q_max_closed_form(b, f64::from(p.stiffness), f64::from(p.period))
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
        let need = required_damping_closed_form(p);
        if need.is_nan() || need >= 0.0 {
            return Err(ErrorCode::NotPassive {
                b: p.wave_impedance,
                required_damping: need as f32,
            });
        }
    }
    Ok(config)
}

impl Controller for Config {
    type State = State;

    fn configure(p: &WireParams) -> Result<Self, ErrorCode> {
        let (method, params) = (*p).into();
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
