//! A stability sweep computed cell by cell, away from the UI: on a job thread (the app) or in
//! bounded slices per frame (tests), with progress and a cancel flag; cells are handed over as
//! they finish so the map paints them progressively.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::thread::JoinHandle;

use device_sim::stability::{closed_loop_radius, judge, run_stats, Cell, Grid};
use wtdr_core::Error;

/// One finished cell: its indices on the x and y axes and its result.
pub type Done = (usize, usize, Result<Cell, Error>);

/// Computes cell `idx` (x-major) of `grid`.
pub fn cell(grid: &Grid, xs: &[f64], ys: &[f64], idx: usize) -> Done {
    let (i, j) = (idx / ys.len(), idx % ys.len());
    let p = grid.params_at(xs[i], ys[j]);
    let r = run_stats(&p, grid.duration).and_then(|stats| {
        Ok(Cell {
            x: xs[i],
            y: ys[j],
            sim_stable: judge(&stats),
            radius: closed_loop_radius(&p)?,
            stats,
        })
    });
    (i, j, r)
}

enum Mode {
    Thread {
        rx: Receiver<Done>,
        thread: Option<JoinHandle<()>>,
    },
    Sliced {
        next: usize,
    },
}

/// A running (or finished, or cancelled) sweep.
pub struct SweepJob {
    grid: Grid,
    xs: Vec<f64>,
    ys: Vec<f64>,
    cancel: Arc<AtomicBool>,
    mode: Mode,
    done: usize,
}

impl SweepJob {
    /// Validates `grid` and starts it on its own thread.
    pub fn spawn(grid: Grid) -> Result<Self, Error> {
        grid.validate()?;
        let (xs, ys) = (grid.x.values(), grid.y.values());
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, rx) = channel();
        let (flag, g, xv, yv) = (Arc::clone(&cancel), grid, xs.clone(), ys.clone());
        let thread = std::thread::Builder::new()
            .name("wtdr-sweep".into())
            .spawn(move || {
                for idx in 0..g.len() {
                    if flag.load(Ordering::Relaxed) || tx.send(cell(&g, &xv, &yv, idx)).is_err() {
                        break;
                    }
                }
            })
            .ok();
        Ok(Self {
            grid,
            xs,
            ys,
            cancel,
            mode: Mode::Thread { rx, thread },
            done: 0,
        })
    }

    /// Validates `grid` for stepping in slices with [`SweepJob::poll`] (no thread).
    pub fn sliced(grid: Grid) -> Result<Self, Error> {
        grid.validate()?;
        Ok(Self {
            xs: grid.x.values(),
            ys: grid.y.values(),
            grid,
            cancel: Arc::new(AtomicBool::new(false)),
            mode: Mode::Sliced { next: 0 },
            done: 0,
        })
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
        (self.done, self.grid.len())
    }

    /// Whether every cell is done or the job was cancelled.
    pub fn finished(&self) -> bool {
        self.done >= self.grid.len() || self.cancelled()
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
            Mode::Sliced { next } => {
                let mut v = Vec::new();
                while v.len() < slice
                    && *next < self.grid.len()
                    && !self.cancel.load(Ordering::Relaxed)
                {
                    v.push(cell(&self.grid, &self.xs, &self.ys, *next));
                    *next += 1;
                }
                v
            }
        };
        self.done += out.len();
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
