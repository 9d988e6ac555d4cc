//! One-to-one mapping between the wire messages and `wtdr_core::controller`, and the
//! device's parameter validation: `Config::new` plus the sampled-data passivity test, eq. (13),
//! applied to the implemented controller (`wtdr_core::analysis`), which decides whether `b` lies
//! in the band of the configured estimator and integrator.

use crate::device::Controller;
use crate::wire::*;
use wtdr_core::analysis::GRID;
use wtdr_core::controller::{
    Command, Config, Linearised, Method, Params, Renderer, Sample, State, Status, Telemetry,
};
use wtdr_core::passivity::{eq13_max, probe};
use wtdr_core::velocity::Estimator;
use wtdr_core::wall::Integrator;
use wtdr_core::{Error, Param};

/// State dimension of the delay-free WTDR renderer (estimator 2, ports 2, environment 2).
const UNDELAYED_DIM: usize = 6;

impl From<Method> for WireMethod {
    fn from(m: Method) -> Self {
        match m {
            Method::Conventional => WireMethod::Conventional,
            Method::Wtdr => WireMethod::Wtdr,
            Method::Tdpa => WireMethod::Tdpa,
            Method::TdpaVelocity => WireMethod::TdpaVelocity,
        }
    }
}

impl From<WireMethod> for Method {
    fn from(m: WireMethod) -> Self {
        match m {
            WireMethod::Conventional => Method::Conventional,
            WireMethod::Wtdr => Method::Wtdr,
            WireMethod::Tdpa => Method::Tdpa,
            WireMethod::TdpaVelocity => Method::TdpaVelocity,
        }
    }
}

impl From<Estimator> for WireEstimator {
    fn from(e: Estimator) -> Self {
        match e {
            Estimator::Backward => WireEstimator::Backward,
            Estimator::Tustin => WireEstimator::Tustin,
            Estimator::Filtered { cutoff_hz } => WireEstimator::Filtered { cutoff_hz },
        }
    }
}

impl From<WireEstimator> for Estimator {
    fn from(e: WireEstimator) -> Self {
        match e {
            WireEstimator::Backward => Estimator::Backward,
            WireEstimator::Tustin => Estimator::Tustin,
            WireEstimator::Filtered { cutoff_hz } => Estimator::Filtered { cutoff_hz },
        }
    }
}

impl From<Integrator> for WireIntegrator {
    fn from(i: Integrator) -> Self {
        match i {
            Integrator::Trapezoidal => WireIntegrator::Trapezoidal,
            Integrator::BackwardEuler => WireIntegrator::BackwardEuler,
        }
    }
}

impl From<WireIntegrator> for Integrator {
    fn from(i: WireIntegrator) -> Self {
        match i {
            WireIntegrator::Trapezoidal => Integrator::Trapezoidal,
            WireIntegrator::BackwardEuler => Integrator::BackwardEuler,
        }
    }
}

impl From<Params> for WireParams {
    fn from(p: Params) -> Self {
        Self {
            method: p.method.into(),
            wave_impedance: p.wave_impedance,
            delay: p.delay,
            stiffness: p.stiffness,
            wall_damping: p.wall_damping,
            wall_position: p.wall_position,
            period: p.period,
            estimator: p.estimator.into(),
            integrator: p.integrator.into(),
            counts_per_unit: p.counts_per_unit,
            force_limit: p.force_limit,
            position_limit: p.position_limit,
        }
    }
}

impl From<WireParams> for Params {
    fn from(p: WireParams) -> Self {
        Self {
            method: p.method.into(),
            wave_impedance: p.wave_impedance,
            delay: p.delay,
            stiffness: p.stiffness,
            wall_damping: p.wall_damping,
            wall_position: p.wall_position,
            period: p.period,
            estimator: p.estimator.into(),
            integrator: p.integrator.into(),
            counts_per_unit: p.counts_per_unit,
            force_limit: p.force_limit,
            position_limit: p.position_limit,
            // The wire protocol carries the 1-DOF device only.
            device: wtdr_core::two_link::Device::OneDof,
        }
    }
}

impl From<Sample> for WireSample {
    fn from(s: Sample) -> Self {
        Self {
            counts: s.counts,
            hand: s.hand,
        }
    }
}

impl From<WireSample> for Sample {
    fn from(s: WireSample) -> Self {
        Self {
            counts: s.counts,
            hand: s.hand,
        }
    }
}

impl From<Command> for WireCommand {
    fn from(c: Command) -> Self {
        Self {
            output: c.output,
            status: c.status.0,
        }
    }
}

impl From<WireCommand> for Command {
    fn from(c: WireCommand) -> Self {
        Self {
            output: c.output,
            status: Status(c.status),
        }
    }
}

impl From<Telemetry> for WireTelemetry {
    fn from(t: Telemetry) -> Self {
        Self {
            position: t.position,
            velocity: t.velocity,
            force: t.force,
            u: t.u,
            v: t.v,
            env_position: t.env_position,
            env_force: t.env_force,
            energy: t.energy,
            status: t.status.0,
        }
    }
}

impl From<WireTelemetry> for Telemetry {
    fn from(t: WireTelemetry) -> Self {
        Self {
            position: t.position,
            velocity: t.velocity,
            force: t.force,
            u: t.u,
            v: t.v,
            env_position: t.env_position,
            env_force: t.env_force,
            energy: t.energy,
            status: Status(t.status),
        }
    }
}

impl From<Param> for WireParam {
    fn from(p: Param) -> Self {
        match p {
            Param::WaveImpedance => WireParam::WaveImpedance,
            Param::Stiffness => WireParam::Stiffness,
            Param::WallDamping => WireParam::WallDamping,
            Param::WallPosition => WireParam::WallPosition,
            Param::Period => WireParam::Period,
            Param::Delay => WireParam::Delay,
            Param::CountsPerUnit => WireParam::CountsPerUnit,
            Param::ForceLimit => WireParam::ForceLimit,
            Param::PositionLimit => WireParam::PositionLimit,
            Param::FilterCutoff => WireParam::FilterCutoff,
            Param::Mass => WireParam::Mass,
            Param::Damping => WireParam::Damping,
            _ => WireParam::Other,
        }
    }
}

impl WireParam {
    /// The parameter's name as the core spells it.
    pub const fn name(self) -> &'static str {
        match self {
            WireParam::WaveImpedance => Param::WaveImpedance.name(),
            WireParam::Stiffness => Param::Stiffness.name(),
            WireParam::WallDamping => Param::WallDamping.name(),
            WireParam::WallPosition => Param::WallPosition.name(),
            WireParam::Period => Param::Period.name(),
            WireParam::Delay => Param::Delay.name(),
            WireParam::CountsPerUnit => Param::CountsPerUnit.name(),
            WireParam::ForceLimit => Param::ForceLimit.name(),
            WireParam::PositionLimit => Param::PositionLimit.name(),
            WireParam::FilterCutoff => Param::FilterCutoff.name(),
            WireParam::Mass => Param::Mass.name(),
            WireParam::Damping => Param::Damping.name(),
            WireParam::Other => "a parameter",
        }
    }
}

impl From<Error> for ErrorCode {
    fn from(e: Error) -> Self {
        let n = |x: usize| u32::try_from(x).unwrap_or(u32::MAX);
        match e {
            Error::NonFinite(p) => ErrorCode::NonFinite(p.into()),
            Error::NonPositive(p) => ErrorCode::NonPositive(p.into()),
            Error::Negative(p) => ErrorCode::Negative(p.into()),
            Error::OutOfRange(p) => ErrorCode::OutOfRange(p.into()),
            Error::DelayNotWholeSamples => ErrorCode::DelayNotWholeSamples,
            Error::DelayTooLong { needed, capacity } => ErrorCode::DelayTooLong {
                needed: n(needed),
                capacity: n(capacity),
            },
            _ => ErrorCode::Unsupported,
        }
    }
}

/// Eq. (13)'s largest right-hand side (N·s/m) for the implemented WTDR controller with `p`'s
/// b, k, T, estimator and integrator and no transmission delay: the device damping it needs.
/// Negative: `b` lies inside the passivity band. The transmission delay is left out: this is
/// the band of eq. (29)'s setting (no delay) for the configured estimator and integrator; the
/// delayed system has 6 + 2N states, more than the device's analysis holds.
pub fn required_damping_undelayed(p: &Params) -> Result<f64, Error> {
    let mut q = *p;
    q.method = Method::Wtdr;
    q.delay = 0.0;
    let renderer = Renderer::<f64>::new(&q)?.bilateral();
    let ss = probe::<UNDELAYED_DIM>(&mut Linearised::new(renderer))?;
    Ok(eq13_max(|th| ss.response(th), q.period as f64, GRID))
}

/// The device's validation: `Config::new` (every parameter finite and in range), then for
/// WTDR the passivity of the implemented controller at the requested `b`.
pub fn validate(p: &Params) -> Result<Config, ErrorCode> {
    let config = Config::new(p)?;
    if p.method == Method::Wtdr {
        let need = required_damping_undelayed(p)?;
        if need.is_nan() || need >= 0.0 {
            return Err(ErrorCode::NotPassive {
                b: p.wave_impedance,
                required_damping: need as f32,
            });
        }
    }
    Ok(config)
}

impl Controller for Config {
    type State = State;

    fn configure(p: &WireParams) -> Result<Self, ErrorCode> {
        validate(&Params::from(*p))
    }

    fn params(&self) -> WireParams {
        (*Config::params(self)).into()
    }

    fn new_state(&self) -> State {
        Config::new_state(self)
    }

    fn step(&self, state: &mut State, sample: &WireSample) -> WireCommand {
        Config::step(self, state, &Sample::from(*sample)).into()
    }

    fn telemetry(state: &State) -> WireTelemetry {
        state.telemetry().into()
    }
}
