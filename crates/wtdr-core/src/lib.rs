//! `wtdr-core`: the no_std control core of WTDR (Lee, Cho, Kim, Song, *Advanced Robotics* 2006),
//! and the only home of its maths: the one implementation of every equation that the simulator,
//! the firmware, the GUI and the benches call. It never allocates, never panics in the
//! per-sample path, never touches hardware, I/O or the clock, and carries no serde: `f32` on the
//! control path (bit-identical on host and MCU), `f64` in analysis.
//!
//! Modules, bottom up (arrows only point down):
//! - [`sum`]: compensated summation, for the energy accounts;
//! - [`wave`]: wave transform (eqs. 1-2), ports with unit-delayed reflection (eqs. 15-18),
//!   transmission delay line and its energy (eqs. 6-9);
//! - [`wall`]: the virtual wall (eq. 11) and the environment's integrator (eq. 23, corrected);
//! - [`velocity`]: velocity estimators from encoder position;
//! - [`passivity`]: eq. (13) for any sampled system, eq. (14), `Q(b, ω)` and its maximum
//!   (eqs. 26-28), the band of eq. (29);
//! - [`tdpa`]: time-domain passivity observer and controller (Hannaford & Ryu), a baseline;
//! - [`kinematics`]: the planar two-link arm and its coupled tendon drive (eq. 30);
//! - [`brake`]: reference forces of passive brakes (eqs. 31a-b) and the force approximation;
//! - [`sample`]: the sample, command, status and telemetry types of the controller's boundary;
//! - [`renderer`]: the position-in, force-out wall of every method, generic over the scalar;
//! - [`two_link`]: the two-link brake device around the renderer, with its own parameters;
//! - [`params`]: the controller's parameters, the renderer's and each device's own;
//! - [`controller`]: the validated [`controller::Config`] that dispatches on the device, and
//!   the per-sample step shared by simulator and firmware;
//! - [`analysis`]: eq. (13) applied to the implemented renderer.
#![no_std]

pub mod analysis;
pub mod brake;
pub mod controller;
mod error;
pub mod kinematics;
mod num;
pub mod params;
pub mod passivity;
pub mod renderer;
pub mod sample;
mod soft64;
pub mod sum;
pub mod tdpa;
pub mod trig;
pub mod two_link;
pub mod velocity;
pub mod wall;
pub mod wave;

pub use error::{finite, non_negative, positive, Error, Param};
pub use num::{Lane, Mask, Real};

/// The vector crate of the core's types, re-exported so that crates built on the core use the
/// very version and features (`libm`, `scalar-math`, `f64`) the core is pinned to.
pub use glam;
