//! Board layer: what the firmware needs from a board (a byte UART, a millisecond clock, actuator
//! outputs, a hardware watchdog, a fatal stop). A new board is a new module implementing these
//! traits and the module-level function `fatal` (on top of [`shared::fatal`]); what boards do
//! alike (the millisecond clock, outputs in RAM, the fault report) is in [`shared`].

//!
//! The board is chosen by one cargo feature (`board-mps2-an386`, the default, or
//! `board-stm32f4`); [`bsp`] is that board's module, and the rest of the firmware names only
//! `bsp`.

#[cfg(all(feature = "board-mps2-an386", feature = "board-stm32f4"))]
compile_error!(
    "two boards selected: build with `--no-default-features --features board-stm32f4` \
     for the STM32F4"
);
#[cfg(not(any(feature = "board-mps2-an386", feature = "board-stm32f4")))]
compile_error!("no board selected: enable `board-mps2-an386` or `board-stm32f4`");

#[cfg(feature = "board-mps2-an386")]
pub mod mps2_an386;
#[cfg(feature = "board-mps2-an386")]
pub use mps2_an386 as bsp;
#[cfg(all(feature = "board-stm32f4", not(feature = "board-mps2-an386")))]
pub mod stm32f4;
#[cfg(all(feature = "board-stm32f4", not(feature = "board-mps2-an386")))]
pub use stm32f4 as bsp;

pub mod shared;

pub use firmware_link::device::Port;

/// A byte-oriented serial port ([`Port`]: non-blocking read, blocking write) that counts what
/// its receiver lost.
pub trait Uart: Port {
    /// Receive overruns (bytes lost in the hardware) since the last call.
    fn take_overruns(&mut self) -> u32;
}

/// A free-running millisecond clock (wraps at 2^32 ms).
pub trait Clock {
    /// Milliseconds since start.
    fn now_ms(&self) -> u32;
}

/// The actuator outputs (force or brake currents per axis).
pub trait Actuators {
    /// Applies the outputs; zero is the safe state (no force, brakes released).
    fn apply(&mut self, output: [f32; 2]);
}

/// A hardware watchdog: resets the chip when the main loop stops feeding it, so a hung
/// firmware cannot hold an output (the outputs are zero from reset on).
pub trait HardwareWatchdog {
    /// The period after which a missed feed acts, ms.
    const PERIOD_MS: u32;
    /// Starts it (it cannot be stopped again).
    fn start(&mut self);
    /// Restarts its period; called once per main-loop pass.
    fn feed(&mut self);
}
