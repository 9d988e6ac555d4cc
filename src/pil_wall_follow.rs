//! Processor-in-the-loop `wall_follow`: the two-link plant of `device_sim::wall_follow` on the
//! host ([`WallFollow::read`] and [`WallFollow::apply`], the very plant code of the scene), every
//! control step computed by a [`Stepper`] (firmware over a link, or the host's controller), in
//! lock step. The table has the columns of `wtdr scene wall_follow`.

use device_sim::scene::steps_for;
use device_sim::wall_follow::{ControlStep, WallFollow, WallFollowParams, COLUMNS, F32_COLUMNS};
use device_sim::Table;
use firmware_link::pil::Stepper;
use std::time::{Duration, Instant};
use wtdr_core::controller::{Method, Params};

/// A finished `wall_follow` run.
#[allow(
    dead_code,
    reason = "the binary streams its rows (run_with); the QEMU tests keep them"
)]
#[derive(Clone, Debug)]
pub struct WallFollowRun {
    /// The trace, as `wtdr scene wall_follow` writes it.
    pub table: Table,
    /// Round-trip time of every control step (sample in, command out; telemetry not timed).
    pub round_trips: Vec<Duration>,
    /// Wall-clock time of the whole loop.
    pub elapsed: Duration,
}

/// The scene of `p` at its start and the controller parameters to send to the device.
pub fn scene(p: &WallFollowParams) -> Result<(WallFollow, Method, Params), String> {
    let scene = WallFollow::new(p).map_err(|e| e.to_string())?;
    let (method, params) = (scene.config().method(), *scene.config().params());
    Ok((scene, method, params))
}

/// Runs `scene` for `duration` seconds with every step (and its telemetry, which the table's
/// controller columns need) from `stepper`.
#[allow(
    dead_code,
    reason = "the binary streams its rows (run_with); the QEMU tests keep them"
)]
pub fn run<S: Stepper>(
    scene: &mut WallFollow,
    stepper: &mut S,
    duration: f64,
) -> Result<WallFollowRun, S::Error> {
    let mut table = Table::new(COLUMNS).with_f32_columns(&F32_COLUMNS);
    let (round_trips, elapsed) = run_with(scene, stepper, duration, |t, row| {
        table.push(t, row);
        Ok(())
    })?;
    Ok(WallFollowRun {
        table,
        round_trips,
        elapsed,
    })
}

/// [`run`], handing each row (its time, then the values under [`COLUMNS`]) to `on_row` as it is
/// made, so that no row is kept: memory does not grow with the run. An error of `on_row` stops
/// the run. Returns the round-trip time of every step and the wall-clock time of the loop.
pub fn run_with<S: Stepper>(
    scene: &mut WallFollow,
    stepper: &mut S,
    duration: f64,
    mut on_row: impl FnMut(f64, &[f64]) -> Result<(), S::Error>,
) -> Result<(Vec<Duration>, Duration), S::Error> {
    let steps = steps_for(duration, scene.period());
    let mut row = vec![0.0; COLUMNS.len()];
    let mut round_trips = Vec::with_capacity(steps);
    let start = Instant::now();
    for _ in 0..steps {
        let t = scene.time();
        let reading = scene.read();
        let t0 = Instant::now();
        let command = stepper.step(&reading.sample)?;
        round_trips.push(t0.elapsed());
        let (telemetry, two_link) = stepper.two_link_telemetry()?;
        let control = ControlStep {
            command,
            telemetry,
            two_link,
        };
        scene.apply(&reading, &control, &mut row);
        on_row(t, &row)?;
    }
    Ok((round_trips, start.elapsed()))
}
