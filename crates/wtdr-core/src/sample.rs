//! What crosses the controller's boundary each sample: the sensor [`Sample`] in, the actuator
//! [`Command`] with its [`Status`] flags out, and the [`Telemetry`] of what the step computed.
//!
//! Integer encoder counts in and `f32` out is what makes host and MCU results bit-identical; the
//! wire protocol's sample, command and telemetry messages mirror these types field for field.

/// Axes of a sample and a command (1-DOF uses axis 0).
pub const AXES: usize = 2;

/// One sensor sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sample {
    /// Encoder counts, one per axis.
    pub counts: [i32; AXES],
    /// Hand force/torque channel (N or N·m); 0 when the device has no such sensor.
    pub hand: [f32; AXES],
}

/// Status flags of a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
pub struct Status(pub u8);

impl Status {
    /// The sample was refused; the output is the safe state (zero).
    pub const FAULT: Status = Status(1);
    /// The output was clipped to its limit.
    pub const SATURATED: Status = Status(2);
    /// The device is in contact with the wall.
    pub const CONTACT: Status = Status(4);

    /// All flags of `other` are set.
    pub const fn contains(self, other: Status) -> bool {
        self.0 & other.0 == other.0
    }
    /// [`Status::FAULT`] is set.
    pub const fn is_fault(self) -> bool {
        self.contains(Status::FAULT)
    }
    /// Union of flags.
    pub const fn with(self, other: Status) -> Status {
        Status(self.0 | other.0)
    }
}

impl From<u8> for Status {
    fn from(bits: u8) -> Self {
        Status(bits)
    }
}

impl From<Status> for u8 {
    fn from(s: Status) -> Self {
        s.0
    }
}

/// The actuator command of one sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Command {
    /// 1-DOF: `output[0]` is the force on the device, N (positive pushes back out of the wall).
    /// Two-link: the brake currents, A.
    pub output: [f32; AXES],
    /// Status flags.
    pub status: Status,
}

impl Command {
    /// The safe state: zero outputs (no force, brakes released) and [`Status::FAULT`].
    pub const FAULT: Command = Command {
        output: [0.0; AXES],
        status: Status::FAULT,
    };
}

/// What the controller saw and computed in its last sample, along the coordinate the wall is
/// rendered in (the 1-DOF axis, or the two-link handle's coordinate along the wall normal).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Telemetry {
    /// Measured position, m.
    pub position: f32,
    /// Estimated velocity, m/s.
    pub velocity: f32,
    /// Force commanded (after the limit), N.
    pub force: f32,
    /// Forward wave `u_l` (√W), device to environment; 0 for the conventional wall.
    pub forward_wave: f32,
    /// Backward wave `v_l` (√W), environment to device; 0 for the conventional wall.
    pub backward_wave: f32,
    /// Environment position `x_e`, m (the measured position for the conventional wall).
    pub env_position: f32,
    /// Environment force `f_e`, N.
    pub env_force: f32,
    /// Work of the commanded force on the measured position, `Σ f(n)(x(n+1) − x(n))`, J: each
    /// term in `f32`, summed with compensation ([`crate::sum::CompensatedSum`]).
    pub energy: f32,
    /// Status of the last command.
    pub status: Status,
}

impl Telemetry {
    /// The telemetry of a refused sample: everything zero but the energy account, and
    /// [`Status::FAULT`].
    pub const fn fault(energy: f32) -> Self {
        Self {
            position: 0.0,
            velocity: 0.0,
            force: 0.0,
            forward_wave: 0.0,
            backward_wave: 0.0,
            env_position: 0.0,
            env_force: 0.0,
            energy,
            status: Status::FAULT,
        }
    }
}

/// Counts up to which every encoder reading is held exactly by an `f32`, 2^24: beyond it two
/// readings would map to one position. A device's `limit · counts_per_unit` must not exceed it.
pub(crate) const MAX_EXACT_COUNTS: f32 = 16_777_216.0;
