//! `wtdr-core`: the no_std control core of WTDR (Lee, Cho, Kim, Song, *Advanced Robotics* 2006).
//!
//! - [`wave`]: wave transform (eqs. 1-2), ports with unit-delayed reflection (eqs. 15-18),
//!   transmission delay line and its energy (eqs. 6-9);
//! - [`wall`]: the virtual wall (eq. 11) and the environment's integrator (eq. 23, corrected);
//! - [`velocity`]: velocity estimators from encoder position;
//! - [`passivity`]: eq. (13) for any sampled system, eq. (14), `Q(b, ω)` and its maximum
//!   (eqs. 26-28), the band of eq. (29);
//! - [`analysis`]: eq. (13) applied to the implemented controller;
//! - [`tdpa`]: time-domain passivity observer and controller (Hannaford & Ryu), a baseline;
//! - [`kinematics`]: the planar two-link arm and its coupled tendon drive (eq. 30);
//! - [`brake`]: reference forces of passive brakes (eqs. 31a-b) and the force approximation;
//! - [`two_link`]: the two-link brake device behind the same controller API;
//! - [`controller`]: the per-sample controller shared by simulator and firmware.
//!
//! No allocation, no panics in the per-sample path; `f32` on the control path, `f64` in analysis.
#![no_std]

pub mod analysis;
pub mod brake;
pub mod controller;
mod error;
pub mod kinematics;
mod num;
pub mod passivity;
pub mod tdpa;
pub mod two_link;
pub mod velocity;
pub mod wall;
pub mod wave;

pub use error::{finite, non_negative, positive, Error, Param};
pub use num::Real;
