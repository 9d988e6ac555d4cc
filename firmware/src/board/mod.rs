//! Board layer: what the firmware needs from a board (a byte UART, a millisecond clock, actuator
//! outputs, a fatal stop). A new board is a new module implementing these traits.

pub mod mps2_an386;

/// A byte-oriented serial port.
pub trait Uart {
    /// One received byte, if any (never blocks).
    fn read(&mut self) -> Option<u8>;
    /// Sends one byte (blocks while the transmitter is full).
    fn write(&mut self, byte: u8);
    /// Sends all bytes.
    fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write(b);
        }
    }
}

/// A free-running millisecond clock (wraps at 2^32 ms).
pub trait Clock {
    /// Milliseconds since start.
    fn now_ms(&self) -> u32;
}

/// The actuator outputs (force or brake currents per axis).
pub trait Actuators {
    /// Applies the outputs; zero is the safe state.
    fn apply(&mut self, output: [f32; 2]);
}
