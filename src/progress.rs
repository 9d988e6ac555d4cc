//! The terminal progress bar of the sweeps (`wtdr reproduce`, `wtdr sweep`): the simulator and
//! the report call back with `(cells done, cells in total)`, this draws it.

use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar that the report's callbacks drive, drawn only when `enabled` (indicatif hides
/// it when stderr is not a terminal). A new total (the next sweep) restarts it.
pub struct CellBar {
    bar: Option<ProgressBar>,
}

impl CellBar {
    /// A bar, or a silent one when `enabled` is false.
    pub fn new(enabled: bool) -> Self {
        let bar = enabled.then(|| {
            ProgressBar::new(0).with_style(
                ProgressStyle::with_template("sweep {bar:40} {pos}/{len} cells, eta {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            )
        });
        Self { bar }
    }

    /// Shows `done` of `total` cells; clears the bar when the sweep is complete.
    pub fn update(&self, done: usize, total: usize) {
        let Some(bar) = &self.bar else { return };
        if bar.length() != Some(total as u64) {
            bar.reset();
            bar.set_length(total as u64);
        }
        bar.set_position(done as u64);
        if done >= total {
            bar.finish_and_clear();
        }
    }
}
