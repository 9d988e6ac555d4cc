//! Time-domain passivity (Hannaford & Ryu, IEEE T-RA 18(1), 2002): a passivity observer that
//! sums the energy flowing into the virtual environment, and a passivity controller, a variable
//! damper that dissipates whatever the observer finds negative.
//!
//! Impedance causality (position in, force out), one port, sign convention of eq. (10): the
//! force `f` pushes the device back, so `f·ẋ > 0` is power flowing into the environment.
//!
//! - Observer: `W(n) = Σ_{j<n} f(j)·(x(j+1) − x(j))`, the force held over each period times
//!   the measured displacement during that period: under a zero-order hold this is exactly the
//!   work the device received (up to the encoder). H&R's original sum `T·Σ f(n)·ẋ(n)` pairs each
//!   force with the velocity of the period *before* it; for the sampled spring of eq. (14) with a
//!   backward-difference velocity it equals `k/2·Σ(x_n² − x_{n−1}²) + k/2·Σ(Δx)²`, so it reports
//!   the hold's energy generation (`−k/2·Σ(Δx)²`) with the wrong sign and never acts. The
//!   position-increment form is the one of Ryu, Kim & Hannaford (ICRA 2004).
//! - Controller: `α(n) = min(−W(n) / (T·ẋ(n)²), α_max)` if `W(n) < 0` and `ẋ(n) ≠ 0`, else 0;
//!   the force is `f(n) = f_e(n) + α(n)·ẋ(n)`, a damper sized to return the deficit within the
//!   next period. Without the cap, a velocity estimate near zero at a turning point asks for an
//!   unbounded damper whose force, held over a period in which the device does move, injects far
//!   more energy than it removes. The controller uses `α_max = kT`, twice Colgate's `kT/2`
//!   (eq. (14)): enough to make the sampled spring passive at every frequency.
//!
//! The damper acts on the estimated velocity and the next displacement is not known when it is
//! chosen, so `W` can dip below zero for a sample before the controller pulls it back. The
//! output is clipped to the force limit here, so that the observer counts the force actually
//! commanded; without the clip a tiny velocity asks for an unbounded damper.
//!
//! [`Observer::Velocity`] is H&R's original form, kept as a baseline: `W(n) = T·Σ_{j≤n} f(j)·ẋ(j)`
//! with the controller acting in the same sample, `f(n) = f_e(n) + α(n)·ẋ(n)`,
//! `α(n) = −W'(n)/(T·ẋ(n)²)` for `W'(n) = W(n−1) + T·f_e(n)·ẋ(n) < 0`, no cap. Its observed
//! energy is then `≥ 0` after every sample by construction (as long as the output is not clipped),
//! and yet the sampled wall stays active: the observer does not see the energy the hold generates.

use crate::error::{positive, Error, Param};
use crate::num::gather_lanes;
use crate::sum::kahan_add;
use crate::{Lane, Mask, Real};

/// What the passivity observer sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Observer {
    /// Held force times measured displacement, `Σ f(n)·(x(n+1) − x(n))` (Ryu, Kim & Hannaford 2004).
    #[default]
    Displacement,
    /// Force times estimated velocity, `T·Σ f(n)·ẋ(n)` (Hannaford & Ryu 2002).
    Velocity,
}

/// A validated passivity observer/controller for one sample period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassivityController<R> {
    period: R,
    force_limit: R,
    max_damping: R,
    observer: Observer,
}

/// Observer state: the observed energy (a compensated sum), the last force and position.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TdpaState<R: Lane> {
    /// Observed energy `W(n)` before the controller acted, J.
    pub energy: R,
    /// Kahan compensation of `energy`.
    compensation: R,
    /// Damping `α(n)` of the last sample, N·s/m.
    pub damping: R,
    /// Force commanded in the last sample, N.
    last_force: R,
    /// Position of the last sample, m.
    last_position: R,
    /// False until the first sample after a reset.
    primed: R::Mask,
}

impl<R: Lane> TdpaState<R> {
    /// Back to the default state in the lanes where `mask` holds.
    pub(crate) fn reset_where(&mut self, mask: R::Mask) {
        let zero = |x: R| R::select(mask, R::ZERO, x);
        *self = Self {
            energy: zero(self.energy),
            compensation: zero(self.compensation),
            damping: zero(self.damping),
            last_force: zero(self.last_force),
            last_position: zero(self.last_position),
            primed: self.primed & !mask,
        };
    }

    fn add(&mut self, x: R) {
        kahan_add(&mut self.energy, &mut self.compensation, x);
    }
}

impl<R: Real> PassivityController<R> {
    /// For sample period `period` (s), output limit `force_limit` (N) and damper cap
    /// `max_damping` (N·s/m), all finite and > 0.
    pub fn new(period: R, force_limit: R, max_damping: R) -> Result<Self, Error> {
        Ok(Self {
            period: positive(period, Param::Period)?,
            force_limit: positive(force_limit, Param::ForceLimit)?,
            max_damping: positive(max_damping, Param::TdpaDamperCap)?,
            observer: Observer::Displacement,
        })
    }

    /// The same controller with another observer.
    pub fn with_observer(mut self, observer: Observer) -> Self {
        self.observer = observer;
        self
    }
}

impl<R: Lane> PassivityController<R> {
    /// One sample: environment force `f_e` (N), estimated velocity `ẋ` (m/s) and measured
    /// position `x` (m) in; the force to command (N) out. Never fails; a non-finite input yields
    /// a non-finite force, which the controller's output stage turns into a fault.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn step(&self, state: &mut TdpaState<R>, env_force: R, velocity: R, position: R) -> R {
        if R::LANES > 1 {
            return self.step_lanes(state, env_force, velocity, position);
        }
        if self.observer == Observer::Velocity {
            return self.step_velocity_observer(state, env_force, velocity);
        }
        // A scalar: the lanes' selects as the branches they stand for (the MCU's code).
        if state.primed.any() {
            state.add(state.last_force * (position - state.last_position));
        }
        let velocity_sq = velocity * velocity;
        let mut alpha = R::ZERO;
        if state.energy.lane(0) < R::Scalar::ZERO && velocity_sq.lane(0) > R::Scalar::ZERO {
            let a = (R::ZERO - state.energy) / (self.period * velocity_sq);
            if a.lane(0).is_finite() {
                alpha = R::select(a.greater(self.max_damping), self.max_damping, a);
            }
        }
        let mut force = env_force + alpha * velocity;
        if force.lane(0) > self.force_limit.lane(0) {
            force = self.force_limit;
        } else if force.lane(0) < (R::ZERO - self.force_limit).lane(0) {
            force = R::ZERO - self.force_limit;
        }
        state.damping = alpha;
        state.last_force = force;
        state.last_position = position;
        state.primed = R::Mask::splat(true);
        force
    }

    /// [`PassivityController::step`] in lanes: both sides of every branch computed, then selected.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn step_lanes(&self, state: &mut TdpaState<R>, env_force: R, velocity: R, position: R) -> R {
        if self.observer == Observer::Velocity {
            return self.step_velocity_observer(state, env_force, velocity);
        }
        state.primed.any_then(|primed| {
            let mut observed = *state;
            observed.add(state.last_force * (position - state.last_position));
            state.energy = R::select(primed, observed.energy, state.energy);
            state.compensation = R::select(primed, observed.compensation, state.compensation);
        });
        let velocity_sq = velocity * velocity;
        let alpha = R::choose(
            state
                .energy
                .less(R::ZERO)
                .and_also(|| velocity_sq.greater(R::ZERO)),
            || {
                let a = (R::ZERO - state.energy) / (self.period * velocity_sq);
                R::choose(
                    a.finite(),
                    || R::choose(a.greater(self.max_damping), || self.max_damping, || a),
                    || R::ZERO,
                )
            },
            || R::ZERO,
        );
        let force = self.clip(env_force + alpha * velocity);
        state.damping = alpha;
        state.last_force = force;
        state.last_position = position;
        state.primed = R::Mask::splat(true);
        force
    }

    /// [`Observer::Velocity`]: observe and dissipate within the same sample.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn step_velocity_observer(&self, state: &mut TdpaState<R>, env_force: R, velocity: R) -> R {
        let velocity_sq = velocity * velocity;
        let w = state.energy + self.period * env_force * velocity;
        let alpha = R::choose(
            w.less(R::ZERO).and_also(|| velocity_sq.greater(R::ZERO)),
            || {
                let a = (R::ZERO - w) / (self.period * velocity_sq);
                R::choose(a.finite(), || a, || R::ZERO)
            },
            || R::ZERO,
        );
        let force = self.clip(env_force + alpha * velocity);
        // The observer counts the force actually commanded.
        state.energy = state.energy + self.period * force * velocity;
        state.damping = alpha;
        state.last_force = force;
        state.primed = R::Mask::splat(true);
        force
    }

    /// `force` clipped to `±force_limit`.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn clip(&self, force: R) -> R {
        let mut force = force;
        let over = force.greater(self.force_limit);
        over.any_then(|over| force = R::select(over, self.force_limit, force));
        let low = R::ZERO - self.force_limit;
        let under = (!over).and_also(|| force.less(low));
        under.any_then(|under| force = R::select(under, low, force));
        force
    }

    /// The controllers of `LANES` scalar runs as the lanes of one; `None` unless every lane
    /// has the same observer.
    pub fn from_lanes(lane: impl Fn(usize) -> PassivityController<R::Scalar>) -> Option<Self> {
        Some(gather_lanes!(lane: period, force_limit, max_damping; observer))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observer_sums_held_force_times_displacement() {
        // W(n) = Σ f(j)(x(j+1) − x(j)): with f = 2 N held while x goes 0 → 1 mm → 3 mm, W = 6 mJ.
        let pc = PassivityController::new(1e-3f64, 1e3, 1e12).unwrap();
        let mut st = TdpaState::default();
        pc.step(&mut st, 2.0, 1.0, 0.0);
        pc.step(&mut st, 2.0, 1.0, 1e-3);
        pc.step(&mut st, 2.0, 2.0, 3e-3);
        assert!((st.energy - 6e-3).abs() < 1e-15);
        assert_eq!(st.damping, 0.0);
    }

    #[test]
    fn a_deficit_buys_the_damper_that_returns_it_in_one_period() {
        // The environment pushed along the motion (W < 0): α = −W/(T ẋ²), so that the damper's
        // work over the next period at the same velocity, α ẋ · ẋ T, equals −W.
        let t = 1e-3f64;
        let pc = PassivityController::new(t, 1e3, 1e12).unwrap();
        let mut st = TdpaState::default();
        pc.step(&mut st, -2.0, 0.5, 0.0);
        let f = pc.step(&mut st, 0.0, 0.5, 0.5e-3);
        let w = -2.0 * 0.5e-3;
        let alpha = -w / (t * 0.25);
        assert!((st.energy - w).abs() < 1e-15);
        assert!((st.damping - alpha).abs() < 1e-9);
        assert!((f - alpha * 0.5).abs() < 1e-9);
        assert!((alpha * 0.5 * 0.5 * t + w).abs() < 1e-15);
    }

    /// A controller with `force_limit` and damper cap `max_damping` after the environment
    /// pushed with 5 N along 1 mm of motion (W = −5 mJ), then one sample at ẋ = 1 mm/s, where
    /// α = 5e-3/(1e-3 · 1e-6) = 5e6 N·s/m would ask for 5000 N. Returns the controller, its
    /// state and that sample's force.
    fn after_a_deficit_moving_slowly(
        force_limit: f64,
        max_damping: f64,
    ) -> (PassivityController<f64>, TdpaState<f64>, f64) {
        let pc = PassivityController::new(1e-3, force_limit, max_damping).unwrap();
        let mut st = TdpaState::default();
        pc.step(&mut st, -5.0, 1.0, 0.0);
        let f = pc.step(&mut st, 0.0, 1e-3, 1e-3);
        (pc, st, f)
    }

    #[test]
    fn the_damper_is_clipped_and_the_observer_counts_the_clipped_force() {
        let (pc, mut st, f) = after_a_deficit_moving_slowly(10.0, 1e12);
        assert_eq!(f, 10.0);
        pc.step(&mut st, 0.0, 1e-3, 2e-3);
        assert!((st.energy - (-5e-3 + 10.0 * 1e-3)).abs() < 1e-15);
    }

    #[test]
    fn the_damper_is_capped() {
        // The cap holds α at 10 N·s/m.
        let (_, st, f) = after_a_deficit_moving_slowly(1e3, 10.0);
        assert_eq!(st.damping, 10.0);
        assert!((f - 10.0 * 1e-3).abs() < 1e-15);
    }

    #[test]
    fn velocity_observer_returns_the_deficit_in_the_same_sample() {
        // H&R 2002: W' = W + T f_e ẋ < 0 buys α = −W'/(T ẋ²), after which W = W' + T α ẋ² = 0.
        let t = 1e-3f64;
        let pc = PassivityController::new(t, 1e3, 1.0)
            .unwrap()
            .with_observer(Observer::Velocity);
        let mut st = TdpaState::default();
        let f = pc.step(&mut st, -2.0, 0.5, 0.0);
        let alpha = 2.0 * 0.5 * t / (t * 0.25);
        assert!((st.damping - alpha).abs() < 1e-9);
        assert!((f - (-2.0 + alpha * 0.5)).abs() < 1e-9);
        assert!(st.energy.abs() < 1e-15);
        // Positive flow is only observed.
        let f = pc.step(&mut st, 3.0, 0.5, 0.0);
        assert_eq!(f, 3.0);
        assert!((st.energy - 1.5e-3).abs() < 1e-15);
    }

    #[test]
    fn no_motion_no_damper() {
        let pc = PassivityController::new(1e-3f32, 1e3, 1e12).unwrap();
        let mut st = TdpaState::default();
        pc.step(&mut st, -5.0, 1.0, 0.0);
        pc.step(&mut st, 0.0, 1.0, 1e-3);
        // W < 0 but ẋ = 0: nothing to damp against.
        assert_eq!(pc.step(&mut st, 5.0, 0.0, 1e-3), 5.0);
        assert!(PassivityController::new(0.0f32, 1.0, 1.0).is_err());
        assert!(PassivityController::new(1e-3f32, 0.0, 1.0).is_err());
        assert!(PassivityController::new(1e-3f32, 1.0, -1.0).is_err());
    }
}
