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

    /// Runs cells taken from `feed` together (e.g. as SIMD lanes), each giving the cell that
    /// [`Cells::run_cell`] gives, and calls `done` with each as it finishes: until every cell
    /// is taken and the cells taken have run, or the feed stops ([`Feed::stopped`]: cancel, or
    /// a worker's error), which drops the cells in flight. Several workers may share one feed.
    /// Returns `None`, having taken no cell, where this sweep has no batched engine (the
    /// default), so the caller runs the cells one by one.
    fn run_batch(
        &self,
        feed: &Feed<'_>,
        done: &mut dyn FnMut(usize, Self::Cell),
    ) -> Option<Result<(), Error>> {
        let _ = (feed, done);
        None
    }
}

/// The cell indices of a sweep, handed out once each to the workers that share it, in index
/// order, until all are taken, the sweep's cancel flag is set or a worker halts it. A batched
/// engine takes a cell whenever one of its lanes comes free, so the lanes stay full until the
/// whole sweep runs out, not each worker's share of it.
#[derive(Debug)]
pub struct Feed<'a> {
    next: AtomicUsize,
    end: usize,
    cancel: &'a AtomicBool,
    halted: AtomicBool,
    /// The feed this one hands out a part of ([`Feed::part`]), whose stop is this one's too.
    whole: Option<&'a Feed<'a>>,
}

impl<'a> Feed<'a> {
    /// The cells `range`, until `cancel` is set.
    pub fn new(range: Range<usize>, cancel: &'a AtomicBool) -> Self {
        Self {
            next: AtomicUsize::new(range.start),
            end: range.end,
            cancel,
            halted: AtomicBool::new(false),
            whole: None,
        }
    }

    /// A feed of the indices `range`, for cells already taken from this feed (numbered as the
    /// engine that runs them numbers them, e.g. within one row), that stops when this feed does
    /// (cancel, or a worker halted the sweep) as well as when halted itself: an engine that runs
    /// a fixed set of cells together feeds them to itself through it.
    pub fn part(&self, range: Range<usize>) -> Feed<'_> {
        Feed {
            whole: Some(self),
            ..Feed::new(range, self.cancel)
        }
    }

    /// The next cell, or `None` once every cell is taken, the sweep is cancelled or
    /// [`Feed::halt`] was called.
    pub fn next(&self) -> Option<usize> {
        self.take(1).map(|r| r.start)
    }

    /// Up to `n` (at least 1) consecutive cells, or `None` as for [`Feed::next`].
    pub fn take(&self, n: usize) -> Option<Range<usize>> {
        if self.stopped() {
            return None;
        }
        let end = self.end;
        let n = n.max(1);
        self.next
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |s| {
                (s < end).then(|| s.saturating_add(n).min(end))
            })
            .ok()
            .map(|s| s..s.saturating_add(n).min(end))
    }

    /// The sweep is cancelled, or a worker halted it (this feed, or the feed it is a part of).
    pub fn stopped(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
            || self.halted.load(Ordering::Relaxed)
            || self.whole.is_some_and(Feed::stopped)
    }

    /// Hands out no more cells (a worker failed: the sweep ends with its error).
    pub fn halt(&self) {
        self.halted.store(true, Ordering::Relaxed);
    }
}

/// The most cells an engine takes from a [`Feed`] at once where it runs them as one fixed set
/// (the Z-width chart's row segments): enough to keep the lanes full while cells finish at
/// different times, few enough that the workers share the tail of a sweep.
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
/// One worker per rayon thread takes cells from a shared [`Feed`]: through
/// [`Cells::run_batch`], and one by one ([`Cells::run_cell`]) where the sweep has no batched
/// engine for them; [`run_scalar`] runs every cell one by one, the reference of the batched
/// engines.
///
/// The first cell that fails ends the sweep with its error.
pub fn run<S: Cells>(
    sweep: &S,
    on_cell: &(dyn Fn(CellUpdate<'_, S::Cell>) + Sync),
    cancel: &AtomicBool,
) -> Result<Swept<S::Cell>, Error> {
    let total = sweep.cell_count();
    let done = AtomicUsize::new(0);
    let feed = Feed::new(0..total, cancel);
    let worker = |_: usize| -> Result<Vec<(usize, S::Cell)>, Error> {
        let mut cells = Vec::new();
        let mut finished = |index: usize, cell: S::Cell| {
            let done = done.fetch_add(1, Ordering::Relaxed) + 1;
            on_cell(CellUpdate {
                index,
                cell: &cell,
                progress: Progress { done, total },
            });
            cells.push((index, cell));
        };
        let ran = match sweep.run_batch(&feed, &mut finished) {
            Some(r) => r,
            None => (|| {
                while let Some(index) = feed.next() {
                    finished(index, sweep.run_cell(index)?);
                }
                Ok(())
            })(),
        };
        if ran.is_err() {
            feed.halt();
        }
        ran.map(|()| cells)
    };
    #[cfg(feature = "parallel")]
    let parts: Result<Vec<_>, Error> = {
        use rayon::prelude::*;
        (0..rayon::current_num_threads().max(1))
            .into_par_iter()
            .map(worker)
            .collect()
    };
    #[cfg(not(feature = "parallel"))]
    let parts: Result<Vec<_>, Error> = (0..1).map(worker).collect();
    let mut cells: Vec<Option<S::Cell>> = Vec::with_capacity(total);
    cells.resize_with(total, || None);
    for (index, cell) in parts?.into_iter().flatten() {
        if let Some(slot) = cells.get_mut(index) {
            *slot = Some(cell);
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shared_feed_hands_out_every_index_once() {
        // Four threads take chunks of 1 to 4 cells at once until the feed runs dry: together
        // they hold each of 10..1000 exactly once.
        let cancel = AtomicBool::new(false);
        let feed = Feed::new(10..1000, &cancel);
        let taken: Vec<Vec<usize>> = std::thread::scope(|s| {
            let workers: Vec<_> = (1..=4)
                .map(|n| {
                    let feed = &feed;
                    s.spawn(move || {
                        let mut mine = Vec::new();
                        while let Some(r) = feed.take(n) {
                            assert!(!r.is_empty() && r.len() <= n, "{r:?}");
                            mine.extend(r);
                        }
                        mine
                    })
                })
                .collect();
            workers.into_iter().map(|w| w.join().unwrap()).collect()
        });
        let mut all: Vec<usize> = taken.concat();
        all.sort_unstable();
        assert_eq!(all, (10..1000).collect::<Vec<_>>());
        assert_eq!(feed.next(), None);
    }

    #[test]
    fn a_feed_stops_at_cancel_and_at_halt() {
        let cancel = AtomicBool::new(false);
        let feed = Feed::new(0..5, &cancel);
        assert_eq!(feed.take(2), Some(0..2));
        assert_eq!(feed.take(0), Some(2..3), "a chunk is at least one cell");
        stops_at_cancel_and_at_halt(&feed, &cancel, 3, || feed.halt());
    }

    /// `feed`, whose next cell is `next`, hands out nothing while `cancel` is set, `next` once it
    /// is cleared, and nothing after `halt`.
    fn stops_at_cancel_and_at_halt(
        feed: &Feed<'_>,
        cancel: &AtomicBool,
        next: usize,
        halt: impl FnOnce(),
    ) {
        cancel.store(true, Ordering::Relaxed);
        assert_eq!(feed.next(), None);
        cancel.store(false, Ordering::Relaxed);
        assert_eq!(feed.next(), Some(next));
        halt();
        assert_eq!(feed.next(), None);
        assert!(feed.stopped());
    }

    #[test]
    fn a_part_of_a_feed_stops_with_the_feed_but_not_the_feed_with_it() {
        let cancel = AtomicBool::new(false);
        let whole = Feed::new(0..100, &cancel);
        let range = whole.take(10).expect("cells to take");
        // Halting a part leaves the whole feed running.
        let first = whole.part(range.clone());
        assert_eq!(first.take(3), Some(0..3));
        first.halt();
        assert_eq!(first.next(), None);
        assert_eq!(whole.next(), Some(10));
        // A halt of the whole feed (another worker failed) and a cancel stop every part.
        let second = whole.part(range.clone());
        assert_eq!(second.next(), Some(0));
        stops_at_cancel_and_at_halt(&second, &cancel, 1, || whole.halt());
    }
}
