//! Passive brakes on the two-link arm: the reference forces of eqs. (31a-b) per brake
//! (Karnopp stick-slip with a velocity dead band), the force approximation of a desired handle
//! force by non-negative brake torques (the paper's `R_2-` case), saturation and torque -> current.
//!
//! Everything is in brake coordinates (see [`crate::kinematics`]). The handle force per unit
//! torque of brake `i` is column `i` of `M = J^-T G^T`, because `F = J^-T tau = J^-T G^T tau_B`.
//! A brake can only oppose: in slip its torque has the sign `-sgn(omega_Bi)` (eq. 31a), in stick
//! it holds against the hand's torque on its shaft, `tau_hB = G^-T J^T F_h`, so its sign is
//! `-sgn(tau_hBi)` (eq. 31b). Brake torques are written `tau_Bi = s_i a_i` with the sign `s_i`
//! from eqs. (31a-b) and a magnitude `a_i >= 0` that the current sets.

use glam::{Mat2, Vec2};

use crate::kinematics::CoupledTendon;

/// Which branch of Karnopp's model decided a brake's sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Mode {
    /// `|omega_Bi|` above the dead band: eq. (31a).
    Slip,
    /// `|omega_Bi|` within the dead band: eq. (31b).
    #[default]
    Stick,
}

/// Thresholds of the stick-slip decision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StickSlip {
    /// Brake-shaft speed below which a brake counts as stuck (rad/s).
    pub dead_band: f32,
    /// Hand torque on a brake shaft below which it gives no sign in stick (N·m). A stuck brake
    /// with no measurable hand torque (hand channel unused) is given the sign that helps the
    /// desired force: it holds whichever way it is pushed.
    pub hand_threshold: f32,
}

/// The reference forces of eqs. (31a-b) for both brakes.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ReferenceForces {
    /// `R_i = s_i M_i`: handle force per N·m of brake `i` (1/m); zero if the sign is zero.
    pub force: [Vec2; 2],
    /// `s_i` in {-1, 0, +1}: the sign of brake `i`'s torque in brake coordinates.
    pub sign: [f32; 2],
    /// Which branch decided `s_i`.
    pub mode: [Mode; 2],
}

/// `M = J^-T G^T`: column `i` is the handle force per N·m of brake `i` (1/m).
#[inline]
pub fn force_per_brake_torque(jacobian_inv_t: Mat2, tendon: &CoupledTendon) -> Mat2 {
    jacobian_inv_t * tendon.g().transpose()
}

#[inline]
fn sgn(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Eqs. (31a-b) per brake.
///
/// `m` from [`force_per_brake_torque`], `omega_b` the brake-shaft speeds (rad/s), `hand_b` the
/// hand's torques on the brake shafts (N·m), `desired` the desired handle force (N), used only
/// for a stuck brake without a hand-torque sign.
pub fn reference_forces(
    m: Mat2,
    omega_b: Vec2,
    hand_b: Vec2,
    desired: Vec2,
    thresholds: &StickSlip,
) -> ReferenceForces {
    // Written per brake without indexing, so the MCU build keeps no bounds-check panic.
    let one = |col: Vec2, omega: f32, hand: f32| -> (Vec2, f32, Mode) {
        let (sign, mode) = if libm::fabsf(omega) > thresholds.dead_band {
            (-sgn(omega), Mode::Slip)
        } else if libm::fabsf(hand) > thresholds.hand_threshold {
            (-sgn(hand), Mode::Stick)
        } else {
            (sgn(col.dot(desired)), Mode::Stick)
        };
        (col * sign, sign, mode)
    };
    let (f1, s1, m1) = one(m.x_axis, omega_b.x, hand_b.x);
    let (f2, s2, m2) = one(m.y_axis, omega_b.y, hand_b.y);
    ReferenceForces {
        force: [f1, f2],
        sign: [s1, s2],
        mode: [m1, m2],
    }
}

/// Non-negative magnitudes `a = (a_1, a_2)` (N·m) minimising `|a_1 R_1 + a_2 R_2 - F_d|`.
///
/// The exact solution when `F_d` lies in the cone of the two reference forces; otherwise the
/// better of the two single-brake projections (one brake active, the other fully released: the
/// paper's `R_2-`), or zero when no reference force has a component along `F_d`.
pub fn approximate(reference: &[Vec2; 2], desired: Vec2) -> Vec2 {
    let [r1, r2] = *reference;
    const TINY: f32 = 1e-12;
    let det = r1.perp_dot(r2);
    let scale = r1.length_squared() * r2.length_squared();
    if det * det > 1e-8 * scale && scale > TINY {
        // Cramer's rule for [r1 r2] a = F_d.
        let a = Vec2::new(desired.perp_dot(r2) / det, r1.perp_dot(desired) / det);
        if a.x >= 0.0 && a.y >= 0.0 && a.is_finite() {
            return a;
        }
    }
    let single = |r: Vec2| -> (f32, f32) {
        let n = r.length_squared();
        if n <= TINY {
            return (0.0, desired.length_squared());
        }
        let a = positive_part(r.dot(desired) / n);
        (a, (r * a - desired).length_squared())
    };
    let (a1, e1) = single(r1);
    let (a2, e2) = single(r2);
    let a = if e1 <= e2 {
        Vec2::new(a1, 0.0)
    } else {
        Vec2::new(0.0, a2)
    };
    if a.is_finite() {
        a
    } else {
        Vec2::ZERO
    }
}

/// Limits of the brakes and their drivers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrakeDrive {
    /// Largest torque each brake can hold at `max_current` (N·m), in brake coordinates.
    pub max_torque: f32,
    /// Torque per current of each brake (N·m/A); brakes are taken as linear in current.
    pub torque_per_amp: f32,
}

impl BrakeDrive {
    /// Largest current the driver gives (A): `max_torque / torque_per_amp`.
    #[inline]
    pub fn max_current(&self) -> f32 {
        self.max_torque / self.torque_per_amp
    }

    /// Scales both magnitudes by one factor so that neither exceeds `max_torque`: the direction
    /// of the displayed force is kept. Returns the limited magnitudes and whether it scaled.
    #[inline]
    pub fn saturate(&self, magnitude: Vec2) -> (Vec2, bool) {
        let peak = magnitude.max_element();
        if peak > self.max_torque {
            // The cap guards against the scaled peak rounding one ulp above the limit (a
            // comparison: `min` is a libm call on the MCU).
            let scaled = magnitude * (self.max_torque / peak);
            let cap = |x: f32| {
                if x < self.max_torque {
                    x
                } else {
                    self.max_torque
                }
            };
            (Vec2::new(cap(scaled.x), cap(scaled.y)), true)
        } else {
            (magnitude, false)
        }
    }

    /// Currents (A) for the torque magnitudes, clamped to `[0, max_current]`.
    #[inline]
    pub fn currents(&self, magnitude: Vec2) -> [f32; 2] {
        let limit = self.max_current();
        let c = magnitude / self.torque_per_amp;
        let clamp = |x: f32| {
            let x = positive_part(x);
            if x < limit {
                x
            } else {
                limit
            }
        };
        [clamp(c.x), clamp(c.y)]
    }
}

/// `x` if it is > 0, else +0 (also for -0 and NaN). Written as a comparison rather than
/// `x.max(0.0)`: IEEE 754 leaves the sign of `max(-0, +0)` open and the host and the Cortex-M4F
/// answer differently, which would break bit-identical host and firmware outputs; no panic path.
#[inline]
fn positive_part(x: f32) -> f32 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::TwoLink;

    const TH: StickSlip = StickSlip {
        dead_band: 1e-3,
        hand_threshold: 1e-4,
    };

    /// The exact solution is returned when F_d is inside the cone of R_1, R_2: a F_d built
    /// from known non-negative magnitudes gives them back.
    #[test]
    fn approximate_exact_inside_cone() {
        let r = [Vec2::new(3.0, 1.0), Vec2::new(-1.0, 2.0)];
        let f = r[0] * 0.2 + r[1] * 0.5;
        let a = approximate(&r, f);
        assert!((a - Vec2::new(0.2, 0.5)).abs().max_element() < 1e-6);
    }

    /// Outside the cone, the result is the best of all non-negative combinations: checked
    /// against a brute-force grid search of |a1 R1 + a2 R2 - F_d|.
    #[test]
    fn approximate_matches_grid_search() {
        let r = [Vec2::new(3.0, 1.0), Vec2::new(-1.0, 2.0)];
        for f in [
            Vec2::new(0.0, -5.0),
            Vec2::new(4.0, -1.0),
            Vec2::new(-3.0, -0.2),
            Vec2::new(-3.0, 1.0),
        ] {
            let a = approximate(&r, f);
            assert!(a.x >= 0.0 && a.y >= 0.0);
            let err = (r[0] * a.x + r[1] * a.y - f).length();
            let mut best = f32::INFINITY;
            for i in 0..=400 {
                for j in 0..=400 {
                    let (x, y) = (i as f32 * 0.01, j as f32 * 0.01);
                    best = best.min((r[0] * x + r[1] * y - f).length());
                }
            }
            assert!(err <= best + 1e-4, "F_d = {f:?}: {err} vs grid {best}");
        }
    }

    /// No reference force with a component along F_d: both brakes released.
    #[test]
    fn approximate_releases_when_nothing_helps() {
        let r = [Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)];
        assert_eq!(approximate(&r, Vec2::new(-1.0, -1.0)), Vec2::ZERO);
        assert_eq!(
            approximate(&[Vec2::ZERO; 2], Vec2::new(1.0, 0.0)),
            Vec2::ZERO
        );
    }

    /// Eq. (31a): in slip the reference force is -sgn(omega_Bi) times column i of J^-T G^T.
    #[test]
    fn slip_sign_opposes_motion() {
        let t = CoupledTendon::PAPER;
        let m = force_per_brake_torque(
            TwoLink::PAPER
                .jacobian_inv_t(Vec2::new(0.9, 1.6), 1e-3)
                .unwrap(),
            &t,
        );
        let rf = reference_forces(m, Vec2::new(0.5, -0.2), Vec2::new(-3.0, 3.0), Vec2::Y, &TH);
        assert_eq!(rf.mode, [Mode::Slip; 2]);
        assert_eq!(rf.sign, [-1.0, 1.0]);
        assert_eq!(rf.force[0], -m.col(0));
        assert_eq!(rf.force[1], m.col(1));
        // Eq. (31b): stuck brakes oppose the hand torque on their shafts.
        let rs = reference_forces(m, Vec2::new(1e-4, 0.0), Vec2::new(-3.0, 3.0), Vec2::Y, &TH);
        assert_eq!(rs.mode, [Mode::Stick; 2]);
        assert_eq!(rs.sign, [1.0, -1.0]);
    }

    /// Saturation keeps the direction of the brake-torque vector and the bound.
    #[test]
    fn saturation_and_currents() {
        let d = BrakeDrive {
            max_torque: 0.5,
            torque_per_amp: 0.25,
        };
        let (a, sat) = d.saturate(Vec2::new(1.0, 0.25));
        assert!(sat);
        assert!((a - Vec2::new(0.5, 0.125)).abs().max_element() < 1e-7);
        assert_eq!(d.currents(a), [2.0, 0.5]);
        assert_eq!(
            d.saturate(Vec2::new(0.1, 0.2)),
            (Vec2::new(0.1, 0.2), false)
        );
    }

    /// A released brake gets exactly +0 A (sign bit clear) for a zero magnitude of either sign
    /// or a NaN, on every platform (host and firmware outputs are compared bit for bit); a
    /// current above the driver's limit is the limit.
    #[test]
    fn released_brake_current_is_positive_zero() {
        let d = BrakeDrive {
            max_torque: 0.5,
            torque_per_amp: 0.25,
        };
        for m in [-0.0, 0.0, f32::NAN, -1.0] {
            let c = d.currents(Vec2::new(m, 10.0));
            assert_eq!(c[0].to_bits(), 0, "{m}");
            assert_eq!(c[1], 2.0);
        }
    }

    proptest::proptest! {
        /// Passivity of a brake (a brake can only oppose its motion): for any pose away from
        /// the singularity, any shaft speeds, hand torques and desired force, every slipping
        /// brake gets tau_Bi * omega_Bi <= 0, and every magnitude is finite, >= 0 and within
        /// the torque limit after saturation.
        #[test]
        fn slipping_brakes_never_drive(
            q1 in -3.1f32..3.1, q2 in 0.1f32..3.0, w1 in -20f32..20.0, w2 in -20f32..20.0,
            h1 in -2f32..2.0, h2 in -2f32..2.0, fx in -50f32..50.0, fy in -50f32..50.0,
            k1 in 0.2f32..3.0,
        ) {
            let t = CoupledTendon { k1, k2: 0.4 };
            let jit = TwoLink::PAPER.jacobian_inv_t(Vec2::new(q1, q2), 1e-3).unwrap();
            let m = force_per_brake_torque(jit, &t);
            let omega = Vec2::new(w1, w2);
            let rf = reference_forces(m, omega, Vec2::new(h1, h2), Vec2::new(fx, fy), &TH);
            let drive = BrakeDrive { max_torque: 0.8, torque_per_amp: 0.4 };
            let (a, _) = drive.saturate(approximate(&rf.force, Vec2::new(fx, fy)));
            for i in 0..2 {
                proptest::prop_assert!(a[i].is_finite() && a[i] >= 0.0 && a[i] <= 0.8);
                let tau = rf.sign[i] * a[i];
                if rf.mode[i] == Mode::Slip {
                    proptest::prop_assert!(tau * omega[i] <= 0.0, "brake {} tau {} omega {}", i, tau, omega[i]);
                }
            }
            let c = drive.currents(a);
            proptest::prop_assert!(c.iter().all(|c| c.is_finite() && (0.0..=2.0).contains(c)));
        }
    }
}
