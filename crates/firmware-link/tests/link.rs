//! The device handler and the host `Link` over a pty pair (`TTYPort::pair`): the same loop the
//! firmware runs, driven through real serial I/O. Fault behaviour: refused parameters keep the
//! old ones, watchdog, non-finite input, version mismatch, corrupt bytes, stale replies.

mod common;

use common::{framed, two_link};
use firmware_link::device::Device;
use firmware_link::frame::{self, Frame, MAX_FRAME};
use firmware_link::host::{serve, Link, LinkError};
use firmware_link::wire::*;
use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use wtdr_core::controller::{Config, Method, Params, Sample, Status};
use wtdr_core::passivity::band_closed_form;

const TIMEOUT: Duration = Duration::from_secs(5);

struct Rig {
    link: Link,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Drop for Rig {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn info(watchdog_ms: u16) -> DeviceInfo {
    common::info("pty", watchdog_ms)
}

fn rig(watchdog_ms: u16) -> Rig {
    let (host, mut dev_port) = TTYPort::pair().expect("pty pair");
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let thread = std::thread::spawn(move || {
        let config = Config::new(Method::Wtdr, &Params::default()).expect("default params valid");
        let mut device = Device::new(config, info(watchdog_ms));
        serve(&mut dev_port, &mut device, &s).expect("serve");
    });
    Rig {
        link: Link::new(Box::new(host), TIMEOUT),
        stop,
        thread: Some(thread),
    }
}

/// Samples of a slow ramp into the wall and out again (counts at 1e6 per metre).
fn ramp(n: usize) -> Vec<Sample> {
    (0..n)
        .map(|i| {
            let x = 2e-3 * (i as f64 * 0.01).sin();
            Sample {
                counts: [(x * 1e6).round() as i32, 0],
                hand: [3.0, 0.0],
            }
        })
        .collect()
}

#[test]
fn handshake_and_steps_match_the_host_controller_bit_for_bit() {
    let mut r = rig(WATCHDOG_MAX_MS);
    let info = r.link.hello().expect("hello");
    assert_eq!(info.protocol, PROTOCOL_VERSION);
    assert_eq!(info.board_name(), "pty");
    r.link
        .set_params(Method::Wtdr, &Params::default())
        .expect("paper params accepted");
    let config = Config::new(Method::Wtdr, &Params::default()).unwrap();
    let mut state = config.new_state();
    let mut contact = 0;
    for s in ramp(300) {
        let remote = r.link.step(&s).expect("step");
        let local = config.step(&mut state, &s);
        assert_eq!(remote.output[0].to_bits(), local.output[0].to_bits());
        assert_eq!(remote.status, local.status);
        contact += usize::from(local.status.contains(Status::CONTACT));
    }
    assert!(contact > 10, "the ramp must reach the wall");
    let st = r.link.status().expect("status");
    assert_eq!(st.fault, None);
    assert_eq!(st.counters.received, 303);
    let c = r.link.counters();
    assert_eq!((c.sent, c.received, c.corrupt, c.lost), (303, 303, 0, 0));
    assert_eq!(st.two_link, None, "the 1-DOF device has no two-link detail");
}

#[test]
fn two_link_device_over_the_link_matches_the_host_controller_bit_for_bit() {
    // The two-link brake device, parameters sent over the wire: every brake current, status and
    // field of the two-link detail the device reports equals the host controller's, bit for
    // bit. Home pose q = (0, pi/2): handle at (0.15, 0.15) m; the base shaft turns slowly so the
    // handle rises about 2.8 mm and crosses the wall y = 0.151 m, the elbow shaft swings.
    let mut r = rig(WATCHDOG_MAX_MS);
    r.link.hello().expect("hello");
    let p = Params {
        wall_position: 0.151,
        estimator: wtdr_core::velocity::Estimator::Filtered { cutoff_hz: 100.0 },
        force_limit: 100.0,
        device: wtdr_core::controller::Device::TwoLink(two_link()),
        ..Params::default()
    };
    r.link
        .set_params(Method::Wtdr, &p)
        .expect("two-link params accepted");
    assert_eq!(
        r.link.params().unwrap(),
        (Method::Wtdr, p),
        "parameters read back"
    );
    let config = Config::new(Method::Wtdr, &p).unwrap();
    let mut state = config.new_state();
    let (mut braking, mut contact) = (0, 0);
    for i in 0..300 {
        // Brake 2's shaft turns the elbow: a slow swing that moves the handle in y.
        let c2 = (-60.0 * (i as f64 * 0.02).sin()).round() as i32;
        let s = Sample {
            counts: [i / 10, c2],
            hand: [1.0, 3.0],
        };
        let remote = r.link.step(&s).expect("step");
        let local = config.step(&mut state, &s);
        for k in 0..2 {
            assert_eq!(remote.output[k].to_bits(), local.output[k].to_bits(), "{i}");
        }
        assert_eq!(remote.status, local.status);
        let d = r.link.status().unwrap().two_link.expect("two-link detail");
        assert_eq!(
            wtdr_core::two_link::TwoLinkTelemetry::from(d),
            *state.two_link(),
            "{i}"
        );
        braking += usize::from(local.output.iter().any(|&c| c > 0.0));
        contact += usize::from(local.status.contains(Status::CONTACT));
    }
    assert!(
        braking > 20 && contact > 20,
        "the path must reach the wall and make the brakes act: {contact} {braking}"
    );
}

#[test]
fn b_outside_the_eq29_band_is_refused_and_old_params_kept() {
    // With the Tustin estimator and the trapezoidal wall the implemented band is eq. (29):
    // 0.333 kT < b < 3.579 kT (kT = 10 N·s/m here), checked against the closed form.
    let mut r = rig(WATCHDOG_MAX_MS);
    r.link.hello().unwrap();
    let p = Params::default();
    let band = band_closed_form(p.stiffness as f64, p.period as f64).unwrap();
    let inside = Params {
        wave_impedance: (0.5 * (band.lo + band.hi.unwrap())) as f32,
        ..p
    };
    r.link
        .set_params(Method::Wtdr, &inside)
        .expect("inside the band");
    for b in [0.9 * band.lo, 1.1 * band.hi.unwrap()] {
        let outside = Params {
            wave_impedance: b as f32,
            ..p
        };
        match r.link.set_params(Method::Wtdr, &outside) {
            Err(LinkError::Device(ErrorCode::NotPassive {
                b: got,
                required_damping,
            })) => {
                assert_eq!(got, b as f32);
                assert!(required_damping > 0.0);
            }
            other => panic!("b = {b}: expected NotPassive, got {other:?}"),
        }
        assert_eq!(
            r.link.params().unwrap(),
            (Method::Wtdr, inside),
            "old parameters kept"
        );
        // Refused parameters put the device in its safe state until it is reset.
        match r.link.step(&Sample::default()) {
            Err(LinkError::Device(ErrorCode::SafeState(Fault::RefusedParams))) => {}
            other => panic!("expected safe state, got {other:?}"),
        }
        r.link.reset().unwrap();
        r.link.step(&Sample::default()).expect("running again");
    }
}

#[test]
fn non_finite_or_invalid_params_are_refused_naming_the_parameter() {
    let mut r = rig(WATCHDOG_MAX_MS);
    let p = Params::default();
    type Change = fn(&mut Params);
    let cases: [(Change, ErrorCode); 4] = [
        (
            |p| p.stiffness = f32::NAN,
            ErrorCode::NonFinite(WireParam::Stiffness),
        ),
        (
            |p| p.period = f32::INFINITY,
            ErrorCode::NonFinite(WireParam::Period),
        ),
        (
            |p| p.force_limit = -1.0,
            ErrorCode::NonPositive(WireParam::ForceLimit),
        ),
        (|p| p.delay = 1.5e-3, ErrorCode::DelayNotWholeSamples),
    ];
    for (set, code) in cases {
        let mut bad = p;
        set(&mut bad);
        match r.link.set_params(Method::Wtdr, &bad) {
            Err(LinkError::Device(got)) => assert_eq!(got, code),
            other => panic!("expected {code:?}, got {other:?}"),
        }
        assert_eq!(r.link.params().unwrap(), (Method::Wtdr, p));
    }
}

#[test]
#[cfg_attr(feature = "bench-no-watchdog", ignore = "a build without the watchdog")]
fn watchdog_trips_and_reports_within_its_period() {
    const PERIOD_MS: u16 = 50;
    let mut r = rig(PERIOD_MS);
    r.link.hello().unwrap();
    for s in ramp(20) {
        r.link.step(&s).unwrap();
    }
    let silent = Instant::now();
    let fault = r.link.wait_fault(Duration::from_secs(2)).expect("report");
    let waited = silent.elapsed();
    assert_eq!(fault, Fault::Watchdog);
    // Trips after more than one period of silence, and within one period plus scheduling slack.
    assert!(
        waited >= Duration::from_millis(u64::from(PERIOD_MS) - 5),
        "{waited:?}"
    );
    assert!(
        waited < Duration::from_millis(u64::from(PERIOD_MS) + 200),
        "{waited:?}"
    );
    let st = r.link.status().unwrap();
    assert_eq!(st.fault, Some(Fault::Watchdog));
    match r.link.step(&Sample::default()) {
        Err(LinkError::Device(ErrorCode::SafeState(Fault::Watchdog))) => {}
        other => panic!("expected safe state, got {other:?}"),
    }
    r.link.reset().unwrap();
    assert!(r.link.step(&Sample::default()).is_ok());
}

#[test]
fn non_finite_sample_enters_the_safe_state() {
    let mut r = rig(WATCHDOG_MAX_MS);
    let bad = Sample {
        counts: [0, 0],
        hand: [f32::NAN, 0.0],
    };
    match r.link.step(&bad) {
        Err(LinkError::Device(ErrorCode::SafeState(Fault::NonFinite))) => {}
        other => panic!("expected safe state, got {other:?}"),
    }
    assert_eq!(r.link.status().unwrap().fault, Some(Fault::NonFinite));
}

#[test]
fn version_mismatch_is_an_error_naming_both_versions() {
    // A host speaking a newer or an older protocol is told the device's version.
    let mut r = rig(WATCHDOG_MAX_MS);
    let mismatch = Response::Error(ErrorCode::VersionMismatch {
        device: PROTOCOL_VERSION,
    });
    for protocol in [PROTOCOL_VERSION + 1, PROTOCOL_VERSION - 1, 0, u16::MAX] {
        let reply = r.link.request(Request::Hello { protocol }).unwrap();
        assert_eq!(reply, mismatch, "host protocol {protocol}");
    }
    // A device reporting another version in its Hello is refused by the host.
    let (host, mut dev) = TTYPort::pair().unwrap();
    let t = std::thread::spawn(move || {
        let mut dec = frame::Decoder::<MAX_FRAME>::new();
        let mut buf = [0u8; 64];
        dev.set_timeout(TIMEOUT).unwrap();
        loop {
            let n = dev.read(&mut buf).unwrap();
            for &b in &buf[..n] {
                if let Some(Ok(f)) = dec.push::<Frame<Request>>(b) {
                    let mut i = info(0);
                    i.protocol = PROTOCOL_VERSION + 7;
                    dev.write_all(&framed(f.seq, Response::Hello(i))).unwrap();
                    // Hand the port back: closing it now would hang up the host's end.
                    return dev;
                }
            }
        }
    });
    let mut link = Link::new(Box::new(host), TIMEOUT);
    match link.hello() {
        Err(e @ LinkError::VersionMismatch { host, device }) => {
            assert_eq!((host, device), (PROTOCOL_VERSION, PROTOCOL_VERSION + 7));
            assert!(e.to_string().contains("version mismatch"));
        }
        other => panic!("expected VersionMismatch, got {other:?}"),
    }
    drop(t.join().unwrap());
}

#[test]
fn garbage_on_the_line_is_counted_and_the_next_request_answered() {
    let (mut host, mut dev_port) = TTYPort::pair().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let t = std::thread::spawn(move || {
        let mut device = Device::new(
            Config::new(Method::Wtdr, &Params::default()).unwrap(),
            info(WATCHDOG_MAX_MS),
        );
        serve(&mut dev_port, &mut device, &s).unwrap();
    });
    // Three junk segments: bytes ending in a delimiter, a valid frame with one byte flipped,
    // and an over-long run.
    let good = framed(9, Request::Reset);
    let mut flipped = good.clone();
    flipped[2] ^= 0x10;
    host.write_all(&[0x13, 0x37, 0x00]).unwrap();
    host.write_all(&flipped).unwrap();
    host.write_all(&[0x55; 300]).unwrap();
    host.write_all(&[0x00]).unwrap();
    let mut link = Link::new(Box::new(host), TIMEOUT);
    link.hello().expect("answered after the garbage");
    let st = link.status().unwrap();
    assert_eq!(st.counters.corrupt, 3);
    assert_eq!(st.counters.received, 2);
    stop.store(true, Ordering::Relaxed);
    t.join().unwrap();
}

#[test]
fn stale_and_missing_replies_are_counted() {
    // A scripted device: answers request 1, answers request 2 twice (the second copy is stale
    // when request 3 is pending) and never answers request 3.
    let (host, mut dev) = TTYPort::pair().unwrap();
    let t = std::thread::spawn(move || {
        let mut dec = frame::Decoder::<MAX_FRAME>::new();
        let mut buf = [0u8; 64];
        dev.set_timeout(Duration::from_secs(3)).unwrap();
        let mut out = [0u8; MAX_FRAME];
        let mut seen = 0;
        while seen < 3 {
            let Ok(n) = dev.read(&mut buf) else {
                return dev;
            };
            for &b in &buf[..n] {
                if let Some(Ok(f)) = dec.push::<Frame<Request>>(b) {
                    seen += 1;
                    let reply = Frame {
                        seq: f.seq,
                        body: Response::Ack,
                    };
                    let copies = match seen {
                        1 => 1,
                        2 => 2,
                        _ => 0,
                    };
                    for _ in 0..copies {
                        let bytes = frame::encode(&reply, &mut out).unwrap();
                        dev.write_all(bytes).unwrap();
                    }
                }
            }
        }
        dev
    });
    let mut link = Link::new(Box::new(host), Duration::from_millis(300));
    assert_eq!(link.request(Request::Reset).unwrap(), Response::Ack);
    assert_eq!(link.request(Request::Reset).unwrap(), Response::Ack);
    match link.request(Request::Reset) {
        Err(LinkError::Timeout { .. }) => {}
        other => panic!("expected timeout, got {other:?}"),
    }
    let c = link.counters();
    assert_eq!((c.sent, c.received, c.lost, c.out_of_order), (3, 3, 1, 1));
    drop(t.join().unwrap());
}
