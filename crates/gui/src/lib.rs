//! Desktop app for the WTDR scenes (eframe/egui): the paper's scenes live, run A against run B,
//! plots of position, velocity, force, wave variables and stored energy, a top view of the
//! two-link device with the mouse as the hand, and the stability map.
//!
//! Shape, as in the egui demo: an [`App`] holding one struct per panel, each with `Default` and
//! `fn ui(&mut self, ui, &mut Shared)`; a [`session::Session`] owns the running scenes and takes
//! commands; two drivers step it ([`driver`]). Every number shown comes from `device-sim` and
//! `wtdr-core`: the app holds no formula of its own.

pub mod app;
#[cfg(not(target_arch = "wasm32"))]
pub mod board;
pub mod driver;
pub mod export;
pub mod fields;
pub mod link;
pub mod panels;
pub mod presets;
pub mod session;
pub mod shared;
pub mod sweep_job;

#[cfg(feature = "native")]
pub mod native;

pub use app::App;
pub use shared::Shared;
