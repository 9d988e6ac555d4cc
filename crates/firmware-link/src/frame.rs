//! Framing: postcard payload + CRC-32C, COBS-encoded, terminated by 0x00; the resynchronising
//! decoder and the sequence-number bookkeeping (lost / out-of-order frames).
//!
//! On the wire one frame is `COBS(postcard(seq, body) ++ crc32c_le) ++ [0x00]`, the CRC over
//! the postcard bytes. The decoder buffers bytes up to the 0x00 delimiter, COBS-decodes in
//! place, deserialises (`crate::de`, postcard's format), then requires the CRC of the bytes
//! it used to follow them and nothing after it, so a frame whose CRC does not match, or which
//! carries trailing bytes, is rejected rather than accepted by a lenient `from_bytes`.
//!
//! COBS (Cheshire & Baker, "Consistent Overhead Byte Stuffing", IEEE/ACM ToN 1999), the CRC and
//! the serialiser (module `ser`) are written out here with checked slice access only, so that
//! no panic path reaches the firmware.

use crate::{de, ser};
use serde::{de::DeserializeOwned, Deserialize, Serialize};

/// The reflected CRC-32C (Castagnoli, the iSCSI polynomial) polynomial: Hamming distance 6 up
/// to 177 bits and 4 up to 5243 bits, better than the Ethernet polynomial for the short frames
/// of this protocol.
const CRC32C_POLY: u32 = 0x82F6_3B78;

/// The CRC of each 4-bit value: a 64-byte table (a byte-wide one is 1 KiB of flash), two
/// look-ups a byte.
const CRC32C_NIBBLES: [u32; 16] = {
    let mut t = [0u32; 16];
    let mut i = 0;
    while i < 16 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 4 {
            c = if c & 1 != 0 {
                (c >> 1) ^ CRC32C_POLY
            } else {
                c >> 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// CRC-32C of `bytes` (initial value and final XOR 0xFFFF_FFFF, reflected; the check value of
/// "123456789" is 0xE306_9283).
pub fn crc32c(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= u32::from(b);
        c = (c >> 4) ^ CRC32C_NIBBLES[(c & 0xF) as usize];
        c = (c >> 4) ^ CRC32C_NIBBLES[(c & 0xF) as usize];
    }
    !c
}

/// Upper bound of an encoded frame in bytes, delimiter included. Every message of this protocol
/// fits (the largest, a two-link telemetry reply, with room to spare; see the size tests).
pub const MAX_FRAME: usize = 192;

/// One frame: a sequence number and a body. Replies carry the sequence number of the request
/// they answer.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Frame<T> {
    /// Sequence number (wraps at 2^32).
    pub seq: u32,
    /// The message.
    pub body: T,
}

/// Why an outgoing frame could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum EncodeError {
    /// The output buffer is too small for the encoded frame.
    BufferFull,
    /// The value could not be serialised (never for the message types of this crate).
    Serialize,
}

impl core::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            EncodeError::BufferFull => f.write_str("frame does not fit the output buffer"),
            EncodeError::Serialize => f.write_str("message could not be serialised"),
        }
    }
}

/// Why a received frame was rejected.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum DecodeError {
    /// More than the decoder's capacity arrived before a delimiter; bytes up to the next
    /// delimiter were dropped.
    Overflow,
    /// The bytes between two delimiters are not valid COBS.
    Cobs,
    /// The payload's CRC-32C does not match.
    Crc,
    /// The payload is not a valid message (bad tag, truncated, ...).
    Payload,
    /// A valid message and CRC were followed by extra bytes.
    Trailing,
}

impl core::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            DecodeError::Overflow => "frame longer than the receive buffer",
            DecodeError::Cobs => "invalid COBS encoding",
            DecodeError::Crc => "CRC mismatch",
            DecodeError::Payload => "malformed message",
            DecodeError::Trailing => "trailing bytes after the CRC",
        })
    }
}

/// Encodes `frame` into `buf`; returns the used prefix (ending in the 0x00 delimiter).
pub fn encode<'a, T: Serialize>(frame: &T, buf: &'a mut [u8]) -> Result<&'a [u8], EncodeError> {
    let mut raw = [0u8; MAX_FRAME];
    let n = match ser::to_slice(frame, &mut raw) {
        Ok(n) => n,
        Err(ser::SerError::Full) => return Err(EncodeError::BufferFull),
        Err(ser::SerError::Unsupported) => return Err(EncodeError::Serialize),
    };
    let (body, tail) = raw.split_at_mut_checked(n).ok_or(EncodeError::BufferFull)?;
    let crc = tail.first_chunk_mut::<4>().ok_or(EncodeError::BufferFull)?;
    *crc = crc32c(body).to_le_bytes();
    let payload = raw.get(..n + 4).ok_or(EncodeError::BufferFull)?;
    let n = cobs_encode(payload, buf).ok_or(EncodeError::BufferFull)?;
    buf.get(..n).ok_or(EncodeError::BufferFull)
}

/// COBS-encodes `src` into `dst` and appends the 0x00 delimiter; returns the length written,
/// or `None` if `dst` is too small. Each block is a code byte (1 + the number of non-zero bytes
/// that follow, at most 0xFF) and those bytes; a code below 0xFF stands for a zero after them.
pub fn cobs_encode(src: &[u8], dst: &mut [u8]) -> Option<usize> {
    let mut code_at = 0;
    let mut w = 1;
    let mut code: u8 = 1;
    for (i, &b) in src.iter().enumerate() {
        if b == 0 {
            *dst.get_mut(code_at)? = code;
            code_at = w;
            w += 1;
            code = 1;
        } else {
            *dst.get_mut(w)? = b;
            w += 1;
            code += 1;
            if code == 0xFF && i + 1 < src.len() {
                *dst.get_mut(code_at)? = code;
                code_at = w;
                w += 1;
                code = 1;
            }
        }
    }
    *dst.get_mut(code_at)? = code;
    *dst.get_mut(w)? = 0;
    Some(w + 1)
}

/// Decodes COBS data (without the delimiter) in place; returns the decoded length, or `None`
/// if the data is not valid COBS (a zero byte, or a block running past the end).
pub fn cobs_decode_in_place(buf: &mut [u8]) -> Option<usize> {
    let mut r = 0;
    let mut w = 0;
    while r < buf.len() {
        let code = *buf.get(r)?;
        if code == 0 {
            return None;
        }
        r += 1;
        for _ in 1..code {
            let b = *buf.get(r)?;
            if b == 0 {
                return None;
            }
            *buf.get_mut(w)? = b;
            r += 1;
            w += 1;
        }
        if code != 0xFF && r < buf.len() {
            *buf.get_mut(w)? = 0;
            w += 1;
        }
    }
    Some(w)
}

/// Decodes one complete frame (COBS data without the delimiter) in place.
#[inline(never)]
pub fn decode_in_place<T: DeserializeOwned>(data: &mut [u8]) -> Result<T, DecodeError> {
    let n = cobs_decode_in_place(data).ok_or(DecodeError::Cobs)?;
    let payload = data.get(..n).ok_or(DecodeError::Cobs)?;
    let (value, used) = de::from_bytes::<T>(payload).map_err(|_| DecodeError::Payload)?;
    let (body, rest) = payload.split_at_checked(used).ok_or(DecodeError::Payload)?;
    // Fewer than four bytes left: the message ran into where its CRC should be.
    let (crc, trailing) = rest.split_first_chunk::<4>().ok_or(DecodeError::Payload)?;
    if u32::from_le_bytes(*crc) != crc32c(body) {
        return Err(DecodeError::Crc);
    }
    if trailing.is_empty() {
        Ok(value)
    } else {
        Err(DecodeError::Trailing)
    }
}

/// Byte-at-a-time frame decoder with a fixed buffer of `N` bytes. It never panics: garbage,
/// truncated or over-long frames end at the next 0x00 and are reported as one [`DecodeError`],
/// after which decoding continues with the following frame.
#[derive(Clone, Debug)]
pub struct Decoder<const N: usize = MAX_FRAME> {
    buf: [u8; N],
    len: usize,
    overflow: bool,
    received: u32,
    corrupt: u32,
}

impl<const N: usize> Default for Decoder<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Decoder<N> {
    /// An empty decoder.
    pub const fn new() -> Self {
        Self {
            buf: [0; N],
            len: 0,
            overflow: false,
            received: 0,
            corrupt: 0,
        }
    }

    /// Feeds one byte; returns a result when the byte was a delimiter ending a non-empty frame.
    /// Empty frames (consecutive delimiters) are skipped silently: a sender may prefix a 0x00 to
    /// flush a partial frame at the receiver.
    pub fn push<T: DeserializeOwned>(&mut self, byte: u8) -> Option<Result<T, DecodeError>> {
        if byte != 0 {
            match self.buf.get_mut(self.len) {
                Some(slot) => {
                    *slot = byte;
                    self.len += 1;
                }
                None => self.overflow = true,
            }
            return None;
        }
        let len = core::mem::replace(&mut self.len, 0);
        let result = if core::mem::replace(&mut self.overflow, false) {
            Err(DecodeError::Overflow)
        } else if len == 0 {
            return None;
        } else {
            match self.buf.get_mut(..len) {
                Some(data) => decode_in_place::<T>(data),
                None => Err(DecodeError::Overflow),
            }
        };
        match result {
            Ok(_) => self.received = self.received.wrapping_add(1),
            Err(_) => self.corrupt = self.corrupt.wrapping_add(1),
        }
        Some(result)
    }

    /// Drops a partial frame (e.g. after a timeout).
    pub fn clear(&mut self) {
        self.len = 0;
        self.overflow = false;
    }

    /// Frames accepted so far.
    pub fn received(&self) -> u32 {
        self.received
    }

    /// Frames rejected so far (overflow, COBS, CRC, payload, trailing bytes).
    pub fn corrupt(&self) -> u32 {
        self.corrupt
    }
}

/// Link statistics kept by each end.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Frames sent.
    pub sent: u32,
    /// Valid frames received.
    pub received: u32,
    /// Frames rejected by the decoder.
    pub corrupt: u32,
    /// Frames missing according to gaps in the sequence numbers.
    pub lost: u32,
    /// Frames whose sequence number was older than one already seen (duplicates included).
    pub out_of_order: u32,
}

/// How a sequence number relates to the ones seen before.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeqCheck {
    /// Exactly the next expected number (or the first one seen).
    InOrder,
    /// Newer than expected: this many frames in between are missing.
    Gap(u32),
    /// Not newer than the last one accepted: a duplicate or a late frame.
    Stale,
}

/// Tracks the expected next sequence number with wrap-around (serial number arithmetic: a
/// number less than 2^31 ahead is newer).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SeqTracker {
    next: Option<u32>,
}

impl SeqTracker {
    /// A tracker that accepts any first number.
    pub const fn new() -> Self {
        Self { next: None }
    }

    /// Classifies `seq` and, unless it is stale, advances past it; updates `counters`.
    pub fn check(&mut self, seq: u32, counters: &mut Counters) -> SeqCheck {
        let verdict = match self.next {
            None => SeqCheck::InOrder,
            Some(next) => {
                let ahead = seq.wrapping_sub(next);
                if ahead == 0 {
                    SeqCheck::InOrder
                } else if ahead < 1 << 31 {
                    SeqCheck::Gap(ahead)
                } else {
                    SeqCheck::Stale
                }
            }
        };
        match verdict {
            SeqCheck::InOrder => self.next = Some(seq.wrapping_add(1)),
            SeqCheck::Gap(n) => {
                counters.lost = counters.lost.wrapping_add(n);
                self.next = Some(seq.wrapping_add(1));
            }
            SeqCheck::Stale => counters.out_of_order = counters.out_of_order.wrapping_add(1),
        }
        verdict
    }

    /// Makes `next` the expected number (e.g. after giving up on a reply that never came, so
    /// that it counts as out of order should it still arrive).
    pub fn expect(&mut self, next: u32) {
        self.next = Some(next);
    }

    /// The number expected next (0 before any was seen).
    pub fn expected(&self) -> u32 {
        self.next.unwrap_or(0)
    }

    /// Forgets the history (a new session starts).
    pub fn reset(&mut self) {
        self.next = None;
    }
}
