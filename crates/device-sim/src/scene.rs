//! The scene interface: a plant plus the `wtdr-core` controller, stepped one sample at a time.
//!
//! A scene (the 1-DOF wall in [`crate::wall1d`], the two-link device) implements [`Scene`];
//! [`record`] runs any scene into a [`Table`], the CLI writes that table as CSV and the
//! charts and the GUI plot its columns by name. A new scene needs only:
//! a name, a short statement of its model and integrator, its column names, and a `step`
//! that advances one sample period and writes one value per column.

use crate::snapshot::Snapshot;
use crate::table::Table;

/// A simulated device in closed loop with the controller, advanced one sample at a time.
///
/// `Send`, so an app can run a scene on a worker thread.
pub trait Scene: Send {
    /// Short identifier used on the command line (`wall1d`, `wall_follow`).
    fn name(&self) -> &'static str;

    /// One paragraph: the model, its parameters' units, and the integrator used between samples.
    fn model(&self) -> String;

    /// Sample period T in seconds.
    fn period(&self) -> f64;

    /// Names of the columns after `t`, in the order [`Scene::step`] writes them.
    /// The force column (the controller's output) is named `f` and the stored energy `energy`.
    fn columns(&self) -> Vec<&'static str>;

    /// The columns (of [`Scene::columns`]) that hold the controller's `f32` values: the CSV
    /// writes them at `f32` precision ([`crate::table::Column::Single`]).
    fn f32_columns(&self) -> &'static [&'static str] {
        &[]
    }

    /// Time in seconds of the state the next row would describe.
    fn time(&self) -> f64;

    /// Writes the current row (one value per column) into `row`, then advances one sample period.
    ///
    /// `row.len()` equals `columns().len()`; a scene never panics on a diverging state, it
    /// writes non-finite values or the controller's fault flags instead.
    fn step(&mut self, row: &mut [f64]);

    /// Back to the state right after construction, with the same parameters: the run that
    /// follows is bit-identical to the first one (inputs set on the scene, such as a hand
    /// target, stay set).
    fn reset(&mut self);

    /// The sample the last [`Scene::step`] wrote, typed and with units (before the first step:
    /// the initial state, with zero force).
    fn snapshot(&self) -> Snapshot;
}

/// Runs `scene` for `duration` seconds and keeps every `every`-th row (1 keeps all).
pub fn record<S: Scene + ?Sized>(scene: &mut S, duration: f64, every: usize) -> Table {
    let mut table = schema(scene);
    let Ok(()) = record_with(scene, duration, every, |t, row| {
        table.push(t, row);
        Ok::<(), std::convert::Infallible>(())
    });
    table
}

/// An empty table with `scene`'s columns, its `f32` columns marked: the shape of its run's table
/// (and the header of a CSV streamed with [`crate::table::CsvRows`]).
pub fn schema<S: Scene + ?Sized>(scene: &S) -> Table {
    Table::new(&scene.columns()).with_f32_columns(scene.f32_columns())
}

/// Runs `scene` for `duration` seconds and hands every `every`-th row (time, then one value per
/// column) to `sink` as it is produced, keeping none: [`record`] keeps them in a table, a long
/// run streams them to a file. Stops at the first error of `sink`.
pub fn record_with<S: Scene + ?Sized, E>(
    scene: &mut S,
    duration: f64,
    every: usize,
    mut sink: impl FnMut(f64, &[f64]) -> Result<(), E>,
) -> Result<(), E> {
    let mut row = vec![0.0; scene.columns().len()];
    let steps = steps_for(duration, scene.period());
    let every = every.max(1);
    for i in 0..steps {
        let t = scene.time();
        scene.step(&mut row);
        if i % every == 0 {
            sink(t, &row)?;
        }
    }
    Ok(())
}

/// Number of whole sample periods in `duration` (rounded to the nearest, so 2 s at 1 ms is 2000).
pub fn steps_for(duration: f64, period: f64) -> usize {
    if !(duration > 0.0 && period > 0.0) {
        return 0;
    }
    (duration / period).round() as usize
}

/// What a scene's `set_params` did with the running state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Retune {
    /// The state survived: the run goes on from where it was under the new parameters.
    Live,
    /// The state's shape changed (method, period, delay, estimator, ...): the scene restarted
    /// from its initial state under the new parameters.
    Reset,
}
