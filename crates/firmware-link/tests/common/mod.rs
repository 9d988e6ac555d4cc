//! What the crate's test files share: a seeded generator, a test device's identity, encoded
//! frames and the two-link test device. Each test file uses a part of it.
#![allow(dead_code)]

use firmware_link::device::board_name;
use firmware_link::frame::{self, Frame, MAX_FRAME};
use firmware_link::wire::{DeviceInfo, PROTOCOL_VERSION};
use wtdr_core::two_link::TwoLinkParams;

/// SplitMix64 (Steele, Lea, Flood 2014): a small, reproducible generator.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    pub fn chance(&mut self, one_in: u64) -> bool {
        self.below(one_in) == 0
    }
    /// Uniform in [0, 1), 24 bits.
    pub fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The identity of a test device on `board` with the watchdog period `watchdog_ms`.
pub fn info(board: &str, watchdog_ms: u16) -> DeviceInfo {
    DeviceInfo {
        protocol: PROTOCOL_VERSION,
        firmware: [0, 1, 0],
        board: board_name(board),
        watchdog_ms,
        delay_capacity: wtdr_core::controller::MAX_DELAY_SAMPLES as u32,
    }
}

/// A message encoded as the line carries it.
pub fn encode<T: serde::Serialize>(v: &T) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME];
    frame::encode(v, &mut buf).expect("fits").to_vec()
}

/// `body` in a frame with sequence number `seq`, encoded.
pub fn framed<T: serde::Serialize>(seq: u32, body: T) -> Vec<u8> {
    encode(&Frame { seq, body })
}

/// The two-link device of the tests: 10 000 counts per brake-shaft turn (1591.5 per radian),
/// a shaft-angle limit of 12 rad, the rest `TwoLinkParams::default()`.
pub fn two_link() -> TwoLinkParams {
    TwoLinkParams {
        counts_per_radian: 1591.5,
        shaft_angle_limit: 12.0,
        ..TwoLinkParams::default()
    }
}
