//! `wtdr pil --port` checks every command a device sends before the plant takes it: a force
//! that is not finite or beyond the force limit, or a brake current outside [0, max], stops the
//! run with a fault naming the output and its range, and no CSV is left under its name.
//!
//! The device is the firmware's request handler on one end of a pty pair, with one output of
//! every command it sends replaced on the way out (the handler itself never sends a non-finite
//! one: it enters its safe state instead, so a bad command is what a faulty or foreign firmware
//! would send).

mod common;

use firmware_link::device::Device;
use firmware_link::frame::{encode, Decoder, Frame, MAX_FRAME};
use firmware_link::wire::{DeviceInfo, Response, PROTOCOL_VERSION};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use wtdr_core::controller::{Config, Method, Params, MAX_DELAY_SAMPLES};

/// A device whose commands carry `bad` in `output[axis]`, served on a pty until dropped.
struct BadDevice {
    path: String,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl BadDevice {
    fn start(axis: usize, bad: f32) -> Self {
        let (mut port, host) = serialport::TTYPort::pair().expect("pty pair");
        let path = serialport::SerialPort::name(&host).expect("pty path");
        serialport::SerialPort::set_timeout(&mut port, Duration::from_millis(1)).unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            // The CLI opens and closes the other end: kept open here, the pair outlives it.
            let _keep_open = host;
            let info = DeviceInfo {
                protocol: PROTOCOL_VERSION,
                firmware: [0, 0, 0],
                board: firmware_link::device::board_name("bad-output"),
                watchdog_ms: 1000,
                delay_capacity: MAX_DELAY_SAMPLES as u32,
            };
            let config = Config::new(Method::Wtdr, &Params::default()).unwrap();
            let mut device = Device::new(config, info);
            let (mut reply, mut changed) = ([0u8; MAX_FRAME], [0u8; MAX_FRAME]);
            let start = Instant::now();
            let mut buf = [0u8; 256];
            while !s.load(Ordering::Relaxed) {
                let n = match port.read(&mut buf) {
                    Ok(n) => n,
                    Err(e) if e.kind() == std::io::ErrorKind::TimedOut => 0,
                    Err(_) => break,
                };
                for &b in &buf[..n] {
                    let now = start.elapsed().as_millis() as u32;
                    let Some(bytes) = device.on_byte(b, now, &mut reply) else {
                        continue;
                    };
                    let mut dec = Decoder::<MAX_FRAME>::new();
                    let mut frame: Frame<Response> = bytes
                        .iter()
                        .find_map(|&c| dec.push(c))
                        .expect("a whole reply")
                        .expect("a valid reply");
                    if let Response::Command(c) = &mut frame.body {
                        c.output[axis] = bad;
                    }
                    let out = encode(&frame, &mut changed).expect("fits a frame");
                    if port.write_all(out).is_err() {
                        return;
                    }
                }
            }
        });
        Self {
            path,
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for BadDevice {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// `wtdr pil --port` against a device that sends `bad` in `output[axis]` fails (not a panic)
/// with every needle in its message, and leaves no CSV.
fn stopped(scene: &[&str], axis: usize, bad: f32, needles: &[&str]) {
    let dev = BadDevice::start(axis, bad);
    let dir = common::tmp("cli-host-checks", &format!("{axis}-{}", bad.to_bits()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let args = [
        &["pil", "--port", &dev.path][..],
        scene,
        &["--duration", "0.05", "--csv", csv.to_str().unwrap()],
    ]
    .concat();
    let out = common::wtdr(&args);
    let err = common::stderr(&out);
    assert!(
        matches!(out.status.code(), Some(c) if c != 0 && c != 101),
        "{args:?}: {:?}: {err}",
        out.status
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{n}' not in: {err}");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "{dir:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_non_finite_or_too_large_force_from_the_device_stops_the_run() {
    // The paper's wall: force limit 100 N (Params::default()).
    stopped(
        &["wall1d"],
        0,
        f32::NAN,
        &["fault", "output[0] = NaN", "[-100, 100] N"],
    );
    stopped(
        &["wall1d"],
        0,
        3e38,
        &[
            "fault",
            "output[0] = 300000000000000000000000000000000000000",
            "[-100, 100] N",
        ],
    );
    stopped(&["wall1d"], 0, -100.5, &["fault", "output[0] = -100.5"]);
}

#[test]
fn a_brake_current_outside_zero_to_max_from_the_device_stops_the_run() {
    // Brakes only take current in [0, max torque / torque per amp].
    let wf = ["wall_follow", "--method", "wtdr"];
    stopped(&wf, 1, -0.25, &["fault", "brake current output[1] = -0.25"]);
    stopped(
        &wf,
        0,
        f32::INFINITY,
        &["fault", "brake current output[0] = inf"],
    );
}
