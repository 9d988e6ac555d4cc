//! The device handler as a state machine: for any sequence of requests it answers every valid
//! frame exactly once with the request's sequence number, holds zero outputs whenever it is in
//! its safe state, and never panics, with the 1-DOF and the two-link device.

mod common;

use common::framed;
use firmware_link::device::{Device, Port, RX_BYTES_PER_PASS};
use firmware_link::frame::{Decoder, Frame, MAX_FRAME};
use firmware_link::wire::*;
use proptest::prelude::*;
use wtdr_core::controller::{Config, Device as ControllerDevice, Method, Params};

fn request() -> impl Strategy<Value = Request> {
    let real = prop_oneof![
        4 => -0.01f32..0.01,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
    ];
    prop_oneof![
        8 => (any::<[i16; 2]>(), [real.clone(), real.clone()]).prop_map(|(c, hand)| {
            Request::Sample(WireSample { counts: [i32::from(c[0]), i32::from(c[1])], hand })
        }),
        1 => (0.5f32..60.0, prop_oneof![Just(1e4f32), Just(f32::NAN), Just(-1.0)]).prop_map(
            |(b, k)| {
                let p: WireParams = (
                    Method::Wtdr,
                    Params { wave_impedance: b, stiffness: k, ..Params::default() },
                ).into();
                Request::SetParams(p)
            }
        ),
        1 => (0.5f32..60.0, prop_oneof![Just(1e4f32), Just(f32::NAN)], any::<bool>()).prop_map(
            |(b, k, conventional)| {
                // The two-link brake device (counts per shaft radian, shaft-angle limit in rad).
                let method = if conventional { Method::Conventional } else { Method::Wtdr };
                let p: WireParams = (
                    method,
                    Params {
                        wave_impedance: b,
                        stiffness: k,
                        wall_position: 0.151,
                        device: ControllerDevice::TwoLink(common::two_link()),
                        ..Params::default()
                    },
                )
                    .into();
                Request::SetParams(p)
            }
        ),
        1 => Just(Request::GetTelemetry),
        1 => Just(Request::GetParams),
        1 => Just(Request::Reset),
        1 => (0u16..3).prop_map(|d| Request::Hello { protocol: PROTOCOL_VERSION + d }),
        1 => (0u16..50).prop_map(|period_ms| Request::SetWatchdog { period_ms }),
    ]
}

proptest! {
    // 300 cases of up to 40 requests, with time advancing 0-30 ms between them so the
    // watchdog trips in some of them.
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn every_request_is_answered_once_and_the_safe_state_holds_zero(
        steps in proptest::collection::vec((request(), 0u32..30), 1..40),
    ) {
        let mut dev = Device::new(Config::new(Method::Wtdr, &Params::default()).unwrap(), common::info("prop", 20));
        let mut out = [0u8; MAX_FRAME];
        let mut now = 0u32;
        for (seq, (req, dt)) in steps.into_iter().enumerate() {
            now += dt;
            if let Some(report) = dev.poll(now, &mut out) {
                let mut d = Decoder::<MAX_FRAME>::new();
                let mut got = None;
                for &b in report {
                    got = d.push::<Frame<Response>>(b).or(got);
                }
                prop_assert_eq!(got.unwrap().unwrap().body, Response::Fault(Fault::Watchdog));
            }
            let bytes = framed(seq as u32, req);
            let mut replies = Vec::new();
            for &b in &bytes {
                if let Some(r) = dev.on_byte(b, now, &mut out) {
                    replies.push(r.to_vec());
                }
            }
            prop_assert_eq!(replies.len(), 1, "one reply to {:?}", req);
            let mut d = Decoder::<MAX_FRAME>::new();
            let mut reply = None;
            for &b in &replies[0] {
                reply = d.push::<Frame<Response>>(b).or(reply);
            }
            let reply = reply.unwrap().unwrap();
            prop_assert_eq!(reply.seq, seq as u32);
            if dev.fault().is_some() {
                prop_assert_eq!(dev.output(), [0.0, 0.0]);
            }
            prop_assert!(dev.output().iter().all(|o| o.is_finite()));
            if let (Request::Sample(_), Some(f)) = (req, dev.fault()) {
                prop_assert_eq!(reply.body, Response::Error(ErrorCode::SafeState(f)));
            }
        }
    }
}

/// Valid parameter sets of both devices over their ranges: for WTDR on the 1-DOF device b is a
/// multiple of kT inside the band of eq. (29), 0.333 kT < b < 3.579 kT.
fn valid_params() -> impl Strategy<Value = (Method, Params)> {
    let method = prop_oneof![
        Just(Method::Wtdr),
        Just(Method::Conventional),
        Just(Method::Tdpa),
        Just(Method::TdpaVelocity)
    ];
    (
        method,
        1e2f32..1e5,
        0.4f32..3.5,
        1.0f32..200.0,
        any::<bool>(),
        (0.1f32..5.0, 0.1f32..2.0),
    )
        .prop_map(
            |(method, k, b_kt, force_limit, two_link, (max_torque, per_amp))| {
                let p = Params {
                    stiffness: k,
                    wave_impedance: b_kt * k * 1e-3,
                    force_limit,
                    ..Params::default()
                };
                if two_link {
                    let mut t = common::two_link();
                    t.brake.max_torque = max_torque;
                    t.brake.torque_per_amp = per_amp;
                    let method = if method == Method::Wtdr {
                        Method::Wtdr
                    } else {
                        Method::Conventional
                    };
                    let p = Params {
                        wall_position: 0.151,
                        estimator: wtdr_core::velocity::Estimator::Filtered { cutoff_hz: 300.0 },
                        device: ControllerDevice::TwoLink(t),
                        ..p
                    };
                    (method, p)
                } else {
                    (method, p)
                }
            },
        )
}

proptest! {
    // 10^5 random states: a valid parameter set, then up to 12 samples from anywhere in the
    // encoder range the device can be in (and hand readings up to 50 N or N·m); the state after
    // each sample is a random state of the controller.
    #![proptest_config(ProptestConfig {
        cases: 100_000,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5EED_0003),
        ..ProptestConfig::default()
    })]
    #[test]
    fn brake_currents_stay_in_zero_to_max_and_the_force_within_its_limit(
        (method, p) in valid_params(),
        samples in proptest::collection::vec(
            ((-30_000i32..30_000, -30_000i32..30_000), (-50f32..50.0, -5f32..5.0)), 1..12),
    ) {
        let wire: WireParams = (method, p).into();
        let mut dev = Device::new(Config::new(Method::Wtdr, &Params::default()).unwrap(), common::info("prop", 20));
        let reply = dev.handle(Frame { seq: 0, body: Request::SetParams(wire) }, 0);
        prop_assume!(reply.body == Response::Ack, "refused: {:?}", reply.body);
        for (i, ((c0, c1), (h0, h1))) in samples.into_iter().enumerate() {
            let s = WireSample { counts: [c0, c1], hand: [h0, h1] };
            let reply = dev.handle(Frame { seq: i as u32 + 1, body: Request::Sample(s) }, i as u32);
            let Response::Command(c) = reply.body else {
                // A fault (e.g. beyond the position limit) holds zero.
                prop_assert_eq!(dev.output(), [0.0, 0.0]);
                continue;
            };
            prop_assert_eq!(c.output, dev.output());
            match p.device {
                ControllerDevice::OneDof(_) => {
                    prop_assert!(c.output[0].abs() <= p.force_limit, "{:?}", c.output);
                }
                ControllerDevice::TwoLink(t) => {
                    let max = t.brake.max_torque / t.brake.torque_per_amp;
                    prop_assert!(c.output.iter().all(|i| (0.0..=max).contains(i)), "{:?} max {}", c.output, max);
                }
            }
        }
    }
}

fn device(watchdog_ms: u16) -> Device<Config> {
    let mut i = common::info("prop", 20);
    i.watchdog_ms = watchdog_ms;
    Device::new(Config::new(Method::Wtdr, &Params::default()).unwrap(), i)
}

fn req(dev: &mut Device<Config>, seq: u32, body: Request, now: u32) -> Response {
    dev.handle(Frame { seq, body }, now).body
}

/// 3.5 mm into the default wall (10^6 counts per metre).
const PRESS: WireSample = WireSample {
    counts: [3500, 0],
    hand: [0.0, 0.0],
};

#[test]
#[cfg_attr(feature = "bench-no-watchdog", ignore = "a build without the watchdog")]
fn the_watchdog_is_armed_by_a_parameter_set_and_trips_one_ms_after_its_period() {
    let mut dev = device(10);
    let mut out = [0u8; MAX_FRAME];
    assert!(!dev.armed());
    assert!(
        dev.poll(1_000, &mut out).is_none(),
        "unarmed before any parameters"
    );
    let p: WireParams = (Method::Wtdr, Params::default()).into();
    assert_eq!(
        req(&mut dev, 1, Request::SetParams(p), 1_000),
        Response::Ack
    );
    assert!(dev.armed());
    // No sample ever came: the period runs from the parameter set.
    assert!(dev.poll(1_010, &mut out).is_none());
    assert!(dev.poll(1_011, &mut out).is_some());
    assert_eq!(dev.fault(), Some(Fault::Watchdog));
}

#[test]
#[cfg_attr(feature = "bench-no-watchdog", ignore = "a build without the watchdog")]
fn only_fresh_samples_feed_the_watchdog() {
    let mut dev = device(10);
    let mut out = [0u8; MAX_FRAME];
    assert_eq!(req(&mut dev, 1, Request::Reset, 0), Response::Ack);
    let Response::Command(c) = req(&mut dev, 2, Request::Sample(PRESS), 5) else {
        panic!("no command");
    };
    assert!(c.output[0] != 0.0);
    // Telemetry, parameter reads, a repeated sample and a watchdog change do not feed it.
    for (t, seq, body) in [
        (8, 3, Request::GetTelemetry),
        (10, 4, Request::GetParams),
        (12, 2, Request::Sample(PRESS)),
        (14, 5, Request::SetWatchdog { period_ms: 10 }),
    ] {
        assert!(dev.poll(t, &mut out).is_none());
        req(&mut dev, seq, body, t);
    }
    assert!(dev.poll(15, &mut out).is_none(), "10 ms after the sample");
    assert!(dev.poll(16, &mut out).is_some(), "11 ms after the sample");
    assert_eq!(dev.output(), [0.0, 0.0]);
}

#[test]
fn a_duplicate_or_late_sample_gets_the_previous_command_without_a_step() {
    let mut dev = device(100);
    let first = req(&mut dev, 1, Request::Sample(PRESS), 0);
    let moved = WireSample {
        counts: [4000, 0],
        ..PRESS
    };
    let second = req(&mut dev, 2, Request::Sample(moved), 1);
    assert_ne!(first, second);
    let before = dev
        .handle(
            Frame {
                seq: 3,
                body: Request::GetTelemetry,
            },
            1,
        )
        .body;
    // Seq 2 again (a duplicate) and seq 1 (late): both get the command of seq 2.
    assert_eq!(req(&mut dev, 2, Request::Sample(PRESS), 2), second);
    assert_eq!(req(&mut dev, 1, Request::Sample(moved), 2), second);
    let after = dev
        .handle(
            Frame {
                seq: 4,
                body: Request::GetTelemetry,
            },
            2,
        )
        .body;
    let (Response::Status(b), Response::Status(a)) = (before, after) else {
        panic!("no status");
    };
    assert_eq!(a.telemetry, b.telemetry, "the controller did not step");
    assert_eq!(a.counters.out_of_order, b.counters.out_of_order + 2);
}

#[test]
#[cfg_attr(feature = "bench-no-watchdog", ignore = "a build without the watchdog")]
fn set_watchdog_accepts_the_protocol_range_only() {
    let mut dev = device(100);
    for bad in [0, WATCHDOG_MAX_MS + 1, u16::MAX] {
        assert_eq!(
            req(&mut dev, 1, Request::SetWatchdog { period_ms: bad }, 0),
            Response::Error(ErrorCode::WatchdogPeriod {
                min_ms: WATCHDOG_MIN_MS,
                max_ms: WATCHDOG_MAX_MS
            })
        );
        assert_eq!(dev.watchdog_ms(), 100);
    }
    for good in [WATCHDOG_MIN_MS, WATCHDOG_MAX_MS] {
        assert_eq!(
            req(&mut dev, 1, Request::SetWatchdog { period_ms: good }, 0),
            Response::Ack
        );
        assert_eq!(dev.watchdog_ms(), good);
    }
    // Only the test build brings a fault about on request.
    let fault = Request::TestFault(TestFault::Panic);
    if cfg!(feature = "test-faults") {
        assert_eq!(req(&mut dev, 2, fault, 0), Response::Ack);
        assert_eq!(dev.test_fault(), Some(TestFault::Panic));
    } else {
        assert_eq!(
            req(&mut dev, 2, fault, 0),
            Response::Error(ErrorCode::Unsupported)
        );
        assert_eq!(dev.test_fault(), None);
    }
}

#[test]
fn malformed_requests_get_an_error_reply_naming_the_reason() {
    let mut dev = device(100);
    let mut out = [0u8; MAX_FRAME];
    req(&mut dev, 6, Request::GetParams, 0);
    let good = framed(7, Request::Reset);
    let mut flipped = good.clone();
    flipped[3] ^= 0x04;
    for (bytes, why) in [
        (flipped, firmware_link::DecodeError::Crc),
        (vec![0x05, 0x01, 0x00], firmware_link::DecodeError::Cobs),
        (
            [vec![0x55; 300], vec![0]].concat(),
            firmware_link::DecodeError::Overflow,
        ),
    ] {
        let mut replies = Vec::new();
        for b in bytes {
            if let Some(r) = dev.on_byte(b, 0, &mut out) {
                replies.push(r.to_vec());
            }
        }
        assert_eq!(replies.len(), 1);
        let mut d = Decoder::<MAX_FRAME>::new();
        let reply = replies[0]
            .iter()
            .find_map(|&b| d.push::<Frame<Response>>(b))
            .unwrap()
            .unwrap();
        // The sequence number the device expected next: 7.
        assert_eq!(reply.seq, 7);
        assert_eq!(reply.body, Response::Error(ErrorCode::Malformed(why)));
    }
}

/// A byte source that never runs dry, and a sink that counts what is sent.
struct Flood {
    bytes: Vec<u8>,
    at: usize,
    read: usize,
    replies: usize,
}

impl Port for Flood {
    fn read(&mut self) -> Option<u8> {
        let b = self.bytes[self.at % self.bytes.len()];
        self.at += 1;
        self.read += 1;
        Some(b)
    }
    fn write_all(&mut self, _bytes: &[u8]) {
        self.replies += 1;
    }
}

#[test]
fn a_pass_reads_a_bounded_number_of_bytes_and_sends_at_most_one_reply_and_the_report() {
    let sample = framed(1, Request::GetTelemetry);
    for bytes in [vec![0x55u8], vec![0u8], vec![0x11, 0x00], sample] {
        let mut dev = device(10);
        let mut out = [0u8; MAX_FRAME];
        let mut port = Flood {
            bytes,
            at: 0,
            read: 0,
            replies: 0,
        };
        for pass in 0..100 {
            let (r0, s0) = (port.read, port.replies);
            dev.pass(&mut port, pass, &mut out);
            assert!(port.read - r0 <= RX_BYTES_PER_PASS);
            assert!(
                port.replies - s0 <= 2,
                "one reply and one watchdog report at most"
            );
        }
    }
}

#[test]
fn uart_overruns_are_counted_and_reported() {
    let mut dev = device(100);
    dev.note_uart_overruns(2);
    dev.note_uart_overruns(0);
    dev.note_uart_overruns(3);
    let Response::Status(st) = req(&mut dev, 1, Request::GetTelemetry, 7) else {
        panic!("no status");
    };
    assert_eq!((st.uart_overruns, st.now_ms), (5, 7));
}
