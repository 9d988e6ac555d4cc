//! Typed errors of configuration: each names the parameter at fault.

use core::fmt;

/// A configuration parameter, named in errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Param {
    /// Wave impedance `b`, N·s/m.
    WaveImpedance,
    /// Wall stiffness `k`, N/m.
    Stiffness,
    /// Wall damping `B`, N·s/m.
    WallDamping,
    /// Wall surface position, m.
    WallPosition,
    /// Sample period `T`, s.
    Period,
    /// Transmission delay `T_d`, s.
    Delay,
    /// Encoder resolution, counts per metre (or per radian).
    CountsPerUnit,
    /// Output force limit, N.
    ForceLimit,
    /// Position range beyond which a sample is a fault, m.
    PositionLimit,
    /// Cut-off frequency of the filtered velocity estimator, Hz.
    FilterCutoff,
    /// Device mass, kg.
    Mass,
    /// Device damping, N·s/m.
    Damping,
    /// Any other parameter, by name.
    Other(&'static str),
}

impl Param {
    /// The parameter's name as the CLI spells it.
    pub const fn name(self) -> &'static str {
        match self {
            Param::WaveImpedance => "wave impedance b",
            Param::Stiffness => "stiffness k",
            Param::WallDamping => "wall damping",
            Param::WallPosition => "wall position",
            Param::Period => "period T",
            Param::Delay => "delay T_d",
            Param::CountsPerUnit => "counts per unit",
            Param::ForceLimit => "force limit",
            Param::PositionLimit => "position limit",
            Param::FilterCutoff => "filter cut-off",
            Param::Mass => "mass",
            Param::Damping => "damping",
            Param::Other(name) => name,
        }
    }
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

/// `x` must be finite and > 0.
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
