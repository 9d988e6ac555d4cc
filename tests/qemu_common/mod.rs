//! Starting the firmware on QEMU for the tests: one emulator at a time (a process-wide lock;
//! cargo runs test binaries one after another), a hard timeout on every wait, QEMU killed on
//! drop. A missing `qemu-system-arm` or ELF fails the test with the command that fixes it: no
//! QEMU test passes without running. To leave them out, filter them by name, which the test
//! summary counts as "filtered out": `cargo test -- --skip qemu`.

use firmware_link::host::{Link, Qemu};
use firmware_link::wire::{DeviceInfo, PROTOCOL_VERSION};
use std::path::Path;
use std::sync::{Mutex, MutexGuard};
use std::time::Duration;

static QEMU_LOCK: Mutex<()> = Mutex::new(());

/// QEMU running `elf`, with an open link after the handshake.
pub fn start(elf: &Path) -> (MutexGuard<'static, ()>, Qemu, Link, DeviceInfo) {
    let guard = QEMU_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let qemu = Qemu::spawn(elf, Duration::from_secs(20)).unwrap_or_else(|e| {
        panic!("{e} (the QEMU tests need it; `cargo test -- --skip qemu` leaves them out)")
    });
    let (link, info) = qemu
        .link(Duration::from_secs(3), Duration::from_secs(15))
        .unwrap_or_else(|e| panic!("firmware on QEMU did not answer: {e}; {}", qemu.output()));
    assert_eq!(info.protocol, PROTOCOL_VERSION);
    (guard, qemu, link, info)
}
