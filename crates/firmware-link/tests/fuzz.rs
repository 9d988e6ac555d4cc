//! Seeded, deterministic fuzzing of the decoder and of the device handler, at the scale of the
//! bytes a device sees in minutes of running: 10^6 random and corrupted inputs to the decoder,
//! 10^6 random requests with a valid CRC to the device. Nothing panics, no frame is accepted
//! whose payload differs from what was sent, every output is finite and inside its limits, and
//! it is zero whenever a fault is latched.

mod common;

use common::{encode, info, Rng};
use firmware_link::device::{Controller, Device};
use firmware_link::frame::{self, Decoder, Frame, MAX_FRAME};
use firmware_link::wire::*;
use wtdr_core::controller::{Config, Device as ControllerDevice, Method, Params};
use wtdr_core::two_link::TwoLinkParams;
use wtdr_core::velocity::Estimator;

/// The fuzzers' draws on top of the shared generator.
impl Rng {
    /// A float from the values that break arithmetic as often as from ordinary ones.
    fn real(&mut self, typical: f32) -> f32 {
        match self.below(12) {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => f32::NEG_INFINITY,
            3 => f32::MAX,
            4 => -f32::MAX,
            5 => 0.0,
            6 => -0.0,
            7 => f32::MIN_POSITIVE / 4.0,
            8 => f32::from_bits(self.next() as u32),
            _ => typical * (4.0 * self.unit() - 2.0),
        }
    }
    /// Mostly the nominal value, sometimes scaled, sometimes broken.
    fn around(&mut self, nominal: f32) -> f32 {
        match self.below(8) {
            0 => self.real(nominal),
            1 => nominal * (0.25 + 4.0 * self.unit()),
            _ => nominal,
        }
    }
    fn counts(&mut self) -> i32 {
        match self.below(10) {
            0 => self.next() as i32,
            1 => i32::MAX,
            2 => i32::MIN,
            _ => self.below(40_000) as i32 - 20_000,
        }
    }
}

fn estimator(rng: &mut Rng) -> Estimator {
    match rng.below(4) {
        0 => Estimator::Backward,
        1 => Estimator::Filtered {
            cutoff_hz: rng.around(100.0),
        },
        _ => Estimator::Tustin,
    }
}

/// A parameter set near one of the two scenes, often valid, sometimes not.
fn params(rng: &mut Rng) -> WireParams {
    let method = [
        Method::Wtdr,
        Method::Conventional,
        Method::Tdpa,
        Method::TdpaVelocity,
    ][rng.below(4) as usize];
    let base = Params {
        estimator: estimator(rng),
        ..Params::default()
    };
    let p = if rng.chance(2) {
        let d = TwoLinkParams::default();
        let mut t = d;
        t.counts_per_radian = rng.around(1591.5);
        t.shaft_angle_limit = rng.around(12.0);
        t.brake.max_torque = rng.around(d.brake.max_torque);
        t.brake.torque_per_amp = rng.around(d.brake.torque_per_amp);
        t.min_sin_elbow = rng.around(d.min_sin_elbow);
        t.home.x = rng.around(d.home.x);
        t.counts_per_radian = rng.around(1591.5);
        t.shaft_angle_limit = rng.around(12.0);
        Params {
            wall_position: 0.151,
            device: ControllerDevice::TwoLink(t),
            ..base
        }
    } else {
        base
    };
    let p = Params {
        wave_impedance: rng.around(p.wave_impedance),
        stiffness: rng.around(p.stiffness),
        wall_damping: if rng.chance(4) { rng.around(5.0) } else { 0.0 },
        period: rng.around(p.period),
        force_limit: rng.around(p.force_limit),
        delay: if rng.chance(8) { rng.around(2e-3) } else { 0.0 },
        ..p
    };
    (method, p).into()
}

fn request(rng: &mut Rng) -> Request {
    match rng.below(100) {
        0..=59 => Request::Sample(WireSample {
            counts: [rng.counts(), rng.counts()],
            hand: [
                if rng.chance(20) { rng.real(10.0) } else { 0.0 },
                if rng.chance(20) { rng.real(1.0) } else { 0.0 },
            ],
        }),
        60..=69 => Request::SetParams(params(rng)),
        70..=77 => Request::Reset,
        78..=83 => Request::GetTelemetry,
        84..=87 => Request::GetParams,
        88..=91 => Request::SetWatchdog {
            period_ms: match rng.below(3) {
                0 => rng.next() as u16,
                _ => rng.below(60) as u16,
            },
        },
        92..=95 => Request::Hello {
            protocol: PROTOCOL_VERSION + (rng.below(8) == 0) as u16,
        },
        _ => Request::TestFault(
            [TestFault::Panic, TestFault::HardFault, TestFault::Stall][rng.below(3) as usize],
        ),
    }
}

/// The outputs' limits of the active parameters: the force limit on the 1-DOF axis (the second
/// axis unused), brake currents in [0, max torque / torque per amp].
fn within_limits(p: &WireParams, out: [f32; AXES]) -> bool {
    match p.device {
        WireDevice::OneDof(_) => out[0].abs() <= p.force_limit && out[1] == 0.0,
        WireDevice::TwoLink(t) => {
            let max = t.brake_max_torque / t.brake_torque_per_amp;
            out.iter().all(|&i| (0.0..=max).contains(&i))
        }
    }
}

/// The frame as postcard's own serializer writes it (the crate's serializer is its own, with
/// checked writes only, and must write the same bytes).
fn postcard_frame<T: serde::Serialize>(f: &T) -> Vec<u8> {
    let mut raw = [0u8; 2 * MAX_FRAME];
    let mut p = postcard::to_slice(f, &mut raw).unwrap().to_vec();
    p.extend(frame::crc32c(&p).to_le_bytes());
    let mut out = [0u8; 2 * MAX_FRAME];
    let n = frame::cobs_encode(&p, &mut out).unwrap();
    out[..n].to_vec()
}

/// Corrupts one frame (COBS data and delimiter): bit flips, a byte changed, inserted or
/// deleted, truncation. The result always differs from the input.
fn corrupt(rng: &mut Rng, good: &[u8]) -> Vec<u8> {
    let body = &good[..good.len() - 1];
    let mut bad = body.to_vec();
    match rng.below(5) {
        0 | 1 => {
            for _ in 0..=rng.below(4) {
                let i = rng.below(bad.len() as u64) as usize;
                bad[i] ^= 1 << rng.below(8);
            }
        }
        2 => {
            let i = rng.below(bad.len() as u64) as usize;
            bad.insert(i, rng.next() as u8 | 1);
        }
        3 if bad.len() > 1 => {
            bad.remove(rng.below(bad.len() as u64) as usize);
        }
        _ => bad.truncate(rng.below(bad.len() as u64) as usize),
    }
    if bad == body {
        bad.push(0x55);
    }
    bad.push(0);
    bad
}

#[test]
fn a_million_random_and_corrupted_inputs_never_get_a_changed_frame_through_the_decoder() {
    const CASES: usize = 1_000_000;
    let mut rng = Rng(0x5EED_0001);
    let mut dec = Decoder::<MAX_FRAME>::new();
    let pool: Vec<(Frame<Request>, Vec<u8>)> = (0..4096)
        .map(|i| {
            let f = Frame {
                seq: if i % 3 == 0 { rng.next() as u32 } else { i },
                body: request(&mut rng),
            };
            let bytes = encode(&f);
            (f, bytes)
        })
        .collect();
    let (mut rejected, mut accepted_good) = (0usize, 0usize);
    for case in 0..CASES {
        let (sent, good) = &pool[rng.below(pool.len() as u64) as usize];
        let input = if case % 4 == 0 {
            // Line noise: random bytes, zeros included, then a delimiter.
            let n = rng.below(2 * MAX_FRAME as u64) as usize;
            let mut v: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
            v.push(0);
            v
        } else {
            corrupt(&mut rng, good)
        };
        for &b in &input {
            match dec.push::<Frame<Request>>(b) {
                None => {}
                Some(Err(_)) => rejected += 1,
                // The CRC covers the payload, so an accepted frame must be what was sent; a
                // corruption that decodes to the same bytes would be harmless, and none does.
                Some(Ok(f)) => panic!("case {case}: accepted {f:?} (sent {sent:?})"),
            }
        }
        // Every few cases a good frame right after the garbage: the decoder has resynchronised.
        if case % 8 == 0 {
            let mut got = None;
            for &b in good {
                got = dec.push::<Frame<Request>>(b).or(got);
            }
            // Compared as bytes: NaN fields make `==` on the values false.
            let got = got.expect("a frame").expect("a valid frame");
            assert_eq!(encode(&got), *good, "case {case}: {sent:?} after garbage");
            accepted_good += 1;
        }
    }
    assert!(
        rejected >= CASES,
        "{rejected} rejections for {CASES} inputs"
    );
    assert_eq!(accepted_good, CASES / 8);
    assert_eq!(dec.received() as usize, accepted_good);
}

fn reply_of(bytes: &[u8]) -> Frame<Response> {
    let mut d = Decoder::<MAX_FRAME>::new();
    bytes
        .iter()
        .find_map(|&b| d.push::<Frame<Response>>(b))
        .unwrap()
        .unwrap()
}

#[test]
fn a_million_random_valid_requests_leave_every_output_finite_within_limits_and_zero_in_a_fault() {
    const CASES: u32 = 1_000_000;
    let mut rng = Rng(0x5EED_0002);
    let mut dev = Device::new(
        Config::new(Method::Wtdr, &Params::default()).unwrap(),
        info("fuzz", 20),
    );
    let mut out = [0u8; MAX_FRAME];
    let mut dec = Decoder::<MAX_FRAME>::new();
    let (mut now, mut seq) = (0u32, 0u32);
    let (mut commands, mut faulted, mut refused) = (0u32, 0u32, 0u32);
    for case in 0..CASES {
        now = now.wrapping_add(match rng.below(100) {
            0 => 10 + rng.below(1000) as u32,
            1 => rng.next() as u32,
            _ => rng.below(3) as u32,
        });
        if dev.poll(now, &mut out).is_some() {
            assert_eq!(dev.fault(), Some(Fault::Watchdog));
        }
        seq = match rng.below(20) {
            0 => seq.wrapping_sub(rng.below(4) as u32),
            1 => rng.next() as u32,
            _ => seq.wrapping_add(1),
        };
        let req = Frame {
            seq,
            body: request(&mut rng),
        };
        let mut replies = 0;
        let bytes = encode(&req);
        assert_eq!(bytes, postcard_frame(&req), "case {case}: {req:?}");
        for &b in &bytes {
            if let Some(bytes) = dev.on_byte(b, now, &mut out) {
                replies += 1;
                let mut reply = None;
                for &c in bytes {
                    reply = dec.push::<Frame<Response>>(c).or(reply);
                }
                assert_eq!(bytes, postcard_frame(&reply_of(bytes)), "case {case}");
                let reply = reply.expect("a whole frame").expect("a valid frame");
                assert_eq!(reply.seq, seq, "case {case}: reply to {req:?}");
                match reply.body {
                    Response::Command(c) => {
                        commands += 1;
                        let p = Controller::params(dev.controller());
                        assert!(
                            within_limits(&p, c.output),
                            "case {case}: {:?} outside the limits of {p:?}",
                            c.output
                        );
                    }
                    Response::Error(ErrorCode::SafeState(_)) => faulted += 1,
                    Response::Error(_) => refused += 1,
                    _ => {}
                }
            }
        }
        assert_eq!(replies, 1, "case {case}: {req:?}");
        let o = dev.output();
        assert!(o.iter().all(|x| x.is_finite()), "case {case}: {o:?}");
        assert!(
            within_limits(&Controller::params(dev.controller()), o),
            "case {case}"
        );
        if dev.fault().is_some() {
            assert_eq!(o, [0.0, 0.0], "case {case}: output held in the safe state");
        }
    }
    // The mix exercised stepping, the safe state and refusals, each many times.
    assert!(commands > 100_000, "{commands} commands");
    assert!(faulted > 10_000, "{faulted} safe-state replies");
    assert!(refused > 10_000, "{refused} refusals");
}

/// The crate's deserializer against postcard's own: corrupted request payloads (bits flipped,
/// bytes changed, truncated, extended), each framed with a valid CRC right after the bytes
/// postcard takes. Where postcard decodes a frame the decoder accepts it with the very bytes,
/// and where postcard rejects it the decoder does too, as `Payload`.
#[test]
fn the_decoder_accepts_and_rejects_exactly_what_postcard_does() {
    const CASES: usize = 200_000;
    let mut rng = Rng(0x5EED_0003);
    let (mut accepted, mut rejected) = (0usize, 0usize);
    for case in 0..CASES {
        let f = Frame {
            seq: rng.next() as u32,
            body: request(&mut rng),
        };
        let mut raw = [0u8; 2 * MAX_FRAME];
        let mut p = postcard::to_slice(&f, &mut raw).unwrap().to_vec();
        match rng.below(4) {
            0 => {
                let i = rng.below(p.len() as u64) as usize;
                p[i] ^= 1 << rng.below(8);
            }
            1 => {
                let i = rng.below(p.len() as u64) as usize;
                p[i] = rng.next() as u8;
            }
            2 => p.truncate(rng.below(p.len() as u64) as usize),
            _ => p.extend((0..rng.below(8)).map(|_| rng.next() as u8)),
        }
        let (body, want) = match postcard::take_from_bytes::<Frame<Request>>(&p) {
            Ok((v, rest)) => (p[..p.len() - rest.len()].to_vec(), Some(v)),
            Err(_) => (p.clone(), None),
        };
        let mut payload = body.clone();
        payload.extend(frame::crc32c(&body).to_le_bytes());
        let mut cobs = [0u8; 3 * MAX_FRAME];
        let n = frame::cobs_encode(&payload, &mut cobs).unwrap();
        // Without the delimiter, as the decoder hands a frame to `decode_in_place`.
        let got = frame::decode_in_place::<Frame<Request>>(&mut cobs[..n - 1]);
        match (want, got) {
            // Compared as bytes: NaN fields make `==` on the values false.
            (Some(want), Ok(got)) => {
                assert_eq!(encode(&got), encode(&want), "case {case}: {p:02x?}");
                accepted += 1;
            }
            (None, Err(frame::DecodeError::Payload)) => rejected += 1,
            (want, got) => panic!("case {case}: postcard {want:?}, decoder {got:?} on {p:02x?}"),
        }
    }
    assert!(
        accepted > CASES / 10 && rejected > CASES / 10,
        "{accepted} {rejected}"
    );
}
