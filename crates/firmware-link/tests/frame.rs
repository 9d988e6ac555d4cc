//! Framing tests: golden bytes of every message against an independent reference encoder
//! (postcard wire format spec + bitwise CRC-32C + textbook COBS written out here), random
//! chunking, 1 % byte corruption and garbage over a long stream, and a decoder property test.

mod common;

use common::{encode, Rng};
use firmware_link::wire::*;
use firmware_link::{frame, Counters, DecodeError, Decoder, Frame, SeqCheck, SeqTracker};
use proptest::prelude::*;

/// Bitwise CRC-32C (reflected polynomial 0x82F63B78, init and xor-out 0xFFFFFFFF), RFC 3720 B.4.
fn crc32c_ref(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0x82F6_3B78
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// COBS (Cheshire & Baker 1999): each block is a code byte (distance to the next zero, at
/// most 0xFF) followed by the non-zero bytes; then the 0x00 delimiter. A full 0xFF block at
/// the very end is not followed by an empty one (e.g. 254 bytes 01..FE -> FF 01 .. FE 00).
fn cobs_ref(data: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8];
    let mut code_at = 0;
    let mut code = 1u8;
    for (i, &b) in data.iter().enumerate() {
        if b == 0 {
            out[code_at] = code;
            code_at = out.len();
            out.push(0);
            code = 1;
        } else {
            out.push(b);
            code += 1;
            if code == 0xFF && i + 1 < data.len() {
                out[code_at] = code;
                code_at = out.len();
                out.push(0);
                code = 1;
            }
        }
    }
    out[code_at] = code;
    out.push(0);
    out
}

/// Reference frame from a hand-written postcard payload.
fn frame_ref(payload: &[u8]) -> Vec<u8> {
    let mut p = payload.to_vec();
    p.extend_from_slice(&crc32c_ref(payload).to_le_bytes());
    cobs_ref(&p)
}

fn f(x: f32) -> [u8; 4] {
    x.to_le_bytes()
}

fn params() -> WireParams {
    WireParams {
        method: WireMethod::Wtdr,
        wave_impedance: 35.0,
        delay: 0.0,
        stiffness: 1e4,
        wall_damping: 0.0,
        wall_position: 0.0,
        period: 1e-3,
        estimator: WireEstimator::Filtered { cutoff_hz: 100.0 },
        integrator: WireIntegrator::BackwardEuler,
        force_limit: 50.0,
        device: WireDevice::OneDof(WireOneDofParams {
            counts_per_metre: 1e5,
            position_limit: 0.1,
        }),
    }
}

/// A two-link device with every f32 a distinct, exactly representable value.
fn two_link() -> WireTwoLinkParams {
    WireTwoLinkParams {
        counts_per_radian: 1591.5,
        shaft_angle_limit: 12.0,
        link_lengths: [0.15, 0.25],
        reduction: [1.0, 0.4],
        home: [0.5, 1.5],
        wall_normal: [0.0, 1.0],
        brake_max_torque: 1.0,
        brake_torque_per_amp: 0.5,
        stick_dead_band: 0.05,
        stick_hand_threshold: 1e-3,
        shaft_estimator: WireEstimator::Filtered { cutoff_hz: 100.0 },
        min_sin_elbow: 0.05,
        anchor: WireAnchor::Released,
    }
}

#[test]
fn reference_crc_matches_rfc3720_check_value() {
    // CRC-32C check value of "123456789" (CRC catalogue, CRC-32/ISCSI).
    assert_eq!(crc32c_ref(b"123456789"), 0xE306_9283);
}

#[test]
fn cobs_known_vectors() {
    // Examples from the COBS paper / Wikipedia "Consistent Overhead Byte Stuffing".
    let cases: [(&[u8], &[u8]); 5] = [
        (&[0x00], &[0x01, 0x01, 0x00]),
        (&[0x00, 0x00], &[0x01, 0x01, 0x01, 0x00]),
        (
            &[0x11, 0x22, 0x00, 0x33],
            &[0x03, 0x11, 0x22, 0x02, 0x33, 0x00],
        ),
        (
            &[0x11, 0x00, 0x00, 0x00],
            &[0x02, 0x11, 0x01, 0x01, 0x01, 0x00],
        ),
        (&[], &[0x01, 0x00]),
    ];
    for (raw, coded) in cases {
        let mut out = [0u8; 16];
        let n = frame::cobs_encode(raw, &mut out).unwrap();
        assert_eq!(&out[..n], coded);
        let mut back = coded[..coded.len() - 1].to_vec();
        let m = frame::cobs_decode_in_place(&mut back).unwrap();
        assert_eq!(&back[..m], raw);
    }
    let run: Vec<u8> = (1..=254).collect();
    let mut out = [0u8; 300];
    let n = frame::cobs_encode(&run, &mut out).unwrap();
    assert_eq!(out[0], 0xFF);
    assert_eq!(n, 256);
    assert_eq!(out[255], 0);
}

#[test]
fn golden_hello_literal() {
    // seq 1 (varint 01), variant 0 (00), protocol 1 (01); CRC-32C = 0x374EB207 little endian;
    // COBS: zero at offset 1 -> code 02, then a 6-byte block.
    let bytes = encode(&Frame {
        seq: 1,
        body: Request::Hello { protocol: 1 },
    });
    assert_eq!(
        bytes,
        [0x02, 0x01, 0x06, 0x01, 0x07, 0xB2, 0x4E, 0x37, 0x00]
    );
}

#[test]
fn golden_requests() {
    // Postcard: u16/u32 LEB128 varint, i32 zigzag varint, f32 4 bytes LE, enum = varint index.
    let sample = Frame {
        seq: 300,
        body: Request::Sample(WireSample {
            counts: [-3, 200],
            hand: [3.0, 0.0],
        }),
    };
    let mut p = vec![0xAC, 0x02, 0x03, 0x05, 0x90, 0x03];
    p.extend(f(3.0));
    p.extend(f(0.0));
    assert_eq!(encode(&sample), frame_ref(&p));

    let set = Frame {
        seq: 2,
        body: Request::SetParams(params()),
    };
    let mut p = vec![0x02, 0x01, 0x01];
    for x in [35.0, 0.0, 1e4, 0.0, 0.0, 1e-3] {
        p.extend(f(x));
    }
    p.push(0x02);
    p.extend(f(100.0));
    p.push(0x01);
    p.extend(f(50.0));
    let shared = p.len();
    // device: variant 0 (OneDof), then counts per metre and the position limit.
    p.push(0x00);
    for x in [1e5, 0.1] {
        p.extend(f(x));
    }
    assert_eq!(encode(&set), frame_ref(&p));

    // The same set for the two-link device: variant 1, then the fields in declaration order
    // (arrays as their elements, no length prefix), the shaft estimator Filtered (variant 2,
    // cut-off), min_sin_elbow, anchor Released (variant 2).
    let set2 = Frame {
        seq: 2,
        body: Request::SetParams(WireParams {
            device: WireDevice::TwoLink(two_link()),
            ..params()
        }),
    };
    p.truncate(shared);
    p.push(0x01);
    for x in [
        1591.5, 12.0, 0.15, 0.25, 1.0, 0.4, 0.5, 1.5, 0.0, 1.0, 1.0, 0.5, 0.05, 1e-3,
    ] {
        p.extend(f(x));
    }
    p.push(0x02);
    p.extend(f(100.0));
    p.extend(f(0.05));
    p.push(0x02);
    assert_eq!(encode(&set2), frame_ref(&p));

    for (body, payload) in [
        (Request::GetParams, vec![0x05, 0x02]),
        (Request::GetTelemetry, vec![0x05, 0x04]),
        (
            Request::SetWatchdog { period_ms: 200 },
            vec![0x05, 0x05, 0xC8, 0x01],
        ),
        (Request::Reset, vec![0x05, 0x06]),
    ] {
        assert_eq!(encode(&Frame { seq: 5, body }), frame_ref(&payload));
    }
}

#[test]
fn golden_responses() {
    let cmd = Frame {
        seq: 7,
        body: Response::Command(WireCommand {
            output: [-1.5, 0.0],
            status: 4,
        }),
    };
    let mut p = vec![0x07, 0x03];
    p.extend(f(-1.5));
    p.extend(f(0.0));
    p.push(4);
    assert_eq!(encode(&cmd), frame_ref(&p));

    let err = Frame {
        seq: 2,
        body: Response::Error(ErrorCode::NotPassive {
            b: 50.0,
            required_damping: 5.0,
        }),
    };
    let mut p = vec![0x02, 0x05, 0x07];
    for x in [50.0, 5.0] {
        p.extend(f(x));
    }
    assert_eq!(encode(&err), frame_ref(&p));

    let mut board = [0u8; 16];
    board[..3].copy_from_slice(b"abc");
    let hello = Frame {
        seq: 1,
        body: Response::Hello(DeviceInfo {
            protocol: 1,
            firmware: [0, 1, 2],
            board,
            watchdog_ms: 300,
            delay_capacity: 64,
        }),
    };
    let mut p = vec![0x01, 0x00, 0x01, 0, 1, 2];
    p.extend(board);
    p.extend([0xAC, 0x02, 64]);
    assert_eq!(encode(&hello), frame_ref(&p));

    let status = Frame {
        seq: 9,
        body: Response::Status(DeviceStatus {
            telemetry: WireTelemetry {
                position: 0.5,
                velocity: -0.25,
                force: 2.0,
                forward_wave: 1.0,
                backward_wave: -1.0,
                env_position: 0.125,
                env_force: 4.0,
                energy: -0.5,
                status: 1,
            },
            fault: Some(Fault::Watchdog),
            counters: Counters {
                sent: 1,
                received: 2,
                corrupt: 3,
                lost: 4,
                out_of_order: 5,
            },
            two_link: None,
            output: [0.5, -0.25],
            uart_overruns: 6,
            now_ms: 300,
            fed_ms: 7,
            fault_ms: 8,
        }),
    };
    let mut p = vec![0x09, 0x04];
    for x in [0.5, -0.25, 2.0, 1.0, -1.0, 0.125, 4.0] {
        p.extend(f(x));
    }
    p.extend(f(-0.5));
    // status 1, fault Some (01) Watchdog (00), counters 1..5, two_link None (00).
    p.extend([1, 0x01, 0x00, 1, 2, 3, 4, 5, 0x00]);
    // output [0.5, -0.25], uart_overruns 6, now_ms 300 (varint AC 02), fed_ms 7, fault_ms 8.
    let mut tail = Vec::new();
    tail.extend(f(0.5));
    tail.extend(f(-0.25));
    tail.extend([6u8, 0xAC, 0x02, 7, 8]);
    p.extend(&tail);
    assert_eq!(encode(&status), frame_ref(&p));

    // With the two-link detail: Some (01), six f32 pairs, mode [Slip (00), Stick (01)], currents.
    let detail = WireTwoLinkTelemetry {
        joints: [0.5, 1.5],
        handle: [0.0, 0.25],
        brake_speed: [-2.0, 3.0],
        desired: [0.0, -4.0],
        approximated: [0.125, -3.5],
        brake_torque: [-0.75, 0.25],
        mode: [WireMode::Slip, WireMode::Stick],
        currents: [1.5, 0.5],
    };
    let status2 = Frame {
        seq: 9,
        body: match status.body {
            Response::Status(s) => Response::Status(DeviceStatus {
                two_link: Some(detail),
                ..s
            }),
            _ => unreachable!(),
        },
    };
    p.truncate(p.len() - tail.len() - 1);
    p.push(0x01);
    for x in [
        0.5, 1.5, 0.0, 0.25, -2.0, 3.0, 0.0, -4.0, 0.125, -3.5, -0.75, 0.25,
    ] {
        p.extend(f(x));
    }
    p.extend([0x00, 0x01]);
    p.extend(f(1.5));
    p.extend(f(0.5));
    p.extend(&tail);
    assert_eq!(encode(&status2), frame_ref(&p));

    for (body, payload) in [
        (Response::Ack, vec![0x03, 0x01]),
        (Response::Fault(Fault::NonFinite), vec![0x03, 0x06, 0x01]),
        (
            Response::Error(ErrorCode::SafeState(Fault::Watchdog)),
            vec![0x03, 0x05, 0x08, 0x00],
        ),
        (
            // Stiffness is the third parameter name (0 is `Unnamed`, 1 the wave impedance).
            Response::Error(ErrorCode::NonFinite(WireParam::Stiffness)),
            vec![0x03, 0x05, 0x01, 0x02],
        ),
        (
            Response::Error(ErrorCode::VersionMismatch { device: 2 }),
            vec![0x03, 0x05, 0x00, 0x02],
        ),
    ] {
        assert_eq!(encode(&Frame { seq: 3, body }), frame_ref(&payload));
    }
}

#[test]
fn sample_and_command_frame_sizes_follow_from_the_format() {
    // Payload bytes: seq varint + variant 1 + counts (zigzag varints) + hand 2 x 4 + CRC 4
    // (+ status 1 for a command); COBS adds one code byte per started 254-byte block, then the
    // delimiter. Largest: seq = u32::MAX and counts = i32::MIN take 5 bytes each.
    let sample = |seq, c| Frame {
        seq,
        body: Request::Sample(WireSample {
            counts: [c, c],
            hand: [1.5, 1.5],
        }),
    };
    let command = |seq| Frame {
        seq,
        body: Response::Command(WireCommand {
            output: [1.5, 1.5],
            status: 7,
        }),
    };
    assert_eq!(
        encode(&sample(u32::MAX, i32::MIN)).len(),
        5 + 1 + 10 + 8 + 4 + 2
    );
    assert_eq!(encode(&command(u32::MAX)).len(), 5 + 1 + 8 + 1 + 4 + 2);
    // Typical PIL values: seq 1000 (2 bytes), counts 1500 and 0 (2 + 1 bytes).
    let typical = Frame {
        seq: 1000,
        body: Request::Sample(WireSample {
            counts: [1500, 0],
            hand: [3.0, 0.0],
        }),
    };
    assert_eq!(encode(&typical).len(), 2 + 1 + 3 + 8 + 4 + 2);
    assert_eq!(encode(&command(1000)).len(), 2 + 1 + 8 + 1 + 4 + 2);
}

#[test]
fn largest_messages_fit_max_frame() {
    // Worst case: all varints at their maximum length and f32 bytes that are never zero.
    let mut p = params();
    p.estimator = WireEstimator::Filtered { cutoff_hz: 1.0 };
    let n = encode(&Frame {
        seq: u32::MAX,
        body: Request::SetParams(p),
    })
    .len();
    assert!(n <= frame::MAX_FRAME / 2, "SetParams frame is {n} bytes");
    let n2 = encode(&Frame {
        seq: u32::MAX,
        body: Request::SetParams(WireParams {
            device: WireDevice::TwoLink(two_link()),
            ..p
        }),
    })
    .len();
    assert!(
        n2 <= frame::MAX_FRAME,
        "two-link SetParams frame is {n2} bytes"
    );
    let s = encode(&Frame {
        seq: u32::MAX,
        body: Response::Status(DeviceStatus {
            telemetry: WireTelemetry::default(),
            fault: Some(Fault::Watchdog),
            counters: Counters {
                sent: u32::MAX,
                received: u32::MAX,
                corrupt: u32::MAX,
                lost: u32::MAX,
                out_of_order: u32::MAX,
            },
            two_link: Some(WireTwoLinkTelemetry {
                joints: [1.5; 2],
                handle: [1.5; 2],
                brake_speed: [1.5; 2],
                desired: [1.5; 2],
                approximated: [1.5; 2],
                brake_torque: [1.5; 2],
                mode: [WireMode::Stick; 2],
                currents: [1.5; 2],
            }),
            output: [1.5; 2],
            uart_overruns: u32::MAX,
            now_ms: u32::MAX,
            fed_ms: u32::MAX,
            fault_ms: u32::MAX,
        }),
    })
    .len();
    assert!(s <= frame::MAX_FRAME, "Status frame is {s} bytes");
}

/// A float in [-10, 10) for the stream tests.
impl Rng {
    fn f32(&mut self) -> f32 {
        self.unit() * 20.0 - 10.0
    }
}

fn random_request(rng: &mut Rng, seq: u32) -> Frame<Request> {
    let body = match rng.below(4) {
        0 => Request::Sample(WireSample {
            counts: [rng.next() as i32, rng.below(1000) as i32],
            hand: [rng.f32(), rng.f32()],
        }),
        1 => Request::SetParams(WireParams {
            wave_impedance: rng.f32(),
            ..params()
        }),
        2 => Request::SetWatchdog {
            period_ms: rng.below(1000) as u16,
        },
        _ => Request::Hello {
            protocol: rng.below(3) as u16,
        },
    };
    Frame { seq, body }
}

/// Frames, their encoded bytes, and the byte range each frame occupies (delimiter included).
type Stream = (Vec<Frame<Request>>, Vec<u8>, Vec<(usize, usize)>);

/// A long stream of random frames.
fn stream(rng: &mut Rng, n: u32) -> Stream {
    let mut frames = Vec::new();
    let mut bytes = Vec::new();
    let mut spans = Vec::new();
    for seq in 0..n {
        let fr = random_request(rng, seq);
        let start = bytes.len();
        bytes.extend(encode(&fr));
        spans.push((start, bytes.len()));
        frames.push(fr);
    }
    (frames, bytes, spans)
}

#[test]
fn random_chunking_decodes_every_frame() {
    let mut rng = Rng(1);
    let (frames, bytes, _) = stream(&mut rng, 2000);
    for _ in 0..5 {
        let mut dec = Decoder::<{ frame::MAX_FRAME }>::new();
        let mut got = Vec::new();
        let mut i = 0;
        while i < bytes.len() {
            let end = (i + 1 + rng.below(40) as usize).min(bytes.len());
            for &b in &bytes[i..end] {
                if let Some(r) = dec.push::<Frame<Request>>(b) {
                    got.push(r.expect("valid frame"));
                }
            }
            i = end;
        }
        assert_eq!(got, frames);
        assert_eq!(dec.corrupt(), 0);
    }
}

#[test]
fn one_percent_corruption_is_always_rejected() {
    let mut rng = Rng(2);
    let (frames, clean, spans) = stream(&mut rng, 20_000);
    let mut bytes = clean.clone();
    let mut touched = vec![false; bytes.len()];
    for (i, b) in bytes.iter_mut().enumerate() {
        if rng.below(100) == 0 {
            // Replace by a different value, 0x00 included (splits a frame).
            *b ^= 1 + rng.below(255) as u8;
            touched[i] = true;
        }
    }
    // A frame arrives intact iff none of its bytes, delimiter included, and not the delimiter
    // ending the previous frame was changed.
    let intact: Vec<bool> = spans
        .iter()
        .map(|&(s, e)| {
            let prev_ok = s == 0 || !touched[s - 1];
            prev_ok && !touched[s..e].iter().any(|&t| t)
        })
        .collect();
    // Independent count of the decoder's units of work: non-empty runs between 0x00 bytes.
    let segments = bytes.split(|&b| b == 0).filter(|s| !s.is_empty()).count() as u32;
    let trailing_partial = u32::from(bytes.last() != Some(&0));

    let mut dec = Decoder::<{ frame::MAX_FRAME }>::new();
    let mut accepted = Vec::new();
    for &b in &bytes {
        if let Some(Ok(fr)) = dec.push::<Frame<Request>>(b) {
            accepted.push(fr);
        }
    }
    let expected: Vec<_> = frames
        .iter()
        .zip(&intact)
        .filter(|(_, &ok)| ok)
        .map(|(fr, _)| *fr)
        .collect();
    let damaged = intact.iter().filter(|&&ok| !ok).count();
    assert!(
        damaged > 1000,
        "the test must damage many frames: {damaged}"
    );
    assert_eq!(accepted, expected, "exactly the intact frames are accepted");
    assert_eq!(
        dec.received() + dec.corrupt() + trailing_partial,
        segments,
        "every segment is counted once, as good or corrupt"
    );
    assert!(dec.corrupt() as usize >= damaged / 2);

    // Sequence bookkeeping over the accepted frames: the gaps add up to the damaged frames
    // that lie between accepted ones.
    let mut seq = SeqTracker::new();
    let mut c = Counters::default();
    for fr in &accepted {
        assert_ne!(seq.check(fr.seq, &mut c), SeqCheck::Stale);
    }
    let first = accepted.first().unwrap().seq;
    let last = accepted.last().unwrap().seq;
    let damaged_inside = (first..=last).filter(|&s| !intact[s as usize]).count() as u32;
    assert_eq!(c.lost, damaged_inside);
}

#[test]
fn garbage_then_resync() {
    let mut rng = Rng(3);
    let mut dec = Decoder::<{ frame::MAX_FRAME }>::new();
    // 10 kB of random bytes (some of them 0x00), then a good frame: no panic, the frame is
    // accepted, the garbage counted corrupt.
    for _ in 0..10_000 {
        let _ = dec.push::<Frame<Request>>(rng.next() as u8);
    }
    let good = random_request(&mut rng, 77);
    let mut out = None;
    for b in std::iter::once(0).chain(encode(&good)) {
        if let Some(r) = dec.push::<Frame<Request>>(b) {
            out = Some(r);
        }
    }
    assert_eq!(out, Some(Ok(good)));
    assert!(dec.corrupt() > 0);
}

#[test]
fn over_long_frame_is_overflow_then_next_frame_decodes() {
    let mut dec = Decoder::<32>::new();
    for _ in 0..100 {
        assert_eq!(dec.push::<Frame<Request>>(0x55), None);
    }
    assert_eq!(
        dec.push::<Frame<Request>>(0),
        Some(Err(DecodeError::Overflow))
    );
    let good = Frame {
        seq: 1,
        body: Request::Reset,
    };
    let mut out = None;
    for b in encode(&good) {
        out = dec.push::<Frame<Request>>(b).or(out);
    }
    assert_eq!(out, Some(Ok(good)));
}

#[test]
fn flipped_bit_in_a_frame_fails_the_crc_or_the_encoding() {
    // Every single-bit error inside a frame must be rejected (CRC-32C detects all of them).
    let fr = random_request(&mut Rng(4), 12345);
    let clean = encode(&fr);
    for i in 0..clean.len() - 1 {
        for bit in 0..8 {
            let mut b = clean.clone();
            b[i] ^= 1 << bit;
            let mut dec = Decoder::<{ frame::MAX_FRAME }>::new();
            for &x in &b {
                if let Some(Ok(got)) = dec.push::<Frame<Request>>(x) {
                    panic!("accepted corrupted frame {got:?} (byte {i}, bit {bit})");
                }
            }
        }
    }
}

#[test]
fn trailing_bytes_after_crc_are_rejected() {
    // A valid payload + CRC with one extra byte appended before COBS: from_bytes would accept
    // it; the decoder must not.
    let payload = [0x01, 0x06];
    let mut p = payload.to_vec();
    p.extend(crc32c_ref(&payload).to_le_bytes());
    p.push(0x42);
    let mut dec = Decoder::<{ frame::MAX_FRAME }>::new();
    let mut out = None;
    for b in cobs_ref(&p) {
        out = dec.push::<Frame<Request>>(b).or(out);
    }
    assert_eq!(out, Some(Err(DecodeError::Trailing)));
}

#[test]
fn sequence_tracker_counts_gaps_duplicates_and_wraps() {
    let mut t = SeqTracker::new();
    let mut c = Counters::default();
    assert_eq!(t.check(u32::MAX - 1, &mut c), SeqCheck::InOrder);
    assert_eq!(t.check(u32::MAX, &mut c), SeqCheck::InOrder);
    assert_eq!(t.check(2, &mut c), SeqCheck::Gap(2)); // 0 and 1 missing across the wrap
    assert_eq!(t.check(2, &mut c), SeqCheck::Stale);
    assert_eq!(t.check(1, &mut c), SeqCheck::Stale);
    assert_eq!(t.check(3, &mut c), SeqCheck::InOrder);
    assert_eq!((c.lost, c.out_of_order), (2, 2));
}

proptest! {
    // 2000 cases: COBS round trip and agreement with the reference encoder, runs past 254 included.
    #![proptest_config(ProptestConfig::with_cases(2000))]
    #[test]
    fn cobs_round_trip(data in proptest::collection::vec(prop_oneof![Just(0u8), 1u8..=255], 0..700)) {
        let mut out = vec![0u8; data.len() + data.len() / 254 + 2];
        let n = frame::cobs_encode(&data, &mut out).expect("worst-case size fits");
        prop_assert_eq!(&out[..n], &cobs_ref(&data)[..]);
        prop_assert!(!out[..n - 1].contains(&0));
        let mut back = out[..n - 1].to_vec();
        let m = frame::cobs_decode_in_place(&mut back).expect("valid");
        prop_assert_eq!(&back[..m], &data[..]);
        // One byte short of the worst case size must be refused, never overrun.
        if n > 1 {
            prop_assert_eq!(frame::cobs_encode(&data, &mut out[..n - 1]), None);
        }
    }
}

proptest! {
    // 2000 cases of arbitrary byte soup mixed with valid frames: the decoder never panics,
    // and each valid frame that follows a delimiter is decoded.
    #![proptest_config(ProptestConfig::with_cases(2000))]
    #[test]
    fn decoder_never_panics_and_resyncs(
        garbage in proptest::collection::vec(any::<u8>(), 0..400),
        seq in any::<u32>(),
        counts in any::<[i32; 2]>(),
        hand in any::<[f32; 2]>(),
    ) {
        let good = Frame { seq, body: Request::Sample(WireSample { counts, hand }) };
        let mut dec = Decoder::<{ frame::MAX_FRAME }>::new();
        for &b in &garbage {
            let _ = dec.push::<Frame<Request>>(b);
        }
        let mut out = None;
        for b in std::iter::once(0).chain(encode(&good)) {
            out = dec.push::<Frame<Request>>(b).or(out);
        }
        let got = out.expect("a result").expect("valid frame");
        prop_assert_eq!(got.seq, seq);
        match got.body {
            Request::Sample(s) => {
                prop_assert_eq!(s.counts, counts);
                prop_assert_eq!(s.hand[0].to_bits(), hand[0].to_bits());
                prop_assert_eq!(s.hand[1].to_bits(), hand[1].to_bits());
            }
            other => prop_assert!(false, "wrong body {:?}", other),
        }
    }
}

#[test]
fn crc32c_is_the_castagnoli_crc() {
    // The check value of the CRC catalogue (CRC-32/ISCSI), and the bitwise reference above.
    assert_eq!(frame::crc32c(b"123456789"), 0xE306_9283);
    let mut rng = Rng(7);
    for n in 0..300 {
        let data: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
        assert_eq!(frame::crc32c(&data), crc32c_ref(&data));
    }
}
