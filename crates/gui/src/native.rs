//! Opening the app in a window (eframe), or saying why there is none.

use std::fmt;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::panels::controls::load_preset;
use crate::presets;

use crate::app::{App, ShotResult};
use crate::shared::Shared;

/// Why the window did not open.
#[derive(Debug)]
#[non_exhaustive]
pub enum NativeError {
    /// No display to open a window on.
    NoDisplay,
    /// eframe could not start (no usable OpenGL, a display that refused the window, ...).
    Eframe(String),
    /// No preset of that name.
    UnknownPreset(String),
    /// The screenshot asked for could not be written.
    Screenshot(String),
}

/// What to run instead when there is no window.
pub const WITHOUT_DISPLAY: &str =
    "`wtdr reproduce` writes the paper's figures and numbers without a display";

impl fmt::Display for NativeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NativeError::NoDisplay => write!(
                f,
                "no display: the app needs a desktop (neither WAYLAND_DISPLAY nor DISPLAY is set); {WITHOUT_DISPLAY}"
            ),
            NativeError::Eframe(e) => write!(f, "the app window could not open ({e}); {WITHOUT_DISPLAY}"),
            NativeError::UnknownPreset(e) => write!(f, "unknown preset {e}"),
            NativeError::Screenshot(e) => write!(f, "screenshot failed: {e}"),
        }
    }
}

impl std::error::Error for NativeError {}

/// Whether a display is there to open a window on (on Linux and the BSDs, a Wayland or X11
/// display named in the environment; elsewhere the platform always has one).
pub fn has_display() -> bool {
    if cfg!(any(
        target_os = "linux",
        target_os = "freebsd",
        target_os = "openbsd",
        target_os = "netbsd"
    )) {
        let set = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
        set("WAYLAND_DISPLAY") || set("DISPLAY")
    } else {
        true
    }
}

/// How the app starts.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Name of a preset to load (as on its button, e.g. `fig12`).
    pub preset: Option<String>,
    /// Start playing at once.
    pub play: bool,
    /// Write a PNG of the window to this path after `screenshot_after`, then close.
    pub screenshot: Option<PathBuf>,
    /// Wait before the screenshot.
    pub screenshot_after: Duration,
}

/// Opens the app and runs it until its window closes.
pub fn run(options: Options) -> Result<(), NativeError> {
    if let Some(name) = &options.preset {
        if !presets::all().iter().any(|p| p.name == name) {
            let names: Vec<&str> = presets::all().iter().map(|p| p.name).collect();
            return Err(NativeError::UnknownPreset(format!(
                "'{name}' (presets: {})",
                names.join(", ")
            )));
        }
    }
    if !has_display() {
        return Err(NativeError::NoDisplay);
    }
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("wtdr: wave transformation with delayed reflection")
            .with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    let shot: Arc<Mutex<Option<ShotResult>>> = Arc::default();
    let shot_slot = Arc::clone(&shot);
    eframe::run_native(
        "wtdr",
        native,
        Box::new(|cc| {
            let ctx = cc.egui_ctx.clone();
            let shared = Shared::with_params(
                Default::default(),
                true,
                Box::new(move || ctx.request_repaint_after(crate::shared::FRAME)),
            );
            let mut app = App::new(shared);
            if let Some(p) = presets::all()
                .iter()
                .find(|p| Some(p.name) == options.preset.as_deref())
            {
                load_preset(&mut app.shared, p);
            }
            if options.play {
                app.shared.session().play();
            }
            if let Some(path) = options.screenshot.clone() {
                app.screenshot_and_close(path, options.screenshot_after);
                *shot_slot.lock().unwrap_or_else(|e| e.into_inner()) = app.autoshot_result();
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| NativeError::Eframe(e.to_string()))?;
    let shot = shot.lock().unwrap_or_else(|e| e.into_inner()).take();
    match shot {
        Some(done) => match done.lock().unwrap_or_else(|e| e.into_inner()).take() {
            Some(Ok(())) => Ok(()),
            Some(Err(e)) => Err(NativeError::Screenshot(e)),
            None => Err(NativeError::Screenshot(
                "the window closed before the screenshot".into(),
            )),
        },
        None => Ok(()),
    }
}
