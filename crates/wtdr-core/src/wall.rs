//! The virtual wall of eq. (11): a unilateral spring with an optional damper, and the
//! integrator that turns the environment's commanded velocity into its position.
//!
//! Positions are along the wall normal; penetration `p = x − x_wall > 0` means contact.

use crate::error::{finite, non_negative, positive, Error, Param};
use crate::num::gather_lanes;
use crate::{Lane, Mask, Real};

/// How the environment integrates its velocity into its position (the admittance side, fig. 7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// `x(n) = x(n−1) + T/2·(ẋ(n) + ẋ(n−1))`: eq. (23) corrected, `T(1+z⁻¹)/(2(1−z⁻¹))`.
    #[default]
    Trapezoidal,
    /// `x(n) = x(n−1) + T·ẋ(n)`.
    BackwardEuler,
}

impl Integrator {
    /// Short name as the CLI spells it.
    pub const fn name(&self) -> &'static str {
        match self {
            Integrator::Trapezoidal => "trapezoidal",
            Integrator::BackwardEuler => "backward-euler",
        }
    }
}

/// A validated wall: stiffness `k` (N/m), damping `B` (N·s/m), surface position (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall<R> {
    stiffness: R,
    damping: R,
    position: R,
    unilateral: bool,
}

impl<R: Real> Wall<R> {
    /// A unilateral wall; `k > 0`, `B ≥ 0`, all finite.
    pub fn new(stiffness: R, damping: R, position: R) -> Result<Self, Error> {
        Ok(Self {
            stiffness: positive(stiffness, Param::Stiffness)?,
            damping: non_negative(damping, Param::WallDamping)?,
            position: finite(position, Param::WallPosition)?,
            unilateral: true,
        })
    }

    /// The same wall without the unilateral constraint: the linear system that the passivity
    /// analysis of eqs. (13)-(29) studies.
    pub fn bilateral(mut self) -> Self {
        self.unilateral = false;
        self
    }

    /// `k`, N/m.
    pub fn stiffness(&self) -> R {
        self.stiffness
    }

    /// `B`, N·s/m.
    pub fn damping(&self) -> R {
        self.damping
    }

    /// Surface position, m.
    pub fn position(&self) -> R {
        self.position
    }

    /// Admittance-side wall (the environment of fig. 7) for a port that commands the velocity
    /// `ẋ = a − c·f` (for WTDR `a = √(2b)u_r/b`, `c = 1/b`): the constants of the one linear
    /// equation that solves velocity and force of a sample together, computed once.
    pub fn admittance(&self, integrator: Integrator, period: R, c: R) -> AdmittanceWall<R> {
        let (h, trapezoidal) = match integrator {
            Integrator::Trapezoidal => (R::HALF * period, true),
            Integrator::BackwardEuler => (period, false),
        };
        let g = self.stiffness * h + self.damping;
        AdmittanceWall {
            wall: *self,
            h,
            g,
            c,
            inv_den: R::ONE / (R::ONE + g * c),
            trapezoidal,
        }
    }
}

impl<R: Lane> Wall<R> {
    /// Impedance-side wall (the conventional interface of fig. 4): force from the sampled
    /// position and velocity, `f = k·p + B·ẋ` in contact, never pulling (`f ≥ 0`).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn force(&self, position: R, velocity: R) -> R {
        let p = position - self.position;
        let f = self.stiffness * p + self.damping * velocity;
        if R::LANES > 1 {
            let free = p.less_eq(R::ZERO).or_else(|| f.less(R::ZERO));
            return R::select(R::Mask::splat(self.unilateral) & free, R::ZERO, f);
        }
        // A scalar: the branch written out (the MCU's code).
        if self.unilateral && (p.lane(0) <= R::Scalar::ZERO || f.lane(0) < R::Scalar::ZERO) {
            R::ZERO
        } else {
            f
        }
    }

    /// The walls of `LANES` scalar runs as the lanes of one; `None` unless every lane is
    /// unilateral or every lane bilateral.
    pub fn from_lanes(lane: impl Fn(usize) -> Wall<R::Scalar>) -> Option<Self> {
        Some(gather_lanes!(lane: stiffness, damping, position; unilateral))
    }
}

/// A [`Wall`] on the admittance side with its solve constants (see [`Wall::admittance`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdmittanceWall<R> {
    wall: Wall<R>,
    h: R,
    g: R,
    c: R,
    inv_den: R,
    trapezoidal: bool,
}

impl<R: Real> AdmittanceWall<R> {
    /// The wall.
    pub fn wall(&self) -> &Wall<R> {
        &self.wall
    }

    /// The same without the unilateral constraint (see [`Wall::bilateral`]).
    pub fn bilateral(mut self) -> Self {
        self.wall = self.wall.bilateral();
        self
    }
}

impl<R: Lane> AdmittanceWall<R> {
    /// One sample: `a` of the commanded velocity `ẋ = a − c·f` in; `state` advances.
    /// Returns `(ẋ_e, f_e)`.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn solve(&self, state: &mut WallState<R>, a: R) -> (R, R) {
        // x(n) = base + h·ẋ(n)
        let base = if self.trapezoidal {
            state.position + self.h * state.velocity
        } else {
            state.position
        };
        let w = &self.wall;
        let p_base = base - w.position;
        // f = k·(p_base + h·ẋ) + B·ẋ with ẋ = a − c·f  =>  f·(1 + g·c) = k·p_base + g·a
        let f_contact = (w.stiffness * p_base + self.g * a) * self.inv_den;
        let (velocity, force) = if R::LANES == 1 {
            // The scalar's branch, written out (the MCU's code).
            let free =
                (p_base + self.h * a).less_eq(R::ZERO).any() || f_contact.less(R::ZERO).any();
            if w.unilateral && free {
                (a, R::ZERO)
            } else {
                (a - self.c * f_contact, f_contact)
            }
        } else {
            let free = (p_base + self.h * a)
                .less_eq(R::ZERO)
                .or_else(|| f_contact.less(R::ZERO));
            let free = R::Mask::splat(w.unilateral).and_also(|| free);
            (
                R::select(free, a, a - self.c * f_contact),
                R::select(free, R::ZERO, f_contact),
            )
        };
        state.position = base + self.h * velocity;
        state.velocity = velocity;
        (velocity, force)
    }

    /// The environments of `LANES` scalar runs as the lanes of one; `None` unless every lane
    /// integrates the same way and has the same kind of wall.
    pub fn from_lanes(lane: impl Fn(usize) -> AdmittanceWall<R::Scalar>) -> Option<Self> {
        Some(Self {
            wall: Wall::from_lanes(|i| lane(i).wall)?,
            h: R::from_fn(|i| lane(i).h),
            g: R::from_fn(|i| lane(i).g),
            c: R::from_fn(|i| lane(i).c),
            inv_den: R::from_fn(|i| lane(i).inv_den),
            trapezoidal: R::uniform(|i| lane(i).trapezoidal)?,
        })
    }
}

/// State of the admittance-side environment: its position and last velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallState<R> {
    /// Environment position `x_e(n−1)`, m.
    pub position: R,
    /// Environment velocity `ẋ_e(n−1)`, m/s.
    pub velocity: R,
}
