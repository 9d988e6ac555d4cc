//! Message types of the host <-> device protocol. The parameter, sample, command and telemetry
//! messages mirror `wtdr_core::controller` field for field, and [`WireParam`] names every
//! `wtdr_core::Param` (see `convert` for the mapping); the core itself carries no serde.

use crate::frame::{Counters, DecodeError};
use serde::{Deserialize, Serialize};

/// Protocol version; a device answering `Hello` with another number is refused by the host.
/// Version 3: each device carries its own encoder and limit (counts per metre and metres, counts
/// per radian and radians), and every parameter has its own name in errors. Version 4: the
/// telemetry's energy is an `f32` (the controller's compensated `f32` account).
pub const PROTOCOL_VERSION: u16 = 4;

/// Shortest watchdog period a device accepts, ms.
pub const WATCHDOG_MIN_MS: u16 = 1;
/// Longest watchdog period a device accepts, ms: a device left pushing longer than this after
/// the host falls silent is not failing safe. (`SetWatchdog` cannot disable the watchdog; only a
/// bench build of the firmware can.)
pub const WATCHDOG_MAX_MS: u16 = 1000;

/// Number of axes in samples and commands: the controller's.
pub use wtdr_core::controller::AXES;

/// Control method (`wtdr_core::controller::Method`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum WireMethod {
    /// Spring (and damper) rendered directly from the measured position.
    Conventional,
    /// Wave transformation with delayed reflection.
    Wtdr,
    /// Conventional wall with the time-domain passivity observer and controller.
    Tdpa,
    /// TDPA with Hannaford & Ryu's original velocity observer.
    TdpaVelocity,
}

/// Velocity estimator (`wtdr_core::velocity::Estimator`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum WireEstimator {
    /// Backward difference.
    Backward,
    /// Tustin (trapezoidal) differentiator.
    Tustin,
    /// Backward difference followed by a first-order low-pass.
    Filtered {
        /// Cut-off frequency, Hz.
        cutoff_hz: f32,
    },
}

/// Environment integrator (`wtdr_core::wall::Integrator`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum WireIntegrator {
    /// Trapezoidal rule.
    Trapezoidal,
    /// Backward Euler.
    BackwardEuler,
}

/// Controller method and parameters (`wtdr_core::controller::Method` and
/// `wtdr_core::controller::Params`), same fields, same units.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct WireParams {
    /// Method.
    pub method: WireMethod,
    /// Wave impedance b, N·s/m.
    pub wave_impedance: f32,
    /// Transmission delay T_d, s.
    pub delay: f32,
    /// Wall stiffness k, N/m.
    pub stiffness: f32,
    /// Wall damping, N·s/m.
    pub wall_damping: f32,
    /// Wall position, m.
    pub wall_position: f32,
    /// Sampling period T, s.
    pub period: f32,
    /// Velocity estimator.
    pub estimator: WireEstimator,
    /// How the WTDR environment integrates its velocity.
    pub integrator: WireIntegrator,
    /// Output force limit, N.
    pub force_limit: f32,
    /// The device and its own parameters (`wtdr_core::controller::Device`); the two-link
    /// device reads the fields above as `wtdr_core::two_link` says.
    pub device: WireDevice,
}

/// Which device the controller drives (`wtdr_core::controller::Device`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum WireDevice {
    /// One axis with a force actuator: `output[0]` is the force, N.
    OneDof(WireOneDofParams),
    /// The two-link arm with two passive brakes: the outputs are the brake currents, A.
    TwoLink(WireTwoLinkParams),
}

/// Parameters of the 1-DOF device (`wtdr_core::controller::OneDofParams`), same fields, same
/// units.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct WireOneDofParams {
    /// Encoder counts per metre.
    pub counts_per_metre: f32,
    /// |x| beyond this is a fault, m.
    pub position_limit: f32,
}

/// Anchoring of the WTDR environment (`wtdr_core::two_link::Anchor`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum WireAnchor {
    /// The environment only follows the wave.
    None,
    /// Put at the measured position whenever the handle is outside the wall.
    FreeSpace,
    /// As `FreeSpace`, once the environment has left the wall too.
    Released,
}

/// Parameters of the two-link device (`wtdr_core::two_link::TwoLinkParams`), same order, nested
/// structs written out, same units.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct WireTwoLinkParams {
    /// Encoder counts per brake-shaft radian.
    pub counts_per_radian: f32,
    /// |theta_B| beyond this is a fault, rad.
    pub shaft_angle_limit: f32,
    /// Link lengths l1, l2, m.
    pub link_lengths: [f32; 2],
    /// Tendon reduction ratios k1, k2 (eq. 30).
    pub reduction: [f32; 2],
    /// Joint angles at zero counts, rad.
    pub home: [f32; 2],
    /// Unit wall normal, pointing into the wall.
    pub wall_normal: [f32; 2],
    /// Largest brake torque, N·m.
    pub brake_max_torque: f32,
    /// Brake torque per current, N·m/A.
    pub brake_torque_per_amp: f32,
    /// Stick-slip dead band of the brake-shaft speed, rad/s.
    pub stick_dead_band: f32,
    /// Hand torque below which a stuck brake gets no sign from the hand, N·m.
    pub stick_hand_threshold: f32,
    /// Estimator of the brake-shaft speeds.
    pub shaft_estimator: WireEstimator,
    /// Smallest |sin(theta_2)| at which forces are rendered.
    pub min_sin_elbow: f32,
    /// Anchoring of the WTDR environment.
    pub anchor: WireAnchor,
}

/// Stick-slip branch of one brake (`wtdr_core::brake::Mode`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WireMode {
    /// Slipping: eq. (31a).
    Slip,
    /// Stuck: eq. (31b).
    #[default]
    Stick,
}

/// What the two-link controller saw and computed in its last sample
/// (`wtdr_core::two_link::TwoLinkTelemetry`), same fields, same units.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
pub struct WireTwoLinkTelemetry {
    /// Joint angles, rad.
    pub joints: [f32; 2],
    /// Measured handle position, m.
    pub handle: [f32; 2],
    /// Estimated brake-shaft speeds, rad/s.
    pub brake_speed: [f32; 2],
    /// Desired handle force, N.
    pub desired: [f32; 2],
    /// Handle force the commanded brake torques give, N.
    pub approximated: [f32; 2],
    /// Signed brake torques, N·m.
    pub brake_torque: [f32; 2],
    /// Stick-slip branch of each brake.
    pub mode: [WireMode; 2],
    /// Brake currents, A.
    pub currents: [f32; 2],
}

/// One sensor sample (`wtdr_core::controller::Sample`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
pub struct WireSample {
    /// Encoder counts per axis.
    pub counts: [i32; AXES],
    /// Hand force/torque channel (N or N·m), 0 if unused.
    pub hand: [f32; AXES],
}

/// One actuator command (`wtdr_core::controller::Command`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
pub struct WireCommand {
    /// Actuator outputs (1-DOF: force in N on axis 0; two-link: brake currents in A).
    pub output: [f32; AXES],
    /// Status flags (`wtdr_core::controller::Status` bits).
    pub status: u8,
}

/// Controller telemetry (`wtdr_core::controller::Telemetry`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
pub struct WireTelemetry {
    /// Measured position, m.
    pub position: f32,
    /// Estimated velocity, m/s.
    pub velocity: f32,
    /// Output force, N.
    pub force: f32,
    /// Forward wave u_l, sqrt(W).
    pub forward_wave: f32,
    /// Backward wave v_l, sqrt(W).
    pub backward_wave: f32,
    /// Environment position, m.
    pub env_position: f32,
    /// Environment force, N.
    pub env_force: f32,
    /// Controller-side energy, J.
    pub energy: f32,
    /// Status flags.
    pub status: u8,
}

/// Why the device is in its safe state (zero outputs).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// No valid request within the watchdog period.
    Watchdog,
    /// A sample carried a non-finite value, or the controller produced one.
    NonFinite,
    /// A parameter set was refused while the device was running.
    RefusedParams,
    /// The firmware panicked (reported in [`Response::Halted`]).
    Panic,
    /// The processor took a HardFault (reported in [`Response::Halted`]).
    HardFault,
    /// The hardware watchdog ran out: the main loop stopped (reported in [`Response::Halted`]).
    LoopStalled,
}

/// Declares [`WireParam`] and its one-to-one mapping onto `wtdr_core::Param` from one list.
macro_rules! wire_params {
    ($($v:ident),+ $(,)?) => {
        /// Which parameter a refusal names: one variant per `wtdr_core::Param`, same name.
        #[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
        pub enum WireParam {
            /// A parameter of a newer core that this protocol version does not name.
            Unnamed,
            $(
                #[doc = concat!("`wtdr_core::Param::", stringify!($v), "`.")]
                $v,
            )+
        }

        impl From<wtdr_core::Param> for WireParam {
            fn from(p: wtdr_core::Param) -> Self {
                match p {
                    $(wtdr_core::Param::$v => WireParam::$v,)+
                    // `Param` is `#[non_exhaustive]`: tests/validate.rs checks that every
                    // variant of `Param::ALL` is named here.
                    _ => WireParam::Unnamed,
                }
            }
        }

        impl WireParam {
            /// The core parameter this names, `None` for [`WireParam::Unnamed`].
            pub const fn param(self) -> Option<wtdr_core::Param> {
                match self {
                    $(WireParam::$v => Some(wtdr_core::Param::$v),)+
                    WireParam::Unnamed => None,
                }
            }

            /// The parameter's name as the core spells it.
            pub const fn name(self) -> &'static str {
                match self.param() {
                    Some(p) => p.name(),
                    None => "a parameter",
                }
            }
        }
    };
}

// The variant index is what goes on the wire: a change here is a new PROTOCOL_VERSION.
wire_params! {
    WaveImpedance,
    Stiffness,
    WallDamping,
    WallPosition,
    Period,
    Delay,
    FilterCutoff,
    ForceLimit,
    TdpaDamperCap,
    CountsPerMetre,
    PositionLimit,
    CountsPerRadian,
    ShaftAngleLimit,
    LinkLength1,
    LinkLength2,
    ReductionRatio1,
    ReductionRatio2,
    HomePose,
    WallNormal,
    BrakeTorqueLimit,
    BrakeTorquePerAmp,
    StickDeadBand,
    StickHandThreshold,
    MinElbowSine,
    Mass,
    Damping,
    InitialPosition,
    InitialVelocity,
    HandForce,
    HandMass,
    HandDamping,
    HandStiffness,
    HandSetPoint,
    LinkMass1,
    LinkMass2,
    HandleMass,
    RotorInertia,
    JointDamping,
    BrakeLag,
    ResidualTorque,
    StickBand,
    CountsPerRevolution,
    PressForce,
    HandSpeed,
    ApproachSpeed,
    Duration,
    ReleaseTime,
    Substeps,
    StartPosition,
    SweepAxisX,
    SweepAxisY,
    Sweep,
    SweepPoint,
    HandTarget,
    HistoryCapacity,
    GripStiffness,
    GripDamping,
}

/// Typed error replies (`wtdr_core::Error` plus the device's own refusals).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum ErrorCode {
    /// The request's protocol version differs from the device's.
    VersionMismatch {
        /// The device's version.
        device: u16,
    },
    /// A parameter is not finite.
    NonFinite(WireParam),
    /// A parameter must be > 0.
    NonPositive(WireParam),
    /// A parameter must be >= 0.
    Negative(WireParam),
    /// A parameter is outside its allowed range.
    OutOfRange(WireParam),
    /// The delay is not a whole number of periods.
    DelayNotWholeSamples,
    /// The delay needs more samples than the device's delay line holds.
    DelayTooLong {
        /// Samples needed.
        needed: u32,
        /// Capacity.
        capacity: u32,
    },
    /// b is outside the passivity band of the configured estimator and integrator: eq. (13)
    /// applied to the implemented controller needs this much device damping (> 0).
    NotPassive {
        /// Requested b, N·s/m.
        b: f32,
        /// Device damping eq. (13) asks for, N·s/m.
        required_damping: f32,
    },
    /// The device is in its safe state; send `Reset` (or accepted parameters) to re-arm.
    SafeState(Fault),
    /// The request or configuration is not supported by this device.
    Unsupported,
    /// WTDR on the 1-DOF device with a setting whose band the device cannot check: it checks `b`
    /// with the closed form of eqs. (27)-(29), which holds for the Tustin estimator, the
    /// trapezoidal integrator and no wall damping only.
    BandNotChecked,
    /// A watchdog period outside the protocol's bounds (0 included: the wire cannot disable it).
    WatchdogPeriod {
        /// Shortest period accepted, ms.
        min_ms: u16,
        /// Longest period accepted, ms.
        max_ms: u16,
    },
    /// The bytes up to a delimiter were not a valid request frame. The reply carries the
    /// sequence number the device expected next, since the frame's own cannot be trusted.
    Malformed(DecodeError),
}

/// What the device reports about itself.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub struct DeviceInfo {
    /// Protocol version.
    pub protocol: u16,
    /// Firmware version (major, minor, patch).
    pub firmware: [u8; 3],
    /// Board name, zero-padded ASCII.
    pub board: [u8; 16],
    /// Watchdog period, ms (0 = disabled).
    pub watchdog_ms: u16,
    /// Delay-line capacity in samples.
    pub delay_capacity: u32,
}

impl DeviceInfo {
    /// The board name as text (up to the first NUL).
    pub fn board_name(&self) -> &str {
        let end = self
            .board
            .iter()
            .position(|&c| c == 0)
            .unwrap_or(self.board.len());
        core::str::from_utf8(self.board.get(..end).unwrap_or(&[])).unwrap_or("?")
    }
}

/// Host -> device.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum Request {
    /// Version handshake; answered with [`Response::Hello`] or a `VersionMismatch` error.
    Hello {
        /// The host's protocol version.
        protocol: u16,
    },
    /// Replace the controller parameters (validated; refused sets keep the old ones).
    SetParams(WireParams),
    /// Read the active parameters.
    GetParams,
    /// Run one control step; answered with [`Response::Command`].
    Sample(WireSample),
    /// Read controller telemetry and device state.
    GetTelemetry,
    /// Set the watchdog period, ms (0 disables it).
    SetWatchdog {
        /// Period, ms.
        period_ms: u16,
    },
    /// Leave the safe state and restart the controller from a clean state.
    Reset,
    /// Test builds of the firmware only (feature `test-faults`): acknowledge, then fail in the
    /// way asked, so a test can check that the fault path leaves zero outputs. Other builds
    /// answer `Error(Unsupported)`.
    TestFault(TestFault),
}

/// The failure a [`Request::TestFault`] asks a firmware test build for.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TestFault {
    /// A Rust panic.
    Panic,
    /// An undefined instruction, escalated to a HardFault.
    HardFault,
    /// The main loop stops (spins), so the hardware watchdog runs out.
    Stall,
}

/// Device state reported with telemetry.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct DeviceStatus {
    /// Controller telemetry.
    pub telemetry: WireTelemetry,
    /// Why the device is in its safe state, if it is.
    pub fault: Option<Fault>,
    /// The device's link counters.
    pub counters: Counters,
    /// The two-link controller's detail (`None` for the 1-DOF device).
    pub two_link: Option<WireTwoLinkTelemetry>,
    /// The outputs the device holds (what its main loop applies to the actuators).
    pub output: [f32; AXES],
    /// Receive overruns of the device's UART (bytes lost in the hardware), since start.
    pub uart_overruns: u32,
    /// The device's clock when it answered, ms.
    pub now_ms: u32,
    /// The device's clock at the last fresh sample (the watchdog's last feed), ms.
    pub fed_ms: u32,
    /// The device's clock when the current fault latched, ms (0 when there is none).
    pub fault_ms: u32,
}

/// Device -> host. Every reply carries the sequence number of its request, except
/// [`Response::Fault`], which the device sends on its own when it enters the safe state.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum Response {
    /// Handshake reply.
    Hello(DeviceInfo),
    /// The request was carried out.
    Ack,
    /// Active parameters.
    Params(WireParams),
    /// The control step's output.
    Command(WireCommand),
    /// Telemetry and state.
    Status(DeviceStatus),
    /// The request was refused.
    Error(ErrorCode),
    /// Unsolicited: the device entered its safe state.
    Fault(Fault),
    /// Unsolicited, the last frame before the firmware halts: it has already driven every
    /// output to its safe state, and `outputs` is what the actuator layer holds after that.
    Halted {
        /// Why it halts.
        why: Fault,
        /// The actuator outputs read back after the safe-state write.
        outputs: [f32; AXES],
    },
}
