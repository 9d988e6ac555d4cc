//! What every panel reads and writes: the session (behind a lock, as the worker thread steps
//! it), who drives it, and the one message line of the app.

use std::sync::{Arc, Mutex, MutexGuard};

use crate::driver::{self, Driver};
use crate::session::{SceneParams, Session};

/// Time between frames while something moves (about 60 per second; no faster without vsync
/// either, since the worker needs the other core).
pub const FRAME: std::time::Duration = std::time::Duration::from_micros(16_667);

/// A message for the user: why a value was refused, or what a change did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Message {
    /// The text shown.
    pub text: String,
    /// True for a refused input, false for a notice.
    pub error: bool,
}

/// The state the panels share.
pub struct Shared {
    session: Arc<Mutex<Session>>,
    driver: Driver,
    /// The message line (refused values, resets).
    pub message: Option<Message>,
}

impl Shared {
    /// A paused session of the default scene, driven by the app itself once per frame.
    pub fn inline() -> Self {
        Self::with_params(SceneParams::default(), false, Box::new(|| {}))
    }

    /// A paused session of `params`; `worker` starts the worker thread, which calls `wake`
    /// after each batch of samples.
    pub fn with_params(params: SceneParams, worker: bool, wake: Box<dyn Fn() + Send>) -> Self {
        let session = Session::new(params)
            .or_else(|_| Session::new(SceneParams::default()))
            .expect("the default scene parameters are valid");
        let session = Arc::new(Mutex::new(session));
        let driver = if worker {
            Driver::Worker(driver::Worker::spawn(Arc::clone(&session), wake))
        } else {
            Driver::Inline
        };
        Self {
            session,
            driver,
            message: None,
        }
    }

    /// The session, locked for the caller (keep the guard short: the worker waits on it).
    pub fn session(&self) -> MutexGuard<'_, Session> {
        driver::lock(&self.session)
    }

    /// The session's shared handle (for jobs that step it from elsewhere).
    pub fn session_handle(&self) -> Arc<Mutex<Session>> {
        Arc::clone(&self.session)
    }

    /// Whether the app steps the session itself each frame.
    pub fn is_inline(&self) -> bool {
        matches!(self.driver, Driver::Inline)
    }

    /// Shows `text` as a refused input.
    pub fn refuse(&mut self, text: impl Into<String>) {
        self.message = Some(Message {
            text: text.into(),
            error: true,
        });
    }

    /// Shows `text` as a notice.
    pub fn notify(&mut self, text: impl Into<String>) {
        self.message = Some(Message {
            text: text.into(),
            error: false,
        });
    }
}
