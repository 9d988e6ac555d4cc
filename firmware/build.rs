//! Puts the selected board's memory map (`memory/<board>.x` as `memory.x`) and its
//! `device.x` (the interrupt handler names; each board module writes its own table) on the
//! linker search path for cortex-m-rt's `link.x`. With the
//! `defmt` feature, also defmt's linker script.
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR set by cargo"));
    let stm32f4 = env::var_os("CARGO_FEATURE_BOARD_STM32F4").is_some();
    let (memory, device) = if stm32f4 {
        ("memory/stm32f405.x", "memory/stm32f405-device.x")
    } else {
        ("memory/mps2-an386.x", "memory/mps2-an386-device.x")
    };
    fs::copy(memory, out.join("memory.x")).expect("copy memory.x");
    fs::copy(device, out.join("device.x")).expect("copy device.x");
    println!("cargo:rustc-link-search={}", out.display());
    // defmt's linker script (from the defmt crate) places its format-string table.
    if env::var_os("CARGO_FEATURE_DEFMT").is_some() {
        println!("cargo:rustc-link-arg=-Tdefmt.x");
    }
    println!("cargo:rerun-if-changed=memory");
    println!("cargo:rerun-if-changed=build.rs");
}
