//! The per-sample controller that the simulator and the firmware both call.
//!
//! One API for every method: a validated [`Config`], a small [`State`], encoder counts (`i32`)
//! and a hand channel in, an actuator [`Command`] and [`Status`] flags out. Integer counts in and
//! `f32` maths make host and MCU results bit-identical.
//!
//! Inside one WTDR sample (figs. 6-7, eqs. 15-16): `ẋ_d → u_l → u_r → (ẋ_e, f_e) → v_r → v_l → f_d`.
//!
//! Reset rules: a sample whose position is beyond the position limit, or whose hand channel is not
//! finite, gives zero output and [`Status::FAULT`], and resets the estimator and wave state so the
//! next good sample starts clean. A change of `b` resets the wave state (waves scale with `√b`).

use crate::error::{finite, positive, Error, Param};
use crate::tdpa::{Observer, PassivityController, TdpaState};
use crate::two_link::{Device, TwoLinkConfig, TwoLinkState, TwoLinkTelemetry};
use crate::velocity::{Estimator, EstimatorState, VelocityFilter};
use crate::wall::{AdmittanceWall, Integrator, Wall, WallState};
use crate::wave::{delay_samples, AdmittancePort, ImpedancePort, TransmissionLine, WaveImpedance};
use crate::Real;

/// Axes of a sample and a command (1-DOF uses axis 0).
pub const AXES: usize = 2;

/// Capacity of the controller's transmission delay line, samples.
pub const MAX_DELAY_SAMPLES: usize = 64;

/// Rendering method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// The wall computed directly from the sampled position (fig. 4).
    Conventional,
    /// Wave transformation with unit-delayed reflection (fig. 7).
    #[default]
    Wtdr,
    /// The conventional wall with the time-domain passivity observer and controller ([`crate::tdpa`]).
    Tdpa,
    /// [`Method::Tdpa`] with Hannaford & Ryu's original velocity observer
    /// ([`crate::tdpa::Observer::Velocity`]): a baseline that keeps its observed energy `≥ 0`
    /// while the sampled wall stays active.
    TdpaVelocity,
}

impl Method {
    /// Short name as the CLI spells it.
    pub const fn name(&self) -> &'static str {
        match self {
            Method::Conventional => "conventional",
            Method::Wtdr => "wtdr",
            Method::Tdpa => "tdpa",
            Method::TdpaVelocity => "tdpa-velocity",
        }
    }
}

/// One sensor sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sample {
    /// Encoder counts, one per axis.
    pub counts: [i32; AXES],
    /// Hand force/torque channel (N or N·m); 0 when the device has no such sensor.
    pub hand: [f32; AXES],
}

/// Status flags of a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
pub struct Status(pub u8);

impl Status {
    /// The sample was refused; the output is the safe state (zero).
    pub const FAULT: Status = Status(1);
    /// The output was clipped to its limit.
    pub const SATURATED: Status = Status(2);
    /// The device is in contact with the wall.
    pub const CONTACT: Status = Status(4);

    /// All flags of `other` are set.
    pub const fn contains(self, other: Status) -> bool {
        self.0 & other.0 == other.0
    }
    /// [`Status::FAULT`] is set.
    pub const fn is_fault(self) -> bool {
        self.contains(Status::FAULT)
    }
    /// Union of flags.
    pub const fn with(self, other: Status) -> Status {
        Status(self.0 | other.0)
    }
}

/// The actuator command of one sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Command {
    /// 1-DOF: `output[0]` is the force on the device, N (positive pushes back out of the wall).
    pub output: [f32; AXES],
    /// Status flags.
    pub status: Status,
}

/// What the controller saw and computed in its last sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Telemetry {
    /// Measured position, m.
    pub position: f32,
    /// Estimated velocity, m/s.
    pub velocity: f32,
    /// Force commanded (after the limit), N.
    pub force: f32,
    /// Forward wave `u_l` (√W); 0 for the conventional wall.
    pub u: f32,
    /// Backward wave `v_l` (√W); 0 for the conventional wall.
    pub v: f32,
    /// Environment position `x_e`, m (the measured position for the conventional wall).
    pub env_position: f32,
    /// Environment force `f_e`, N.
    pub env_force: f32,
    /// Work of the commanded force on the measured position, `Σ f(k)(x(k+1) − x(k))`, J.
    pub energy: f64,
    /// Status of the last command.
    pub status: Status,
}

/// Plain parameters; [`Config::new`] validates them. `Default` is the paper's fig. 9a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Rendering method.
    pub method: Method,
    /// Wave impedance `b`, N·s/m (WTDR).
    pub wave_impedance: f32,
    /// Transmission delay `T_d`, s; a whole number of periods (WTDR).
    pub delay: f32,
    /// Wall stiffness `k`, N/m.
    pub stiffness: f32,
    /// Virtual wall damping `B`, N·s/m.
    pub wall_damping: f32,
    /// Wall surface position, m.
    pub wall_position: f32,
    /// Sample period `T`, s.
    pub period: f32,
    /// Velocity estimator.
    pub estimator: Estimator,
    /// How the WTDR environment integrates its velocity.
    pub integrator: Integrator,
    /// Encoder counts per metre.
    pub counts_per_unit: f32,
    /// Largest force magnitude commanded, N.
    pub force_limit: f32,
    /// A position with `|x| >` this is a fault, m.
    pub position_limit: f32,
    /// The device; [`Device::TwoLink`] reads the fields above as [`crate::two_link`] says.
    pub device: Device,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            method: Method::Wtdr,
            wave_impedance: 35.0,
            delay: 0.0,
            stiffness: 10_000.0,
            wall_damping: 0.0,
            wall_position: 0.0,
            period: 1e-3,
            estimator: Estimator::Tustin,
            integrator: Integrator::Trapezoidal,
            counts_per_unit: 1e6,
            force_limit: 100.0,
            position_limit: 1.0,
            device: Device::OneDof,
        }
    }
}

/// The position-in, force-out part of the controller, generic over the scalar so the analysis
/// probes in `f64` the very code that runs in `f32`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Renderer<R> {
    method: Method,
    wall: Wall<R>,
    env_wall: AdmittanceWall<R>,
    impedance: WaveImpedance<R>,
    estimator: VelocityFilter<R>,
    delay_samples: usize,
    tdpa: PassivityController<R>,
}

/// State of a [`Renderer`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RendererState<R> {
    estimator: EstimatorState<R>,
    device_port: ImpedancePort<R>,
    env_port: AdmittancePort<R>,
    env: WallState<R>,
    line: TransmissionLine<R, MAX_DELAY_SAMPLES>,
    tdpa: TdpaState<R>,
}

/// What a renderer computed in one sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Rendered<R> {
    /// Estimated device velocity, m/s.
    pub velocity: R,
    /// Force on the device `f_d`, N.
    pub force: R,
    /// `u_l(k)`.
    pub u: R,
    /// `v_l(k)`.
    pub v: R,
    /// Environment position, m.
    pub env_position: R,
    /// Environment force, N.
    pub env_force: R,
}

impl<R: Real> Renderer<R> {
    /// Validates `p` for scalar `R`.
    pub fn new(p: &Params) -> Result<Self, Error> {
        let period = positive(R::from_f64(p.period as f64), Param::Period)?;
        let wall = Wall::new(
            R::from_f64(p.stiffness as f64),
            R::from_f64(p.wall_damping as f64),
            R::from_f64(p.wall_position as f64),
        )?;
        let impedance = WaveImpedance::new(R::from_f64(p.wave_impedance as f64))?;
        let estimator = VelocityFilter::new(p.estimator, period)?;
        let n = delay_samples(p.delay as f64, p.period as f64)?;
        if n > MAX_DELAY_SAMPLES {
            return Err(Error::DelayTooLong {
                needed: n,
                capacity: MAX_DELAY_SAMPLES,
            });
        }
        Ok(Self {
            method: p.method,
            wall,
            impedance,
            estimator,
            env_wall: wall.admittance(p.integrator, period, R::ONE / impedance.b()),
            delay_samples: n,
            tdpa: PassivityController::new(
                period,
                R::from_f64(p.force_limit as f64),
                R::from_f64(p.stiffness as f64 * p.period as f64),
            )?
            .with_observer(if p.method == Method::TdpaVelocity {
                Observer::Velocity
            } else {
                Observer::Displacement
            }),
        })
    }

    /// The same renderer with a bilateral wall: the linear system of the passivity analysis.
    pub fn bilateral(mut self) -> Self {
        self.wall = self.wall.bilateral();
        self.env_wall = self.env_wall.bilateral();
        self
    }

    /// Samples of transmission delay, N = T_d / T.
    pub fn delay_samples(&self) -> usize {
        self.delay_samples
    }

    /// A clean state.
    pub fn new_state(&self) -> RendererState<R> {
        RendererState {
            estimator: EstimatorState::default(),
            device_port: ImpedancePort::default(),
            env_port: AdmittancePort::default(),
            env: WallState::default(),
            // `delay_samples <= MAX_DELAY_SAMPLES` was checked in `new`.
            line: TransmissionLine::new_saturating(self.delay_samples),
            tdpa: TdpaState::default(),
        }
    }

    /// Puts the WTDR environment at `position` (m), moving at `velocity` (m/s), with every wave
    /// in the ports and the line at its value in steady free motion, `u = v = √(2b)·ẋ/2` (eq. 1
    /// with `f = 0`): the next samples render no force for motion at constant speed, and the
    /// lossless `1 + z⁻²` loop of eq. (22) does not ring (see [`crate::two_link::Anchor`]).
    pub fn anchor(&self, st: &mut RendererState<R>, position: R, velocity: R) {
        st.env = WallState { position, velocity };
        let w = R::HALF * self.impedance.sqrt_2b() * velocity;
        st.device_port.v_prev = w;
        st.env_port.u_prev = w;
        let (fw, bw) = st.line.lines_mut();
        for i in 0..fw.len() {
            fw.set(i, w);
            bw.set(i, w);
        }
    }

    /// One sample: measured position `x` (m) in.
    #[inline]
    pub fn render(&self, st: &mut RendererState<R>, x: R) -> Rendered<R> {
        let fresh = !st.estimator.primed;
        let velocity = self.estimator.step(&mut st.estimator, x);
        match self.method {
            Method::Conventional => {
                let force = self.wall.force(x, velocity);
                Rendered {
                    velocity,
                    force,
                    u: R::ZERO,
                    v: R::ZERO,
                    env_position: x,
                    env_force: force,
                }
            }
            Method::Tdpa | Method::TdpaVelocity => {
                let env_force = self.wall.force(x, velocity);
                let force = self.tdpa.step(&mut st.tdpa, env_force, velocity, x);
                Rendered {
                    velocity,
                    force,
                    u: R::ZERO,
                    v: R::ZERO,
                    env_position: x,
                    env_force,
                }
            }
            Method::Wtdr => {
                if fresh {
                    // A clean start anchors the environment at the measured position.
                    st.env = WallState {
                        position: x,
                        velocity: R::ZERO,
                    };
                }
                let z = &self.impedance;
                let u_l = st.device_port.wave_out(z, velocity);
                let u_r = st.line.forward(u_l);
                let a = st.env_port.free_velocity(z, u_r);
                let (_, env_force) = self.env_wall.solve(&mut st.env, a);
                let v_r = st.env_port.wave_out(z, u_r, env_force);
                let v_l = st.line.backward(v_r);
                let force = st.device_port.force(z, velocity, v_l);
                Rendered {
                    velocity,
                    force,
                    u: u_l,
                    v: v_l,
                    env_position: st.env.position,
                    env_force,
                }
            }
        }
    }
}

impl<R: Real> RendererState<R> {
    /// Forget everything: the next sample starts clean.
    pub fn reset(&mut self) {
        self.estimator = EstimatorState::default();
        self.tdpa = TdpaState::default();
        self.reset_waves();
    }

    /// Zero the wave variables (ports and the line in flight).
    pub fn reset_waves(&mut self) {
        self.device_port = ImpedancePort::default();
        self.env_port = AdmittancePort::default();
        self.line.clear();
    }
}

/// The renderer as a linear system (position in, force out), for [`crate::passivity::probe`].
/// Use a [`Renderer::bilateral`] renderer: the unilateral wall is not linear.
pub struct Linearised<R> {
    /// The renderer.
    pub renderer: Renderer<R>,
    /// Its state.
    pub state: RendererState<R>,
}

impl Linearised<f64> {
    /// A linear view of `renderer` from a primed state.
    pub fn new(renderer: Renderer<f64>) -> Self {
        let mut state = renderer.new_state();
        state.estimator.primed = true;
        Self { renderer, state }
    }
}

impl crate::passivity::LinearSampled for Linearised<f64> {
    fn dim(&self) -> usize {
        match self.renderer.method {
            Method::Conventional | Method::Tdpa | Method::TdpaVelocity => 2,
            Method::Wtdr => 6 + 2 * self.renderer.delay_samples,
        }
    }

    fn read_state(&self, out: &mut [f64]) {
        let s = &self.state;
        let head = [
            s.estimator.position,
            s.estimator.velocity,
            s.device_port.v_prev,
            s.env_port.u_prev,
            s.env.position,
            s.env.velocity,
        ];
        let n = self.renderer.delay_samples;
        let (fw, bw) = s.line.lines();
        for (i, o) in out.iter_mut().enumerate().take(self.dim()) {
            *o = match i {
                0..=5 => head[i],
                _ if i < 6 + n => fw.get(i - 6),
                _ => bw.get(i - 6 - n),
            };
        }
    }

    fn write_state(&mut self, src: &[f64]) {
        let n = self.renderer.delay_samples;
        let dim = self.dim();
        let g = |i: usize| src.get(i).copied().unwrap_or(0.0);
        let s = &mut self.state;
        s.estimator.position = g(0);
        s.estimator.velocity = g(1);
        s.estimator.primed = true;
        if dim > 2 {
            s.device_port.v_prev = g(2);
            s.env_port.u_prev = g(3);
            s.env.position = g(4);
            s.env.velocity = g(5);
            let (fw, bw) = s.line.lines_mut();
            for i in 0..n {
                fw.set(i, g(6 + i));
                bw.set(i, g(6 + n + i));
            }
        }
    }

    fn step_linear(&mut self, input: f64) -> f64 {
        self.renderer.render(&mut self.state, input).force
    }
}

/// A validated controller configuration (`f32`, the MCU path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    params: Params,
    renderer: Renderer<f32>,
    metres_per_count: f32,
    two_link: Option<TwoLinkConfig>,
}

/// Controller state: small, `Copy`, no allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    render: RendererState<f32>,
    impedance: f32,
    /// The telemetry holds the last good sample's position and force (energy account).
    have_last: bool,
    telemetry: Telemetry,
    two_link: TwoLinkState,
}

impl Config {
    /// Validates every parameter; the error names the first one at fault.
    pub fn new(p: &Params) -> Result<Self, Error> {
        let cpu = positive(p.counts_per_unit, Param::CountsPerUnit)?;
        positive(p.force_limit, Param::ForceLimit)?;
        positive(p.position_limit, Param::PositionLimit)?;
        // Beyond 2^24 counts an f32 no longer holds every count exactly.
        if p.position_limit * cpu > 16_777_216.0 {
            return Err(Error::OutOfRange(Param::PositionLimit));
        }
        finite(p.delay, Param::Delay)?;
        let renderer = Renderer::new(p)?;
        let two_link = match &p.device {
            Device::OneDof => None,
            Device::TwoLink(tl) => Some(TwoLinkConfig::new(p, tl)?),
        };
        Ok(Self {
            params: *p,
            renderer,
            metres_per_count: 1.0 / cpu,
            two_link,
        })
    }

    /// The parameters this configuration was built from.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The `f32` renderer.
    pub fn renderer(&self) -> &Renderer<f32> {
        &self.renderer
    }

    /// A clean state.
    pub fn new_state(&self) -> State {
        State {
            render: self.renderer.new_state(),
            impedance: self.params.wave_impedance,
            have_last: false,
            telemetry: Telemetry::default(),
            two_link: TwoLinkState::default(),
        }
    }

    /// Position (m) of an encoder reading.
    #[inline]
    pub fn position_of(&self, counts: i32) -> f32 {
        counts as f32 * self.metres_per_count
    }

    /// One sample. Never fails, never panics, never allocates.
    #[inline]
    pub fn step(&self, st: &mut State, sample: &Sample) -> Command {
        if st.impedance != self.params.wave_impedance {
            st.render.reset_waves();
            st.impedance = self.params.wave_impedance;
        }
        if let Some(tl) = &self.two_link {
            let (tel, tls) = (&mut st.telemetry, &mut st.two_link);
            return tl.step(
                &self.renderer,
                &mut st.render,
                tls,
                tel,
                sample.counts,
                sample.hand,
            );
        }
        let x = self.position_of(sample.counts[0]);
        let hand_ok = sample.hand.iter().all(|h| h.is_finite());
        let in_range = libm::fabsf(x) <= self.params.position_limit;
        if !hand_ok || !in_range {
            st.render.reset();
            st.have_last = false;
            st.telemetry = Telemetry {
                energy: st.telemetry.energy,
                status: Status::FAULT,
                ..Telemetry::default()
            };
            return Command {
                output: [0.0; AXES],
                status: Status::FAULT,
            };
        }
        if st.have_last {
            let last = &st.telemetry;
            st.telemetry.energy += last.force as f64 * (x as f64 - last.position as f64);
        }
        let r = self.renderer.render(&mut st.render, x);
        let limit = self.params.force_limit;
        let mut status = Status::default();
        let mut force = r.force;
        if !force.is_finite() {
            st.render.reset();
            force = 0.0;
            status = status.with(Status::FAULT);
        } else if libm::fabsf(force) > limit {
            force = if force > 0.0 { limit } else { -limit };
            status = status.with(Status::SATURATED);
        }
        if r.env_force > 0.0 {
            status = status.with(Status::CONTACT);
        }
        st.have_last = true;
        st.telemetry = Telemetry {
            position: x,
            velocity: r.velocity,
            force,
            u: r.u,
            v: r.v,
            env_position: r.env_position,
            env_force: r.env_force,
            energy: st.telemetry.energy,
            status,
        };
        Command {
            output: [force, 0.0],
            status,
        }
    }
}

impl State {
    /// What the last sample saw and computed.
    pub fn telemetry(&self) -> Telemetry {
        self.telemetry
    }

    /// What the last two-link sample computed (all zero for the 1-DOF device).
    pub fn two_link(&self) -> &TwoLinkTelemetry {
        self.two_link.detail()
    }

    /// The passivity observer's state (all zero unless the method is [`Method::Tdpa`]).
    pub fn tdpa(&self) -> TdpaState<f32> {
        self.render.tdpa
    }

    /// Zero the wave variables only (what a change of `b` does).
    pub fn reset_waves(&mut self) {
        self.render.reset_waves();
    }

    /// Forget everything but the energy account: the next sample starts clean.
    pub fn reset(&mut self) {
        self.two_link.reset();
        self.render.reset();
        self.have_last = false;
    }
}
