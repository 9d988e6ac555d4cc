//! The QEMU board choice of `wtdr pil --qemu --board NAME`.

use firmware_link::host::Machine;

/// Parses a QEMU machine name (`mps2-an386`, `netduinoplus2`) for clap.
pub fn parse_machine(name: &str) -> Result<Machine, String> {
    Machine::parse(name).map_err(|e| e.to_string())
}
