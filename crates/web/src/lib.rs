//! The WTDR app as a web page: `wtdr_gui::App` on eframe's web runner, with the session
//! driven inline once per frame (no threads in the browser) and the setup kept in the URL
//! fragment (`wtdr_gui::link`).
//!
//! The page (`web/index.html`, built by `scripts/build-web`) calls `start` with the id of its
//! canvas. Each frame the canvas carries what a test reads without pixels:
//! `data-wtdr-frame` (frames drawn), `data-wtdr-time` (simulated time, s), `data-wtdr-samples`,
//! `data-wtdr-playing`, `data-wtdr-setup` (the link of the running setup) and
//! `data-wtdr-message` (the app's message line).

#[cfg(target_arch = "wasm32")]
mod page;

#[cfg(target_arch = "wasm32")]
pub use page::start;
