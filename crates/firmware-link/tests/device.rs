//! The device handler as a state machine: for any sequence of requests it answers every valid
//! frame exactly once with the request's sequence number, holds zero outputs whenever it is in
//! its safe state, and never panics, with the 1-DOF and the two-link device.

use firmware_link::device::{board_name, Device};
use firmware_link::frame::{self, Decoder, Frame, MAX_FRAME};
use firmware_link::wire::*;
use proptest::prelude::*;
use wtdr_core::controller::{Config, Device as ControllerDevice, Method, Params};
use wtdr_core::two_link::TwoLinkParams;

fn info() -> DeviceInfo {
    DeviceInfo {
        protocol: PROTOCOL_VERSION,
        firmware: [0, 1, 0],
        board: board_name("prop"),
        watchdog_ms: 20,
        delay_capacity: 64,
    }
}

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
                        device: ControllerDevice::TwoLink(TwoLinkParams {
                            counts_per_radian: 1591.5,
                            shaft_angle_limit: 12.0,
                            ..TwoLinkParams::default()
                        }),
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
        let mut dev = Device::new(Config::new(Method::Wtdr, &Params::default()).unwrap(), info());
        let mut out = [0u8; MAX_FRAME];
        let mut buf = [0u8; MAX_FRAME];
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
            let bytes = frame::encode(&Frame { seq: seq as u32, body: req }, &mut buf).unwrap().to_vec();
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
