//! The firmware's stack high-water mark, measured on QEMU by paint and scan: the `paint-stack`
//! build fills the RAM between its statics and the stack top with 0xCCCCCCCC at reset
//! (cortex-m-rt); after PIL runs of both devices, refused parameter sets and parameter reads,
//! the QEMU monitor dumps the top of RAM, and the lowest word that no longer holds the paint is
//! as deep as the stack went. Printed with `--nocapture` (`.ci/firmware.sh`
//! does).
//!
//! Needs `qemu-system-arm` and the paint build: `cd firmware && cargo build --release
//! --features paint-stack --target-dir target/paint-stack` (or `$WTDR_FIRMWARE_STACK_ELF`).

#[path = "../src/pil_plant.rs"]
mod pil_plant;
#[path = "../src/pil_wall_follow.rs"]
#[allow(dead_code)]
mod pil_wall_follow;
mod qemu_common;

use device_sim::wall1d::{Wall1dMethod, Wall1dParams};
use device_sim::wall_follow::WallFollowParams;
use firmware_link::host::{LinkError, Qemu};
use firmware_link::pil;
use firmware_link::wire::{Request, Response, WATCHDOG_MAX_MS};
use pil_plant::PilWall1d;
use std::io::Write;
use std::time::{Duration, Instant};
use wtdr_core::controller::{Method, Params};

/// Top of the stack: the end of RAM in `firmware/memory.x` (4 MiB at 0x2000_0000), where
/// cortex-m-rt puts `_stack_start`.
const STACK_TOP: u32 = 0x2040_0000;
/// How much below the top is dumped and scanned.
const DUMP: u32 = 64 * 1024;
/// cortex-m-rt's paint (`cortex_m_rt::heap_start` to `_stack_start`).
const PAINT: u32 = 0xCCCC_CCCC;

#[test]
fn qemu_stack_high_water_mark_after_pil_runs_of_both_devices() {
    let elf = qemu_common::test_build("WTDR_FIRMWARE_STACK_ELF", "paint-stack", "paint-stack");
    let dir = std::env::temp_dir().join(format!("wtdr-stack-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let socket = dir.join("monitor.sock");
    let dump = dir.join("stack.bin");
    let _guard = qemu_common::lock();
    let qemu = Qemu::spawn_with_monitor(&elf, Duration::from_secs(20), &socket)
        .unwrap_or_else(|e| qemu_common::missing(e));
    let (mut link, _) = qemu
        .link(Duration::from_secs(3), Duration::from_secs(15))
        .unwrap_or_else(|e| panic!("firmware on QEMU did not answer: {e}; {}", qemu.output()));

    for method in [Wall1dMethod::Wtdr, Wall1dMethod::Tdpa] {
        let (mut plant, controller_method, params) =
            PilWall1d::new(&Wall1dParams::paper(method)).unwrap();
        link.set_params(controller_method, &params).unwrap();
        // The longest period: a host descheduled by a loaded machine must not end the run.
        link.set_watchdog(WATCHDOG_MAX_MS).unwrap();
        pil::run(&mut plant, &mut link, f64::from(params.period), 500, true).unwrap();
    }
    for method in [Method::Wtdr, Method::Conventional] {
        let p = WallFollowParams {
            method,
            duration: 0.5,
            ..WallFollowParams::default()
        };
        let (mut scene, controller_method, params) = pil_wall_follow::scene(&p).unwrap();
        link.set_params(controller_method, &params).unwrap();
        // The longest period: a host descheduled by a loaded machine must not end the run.
        link.set_watchdog(WATCHDOG_MAX_MS).unwrap();
        pil_wall_follow::run(&mut scene, &mut link, p.duration).unwrap();
    }
    // Parameter checks that refuse (the band check of eq. (29), a NaN).
    for bad in [
        Params {
            wave_impedance: 1e3,
            ..Params::default()
        },
        Params {
            stiffness: f32::NAN,
            ..Params::default()
        },
    ] {
        assert!(matches!(
            link.set_params(Method::Wtdr, &bad),
            Err(LinkError::Device(_))
        ));
    }
    match link.request(Request::GetParams) {
        Ok(Response::Params(_)) => {}
        other => panic!("{other:?}"),
    }

    let mut monitor = std::os::unix::net::UnixStream::connect(&socket).unwrap();
    writeln!(
        monitor,
        "pmemsave {:#x} {DUMP} \"{}\"",
        STACK_TOP - DUMP,
        dump.display()
    )
    .unwrap();
    let end = Instant::now() + Duration::from_secs(10);
    let bytes = loop {
        match std::fs::read(&dump) {
            Ok(b) if b.len() == DUMP as usize => break b,
            _ if Instant::now() < end => std::thread::sleep(Duration::from_millis(20)),
            other => panic!("no dump of the stack: {other:?}"),
        }
    };
    let _ = std::fs::remove_dir_all(&dir);
    let words: Vec<u32> = bytes
        .chunks_exact(4)
        .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
        .collect();
    let lowest_used = words
        .iter()
        .position(|&w| w != PAINT)
        .expect("some of the stack was used");
    assert!(
        lowest_used > 0,
        "the stack went deeper than the {DUMP} B scanned"
    );
    let high_water = (words.len() - lowest_used) * 4;
    println!(
        "stack high-water mark: {high_water} B (PIL runs of wall1d wtdr/tdpa and wall_follow \
         wtdr/conventional, refused parameters; paint and scan on QEMU mps2-an386)"
    );
    // The paint below the mark is intact: one contiguous used region at the top.
    assert!(words[..lowest_used].iter().all(|&w| w == PAINT));
    assert!(
        high_water > 256,
        "{high_water} B: the scan did not see the stack"
    );
}
