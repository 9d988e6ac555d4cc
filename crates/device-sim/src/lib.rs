//! Scenes for WTDR: the plants that the `wtdr-core` controller drives (a 1-DOF mass at a
//! virtual wall, the two-link passive brake device), the scenes that step them and record a
//! table of named columns, the stability judge and its sweeps, and the metrics of a run; for an
//! app, the paper's scenes as presets, typed per-sample snapshots, live retuning and a bounded
//! history, and sweeps that report cell by cell and can be cancelled or run in slices. Each
//! scene states its model and integrator. The crate never draws a chart, writes report text or
//! JSON, or touches a terminal: it computes, and reports progress through callbacks; charts,
//! `REPORT.md` and `summary.json` are `wtdr-report`'s, the progress bar is the CLI's.

pub mod accuracy;
pub mod atomic;
pub mod batch;
pub mod brake_plant;
pub mod columns;
pub mod grid_cells;
pub mod grid_fixed;
pub mod history;
pub mod lanes;
pub mod limits;
pub mod metrics;
pub mod plant;
pub mod presets;
pub mod scene;
pub mod snapshot;
pub mod stability;
pub mod sweep;
pub mod sweep_value;
pub mod table;
pub mod wall1d;
pub mod wall_follow;
pub mod zwidth;

pub use history::History;
pub use scene::{record, Retune, Scene};
pub use snapshot::{BrakeState, Snapshot, Wall1dSnapshot, WallFollowSnapshot};
pub use table::{Column, Table, TableError};
