//! One struct per panel, each with `Default` and `fn ui(&mut self, ui, &mut Shared)`.

pub mod board;
pub mod controls;
pub mod map;
pub mod plots;
pub mod top_view;
