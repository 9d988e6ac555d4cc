//! Typed per-sample snapshots of the scenes, with units: what an app reads each frame besides
//! the named columns of the run table. Every field is a value the scene already computes for
//! its row; none is derived here.

use wtdr_core::controller::Status;
use wtdr_core::glam::DVec2;

/// The state a scene's last row described.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Snapshot {
    /// [`crate::wall1d::Wall1d`].
    Wall1d(Wall1dSnapshot),
    /// [`crate::wall_follow::WallFollow`].
    WallFollow(WallFollowSnapshot),
}

impl Snapshot {
    /// Time of the sample, s.
    pub fn t(&self) -> f64 {
        match self {
            Snapshot::Wall1d(s) => s.t,
            Snapshot::WallFollow(s) => s.t,
        }
    }
}

/// One sample of `wall1d` (the values of its row).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Wall1dSnapshot {
    /// Time of the sample, s.
    pub t: f64,
    /// Exact device position, m (penetration where positive, wall at the controller's
    /// `wall_position`).
    pub x: f64,
    /// Environment position `x_e` of the controller, m (the measured position for the
    /// conventional wall).
    pub x_env: f64,
    /// Exact device velocity, m/s.
    pub xdot: f64,
    /// The controller's velocity estimate, m/s.
    pub xdot_est: f64,
    /// Force the controller holds over the next period, N (positive pushes out of the wall).
    pub f: f64,
    /// Force the hand applies, N (positive pushes into the wall).
    pub f_hand: f64,
    /// Forward wave `u_l`, √W (0 for the conventional wall).
    pub u: f64,
    /// Backward wave `v_l`, √W (0 for the conventional wall).
    pub v: f64,
    /// Plant-side stored energy up to the sample, J (DESIGN.md, "Energy, defined once").
    pub energy: f64,
    /// Controller status flags of the sample.
    pub status: Status,
}

/// What a brake does over the last integration step of a period (Karnopp model of the plant).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BrakeState {
    /// No current commanded: only the residual drag acts.
    #[default]
    Released,
    /// The shaft is stuck: the brake holds it (within the Karnopp band).
    Holding,
    /// The shaft turns against the brake's built torque.
    Slipping,
}

/// One sample of `wall_follow` (the values of its row).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct WallFollowSnapshot {
    /// Time of the sample, s.
    pub t: f64,
    /// Exact joint angles `q`, rad.
    pub joint_angles: DVec2,
    /// Exact handle position, m.
    pub handle: DVec2,
    /// Exact handle velocity, m/s.
    pub handle_velocity: DVec2,
    /// Exact elbow position, m.
    pub elbow: DVec2,
    /// Force the controller asks for at the handle, N.
    pub desired_force: DVec2,
    /// Force of the brakes on the handle, mean over the last period, N.
    pub displayed_force: DVec2,
    /// Force of the hand on the handle, N.
    pub hand_force: DVec2,
    /// Brake currents commanded, A.
    pub currents: [f64; 2],
    /// Each brake's state over the last integration step.
    pub brakes: [BrakeState; 2],
    /// Wall surface, y in m.
    pub wall_y: f64,
    /// Handle y minus the wall's, m (positive: inside the wall).
    pub penetration: f64,
    /// Plant-side stored energy up to the sample, J (DESIGN.md, "Energy, defined once").
    pub energy: f64,
    /// Controller status flags of the sample.
    pub status: Status,
}
