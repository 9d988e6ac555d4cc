//! Planar two-link arm with the coupled tendon drive of eq. (30): forward kinematics, Jacobian,
//! J^-T with a singularity guard, and the map between joint and brake coordinates.
//!
//! Conventions (fig. 10): the base is at the origin; `q = (theta_1, theta_2)` with `theta_1`
//! the angle of link 1 from the +x axis and `theta_2` the angle of link 2 relative to link 1
//! (rad, counter-clockwise positive). Both brakes sit at the base; brake-shaft angles are
//! `theta_B = G q` with
//!
//! ```text
//! G = [[1/k1, 0], [1, 1/k2]]      (theta_B1 = theta_1 / k1,  theta_B2 = theta_1 + theta_2 / k2)
//! ```
//!
//! which is eq. (30), `theta_2 = k2 theta_B2 - k2 theta_1`, solved for `theta_B2`, plus the
//! reduction `theta_1 = k1 theta_B1` of the first tendon stage. Power is the same in both
//! coordinates, `tau_B . omega_B = tau . qdot`, so joint torques are `tau = G^T tau_B` and
//! brake torques `tau_B = G^-T tau`.
//!
//! Every item exists in `f32` (the control path: [`TwoLink`], [`CoupledTendon`]) and in `f64`
//! (the plant of the simulator: [`DTwoLink`], [`DCoupledTendon`]); both are generated from the
//! one definition below, so the formulas are written once.

use glam::{DMat2, DVec2, Mat2, Vec2};

macro_rules! two_link_impl {
    (
        $arm:ident, $tendon:ident, $s:ty, $v:ident, $m:ident, $sin:path, $cos:path,
        $abs:path, $sqrt:path, $atan2:path, $doc_ty:literal
    ) => {
        #[doc = concat!("Link lengths of the planar two-link arm (m), ", $doc_ty, ".")]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $arm {
            /// Length of link 1, base to elbow (m).
            pub l1: $s,
            /// Length of link 2, elbow to handle (m).
            pub l2: $s,
        }

        impl $arm {
            /// The device of the paper: `l1 = l2 = 0.15 m`.
            pub const PAPER: Self = Self { l1: 0.15, l2: 0.15 };

            /// Handle position `p(q) = (l1 c1 + l2 c12, l1 s1 + l2 s12)` (m).
            #[inline]
            pub fn forward(&self, q: $v) -> $v {
                let (s1, c1) = ($sin(q.x), $cos(q.x));
                let (s12, c12) = ($sin(q.x + q.y), $cos(q.x + q.y));
                $v::new(self.l1 * c1 + self.l2 * c12, self.l1 * s1 + self.l2 * s12)
            }

            /// Elbow position `(l1 c1, l1 s1)` (m), for drawing the arm.
            #[inline]
            pub fn elbow(&self, q: $v) -> $v {
                $v::new(self.l1 * $cos(q.x), self.l1 * $sin(q.x))
            }

            /// Jacobian `J = dp/dq` (m/rad); `pdot = J qdot`.
            #[inline]
            pub fn jacobian(&self, q: $v) -> $m {
                let (s1, c1) = ($sin(q.x), $cos(q.x));
                let (s12, c12) = ($sin(q.x + q.y), $cos(q.x + q.y));
                $m::from_cols(
                    $v::new(-self.l1 * s1 - self.l2 * s12, self.l1 * c1 + self.l2 * c12),
                    $v::new(-self.l2 * s12, self.l2 * c12),
                )
            }

            /// `J^-T` (1/m), the map from joint torques to the handle force, `F = J^-T tau`.
            ///
            /// `det J = l1 l2 sin(theta_2)`: returns `None` when `|sin(theta_2)| < min_sin`
            /// (the stretched or folded arm, where the force per unit torque grows without
            /// bound) or when the result is not finite.
            #[inline]
            pub fn jacobian_inv_t(&self, q: $v, min_sin: $s) -> Option<$m> {
                let s2 = $sin(q.y);
                // Written so that a NaN angle also fails the test.
                if $abs(s2).is_nan() || $abs(s2) < min_sin {
                    return None;
                }
                let j = self.jacobian(q);
                let det = j.determinant();
                let inv_det = 1.0 / det;
                // J^-1 = adj(J) / det; its transpose is written out directly.
                let m = $m::from_cols(
                    $v::new(j.y_axis.y * inv_det, -j.y_axis.x * inv_det),
                    $v::new(-j.x_axis.y * inv_det, j.x_axis.x * inv_det),
                );
                if m.is_finite() {
                    Some(m)
                } else {
                    None
                }
            }

            /// Joint angles that put the handle at `p`, elbow with `sin(theta_2) > 0`;
            /// `None` outside the reachable annulus.
            pub fn inverse(&self, p: $v) -> Option<$v> {
                let r2 = p.length_squared();
                let c2 = (r2 - self.l1 * self.l1 - self.l2 * self.l2) / (2.0 * self.l1 * self.l2);
                if c2.is_nan() || $abs(c2) > 1.0 {
                    return None;
                }
                let s2 = $sqrt(1.0 - c2 * c2);
                let q2 = $atan2(s2, c2);
                let q1 = $atan2(p.y, p.x) - $atan2(self.l2 * s2, self.l1 + self.l2 * c2);
                Some($v::new(q1, q2))
            }
        }

        #[doc = concat!("Reduction ratios of the coupled tendon drive, eq. (30), ", $doc_ty, ".")]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $tendon {
            /// Ratio of the first stage, `theta_1 = k1 theta_B1` (not given in the paper).
            pub k1: $s,
            /// Ratio of the second stage, `theta_2 = k2 (theta_B2 - theta_1)`; 0.4 in the paper.
            pub k2: $s,
        }

        impl $tendon {
            /// The device of the paper: `k2 = 0.4`, and `k1 = 1` (not stated in the paper).
            pub const PAPER: Self = Self { k1: 1.0, k2: 0.4 };

            /// `G = [[1/k1, 0], [1, 1/k2]]`: `theta_B = G q`, `omega_B = G qdot`.
            #[inline]
            pub fn g(&self) -> $m {
                $m::from_cols($v::new(1.0 / self.k1, 1.0), $v::new(0.0, 1.0 / self.k2))
            }

            /// `G^-1 = [[k1, 0], [-k1 k2, k2]]`: `q = G^-1 theta_B`.
            #[inline]
            pub fn g_inv(&self) -> $m {
                $m::from_cols($v::new(self.k1, -self.k1 * self.k2), $v::new(0.0, self.k2))
            }

            /// Brake-shaft angles (or speeds) from joint angles (or speeds): `G q`.
            #[inline]
            pub fn to_brake(&self, q: $v) -> $v {
                self.g().mul_vec2(q)
            }

            /// Joint angles (or speeds) from brake-shaft angles (or speeds): `G^-1 theta_B`;
            /// for the second joint this is eq. (30).
            #[inline]
            pub fn to_joint(&self, theta_b: $v) -> $v {
                self.g_inv().mul_vec2(theta_b)
            }

            /// Joint torques from brake torques: `tau = G^T tau_B` (N·m).
            #[inline]
            pub fn joint_torque(&self, tau_b: $v) -> $v {
                self.g().transpose().mul_vec2(tau_b)
            }

            /// Brake torques from joint torques: `tau_B = G^-T tau` (N·m).
            #[inline]
            pub fn brake_torque(&self, tau: $v) -> $v {
                self.g_inv().transpose().mul_vec2(tau)
            }
        }
    };
}

two_link_impl!(
    TwoLink,
    CoupledTendon,
    f32,
    Vec2,
    Mat2,
    crate::trig::sinf,
    crate::trig::cosf,
    libm::fabsf,
    crate::num::sqrtf,
    libm::atan2f,
    "f32"
);
two_link_impl!(
    DTwoLink,
    DCoupledTendon,
    f64,
    DVec2,
    DMat2,
    libm::sin,
    libm::cos,
    libm::fabs,
    libm::sqrt,
    libm::atan2,
    "f64"
);

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::{FRAC_PI_2, PI};

    const ARM: DTwoLink = DTwoLink::PAPER;

    fn close(a: DVec2, b: DVec2, tol: f64) -> bool {
        (a - b).abs().max_element() <= tol
    }

    /// Known poses, from the geometry of fig. 10: straight arm along +x reaches l1 + l2;
    /// elbow at 90 degrees puts the handle at (l1, l2); link 1 up and link 2 back along -x.
    #[test]
    fn forward_known_poses() {
        assert!(close(
            ARM.forward(DVec2::new(0.0, 0.0)),
            DVec2::new(0.3, 0.0),
            1e-15
        ));
        assert!(close(
            ARM.forward(DVec2::new(0.0, FRAC_PI_2)),
            DVec2::new(0.15, 0.15),
            1e-15
        ));
        assert!(close(
            ARM.forward(DVec2::new(FRAC_PI_2, FRAC_PI_2)),
            DVec2::new(-0.15, 0.15),
            1e-15
        ));
        // Folded arm: the handle is back at the base.
        assert!(close(ARM.forward(DVec2::new(0.3, PI)), DVec2::ZERO, 1e-15));
    }

    /// The Jacobian equals a central finite difference of the forward kinematics
    /// (truncation error O(h^2 * l) ~ 1e-11 for h = 1e-5).
    #[test]
    fn jacobian_matches_finite_difference() {
        let h = 1e-5;
        for &(a, b) in &[(0.3, 1.2), (-1.0, 2.5), (2.0, -0.7), (0.9, 1.6)] {
            let q = DVec2::new(a, b);
            let j = ARM.jacobian(q);
            for (i, e) in [DVec2::X, DVec2::Y].into_iter().enumerate() {
                let fd = (ARM.forward(q + e * h) - ARM.forward(q - e * h)) / (2.0 * h);
                assert!(
                    close(j.col(i), fd, 1e-9),
                    "column {i} at {q:?}: {:?} vs {fd:?}",
                    j.col(i)
                );
            }
        }
    }

    /// `J^-T J^T = I`, and det J = l1 l2 sin(theta_2) (cross product of the columns).
    #[test]
    fn jacobian_inverse_transpose_and_guard() {
        let q = DVec2::new(0.4, 1.3);
        let j = ARM.jacobian(q);
        assert!((j.determinant() - 0.15 * 0.15 * libm::sin(1.3)).abs() < 1e-15);
        let jit = ARM.jacobian_inv_t(q, 1e-3).unwrap();
        let i = jit * j.transpose();
        assert!(close(i.col(0), DVec2::X, 1e-12) && close(i.col(1), DVec2::Y, 1e-12));
        // Stretched arm: sin(theta_2) = 0 -> guarded.
        assert!(ARM.jacobian_inv_t(DVec2::new(0.4, 0.0), 1e-3).is_none());
        assert!(ARM.jacobian_inv_t(DVec2::new(0.4, 1e-4), 1e-3).is_none());
        assert!(ARM
            .jacobian_inv_t(DVec2::new(0.4, f64::NAN), 1e-3)
            .is_none());
        assert!(TwoLink::PAPER
            .jacobian_inv_t(Vec2::new(0.4, 1.3), 1e-3)
            .is_some());
    }

    /// Inverse kinematics returns a pose whose forward kinematics is the target.
    #[test]
    fn inverse_kinematics_round_trip() {
        for &(x, y) in &[(0.0, 0.2), (0.1, 0.2), (-0.12, 0.15), (0.2, 0.05)] {
            let p = DVec2::new(x, y);
            let q = ARM.inverse(p).unwrap();
            assert!(libm::sin(q.y) > 0.0);
            assert!(close(ARM.forward(q), p, 1e-14));
        }
        assert!(ARM.inverse(DVec2::new(0.31, 0.0)).is_none());
    }

    /// Eq. (30) read directly: theta_2 = k2 theta_B2 - k2 theta_1, theta_1 = k1 theta_B1;
    /// and G G^-1 = I; round trip joint -> brake -> joint.
    #[test]
    fn tendon_eq30_round_trip() {
        let t = DCoupledTendon { k1: 0.8, k2: 0.4 };
        let theta_b = DVec2::new(0.7, -1.9);
        let q = t.to_joint(theta_b);
        assert!((q.x - 0.8 * 0.7).abs() < 1e-15);
        assert!((q.y - (0.4 * -1.9 - 0.4 * q.x)).abs() < 1e-15);
        assert!(close(t.to_brake(q), theta_b, 1e-15));
        let i = t.g() * t.g_inv();
        assert!(close(i.col(0), DVec2::X, 1e-15) && close(i.col(1), DVec2::Y, 1e-15));
        let tf = CoupledTendon::PAPER;
        let qf = Vec2::new(0.3, 1.1);
        assert!((tf.to_joint(tf.to_brake(qf)) - qf).abs().max_element() < 1e-6);
    }

    /// Power balance, independent of the map chosen: tau_B . omega_B = tau . qdot with
    /// tau = G^T tau_B and omega_B = G qdot; and the handle power F . pdot = tau . qdot
    /// with F = J^-T tau, pdot = J qdot.
    #[test]
    fn power_balance() {
        let t = DCoupledTendon { k1: 1.3, k2: 0.4 };
        let q = DVec2::new(0.5, 1.4);
        let qdot = DVec2::new(-0.8, 2.1);
        let tau_b = DVec2::new(0.35, -0.6);
        let tau = t.joint_torque(tau_b);
        let omega_b = t.to_brake(qdot);
        assert!((tau_b.dot(omega_b) - tau.dot(qdot)).abs() < 1e-14);
        assert!(close(t.brake_torque(tau), tau_b, 1e-15));
        let f = ARM.jacobian_inv_t(q, 1e-3).unwrap().mul_vec2(tau);
        let pdot = ARM.jacobian(q).mul_vec2(qdot);
        assert!((f.dot(pdot) - tau.dot(qdot)).abs() < 1e-12);
    }
}
