//! Puts the selected board's memory map (`memory/<board>.x` as `memory.x`) and, for a board
//! without a PAC, its interrupt table (`device.x`) on the linker search path for cortex-m-rt's
//! `link.x`. A board with a PAC gets `device.x` from the PAC's own build script. With the
//! `defmt` feature, also defmt's linker script.
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR set by cargo"));
    let stm32f4 = env::var_os("CARGO_FEATURE_BOARD_STM32F4").is_some();
    let (memory, device) = if stm32f4 {
        ("memory/stm32f405.x", None)
    } else {
        ("memory/mps2-an386.x", Some("memory/mps2-an386-device.x"))
    };
    fs::copy(memory, out.join("memory.x")).expect("copy memory.x");
    if let Some(device) = device {
        fs::copy(device, out.join("device.x")).expect("copy device.x");
    }
    println!("cargo:rustc-link-search={}", out.display());
    // defmt's linker script (from the defmt crate) places its format-string table.
    if env::var_os("CARGO_FEATURE_DEFMT").is_some() {
        println!("cargo:rustc-link-arg=-Tdefmt.x");
    }
    println!("cargo:rerun-if-changed=memory");
    println!("cargo:rerun-if-changed=build.rs");
}
