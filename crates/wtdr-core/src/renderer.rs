//! The position-in, force-out part of the controller, shared by every device: the velocity
//! estimate, then the wall rendered by the chosen [`Method`].
//!
//! Inside one WTDR sample (figs. 6-7, eqs. 15-16): `ẋ_d → u_l → u_r → (ẋ_e, f_e) → v_r → v_l → f_d`.
//!
//! The renderer is generic over the scalar, so the analysis ([`crate::analysis`]) probes in
//! `f64` the very code that runs in `f32` on the MCU.

use crate::error::{positive, Error, Param};
use crate::tdpa::{Observer, PassivityController, TdpaState};
use crate::velocity::{Estimator, EstimatorState, VelocityFilter};
use crate::wall::{AdmittanceWall, Integrator, Wall, WallState};
use crate::wave::{delay_samples, AdmittancePort, ImpedancePort, TransmissionLine, WaveImpedance};
use crate::{Lane, Mask, Real};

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

/// Declares a parameter struct with the renderer's fields, then the fields given: the one list
/// of them for [`RendererParams`] and [`crate::params::Params`], which adds the device.
macro_rules! renderer_params {
    ($(#[$attr:meta])* pub struct $name:ident { $($more:tt)* }) => {
        $(#[$attr])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name {
            /// Wave impedance `b`, N·s/m (WTDR).
            pub wave_impedance: f32,
            /// Transmission delay `T_d`, s; a whole number of periods (WTDR).
            pub delay: f32,
            /// Wall stiffness `k`, N/m.
            pub stiffness: f32,
            /// Virtual wall damping `B`, N·s/m.
            pub wall_damping: f32,
            /// Wall surface position, m (the two-link device: the wall's offset along its
            /// normal).
            pub wall_position: f32,
            /// Sample period `T`, s.
            pub period: f32,
            /// Velocity estimator.
            pub estimator: $crate::velocity::Estimator,
            /// How the WTDR environment integrates its velocity.
            pub integrator: $crate::wall::Integrator,
            /// Largest force magnitude rendered, N (the two-link device: the desired handle
            /// force).
            pub force_limit: f32,
            $($more)*
        }
    };
}
pub(crate) use renderer_params;

renderer_params! {
    /// What the renderer needs, in the coordinate the wall is rendered in (metres along the wall
    /// normal, for every device). [`crate::params::Params`] carries these fields and the device.
    pub struct RendererParams {}
}

impl Default for RendererParams {
    /// The paper's fig. 9a wall: `b = 35 N·s/m`, `k = 10 kN/m`, `T = 1 ms`, no delay, the
    /// Tustin estimate and the trapezoidal environment (the pair that reproduces eq. (29)).
    fn default() -> Self {
        Self {
            wave_impedance: 35.0,
            delay: 0.0,
            stiffness: 10_000.0,
            wall_damping: 0.0,
            wall_position: 0.0,
            period: 1e-3,
            estimator: Estimator::Tustin,
            integrator: Integrator::Trapezoidal,
            force_limit: 100.0,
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
pub struct RendererState<R: Lane> {
    pub(crate) estimator: EstimatorState<R>,
    pub(crate) device_port: ImpedancePort<R>,
    pub(crate) env_port: AdmittancePort<R>,
    pub(crate) env: WallState<R>,
    pub(crate) line: TransmissionLine<R, MAX_DELAY_SAMPLES>,
    pub(crate) tdpa: TdpaState<R>,
}

/// What a renderer computed in one sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Rendered<R> {
    /// Estimated device velocity, m/s.
    pub velocity: R,
    /// Force on the device `f_d`, N.
    pub force: R,
    /// Forward wave `u_l(n)` (√W); 0 for the conventional wall.
    pub forward_wave: R,
    /// Backward wave `v_l(n)` (√W); 0 for the conventional wall.
    pub backward_wave: R,
    /// Environment position, m.
    pub env_position: R,
    /// Environment force, N.
    pub env_force: R,
}

impl<R: Lane> Rendered<R> {
    /// A method that renders the wall at the measured position `x` itself, with no waves.
    #[inline]
    fn without_waves(x: R, velocity: R, force: R, env_force: R) -> Self {
        Self {
            velocity,
            force,
            forward_wave: R::ZERO,
            backward_wave: R::ZERO,
            env_position: x,
            env_force,
        }
    }
}

impl<R: Real> Renderer<R> {
    /// Validates `p` for `method` and scalar `R`.
    pub fn new(method: Method, p: &RendererParams) -> Result<Self, Error> {
        let period = positive(R::from_f64(p.period as f64), Param::Period)?;
        let wall = Wall::new(
            R::from_f64(p.stiffness as f64),
            R::from_f64(p.wall_damping as f64),
            R::from_f64(p.wall_position as f64),
        )?;
        let impedance = WaveImpedance::new(R::from_f64(p.wave_impedance as f64))?;
        let estimator = VelocityFilter::new(p.estimator, period)?;
        let n = delay_samples(p.delay, p.period)?;
        if n > MAX_DELAY_SAMPLES {
            return Err(Error::DelayTooLong {
                needed: n,
                capacity: MAX_DELAY_SAMPLES,
            });
        }
        Ok(Self {
            method,
            wall,
            impedance,
            estimator,
            env_wall: wall.admittance(p.integrator, period, R::ONE / impedance.b()),
            delay_samples: n,
            tdpa: PassivityController::new(
                period,
                R::from_f64(p.force_limit as f64),
                // The f32 product is the f64 product of the two f32 values, rounded.
                R::from_f64(p.stiffness as f64) * period,
            )?
            .with_observer(if method == Method::TdpaVelocity {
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
}

impl<R: Lane> Renderer<R> {
    /// The renderers of `LANES` scalar runs as the lanes of one (`lane(i)` is run `i`'s, its
    /// constants computed and validated by [`Renderer::new`]); `None` unless every lane has the
    /// same method, delay, estimator kind, integrator and kind of wall.
    pub fn from_lanes(lane: impl Fn(usize) -> Renderer<R::Scalar>) -> Option<Self> {
        Some(Self {
            method: R::uniform(|i| lane(i).method)?,
            wall: Wall::from_lanes(|i| lane(i).wall)?,
            env_wall: AdmittanceWall::from_lanes(|i| lane(i).env_wall)?,
            impedance: WaveImpedance::from_lanes(|i| lane(i).impedance),
            estimator: VelocityFilter::from_lanes(|i| lane(i).estimator)?,
            delay_samples: R::uniform(|i| lane(i).delay_samples)?,
            tdpa: PassivityController::from_lanes(|i| lane(i).tdpa)?,
        })
    }

    /// The rendering method.
    #[inline]
    pub fn method(&self) -> Method {
        self.method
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
    ///
    /// Always inlined on a host, so that a run's step keeps the rendered force in registers
    /// instead of a returned struct on the stack (the loop is latency-bound: every sample
    /// waits for the last force); the MCU build keeps its own choice, one call from the
    /// firmware's sample handler, and its code as it was.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn render(&self, st: &mut RendererState<R>, x: R) -> Rendered<R> {
        let fresh = !st.estimator.primed;
        let velocity = self.estimator.step(&mut st.estimator, x);
        match self.method {
            Method::Conventional => {
                let force = self.wall.force(x, velocity);
                Rendered::without_waves(x, velocity, force, force)
            }
            Method::Tdpa | Method::TdpaVelocity => {
                let env_force = self.wall.force(x, velocity);
                let force = self.tdpa.step(&mut st.tdpa, env_force, velocity, x);
                Rendered::without_waves(x, velocity, force, env_force)
            }
            Method::Wtdr => {
                // A clean start anchors the environment at the measured position.
                if fresh.any() {
                    st.env = WallState {
                        position: R::select(fresh, x, st.env.position),
                        velocity: R::select(fresh, R::ZERO, st.env.velocity),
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
                    forward_wave: u_l,
                    backward_wave: v_l,
                    env_position: st.env.position,
                    env_force,
                }
            }
        }
    }
}

impl<R: Lane> RendererState<R> {
    /// Forget everything: the next sample starts clean.
    pub fn reset(&mut self) {
        self.estimator = EstimatorState::default();
        self.tdpa = TdpaState::default();
        self.reset_waves();
    }

    /// [`RendererState::reset`] in the lanes where `mask` holds; the other lanes go on.
    pub fn reset_where(&mut self, mask: R::Mask) {
        let zero = |x: R| R::select(mask, R::ZERO, x);
        self.estimator = EstimatorState {
            position: zero(self.estimator.position),
            velocity: zero(self.estimator.velocity),
            primed: self.estimator.primed & !mask,
        };
        self.tdpa.reset_where(mask);
        self.device_port.v_prev = zero(self.device_port.v_prev);
        self.env_port.u_prev = zero(self.env_port.u_prev);
        self.env = WallState {
            position: zero(self.env.position),
            velocity: zero(self.env.velocity),
        };
        self.line.clear_where(mask);
    }

    /// Zero the wave variables (ports and the line in flight).
    pub fn reset_waves(&mut self) {
        self.device_port = ImpedancePort::default();
        self.env_port = AdmittancePort::default();
        self.line.clear();
    }

    /// The passivity observer's state (all zero unless the method is TDPA).
    pub fn tdpa(&self) -> TdpaState<R> {
        self.tdpa
    }
}
