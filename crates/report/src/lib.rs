//! The paper report of the WTDR project: PNG charts ([`chart`]), `REPORT.md` ([`markdown`]),
//! `summary.json` ([`summary`]) and `wtdr reproduce` ([`reproduce`]), which runs the scenes of
//! `device-sim`, measures them and sets each of the paper's numbers beside the reproduced one.
//! Every verdict in the report is computed from the numbers it compares. The crate never
//! simulates a plant, renders a wall or implements a passivity formula (those are
//! `device-sim`'s and `wtdr-core`'s), and never touches a terminal: progress goes to a callback.

pub mod chart;
mod error;
pub mod markdown;
pub mod reproduce;
pub mod summary;

pub use error::Error;
