//! Processor-in-the-loop (feature `host`): a plant simulated on the host while every control
//! step is computed by a [`Stepper`] (the host's own `wtdr-core` controller, or the firmware
//! over a [`Link`]), in lock step: simulation time waits for each reply.

use crate::host::{Link, LinkError};
use std::time::{Duration, Instant};
use wtdr_core::controller::{Command, Config, Params, Sample, State};

/// A plant that the loop drives: it is sampled, then held at the controller's output for one
/// period.
pub trait Plant {
    /// The sensor sample of the present state (encoder counts, hand channel).
    fn sample(&self) -> Sample;
    /// Applies the held `output` for `period` seconds.
    fn advance(&mut self, output: &[f32; 2], period: f64);
    /// Exact position, m (or rad).
    fn position(&self) -> f64;
    /// Exact velocity, m/s (or rad/s).
    fn velocity(&self) -> f64;
}

/// Whatever computes one control step.
pub trait Stepper {
    /// Why a step failed.
    type Error;
    /// One control step.
    fn step(&mut self, sample: &Sample) -> Result<Command, Self::Error>;
}

/// The host's own controller.
pub struct Local {
    config: Config,
    state: State,
}

impl Local {
    /// Validates `p` exactly as `Config::new` does.
    pub fn new(p: &Params) -> Result<Self, wtdr_core::Error> {
        let config = Config::new(p)?;
        let state = config.new_state();
        Ok(Self { config, state })
    }
}

impl Stepper for Local {
    type Error = std::convert::Infallible;
    fn step(&mut self, sample: &Sample) -> Result<Command, Self::Error> {
        Ok(self.config.step(&mut self.state, sample))
    }
}

impl Stepper for Link {
    type Error = LinkError;
    fn step(&mut self, sample: &Sample) -> Result<Command, LinkError> {
        Link::step(self, sample)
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
    /// Work of the held force on the exact plant position up to `t`, J (DESIGN "Energy").
    pub energy: f64,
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
        self.rows.len() as f64 / self.elapsed.as_secs_f64().max(1e-12)
    }

    /// Round-trip time at quantile `q` in [0, 1] (nearest rank).
    pub fn round_trip_quantile(&self, q: f64) -> Duration {
        let mut v = self.round_trips.clone();
        v.sort();
        if v.is_empty() {
            return Duration::ZERO;
        }
        let i = ((q.clamp(0.0, 1.0) * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
        v[i]
    }
}

/// Runs `steps` samples of period `period` in lock step.
pub fn run<P: Plant, S: Stepper>(
    plant: &mut P,
    stepper: &mut S,
    period: f64,
    steps: usize,
) -> Result<Run, S::Error> {
    let mut run = Run {
        rows: Vec::with_capacity(steps),
        round_trips: Vec::with_capacity(steps),
        elapsed: Duration::ZERO,
    };
    let start = Instant::now();
    let mut energy = 0.0f64;
    for k in 0..steps {
        let sample = plant.sample();
        let x0 = plant.position();
        let t0 = Instant::now();
        let cmd = stepper.step(&sample)?;
        run.round_trips.push(t0.elapsed());
        run.rows.push(Row {
            t: k as f64 * period,
            x: x0,
            xdot: plant.velocity(),
            counts: sample.counts[0],
            force: cmd.output[0],
            status: cmd.status.0,
            energy,
        });
        plant.advance(&cmd.output, period);
        energy += f64::from(cmd.output[0]) * (plant.position() - x0);
    }
    run.elapsed = start.elapsed();
    Ok(run)
}

/// Stand-in for the `wall1d` plant until `device-sim` provides it: a mass `m` pushed by a
/// constant hand force toward the wall (+x), held output force pushing back (-x), integrated
/// exactly over each period (zero-order hold: constant acceleration).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassAtWall {
    /// Mass, kg.
    pub mass: f64,
    /// Hand force, N (+x, into the wall).
    pub hand_force: f64,
    /// Encoder counts per metre.
    pub counts_per_unit: f64,
    /// Position, m.
    pub x: f64,
    /// Velocity, m/s.
    pub v: f64,
}

impl MassAtWall {
    /// The `wall1d` scene of DESIGN.md: 1 kg, 3 N, starting at rest `x0` metres from the wall.
    pub fn wall1d(counts_per_unit: f64, x0: f64) -> Self {
        Self {
            mass: 1.0,
            hand_force: 3.0,
            counts_per_unit,
            x: x0,
            v: 0.0,
        }
    }
}

impl Plant for MassAtWall {
    fn sample(&self) -> Sample {
        let c = (self.x * self.counts_per_unit).round();
        Sample {
            counts: [c.clamp(i32::MIN as f64, i32::MAX as f64) as i32, 0],
            hand: [self.hand_force as f32, 0.0],
        }
    }

    fn advance(&mut self, output: &[f32; 2], period: f64) {
        let a = (self.hand_force - f64::from(output[0])) / self.mass;
        self.x += self.v * period + 0.5 * a * period * period;
        self.v += a * period;
    }

    fn position(&self) -> f64 {
        self.x
    }

    fn velocity(&self) -> f64 {
        self.v
    }
}
