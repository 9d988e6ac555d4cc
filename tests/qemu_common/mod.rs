//! Starting the firmware on QEMU for the tests: one emulator at a time (a process-wide lock;
//! cargo runs test binaries one after another), a hard timeout on every wait, QEMU killed on
//! drop. A missing `qemu-system-arm` or ELF fails the test with the command that fixes it: no
//! QEMU test passes without running. To leave them out, filter them by name, which the test
//! summary counts as "filtered out": `cargo test -- --skip qemu`.

use firmware_link::host::{Link, Machine, Qemu};
use firmware_link::wire::{DeviceInfo, PROTOCOL_VERSION};
use std::path::Path;
use std::sync::{Mutex, MutexGuard};
use std::time::Duration;

static QEMU_LOCK: Mutex<()> = Mutex::new(());

/// A firmware test build in `firmware/target/<sub>` (or at `$var`), built with `features`;
/// a missing one fails the test with the command that builds it.
#[allow(dead_code)]
pub fn test_build(var: &str, sub: &str, features: &str) -> std::path::PathBuf {
    let elf = firmware_link::host::firmware_elf_in(var, sub);
    assert!(
        elf.is_file(),
        "firmware test build {} not found: `cd firmware && cargo build --release --features \
         {features} --target-dir target/{sub}` (or `.ci/firmware.sh`), or set {var}",
        elf.display()
    );
    elf
}

/// The lock every QEMU test holds while its emulator runs.
pub fn lock() -> MutexGuard<'static, ()> {
    QEMU_LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// What a QEMU that could not start means for a test.
pub fn missing(e: impl std::fmt::Display) -> ! {
    panic!("{e} (the QEMU tests need it; `cargo test -- --skip qemu` leaves them out)")
}

/// QEMU `mps2-an386` running `elf`, with an open link after the handshake.
#[allow(dead_code)]
pub fn start(elf: &Path) -> (MutexGuard<'static, ()>, Qemu, Link, DeviceInfo) {
    start_on(Machine::Mps2An386, elf)
}

/// The release ELF of `machine`'s board; a missing one fails the test with the command that
/// builds it.
#[allow(dead_code)]
pub fn release_elf(machine: Machine) -> std::path::PathBuf {
    let elf = machine.firmware_elf();
    assert!(
        elf.is_file(),
        "firmware ELF {} for {} not found: `{}` (or `.ci/firmware.sh`), or set {}",
        elf.display(),
        machine.name(),
        machine.build_command(),
        machine.elf_var()
    );
    elf
}

/// QEMU `machine` running `elf`, with an open link after the handshake.
#[allow(dead_code)]
pub fn start_on(machine: Machine, elf: &Path) -> (MutexGuard<'static, ()>, Qemu, Link, DeviceInfo) {
    let guard = lock();
    let qemu = Qemu::spawn_on(machine, elf, Duration::from_secs(20)).unwrap_or_else(|e| missing(e));
    let (link, info) = qemu
        .link(Duration::from_secs(3), Duration::from_secs(15))
        .unwrap_or_else(|e| panic!("firmware on QEMU did not answer: {e}; {}", qemu.output()));
    assert_eq!(info.protocol, PROTOCOL_VERSION);
    (guard, qemu, link, info)
}
