//! The one sweep engine of the crate: a set of independent cells, each run by one function,
//! reported one by one as they finish, with progress and a cancel flag.
//!
//! Three ways to run the same cells, all giving the same cells (each cell is a deterministic
//! function of its index; only the order in which they finish differs):
//! - [`run`] with the feature `parallel` (on by default): every core, through rayon;
//! - [`run`] without it: the same loop, one cell after the other;
//! - [`SweepJob::step`]: a bounded slice of cells per call, for a caller that owns its thread
//!   (a single-threaded web build, a GUI frame).
//!
//! The stability maps ([`crate::stability::Grid`]) and the wall-following sweeps
//! ([`crate::wall_follow::WallFollowSweep`]) implement [`Cells`].

use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use wtdr_core::Error;

/// Cells of a sweep: how many there are and how to run one.
pub trait Cells: Sync {
    /// What one finished cell holds.
    type Cell: Send;

    /// Number of cells.
    fn cell_count(&self) -> usize;

    /// Runs cell `index` (`< cell_count()`). Deterministic: the same index gives the same cell.
    fn run_cell(&self, index: usize) -> Result<Self::Cell, Error>;

    /// Runs the cells `range` together (e.g. as SIMD lanes), each giving the cell that
    /// [`Cells::run_cell`] gives, and calls `done` with each as it finishes; stops early once
    /// `cancel` is set. Returns whether every cell of `range` ran, or `None` where this sweep has
    /// no batched engine for these cells (the default), so the caller runs them one by one.
    fn run_batch(
        &self,
        range: Range<usize>,
        cancel: &AtomicBool,
        done: &mut dyn FnMut(usize, Self::Cell),
    ) -> Option<Result<bool, Error>> {
        let _ = (range, cancel, done);
        None
    }
}

/// Cells per batch handed to [`Cells::run_batch`]: enough to keep the lanes full while cells
/// finish at different times, few enough that the cores share the tail of a sweep.
pub const BATCH_CELLS: usize = 64;

/// How far a sweep has got.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Progress {
    /// Cells finished.
    pub done: usize,
    /// Cells in the sweep.
    pub total: usize,
}

/// One finished cell, as reported to the caller's callback.
#[derive(Clone, Copy, Debug)]
pub struct CellUpdate<'a, C> {
    /// Index of the cell (its coordinates are the sweep's to decode, e.g. `Grid::coordinates`).
    pub index: usize,
    /// The cell.
    pub cell: &'a C,
    /// Cells done, counting this one.
    pub progress: Progress,
}

/// The cells a sweep ran, in index order; `None` where a cancelled sweep did not get to a cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Swept<C> {
    /// `cells[i]` is cell `i`.
    pub cells: Vec<Option<C>>,
    /// Every cell ran (no cancel).
    pub complete: bool,
}

impl<C> Swept<C> {
    /// Cells that ran.
    pub fn done(&self) -> usize {
        self.cells.iter().filter(|c| c.is_some()).count()
    }

    /// Every cell, in index order, when the sweep is complete.
    pub fn into_complete(self) -> Option<Vec<C>> {
        if self.complete {
            self.cells.into_iter().collect()
        } else {
            None
        }
    }
}

/// Runs every cell of `sweep` (in parallel with the feature `parallel`), calls `on_cell` once per
/// finished cell (from the worker that ran it), and stops starting new cells once `cancel` is
/// set: the cells already finished are kept and the result says `complete: false`.
///
/// Cells go in batches of [`BATCH_CELLS`] to [`Cells::run_batch`], and one by one
/// ([`Cells::run_cell`]) where the sweep has no batched engine for them; [`run_scalar`] runs
/// every cell one by one, the reference of the batched engines.
///
/// The first cell that fails ends the sweep with its error.
pub fn run<S: Cells>(
    sweep: &S,
    on_cell: &(dyn Fn(CellUpdate<'_, S::Cell>) + Sync),
    cancel: &AtomicBool,
) -> Result<Swept<S::Cell>, Error> {
    let total = sweep.cell_count();
    let done = AtomicUsize::new(0);
    let report = |index: usize, cell: &S::Cell| {
        let done = done.fetch_add(1, Ordering::Relaxed) + 1;
        on_cell(CellUpdate {
            index,
            cell,
            progress: Progress { done, total },
        });
    };
    let batch = |b: usize| -> Result<Vec<Option<S::Cell>>, Error> {
        let range = b * BATCH_CELLS..((b + 1) * BATCH_CELLS).min(total);
        let start = range.start;
        let mut cells: Vec<Option<S::Cell>> = Vec::with_capacity(range.len());
        cells.resize_with(range.len(), || None);
        let batched = sweep.run_batch(range.clone(), cancel, &mut |index, cell| {
            report(index, &cell);
            if let Some(slot) = cells.get_mut(index - start) {
                *slot = Some(cell);
            }
        });
        match batched {
            Some(r) => {
                r?;
            }
            None => {
                for (slot, index) in cells.iter_mut().zip(range) {
                    if cancel.load(Ordering::Relaxed) {
                        break;
                    }
                    let cell = sweep.run_cell(index)?;
                    report(index, &cell);
                    *slot = Some(cell);
                }
            }
        }
        Ok(cells)
    };
    let batches = total.div_ceil(BATCH_CELLS);
    #[cfg(feature = "parallel")]
    let cells: Result<Vec<_>, Error> = {
        use rayon::prelude::*;
        (0..batches).into_par_iter().map(batch).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let cells: Result<Vec<_>, Error> = (0..batches).map(batch).collect();
    let cells: Vec<Option<S::Cell>> = cells?.into_iter().flatten().collect();
    let complete = cells.iter().all(Option::is_some);
    Ok(Swept { cells, complete })
}

/// [`run`] with every cell run one by one by [`Cells::run_cell`].
pub fn run_scalar<S: Cells>(
    sweep: &S,
    on_cell: &(dyn Fn(CellUpdate<'_, S::Cell>) + Sync),
    cancel: &AtomicBool,
) -> Result<Swept<S::Cell>, Error> {
    let total = sweep.cell_count();
    let done = AtomicUsize::new(0);
    let one = |index: usize| -> Result<Option<S::Cell>, Error> {
        if cancel.load(Ordering::Relaxed) {
            return Ok(None);
        }
        let cell = sweep.run_cell(index)?;
        let done = done.fetch_add(1, Ordering::Relaxed) + 1;
        on_cell(CellUpdate {
            index,
            cell: &cell,
            progress: Progress { done, total },
        });
        Ok(Some(cell))
    };
    #[cfg(feature = "parallel")]
    let cells: Result<Vec<_>, Error> = {
        use rayon::prelude::*;
        (0..total).into_par_iter().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let cells: Result<Vec<_>, Error> = (0..total).map(one).collect();
    let cells = cells?;
    let complete = cells.iter().all(Option::is_some);
    Ok(Swept { cells, complete })
}

/// A sweep run in bounded slices on the caller's thread: [`SweepJob::step`] runs at most a given
/// number of cells and returns, so a frame loop keeps its pace.
#[derive(Debug)]
pub struct SweepJob<S: Cells> {
    sweep: S,
    cells: Vec<Option<S::Cell>>,
    next: usize,
}

impl<S: Cells> SweepJob<S> {
    /// A job at its first cell.
    pub fn new(sweep: S) -> Self {
        let n = sweep.cell_count();
        let mut cells = Vec::with_capacity(n);
        cells.resize_with(n, || None);
        Self {
            sweep,
            cells,
            next: 0,
        }
    }

    /// The sweep being run.
    pub fn sweep(&self) -> &S {
        &self.sweep
    }

    /// Runs up to `max_cells` more cells in index order, calling `on_cell` for each.
    pub fn step(
        &mut self,
        max_cells: usize,
        on_cell: &mut dyn FnMut(CellUpdate<'_, S::Cell>),
    ) -> Result<Progress, Error> {
        let total = self.cells.len();
        let end = self.next.saturating_add(max_cells).min(total);
        while self.next < end {
            let index = self.next;
            let cell = self.sweep.run_cell(index)?;
            self.next += 1;
            on_cell(CellUpdate {
                index,
                cell: &cell,
                progress: Progress {
                    done: self.next,
                    total,
                },
            });
            self.cells[index] = Some(cell);
        }
        Ok(self.progress())
    }

    /// Cells done and in all.
    pub fn progress(&self) -> Progress {
        Progress {
            done: self.next,
            total: self.cells.len(),
        }
    }

    /// Every cell ran.
    pub fn is_done(&self) -> bool {
        self.next == self.cells.len()
    }

    /// The cells run so far (the whole sweep once [`SweepJob::is_done`]).
    pub fn finish(self) -> Swept<S::Cell> {
        let complete = self.is_done();
        Swept {
            cells: self.cells,
            complete,
        }
    }
}
