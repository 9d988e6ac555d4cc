//! Argument types of the `wtdr` subcommands and their conversions into the simulator's and the
//! core's parameters, in one leaf module: every `cli_*` module takes its shared options from
//! here and from nowhere else, so no subcommand imports another.

use clap::{Args, ValueEnum};
use device_sim::wall1d::{Hand, Wall1d, Wall1dMethod, Wall1dParams, DEFAULT_DAMPED_DAMPING};
use device_sim::wall_follow::{WallFollow, WallFollowParams};
use wtdr_core::controller::{Device, Method, OneDofParams, Params};
use wtdr_core::two_link::Anchor;
use wtdr_core::velocity::Estimator;
use wtdr_core::wall::Integrator;
use wtdr_core::Param;

/// A virtual wall of stiffness k sampled at period T: the options `wtdr band` and the scenes
/// share. The period is given as `-T/--period` or as a rate, `--rate` (one or the other).
#[derive(Args, Debug, Clone, Copy)]
pub struct SampledWall {
    /// Wall stiffness k, N/m.
    #[arg(
        long,
        short = 'k',
        default_value_t = 10_000.0,
        allow_negative_numbers = true
    )]
    pub stiffness: f64,
    /// Sample period T, s (or --rate).
    #[arg(
        long,
        short = 'T',
        default_value_t = 1e-3,
        allow_negative_numbers = true,
        conflicts_with = "rate"
    )]
    period: f64,
    /// Sample rate 1/T, Hz: the period given as a rate (instead of -T/--period).
    #[arg(long, value_name = "HZ", value_parser = parse_rate, allow_negative_numbers = true)]
    rate: Option<f64>,
}

impl SampledWall {
    /// The sample period T, s: `-T/--period`, or `1/--rate`.
    pub fn period(&self) -> f64 {
        self.rate.map_or(self.period, |r| 1.0 / r)
    }
}

/// `--rate HZ`: a finite frequency > 0 whose period 1/HZ is finite too.
fn parse_rate(s: &str) -> Result<f64, String> {
    let r: f64 = s.trim().parse().map_err(|e| format!("'{s}': {e}"))?;
    if !(r.is_finite() && r > 0.0 && (1.0 / r).is_finite()) {
        return Err(format!(
            "a sample rate must be finite and > 0 Hz, with a finite period 1/rate; got {s}"
        ));
    }
    Ok(r)
}

/// Velocity estimator, as the CLI names it.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Velocity {
    /// Tustin (bilinear) differentiator: reproduces eq. (29) with the trapezoidal wall.
    Tustin,
    /// Backward difference.
    Backward,
    /// Backward difference through a first-order low-pass (see --cutoff).
    Filtered,
}

impl Velocity {
    /// The estimator, with `cutoff` (Hz) for the filtered one.
    pub fn estimator(self, cutoff: f32) -> Estimator {
        match self {
            Velocity::Tustin => Estimator::Tustin,
            Velocity::Backward => Estimator::Backward,
            Velocity::Filtered => Estimator::Filtered { cutoff_hz: cutoff },
        }
    }
}

/// Rendering method on the device (the firmware renders these two), as the CLI names it.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum LinkMethod {
    /// The conventional sampled spring.
    Conventional,
    /// Wave transformation with delayed reflection.
    Wtdr,
}

impl LinkMethod {
    /// The controller method.
    pub fn method(self) -> Method {
        match self {
            LinkMethod::Conventional => Method::Conventional,
            LinkMethod::Wtdr => Method::Wtdr,
        }
    }
}

/// Wall integrator, as the CLI names it.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum WallIntegrator {
    /// Trapezoidal (eq. 23, corrected).
    Trapezoidal,
    /// Backward Euler.
    BackwardEuler,
}

impl WallIntegrator {
    /// The integrator.
    pub fn integrator(self) -> Integrator {
        match self {
            WallIntegrator::Trapezoidal => Integrator::Trapezoidal,
            WallIntegrator::BackwardEuler => Integrator::BackwardEuler,
        }
    }
}

/// Help heading of the options every scene reads (method, b, k, T, the wall's damping).
pub const SHARED_HEADING: &str = "Scene options (wall1d and wall_follow)";
/// Help heading of the options only `wall1d` reads.
pub const WALL1D_HEADING: &str = "wall1d options";
/// Help heading of the options only `wall_follow` reads.
pub const WALL_FOLLOW_HEADING: &str = "wall_follow options";

/// A scene, as `wtdr scene` and `wtdr pil` name it (their first argument).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SceneName {
    /// 1-DOF mass pushed into a virtual wall (figs. 5, 9).
    Wall1d,
    /// Two-link brake device following a wall (figs. 12, 14).
    #[value(name = "wall_follow")]
    WallFollow,
}

impl SceneName {
    /// The name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            SceneName::Wall1d => "wall1d",
            SceneName::WallFollow => "wall_follow",
        }
    }
}

/// Rendering method of `wall1d`, as the CLI names it.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MethodArg {
    /// The conventional sampled spring (fig. 5).
    Conventional,
    /// The conventional spring on a device with physical damping (--damping).
    Damped,
    /// Wave transformation with delayed reflection (fig. 9).
    Wtdr,
    /// The conventional spring with the time-domain passivity observer/controller.
    Tdpa,
    /// TDPA with Hannaford & Ryu's original velocity observer (baseline).
    TdpaVelocity,
}

impl MethodArg {
    /// The scene's method.
    pub fn method(self) -> Wall1dMethod {
        match self {
            MethodArg::Conventional => Wall1dMethod::Conventional,
            MethodArg::Damped => Wall1dMethod::Damped,
            MethodArg::Wtdr => Wall1dMethod::Wtdr,
            MethodArg::Tdpa => Wall1dMethod::Tdpa,
            MethodArg::TdpaVelocity => Wall1dMethod::TdpaVelocity,
        }
    }
}

/// Parameters of the `wall1d` scene (defaults: the paper's fig. 9a).
#[derive(Args, Debug, Clone)]
pub struct Wall1dArgs {
    /// Rendering method.
    #[arg(long, value_enum, default_value = "wtdr")]
    pub method: MethodArg,
    /// Wave impedance b, N·s/m (wtdr).
    #[arg(
        long,
        short = 'b',
        default_value_t = 35.0,
        allow_negative_numbers = true
    )]
    pub impedance: f64,
    /// Transmission delay T_d, s, a whole number of periods (wtdr).
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub delay: f64,
    /// Device mass m_d, kg.
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub mass: f64,
    /// Physical device damping b_d, N·s/m (default: 0, or 6 for --method damped).
    #[arg(help_heading = WALL1D_HEADING, long, allow_negative_numbers = true)]
    pub damping: Option<f64>,
    /// The wall's stiffness and sample period.
    #[command(flatten)]
    pub wall: SampledWall,
    /// Virtual wall damping B, N·s/m.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub wall_damping: f64,
    /// Velocity estimator.
    #[arg(help_heading = WALL1D_HEADING, long, value_enum, default_value = "tustin")]
    pub velocity: Velocity,
    /// Cut-off of the filtered estimator, Hz.
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub cutoff: f32,
    /// Environment integrator (wtdr).
    #[arg(help_heading = WALL1D_HEADING, long, value_enum, default_value = "trapezoidal")]
    pub integrator: WallIntegrator,
    /// Encoder resolution, counts per metre (the finest the controller takes over the
    /// ±--position-limit range is 2^24 / limit).
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 1.6e8, allow_negative_numbers = true)]
    pub counts_per_metre: f64,
    /// Position range, m: beyond it the controller faults.
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub position_limit: f64,
    /// Force limit of the controller, N.
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub force_limit: f64,
    /// Constant hand force, N (positive pushes into the wall).
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub hand_force: f64,
    /// Passive hand instead of a constant force: hand spring stiffness, N/m.
    #[arg(help_heading = WALL1D_HEADING, long, allow_negative_numbers = true)]
    pub hand_stiffness: Option<f64>,
    /// Passive hand: damping, N·s/m.
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub hand_damping: f64,
    /// Passive hand: mass moving with the device, kg.
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub hand_mass: f64,
    /// Passive hand: set point of the hand spring, m (default: where it pushes with --hand-force at x = 0).
    #[arg(help_heading = WALL1D_HEADING, long, allow_negative_numbers = true)]
    pub hand_setpoint: Option<f64>,
    /// Initial position, m (the wall surface is at 0).
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub x0: f64,
    /// Initial velocity, m/s.
    #[arg(help_heading = WALL1D_HEADING, long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub xdot0: f64,
}

/// `x` as the controller's `f32`, or an error naming the parameter if it does not fit.
pub(crate) fn to_f32(x: f64, name: &str) -> Result<f32, String> {
    let y = x as f32;
    if x.is_finite() && !y.is_finite() {
        return Err(format!("{name} = {x} does not fit the controller's f32"));
    }
    Ok(y)
}

/// A filtered estimate's cut-off `cutoff` (Hz, given by `cutoff_flag`) must be finite and > 0,
/// and, sampled at `period` (s), below the Nyquist frequency: `f_c·T < 1/2`. Checked here as the
/// core checks it (in the controller's `f32`), because the core's error names "filter cut-off"
/// alone: not which of the cut-offs, nor the period when the period is what is wrong (`-T 1e30`).
pub(crate) fn check_cutoff(cutoff: f32, cutoff_flag: &str, period: f64) -> Result<(), String> {
    let (fc, t) = (cutoff as f64, period as f32 as f64);
    if !(fc.is_finite() && fc > 0.0) {
        return Err(format!(
            "{cutoff_flag} must be a finite frequency > 0 Hz, got {cutoff}"
        ));
    }
    if t.is_finite() && t > 0.0 && fc * t >= 0.5 {
        return Err(format!(
            "-T/--period = {} s puts the Nyquist frequency 1/(2T) = {} Hz at or below \
             {cutoff_flag} = {cutoff} Hz: a filtered velocity estimate needs its cut-off below it \
             (shorten the period or lower the cut-off)",
            readable(period),
            readable(0.5 / period)
        ));
    }
    Ok(())
}

/// `x` as `{}` writes it, or in scientific notation when that would be a long row of digits.
fn readable(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// The parameter a configuration error names.
fn param_of(e: &wtdr_core::Error) -> Option<Param> {
    use wtdr_core::Error as E;
    match *e {
        E::NonFinite(p) | E::NonPositive(p) | E::Negative(p) | E::OutOfRange(p) => Some(p),
        _ => None,
    }
}

impl Wall1dArgs {
    /// The scene parameters; the scene validates them (see [`Wall1d::new`]).
    pub fn params(&self) -> Result<Wall1dParams, String> {
        let method = self.method.method();
        let base = Wall1dParams::paper(method);
        let hand = match self.hand_stiffness {
            None => Hand::Force(self.hand_force),
            Some(ks) => Hand::Impedance {
                mass: self.hand_mass,
                damping: self.hand_damping,
                stiffness: ks,
                setpoint: self.hand_setpoint.unwrap_or(if ks > 0.0 {
                    self.hand_force / ks
                } else {
                    0.0
                }),
            },
        };
        // The controller takes counts exactly in f32 (2^24) over the whole position range; the
        // product is what is wrong, so the message names both factors.
        let range_counts = self.counts_per_metre * self.position_limit;
        if range_counts.is_finite() && range_counts > 16_777_216.0 {
            return Err(format!(
                "--counts-per-metre {} over --position-limit {} m is {range_counts:e} counts, \
                 more than the 2^24 = 16777216 the controller's f32 holds exactly",
                self.counts_per_metre, self.position_limit
            ));
        }
        if matches!(self.velocity, Velocity::Filtered) {
            check_cutoff(self.cutoff, "--cutoff", self.wall.period())?;
        }
        let p = Wall1dParams {
            method,
            controller: Params {
                wave_impedance: to_f32(self.impedance, "impedance b")?,
                delay: to_f32(self.delay, "delay")?,
                stiffness: to_f32(self.wall.stiffness, "stiffness k")?,
                wall_damping: to_f32(self.wall_damping, "wall damping")?,
                period: to_f32(self.wall.period(), "period T")?,
                estimator: self.velocity.estimator(self.cutoff),
                integrator: self.integrator.integrator(),
                force_limit: to_f32(self.force_limit, "force limit")?,
                device: Device::OneDof(OneDofParams {
                    counts_per_metre: to_f32(self.counts_per_metre, "counts per metre")?,
                    position_limit: to_f32(self.position_limit, "position limit")?,
                }),
                ..base.controller
            },
            mass: self.mass,
            device_damping: self.damping.unwrap_or(if method == Wall1dMethod::Damped {
                DEFAULT_DAMPED_DAMPING
            } else {
                0.0
            }),
            hand,
            x0: self.x0,
            xdot0: self.xdot0,
        };
        Wall1d::new(&p).map_err(|e| e.to_string())?;
        Ok(p)
    }
}

/// Anchoring of the WTDR environment, as the CLI names it.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum AnchorArg {
    /// No anchor: the environment only follows the wave (drifts; free space rings).
    None,
    /// Put at the measured position (waves at free motion, no force) whenever outside the wall.
    FreeSpace,
    /// As free-space, but only once the environment has left the wall too.
    Released,
}

/// Options of `wall_follow` (defaults: `WallFollowParams::default()`).
#[derive(Args, Debug, Clone)]
#[command(next_help_heading = WALL_FOLLOW_HEADING)]
pub struct WallFollowArgs {
    /// Velocity estimate along the wall normal (the wall and WTDR see it).
    #[arg(long, value_enum, default_value = "filtered")]
    pub normal_velocity: Velocity,
    /// Cut-off of the filtered normal-velocity estimate, Hz.
    #[arg(long, default_value_t = 300.0, allow_negative_numbers = true)]
    pub normal_cutoff: f32,
    /// Cut-off of the filtered brake-shaft speed estimate (stick-slip), Hz.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub shaft_cutoff: f32,
    /// Time constant of the brake torque, s.
    #[arg(long, default_value_t = 10e-3, allow_negative_numbers = true)]
    pub brake_lag: f64,
    /// Largest brake torque, N·m.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub brake_torque: f64,
    /// Force with which the hand presses into the wall, N.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub press_force: f64,
    /// Stiffness of the hand toward its moving target, N/m.
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    pub grip_stiffness: f64,
    /// Damping of the hand, N·s/m.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub grip_damping: f64,
    /// Speed of the hand along +x, m/s.
    #[arg(long, default_value_t = 0.04, allow_negative_numbers = true)]
    pub hand_speed: f64,
    /// Time at which the hand lets go of the wall, s (default: never).
    #[arg(long, allow_negative_numbers = true)]
    pub release_time: Option<f64>,
    /// Encoder counts per brake-shaft revolution.
    #[arg(long, default_value_t = 10_000.0, allow_negative_numbers = true)]
    pub counts_per_rev: f64,
    /// Factor on every mass and inertia of the arm.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub mass_scale: f64,
    /// Anchoring of the WTDR environment.
    #[arg(long, value_enum, default_value = "free-space")]
    pub anchor: AnchorArg,
    /// Integration steps per sample period.
    #[arg(long, default_value_t = 20)]
    pub substeps: usize,
    /// The controller does not read the hand force.
    #[arg(long)]
    pub no_hand_sensor: bool,
}

impl WallFollowArgs {
    /// The scene parameters; `WallFollow::new` validates them.
    pub fn params(&self, shared: &Wall1dArgs, duration: f64) -> Result<WallFollowParams, String> {
        let method = match shared.method {
            MethodArg::Conventional => Method::Conventional,
            MethodArg::Wtdr => Method::Wtdr,
            other => {
                return Err(format!(
                    "wall_follow renders with --method conventional or wtdr, not {}",
                    other.method().name()
                ))
            }
        };
        if !(self.mass_scale.is_finite() && self.mass_scale > 0.0) {
            return Err(format!("--mass-scale must be > 0, got {}", self.mass_scale));
        }
        if matches!(self.normal_velocity, Velocity::Filtered) {
            check_cutoff(self.normal_cutoff, "--normal-cutoff", shared.wall.period())?;
        }
        check_cutoff(self.shaft_cutoff, "--shaft-cutoff", shared.wall.period())?;
        let d = WallFollowParams::default();
        let s = self.mass_scale;
        let p = WallFollowParams {
            method,
            wave_impedance: shared.impedance,
            stiffness: shared.wall.stiffness,
            wall_damping: shared.wall_damping,
            period: shared.wall.period(),
            duration,
            link_mass: [d.link_mass[0] * s, d.link_mass[1] * s],
            handle_mass: d.handle_mass * s,
            rotor_inertia: d.rotor_inertia * s,
            brake_max_torque: self.brake_torque,
            brake_lag: self.brake_lag,
            counts_per_rev: self.counts_per_rev,
            grip_stiffness: self.grip_stiffness,
            grip_damping: self.grip_damping,
            press_force: self.press_force,
            hand_speed: self.hand_speed,
            release_time: self.release_time.unwrap_or(f64::INFINITY),
            hand_sensor: !self.no_hand_sensor,
            estimator: self.normal_velocity.estimator(self.normal_cutoff),
            shaft_estimator: Estimator::Filtered {
                cutoff_hz: self.shaft_cutoff,
            },
            anchor: match self.anchor {
                AnchorArg::None => Anchor::None,
                AnchorArg::FreeSpace => Anchor::FreeSpace,
                AnchorArg::Released => Anchor::Released,
            },
            substeps: self.substeps,
            ..d
        };
        WallFollow::new(&p).map_err(|e| self.name_error(&e))?;
        Ok(p)
    }

    /// `e`, an error of `WallFollow::new`, with the option that sets the parameter it names: the
    /// scene validates values derived from the options (counts per radian from
    /// --counts-per-rev, link masses from --mass-scale) under their own names.
    fn name_error(&self, e: &wtdr_core::Error) -> String {
        let flag = match param_of(e) {
            Some(Param::ShaftAngleLimit) => {
                // The shaft range of ±2 turns in counts: 2·counts per revolution.
                return format!(
                    "--counts-per-rev {} gives {:e} counts over the brake shafts' range of \
                     ±2 turns, more than the 2^24 = 16777216 the controller's f32 holds exactly",
                    self.counts_per_rev,
                    2.0 * self.counts_per_rev
                );
            }
            Some(Param::CountsPerRadian | Param::CountsPerRevolution) => "--counts-per-rev",
            Some(Param::BrakeTorqueLimit) => "--brake-torque",
            Some(Param::LinkMass1 | Param::LinkMass2 | Param::HandleMass | Param::RotorInertia) => {
                "--mass-scale"
            }
            Some(Param::WaveImpedance) => "-b/--impedance",
            Some(Param::Stiffness) => "-k/--stiffness",
            Some(Param::Period) => "-T/--period",
            Some(Param::WallDamping) => "--wall-damping",
            Some(Param::BrakeLag) => "--brake-lag",
            Some(Param::GripStiffness) => "--grip-stiffness",
            Some(Param::GripDamping) => "--grip-damping",
            Some(Param::PressForce) => "--press-force",
            Some(Param::HandSpeed) => "--hand-speed",
            Some(Param::ReleaseTime) => "--release-time",
            Some(Param::Substeps) => "--substeps",
            Some(Param::Duration) => "--duration",
            _ => return e.to_string(),
        };
        format!("{flag}: {e}")
    }
}

/// The options given on the command line (clap's ids: the field names), as opposed to those
/// left at their defaults: an option the run does not use is an error only when it was given.
#[derive(Clone, Debug, Default)]
pub struct Given(Vec<String>);

impl Given {
    /// The options of `m` whose value came from the command line.
    pub fn from_matches(m: &clap::ArgMatches) -> Self {
        Self(
            m.ids()
                .filter(|id| {
                    m.value_source(id.as_str()) == Some(clap::parser::ValueSource::CommandLine)
                })
                .map(|id| id.as_str().to_string())
                .collect(),
        )
    }

    /// Whether option `id` was given.
    pub fn has(&self, id: &str) -> bool {
        self.0.iter().any(|g| g == id)
    }

    /// An error if any of `ids` was given: it does not apply, for the reason `why`.
    pub fn refuse(&self, ids: &[&str], why: &str) -> Result<(), String> {
        match ids.iter().find(|id| self.has(id)) {
            Some(id) => Err(format!("{} does not apply: {why}", flag(id))),
            None => Ok(()),
        }
    }
}

/// The command-line spelling of option `id`.
pub fn flag(id: &str) -> String {
    match id {
        "impedance" => "-b/--impedance".into(),
        "stiffness" => "-k/--stiffness".into(),
        "period" => "-T/--period".into(),
        "rate" => "--rate".into(),
        other => format!("--{}", other.replace('_', "-")),
    }
}

/// Options of [`WallFollowArgs`] (clap ids).
pub const WALL_FOLLOW_IDS: [&str; 15] = [
    "normal_velocity",
    "normal_cutoff",
    "shaft_cutoff",
    "brake_lag",
    "brake_torque",
    "press_force",
    "grip_stiffness",
    "grip_damping",
    "hand_speed",
    "release_time",
    "counts_per_rev",
    "mass_scale",
    "anchor",
    "substeps",
    "no_hand_sensor",
];

/// Options of [`Wall1dArgs`] that `wall_follow` does not read (it has its own arm, hand and
/// encoder): every one but the method, b, k, T and the wall damping.
pub const WALL1D_ONLY_IDS: [&str; 16] = [
    "delay",
    "mass",
    "damping",
    "velocity",
    "cutoff",
    "integrator",
    "counts_per_metre",
    "position_limit",
    "force_limit",
    "hand_force",
    "hand_stiffness",
    "hand_damping",
    "hand_mass",
    "hand_setpoint",
    "x0",
    "xdot0",
];

impl Wall1dArgs {
    /// An error naming the first option given that the `wall1d` run with these arguments does
    /// not use.
    pub fn check_applies(&self, given: &Given) -> Result<(), String> {
        given.refuse(
            &WALL_FOLLOW_IDS,
            "it is an option of scene wall_follow, and the scene is wall1d",
        )?;
        if !matches!(self.method, MethodArg::Wtdr) {
            given.refuse(
                &["impedance", "delay", "integrator"],
                "only --method wtdr uses it",
            )?;
        }
        if !matches!(self.velocity, Velocity::Filtered) {
            given.refuse(&["cutoff"], "only --velocity filtered uses it")?;
        }
        if self.hand_stiffness.is_none() {
            given.refuse(
                &["hand_damping", "hand_mass", "hand_setpoint"],
                "only the passive hand (--hand-stiffness) uses it",
            )?;
        } else if self.hand_setpoint.is_some() {
            given.refuse(
                &["hand_force"],
                "with --hand-stiffness and --hand-setpoint the hand force follows from them",
            )?;
        }
        Ok(())
    }
}

impl WallFollowArgs {
    /// An error naming the first option given that the `wall_follow` run does not use.
    pub fn check_applies(&self, shared: &Wall1dArgs, given: &Given) -> Result<(), String> {
        given.refuse(
            &WALL1D_ONLY_IDS,
            "it is an option of scene wall1d, and the scene is wall_follow",
        )?;
        if !matches!(shared.method, MethodArg::Wtdr) {
            given.refuse(&["impedance"], "only --method wtdr uses it")?;
        }
        if !matches!(self.normal_velocity, Velocity::Filtered) {
            given.refuse(
                &["normal_cutoff"],
                "only --normal-velocity filtered uses it",
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{FromArgMatches, Parser};

    /// The scene options as `wtdr scene` flattens them.
    #[derive(Parser)]
    struct Wrap {
        #[command(flatten)]
        wall1d: Wall1dArgs,
        #[command(flatten)]
        wall_follow: WallFollowArgs,
    }

    /// `wtdr scene wall_follow --method wtdr` with no other option runs the documented scene:
    /// every option's default is the field of `WallFollowParams::default()` it sets (the
    /// duration, which the CLI chooses, aside).
    #[test]
    fn cli_defaults_are_the_scene_defaults() {
        let m = <Wrap as clap::CommandFactory>::command()
            .try_get_matches_from(["wtdr", "--method", "wtdr"])
            .unwrap();
        let a = Wrap::from_arg_matches(&m).unwrap();
        let d = WallFollowParams::default();
        let p = a.wall_follow.params(&a.wall1d, d.duration).unwrap();
        assert_eq!(p, d);
    }
}
