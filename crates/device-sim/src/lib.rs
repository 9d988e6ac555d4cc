//! Scenes for WTDR: the plants that the `wtdr-core` controller drives.
//!
//! Each scene states its model and integrator and produces one table of columns.

pub mod brake_plant;
pub mod wall_follow;
