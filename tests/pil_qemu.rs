//! The same core on both sides, proved: `wall1d` and `wall_follow` run for 2 s by the simulator
//! (`device_sim::wall1d::Wall1d`, `device_sim::wall_follow::WallFollow`, controller on the host)
//! and with every control step computed by the firmware on QEMU over its UART, traces compared
//! bit for bit, on both boards: `mps2-an386` (Cortex-M4F, CMSDK UART) and `netduinoplus2`
//! (STM32F405, USART1); and the firmware's fault behaviour on the emulator (watchdog, refused
//! parameters, version mismatch), on both.
//!
//! Needs `qemu-system-arm` and both firmware ELFs (`cd firmware && cargo build --release &&
//! cargo build-stm32f4`, or `$WTDR_FIRMWARE_ELF` / `$WTDR_FIRMWARE_ELF_STM32F4`); without them these tests fail (`cargo test -- --skip qemu` leaves them
//! out, counted as filtered out). QEMU tests run one at a time and every wait has a hard timeout.

#[path = "../src/pil_plant.rs"]
mod pil_plant;
#[path = "../src/pil_wall_follow.rs"]
mod pil_wall_follow;
mod qemu_common;

use device_sim::wall1d::{Wall1d, Wall1dMethod, Wall1dParams};
use device_sim::wall_follow::{self, WallFollowParams};
use firmware_link::frame::Counters;
use firmware_link::host::{Link, LinkError, Machine, Qemu};
use firmware_link::pil;
use firmware_link::wire::{ErrorCode, Fault, Request, Response, PROTOCOL_VERSION, WATCHDOG_MAX_MS};
use pil_plant::PilWall1d;
use std::sync::MutexGuard;
use std::time::{Duration, Instant};
use wtdr_core::controller::{Method, Params, Sample};
use wtdr_core::passivity::band_closed_form;
use wtdr_core::velocity::Estimator;

/// QEMU `machine` with its board's release firmware and an open link; the firmware reports
/// the board of that machine.
fn qemu(machine: Machine) -> Option<(MutexGuard<'static, ()>, Qemu, Link)> {
    let (guard, qemu, link, info) =
        qemu_common::start_on(machine, &qemu_common::release_elf(machine));
    let board = &info.board[..info.board.iter().position(|&b| b == 0).unwrap_or(16)];
    assert_eq!(board, machine.board_name().as_bytes(), "board in Hello");
    Some((guard, qemu, link))
}

const MPS2: Machine = Machine::Mps2An386;
const F405: Machine = Machine::Netduinoplus2;

fn identical_traces(machine: Machine, method: Wall1dMethod) {
    let Some((_guard, _qemu, mut link)) = qemu(machine) else {
        return;
    };
    let scene = Wall1dParams::paper(method);
    let (mut plant, controller_method, params) = PilWall1d::new(&scene).unwrap();
    link.set_params(controller_method, &params)
        .expect("paper parameters accepted");
    link.set_watchdog(WATCHDOG_MAX_MS).unwrap(); // as in `wall_follow_identical`
    let before = link.counters();
    let steps = 2000; // 2 s at T = 1 ms
    let fw = pil::run(&mut plant, &mut link, f64::from(params.period), steps, true)
        .expect("PIL run through QEMU");
    let mut sim = Wall1d::new(&scene).unwrap();
    let mut contact = 0;
    for (n, f) in fw.rows.iter().enumerate() {
        let h = sim.step_sample();
        let t = n as f64 * 1e-3;
        assert_eq!(h.x.to_bits(), f.x.to_bits(), "t = {t}: x");
        assert_eq!(h.xdot.to_bits(), f.xdot.to_bits(), "t = {t}: xdot");
        assert_eq!(
            h.f.to_bits(),
            f64::from(f.force).to_bits(),
            "t = {t}: host {} vs firmware {}",
            h.f,
            f.force
        );
        assert_eq!(h.status.0, f.status, "t = {t}: status");
        assert_eq!(h.energy.to_bits(), f.energy.to_bits(), "t = {t}: energy");
        // The controller's own view, read back from the device: every field bit-identical.
        let (ht, ft) = (sim.controller_state().telemetry(), f.telemetry.unwrap());
        for (name, a, b) in [
            ("position", ht.position, ft.position),
            ("velocity", ht.velocity, ft.velocity),
            ("force", ht.force, ft.force),
            ("u", ht.forward_wave, ft.forward_wave),
            ("v", ht.backward_wave, ft.backward_wave),
            ("env_position", ht.env_position, ft.env_position),
            ("env_force", ht.env_force, ft.env_force),
        ] {
            assert_eq!(a.to_bits(), b.to_bits(), "t = {t}: telemetry {name}");
        }
        assert_eq!(
            ht.energy.to_bits(),
            ft.energy.to_bits(),
            "t = {t}: telemetry energy"
        );
        contact += usize::from(f.x > 0.0);
    }
    assert_eq!(fw.rows.len(), steps);
    // The run must exercise the wall, not only free space (the conventional wall bounces
    // off, fig. 5, so it spends less time in contact).
    assert!(contact > 200, "{contact} samples in contact");
    assert_clean_run(&link, &before);
}

/// Nothing lost, corrupt or out of order since `before` (the handshake may count late replies
/// to repeated `Hello`s while QEMU first polls its pty, so it is left out).
fn assert_clean_run(link: &Link, before: &Counters) {
    let c = link.counters();
    assert_eq!(
        (
            c.corrupt - before.corrupt,
            c.lost - before.lost,
            c.out_of_order - before.out_of_order
        ),
        (0, 0, 0)
    );
}

/// `wall_follow` for 2 s: the scene with its own controller on the host vs the scene's plant with
/// every step (and the telemetry its table records) from the two-link controller on QEMU.
fn wall_follow_identical(machine: Machine, method: Method) {
    let Some((_guard, _qemu, mut link)) = qemu(machine) else {
        return;
    };
    let p = WallFollowParams {
        method,
        duration: 2.0,
        ..WallFollowParams::default()
    };
    let (mut scene, controller_method, params) = pil_wall_follow::scene(&p).unwrap();
    link.set_params(controller_method, &params)
        .expect("the two-link device accepts the scene's parameters");
    // These tests compare traces; the longest watchdog period keeps a host descheduled by a
    // loaded machine from tripping it (its timing has tests of its own).
    link.set_watchdog(WATCHDOG_MAX_MS).unwrap();
    let before = link.counters();
    assert_eq!(
        link.params().unwrap(),
        (controller_method, params),
        "parameters read back"
    );
    let fw = pil_wall_follow::run(&mut scene, &mut link, p.duration).expect("PIL run through QEMU");
    let host = wall_follow::run(&p).unwrap();
    assert_eq!(fw.table.len(), 2000);
    assert_eq!(fw.round_trips.len(), 2000, "one timed round trip per step");
    eprintln!(
        "wall_follow {} on {}: {:.0} steps/s through QEMU, round trip p50 {:?} p99 {:?}",
        method.name(),
        machine.name(),
        2000.0 / fw.elapsed.as_secs_f64(),
        pil::quantile(&fw.round_trips, 0.5),
        pil::quantile(&fw.round_trips, 0.99)
    );
    assert_eq!(fw.table.names(), host.names());
    for name in host.names() {
        let (h, f) = (host.column(name).unwrap(), fw.table.column(name).unwrap());
        for (n, (a, b)) in h.iter().zip(f).enumerate() {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "t = {n} ms: {name} host {a} vs firmware {b}"
            );
        }
    }
    // The run must press on the wall, not only move in free space: the brakes act (non-zero
    // currents) and the handle is inside the wall for a good part of the 2 s.
    let positive = |name: &str| {
        host.column(name)
            .unwrap()
            .iter()
            .filter(|&&v| v > 0.0)
            .count()
    };
    let (inside, braking) = (positive("penetration"), positive("current2"));
    assert!(
        inside > 200 && braking > 200,
        "{inside} samples inside, {braking} braking"
    );
    assert_clean_run(&link, &before);
}

fn watchdog_trips_when_the_host_falls_silent(machine: Machine) {
    let Some((_guard, _qemu, mut link)) = qemu(machine) else {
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
    // The host clock sees the report late by the pty's polling and the emulator's scheduling;
    // the device's own clock sees the trip exactly one 1 ms tick after the period (the main
    // loop passes once per tick at least; see tests/qemu_failsafe.rs).
    assert!(waited < Duration::from_secs(3), "{waited:?}");
    let st = link.status().unwrap();
    assert_eq!(st.fault, Some(Fault::Watchdog));
    assert_eq!(st.output, [0.0, 0.0]);
    assert_eq!(
        st.fault_ms.wrapping_sub(st.fed_ms),
        u32::from(PERIOD_MS) + 1,
        "fed at {} ms, tripped at {} ms",
        st.fed_ms,
        st.fault_ms
    );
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

fn refuses_bad_parameters_keeps_old_ones_and_reports_versions(machine: Machine) {
    let Some((_guard, _qemu, mut link)) = qemu(machine) else {
        return;
    };
    let good = Params::default();
    link.set_params(Method::Wtdr, &good).unwrap();
    // Eq. (29): 0.333 kT < b < 3.579 kT for the Tustin estimator and the trapezoidal wall.
    let band = band_closed_form(good.stiffness as f64, good.period as f64).unwrap();
    let too_big = Params {
        wave_impedance: (1.1 * band.hi.unwrap()) as f32,
        ..good
    };
    match link.set_params(Method::Wtdr, &too_big) {
        Err(LinkError::Device(ErrorCode::NotPassive { .. })) => {}
        other => panic!("expected NotPassive, got {other:?}"),
    }
    let nan = Params {
        stiffness: f32::NAN,
        ..good
    };
    match link.set_params(Method::Wtdr, &nan) {
        Err(LinkError::Device(ErrorCode::NonFinite(_))) => {}
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // WTDR with a velocity estimator whose band the device cannot check (none exists for the
    // backward difference, docs/passivity-findings.md).
    let unchecked = Params {
        estimator: Estimator::Backward,
        ..good
    };
    match link.set_params(Method::Wtdr, &unchecked) {
        Err(LinkError::Device(ErrorCode::BandNotChecked)) => {}
        other => panic!("expected BandNotChecked, got {other:?}"),
    }
    assert_eq!(
        link.params().unwrap(),
        (Method::Wtdr, good),
        "old parameters kept"
    );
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

/// Whether process `pid` still exists and is not a zombie.
fn alive(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => !stat
            .rsplit(')')
            .next()
            .is_some_and(|rest| rest.trim_start().starts_with('Z')),
        Err(_) => false,
    }
}

fn wait_gone(pid: u32, timeout: Duration) -> bool {
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        if !alive(pid) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    !alive(pid)
}

#[test]
fn qemu_is_shut_down_on_drop_and_when_the_cli_is_interrupted() {
    let Some((_guard, qemu, link)) = qemu(MPS2) else {
        return;
    };
    let pid = qemu.pid();
    assert!(alive(pid));
    drop(link);
    drop(qemu);
    assert!(
        wait_gone(pid, Duration::from_secs(5)),
        "QEMU {pid} survived drop"
    );

    // Ctrl-C (SIGINT to the CLI alone, not its process group) in the middle of a long run.
    let mut cli = std::process::Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .args(["pil", "--qemu", "--duration", "600"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let children = format!("/proc/{}/task/{}/children", cli.id(), cli.id());
    let end = Instant::now() + Duration::from_secs(20);
    let qemu_pid = loop {
        let found = std::fs::read_to_string(&children).ok().and_then(|s| {
            s.split_whitespace()
                .next()
                .and_then(|p| p.parse::<u32>().ok())
        });
        if let Some(p) = found {
            break p;
        }
        assert!(Instant::now() < end, "the CLI did not start QEMU");
        std::thread::sleep(Duration::from_millis(50));
    };
    // Let the run get going, then interrupt.
    std::thread::sleep(Duration::from_millis(1500));
    let status = std::process::Command::new("kill")
        .args(["-INT", &cli.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let _ = cli.wait();
    assert!(
        wait_gone(qemu_pid, Duration::from_secs(5)),
        "QEMU {qemu_pid} survived the interrupted CLI"
    );
}

/// The checks above as tests on one QEMU machine, in a module named after it
/// (`mps2_an386::…`, `netduinoplus2::…`): one row per test, `name: check(arguments)`.
macro_rules! tests_on {
    ($module:ident, $machine:expr) => {
        mod $module {
            use super::*;
            tests_on!(@each $machine;
                wall1d_wtdr_host_and_qemu_traces_are_bit_identical: identical_traces(Wall1dMethod::Wtdr);
                wall1d_conventional_host_and_qemu_traces_are_bit_identical: identical_traces(Wall1dMethod::Conventional);
                wall1d_tdpa_host_and_qemu_traces_are_bit_identical: identical_traces(Wall1dMethod::Tdpa);
                wall_follow_wtdr_host_and_qemu_traces_are_bit_identical: wall_follow_identical(Method::Wtdr);
                wall_follow_conventional_host_and_qemu_traces_are_bit_identical: wall_follow_identical(Method::Conventional);
                qemu_watchdog_trips_when_the_host_falls_silent: watchdog_trips_when_the_host_falls_silent();
                qemu_refuses_bad_parameters_keeps_old_ones_and_reports_versions: refuses_bad_parameters_keeps_old_ones_and_reports_versions();
            );
        }
    };
    (@each $machine:expr; $($name:ident: $check:ident($($arg:expr),*);)+) => {
        $(
            #[test]
            fn $name() {
                $check($machine $(, $arg)*);
            }
        )+
    };
}

tests_on!(mps2_an386, MPS2);
tests_on!(netduinoplus2, F405);

/// `wtdr pil --qemu --log` then `wtdr replay`: the host's controller over the samples the
/// firmware was sent gives every command the firmware answered, bit for bit.
#[test]
fn a_qemu_session_log_replays_on_the_host_with_every_command_matching() {
    let _guard = qemu_common::lock();
    let log = std::env::temp_dir().join(format!("wtdr-qemu-replay-{}.log", std::process::id()));
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_wtdr"))
            .args(args)
            .output()
            .unwrap()
    };
    let l = log.to_str().unwrap();
    let out = run(&["pil", "--qemu", "--duration", "0.3", "--log", l]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let out = run(&["replay", l]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(
        text.contains("300 samples") && text.contains("every command matches"),
        "{text}"
    );
    assert!(text.contains("on QEMU"), "{text}");
    let _ = std::fs::remove_file(&log);
}

/// `wtdr pil --qemu --board B` runs the firmware of either machine and writes, byte for byte,
/// the CSV that `wtdr pil --local` writes with the host's controller, for both scenes: the CLI
/// path of the bit-identity above.
#[test]
fn qemu_pil_cli_on_either_board_writes_the_host_controllers_csv() {
    let _guard = qemu_common::lock();
    let dir = std::env::temp_dir().join(format!("wtdr-qemu-board-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_wtdr"))
            .args(args)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {text}");
        text
    };
    for scene in [&["wall1d"][..], &["wall_follow", "--method", "wtdr"]] {
        let local = dir.join(format!("{}-local.csv", scene[0]));
        let l = local.to_str().unwrap();
        run(&[
            &["pil", "--local"][..],
            scene,
            &["--duration", "0.2", "--csv", l],
        ]
        .concat());
        for machine in [MPS2, F405] {
            qemu_common::release_elf(machine);
            let csv = dir.join(format!("{}-{}.csv", scene[0], machine.name()));
            let c = csv.to_str().unwrap();
            let text = run(&[
                &["pil", "--qemu", "--board", machine.name()][..],
                scene,
                &["--duration", "0.2", "--csv", c],
            ]
            .concat());
            assert!(text.contains(machine.board_name()), "{text}");
            assert_eq!(
                std::fs::read(&csv).unwrap(),
                std::fs::read(&local).unwrap(),
                "{} on {}",
                scene[0],
                machine.name()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
