//! The same core on both sides, proved: `wall1d` run for 2 s with the host's controller and
//! with the firmware on QEMU (`mps2-an386`, Cortex-M4F) over its UART, traces compared bit for
//! bit; and the firmware's fault behaviour on the emulator (watchdog, refused parameters,
//! version mismatch).
//!
//! Needs `qemu-system-arm` and the firmware ELF (`cd firmware && cargo build --release`, or
//! `$WTDR_FIRMWARE_ELF`); without them these tests fail unless `WTDR_SKIP_QEMU=1`. QEMU tests
//! run one at a time (a process-wide lock) and every wait has a hard timeout.

use firmware_link::host::{firmware_elf, Link, LinkError, Qemu};
use firmware_link::pil::{self, Local, MassAtWall};
use firmware_link::wire::{ErrorCode, Fault, Request, Response, PROTOCOL_VERSION};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};
use wtdr_core::controller::{Method, Params, Sample};
use wtdr_core::passivity::band_closed_form;

static QEMU_LOCK: Mutex<()> = Mutex::new(());

/// QEMU with the firmware and an open link, or `None` when `WTDR_SKIP_QEMU=1`.
fn qemu() -> Option<(MutexGuard<'static, ()>, Qemu, Link)> {
    let guard = QEMU_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    if std::env::var("WTDR_SKIP_QEMU").as_deref() == Ok("1") {
        eprintln!("WTDR_SKIP_QEMU=1: QEMU test skipped");
        return None;
    }
    let elf = firmware_elf();
    let qemu = match Qemu::spawn(&elf, Duration::from_secs(20)) {
        Ok(q) => q,
        Err(e) => panic!("{e} (set WTDR_SKIP_QEMU=1 to skip the QEMU tests)"),
    };
    let (link, info) = qemu
        .link(Duration::from_secs(3), Duration::from_secs(15))
        .unwrap_or_else(|e| panic!("firmware on QEMU did not answer: {e}; {}", qemu.output()));
    assert_eq!(info.protocol, PROTOCOL_VERSION);
    Some((guard, qemu, link))
}

fn identical_traces(method: Method) {
    let Some((_guard, _qemu, mut link)) = qemu() else {
        return;
    };
    let p = Params {
        method,
        ..Params::default()
    };
    link.set_params(&p).expect("fig. 9a parameters accepted");
    let period = f64::from(p.period);
    let steps = 2000; // 2 s at T = 1 ms
    let cpu = f64::from(p.counts_per_unit);
    let mut host_plant = MassAtWall::wall1d(cpu, -1e-3);
    let mut fw_plant = host_plant;
    let host = pil::run(&mut host_plant, &mut Local::new(&p).unwrap(), period, steps)
        .unwrap_or_else(|e| match e {});
    let fw = pil::run(&mut fw_plant, &mut link, period, steps).expect("PIL run through QEMU");
    assert_eq!(host.rows.len(), fw.rows.len());
    let mut contact = 0;
    for (h, f) in host.rows.iter().zip(&fw.rows) {
        assert_eq!(
            h.force.to_bits(),
            f.force.to_bits(),
            "t = {}: host {} vs firmware {}",
            h.t,
            h.force,
            f.force
        );
        assert_eq!(h.status, f.status, "t = {}", h.t);
        assert_eq!(h.x.to_bits(), f.x.to_bits(), "t = {}", h.t);
        contact += usize::from(h.counts > 0);
    }
    // The run must exercise the wall, not only free space (the conventional wall bounces
    // off, fig. 5, so it spends less time in contact).
    assert!(contact > 200, "{contact} samples in contact");
    let c = link.counters();
    assert_eq!((c.corrupt, c.lost, c.out_of_order), (0, 0, 0));
}

#[test]
fn wall1d_wtdr_host_and_qemu_traces_are_bit_identical() {
    identical_traces(Method::Wtdr);
}

#[test]
fn wall1d_conventional_host_and_qemu_traces_are_bit_identical() {
    identical_traces(Method::Conventional);
}

#[test]
fn qemu_watchdog_trips_when_the_host_falls_silent() {
    let Some((_guard, _qemu, mut link)) = qemu() else {
        return;
    };
    const PERIOD_MS: u16 = 100;
    link.set_watchdog(PERIOD_MS).unwrap();
    link.reset().unwrap();
    for _ in 0..10 {
        link.step(&Sample::default()).unwrap();
    }
    let silent = Instant::now();
    let fault = link
        .wait_fault(Duration::from_secs(5))
        .expect("fault report");
    let waited = silent.elapsed();
    assert_eq!(fault, Fault::Watchdog);
    // QEMU's SysTick runs on virtual time that follows the host clock; allow for emulator
    // scheduling on a loaded machine but require the report to follow the period.
    assert!(
        waited >= Duration::from_millis(u64::from(PERIOD_MS) / 2),
        "{waited:?}"
    );
    assert!(
        waited < Duration::from_millis(u64::from(PERIOD_MS) + 1500),
        "{waited:?}"
    );
    assert_eq!(link.status().unwrap().fault, Some(Fault::Watchdog));
    match link.step(&Sample::default()) {
        Err(LinkError::Device(ErrorCode::SafeState(Fault::Watchdog))) => {}
        other => panic!("expected the safe state, got {other:?}"),
    }
    link.reset().unwrap();
    link.step(&Sample::default()).expect("running after reset");
    // A non-finite hand reading: safe state, reported.
    let nan = Sample {
        counts: [0, 0],
        hand: [f32::NAN, 0.0],
    };
    match link.step(&nan) {
        Err(LinkError::Device(ErrorCode::SafeState(Fault::NonFinite))) => {}
        other => panic!("expected the safe state, got {other:?}"),
    }
}

#[test]
fn qemu_refuses_bad_parameters_keeps_old_ones_and_reports_versions() {
    let Some((_guard, _qemu, mut link)) = qemu() else {
        return;
    };
    let good = Params::default();
    link.set_params(&good).unwrap();
    // Eq. (29): 0.333 kT < b < 3.579 kT for the Tustin estimator and the trapezoidal wall.
    let band = band_closed_form(good.stiffness as f64, good.period as f64).unwrap();
    let too_big = Params {
        wave_impedance: (1.1 * band.hi.unwrap()) as f32,
        ..good
    };
    match link.set_params(&too_big) {
        Err(LinkError::Device(ErrorCode::NotPassive { .. })) => {}
        other => panic!("expected NotPassive, got {other:?}"),
    }
    let nan = Params {
        stiffness: f32::NAN,
        ..good
    };
    match link.set_params(&nan) {
        Err(LinkError::Device(ErrorCode::NonFinite(_))) => {}
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert_eq!(link.params().unwrap(), good, "old parameters kept");
    assert_eq!(
        link.status().unwrap().fault,
        Some(Fault::RefusedParams),
        "safe state after a refusal"
    );
    let reply = link
        .request(Request::Hello {
            protocol: PROTOCOL_VERSION + 1,
        })
        .unwrap();
    assert_eq!(
        reply,
        Response::Error(ErrorCode::VersionMismatch {
            device: PROTOCOL_VERSION
        })
    );
}
