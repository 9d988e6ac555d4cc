//! Typed errors of configuration: each names the parameter at fault.

use core::fmt;

/// Declares [`Param`] with each variant's name, and [`Param::ALL`], from one list: a variant
/// cannot be added without its name, nor left out of `ALL`.
macro_rules! params {
    ($($(#[$doc:meta])* $v:ident => $name:literal,)+) => {
        /// A parameter, named in errors: the controller's, each device's, and those of the
        /// simulated plants and scenes (which validate with the same [`Error`]).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[non_exhaustive]
        pub enum Param {
            $($(#[$doc])* $v,)+
        }

        impl Param {
            /// Every parameter, in declaration order.
            pub const ALL: &'static [Param] = &[$(Param::$v,)+];

            /// The parameter's name as the CLI and the error messages spell it.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Param::$v => $name,)+
                }
            }
        }
    };
}

params! {
    // The renderer (every device).
    /// Wave impedance `b`, N·s/m.
    WaveImpedance => "wave impedance b",
    /// Wall stiffness `k`, N/m.
    Stiffness => "stiffness k",
    /// Wall damping `B`, N·s/m.
    WallDamping => "wall damping",
    /// Wall surface position, m.
    WallPosition => "wall position",
    /// Sample period `T`, s.
    Period => "period T",
    /// Transmission delay `T_d`, s.
    Delay => "delay T_d",
    /// Cut-off frequency of the filtered velocity estimator, Hz.
    FilterCutoff => "filter cut-off",
    /// Output force limit, N.
    ForceLimit => "force limit",
    /// Damper cap of the time-domain passivity controller, N·s/m.
    TdpaDamperCap => "TDPA damper cap",
    // The 1-DOF device.
    /// Encoder resolution of the 1-DOF axis, counts per metre.
    CountsPerMetre => "counts per metre",
    /// Position range beyond which a 1-DOF sample is a fault, m.
    PositionLimit => "position limit",
    // The two-link device.
    /// Encoder resolution of the brake shafts, counts per radian.
    CountsPerRadian => "counts per radian",
    /// Brake-shaft angle beyond which a two-link sample is a fault, rad.
    ShaftAngleLimit => "shaft angle limit",
    /// Length of the first link `l1`, m.
    LinkLength1 => "link length l1",
    /// Length of the second link `l2`, m.
    LinkLength2 => "link length l2",
    /// Tendon reduction ratio `k1` (eq. 30).
    ReductionRatio1 => "reduction ratio k1",
    /// Tendon reduction ratio `k2` (eq. 30).
    ReductionRatio2 => "reduction ratio k2",
    /// Joint angles at zero encoder counts, rad.
    HomePose => "home pose",
    /// Unit normal of the wall.
    WallNormal => "wall normal",
    /// Largest brake torque, N·m.
    BrakeTorqueLimit => "brake torque limit",
    /// Brake torque per current, N·m/A.
    BrakeTorquePerAmp => "brake torque per amp",
    /// Dead band of the stick-slip decision, rad/s.
    StickDeadBand => "stick dead band",
    /// Hand torque below which a stuck brake takes no sign from the hand, N·m.
    StickHandThreshold => "stick hand threshold",
    /// Smallest `|sin θ_2|` at which forces are rendered.
    MinElbowSine => "minimum elbow sine",
    // Simulated plants and scenes.
    /// Device mass, kg.
    Mass => "mass",
    /// Device damping, N·s/m.
    Damping => "damping",
    /// Initial position, m.
    InitialPosition => "initial position",
    /// Initial velocity, m/s.
    InitialVelocity => "initial velocity",
    /// Constant hand force, N.
    HandForce => "hand force",
    /// Hand mass, kg.
    HandMass => "hand mass",
    /// Hand damping, N·s/m.
    HandDamping => "hand damping",
    /// Hand stiffness, N/m.
    HandStiffness => "hand stiffness",
    /// Stiffness of the hand's grip on the two-link handle, N/m.
    GripStiffness => "grip stiffness",
    /// Damping of the hand's grip on the two-link handle, N·s/m.
    GripDamping => "grip damping",
    /// Where the hand spring is relaxed, m.
    HandSetPoint => "hand set point",
    /// Mass of the first link, kg.
    LinkMass1 => "link mass 1",
    /// Mass of the second link, kg.
    LinkMass2 => "link mass 2",
    /// Mass of the handle, kg.
    HandleMass => "handle mass",
    /// Inertia of a brake rotor, kg·m².
    RotorInertia => "rotor inertia",
    /// Joint damping, N·m·s/rad.
    JointDamping => "joint damping",
    /// Time constant of the brake torque, s.
    BrakeLag => "brake lag",
    /// Torque a released brake still applies, N·m.
    ResidualTorque => "residual torque",
    /// Speed band of the simulated brakes' stick, rad/s.
    StickBand => "stick band",
    /// Encoder resolution of a simulated brake shaft, counts per revolution.
    CountsPerRevolution => "counts per revolution",
    /// Force with which the hand presses toward the wall, N.
    PressForce => "press force",
    /// Speed of the hand along the wall, m/s.
    HandSpeed => "hand speed",
    /// Speed of the hand's approach to the wall, m/s.
    ApproachSpeed => "approach speed",
    /// Length of a run, s.
    Duration => "duration",
    /// Time at which the hand lets go, s.
    ReleaseTime => "release time",
    /// Plant integration steps per sample period.
    Substeps => "substeps",
    /// Start position of the handle, m.
    StartPosition => "start",
    /// The x axis of a stability sweep.
    SweepAxisX => "sweep x axis",
    /// The y axis of a stability sweep.
    SweepAxisY => "sweep y axis",
    /// A sweep as a whole (its cells).
    Sweep => "sweep",
    /// One point of a sweep.
    SweepPoint => "sweep point",
    /// Where the hand is driven to (a live set point), m.
    HandTarget => "hand target",
    /// Number of samples a bounded history holds.
    HistoryCapacity => "history capacity",
}

/// Why a configuration was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// The parameter must be finite.
    NonFinite(Param),
    /// The parameter must be strictly positive.
    NonPositive(Param),
    /// The parameter must not be negative.
    Negative(Param),
    /// The parameter is outside the range this configuration supports.
    OutOfRange(Param),
    /// `T_d / T` is not a whole number of samples.
    DelayNotWholeSamples,
    /// `T_d / T` needs more samples than the delay line holds.
    DelayTooLong {
        /// Samples `T_d / T` asks for.
        needed: usize,
        /// Samples the delay line holds.
        capacity: usize,
    },
    /// The state-space dimension exceeds the analysis capacity.
    DimensionTooLarge {
        /// Dimension asked for.
        needed: usize,
        /// Capacity of the analysis buffers.
        capacity: usize,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite(p) => write!(f, "{} must be finite", p.name()),
            Error::NonPositive(p) => write!(f, "{} must be > 0", p.name()),
            Error::Negative(p) => write!(f, "{} must be >= 0", p.name()),
            Error::OutOfRange(p) => write!(f, "{} is out of range", p.name()),
            Error::DelayNotWholeSamples => {
                write!(f, "delay T_d must be a whole number of sample periods T")
            }
            Error::DelayTooLong { needed, capacity } => write!(
                f,
                "delay T_d needs {needed} samples but the delay line holds {capacity}"
            ),
            Error::DimensionTooLarge { needed, capacity } => write!(
                f,
                "state dimension {needed} exceeds the analysis capacity {capacity}"
            ),
        }
    }
}

impl core::error::Error for Error {}

/// `x` must be finite and > 0. Out of line: the parameter checks call it a dozen times (the
/// firmware's flash).
#[inline(never)]
pub fn positive<R: crate::Real>(x: R, p: Param) -> Result<R, Error> {
    if !x.is_finite() {
        Err(Error::NonFinite(p))
    } else if x <= R::ZERO {
        Err(Error::NonPositive(p))
    } else {
        Ok(x)
    }
}

/// `x` must be finite and >= 0.
pub fn non_negative<R: crate::Real>(x: R, p: Param) -> Result<R, Error> {
    if !x.is_finite() {
        Err(Error::NonFinite(p))
    } else if x < R::ZERO {
        Err(Error::Negative(p))
    } else {
        Ok(x)
    }
}

/// `x` must be finite.
pub fn finite<R: crate::Real>(x: R, p: Param) -> Result<R, Error> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::NonFinite(p))
    }
}

/// The bound a value must keep, for [`check_in_order`]; the error it gives names the
/// parameter of its table entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Bound {
    /// Finite and > 0 ([`positive`]).
    Positive,
    /// Finite and >= 0 ([`non_negative`]).
    NonNegative,
    /// Finite ([`finite`]).
    Finite,
    /// Below 1, else [`Error::OutOfRange`].
    BelowOne,
    /// At most 10^-3 (a unit vector's `| |n| - 1 |`), else [`Error::OutOfRange`].
    UnitLength,
    /// A limit times counts per unit: every reading within the limit is exact in an `f32`
    /// ([`crate::sample::MAX_EXACT_COUNTS`]), else [`Error::OutOfRange`].
    ExactCounts,
}

/// Checks `values[i]` against `bounds[i]`, in order: the first out of its bound names its
/// parameter, as the same sequence of [`positive`], [`non_negative`], [`finite`] and range
/// checks would. One loop over a constant table instead of a check written out per parameter
/// (the firmware's flash).
#[inline(never)]
// `!(x <= max)`: a NaN product is out of range too.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub(crate) fn check_in_order(values: &[f32], bounds: &[(Param, Bound)]) -> Result<(), Error> {
    for (&x, &(p, bound)) in values.iter().zip(bounds) {
        let finite_bound = matches!(bound, Bound::Positive | Bound::NonNegative | Bound::Finite);
        let error = if finite_bound && !x.is_finite() {
            Error::NonFinite(p)
        } else if bound == Bound::Positive && x <= 0.0 {
            Error::NonPositive(p)
        } else if bound == Bound::NonNegative && x < 0.0 {
            Error::Negative(p)
        } else if (bound == Bound::BelowOne && x >= 1.0)
            || (bound == Bound::UnitLength && x > 1e-3)
            || (bound == Bound::ExactCounts && !(x <= crate::sample::MAX_EXACT_COUNTS))
        {
            Error::OutOfRange(p)
        } else {
            continue;
        };
        return Err(error);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every parameter names itself: no two share a name, so an error message always says
    /// which one is at fault.
    #[test]
    fn every_parameter_has_its_own_name() {
        for (i, a) in Param::ALL.iter().enumerate() {
            assert!(!a.name().is_empty(), "{a:?}");
            for b in &Param::ALL[i + 1..] {
                assert_ne!(a.name(), b.name(), "{a:?} and {b:?}");
            }
        }
    }
}
