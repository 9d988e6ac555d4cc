//! Wire protocol between the host and a microcontroller running the `wtdr-core` controller:
//! message types ([`wire`]), framing with COBS + CRC-32C ([`frame`]), the device-side request
//! handler shared by firmware and host tests ([`device`]), and, with feature `host`, the serial
//! `host::Link` and a QEMU launcher.
#![cfg_attr(not(feature = "host"), no_std)]

pub mod convert;
mod de;
pub mod device;
pub mod frame;
#[cfg(feature = "host")]
pub mod host;
#[cfg(feature = "host")]
pub mod pil;
mod ser;
pub mod wire;

pub use frame::{Counters, DecodeError, Decoder, EncodeError, Frame, SeqCheck, SeqTracker};
pub use wire::{Request, Response, PROTOCOL_VERSION};
