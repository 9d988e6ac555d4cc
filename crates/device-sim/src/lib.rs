//! Scenes for WTDR: the plants that the `wtdr-core` controller drives, and the machinery that
//! runs them and reports: run tables and CSV, PNG charts, `summary.json` and `REPORT.md`.
//!
//! Each scene states its model and integrator and produces one table of columns.

pub mod accuracy;
pub mod brake_plant;
pub mod chart;
pub mod history;
pub mod plant;
pub mod presets;
pub mod report;
pub mod reproduce;
pub mod scene;
pub mod snapshot;
pub mod stability;
pub mod sweep;
pub mod table;
pub mod wall1d;
pub mod wall_follow;
pub mod wall_follow_report;

pub use history::History;
pub use scene::{record, Retune, Scene};
pub use snapshot::{BrakeState, Snapshot, Wall1dSnapshot, WallFollowSnapshot};
pub use table::Table;
