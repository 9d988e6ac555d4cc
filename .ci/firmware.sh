#!/usr/bin/env bash
# Builds the firmware for thumbv7em-none-eabihf, checks its formatting and lints, prints its
# flash/RAM size and whether any panic path is left in the release ELF.
# Usage: .ci/firmware.sh   (from anywhere; needs rustup)
set -euo pipefail
cd "$(dirname "$0")/../firmware"

rustup target add thumbv7em-none-eabihf
rustup component add llvm-tools rustfmt clippy

cargo build --release
cargo fmt --check
cargo clippy --release -- -D warnings

ELF=target/thumbv7em-none-eabihf/release/wtdr-firmware
SYSROOT=$(rustc --print sysroot)
HOST=$(rustc -vV | sed -n 's/^host: //p')
BIN="$SYSROOT/lib/rustlib/$HOST/bin"

echo "== size of $ELF (text = flash, bss + data = static RAM; the stack comes on top)"
"$BIN/llvm-size" "$ELF"
echo "== functions that branch to a panic entry point (none = no panic path left)"
"$BIN/llvm-objdump" -d -C --no-show-raw-insn "$ELF" | awk -f panic-callers.awk | sort | uniq -c || true
