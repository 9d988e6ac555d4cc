//! The two-link passive brake device behind the one controller API (figs. 10-13): encoder
//! counts to joint angles (eq. 30), the wall in task space rendered along its normal by the
//! conventional wall or by WTDR (fig. 13), and the desired force displayed by the brakes through
//! the reference forces of eqs. (31a-b) and the force approximation.
//!
//! One sample: counts -> `theta_B` -> `q = q_home + G^-1 theta_B` -> handle position `p` ->
//! normal coordinate `xi = n . p` -> [`Renderer`] (the very
//! renderer of the 1-DOF device, with its velocity estimator) -> normal force `f_d` ->
//! desired handle force `F_d = -f_d n` -> reference forces -> non-negative brake torques ->
//! currents. Brake-shaft speeds for the stick-slip decision come from the same estimator, one per
//! shaft.
//!
//! The wall's shared parameters ([`RendererParams`]) are read along the normal coordinate:
//! `wall_position` is the wall's offset along the normal (m, contact when `n . p > wall_position`),
//! `force_limit` the largest desired handle force (N). The encoder and its limit are the device's
//! own ([`TwoLinkParams::counts_per_radian`], [`TwoLinkParams::shaft_angle_limit`]); the hand
//! channel is the hand's force on the handle in task coordinates (N), zero when the device has no
//! force sensor.

use glam::Vec2;

use crate::brake::{
    approximate, force_per_brake_torque, reference_forces, BrakeDrive, Mode, StickSlip,
};
use crate::error::{check_in_order, Bound, Error, Param};
use crate::kinematics::{CoupledTendon, TwoLink};
use crate::renderer::{Method, Renderer, RendererParams, RendererState};
use crate::sample::{Command, Status, Telemetry};
use crate::sum::CompensatedSum;
use crate::velocity::{Estimator, EstimatorState, VelocityFilter};

/// How the WTDR environment is tied to the measured position.
///
/// The WTDR environment integrates its own position from the incoming wave. With a passive
/// device whose brakes stop and redirect the handle, that integral drifts from the measured
/// position; without an anchor the environment can stay inside the wall (and its force grow)
/// while the handle has left it. In free space, the lossless `1 + z⁻²` loop of eq. (22) rings at
/// a quarter of the sample rate, and a brake device cannot push back against that ringing: it
/// brakes on every half wave, which makes free space sticky.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Anchor {
    /// The environment starts at the measured position and then only follows the wave (the
    /// paper's fig. 13 as drawn).
    None,
    /// After every sample whose measured position is outside the wall, the environment is put at
    /// the measured position and velocity, the waves at their steady free-motion values
    /// ([`Renderer::anchor`]), and the sample's force is
    /// zero, as for the conventional wall. In contact WTDR runs untouched. Outside the wall the spring is unloaded, so the move stores no energy in it
    /// (a move from inside to outside discards the spring's energy).
    #[default]
    FreeSpace,
    /// As [`Anchor::FreeSpace`], but only once the environment has left the wall too.
    Released,
}

/// Parameters of the two-link device. `Default` is the paper's device (`l1 = l2 = 0.15 m`,
/// `k2 = 0.4`) with plausible values for what the paper does not state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkParams {
    /// Encoder counts per brake-shaft radian.
    pub counts_per_radian: f32,
    /// A brake-shaft angle from the home pose with `|θ_B| >` this is a fault, rad.
    pub shaft_angle_limit: f32,
    /// Link lengths (m).
    pub arm: TwoLink,
    /// Tendon reduction ratios (eq. 30).
    pub tendon: CoupledTendon,
    /// Joint angles at zero encoder counts (rad): the calibration pose.
    pub home: Vec2,
    /// Unit normal of the wall, pointing into it.
    pub wall_normal: Vec2,
    /// Brake torque limit and torque per current.
    pub brake: BrakeDrive,
    /// Dead band of the stick-slip decision.
    pub stick_slip: StickSlip,
    /// Estimator of the brake-shaft speeds for the stick-slip decision; the normal velocity
    /// that the wall (or WTDR) sees uses [`RendererParams::estimator`].
    pub shaft_estimator: Estimator,
    /// Smallest `|sin(theta_2)|` at which forces are rendered; nearer the stretched or folded
    /// arm the controller releases the brakes and reports a fault.
    pub min_sin_elbow: f32,
    /// Anchoring of the WTDR environment.
    pub anchor: Anchor,
}

impl Default for TwoLinkParams {
    fn default() -> Self {
        Self {
            // A 10 000-count encoder on each brake shaft.
            counts_per_radian: 10_000.0 / core::f32::consts::TAU,
            shaft_angle_limit: 2.0 * core::f32::consts::TAU,
            arm: TwoLink::PAPER,
            tendon: CoupledTendon::PAPER,
            home: Vec2::new(0.0, core::f32::consts::FRAC_PI_2),
            wall_normal: Vec2::Y,
            brake: BrakeDrive {
                max_torque: 1.0,
                torque_per_amp: 0.5,
            },
            stick_slip: StickSlip {
                dead_band: 0.05,
                hand_threshold: 1e-3,
            },
            shaft_estimator: Estimator::Filtered { cutoff_hz: 50.0 },
            min_sin_elbow: 0.05,
            anchor: Anchor::FreeSpace,
        }
    }
}

/// What the two-link controller saw and computed in its last sample, beyond [`Telemetry`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TwoLinkTelemetry {
    /// Joint angles from the encoders (rad).
    pub joints: Vec2,
    /// Measured handle position (m).
    pub handle: Vec2,
    /// Estimated brake-shaft speeds (rad/s).
    pub brake_speed: Vec2,
    /// Desired handle force `F_d` (N).
    pub desired: Vec2,
    /// Handle force the commanded brake torques would give, `M tau_B` (N).
    pub approximated: Vec2,
    /// Commanded brake torques with their signs, brake coordinates (N·m).
    pub brake_torque: Vec2,
    /// Stick-slip branch of each brake.
    pub mode: [Mode; 2],
    /// Brake currents (A).
    pub currents: [f32; 2],
}

/// A validated two-link configuration (the part [`crate::controller::Config`] adds for it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkConfig {
    p: TwoLinkParams,
    estimator: VelocityFilter<f32>,
    rad_per_count: f32,
    force_limit: f32,
    wall_position: f32,
}

/// State of the two-link part of the controller.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TwoLinkState {
    shafts: [EstimatorState<f32>; 2],
    last_force: f32,
    last_normal: f32,
    have_last: bool,
    /// The energy account (J), kept across resets.
    energy: CompensatedSum,
    detail: TwoLinkTelemetry,
}

impl TwoLinkState {
    /// What the last sample computed.
    pub fn detail(&self) -> &TwoLinkTelemetry {
        &self.detail
    }

    /// Forget the estimates: the next sample starts clean.
    pub fn reset(&mut self) {
        self.shafts = Default::default();
        self.have_last = false;
        self.last_force = 0.0;
    }
}

impl TwoLinkConfig {
    /// Validates the two-link parameters; `shared` are the renderer's (validated by
    /// [`Renderer::new`]), of which the device reads the period, the force limit and the wall
    /// position.
    pub fn new(shared: &RendererParams, p: &TwoLinkParams) -> Result<Self, Error> {
        use Bound::{BelowOne, ExactCounts, Finite, NonNegative, Positive, UnitLength};
        let n = p.wall_normal;
        check_in_order(
            &[
                p.counts_per_radian,
                p.shaft_angle_limit,
                p.shaft_angle_limit * p.counts_per_radian,
                p.arm.l1,
                p.arm.l2,
                p.tendon.k1,
                p.tendon.k2,
                p.home.x,
                p.home.y,
                n.x,
                n.y,
                libm::fabsf(crate::Lane::sqrt(n.length_squared()) - 1.0),
                p.brake.max_torque,
                p.brake.torque_per_amp,
                p.stick_slip.dead_band,
                p.stick_slip.hand_threshold,
                p.min_sin_elbow,
                p.min_sin_elbow,
            ],
            &[
                (Param::CountsPerRadian, Positive),
                (Param::ShaftAngleLimit, Positive),
                (Param::ShaftAngleLimit, ExactCounts),
                (Param::LinkLength1, Positive),
                (Param::LinkLength2, Positive),
                (Param::ReductionRatio1, Positive),
                (Param::ReductionRatio2, Positive),
                (Param::HomePose, Finite),
                (Param::HomePose, Finite),
                (Param::WallNormal, Finite),
                (Param::WallNormal, Finite),
                (Param::WallNormal, UnitLength),
                (Param::BrakeTorqueLimit, Positive),
                (Param::BrakeTorquePerAmp, Positive),
                (Param::StickDeadBand, NonNegative),
                (Param::StickHandThreshold, NonNegative),
                (Param::MinElbowSine, Positive),
                (Param::MinElbowSine, BelowOne),
            ],
        )?;
        let cpr = p.counts_per_radian;
        Ok(Self {
            p: *p,
            estimator: VelocityFilter::new(p.shaft_estimator, shared.period)?,
            rad_per_count: 1.0 / cpr,
            force_limit: shared.force_limit,
            wall_position: shared.wall_position,
        })
    }

    /// The two-link parameters.
    pub fn params(&self) -> &TwoLinkParams {
        &self.p
    }

    /// Brake-shaft angles (rad from the home pose) of an encoder reading.
    #[inline]
    pub fn shaft_angles(&self, counts: [i32; 2]) -> Vec2 {
        Vec2::new(counts[0] as f32, counts[1] as f32) * self.rad_per_count
    }

    /// Joint angles (rad) of an encoder reading: `q_home + G^-1 theta_B`, eq. (30).
    #[inline]
    pub fn joints_of(&self, counts: [i32; 2]) -> Vec2 {
        self.p.home + self.p.tendon.to_joint(self.shaft_angles(counts))
    }

    fn fault(
        &self,
        render: &mut RendererState<f32>,
        st: &mut TwoLinkState,
        telemetry: &mut Telemetry,
    ) -> Command {
        render.reset();
        st.reset();
        st.detail = TwoLinkTelemetry::default();
        *telemetry = Telemetry::fault(telemetry.energy);
        Command::FAULT
    }

    /// One sample; see the module doc. Never fails, never panics, never allocates: bad input
    /// (non-finite hand force, a shaft beyond `shaft_angle_limit`, a pose too near the singularity)
    /// gives zero currents (brakes released) and [`Status::FAULT`].
    #[inline]
    pub fn step(
        &self,
        renderer: &Renderer<f32>,
        render: &mut RendererState<f32>,
        st: &mut TwoLinkState,
        telemetry: &mut Telemetry,
        counts: [i32; 2],
        hand: [f32; 2],
    ) -> Command {
        let p = &self.p;
        let theta_b = self.shaft_angles(counts);
        let hand = Vec2::from_array(hand);
        if !hand.is_finite() || theta_b.abs().max_element() > p.shaft_angle_limit {
            return self.fault(render, st, telemetry);
        }
        let q = p.home + p.tendon.to_joint(theta_b);
        let Some(jit) = p.arm.jacobian_inv_t(q, p.min_sin_elbow) else {
            return self.fault(render, st, telemetry);
        };
        let omega_b = Vec2::new(
            self.estimator.step(&mut st.shafts[0], theta_b.x),
            self.estimator.step(&mut st.shafts[1], theta_b.y),
        );
        let handle = p.arm.forward(q);
        let n = p.wall_normal;
        let xi = n.dot(handle);

        if st.have_last {
            st.energy.add(st.last_force * (xi - st.last_normal));
        }
        let r = renderer.render(render, xi);
        let outside = xi <= self.wall_position;
        let anchor = match p.anchor {
            Anchor::None => false,
            Anchor::FreeSpace => outside,
            Anchor::Released => outside && r.env_force <= 0.0,
        };
        let mut status = Status::default();
        let mut f_normal = r.force;
        if renderer.method() == Method::Wtdr && anchor {
            renderer.anchor(render, xi, r.velocity);
            // Outside the wall the anchored transmission is in steady free motion: no force.
            // What is left of `f_d` is `b` times the change of the estimated velocity, encoder
            // noise that a brake would turn into drag.
            f_normal = 0.0;
        }
        if !f_normal.is_finite() {
            return self.fault(render, st, telemetry);
        }
        if libm::fabsf(f_normal) > self.force_limit {
            // A comparison, not `max`/`min` (libm calls on the MCU): |f_normal| > the limit here.
            f_normal = if f_normal > 0.0 {
                self.force_limit
            } else {
                -self.force_limit
            };
            status = status.with(Status::SATURATED);
        }
        let desired = -n * f_normal;

        let m = force_per_brake_torque(jit, &p.tendon);
        let hand_b = p
            .tendon
            .brake_torque(p.arm.jacobian(q).transpose().mul_vec2(hand));
        let rf = reference_forces(m, omega_b, hand_b, desired, &p.stick_slip);
        let (magnitude, saturated) = p.brake.saturate(approximate(&rf.force, desired));
        if saturated {
            status = status.with(Status::SATURATED);
        }
        let currents = p.brake.currents(magnitude);
        if !(currents[0].is_finite() && currents[1].is_finite()) {
            return self.fault(render, st, telemetry);
        }
        if r.env_force > 0.0 {
            status = status.with(Status::CONTACT);
        }
        let brake_torque = Vec2::new(rf.sign[0], rf.sign[1]) * magnitude;
        st.last_force = f_normal;
        st.last_normal = xi;
        st.have_last = true;
        st.detail = TwoLinkTelemetry {
            joints: q,
            handle,
            brake_speed: omega_b,
            desired,
            approximated: m.mul_vec2(brake_torque),
            brake_torque,
            mode: rf.mode,
            currents,
        };
        *telemetry = Telemetry {
            position: xi,
            velocity: r.velocity,
            force: f_normal,
            forward_wave: r.forward_wave,
            backward_wave: r.backward_wave,
            env_position: r.env_position,
            env_force: r.env_force,
            energy: st.energy.value(),
            status,
        };
        Command {
            output: currents,
            status,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{Config, Device, Params, Sample};
    use crate::kinematics::{DCoupledTendon, DTwoLink};
    use crate::velocity::Estimator;
    use glam::DVec2;

    /// Counts per brake-shaft radian: a 10000-count encoder.
    const CPR: f32 = 10_000.0 / (2.0 * core::f32::consts::PI);

    fn two_link() -> TwoLinkParams {
        let home = DTwoLink::PAPER.inverse(DVec2::new(0.0, 0.19)).unwrap();
        TwoLinkParams {
            counts_per_radian: CPR,
            shaft_angle_limit: 6.0,
            home: home.as_vec2(),
            ..TwoLinkParams::default()
        }
    }

    fn params() -> Params {
        Params {
            wall_position: 0.2,
            estimator: Estimator::Filtered { cutoff_hz: 50.0 },
            force_limit: 50.0,
            device: Device::TwoLink(two_link()),
            ..Params::default()
        }
    }

    /// Counts that put the handle at `p` (rounded to whole counts), from the f64 kinematics.
    fn counts_at(p: DVec2) -> [i32; 2] {
        counts_at_joints(DTwoLink::PAPER.inverse(p).unwrap())
    }

    fn counts_at_joints(q: DVec2) -> [i32; 2] {
        let home = DTwoLink::PAPER.inverse(DVec2::new(0.0, 0.19)).unwrap();
        let tb = DCoupledTendon::PAPER.to_brake(q - home) * CPR as f64;
        [tb.x.round() as i32, tb.y.round() as i32]
    }

    /// Eq. (30) through the encoder: theta_1 = k1 theta_B1, theta_2 = k2 theta_B2 - k2 theta_1,
    /// relative to the home pose.
    #[test]
    fn counts_to_joints_eq30() {
        let cfg = TwoLinkConfig::new(
            &params().renderer_params(),
            &TwoLinkParams {
                counts_per_radian: CPR,
                ..TwoLinkParams::default()
            },
        )
        .unwrap();
        let q = cfg.joints_of([1000, -2500]);
        let (b1, b2) = (1000.0 / CPR, -2500.0 / CPR);
        let h = TwoLinkParams::default().home;
        assert!((q.x - h.x - b1).abs() < 1e-6);
        assert!((q.y - h.y - (0.4 * b2 - 0.4 * b1)).abs() < 1e-6);
    }

    /// Conventional wall in task space (eq. 11 along the normal): a handle held 1 mm inside the
    /// wall y = 0.2 m is pushed back along -y with k * penetration; the penetration is computed
    /// here from the f64 kinematics of the same counts. Out of the wall: brakes released.
    #[test]
    fn conventional_wall_force_in_task_space() {
        let cfg = Config::new(Method::Conventional, &params()).unwrap();
        let mut st = cfg.new_state();
        let c = counts_at(DVec2::new(0.02, 0.201));
        let home = DTwoLink::PAPER.inverse(DVec2::new(0.0, 0.19)).unwrap();
        let tb = DVec2::new(c[0] as f64, c[1] as f64) / CPR as f64;
        let y = DTwoLink::PAPER
            .forward(home + DCoupledTendon::PAPER.to_joint(tb))
            .y;
        let expected = 10_000.0 * (y - 0.2);
        for _ in 0..3 {
            cfg.step(
                &mut st,
                &Sample {
                    counts: c,
                    hand: [0.0, 5.0],
                },
            );
        }
        let d = *st.two_link();
        assert!(
            (d.desired.y as f64 + expected).abs() < 1e-2 * expected,
            "{d:?} vs {expected}"
        );
        assert!(d.desired.x.abs() < 1e-6);
        assert!(st.telemetry().status.contains(Status::CONTACT));
        let free = cfg.step(
            &mut st,
            &Sample {
                counts: counts_at(DVec2::new(0.02, 0.195)),
                hand: [0.0; 2],
            },
        );
        assert_eq!(free.output, [0.0, 0.0]);
        assert_eq!(st.two_link().desired, Vec2::ZERO);
    }

    /// Safe state: non-finite hand input, a shaft beyond the position limit, or the stretched
    /// arm give zero currents and FAULT; the next good sample is served again.
    #[test]
    fn bad_input_releases_the_brakes() {
        let cfg = Config::new(Method::Wtdr, &params()).unwrap();
        let mut st = cfg.new_state();
        let good = Sample {
            counts: counts_at(DVec2::new(0.0, 0.201)),
            hand: [0.0, 3.0],
        };
        for _ in 0..5 {
            cfg.step(&mut st, &good);
        }
        let hand = |hand| Sample {
            counts: good.counts,
            hand,
        };
        let counts = |counts| Sample {
            counts,
            hand: good.hand,
        };
        for bad in [
            hand([f32::NAN, 0.0]),
            hand([0.0, f32::INFINITY]),
            counts([i32::MAX, 0]),
            counts([0, i32::MIN]),
            counts(counts_at_joints(DVec2::new(0.5, 0.01))),
        ] {
            let c = cfg.step(&mut st, &bad);
            assert_eq!(c.output, [0.0, 0.0], "{bad:?}");
            assert!(c.status.is_fault(), "{bad:?}");
        }
        assert!(!cfg.step(&mut st, &good).status.is_fault());
    }

    /// Invalid two-link parameters are refused with the parameter named.
    #[test]
    fn validation_names_the_parameter() {
        let base = params();
        let with = |f: &dyn Fn(&mut TwoLinkParams)| {
            let mut tl = TwoLinkParams::default();
            f(&mut tl);
            Config::new(
                Method::Wtdr,
                &Params {
                    device: Device::TwoLink(tl),
                    ..base
                },
            )
            .map(|_| ())
        };
        assert_eq!(
            with(&|t| t.tendon.k2 = 0.0),
            Err(Error::NonPositive(Param::ReductionRatio2))
        );
        assert_eq!(
            with(&|t| t.wall_normal = Vec2::new(0.0, 2.0)),
            Err(Error::OutOfRange(Param::WallNormal))
        );
        assert_eq!(
            with(&|t| t.brake.max_torque = f32::NAN),
            Err(Error::NonFinite(Param::BrakeTorqueLimit))
        );
        assert_eq!(
            with(&|t| t.min_sin_elbow = 1.0),
            Err(Error::OutOfRange(Param::MinElbowSine))
        );
    }

    /// Free space through WTDR: a handle moving at constant speed below the wall. Unanchored,
    /// the lossless 1 + z^-2 loop of eq. (22) answers the start of the motion and every encoder
    /// count with a force that rings and does not decay; anchored, the force is zero.
    #[test]
    fn free_space_anchor() {
        let run = |anchor| {
            let p = Params {
                device: Device::TwoLink(TwoLinkParams {
                    anchor,
                    ..two_link()
                }),
                ..params()
            };
            let cfg = Config::new(Method::Wtdr, &p).unwrap();
            let mut st = cfg.new_state();
            let mut forces = [0.0f32; 40];
            for (n, f) in forces.iter_mut().enumerate() {
                let y = 0.19 + 2e-5 * n as f64;
                cfg.step(
                    &mut st,
                    &Sample {
                        counts: counts_at(DVec2::new(0.0, y)),
                        hand: [0.0; 2],
                    },
                );
                *f = st.telemetry().force;
            }
            forces
        };
        assert!(run(Anchor::FreeSpace).iter().all(|&f| f == 0.0));
        assert!(run(Anchor::Released).iter().all(|&f| f == 0.0));
        let pure = run(Anchor::None);
        // Unanchored: over the last 20 samples the force oscillates about zero (many sign
        // changes, a mean far below its RMS) with an RMS that has not decayed.
        let late = &pure[20..];
        let rms = (late.iter().map(|f| f * f).sum::<f32>() / late.len() as f32).sqrt();
        let mean = late.iter().sum::<f32>() / late.len() as f32;
        let flips = late.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
        assert!(
            rms > 0.3 && mean.abs() < 0.3 * rms && flips >= 8,
            "{pure:?}"
        );
    }

    proptest::proptest! {
        /// The passive device's safety invariant through the full controller, for both
        /// methods, over random sequences of encoder samples and hand forces: every current is
        /// finite and within [0, max_current]; every brake the controller treats as slipping gets
        /// a torque that opposes its estimated shaft speed, tau_Bi * omega_Bi <= 0.
        #[test]
        fn currents_bounded_and_slipping_brakes_oppose_motion(
            wtdr in proptest::bool::ANY,
            seq in proptest::collection::vec(
                (-60i32..60, -60i32..60, -20f32..20.0, -20f32..20.0), 1..40),
        ) {
            let cfg = Config::new(if wtdr { Method::Wtdr } else { Method::Conventional }, &params()).unwrap();
            let mut st = cfg.new_state();
            let base = counts_at(DVec2::new(0.01, 0.198));
            let mut c = base;
            for (d1, d2, hx, hy) in seq {
                c = [c[0] + d1, c[1] + d2];
                let cmd = cfg.step(&mut st, &Sample { counts: c, hand: [hx, hy] });
                let limit = TwoLinkParams::default().brake.max_current();
                for i in 0..2 {
                    proptest::prop_assert!(cmd.output[i].is_finite());
                    proptest::prop_assert!((0.0..=limit).contains(&cmd.output[i]));
                    let d = st.two_link();
                    if d.mode[i] == Mode::Slip {
                        proptest::prop_assert!(d.brake_torque[i] * d.brake_speed[i] <= 0.0);
                    }
                }
            }
        }
    }
}
