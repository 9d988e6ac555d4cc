//! Velocity estimators from sampled (encoder) position.
//!
//! | estimator  | `H(z) = ẋ/x`                                   |
//! |------------|------------------------------------------------|
//! | backward   | `(1 − z⁻¹)/T`                                   |
//! | Tustin     | `2(1 − z⁻¹)/(T(1 + z⁻¹))` (pole at z = −1)      |
//! | filtered   | `(1 − α)(1 − z⁻¹)/(T(1 − α z⁻¹))`, `α = e^{−2π f_c T}` |

use crate::error::{positive, Error, Param};
use crate::num::gather_lanes;
use crate::{Lane, Mask, Real};

/// Which estimator, as configured.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Estimator {
    /// Backward difference.
    Backward,
    /// Tustin (bilinear) differentiator.
    #[default]
    Tustin,
    /// Backward difference through a first-order low-pass of cut-off `cutoff_hz`.
    Filtered {
        /// Cut-off frequency, Hz; `0 < f_c < 1/(2T)`.
        cutoff_hz: f32,
    },
}

impl Estimator {
    /// Short name as the CLI spells it.
    pub const fn name(&self) -> &'static str {
        match self {
            Estimator::Backward => "backward",
            Estimator::Tustin => "tustin",
            Estimator::Filtered { .. } => "filtered",
        }
    }
}

/// A validated estimator for one sample period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityFilter<R> {
    kind: Kind,
    inv_t: R,
    alpha: R,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Backward,
    Tustin,
    Filtered,
}

impl<R: Real> VelocityFilter<R> {
    /// Validates the estimator for sample period `period` (s).
    pub fn new(estimator: Estimator, period: R) -> Result<Self, Error> {
        let period = positive(period, Param::Period)?;
        let inv_t = R::ONE / period;
        let (kind, alpha) = match estimator {
            Estimator::Backward => (Kind::Backward, R::ZERO),
            Estimator::Tustin => (Kind::Tustin, R::ZERO),
            Estimator::Filtered { cutoff_hz } => {
                let fc = positive(cutoff_hz as f64, Param::FilterCutoff)?;
                let t = period.to_f64();
                if fc * t >= 0.5 {
                    return Err(Error::OutOfRange(Param::FilterCutoff));
                }
                let alpha = libm::exp(-2.0 * core::f64::consts::PI * fc * t);
                (Kind::Filtered, R::from_f64(alpha))
            }
        };
        Ok(Self { kind, inv_t, alpha })
    }

    /// The filter pole `α` (0 for backward and Tustin).
    pub fn alpha(&self) -> R {
        self.alpha
    }
}

impl<R: Lane> VelocityFilter<R> {
    /// One sample: position `x(n)` in, velocity estimate out. The first sample after a reset
    /// only records the position and returns 0.
    #[inline]
    pub fn step(&self, state: &mut EstimatorState<R>, x: R) -> R {
        let fresh = !state.primed;
        if fresh.all() {
            state.primed = R::Mask::splat(true);
            state.position = x;
            state.velocity = R::ZERO;
            return R::ZERO;
        }
        let diff = (x - state.position) * self.inv_t;
        let velocity = match self.kind {
            Kind::Backward => diff,
            Kind::Tustin => R::TWO * diff - state.velocity,
            Kind::Filtered => self.alpha * state.velocity + (R::ONE - self.alpha) * diff,
        };
        // Lanes that start now (a scalar never gets here fresh).
        let velocity = R::select(fresh, R::ZERO, velocity);
        fresh.any_then(|fresh| state.primed = state.primed | fresh);
        state.position = x;
        state.velocity = velocity;
        velocity
    }

    /// The estimators of `LANES` scalar runs as the lanes of one (`lane(i)` is run `i`'s);
    /// `None` unless every lane has the same kind of estimator.
    pub fn from_lanes(lane: impl Fn(usize) -> VelocityFilter<R::Scalar>) -> Option<Self> {
        Some(gather_lanes!(lane: inv_t, alpha; kind))
    }
}

/// State of an estimator: the previous position and estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EstimatorState<R: Lane> {
    /// `x(n−1)`, m.
    pub position: R,
    /// `ẋ(n−1)`, m/s.
    pub velocity: R,
    /// False until the first sample after a reset.
    pub primed: R::Mask,
}
