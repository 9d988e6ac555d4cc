//! Processor-in-the-loop (feature `host`): a plant simulated on the host while every control
//! step is computed by a [`Stepper`] (the host's own `wtdr-core` controller, or the firmware
//! over a [`Link`]), in lock step: simulation time waits for each reply.

use crate::host::{Link, LinkError};
use std::time::{Duration, Instant};
use wtdr_core::controller::{Command, Config, Method, Params, Sample, State, Telemetry};
use wtdr_core::two_link::TwoLinkTelemetry;

/// A plant that the loop drives: it is sampled, then held at the controller's output for one
/// period.
pub trait Plant {
    /// The sensor sample of the present state (encoder counts, hand channel).
    fn sample(&self) -> Sample;
    /// Steps the plant by one sample: the held `output` for `period` seconds.
    fn advance(&mut self, output: &[f32; 2], period: f64);
    /// Exact position, m (or rad).
    fn position(&self) -> f64;
    /// Exact velocity, m/s (or rad/s).
    fn velocity(&self) -> f64;
    /// Plant-side stored energy up to now, J (DESIGN.md "Energy, defined once").
    fn energy(&self) -> f64;
}

/// Whatever computes one control step.
pub trait Stepper {
    /// Why a step failed.
    type Error;
    /// One control step.
    fn step(&mut self, sample: &Sample) -> Result<Command, Self::Error>;
    /// What the controller saw and computed in its last step.
    fn telemetry(&mut self) -> Result<Telemetry, Self::Error>;
    /// The same, with the two-link controller's detail (one read for both).
    fn two_link_telemetry(&mut self) -> Result<(Telemetry, TwoLinkTelemetry), Self::Error>;
}

/// The host's own controller.
pub struct Local {
    config: Config,
    state: State,
}

impl Local {
    /// Validates `method` and `p` exactly as `Config::new` does.
    pub fn new(method: Method, p: &Params) -> Result<Self, wtdr_core::Error> {
        let config = Config::new(method, p)?;
        let state = config.new_state();
        Ok(Self { config, state })
    }
}

impl Stepper for Local {
    type Error = std::convert::Infallible;
    fn step(&mut self, sample: &Sample) -> Result<Command, Self::Error> {
        Ok(self.config.step(&mut self.state, sample))
    }
    fn telemetry(&mut self) -> Result<Telemetry, Self::Error> {
        Ok(self.state.telemetry())
    }
    fn two_link_telemetry(&mut self) -> Result<(Telemetry, TwoLinkTelemetry), Self::Error> {
        Ok((self.state.telemetry(), *self.state.two_link()))
    }
}

impl Stepper for Link {
    type Error = LinkError;
    fn step(&mut self, sample: &Sample) -> Result<Command, LinkError> {
        Link::step(self, sample)
    }
    fn telemetry(&mut self) -> Result<Telemetry, LinkError> {
        Ok(self.status()?.telemetry.into())
    }
    fn two_link_telemetry(&mut self) -> Result<(Telemetry, TwoLinkTelemetry), LinkError> {
        let s = self.status()?;
        match s.two_link {
            Some(d) => Ok((s.telemetry.into(), d.into())),
            // The device runs the 1-DOF controller: the reply does not fit the request.
            None => Err(LinkError::Unexpected(Box::new(
                crate::wire::Response::Status(s),
            ))),
        }
    }
}

/// One row of a run: the state at `t` and the command computed from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Time, s.
    pub t: f64,
    /// Exact position, m.
    pub x: f64,
    /// Exact velocity, m/s.
    pub xdot: f64,
    /// Encoder counts sent.
    pub counts: i32,
    /// Commanded output (force, N; positive pushes out of the wall).
    pub force: f32,
    /// Status flags.
    pub status: u8,
    /// Plant-side stored energy up to `t`, J.
    pub energy: f64,
    /// Hand channel sent, N.
    pub hand: f32,
    /// The controller's telemetry after this step, when the run asked for it.
    pub telemetry: Option<Telemetry>,
}

/// A finished run.
#[derive(Clone, Debug, Default)]
pub struct Run {
    /// One row per step.
    pub rows: Vec<Row>,
    /// Round-trip time of every step (sample in, command out).
    pub round_trips: Vec<Duration>,
    /// Wall-clock time of the whole loop.
    pub elapsed: Duration,
}

impl Run {
    /// Steps per second of wall-clock time.
    pub fn steps_per_second(&self) -> f64 {
        self.round_trips.len() as f64 / self.elapsed.as_secs_f64().max(1e-12)
    }

    /// Round-trip time at quantile `q` in [0, 1] (nearest rank).
    pub fn round_trip_quantile(&self, q: f64) -> Duration {
        quantile(&self.round_trips, q)
    }
}

/// The quantile `q` in [0, 1] of `times` (nearest rank); zero for no times.
pub fn quantile(times: &[Duration], q: f64) -> Duration {
    let mut v = times.to_vec();
    v.sort();
    if v.is_empty() {
        return Duration::ZERO;
    }
    let i = ((q.clamp(0.0, 1.0) * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[i]
}

/// Runs `steps` samples of period `period` in lock step; with `telemetry`, also reads the
/// controller's telemetry after every step (through a link: one more round trip, not timed).
/// Keeps every row: [`run_with`] hands them on instead.
pub fn run<P: Plant, S: Stepper>(
    plant: &mut P,
    stepper: &mut S,
    period: f64,
    steps: usize,
    telemetry: bool,
) -> Result<Run, S::Error> {
    let mut rows = Vec::with_capacity(steps);
    let mut run = run_with(plant, stepper, period, steps, telemetry, |r| {
        rows.push(*r);
        Ok(())
    })?;
    run.rows = rows;
    Ok(run)
}

/// [`run`], handing each row to `row` as it is made (to write it out: no row is kept, so memory
/// does not grow with the run); the [`Run`] returned has no rows. An error of `row` stops the
/// run.
pub fn run_with<P: Plant, S: Stepper>(
    plant: &mut P,
    stepper: &mut S,
    period: f64,
    steps: usize,
    telemetry: bool,
    mut row: impl FnMut(&Row) -> Result<(), S::Error>,
) -> Result<Run, S::Error> {
    let mut run = Run {
        rows: Vec::new(),
        round_trips: Vec::with_capacity(steps),
        elapsed: Duration::ZERO,
    };
    let start = Instant::now();
    for k in 0..steps {
        let sample = plant.sample();
        let x0 = plant.position();
        let t0 = Instant::now();
        let cmd = stepper.step(&sample)?;
        run.round_trips.push(t0.elapsed());
        let telemetry = if telemetry {
            Some(stepper.telemetry()?)
        } else {
            None
        };
        row(&Row {
            t: k as f64 * period,
            x: x0,
            xdot: plant.velocity(),
            counts: sample.counts[0],
            force: cmd.output[0],
            status: cmd.status.0,
            energy: plant.energy(),
            hand: sample.hand[0],
            telemetry,
        })?;
        plant.advance(&cmd.output, period);
    }
    run.elapsed = start.elapsed();
    Ok(run)
}
