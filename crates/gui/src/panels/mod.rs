//! One struct per panel, each with `Default` and `fn ui(&mut self, ui, &mut Shared)`.

#[cfg(not(target_arch = "wasm32"))]
pub mod board;
pub mod controls;
pub mod map;
pub mod plots;
pub mod top_view;
