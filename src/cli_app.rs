//! `wtdr app` (and `wtdr` with no command): the desktop app.

use clap::Args;

/// Arguments of `wtdr app`.
#[derive(Args, Debug, Default)]
pub struct AppArgs {
    /// Load a preset at start, by the name on its button (fig5, fig9a, fig9b, fig12, fig14, light_in_band, heavy_above_band).
    #[arg(long)]
    pub preset: Option<String>,
    /// Start playing at once.
    #[arg(long)]
    pub play: bool,
    /// Write a PNG of the window to this path after --after seconds, then close.
    #[arg(long)]
    pub screenshot: Option<std::path::PathBuf>,
    /// Seconds before the screenshot.
    #[arg(long, default_value_t = 3.0)]
    pub after: f64,
}

/// Opens the app; with no display, an error that names `wtdr reproduce`.
#[cfg(feature = "gui")]
pub fn run(args: &AppArgs) -> Result<(), String> {
    if !(args.after.is_finite() && args.after >= 0.0) {
        return Err(format!(
            "--after must be a finite number of seconds >= 0, not {}",
            args.after
        ));
    }
    wtdr_gui::native::run(wtdr_gui::native::Options {
        preset: args.preset.clone(),
        play: args.play,
        screenshot: args.screenshot.clone(),
        screenshot_after: std::time::Duration::from_secs_f64(args.after),
    })
    .map_err(|e| e.to_string())
}

/// Without the `gui` feature there is no app to open.
#[cfg(not(feature = "gui"))]
pub fn run(_args: &AppArgs) -> Result<(), String> {
    Err(
        "this wtdr was built without the app (feature `gui`); `wtdr reproduce` writes the \
         paper's figures, `wtdr --help` lists the commands"
            .into(),
    )
}
