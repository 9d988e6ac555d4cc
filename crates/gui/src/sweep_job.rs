//! A stability map computed away from the UI with `device-sim`'s sweep engine: on a job thread
//! (the app; one core, so the frame rate holds) or in bounded slices per frame (tests), with
//! progress and a cancel flag; cells are handed over as they finish so the map paints them
//! progressively.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::thread::JoinHandle;

use device_sim::stability::{Cell, Grid};
use device_sim::sweep::{self, Cells};
use wtdr_core::Error;

/// One finished cell: its indices on the x and y axes and its result.
pub type Done = (usize, usize, Result<Cell, Error>);

enum Mode {
    Thread {
        rx: Receiver<Done>,
        thread: Option<JoinHandle<()>>,
    },
    Sliced(Box<sweep::SweepJob<Grid>>),
}

/// A running (or finished, or cancelled) sweep.
pub struct SweepJob {
    grid: Grid,
    xs: Vec<f64>,
    ys: Vec<f64>,
    cancel: Arc<AtomicBool>,
    mode: Mode,
    done: usize,
    failed: bool,
}

impl SweepJob {
    /// Validates `grid` and starts it on its own thread, one cell after the other.
    pub fn spawn(grid: Grid) -> Result<Self, Error> {
        let mut job = grid.job()?;
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, rx) = channel();
        let flag = Arc::clone(&cancel);
        let thread = std::thread::Builder::new()
            .name("wtdr-sweep".into())
            .spawn(move || {
                while !job.is_done() && !flag.load(Ordering::Relaxed) {
                    let index = job.progress().done;
                    let mut sent = None;
                    let r = job.step(1, &mut |u| sent = Some(*u.cell));
                    let out = match (r, sent) {
                        (Ok(_), Some(c)) => Ok(c),
                        (Err(e), _) => Err(e),
                        (Ok(_), None) => break,
                    };
                    let failed = out.is_err();
                    let (i, j) = grid.coordinates(index);
                    if tx.send((i, j, out)).is_err() || failed {
                        break;
                    }
                }
            })
            .ok();
        Ok(Self::with_mode(grid, cancel, Mode::Thread { rx, thread }))
    }

    /// Validates `grid` for stepping in slices with [`SweepJob::poll`] (no thread).
    pub fn sliced(grid: Grid) -> Result<Self, Error> {
        let job = grid.job()?;
        Ok(Self::with_mode(
            grid,
            Arc::new(AtomicBool::new(false)),
            Mode::Sliced(Box::new(job)),
        ))
    }

    fn with_mode(grid: Grid, cancel: Arc<AtomicBool>, mode: Mode) -> Self {
        Self {
            xs: grid.x.values(),
            ys: grid.y.values(),
            grid,
            cancel,
            mode,
            done: 0,
            failed: false,
        }
    }

    /// The grid swept.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Values of the x and y axes.
    pub fn axes(&self) -> (&[f64], &[f64]) {
        (&self.xs, &self.ys)
    }

    /// Cells finished so far, and the number of cells.
    pub fn progress(&self) -> (usize, usize) {
        (self.done, self.grid.cell_count())
    }

    /// Whether every cell is done, or the job was cancelled or failed.
    pub fn finished(&self) -> bool {
        self.done >= self.grid.cell_count() || self.cancelled() || self.failed
    }

    /// Whether [`SweepJob::cancel`] was called.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Stops the job after the cell it is computing; the cells done stay.
    pub fn cancel(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Cells finished since the last call (a sliced job computes up to `slice` of them now).
    pub fn poll(&mut self, slice: usize) -> Vec<Done> {
        let out: Vec<Done> = match &mut self.mode {
            Mode::Thread { rx, .. } => rx.try_iter().collect(),
            Mode::Sliced(job) => {
                let mut v = Vec::new();
                if !self.cancel.load(Ordering::Relaxed) {
                    let grid = self.grid;
                    let r = job.step(slice, &mut |u| {
                        let (i, j) = grid.coordinates(u.index);
                        v.push((i, j, Ok(*u.cell)));
                    });
                    if let Err(e) = r {
                        let (i, j) = grid.coordinates(job.progress().done);
                        v.push((i, j, Err(e)));
                    }
                }
                v
            }
        };
        self.failed |= out.iter().any(|d| d.2.is_err());
        self.done += out.iter().filter(|d| d.2.is_ok()).count();
        out
    }
}

impl Drop for SweepJob {
    fn drop(&mut self) {
        self.cancel();
        if let Mode::Thread { thread, .. } = &mut self.mode {
            if let Some(t) = thread.take() {
                let _ = t.join();
            }
        }
    }
}
