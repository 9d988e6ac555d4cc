//! Opening the app in a window (eframe), or saying why there is none.

use std::fmt;

use crate::app::App;
use crate::shared::Shared;

/// Why the window did not open.
#[derive(Debug)]
#[non_exhaustive]
pub enum NativeError {
    /// No display to open a window on.
    NoDisplay,
    /// eframe could not start (no usable OpenGL, a display that refused the window, ...).
    Eframe(String),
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

/// Opens the app and runs it until its window closes.
pub fn run() -> Result<(), NativeError> {
    if !has_display() {
        return Err(NativeError::NoDisplay);
    }
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("wtdr: wave transformation with delayed reflection")
            .with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    eframe::run_native(
        "wtdr",
        options,
        Box::new(|cc| {
            let ctx = cc.egui_ctx.clone();
            let shared = Shared::with_params(
                Default::default(),
                true,
                Box::new(move || ctx.request_repaint()),
            );
            Ok(Box::new(App::new(shared)))
        }),
    )
    .map_err(|e| NativeError::Eframe(e.to_string()))
}
