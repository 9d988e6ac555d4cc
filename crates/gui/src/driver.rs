//! The two drivers of a [`Session`]: a worker thread paced to wall time × speed, and the inline
//! driver that the app calls once per frame (tests use it: deterministic, no sleeps).
//!
//! Both do a bounded amount of work per call ([`WORK_BUDGET`]): samples the budget could not
//! do are dropped rather than owed, so a slow machine runs slower than asked instead of
//! stalling the UI.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::Duration;

use web_time::Instant;

use crate::session::Session;

/// Longest a driver steps the session in one go (it holds the session's lock meanwhile).
pub const WORK_BUDGET: Duration = Duration::from_millis(4);

/// Samples stepped between two looks at the clock.
const CHUNK: usize = 32;

/// Locks `session`, recovering it if a thread panicked while holding it.
pub fn lock(session: &Mutex<Session>) -> MutexGuard<'_, Session> {
    session.lock().unwrap_or_else(|e| e.into_inner())
}

/// Steps `session` by what `wall_dt` seconds owe, within `budget`; returns the samples done.
pub fn advance_within(session: &mut Session, wall_dt: f64, budget: Duration) -> usize {
    let due = session.samples_due(wall_dt);
    let start = Instant::now();
    let mut done = 0;
    while done < due {
        let n = CHUNK.min(due - done);
        session.advance(n);
        done += n;
        if start.elapsed() >= budget {
            session.forgive();
            break;
        }
    }
    done
}

/// A thread that advances a shared session in real time × speed until dropped.
pub struct Worker {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// Starts the thread; `wake` is called after each batch of work (the app passes a repaint
    /// request).
    pub fn spawn(session: Arc<Mutex<Session>>, wake: Box<dyn Fn() + Send>) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let thread = std::thread::Builder::new()
            .name("wtdr-session".into())
            .spawn(move || {
                let mut last = Instant::now();
                while !flag.load(Ordering::Relaxed) {
                    let now = Instant::now();
                    let dt = (now - last).as_secs_f64();
                    last = now;
                    let done = advance_within(&mut lock(&session), dt, WORK_BUDGET);
                    if done > 0 {
                        wake();
                    }
                    std::thread::sleep(Duration::from_millis(2));
                }
            })
            .ok();
        Self { stop, thread }
    }

    /// Whether the thread started.
    pub fn is_running(&self) -> bool {
        self.thread.is_some()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Who advances the session.
pub enum Driver {
    /// The app, once per frame, by the frame's time step.
    Inline,
    /// A [`Worker`] thread.
    Worker(Worker),
}
