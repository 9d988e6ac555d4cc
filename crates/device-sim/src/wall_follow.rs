//! Scene `wall_follow` (figs. 11-14): the two-link passive brake device, driven by a hand along
//! +x while pressing toward the wall y = 0.2 m, rendered by the conventional wall (fig. 12) or
//! through WTDR (fig. 14), with the one `wtdr-core` controller at 1 kHz.
//!
//! Model (everything in `f64`, exact for the plant):
//! - arm: planar two-link rigid body, `M(q) qdot' + c(q, qdot) = tau_brakes + J^T F_hand
//!   - b_joint qdot`, with the brake rotors' inertia added in brake coordinates
//!   (`M_B = G^-T M G^-1 + J_rotor I`, eq. 30);
//! - brakes: torque follows the commanded current with a first-order lag; Karnopp stick-slip
//!   in brake coordinates ([`crate::brake_plant`]);
//! - encoders on the brake shafts, quantised by `floor`;
//! - links as uniform rods, the handle (and fingers) as a point mass at the tip;
//! - hand: a spring-damper toward a target that moves along +x and approaches the wall until it
//!   lies `press_force / grip_stiffness` beyond it, so that the hand finally presses with
//!   `press_force`; it may let go at `release_time`; the controller's hand channel reads this
//!   force;
//! - integrator: semi-implicit Euler with `substeps` steps per sample period (the Karnopp
//!   stick phase sets the shaft speed to zero exactly at the end of a step); the controller's
//!   currents are held constant over a period (zero-order hold).
//!
//! Energy: `energy` is the work of the commanded normal force on the exact handle position,
//! `E(k) = sum_j f_d(j) (y((j+1)T) - y(jT))` (DESIGN.md); `brake_dissipated` the work the brakes
//! absorb, `-integral tau_B . omega_B dt`, which a passive device keeps non-negative.

use wtdr_core::analysis;
use wtdr_core::brake::BrakeDrive;
use wtdr_core::controller::{
    Command, Config, Device, Method, OneDofParams, Params, Sample, State, Telemetry,
};
use wtdr_core::glam::{DMat2, DVec2, Vec2};
use wtdr_core::kinematics::{CoupledTendon, DCoupledTendon, DTwoLink, TwoLink};
use wtdr_core::passivity::Band;
use wtdr_core::two_link::{Anchor, TwoLinkParams, TwoLinkTelemetry};
use wtdr_core::velocity::Estimator;
use wtdr_core::{non_negative, positive, Error, Param};

use crate::brake_plant::{karnopp, BrakeHardware, BrakeTorque};
use crate::grid_fixed::{FixedParam, FixedValue};
use crate::scene::{record, Retune, Scene};
use crate::snapshot::{BrakeState, Snapshot, WallFollowSnapshot};
use crate::sweep::{self, CellUpdate, Cells, SweepJob, Swept};
use crate::table::Table;
use std::sync::atomic::AtomicBool;

/// Every parameter of the scene. The paper gives the wall (y = 0.2 m, 10 kN/m, no damping), the
/// wave impedance (35 N·s/m), the rate (1 kHz), the link lengths (0.15 m) and `k2 = 0.4`; the rest
/// are plausible values for a desktop brake device, each with its reason, and the robustness
/// sweep varies them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallFollowParams {
    /// Rendering method.
    pub method: Method,
    /// Wave impedance `b` (N·s/m); paper: 35.
    pub wave_impedance: f64,
    /// Wall stiffness (N/m); paper: 10 kN/m.
    pub stiffness: f64,
    /// Damping of the virtual wall (N·s/m); paper: none. A conventional wall with damping is
    /// the baseline that separates WTDR's contact damping from anything else the waves do.
    pub wall_damping: f64,
    /// Wall surface, y (m); paper: 0.2 m.
    pub wall_y: f64,
    /// Sample period (s); paper: 1 ms.
    pub period: f64,
    /// Length of the run (s).
    pub duration: f64,
    /// Link masses (kg): aluminium links of 0.15 m with the elbow pulley on link 1.
    pub link_mass: [f64; 2],
    /// Mass of the handle and the fingers on it, at the tip of link 2 (kg).
    pub handle_mass: f64,
    /// Inertia of each brake rotor on its shaft (kg·m^2): a small disc-type brake.
    pub rotor_inertia: f64,
    /// Viscous friction in each joint (N·m·s/rad): bearings and tendon.
    pub joint_damping: f64,
    /// First tendon stage ratio `k1` (not given in the paper; 1 = direct).
    pub k1: f64,
    /// Second tendon stage ratio `k2`; paper: 0.4.
    pub k2: f64,
    /// Largest brake torque on its shaft (N·m): enough to stop the hand's push through the links.
    pub brake_max_torque: f64,
    /// Brake torque per current (N·m/A).
    pub torque_per_amp: f64,
    /// Time constant of the brake torque (s). Small electromagnetic and magnetic-particle brakes
    /// build torque over 5-30 ms (coil inductance and eddy currents); 10 ms is the middle of
    /// that range, and the sweep covers 0-30 ms.
    pub brake_lag: f64,
    /// Drag torque of a released brake (N·m).
    pub residual_torque: f64,
    /// Karnopp band of the plant (rad/s).
    pub stick_band: f64,
    /// Encoder counts per brake-shaft revolution (2500 lines, quadrature).
    pub counts_per_rev: f64,
    /// Hand stiffness toward its moving target (N/m): a relaxed grip, 100-500 N/m.
    pub grip_stiffness: f64,
    /// Hand damping (N·s/m).
    pub grip_damping: f64,
    /// Force with which the hand finally presses into the wall (N): 2 N, a light touch while
    /// tracing a surface (fig. 5's 1-DOF scene uses 3 N). The hand's target ends
    /// `press_force / grip_stiffness` beyond the surface.
    pub press_force: f64,
    /// Speed of the hand's target along +x (m/s).
    pub hand_speed: f64,
    /// Speed at which the hand's target approaches the wall and then presses into it (m/s).
    pub approach_speed: f64,
    /// Handle start (m), below the wall; the hand's target starts there.
    pub start: [f64; 2],
    /// Time at which the hand lets go of the wall (s): from then on its target moves back
    /// away from the wall at `approach_speed`. Infinite: never.
    pub release_time: f64,
    /// Whether the controller reads the hand force (eq. 31b needs it in stick).
    pub hand_sensor: bool,
    /// Velocity estimator of the controller along the wall normal: a damped (filtered) one, as
    /// hardware needs (DESIGN.md, free space and the velocity estimate), with a 300 Hz cut-off.
    /// The WTDR environment integrates this velocity, so the estimate's low-frequency delay
    /// `tau_g` lags the environment's spring and takes `k tau_g` from WTDR's contact damping
    /// ([`contact_damping`]): at 100 Hz (`tau_g` = 1.6 ms) that is 16 of its 18.6 N·s/m, at
    /// 300 Hz 6.8.
    pub estimator: Estimator,
    /// Estimator of the brake-shaft speeds for the controller's stick-slip decision.
    pub shaft_estimator: Estimator,
    /// Controller's stick dead band on the brake-shaft speed (rad/s).
    pub dead_band: f64,
    /// Anchoring of the WTDR environment to the measured position.
    pub anchor: Anchor,
    /// Integration steps per sample period.
    pub substeps: usize,
}

impl Default for WallFollowParams {
    fn default() -> Self {
        Self {
            method: Method::Wtdr,
            wave_impedance: 35.0,
            stiffness: 10_000.0,
            wall_damping: 0.0,
            wall_y: 0.2,
            period: 1e-3,
            duration: 3.0,
            link_mass: [0.12, 0.08],
            handle_mass: 0.05,
            rotor_inertia: 2e-5,
            joint_damping: 2e-3,
            k1: 1.0,
            k2: 0.4,
            brake_max_torque: 1.0,
            torque_per_amp: 0.5,
            brake_lag: 10e-3,
            residual_torque: 2e-3,
            stick_band: 1e-3,
            counts_per_rev: 10_000.0,
            grip_stiffness: 200.0,
            grip_damping: 2.0,
            press_force: 2.0,
            hand_speed: 0.04,
            approach_speed: 0.02,
            start: [-0.06, 0.195],
            release_time: f64::INFINITY,
            hand_sensor: true,
            estimator: Estimator::Filtered { cutoff_hz: 300.0 },
            shaft_estimator: Estimator::Filtered { cutoff_hz: 100.0 },
            dead_band: 0.05,
            anchor: Anchor::FreeSpace,
            substeps: 20,
        }
    }
}

/// Column names of the scene's table after `t`, in the order [`WallFollow::step`] writes them.
pub const COLUMNS: &[&str] = &[
    "x",                // handle x (m), exact
    "y",                // handle y (m), exact
    "xdot",             // m/s
    "ydot",             // m/s
    "penetration",      // y - wall_y (m), exact
    "y_measured",       // y from the encoders (m)
    "env_position",     // WTDR environment position along the normal (m)
    "f",                // desired normal force f_d (N), positive pushes out of the wall
    "fx_desired",       // desired handle force (N)
    "fy_desired",       //
    "fx_displayed",     // force of the brakes on the handle, mean over the last period (N)
    "fy_displayed",     //
    "hand_fx",          // hand force on the handle (N)
    "hand_fy",          //
    "current1",         // brake currents commanded (A)
    "current2",         //
    "torque1",          // brake torques acting on the shafts, mean over the last period (N·m)
    "torque2",          //
    "u",                // forward wave u_l (sqrt W)
    "v",                // backward wave v_l (sqrt W)
    "energy",           // J, see the module doc
    "brake_dissipated", // J, >= 0
    "status",           // controller status flags
];

/// The columns of [`COLUMNS`] that hold the controller's `f32` values (its measured position,
/// environment, forces, currents and waves), written at `f32` precision.
pub const F32_COLUMNS: [&str; 9] = [
    "y_measured",
    "env_position",
    "f",
    "fx_desired",
    "fy_desired",
    "current1",
    "current2",
    "u",
    "v",
];

/// Inertia of the arm: link masses as uniform rods, handle as a point at the tip.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Inertia {
    /// Link 1 about the base (kg·m^2).
    i1o: f64,
    /// Link 2 and handle about the elbow (kg·m^2).
    i2o: f64,
    /// First moment of link 2 and handle about the elbow (kg·m).
    a2: f64,
    /// Mass carried at the elbow by link 1 (kg).
    m2t: f64,
    l1: f64,
}

impl Inertia {
    fn new(p: &WallFollowParams, arm: &DTwoLink) -> Self {
        let (m1, m2, mh) = (p.link_mass[0], p.link_mass[1], p.handle_mass);
        let (l1, l2) = (arm.l1, arm.l2);
        Self {
            i1o: m1 * l1 * l1 / 3.0,
            i2o: m2 * l2 * l2 / 3.0 + mh * l2 * l2,
            a2: m2 * l2 / 2.0 + mh * l2,
            m2t: m2 + mh,
            l1,
        }
    }

    /// Joint-space mass matrix `M(q)`.
    fn mass(&self, q: DVec2) -> DMat2 {
        let c2 = q.y.cos();
        let m11 = self.i1o + self.m2t * self.l1 * self.l1 + self.i2o + 2.0 * self.l1 * self.a2 * c2;
        let m12 = self.i2o + self.l1 * self.a2 * c2;
        DMat2::from_cols(DVec2::new(m11, m12), DVec2::new(m12, self.i2o))
    }

    /// Coriolis and centrifugal torques `c(q, qdot)`.
    fn coriolis(&self, q: DVec2, qd: DVec2) -> DVec2 {
        let h = self.l1 * self.a2 * q.y.sin();
        DVec2::new(-h * (2.0 * qd.x * qd.y + qd.y * qd.y), h * qd.x * qd.x)
    }

    /// Kinetic energy `qdot^T M qdot / 2` (J), rotors excluded.
    fn kinetic(&self, q: DVec2, qd: DVec2) -> f64 {
        0.5 * qd.dot(self.mass(q).mul_vec2(qd))
    }
}

/// The plant's side of one sample: what the controller is sent and what the row records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// The controller's input.
    pub sample: Sample,
    t: f64,
    p: DVec2,
    pd: DVec2,
    hand: DVec2,
}

/// The controller's side of one sample: its command and what it saw and computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlStep {
    /// The brake currents and status.
    pub command: Command,
    /// The controller's telemetry after the step.
    pub telemetry: Telemetry,
    /// The two-link detail after the step.
    pub two_link: TwoLinkTelemetry,
}

/// The scene in closed loop, one sample period per [`WallFollow::step`].
pub struct WallFollow {
    p: WallFollowParams,
    cfg: Config,
    st: State,
    arm: DTwoLink,
    tendon: DCoupledTendon,
    inertia: Inertia,
    hw: BrakeHardware,
    home: DVec2,
    counts_per_rad: f64,
    q: DVec2,
    qd: DVec2,
    brake: BrakeTorque,
    /// Samples run so far (the next sample's index).
    sample: usize,
    energy: f64,
    dissipated: f64,
    mean_force: DVec2,
    mean_torque: DVec2,
    /// Which brakes held over the last integration step.
    stuck: [bool; 2],
    /// The hand's set point when driven from outside (a mouse), m.
    hand_target: Option<DVec2>,
    last: Option<WallFollowSnapshot>,
}

impl WallFollow {
    /// Validates `p` and builds the scene at its start.
    pub fn new(p: &WallFollowParams) -> Result<Self, Error> {
        non_negative(p.link_mass[0], Param::LinkMass1)?;
        non_negative(p.link_mass[1], Param::LinkMass2)?;
        non_negative(p.handle_mass, Param::HandleMass)?;
        positive(p.rotor_inertia, Param::RotorInertia)?;
        non_negative(p.joint_damping, Param::JointDamping)?;
        non_negative(p.wall_damping, Param::WallDamping)?;
        non_negative(p.brake_lag, Param::BrakeLag)?;
        non_negative(p.residual_torque, Param::ResidualTorque)?;
        positive(p.stick_band, Param::StickBand)?;
        positive(p.counts_per_rev, Param::CountsPerRevolution)?;
        non_negative(p.grip_stiffness, Param::GripStiffness)?;
        non_negative(p.grip_damping, Param::GripDamping)?;
        non_negative(p.press_force, Param::PressForce)?;
        non_negative(p.hand_speed, Param::HandSpeed)?;
        non_negative(p.approach_speed, Param::ApproachSpeed)?;
        positive(p.duration, Param::Duration)?;
        // Infinite is "never"; a negative time would let go before the run starts.
        if p.release_time.is_nan() {
            return Err(Error::NonFinite(Param::ReleaseTime));
        }
        if p.release_time < 0.0 {
            return Err(Error::Negative(Param::ReleaseTime));
        }
        if p.substeps == 0 {
            return Err(Error::NonPositive(Param::Substeps));
        }
        let arm = DTwoLink::PAPER;
        let tendon = DCoupledTendon { k1: p.k1, k2: p.k2 };
        let start = DVec2::from_array(p.start);
        let home = arm
            .inverse(start)
            .ok_or(Error::OutOfRange(Param::StartPosition))?;
        let counts_per_rad = p.counts_per_rev / core::f64::consts::TAU;
        let drive = BrakeDrive {
            max_torque: p.brake_max_torque as f32,
            torque_per_amp: p.torque_per_amp as f32,
        };
        let two_link = TwoLinkParams {
            arm: TwoLink {
                l1: arm.l1 as f32,
                l2: arm.l2 as f32,
            },
            tendon: CoupledTendon {
                k1: p.k1 as f32,
                k2: p.k2 as f32,
            },
            home: home.as_vec2(),
            wall_normal: Vec2::Y,
            brake: drive,
            stick_slip: wtdr_core::brake::StickSlip {
                dead_band: p.dead_band as f32,
                hand_threshold: 1e-3,
            },
            anchor: p.anchor,
            shaft_estimator: p.shaft_estimator,
            counts_per_radian: counts_per_rad as f32,
            shaft_angle_limit: 2.0 * core::f32::consts::TAU,
            ..TwoLinkParams::default()
        };
        let params = Params {
            wave_impedance: p.wave_impedance as f32,
            stiffness: p.stiffness as f32,
            wall_damping: p.wall_damping as f32,
            wall_position: p.wall_y as f32,
            period: p.period as f32,
            estimator: p.estimator,
            force_limit: 100.0,
            device: Device::TwoLink(two_link),
            ..Params::default()
        };
        let cfg = Config::new(p.method, &params)?;
        let st = cfg.new_state();
        Ok(Self {
            p: *p,
            cfg,
            st,
            arm,
            tendon,
            inertia: Inertia::new(p, &arm),
            hw: BrakeHardware {
                torque_per_amp: p.torque_per_amp,
                max_torque: p.brake_max_torque,
                lag: p.brake_lag,
                residual_torque: p.residual_torque,
                stick_band: p.stick_band,
            },
            home,
            counts_per_rad,
            q: home,
            qd: DVec2::ZERO,
            brake: BrakeTorque::default(),
            sample: 0,
            energy: 0.0,
            dissipated: 0.0,
            mean_force: DVec2::ZERO,
            mean_torque: DVec2::ZERO,
            stuck: [false; 2],
            hand_target: None,
            last: None,
        })
    }

    /// Retunes the running scene to `p`. Where the state survives (the same method, period,
    /// estimators, encoder, anchoring, tendon, start and sub-steps: e.g. a new `b`, `k`, wall
    /// damping, wall position, masses, brake hardware or hand) the run goes on from its current
    /// state ([`Retune::Live`]; the core zeroes the waves on a change of `b`); otherwise the
    /// scene restarts from its start under `p` ([`Retune::Reset`]). Refused parameters leave the
    /// scene as it was.
    pub fn set_params(&mut self, p: &WallFollowParams) -> Result<Retune, Error> {
        let fresh = WallFollow::new(p)?;
        let a = &self.p;
        let live = a.method == p.method
            && a.period == p.period
            && a.estimator == p.estimator
            && a.shaft_estimator == p.shaft_estimator
            && a.counts_per_rev == p.counts_per_rev
            && a.anchor == p.anchor
            && a.k1 == p.k1
            && a.k2 == p.k2
            && a.start == p.start
            && a.substeps == p.substeps;
        let target = self.hand_target;
        if live {
            self.p = fresh.p;
            self.cfg = fresh.cfg;
            self.inertia = fresh.inertia;
            self.hw = fresh.hw;
        } else {
            *self = fresh;
            self.hand_target = target;
        }
        Ok(if live { Retune::Live } else { Retune::Reset })
    }

    /// Drives the hand from outside: its spring-damper (the scene's `grip_stiffness` and
    /// `grip_damping`) pulls the handle toward `target` (m), at rest; `None` returns to the
    /// scene's scripted hand. A non-finite target is refused.
    pub fn set_hand_target(&mut self, target: Option<DVec2>) -> Result<(), Error> {
        if let Some(t) = target {
            wtdr_core::finite(t.x, Param::HandTarget)?;
            wtdr_core::finite(t.y, Param::HandTarget)?;
        }
        self.hand_target = target;
        Ok(())
    }

    /// The parameters the scene runs.
    pub fn params(&self) -> &WallFollowParams {
        &self.p
    }

    /// The controller configuration the scene runs.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Sample period (s).
    pub fn period(&self) -> f64 {
        self.p.period
    }

    /// Time (s) of the state the next row describes.
    pub fn time(&self) -> f64 {
        self.sample as f64 * self.p.period
    }

    /// One paragraph on the model and integrator.
    pub fn model(&self) -> String {
        format!(
            "Two-link passive brake device (l1 = l2 = 0.15 m, k1 = {}, k2 = {}), rigid links \
             ({} kg, {} kg, handle {} kg), brakes up to {} N·m with torque lag {} ms and Karnopp \
             stick-slip, {}-count encoders; hand: {} N/m, {} N·s/m toward a target moving at {} m/s \
             along the wall, pressing with {} N; wall y = {} m, k = {} N/m; {} at {} Hz; semi-implicit \
             Euler, {} steps per sample.",
            self.p.k1,
            self.p.k2,
            self.p.link_mass[0],
            self.p.link_mass[1],
            self.p.handle_mass,
            self.p.brake_max_torque,
            self.p.brake_lag * 1e3,
            self.p.counts_per_rev,
            self.p.grip_stiffness,
            self.p.grip_damping,
            self.p.hand_speed,
            self.p.press_force,
            self.p.wall_y,
            self.p.stiffness,
            self.p.method.name(),
            1.0 / self.p.period,
            self.p.substeps
        )
    }

    /// The hand's force on the handle at time `t`: a spring-damper toward a target that moves
    /// along +x at `hand_speed` and toward the wall at `approach_speed` until it is
    /// `press_force / grip_stiffness` beyond the surface.
    fn hand_force(&self, t: f64, p: DVec2, pd: DVec2) -> DVec2 {
        let hp = &self.p;
        if let Some(target) = self.hand_target {
            return hp.grip_stiffness * (target - p) - hp.grip_damping * pd;
        }
        let y_end = hp.wall_y
            + if hp.grip_stiffness > 0.0 {
                hp.press_force / hp.grip_stiffness
            } else {
                0.0
            };
        let y_free = hp.start[1] + hp.approach_speed * t;
        let (mut y, mut vy) = if y_free < y_end {
            (y_free, hp.approach_speed)
        } else {
            (y_end, 0.0)
        };
        if t > hp.release_time {
            let y_rel = (hp.start[1] + hp.approach_speed * hp.release_time).min(y_end);
            y = y_rel - hp.approach_speed * (t - hp.release_time);
            vy = -hp.approach_speed;
        }
        let target = DVec2::new(hp.start[0] + hp.hand_speed * t, y);
        let target_v = DVec2::new(hp.hand_speed, vy);
        hp.grip_stiffness * (target - p) + hp.grip_damping * (target_v - pd)
    }

    fn counts(&self) -> [i32; 2] {
        let tb = self.tendon.to_brake(self.q - self.home) * self.counts_per_rad;
        let c = |x: f64| x.floor().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
        [c(tb.x), c(tb.y)]
    }

    /// Writes the current row (one value per entry of [`COLUMNS`]) and advances one period.
    pub fn step(&mut self, row: &mut [f64]) {
        let reading = self.read();
        let command = self.cfg.step(&mut self.st, &reading.sample);
        let control = ControlStep {
            command,
            telemetry: self.st.telemetry(),
            two_link: *self.st.two_link(),
        };
        self.apply(&reading, &control, row);
    }

    /// What the plant shows the controller now: the encoder counts and the hand channel.
    pub fn read(&self) -> Reading {
        let t = self.time();
        let p = self.arm.forward(self.q);
        let pd = self.arm.jacobian(self.q).mul_vec2(self.qd);
        let hand = self.hand_force(t, p, pd);
        let sensed = if self.p.hand_sensor {
            hand.as_vec2().to_array()
        } else {
            [0.0; 2]
        };
        Reading {
            sample: Sample {
                counts: self.counts(),
                hand: sensed,
            },
            t,
            p,
            pd,
            hand,
        }
    }

    /// Writes the row of `reading` with the controller's reply to it, then advances one period
    /// under the commanded currents. [`WallFollow::step`] is `read`, the scene's own
    /// controller, `apply`; a processor-in-the-loop run puts another controller in between.
    pub fn apply(&mut self, reading: &Reading, control: &ControlStep, row: &mut [f64]) {
        let &Reading { t, p, pd, hand, .. } = reading;
        let (cmd, tel, detail) = (control.command, control.telemetry, control.two_link);
        let values = [
            p.x,
            p.y,
            pd.x,
            pd.y,
            p.y - self.p.wall_y,
            tel.position as f64,
            tel.env_position as f64,
            tel.force as f64,
            detail.desired.x as f64,
            detail.desired.y as f64,
            self.mean_force.x,
            self.mean_force.y,
            hand.x,
            hand.y,
            cmd.output[0] as f64,
            cmd.output[1] as f64,
            self.mean_torque.x,
            self.mean_torque.y,
            tel.forward_wave as f64,
            tel.backward_wave as f64,
            self.energy,
            self.dissipated,
            cmd.status.0 as f64,
        ];
        for (r, v) in row.iter_mut().zip(values) {
            *r = v;
        }
        let currents = [cmd.output[0] as f64, cmd.output[1] as f64];
        let brake = |i: usize| {
            if currents[i] == 0.0 {
                BrakeState::Released
            } else if self.stuck[i] {
                BrakeState::Holding
            } else {
                BrakeState::Slipping
            }
        };
        self.last = Some(WallFollowSnapshot {
            t,
            joint_angles: self.q,
            handle: p,
            handle_velocity: pd,
            elbow: self.arm.elbow(self.q),
            desired_force: DVec2::new(detail.desired.x as f64, detail.desired.y as f64),
            displayed_force: self.mean_force,
            hand_force: hand,
            currents,
            brakes: [brake(0), brake(1)],
            wall_y: self.p.wall_y,
            penetration: p.y - self.p.wall_y,
            energy: self.energy,
            status: cmd.status,
        });
        let y0 = p.y;
        self.advance(t, [cmd.output[0] as f64, cmd.output[1] as f64]);
        self.energy += tel.force as f64 * (self.arm.forward(self.q).y - y0);
        self.sample += 1;
    }

    /// Integrates the plant over one period under constant currents.
    fn advance(&mut self, t0: f64, currents: [f64; 2]) {
        let n = self.p.substeps;
        let h = self.p.period / n as f64;
        let g = self.tendon.g();
        let g_inv = self.tendon.g_inv();
        let g_inv_t = g_inv.transpose();
        let rotor = DMat2::from_diagonal(DVec2::splat(self.p.rotor_inertia));
        let mut force_sum = DVec2::ZERO;
        let mut torque_sum = DVec2::ZERO;
        for i in 0..n {
            let t = t0 + i as f64 * h;
            self.hw.build_torque(&mut self.brake, currents, h);
            let q = self.q;
            let j = self.arm.jacobian(q);
            let p = self.arm.forward(q);
            let pd = j.mul_vec2(self.qd);
            let hand = self.hand_force(t, p, pd);
            let tau = j.transpose().mul_vec2(hand)
                - self.inertia.coriolis(q, self.qd)
                - self.qd * self.p.joint_damping;
            let mass_b = g_inv_t * self.inertia.mass(q) * g_inv + rotor;
            let omega = g.mul_vec2(self.qd);
            let fr = karnopp(
                mass_b,
                g_inv_t.mul_vec2(tau),
                omega,
                self.hw.available(&self.brake),
                self.p.stick_band,
                h,
            );
            let omega_new = omega + fr.acceleration * h;
            self.dissipated -= fr.torque.dot(omega_new) * h;
            self.stuck = fr.stuck;
            torque_sum += fr.torque;
            if let Some(jit) = self.arm.jacobian_inv_t(q, 1e-9) {
                force_sum += jit.mul_vec2(self.tendon.joint_torque(fr.torque));
            }
            self.qd = g_inv.mul_vec2(omega_new);
            self.q += self.qd * h;
        }
        self.mean_force = force_sum / n as f64;
        self.mean_torque = torque_sum / n as f64;
    }

    /// Exact handle position (m).
    pub fn handle(&self) -> DVec2 {
        self.arm.forward(self.q)
    }

    /// Exact elbow and handle positions (m), for a top view of the arm.
    pub fn pose(&self) -> (DVec2, DVec2) {
        (self.arm.elbow(self.q), self.arm.forward(self.q))
    }

    /// Kinetic energy of the links and rotors (J).
    pub fn kinetic_energy(&self) -> f64 {
        let omega = self.tendon.to_brake(self.qd);
        self.inertia.kinetic(self.q, self.qd) + 0.5 * self.p.rotor_inertia * omega.length_squared()
    }
}

impl Scene for WallFollow {
    fn name(&self) -> &'static str {
        "wall_follow"
    }

    fn model(&self) -> String {
        WallFollow::model(self)
    }

    fn period(&self) -> f64 {
        WallFollow::period(self)
    }

    fn columns(&self) -> Vec<&'static str> {
        COLUMNS.to_vec()
    }

    fn f32_columns(&self) -> &'static [&'static str] {
        &F32_COLUMNS
    }

    fn time(&self) -> f64 {
        WallFollow::time(self)
    }

    fn step(&mut self, row: &mut [f64]) {
        WallFollow::step(self, row)
    }

    fn reset(&mut self) {
        self.st = self.cfg.new_state();
        self.q = self.home;
        self.qd = DVec2::ZERO;
        self.brake = BrakeTorque::default();
        self.sample = 0;
        self.energy = 0.0;
        self.dissipated = 0.0;
        self.mean_force = DVec2::ZERO;
        self.mean_torque = DVec2::ZERO;
        self.stuck = [false; 2];
        self.last = None;
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot::WallFollow(self.last.unwrap_or_else(|| {
            let p = self.arm.forward(self.q);
            WallFollowSnapshot {
                joint_angles: self.q,
                handle: p,
                elbow: self.arm.elbow(self.q),
                hand_force: self.hand_force(0.0, p, DVec2::ZERO),
                wall_y: self.p.wall_y,
                penetration: p.y - self.p.wall_y,
                ..WallFollowSnapshot::default()
            }
        }))
    }
}

/// Runs the scene for `p.duration` seconds, every sample kept.
pub fn run(p: &WallFollowParams) -> Result<Table, Error> {
    let mut scene = WallFollow::new(p)?;
    Ok(record(&mut scene, p.duration, 1))
}

/// Hysteresis of the contact count (m): the true penetration must pass +this to count as
/// contact and -this to count as leaving; about a third of an encoder count at the handle.
pub const CONTACT_HYSTERESIS: f64 = 5e-5;

/// Time after the first contact that the steady-state metrics skip (s).
pub const SETTLE: f64 = 0.25;

/// The scene's figures of merit, computed on the exact handle motion.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactMetrics {
    /// Time of the first contact (s); NaN if the handle never reached the wall.
    pub first_contact: f64,
    /// Contact/non-contact switches after the first contact, with [`CONTACT_HYSTERESIS`].
    pub contact_transitions: usize,
    /// Mean penetration from first contact + [`SETTLE`] to the end (m).
    pub penetration_mean: f64,
    /// Standard deviation of the penetration over the same window (m).
    pub penetration_std: f64,
    /// RMS of the y velocity over the same window (m/s).
    pub y_velocity_rms: f64,
    /// Largest penetration (m).
    pub penetration_max: f64,
    /// Distance travelled along x over the same window (m).
    pub x_travel: f64,
    /// Smallest `brake_dissipated` seen (J); a passive device never goes below zero.
    pub dissipated_min: f64,
}

/// Metrics of a finished run.
pub fn metrics(c: &Table) -> ContactMetrics {
    let t = c.t();
    let (Some(pen), Some(yd), Some(x), Some(dis)) = (
        c.column("penetration"),
        c.column("ydot"),
        c.column("x"),
        c.column("brake_dissipated"),
    ) else {
        return ContactMetrics::default();
    };
    let mut m = ContactMetrics {
        first_contact: f64::NAN,
        penetration_max: pen.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        dissipated_min: dis.iter().copied().fold(f64::INFINITY, f64::min),
        ..ContactMetrics::default()
    };
    let mut contact = false;
    let mut first = None;
    for (i, &d) in pen.iter().enumerate() {
        let next = if contact {
            d > -CONTACT_HYSTERESIS
        } else {
            d > CONTACT_HYSTERESIS
        };
        if next != contact {
            if first.is_some() {
                m.contact_transitions += 1;
            } else {
                first = Some(i);
            }
            contact = next;
        }
    }
    let Some(i0) = first else {
        return m;
    };
    m.first_contact = t[i0];
    let w: Vec<usize> = (i0..t.len()).filter(|&i| t[i] >= t[i0] + SETTLE).collect();
    if w.len() < 2 {
        return m;
    }
    let n = w.len() as f64;
    m.penetration_mean = w.iter().map(|&i| pen[i]).sum::<f64>() / n;
    m.penetration_std = (w
        .iter()
        .map(|&i| (pen[i] - m.penetration_mean).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    m.y_velocity_rms = (w.iter().map(|&i| yd[i] * yd[i]).sum::<f64>() / n).sqrt();
    m.x_travel = x[w[w.len() - 1]] - x[w[0]];
    m
}

/// The damping (N·s/m) that the controller's normal direction shows in steady contact: the
/// least-squares fit of `f_d = f_0 + k_e (x - x_0) + b_e xdot` over 10 s of a 5 Hz, 0.1 mm
/// sinusoid about 0.5 mm of penetration, rendered by the very renderer of the scene (its
/// method, estimator, `b`, `k`, `T`; a 1 nm encoder so that quantisation does not enter).
/// Returns `b_e`, positive when the wall dissipates. The conventional wall shows none; WTDR
/// shows the damping of its delayed reflection minus `k` times the estimator's delay.
pub fn contact_damping(p: &WallFollowParams) -> Result<f64, Error> {
    let params = Params {
        wave_impedance: p.wave_impedance as f32,
        stiffness: p.stiffness as f32,
        wall_damping: p.wall_damping as f32,
        wall_position: 0.0,
        period: p.period as f32,
        estimator: p.estimator,
        force_limit: 100.0,
        device: Device::OneDof(OneDofParams {
            counts_per_metre: 1e9,
            position_limit: 1e-2,
        }),
        ..Params::default()
    };
    let cfg = Config::new(p.method, &params)?;
    let mut st = cfg.new_state();
    let w = core::f64::consts::TAU * 5.0;
    let (amp, x0) = (1e-4, 5e-4);
    let n = (10.0 / p.period) as usize;
    let (mut sxx, mut sxv, mut svv, mut sfx, mut sfv, mut sf) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut rows = Vec::with_capacity(n / 2);
    for sample in 0..n {
        let t = sample as f64 * p.period;
        let x = x0 + amp * (w * t).sin();
        cfg.step(
            &mut st,
            &Sample {
                counts: [(x * 1e9).round() as i32, 0],
                hand: [0.0; 2],
            },
        );
        if sample >= n / 2 {
            let f = st.telemetry().force as f64;
            rows.push((amp * (w * t).sin(), amp * w * (w * t).cos(), f));
            sf += f;
        }
    }
    // Over whole periods the sinusoid and its derivative have zero mean: remove f_0 first.
    let f0 = sf / rows.len() as f64;
    for (dx, v, f) in rows {
        let df = f - f0;
        sxx += dx * dx;
        sxv += dx * v;
        svv += v * v;
        sfx += df * dx;
        sfv += df * v;
    }
    Ok((sxx * sfv - sxv * sfx) / (sxx * svv - sxv * sxv))
}

/// Eq. (13) for what the controller renders along the wall normal with `p`'s estimator and
/// integrator (bilateral wall, as the paper's analysis): the device damping it needs (N·s/m,
/// negative: passive without any), and the band of `b` that is passive with no device damping
/// (`None`: no `b` is). The damped estimators give no band (docs/passivity-findings.md).
pub fn normal_passivity(p: &WallFollowParams) -> Result<(f64, Option<Band>), Error> {
    let scene = WallFollow::new(p)?;
    let params = scene.config().params().renderer_params();
    let need = analysis::required_damping(scene.config().method(), &params)?;
    let band = analysis::implemented_band(&params)?;
    Ok((need, band))
}

/// Whether a run shows the paper's claim for fig. 12 (the conventional interface chatters): at
/// least [`CHATTER_TRANSITIONS`] contact/non-contact switches after the first contact.
pub const CHATTER_TRANSITIONS: usize = 4;

/// WTDR is "clearly smoother" when its penetration spread and y-velocity RMS are at most this
/// fraction of the conventional interface's: a quarter less, well outside the step-halving
/// tolerance of the spread.
pub const CLEARLY_SMOOTHER: f64 = 0.75;

/// One point of the robustness sweep: one unstated parameter changed from the base scene, both
/// methods run with it.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// Which parameter was changed.
    pub parameter: &'static str,
    /// Its value (in the unit of [`WallFollowParams`]; `mass scale` is a factor on every mass).
    pub value: f64,
    /// Metrics of the conventional interface (fig. 12).
    pub conventional: ContactMetrics,
    /// ContactMetrics through WTDR (fig. 14).
    pub wtdr: ContactMetrics,
}

impl SweepPoint {
    /// The conventional interface chatters (fig. 12's claim).
    pub fn conventional_chatters(&self) -> bool {
        self.conventional.contact_transitions >= CHATTER_TRANSITIONS
    }

    /// WTDR stays on the wall (fig. 14's claim): fewer than [`CHATTER_TRANSITIONS`] switches.
    pub fn wtdr_follows(&self) -> bool {
        self.wtdr.first_contact.is_finite() && self.wtdr.contact_transitions < CHATTER_TRANSITIONS
    }

    /// WTDR is smoother than the conventional interface on all three measures: no more
    /// switches, smaller penetration spread, smaller y-velocity RMS.
    pub fn wtdr_smoother(&self) -> bool {
        self.wtdr.first_contact.is_finite()
            && self.wtdr.contact_transitions <= self.conventional.contact_transitions
            && self.wtdr.penetration_std < self.conventional.penetration_std
            && self.wtdr.y_velocity_rms < self.conventional.y_velocity_rms
    }

    /// WTDR is clearly smoother: no more switches, and penetration spread and y-velocity RMS
    /// both at most [`CLEARLY_SMOOTHER`] times the conventional interface's.
    pub fn wtdr_clearly_smoother(&self) -> bool {
        self.wtdr_smoother()
            && self.wtdr.penetration_std <= CLEARLY_SMOOTHER * self.conventional.penetration_std
            && self.wtdr.y_velocity_rms <= CLEARLY_SMOOTHER * self.conventional.y_velocity_rms
    }

    /// The paper's conclusion at this point: the conventional interface chatters and WTDR does not.
    pub fn paper_holds(&self) -> bool {
        self.conventional_chatters() && self.wtdr_follows()
    }
}

/// The unstated parameters the sweep varies, one at a time around `base`, with their values.
pub fn sweep_grid(base: &WallFollowParams) -> Vec<(&'static str, f64, WallFollowParams)> {
    let mut out = Vec::new();
    for s in [0.5, 1.0, 1.5] {
        let p = WallFollowParams {
            link_mass: [base.link_mass[0] * s, base.link_mass[1] * s],
            handle_mass: base.handle_mass * s,
            rotor_inertia: base.rotor_inertia * s,
            ..*base
        };
        out.push(("mass scale", s, p));
    }
    for v in [100.0, 200.0, 500.0, 1000.0] {
        out.push((
            "hand stiffness",
            v,
            WallFollowParams {
                grip_stiffness: v,
                ..*base
            },
        ));
    }
    for v in [1.0, 3.0, 6.0] {
        out.push((
            "press force",
            v,
            WallFollowParams {
                press_force: v,
                ..*base
            },
        ));
    }
    for v in [0.5, 1.0, 2.0] {
        out.push((
            "brake torque limit",
            v,
            WallFollowParams {
                brake_max_torque: v,
                ..*base
            },
        ));
    }
    for v in [0.0, 0.002, 0.005, 0.01, 0.02, 0.03] {
        out.push((
            "brake lag",
            v,
            WallFollowParams {
                brake_lag: v,
                ..*base
            },
        ));
    }
    for v in [2_000.0, 10_000.0, 40_000.0, 1e6] {
        out.push((
            "counts per rev",
            v,
            WallFollowParams {
                counts_per_rev: v,
                ..*base
            },
        ));
    }
    for v in [0.02, 0.04, 0.1] {
        out.push((
            "hand speed",
            v,
            WallFollowParams {
                hand_speed: v,
                ..*base
            },
        ));
    }
    for v in [0.5, 1.0, 2.0] {
        out.push(("k1", v, WallFollowParams { k1: v, ..*base }));
    }
    for v in [0.0, 1.0] {
        let hand_sensor = v > 0.5;
        out.push((
            "hand sensor (1 = read)",
            v,
            WallFollowParams {
                hand_sensor,
                ..*base
            },
        ));
    }
    // The paper's b = 35; WTDR's contact damping grows with b only toward 2kT.
    for v in [10.0, 35.0, 100.0] {
        out.push((
            "wave impedance",
            v,
            WallFollowParams {
                wave_impedance: v,
                ..*base
            },
        ));
    }
    for v in [20.0, 50.0, 100.0, 200.0, 400.0] {
        let estimator = Estimator::Filtered {
            cutoff_hz: v as f32,
        };
        out.push(("filter cut-off", v, WallFollowParams { estimator, ..*base }));
    }
    // The estimator decides whether WTDR is passive in contact (docs/passivity-findings.md):
    // Tustin is, the damped ones are not; Tustin rings at fs/2 on every encoder count.
    for (name, est) in [
        ("tustin: counts per rev", Estimator::Tustin),
        ("backward: counts per rev", Estimator::Backward),
    ] {
        for v in [10_000.0, 1e6] {
            out.push((
                name,
                v,
                WallFollowParams {
                    estimator: est,
                    counts_per_rev: v,
                    ..*base
                },
            ));
        }
    }
    out
}

/// Brake lags (s) of the chatter map: from an instantaneous brake to a slow one.
pub const MAP_LAGS: [f64; 7] = [0.0, 0.002, 0.005, 0.01, 0.015, 0.02, 0.03];

/// Press forces (N) of the chatter map.
pub const MAP_PRESS: [f64; 5] = [0.5, 1.0, 2.0, 3.0, 6.0];

/// The two parameters that most decide whether the brake device chatters, brake lag and press
/// force, on a grid around `base`: `(lag index, press index, params)`.
pub fn chatter_grid(base: &WallFollowParams) -> Vec<(usize, usize, WallFollowParams)> {
    let mut out = Vec::new();
    for (i, &brake_lag) in MAP_LAGS.iter().enumerate() {
        for (j, &press_force) in MAP_PRESS.iter().enumerate() {
            out.push((
                i,
                j,
                WallFollowParams {
                    brake_lag,
                    press_force,
                    ..*base
                },
            ));
        }
    }
    out
}

impl WallFollowParams {
    /// The parameters every cell of the chatter map ([`chatter_grid`]) shares: all but its two
    /// axes, brake lag and press force, in the order a title lists them, so that the map's JSON
    /// and title record how it was made. Both methods run at every cell.
    pub fn chatter_map_fixed(&self) -> Vec<FixedParam> {
        let num = |key, symbol, value: f64, unit, in_title| FixedParam {
            key,
            symbol,
            value: FixedValue::Number(value),
            unit,
            in_title,
        };
        let text = |key, symbol, value: &'static str, in_title| FixedParam {
            key,
            symbol,
            value: FixedValue::Text(value),
            unit: "",
            in_title,
        };
        let mut out = vec![
            text("method", "method", "conventional and wtdr", false),
            num("stiffness", "k", self.stiffness, "N/m", true),
            num("period", "T", self.period, "s", false),
            num("wave_impedance", "b", self.wave_impedance, "N·s/m", true),
            num(
                "wall_damping",
                "B",
                self.wall_damping,
                "N·s/m",
                self.wall_damping != 0.0,
            ),
            text("estimator", "velocity", self.estimator.name(), true),
        ];
        if let Estimator::Filtered { cutoff_hz } = self.estimator {
            out.push(num(
                "cutoff",
                "f_c",
                crate::table::f32_decimal(cutoff_hz),
                "Hz",
                true,
            ));
        }
        out.extend([
            num("hand_speed", "v_x", self.hand_speed, "m/s", false),
            num("grip_stiffness", "k_h", self.grip_stiffness, "N/m", false),
            num("grip_damping", "b_h", self.grip_damping, "N·s/m", false),
            num("approach_speed", "v_a", self.approach_speed, "m/s", false),
            num("wall_y", "y_w", self.wall_y, "m", false),
            num("start_x", "x_0", self.start[0], "m", false),
            num("start_y", "y_0", self.start[1], "m", false),
            num("release_time", "t_r", self.release_time, "s", false),
            num("link_mass_1", "m_1", self.link_mass[0], "kg", false),
            num("link_mass_2", "m_2", self.link_mass[1], "kg", false),
            num("handle_mass", "m_h", self.handle_mass, "kg", false),
            num("rotor_inertia", "J_r", self.rotor_inertia, "kg·m^2", false),
            num(
                "joint_damping",
                "b_j",
                self.joint_damping,
                "N·m·s/rad",
                false,
            ),
            num("k1", "k1", self.k1, "", false),
            num("k2", "k2", self.k2, "", false),
            num(
                "brake_max_torque",
                "τ_max",
                self.brake_max_torque,
                "N·m",
                false,
            ),
            num("torque_per_amp", "k_τ", self.torque_per_amp, "N·m/A", false),
            num("residual_torque", "τ_r", self.residual_torque, "N·m", false),
            num("stick_band", "ω_s", self.stick_band, "rad/s", false),
            num(
                "counts_per_rev",
                "counts/rev",
                self.counts_per_rev,
                "",
                false,
            ),
            text(
                "hand_sensor",
                "hand sensor",
                if self.hand_sensor { "yes" } else { "no" },
                false,
            ),
            text(
                "shaft_estimator",
                "shaft velocity",
                self.shaft_estimator.name(),
                false,
            ),
            num("dead_band", "ω_d", self.dead_band, "rad/s", false),
            text(
                "anchor",
                "anchor",
                match self.anchor {
                    Anchor::None => "none",
                    Anchor::FreeSpace => "free-space",
                    Anchor::Released => "released",
                },
                false,
            ),
            num("substeps", "substeps", self.substeps as f64, "", false),
            num("duration", "run", self.duration, "s", true),
        ]);
        out
    }
}

/// The wall-following sweeps: points of the scene, each run with both methods into a
/// [`SweepPoint`]. The robustness sweep ([`sweep_grid`]) and the chatter map ([`chatter_grid`])
/// are two sets of points of this one loop.
#[derive(Clone, Debug, PartialEq)]
pub struct WallFollowSweep {
    /// Label, value and parameters of each point.
    pub points: Vec<(&'static str, f64, WallFollowParams)>,
}

impl WallFollowSweep {
    /// The robustness sweep around `base` ([`sweep_grid`]).
    pub fn robustness(base: &WallFollowParams) -> Self {
        Self {
            points: sweep_grid(base),
        }
    }

    /// The chatter map around `base` ([`chatter_grid`]); point `index` lies at
    /// [`chatter_coordinates`]`(index)`, its label is `map` and its value 0.
    pub fn chatter_map(base: &WallFollowParams) -> Self {
        Self {
            points: chatter_grid(base)
                .into_iter()
                .map(|(_, _, p)| ("map", 0.0, p))
                .collect(),
        }
    }

    /// Runs every point (see [`crate::sweep::run`]): `on_cell` gets each finished point with its
    /// index and the progress; once `cancel` is set no new point starts and the points done are
    /// returned with `complete: false`.
    pub fn run_with(
        &self,
        on_cell: &(dyn Fn(CellUpdate<'_, SweepPoint>) + Sync),
        cancel: &AtomicBool,
    ) -> Result<Swept<SweepPoint>, Error> {
        sweep::run(self, on_cell, cancel)
    }

    /// Every point, in order.
    pub fn run(&self) -> Result<Vec<SweepPoint>, Error> {
        self.run_with(&|_| (), &AtomicBool::new(false))?
            .into_complete()
            .ok_or(Error::OutOfRange(Param::Sweep))
    }

    /// The sweep as a job that runs a bounded number of points per [`SweepJob::step`].
    pub fn job(self) -> SweepJob<Self> {
        SweepJob::new(self)
    }
}

impl Cells for WallFollowSweep {
    type Cell = SweepPoint;

    fn cell_count(&self) -> usize {
        self.points.len()
    }

    fn run_cell(&self, index: usize) -> Result<SweepPoint, Error> {
        let Some(&(parameter, value, p)) = self.points.get(index) else {
            return Err(Error::OutOfRange(Param::SweepPoint));
        };
        let conventional = metrics(&run(&WallFollowParams {
            method: Method::Conventional,
            ..p
        })?);
        let wtdr = metrics(&run(&WallFollowParams {
            method: Method::Wtdr,
            ..p
        })?);
        Ok(SweepPoint {
            parameter,
            value,
            conventional,
            wtdr,
        })
    }
}

/// `(lag index, press index)` of point `index` of the chatter map.
pub fn chatter_coordinates(index: usize) -> (usize, usize) {
    (index / MAP_PRESS.len(), index % MAP_PRESS.len())
}

/// Runs the robustness sweep ([`sweep_grid`]): both methods at every point.
pub fn robustness_sweep(base: &WallFollowParams) -> Result<Vec<SweepPoint>, Error> {
    WallFollowSweep::robustness(base).run()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chatter_map_records_every_parameter_but_its_axes() {
        // The map's axes are brake lag and press force (chatter_grid sets only those two);
        // everything else a cell runs with is in the record, each key once.
        let p = WallFollowParams::default();
        let fixed = p.chatter_map_fixed();
        let keys: Vec<&str> = fixed.iter().map(|f| f.key).collect();
        for axis in ["brake_lag", "press_force"] {
            assert!(!keys.contains(&axis), "{axis} is an axis of the map");
        }
        let mut unique = keys.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), keys.len(), "{keys:?}");
        let number = |key: &str| fixed.iter().find(|f| f.key == key).map(|f| f.value);
        assert_eq!(number("stiffness"), Some(FixedValue::Number(p.stiffness)));
        assert_eq!(number("duration"), Some(FixedValue::Number(p.duration)));
        assert_eq!(
            number("handle_mass"),
            Some(FixedValue::Number(p.handle_mass))
        );
        // Every cell of the map differs from the base in the two axes only.
        for (_, _, cell) in chatter_grid(&p) {
            let back = WallFollowParams {
                brake_lag: p.brake_lag,
                press_force: p.press_force,
                ..cell
            };
            assert_eq!(back, p);
        }
    }

    fn run_ok(p: &WallFollowParams) -> (Table, ContactMetrics) {
        let c = run(p).unwrap();
        let m = metrics(&c);
        (c, m)
    }

    /// Rigid-body dynamics: with the brakes released (no drag, no current), no hand and no joint
    /// friction, the arm's kinetic energy is conserved (a free rigid body); this checks the
    /// mass matrix against its Coriolis terms. Semi-implicit Euler at h = 50 us keeps the
    /// relative drift below 1e-3 over 0.5 s.
    #[test]
    fn free_arm_conserves_energy() {
        let p = WallFollowParams {
            grip_stiffness: 0.0,
            grip_damping: 0.0,
            press_force: 0.0,
            hand_speed: 0.0,
            approach_speed: 0.0,
            residual_torque: 0.0,
            joint_damping: 0.0,
            start: [0.0, 0.15],
            ..WallFollowParams::default()
        };
        let mut s = WallFollow::new(&p).unwrap();
        s.qd = DVec2::new(1.5, -2.0);
        let e0 = s.kinetic_energy();
        for _ in 0..500 {
            s.advance(0.0, [0.0, 0.0]);
        }
        let e1 = s.kinetic_energy();
        assert!(((e1 - e0) / e0).abs() < 1e-3, "{e0} -> {e1}");
    }

    /// Passivity of the plant's brakes: the work they absorb never decreases and stays >= 0,
    /// for both methods (Karnopp torque opposes the shaft speed).
    #[test]
    fn brakes_only_absorb() {
        for method in [Method::Conventional, Method::Wtdr] {
            let (c, _) = run_ok(&WallFollowParams {
                method,
                duration: 1.0,
                ..Default::default()
            });
            let d = c.column("brake_dissipated").unwrap();
            assert!(d.windows(2).all(|w| w[1] >= w[0] - 1e-12), "{method:?}");
        }
    }

    /// Step halving: the integrator's sub-step (50 us -> 25 us) changes the scene's metrics by
    /// less than the stated tolerances (mean penetration and its spread 10 %, y-velocity RMS
    /// 5 %, contact switches by at most 2). The default scene chatters: its contact/non-contact
    /// cycles are not periodic, and a sub-step moves each re-contact by a fraction of a
    /// sample, so the penetration statistics converge more slowly than the velocity RMS.
    #[test]
    fn halving_the_step_changes_little() {
        for method in [Method::Conventional, Method::Wtdr] {
            let p = WallFollowParams {
                method,
                ..Default::default()
            };
            let (_, a) = run_ok(&p);
            let (_, b) = run_ok(&WallFollowParams {
                substeps: 2 * p.substeps,
                ..p
            });
            let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(y.abs());
            assert!(
                rel(a.penetration_mean, b.penetration_mean) < 0.10,
                "{method:?} {a:?} {b:?}"
            );
            assert!(
                rel(a.penetration_std, b.penetration_std) < 0.10,
                "{method:?} {a:?} {b:?}"
            );
            assert!(
                rel(a.y_velocity_rms, b.y_velocity_rms) < 0.05,
                "{method:?} {a:?} {b:?}"
            );
            assert!(
                a.contact_transitions.abs_diff(b.contact_transitions) <= 2,
                "{method:?}"
            );
        }
    }

    /// DESIGN.md pitfall 4: with a brake whose torque follows its current at once the
    /// conventional interface stays on the wall; with a 20 ms torque lag it chatters
    /// (repeated contact and non-contact, fig. 12).
    #[test]
    fn conventional_chatters_with_brake_lag() {
        let p = WallFollowParams {
            method: Method::Conventional,
            ..Default::default()
        };
        let (_, fast) = run_ok(&WallFollowParams {
            brake_lag: 0.0,
            ..p
        });
        let (_, slow) = run_ok(&WallFollowParams {
            brake_lag: 0.02,
            ..p
        });
        assert!(fast.first_contact.is_finite());
        assert_eq!(fast.contact_transitions, 0, "{fast:?}");
        assert!(slow.contact_transitions >= CHATTER_TRANSITIONS, "{slow:?}");
    }

    /// The default scene, the one the fig. 12 and fig. 14 rows of the report run
    /// ([`crate::presets::fig12`], [`crate::presets::fig14`]): the conventional interface
    /// chatters (fig. 12: repeated contact and non-contact); through WTDR the path is smoother on
    /// every measure (fig. 14: no more switches, smaller penetration spread and y-velocity RMS);
    /// WTDR's mean penetration lies between the force balance press_force / k (the brakes show
    /// only the part of F_d along their reference force, eq. 31, so never more than k·y) and three
    /// times it; both runs are passive (the brakes only absorb).
    #[test]
    fn default_scene_of_figs_12_and_14() {
        let (f12, f14) = (crate::presets::fig12(), crate::presets::fig14());
        let conv = metrics(&f12.record().unwrap());
        let wtdr = metrics(&f14.record().unwrap());
        let point = SweepPoint {
            parameter: "default",
            value: 1.0,
            conventional: conv,
            wtdr,
        };
        assert!(point.conventional_chatters(), "{conv:?}");
        assert!(point.wtdr_smoother(), "{conv:?} {wtdr:?}");
        let p = f14.wall_follow().unwrap();
        let balance = p.press_force / p.stiffness;
        assert!(
            wtdr.penetration_mean > balance && wtdr.penetration_mean < 3.0 * balance,
            "{wtdr:?}"
        );
        assert!(conv.dissipated_min >= 0.0 && wtdr.dissipated_min >= 0.0);
    }

    /// Fig. 14 with a firm press (3 N) and a fast brake (5 ms): WTDR reaches the wall and
    /// follows it, with no contact switch after the first contact, the handle travelling along x
    /// with the hand (at least 80 % of the hand target's travel over the window), and a steady
    /// penetration set by force balance: the brake shows only the part of F_d along its
    /// reference force (eq. 31), so the penetration is at least press_force / k and, for the
    /// default pose, below three times it.
    #[test]
    fn wtdr_follows_the_wall() {
        let p = WallFollowParams {
            method: Method::Wtdr,
            press_force: 3.0,
            brake_lag: 5e-3,
            ..Default::default()
        };
        let (c, m) = run_ok(&p);
        assert!(m.first_contact < 0.5, "{m:?}");
        assert_eq!(m.contact_transitions, 0, "{m:?}");
        let window = c.t().last().unwrap() - (m.first_contact + SETTLE);
        assert!(m.x_travel > 0.8 * p.hand_speed * window, "{m:?}");
        let balance = p.press_force / p.stiffness;
        assert!(
            m.penetration_mean > balance && m.penetration_mean < 3.0 * balance,
            "{m:?}"
        );
    }

    /// Free space (the wall out of reach): the conventional wall never commands a current, nor
    /// does WTDR anchored in free space, while the unanchored WTDR keeps the lossless fs/4 loop
    /// of eq. (22) ringing and the brakes drag the handle. Measured as the brakes' absorbed work
    /// beyond the residual drag.
    #[test]
    fn free_space_is_free() {
        let p = WallFollowParams {
            wall_y: 0.26,
            approach_speed: 0.0,
            duration: 1.0,
            ..Default::default()
        };
        let absorbed = |method, anchor| {
            let (c, m) = run_ok(&WallFollowParams {
                method,
                anchor,
                ..p
            });
            assert!(m.first_contact.is_nan());
            *c.column("brake_dissipated").unwrap().last().unwrap()
        };
        let conv = absorbed(Method::Conventional, Anchor::FreeSpace);
        let anchored = absorbed(Method::Wtdr, Anchor::FreeSpace);
        let pure = absorbed(Method::Wtdr, Anchor::None);
        // Mean drag (N) the controller adds over the residual drag of the conventional run,
        // along the ~4 cm the hand travels.
        let travel = p.hand_speed * p.duration;
        let drag = |e: f64| (e - conv) / travel;
        assert!(
            drag(anchored).abs() < 1e-3,
            "anchored WTDR drags {} N",
            drag(anchored)
        );
        assert!(drag(pure) > 0.1, "unanchored WTDR drags {} N", drag(pure));
    }

    /// Wall release: after the hand lets go and pulls back, both methods release the brakes
    /// (zero currents) and the handle leaves the wall.
    #[test]
    fn release_frees_the_handle() {
        for method in [Method::Conventional, Method::Wtdr] {
            let p = WallFollowParams {
                method,
                release_time: 1.0,
                duration: 2.5,
                ..Default::default()
            };
            let (c, m) = run_ok(&p);
            assert!(m.first_contact < 0.5);
            let t = c.t();
            let pen = c.column("penetration").unwrap();
            let i1 = c.column("current1").unwrap();
            let i2 = c.column("current2").unwrap();
            for n in (0..t.len()).filter(|&n| t[n] > 2.2) {
                assert!(pen[n] < -1e-3, "{method:?} t = {}", t[n]);
                assert!(
                    i1[n] == 0.0 && i2[n] == 0.0,
                    "{method:?} t = {}: {} {}",
                    t[n],
                    i1[n],
                    i2[n]
                );
            }
        }
    }

    /// The two-link controller renders the normal direction with the very renderer of the
    /// 1-DOF device: with the Tustin estimator its eq. (13) band is the closed-form band of
    /// eq. (29) (to the search's precision), and the damped estimator has none.
    #[test]
    fn normal_direction_band() {
        let tustin = WallFollowParams {
            estimator: Estimator::Tustin,
            ..Default::default()
        };
        let (need, band) = normal_passivity(&tustin).unwrap();
        assert!(need < 0.0, "{need}");
        let band = band.unwrap();
        let eq29 = wtdr_core::passivity::band_closed_form(1e4, 1e-3).unwrap();
        assert!(
            (band.lo - eq29.lo).abs() < 1e-3 * eq29.lo,
            "{band:?} vs {eq29:?}"
        );
        let (need, band) = normal_passivity(&WallFollowParams::default()).unwrap();
        assert!(need > 0.0 && band.is_none());
    }

    /// The WTDR environment integrates the estimated velocity, so an estimator whose
    /// low-frequency delay is `tau_g` lags the environment's spring by `tau_g`, which is a
    /// damping of `-k tau_g` (the first-order term of `k e^(-s tau_g) / s`). The delays, from the
    /// estimators' transfer functions at z -> 1: Tustin 0; backward difference T/2; backward
    /// difference through the low-pass `(1 - a) / (1 - a z^-1)`, `a = exp(-2 pi f_c T)`,
    /// T/2 + a T / (1 - a). So `b_e(est) = b_e(Tustin) - k tau_g` for WTDR, within 0.3 N·s/m
    /// (the fit sees the second-order terms); the conventional wall (position only) shows none
    /// with any estimator; and Tustin's delayed reflection does damp (b_e > 0, section 4).
    #[test]
    fn wtdr_contact_damping_loses_the_estimator_delay() {
        let base = WallFollowParams::default();
        let at = |method, estimator| {
            contact_damping(&WallFollowParams {
                method,
                estimator,
                ..base
            })
            .unwrap()
        };
        let tustin = at(Method::Wtdr, Estimator::Tustin);
        assert!(tustin > 0.0, "{tustin}");
        let t = base.period;
        let low_pass = |fc: f64| {
            let a = (-core::f64::consts::TAU * fc * t).exp();
            t / 2.0 + a * t / (1.0 - a)
        };
        for (est, delay) in [
            (Estimator::Backward, t / 2.0),
            (Estimator::Filtered { cutoff_hz: 100.0 }, low_pass(100.0)),
            (Estimator::Filtered { cutoff_hz: 300.0 }, low_pass(300.0)),
        ] {
            let b = at(Method::Wtdr, est);
            let expected = tustin - base.stiffness * delay;
            assert!((b - expected).abs() < 0.3, "{est:?}: {b} vs {expected}");
            assert!(at(Method::Conventional, est).abs() < 0.05, "{est:?}");
        }
    }

    /// The scene's default normal-velocity estimator keeps at least half of the contact
    /// damping that WTDR's delayed reflection gives with the Tustin estimate (the one under
    /// which the paper derives it): otherwise the scene would compare the conventional wall with
    /// a WTDR whose effect the estimator has removed.
    #[test]
    fn default_estimator_keeps_wtdr_damping() {
        let p = WallFollowParams::default();
        let tustin = contact_damping(&WallFollowParams {
            estimator: Estimator::Tustin,
            ..p
        })
        .unwrap();
        let chosen = contact_damping(&p).unwrap();
        assert!(chosen > 0.5 * tustin, "{chosen} vs {tustin}");
    }

    /// DESIGN.md pitfall 3: the wall y = 0.2 m cuts the reachable disk at x = +-0.22 m, where the
    /// arm is stretched and J^-T blows up. The default path stays well inside: from the law of
    /// cosines on the exact handle position, cos(theta_2) = (r^2 - l1^2 - l2^2) / (2 l1 l2)
    /// keeps |sin(theta_2)| above 0.9 (elbow between about 64 and 116 degrees).
    #[test]
    fn path_stays_away_from_the_singularity() {
        let (c, _) = run_ok(&WallFollowParams::default());
        let (x, y) = (c.column("x").unwrap(), c.column("y").unwrap());
        for (x, y) in x.iter().zip(y) {
            let c2 = (x * x + y * y - 2.0 * 0.15 * 0.15) / (2.0 * 0.15 * 0.15);
            assert!((1.0 - c2 * c2).sqrt() > 0.9, "at ({x}, {y})");
        }
    }
}
