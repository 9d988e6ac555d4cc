//! Plant model of the two electromagnetic brakes: torque that follows the commanded current with
//! a first-order lag, and Karnopp stick-slip (a velocity band in which a brake holds up to the
//! torque it has built, and slips at that torque outside it).
//!
//! The model works in brake coordinates (`theta_B = G q`, eq. 30) and in `f64`; it is the
//! plant, not the controller, so it is free of the controller's `f32` and its estimates: it sees
//! the exact shaft speeds.

use wtdr_core::glam::{DMat2, DVec2};

/// Parameters of the brake hardware as the plant sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrakeHardware {
    /// Holding torque per current (N·m/A), the same constant the controller assumes.
    pub torque_per_amp: f64,
    /// Torque the brake reaches at most (N·m), whatever the current.
    pub max_torque: f64,
    /// Time constant of the torque's response to a current step (s); 0 = instantaneous.
    pub lag: f64,
    /// Drag torque with zero current (N·m): bearings, seals, remanence.
    pub residual_torque: f64,
    /// Karnopp band (rad/s): a brake whose shaft turns slower than this counts as stuck.
    pub stick_band: f64,
}

/// The torque each brake has built (N·m, >= 0): the state of the first-order lag.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BrakeTorque(pub [f64; 2]);

impl BrakeHardware {
    /// Builds the torque over `h` seconds (one integration substep, not a sample period) under
    /// constant `currents` (A): the exact solution of `tau' = (tau_cmd - tau) / lag` for a
    /// constant command.
    pub fn build_torque(&self, state: &mut BrakeTorque, currents: [f64; 2], h: f64) {
        let decay = if self.lag > 0.0 {
            (-h / self.lag).exp()
        } else {
            0.0
        };
        for (tau, &i) in state.0.iter_mut().zip(currents.iter()) {
            let cmd = if i.is_finite() {
                (i * self.torque_per_amp).clamp(0.0, self.max_torque)
            } else {
                0.0
            };
            *tau = cmd + (*tau - cmd) * decay;
        }
    }

    /// Torque available to each brake now (N·m): built torque plus drag.
    pub fn available(&self, state: &BrakeTorque) -> [f64; 2] {
        [
            state.0[0] + self.residual_torque,
            state.0[1] + self.residual_torque,
        ]
    }
}

/// Result of one Karnopp step in brake coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    /// Brake torques on the shafts (N·m).
    pub torque: DVec2,
    /// Shaft accelerations for the step (rad/s^2).
    pub acceleration: DVec2,
    /// Which brakes hold during the step.
    pub stuck: [bool; 2],
}

/// Karnopp stick-slip for two coupled brakes over one step of length `h`.
///
/// `mass` is the inertia matrix in brake coordinates, `applied` every other generalised force
/// (hand, Coriolis, joint damping) in brake coordinates, `omega` the shaft speeds and `available`
/// the torque each brake can hold. A brake is stuck when `|omega_i| < band`, or when slipping
/// would reverse its speed within the step (the zero crossing is caught, not stepped over). A
/// stuck brake gets the torque that brings its speed to zero at the end of the step; if that
/// exceeds what it can hold it slips at the available torque in the needed direction. A slipping
/// brake's torque is `-sgn(omega_i) available_i`.
pub fn karnopp(
    mass: DMat2,
    applied: DVec2,
    omega: DVec2,
    available: [f64; 2],
    band: f64,
    h: f64,
) -> Friction {
    let mut stuck = [omega.x.abs() < band, omega.y.abs() < band];
    // Brakes forced to slip at their limit in a given direction after failing to hold.
    let mut forced: [Option<f64>; 2] = [None, None];
    let mut last = None;
    for _ in 0..6 {
        let mut tau = DVec2::ZERO;
        let mut known_tau = [false; 2];
        for i in 0..2 {
            if let Some(t) = forced[i] {
                tau[i] = t;
                known_tau[i] = true;
            } else if !stuck[i] {
                tau[i] = -omega[i].signum() * available[i];
                known_tau[i] = true;
            }
        }
        // Unknowns: acceleration where the torque is known, torque where the brake holds.
        let target = -omega / h;
        let (acc, tau) = solve_mixed(mass, applied, tau, target, known_tau);
        let fr = Friction {
            torque: tau,
            acceleration: acc,
            stuck: [!known_tau[0], !known_tau[1]],
        };
        last = Some(fr);
        // A holding brake that needs more than it has: slip at its limit.
        let mut changed = false;
        let mut worst: Option<(usize, f64)> = None;
        for i in 0..2 {
            if !known_tau[i] && tau[i].abs() > available[i] {
                let ratio = tau[i].abs() / available[i].max(1e-300);
                if worst.is_none_or(|(_, r)| ratio > r) {
                    worst = Some((i, ratio));
                }
            }
        }
        if let Some((i, _)) = worst {
            forced[i] = Some(tau[i].signum() * available[i]);
            stuck[i] = false;
            changed = true;
        }
        if !changed {
            // A slipping brake whose speed would change sign within the step holds instead.
            for i in 0..2 {
                if known_tau[i]
                    && forced[i].is_none()
                    && omega[i] != 0.0
                    && (omega[i] + h * acc[i]) * omega[i] < 0.0
                {
                    stuck[i] = true;
                    changed = true;
                }
            }
        }
        if !changed {
            return fr;
        }
    }
    last.unwrap_or(Friction {
        torque: DVec2::ZERO,
        acceleration: DVec2::ZERO,
        stuck: [false; 2],
    })
}

/// Solves `mass * acc = applied + tau` where, per coordinate, either `tau_i` is known
/// (`known_tau[i]`) and `acc_i` unknown, or `acc_i = target_i` and `tau_i` unknown.
fn solve_mixed(
    mass: DMat2,
    applied: DVec2,
    tau: DVec2,
    target: DVec2,
    known_tau: [bool; 2],
) -> (DVec2, DVec2) {
    let m = |r: usize, c: usize| mass.col(c)[r];
    match known_tau {
        [true, true] => (mass.inverse().mul_vec2(applied + tau), tau),
        [false, false] => (target, mass.mul_vec2(target) - applied),
        [held0, _] => {
            // One brake `i` holds, the other `j` slips.
            let (i, j) = if !held0 { (0, 1) } else { (1, 0) };
            let mut acc = DVec2::ZERO;
            acc[i] = target[i];
            acc[j] = (applied[j] + tau[j] - m(j, i) * acc[i]) / m(j, j);
            let mut t = tau;
            t[i] = m(i, i) * acc[i] + m(i, j) * acc[j] - applied[i];
            (acc, t)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: f64 = 1e-4;

    fn mass() -> DMat2 {
        DMat2::from_cols(DVec2::new(2e-3, 5e-4), DVec2::new(5e-4, 1e-3))
    }

    /// A brake that can hold more than the applied torque holds: zero speed at the end of the
    /// step, brake torque equal and opposite to what it must cancel (Newton: M a = f + tau).
    #[test]
    fn holds_below_its_torque() {
        let f = DVec2::new(0.05, -0.02);
        let r = karnopp(mass(), f, DVec2::ZERO, [1.0, 1.0], 1e-3, H);
        assert_eq!(r.stuck, [true, true]);
        assert!(r.acceleration.abs().max_element() < 1e-12);
        assert!((r.torque + f).abs().max_element() < 1e-12);
    }

    /// Applied torque above the holding torque: the brake slips and its torque is the limit,
    /// opposing the motion that results; the other brake still holds its own shaft.
    #[test]
    fn slips_above_its_torque() {
        let f = DVec2::new(0.5, 0.0);
        let r = karnopp(mass(), f, DVec2::ZERO, [0.1, 1.0], 1e-3, H);
        assert_eq!(r.stuck, [false, true]);
        assert!((r.torque.x + 0.1).abs() < 1e-12);
        assert!(r.acceleration.x > 0.0 && r.acceleration.y.abs() < 1e-12);
        let check = mass().mul_vec2(r.acceleration) - f - r.torque;
        assert!(check.abs().max_element() < 1e-12);
    }

    /// Slipping brakes oppose their speed: tau_i * omega_i <= 0 (a brake is passive), and a
    /// slipping brake that would stop within the step is caught at zero speed.
    #[test]
    fn slipping_brake_dissipates_and_stops() {
        let r = karnopp(
            mass(),
            DVec2::ZERO,
            DVec2::new(2.0, -3.0),
            [0.1, 0.1],
            1e-3,
            H,
        );
        assert_eq!(r.stuck, [false, false]);
        assert!(r.torque.x * 2.0 <= 0.0 && r.torque.y * -3.0 <= 0.0);
        let r = karnopp(
            mass(),
            DVec2::ZERO,
            DVec2::new(1e-2, 0.0),
            [0.5, 0.5],
            1e-3,
            H,
        );
        assert!(r.stuck[0]);
        assert!((1e-2 + H * r.acceleration.x).abs() < 1e-12);
    }

    /// First-order lag: after one time constant a step command reaches 1 - 1/e of its value;
    /// with no lag it is reached at once; non-finite currents give no torque.
    #[test]
    fn torque_lag() {
        let hw = BrakeHardware {
            torque_per_amp: 0.5,
            max_torque: 2.0,
            lag: 0.01,
            residual_torque: 0.0,
            stick_band: 1e-3,
        };
        let mut s = BrakeTorque::default();
        for _ in 0..100 {
            hw.build_torque(&mut s, [2.0, 10.0], 1e-4);
        }
        assert!((s.0[0] - 1.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-12);
        assert!((s.0[1] - 2.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-12);
        let hw0 = BrakeHardware { lag: 0.0, ..hw };
        hw0.build_torque(&mut s, [1.0, f64::NAN], 1e-4);
        assert_eq!(s.0, [0.5, 0.0]);
    }
}
