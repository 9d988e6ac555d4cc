//! Scene `wall1d`: a 1-DOF device mass pushed by the hand into a virtual wall (figs. 4, 5, 7, 9).
//!
//! Model: `m_d ẍ = f_h − f_d − b_d ẋ` (eq. (10) with physical device damping `b_d`), wall surface
//! at `x = 0`, penetration `x > 0`. The force `f_d` is computed by the `wtdr-core` controller from
//! encoder counts each period `T` and held (zero-order hold) until the next sample; the mass is
//! integrated exactly between samples ([`crate::plant::Zoh`]), so the only approximations are
//! the ones the real interface makes: sampling, the hold, and the encoder's resolution.
//!
//! The hand is a constant force (the paper's `f_h = 3 N`), or a passive hand impedance: a hand
//! mass `m_h` riding on the device, and a spring `k_h` with damper `b_h` to a set point, which
//! the exact integration includes. Stored energy is the plant-side work of DESIGN.md.

use crate::lanes::count_of;
use crate::plant::{PlantEnergy, Zoh};
use crate::scene::{Retune, Scene};
use crate::snapshot::{Snapshot, Wall1dSnapshot};
use wtdr_core::controller::{Config, Device, Method, OneDofParams, Params, Sample, State, Status};
use wtdr_core::{finite, non_negative, positive, Error, Lane, Param};

/// The four ways `wall1d` renders the wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wall1dMethod {
    /// The conventional sampled spring (fig. 5).
    Conventional,
    /// The conventional spring on a device with physical damping `b_d` (Colgate: `b_d > kT/2`).
    Damped,
    /// Wave transformation with delayed reflection (fig. 9).
    Wtdr,
    /// The conventional spring with the time-domain passivity observer/controller.
    Tdpa,
    /// TDPA with Hannaford & Ryu's original velocity observer (a baseline: its observed energy
    /// stays `≥ 0` while the wall stays active).
    TdpaVelocity,
}

impl Wall1dMethod {
    /// Every method, in the order charts list them.
    pub const ALL: [Wall1dMethod; 5] = [
        Wall1dMethod::Conventional,
        Wall1dMethod::Damped,
        Wall1dMethod::Wtdr,
        Wall1dMethod::Tdpa,
        Wall1dMethod::TdpaVelocity,
    ];

    /// Name as the CLI spells it.
    pub const fn name(self) -> &'static str {
        match self {
            Wall1dMethod::Conventional => "conventional",
            Wall1dMethod::Damped => "damped",
            Wall1dMethod::Wtdr => "wtdr",
            Wall1dMethod::Tdpa => "tdpa",
            Wall1dMethod::TdpaVelocity => "tdpa-velocity",
        }
    }

    /// Parses a CLI name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }

    /// The controller method that renders it.
    pub const fn controller_method(self) -> Method {
        match self {
            Wall1dMethod::Conventional | Wall1dMethod::Damped => Method::Conventional,
            Wall1dMethod::Wtdr => Method::Wtdr,
            Wall1dMethod::Tdpa => Method::Tdpa,
            Wall1dMethod::TdpaVelocity => Method::TdpaVelocity,
        }
    }
}

/// What the hand does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Hand {
    /// A constant force, N (positive pushes into the wall).
    Force(f64),
    /// A passive hand: mass (kg) on the device, spring (N/m) and damper (N·s/m) to a set point (m).
    Impedance {
        /// Hand mass moving with the device, kg.
        mass: f64,
        /// Hand damping, N·s/m.
        damping: f64,
        /// Hand stiffness, N/m.
        stiffness: f64,
        /// Where the hand spring is relaxed, m.
        setpoint: f64,
    },
}

impl Hand {
    /// Force the hand applies to the device at position `x` (m) and velocity `xdot` (m/s), N.
    #[inline]
    pub fn force(&self, x: f64, xdot: f64) -> f64 {
        match *self {
            Hand::Force(f) => f,
            Hand::Impedance {
                damping,
                stiffness,
                setpoint,
                ..
            } => stiffness * (setpoint - x) - damping * xdot,
        }
    }

    /// The part of the hand force that does not depend on the state, N: what the plant holds
    /// over a period besides the hand's spring and damper, which its exact map includes.
    #[inline]
    pub fn held_force(&self) -> f64 {
        match *self {
            Hand::Force(f) => f,
            Hand::Impedance {
                stiffness,
                setpoint,
                ..
            } => stiffness * setpoint,
        }
    }

    /// Mass the hand adds to the device, kg.
    pub fn mass(&self) -> f64 {
        match *self {
            Hand::Force(_) => 0.0,
            Hand::Impedance { mass, .. } => mass,
        }
    }

    /// Damping the hand adds to the device, N·s/m.
    pub fn damping(&self) -> f64 {
        match *self {
            Hand::Force(_) => 0.0,
            Hand::Impedance { damping, .. } => damping,
        }
    }

    /// Stiffness of the hand's spring, N/m.
    pub fn stiffness(&self) -> f64 {
        match *self {
            Hand::Force(_) => 0.0,
            Hand::Impedance { stiffness, .. } => stiffness,
        }
    }

    /// Work the hand does on the device from `x0` to `x` (m), J.
    pub fn work(&self, x0: f64, x: f64) -> f64 {
        self.work_lanes(x0, x)
    }

    /// [`Hand::work`] in lanes.
    #[inline(always)]
    pub fn work_lanes<R: Lane<Scalar = f64>>(&self, x0: R, x: R) -> R {
        match *self {
            Hand::Force(f) => R::splat(f) * (x - x0),
            Hand::Impedance {
                stiffness,
                setpoint,
                ..
            } => {
                let (a, b) = (x0 - R::splat(setpoint), x - R::splat(setpoint));
                R::HALF * R::splat(stiffness) * (a * a - b * b)
            }
        }
    }

    /// The exact one-period map of the device of mass `mass` (kg) and damping `damping`
    /// (N·s/m) with this hand on it.
    pub fn plant(&self, mass: f64, damping: f64, period: f64) -> Zoh {
        Zoh::new(
            mass + self.mass(),
            damping + self.damping(),
            self.stiffness(),
            period,
        )
    }

    /// Same kind of hand (constant force or impedance).
    fn same_kind(&self, other: &Hand) -> bool {
        core::mem::discriminant(self) == core::mem::discriminant(other)
    }
}

/// Parameters of `wall1d`. `Default` is the paper's fig. 9a scene (DESIGN.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall1dParams {
    /// Rendering method.
    pub method: Wall1dMethod,
    /// Controller parameters (its `method` field is set from [`Wall1dParams::method`]).
    pub controller: Params,
    /// Device mass `m_d`, kg.
    pub mass: f64,
    /// Physical device damping `b_d`, N·s/m (inside the exact integration).
    pub device_damping: f64,
    /// The hand.
    pub hand: Hand,
    /// Initial position, m.
    pub x0: f64,
    /// Initial velocity, m/s.
    pub xdot0: f64,
}

/// Finest encoder the controller accepts over the scene's ±[`POSITION_LIMIT`]: its counts must
/// stay exact in `f32` (2^24). 6.25 nm, far below the motions of the paper's scenes.
pub const FINE_COUNTS_PER_METRE: f32 = 1.6e8;

/// Position range of the scene, m: beyond it the controller faults (a diverged run).
pub const POSITION_LIMIT: f32 = 0.1;

/// Device damping the `damped` method uses when none is given: 1.2 × Colgate's `kT/2` at the
/// default scene, N·s/m.
pub const DEFAULT_DAMPED_DAMPING: f64 = 6.0;

impl Default for Wall1dParams {
    fn default() -> Self {
        Self {
            method: Wall1dMethod::Wtdr,
            controller: Params {
                device: Device::OneDof(OneDofParams {
                    counts_per_metre: FINE_COUNTS_PER_METRE,
                    position_limit: POSITION_LIMIT,
                }),
                ..Params::default()
            },
            mass: 1.0,
            device_damping: 0.0,
            hand: Hand::Force(3.0),
            x0: 0.0,
            xdot0: 0.0,
        }
    }
}

impl Wall1dParams {
    /// The paper's scene for `method` (figs. 5 and 9a), `damped` with [`DEFAULT_DAMPED_DAMPING`].
    pub fn paper(method: Wall1dMethod) -> Self {
        let mut p = Self {
            method,
            ..Self::default()
        };
        if method == Wall1dMethod::Damped {
            p.device_damping = DEFAULT_DAMPED_DAMPING;
        }
        p
    }

    /// Encoder counts per metre of the controller's 1-DOF device (NaN for another device, which
    /// [`Wall1d::new`] refuses).
    pub fn counts_per_metre(&self) -> f32 {
        match self.controller.device {
            Device::OneDof(d) => d.counts_per_metre,
            Device::TwoLink(_) => f32::NAN,
        }
    }

    /// Position limit of the controller's 1-DOF device, m (NaN for another device).
    pub fn position_limit(&self) -> f32 {
        match self.controller.device {
            Device::OneDof(d) => d.position_limit,
            Device::TwoLink(_) => f32::NAN,
        }
    }

    /// The steady penetration a perfect spring would show, `f_h / k` (m); for the impedance
    /// hand, where the hand spring and the wall spring balance.
    pub fn ideal_penetration(&self) -> f64 {
        let k = self.controller.stiffness as f64;
        match self.hand {
            Hand::Force(f) => f / k,
            Hand::Impedance {
                stiffness,
                setpoint,
                ..
            } => stiffness * setpoint / (stiffness + k),
        }
    }
}

/// One sample's plant-side result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOut {
    /// Exact position at the sample, m.
    pub x: f64,
    /// Exact velocity at the sample, m/s.
    pub xdot: f64,
    /// Force held over the next period, N.
    pub f: f64,
    /// Plant-side stored energy up to the sample, J.
    pub energy: f64,
    /// Controller status of the sample.
    pub status: Status,
    /// Force of the hand at the sample, N.
    pub hand: f64,
}

/// The plant of `wall1d` without its controller: the device mass with the hand on it, its
/// encoder, and the plant-side energy. [`Wall1dPlant::read`] gives the controller's sample,
/// [`Wall1dPlant::apply`] holds the controller's force for one period. [`Wall1d`] is this plant
/// with the scene's own controller in between; a processor-in-the-loop run puts another one
/// there.
#[derive(Clone, Debug)]
pub struct Wall1dPlant {
    /// Exact one-period map of the device with the hand's mass, damper and spring.
    zoh: Zoh,
    /// The hand acting now.
    hand: Hand,
    counts_per_unit: f64,
    x: f64,
    xdot: f64,
    energy: PlantEnergy,
}

/// What [`Wall1dPlant::read`] shows the controller, with the exact state it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall1dReading {
    /// The controller's input: encoder counts and the hand channel (`f32`).
    pub sample: Sample,
    /// Exact position, m.
    pub x: f64,
    /// Exact velocity, m/s.
    pub xdot: f64,
    /// Force of the hand, N.
    pub hand: f64,
}

impl Wall1dPlant {
    /// The plant of validated parameters `p` (see [`Wall1d::new`]), at its initial state.
    fn of(p: &Wall1dParams) -> Self {
        Self {
            zoh: p
                .hand
                .plant(p.mass, p.device_damping, p.controller.period as f64),
            hand: p.hand,
            counts_per_unit: p.counts_per_metre() as f64,
            x: p.x0,
            xdot: p.xdot0,
            energy: PlantEnergy::default(),
        }
    }

    /// Validates `p` exactly as [`Wall1d::new`] does and returns the plant at its initial state
    /// with the controller method and parameters it is rendered with.
    pub fn new(p: &Wall1dParams) -> Result<(Self, Method, Params), Error> {
        let (config, plant) = Wall1d::parts(p)?;
        Ok((plant, config.method(), p.controller))
    }

    /// Encoder reading of position `x`: rounded to the nearest count ([`encoder_counts`]); a
    /// non-finite position reads as a count beyond every position limit, which the controller
    /// refuses as out of range.
    #[inline]
    pub fn counts(&self, x: f64) -> i32 {
        encoder_counts(x, self.counts_per_unit)
    }

    /// What the controller is sent now.
    #[inline]
    pub fn read(&self) -> Wall1dReading {
        let (x, xdot) = (self.x, self.xdot);
        let hand = self.hand.force(x, xdot);
        Wall1dReading {
            sample: Sample {
                counts: [self.counts(x), 0],
                hand: [hand as f32, 0.0],
            },
            x,
            xdot,
            hand,
        }
    }

    /// Holds `force` (N, positive pushes out of the wall) for one period: the exact map of the
    /// device and the hand, and the work of the force on the exact position.
    #[inline]
    pub fn apply(&mut self, force: f64) {
        let (x, xdot) = (self.x, self.xdot);
        let (x1, xdot1) = self.zoh.advance(x, xdot, self.hand.held_force() - force);
        self.energy.add(force, x1 - x);
        self.x = x1;
        self.xdot = xdot1;
    }

    /// Exact position, m.
    pub fn position(&self) -> f64 {
        self.x
    }

    /// Exact velocity, m/s.
    pub fn velocity(&self) -> f64 {
        self.xdot
    }

    /// Plant-side stored energy up to now, J (DESIGN.md, "Energy, defined once").
    pub fn energy(&self) -> f64 {
        self.energy.value()
    }

    /// The hand acting now.
    pub fn hand(&self) -> &Hand {
        &self.hand
    }

    /// The exact map of the device (and hand) over one period.
    pub fn zoh(&self) -> &Zoh {
        &self.zoh
    }
}

/// Encoder reading of position `x` (m) with `counts_per_unit` counts per metre: rounded to the
/// nearest count; a non-finite position reads as a count beyond every position limit (NaN as
/// the largest), which the controller refuses as out of range.
#[inline]
pub fn encoder_counts(x: f64, counts_per_unit: f64) -> i32 {
    count_of(encoder_scaled(x, counts_per_unit))
}

/// `x·counts_per_unit` moved just under half a count away from zero: truncated toward zero
/// ([`count_of`]; [`crate::lanes::counts`] in lanes), it is the nearest count, ties away from
/// zero, as `f64::round` gives it without its library call on baseline x86-64. The one form of
/// the encoder's rounding, for a scalar run and for the lanes of a batched one.
///
/// The offset is the largest `f64` below ½, not ½: at `c = ±(½ − 2⁻⁵⁴)`, `c + ½ = 1 − 2⁻⁵⁴`
/// lies halfway between two `f64`s and rounds to even, 1, where the nearest count is 0. With
/// the offset below ½ that sum rounds below 1, and an exact tie `k + ½` still reaches `k + 1`
/// (`k + 1 − 2⁻⁵⁴` rounds to `k + 1` for every whole `k ≥ 0`).
#[inline(always)]
pub fn encoder_scaled<R: Lane<Scalar = f64>>(x: R, counts_per_unit: R) -> R {
    const JUST_UNDER_HALF: f64 = 0.499_999_999_999_999_94;
    let c = x * counts_per_unit;
    c + R::splat(JUST_UNDER_HALF).copysign(c)
}

/// The running scene: [`Wall1dPlant`] driven by the `wtdr-core` controller.
#[derive(Clone, Debug)]
pub struct Wall1d {
    params: Wall1dParams,
    config: Config,
    state: State,
    plant: Wall1dPlant,
    /// The set point (impedance hand) or force (constant-force hand) set on the scene.
    hand_input: Option<f64>,
    /// Samples run so far (the next sample's index).
    sample: u64,
    /// `T` of the time column `n·T` ([`crate::table::f32_decimal`] of the period).
    time_step: f64,
    last: Option<StepOut>,
}

impl Wall1d {
    /// Validates `params` and builds the scene at its initial state.
    pub fn new(params: &Wall1dParams) -> Result<Self, Error> {
        let p = *params;
        let (config, plant) = Self::parts(&p)?;
        let state = config.new_state();
        Ok(Self {
            params: p,
            config,
            state,
            plant,
            hand_input: None,
            sample: 0,
            time_step: crate::table::f32_decimal(p.controller.period),
            last: None,
        })
    }

    /// Validates `params` as [`Wall1d::new`] does and builds the scene's controller and plant
    /// only: what a batched sweep puts in a lane, without a run's state and bookkeeping.
    pub fn parts(params: &Wall1dParams) -> Result<(Config, Wall1dPlant), Error> {
        let p = *params;
        positive(p.mass, Param::Mass)?;
        non_negative(p.device_damping, Param::Damping)?;
        finite(p.x0, Param::InitialPosition)?;
        finite(p.xdot0, Param::InitialVelocity)?;
        if p.controller.device.is_two_link() {
            // The scene is the 1-DOF device: its plant is one mass.
            return Err(Error::OutOfRange(Param::CountsPerMetre));
        }
        let config = Config::new(p.method.controller_method(), &p.controller)?;
        match p.hand {
            Hand::Force(f) => {
                finite(f, Param::HandForce)?;
            }
            Hand::Impedance {
                mass,
                damping,
                stiffness,
                setpoint,
            } => {
                non_negative(mass, Param::HandMass)?;
                non_negative(damping, Param::HandDamping)?;
                non_negative(stiffness, Param::HandStiffness)?;
                finite(setpoint, Param::HandSetPoint)?;
            }
        }
        Ok((config, Wall1dPlant::of(&p)))
    }

    /// Retunes the running scene to `params`. Where the controller's state survives the new
    /// configuration (the same method, delay, period, estimator, integrator, encoder and device,
    /// and the same kind of hand: e.g. a new `b`, `k`, wall damping, mass or hand impedance) the
    /// run goes on from its current state ([`Retune::Live`]; the core itself zeroes the waves on
    /// a change of `b`). Otherwise the scene restarts from its initial state under the new
    /// parameters ([`Retune::Reset`]). Refused parameters leave the scene as it was.
    pub fn set_params(&mut self, params: &Wall1dParams) -> Result<Retune, Error> {
        let fresh = Wall1d::new(params)?;
        let (a, b) = (&self.params.controller, &fresh.params.controller);
        let live = self.params.method == fresh.params.method
            && a.delay == b.delay
            && a.period == b.period
            && a.estimator == b.estimator
            && a.integrator == b.integrator
            && a.device == b.device
            && self.params.hand.same_kind(&fresh.params.hand);
        let input = self.hand_input;
        if live {
            self.params = fresh.params;
            self.config = fresh.config;
            self.plant.zoh = fresh.plant.zoh;
        } else {
            let same_hand = self.params.hand.same_kind(&fresh.params.hand);
            *self = fresh;
            if !same_hand {
                return Ok(Retune::Reset);
            }
        }
        self.hand_input = input;
        self.plant.hand = with_input(self.params.hand, input);
        Ok(if live { Retune::Live } else { Retune::Reset })
    }

    /// Moves the set point of the impedance hand to `target` (m), e.g. from a mouse; `None`
    /// returns to the set point of the parameters. Refused for a constant-force hand and for a
    /// non-finite set point.
    pub fn set_hand_target(&mut self, target: Option<f64>) -> Result<(), Error> {
        if !matches!(self.params.hand, Hand::Impedance { .. }) {
            return Err(Error::OutOfRange(Param::HandSetPoint));
        }
        self.set_hand_input(target, Param::HandSetPoint)
    }

    /// Sets the constant hand force to `force` (N); `None` returns to the force of the
    /// parameters. Refused for an impedance hand and for a non-finite force.
    pub fn set_hand_force(&mut self, force: Option<f64>) -> Result<(), Error> {
        if !matches!(self.params.hand, Hand::Force(_)) {
            return Err(Error::OutOfRange(Param::HandForce));
        }
        self.set_hand_input(force, Param::HandForce)
    }

    fn set_hand_input(&mut self, input: Option<f64>, name: Param) -> Result<(), Error> {
        if let Some(x) = input {
            finite(x, name)?;
        }
        self.hand_input = input;
        self.plant.hand = with_input(self.params.hand, input);
        Ok(())
    }

    /// The validated controller configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The plant (device, hand, encoder, energy) in its present state.
    pub fn plant(&self) -> &Wall1dPlant {
        &self.plant
    }

    /// The hand acting now (the parameters' hand with any set point or force set on the scene).
    pub fn hand(&self) -> &Hand {
        &self.plant.hand
    }

    /// Exact device position now (the state the next sample reads), m.
    pub fn position(&self) -> f64 {
        self.plant.x
    }

    /// Exact device velocity now, m/s.
    pub fn velocity(&self) -> f64 {
        self.plant.xdot
    }

    /// The validated parameters.
    pub fn params(&self) -> &Wall1dParams {
        &self.params
    }

    /// The controller state (telemetry, passivity observer).
    pub fn controller_state(&self) -> &State {
        &self.state
    }

    /// Encoder reading of position `x` ([`Wall1dPlant::counts`]).
    #[inline]
    pub fn counts(&self, x: f64) -> i32 {
        self.plant.counts(x)
    }

    /// One sample: encoder -> controller -> held force -> exact plant over one period.
    /// Returns the state at the sample and the force held after it.
    #[inline]
    pub fn step_sample(&mut self) -> StepOut {
        let reading = self.plant.read();
        let cmd = self.config.step(&mut self.state, &reading.sample);
        let out = StepOut {
            x: reading.x,
            xdot: reading.xdot,
            f: cmd.output[0] as f64,
            energy: self.plant.energy(),
            status: cmd.status,
            hand: reading.hand,
        };
        self.plant.apply(out.f);
        self.sample += 1;
        self.last = Some(out);
        out
    }
}

/// `hand` with its set point (impedance) or force (constant) replaced by `input` when given.
fn with_input(hand: Hand, input: Option<f64>) -> Hand {
    match (hand, input) {
        (Hand::Force(_), Some(f)) => Hand::Force(f),
        (
            Hand::Impedance {
                mass,
                damping,
                stiffness,
                ..
            },
            Some(setpoint),
        ) => Hand::Impedance {
            mass,
            damping,
            stiffness,
            setpoint,
        },
        (h, None) => h,
    }
}

/// Column names of `wall1d`, after `t`.
pub const COLUMNS: [&str; 14] = [
    "x",
    "xdot",
    "f",
    "u",
    "v",
    "energy",
    "x_env",
    "f_env",
    "xdot_est",
    "f_hand",
    "controller_energy",
    "tdpa_energy",
    "tdpa_damping",
    "status",
];

/// The columns of [`COLUMNS`] that hold the controller's `f32` values (its force, waves,
/// environment, estimate and passivity observer), written at `f32` precision.
pub const F32_COLUMNS: [&str; 8] = [
    "f",
    "u",
    "v",
    "x_env",
    "f_env",
    "xdot_est",
    "tdpa_energy",
    "tdpa_damping",
];

impl Scene for Wall1d {
    fn name(&self) -> &'static str {
        "wall1d"
    }

    fn model(&self) -> String {
        let p = &self.params;
        let c = &p.controller;
        let hand = match p.hand {
            Hand::Force(f) => format!("constant hand force {f} N"),
            Hand::Impedance {
                mass,
                damping,
                stiffness,
                setpoint,
            } => format!(
                "passive hand: {mass} kg, {damping} N·s/m, {stiffness} N/m to set point {setpoint} m"
            ),
        };
        format!(
            "wall1d, {} (b = {} N·s/m, T_d = {} s, {} velocity), m_d = {} kg, b_d = {} N·s/m, k = {} N/m, \
             T = {} s; {hand}; wall at x = {} m; encoder {} counts/m; \
             exact zero-order-hold integration between samples; energy = sum f_d dx on the exact position.",
            p.method.name(),
            c.wave_impedance,
            c.delay,
            c.estimator.name(),
            p.mass,
            p.device_damping,
            c.stiffness,
            c.period,
            c.wall_position,
            p.counts_per_metre()
        )
    }

    fn period(&self) -> f64 {
        self.params.controller.period as f64
    }

    fn columns(&self) -> Vec<&'static str> {
        COLUMNS.to_vec()
    }

    fn f32_columns(&self) -> &'static [&'static str] {
        &F32_COLUMNS
    }

    /// `n·T`, with `T` the decimal the `f32` period stands for ([`crate::table::f32_decimal`]):
    /// the times read as the period was given (0.001, 0.002, ...).
    fn time(&self) -> f64 {
        self.sample as f64 * self.time_step
    }

    fn step(&mut self, row: &mut [f64]) {
        let out = self.step_sample();
        let tel = self.state.telemetry();
        let tdpa = self.state.tdpa();
        let vals = [
            out.x,
            out.xdot,
            out.f,
            tel.forward_wave as f64,
            tel.backward_wave as f64,
            out.energy,
            tel.env_position as f64,
            tel.env_force as f64,
            tel.velocity as f64,
            out.hand,
            f64::from(tel.energy),
            tdpa.energy as f64,
            tdpa.damping as f64,
            out.status.0 as f64,
        ];
        for (r, value) in row.iter_mut().zip(vals) {
            *r = value;
        }
    }

    fn reset(&mut self) {
        self.state = self.config.new_state();
        self.plant.x = self.params.x0;
        self.plant.xdot = self.params.xdot0;
        self.plant.energy = PlantEnergy::default();
        self.sample = 0;
        self.last = None;
    }

    fn snapshot(&self) -> Snapshot {
        let Some(o) = self.last else {
            let r = self.plant.read();
            return Snapshot::Wall1d(Wall1dSnapshot {
                t: 0.0,
                x: r.x,
                xdot: r.xdot,
                f_hand: r.hand,
                ..Wall1dSnapshot::default()
            });
        };
        let tel = self.state.telemetry();
        Snapshot::Wall1d(Wall1dSnapshot {
            t: (self.sample - 1) as f64 * self.time_step,
            x: o.x,
            x_env: tel.env_position as f64,
            xdot: o.xdot,
            xdot_est: tel.velocity as f64,
            f: o.f,
            f_hand: o.hand,
            u: tel.forward_wave as f64,
            v: tel.backward_wave as f64,
            energy: o.energy,
            status: o.status,
        })
    }
}
