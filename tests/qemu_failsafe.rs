//! The firmware's safe state on QEMU (`mps2-an386`): the protocol watchdog, fed by fresh sample
//! requests only, zeroes the output within its period plus one sample; a panic, a HardFault and
//! a stalled main loop (caught by the hardware watchdog's first expiry, an NMI) zero the outputs
//! before the firmware halts, and the hardware watchdog's second expiry then resets the chip.
//!
//! Timing is read from the device's own millisecond clock (`DeviceStatus::{fed_ms, fault_ms}`),
//! not from the host's: QEMU runs the guest's SysTick on a virtual clock that follows the host
//! only loosely, and the pty adds up to a second of latency, so a host stopwatch can only bound
//! the trip loosely. On the device clock the bound is exact: the main loop passes at least once
//! per 1 ms tick (SysTick wakes its `wfi`), each pass does bounded work and checks the watchdog,
//! and the check trips once more than the period has passed since the last fresh sample. So the
//! trip, and the zero output applied in the same pass, come exactly one tick (one sample of
//! T = 1 ms) after the period.
//!
//! Needs `qemu-system-arm`, the release ELF, and the test build with the `TestFault` request:
//! `cd firmware && cargo build --release --features test-faults --target-dir target/test-faults`
//! (or `$WTDR_FIRMWARE_TEST_ELF`); `.ci/firmware.sh` builds both.

mod qemu_common;

use firmware_link::host::{firmware_elf, Link, LinkError, Qemu};
use firmware_link::wire::{ErrorCode, Fault, Request, Response, TestFault, WATCHDOG_MAX_MS};
use std::sync::MutexGuard;
use std::time::{Duration, Instant};
use wtdr_core::controller::{Method, Params, Sample};

/// The conventional wall of the paper's fig. 9a scene (k = 10^4 N/m at x = 0, 10^6 counts/m).
fn wall() -> (Method, Params) {
    (Method::Conventional, Params::default())
}

/// 3.5 mm inside the wall, held still.
const PRESS: Sample = Sample {
    counts: [3500, 0],
    hand: [0.0, 0.0],
};

/// Sets up the wall with watchdog `period_ms` and presses into it until the output is the
/// spring's k x = 10^4 N/m * 3.5 mm = 35 N (no damping, the handle at rest).
/// A gap longer than the period between two of the host's samples (the host descheduled by a
/// loaded machine) trips the watchdog during the set-up itself; that is the behaviour under test
/// arriving early, not a failure of the set-up, so the set-up (which re-arms) is tried again.
fn pressing(link: &mut Link, period_ms: u16) {
    let (method, params) = wall();
    let mut force = 0.0;
    let mut attempts = 0;
    'setup: loop {
        attempts += 1;
        assert!(
            attempts <= 20,
            "the host never sent 5 samples within {period_ms} ms of each other"
        );
        link.set_params(method, &params).unwrap();
        link.set_watchdog(period_ms).unwrap();
        for _ in 0..5 {
            match link.step(&PRESS) {
                Ok(c) => force = c.output[0],
                Err(LinkError::Device(ErrorCode::SafeState(Fault::Watchdog))) => continue 'setup,
                Err(e) => panic!("{e}"),
            }
        }
        assert!((force.abs() - 35.0).abs() < 1e-3, "force {force} N");
        let st = link.status().unwrap();
        if st.fault == Some(Fault::Watchdog)
            && st.fault_ms.wrapping_sub(st.fed_ms) == u32::from(period_ms) + 1
        {
            continue 'setup; // the period ran out before the status request arrived
        }
        assert_eq!(st.fault, None);
        assert_eq!(st.output[0], force, "the device holds the last command");
        break;
    }
}

/// The release firmware on QEMU, set up and pressing as [`pressing`] does.
fn release_pressing(period_ms: u16) -> (MutexGuard<'static, ()>, Qemu, Link) {
    let (guard, qemu, mut link, _) = qemu_common::start(&firmware_elf());
    pressing(&mut link, period_ms);
    (guard, qemu, link)
}

/// Waits (5 s at most) for the fault the device reports, which must be the watchdog's.
fn assert_watchdog_trips(link: &mut Link) {
    assert_eq!(
        link.wait_fault(Duration::from_secs(5)).unwrap(),
        Fault::Watchdog
    );
}

/// After a trip: the fault is the watchdog, the output zero, and the trip came one tick after
/// the period on the device's clock.
fn assert_tripped_on_time(link: &mut Link, period_ms: u16) {
    let st = link.status().unwrap();
    assert_eq!(st.fault, Some(Fault::Watchdog));
    assert_eq!(st.output, [0.0, 0.0]);
    let after = st.fault_ms.wrapping_sub(st.fed_ms);
    assert_eq!(
        after,
        u32::from(period_ms) + 1,
        "tripped {after} ms after the last sample (fed at {} ms, fault at {} ms)",
        st.fed_ms,
        st.fault_ms
    );
    match link.step(&PRESS) {
        Err(LinkError::Device(ErrorCode::SafeState(Fault::Watchdog))) => {}
        other => panic!("expected the safe state, got {other:?}"),
    }
}

#[test]
fn qemu_watchdog_zeroes_the_output_one_sample_after_its_period_when_the_host_falls_silent() {
    let (_guard, _qemu, mut link, _) = qemu_common::start(&firmware_elf());
    for period in [5u16, 50] {
        pressing(&mut link, period);
        let silent = Instant::now();
        assert_watchdog_trips(&mut link);
        // Loose on the host clock (pty polling), exact on the device's.
        assert!(silent.elapsed() < Duration::from_secs(3));
        assert_tripped_on_time(&mut link, period);
    }
}

#[test]
fn qemu_watchdog_trips_on_time_while_a_byte_stream_floods_the_line() {
    const PERIOD_MS: u16 = 20;
    let (_guard, _qemu, mut link) = release_pressing(PERIOD_MS);
    // Line noise without a delimiter, as fast as the pty takes it, for ten periods and more:
    // the device reads at most 64 bytes a pass, so its watchdog check still runs every tick.
    let noise = [0x55u8; 1024];
    let end = Instant::now() + Duration::from_millis(300);
    let mut sent = 0;
    while Instant::now() < end {
        link.send_raw(&noise).unwrap();
        sent += noise.len();
    }
    assert!(sent >= 4096, "{sent} bytes of noise");
    assert_watchdog_trips(&mut link);
    // The next request ends the over-long frame the noise left open, and is lost in it: the
    // device says so at once, with the sequence number it expected next, that of this request.
    assert_eq!(
        link.request(Request::GetParams).unwrap(),
        Response::Error(ErrorCode::Malformed(firmware_link::DecodeError::Overflow))
    );
    assert_tripped_on_time(&mut link, PERIOD_MS);
}

#[test]
fn qemu_watchdog_is_not_fed_by_requests_other_than_samples() {
    const PERIOD_MS: u16 = 20;
    let (_guard, _qemu, mut link) = release_pressing(PERIOD_MS);
    // Telemetry and parameter reads, as fast as the link goes,
    // until the device reports its safe state.
    let mut last = link.status().unwrap();
    let end = Instant::now() + Duration::from_secs(5);
    let mut requests = 0;
    while last.fault.is_none() {
        assert!(
            Instant::now() < end,
            "not tripped after {requests} requests"
        );
        link.params().unwrap();
        last = link.status().unwrap();
        requests += 2;
    }
    assert!(requests >= 2);
    // The device checks its watchdog before it answers a request, and sends the report after
    // the reply (`Device::handle`, then `Device::poll`): a trip found while answering the last
    // status request is reported right behind that reply, so it may still be on the wire.
    if !link.faults().contains(&Fault::Watchdog) {
        assert_watchdog_trips(&mut link);
    }
    assert!(link.faults().contains(&Fault::Watchdog), "fault reported");
    assert_tripped_on_time(&mut link, PERIOD_MS);
    // The wire cannot disable the watchdog or stretch it past the protocol's bound.
    for bad in [0, WATCHDOG_MAX_MS + 1] {
        match link.set_watchdog(bad) {
            Err(LinkError::Device(ErrorCode::WatchdogPeriod { min_ms, max_ms })) => {
                assert_eq!((min_ms, max_ms), (1, WATCHDOG_MAX_MS));
            }
            other => panic!("SetWatchdog({bad}): expected a refusal, got {other:?}"),
        }
    }
    // The release firmware has no test faults.
    assert_eq!(
        link.request(Request::TestFault(TestFault::Panic)).unwrap(),
        Response::Error(ErrorCode::Unsupported)
    );
}

/// Presses into the wall, asks for `fault`, and checks the halt report, the halt, and the restart
/// by the hardware watchdog.
fn halts_safely(fault: TestFault, why: Fault) {
    let elf = qemu_common::test_build("WTDR_FIRMWARE_TEST_ELF", "test-faults", "test-faults");
    let (_guard, qemu, mut link, _) = qemu_common::start(&elf);
    pressing(&mut link, WATCHDOG_MAX_MS);
    assert_eq!(
        link.request(Request::TestFault(fault)).unwrap(),
        Response::Ack
    );
    match link.wait_unsolicited(Duration::from_secs(5)).unwrap() {
        Response::Halted { why: got, outputs } => {
            assert_eq!(got, why);
            assert_eq!(
                outputs,
                [0.0, 0.0],
                "outputs read back after the safe-state write"
            );
        }
        other => panic!("expected Halted, got {other:?}"),
    }
    // Halted: no request is answered (until the reset).
    match link.request_within(Request::GetTelemetry, Duration::from_millis(150)) {
        Err(LinkError::Timeout { .. }) => {}
        other => panic!("a halted firmware answered: {other:?}"),
    }
    // The hardware watchdog, no longer fed, restarts the firmware: it answers a handshake again,
    // with zero outputs and no fault.
    let info = link
        .connect(Duration::from_secs(10))
        .unwrap_or_else(|e| panic!("no restart after the halt: {e}; {}", qemu.output()));
    assert_eq!(info.board_name(), "qemu-mps2-an386");
    let st = link.status().unwrap();
    assert_eq!((st.fault, st.output), (None, [0.0, 0.0]));
}

#[test]
fn qemu_panic_zeroes_the_outputs_before_halting_and_the_hardware_watchdog_resets() {
    halts_safely(TestFault::Panic, Fault::Panic);
}

#[test]
fn qemu_hard_fault_zeroes_the_outputs_before_halting_and_the_hardware_watchdog_resets() {
    halts_safely(TestFault::HardFault, Fault::HardFault);
}

#[test]
fn qemu_stalled_main_loop_is_caught_by_the_hardware_watchdog_with_zero_outputs() {
    halts_safely(TestFault::Stall, Fault::LoopStalled);
}
