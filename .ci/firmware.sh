#!/usr/bin/env bash
# Builds the firmware for thumbv7em-none-eabihf (the release ELFs of both boards, mps2-an386
# and stm32f4, the test build with
# `TestFault`, the stack-painting build), checks its formatting and lints, and fails when the
# release ELF has a panic branch left or outgrows its flash budget. Prints flash and RAM per
# board, the largest symbols, and the stack high-water mark measured on QEMU (paint and scan).
# Usage: .ci/firmware.sh   (from anywhere; needs rustup; qemu-system-arm for the stack step)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT/firmware"

# The firmware is outside the workspace, with its own lockfile and target dir; the tests look
# for it in firmware/target. A CARGO_TARGET_DIR set for the workspace must not move it.
fw_cargo() { env -u CARGO_TARGET_DIR cargo "$@"; }

# Flash budget of each board's release image, bytes (.vector_table + .text + .rodata + .data):
# 16 KiB, the goal, for the STM32F405 (which takes 16 384 B), a little above the 16 008 B the
# mps2-an386 image takes (firmware/README.md, "Size", says where the bytes go).
FLASH_LIMIT_MPS2=16128
FLASH_LIMIT_STM32F4=16384

rustup target add thumbv7em-none-eabihf
rustup component add llvm-tools rustfmt clippy

fw_cargo build --release
fw_cargo build-stm32f4
fw_cargo build --release --features mcu-cost --target-dir target/mcu-cost
fw_cargo build --release --no-default-features --features board-stm32f4,mcu-cost --target-dir target/mcu-cost-stm32f4
fw_cargo build --release --features test-faults --target-dir target/test-faults
fw_cargo build --release --features paint-stack --target-dir target/paint-stack
# defmt logging over RTT, for a board under a debug probe (off in every other build).
fw_cargo build --release --no-default-features --features board-stm32f4,defmt --target-dir target/defmt-stm32f4
fw_cargo fmt --check
fw_cargo clippy --release -- -D warnings
fw_cargo clippy --release --no-default-features --features board-stm32f4 --target-dir target/stm32f4 -- -D warnings
fw_cargo clippy --release --features test-faults --target-dir target/test-faults -- -D warnings
fw_cargo clippy --release --features mcu-cost --target-dir target/mcu-cost -- -D warnings
fw_cargo clippy --release --no-default-features --features board-stm32f4,defmt --target-dir target/defmt-stm32f4 -- -D warnings

SYSROOT=$(rustc --print sysroot)
HOST=$(rustc -vV | sed -n 's/^host: //p')
BIN="$SYSROOT/lib/rustlib/$HOST/bin"

# Sizes, largest symbols and the panic-branch and flash checks of one board's release ELF.
check_board() {
  local name=$1 ELF=$2 FLASH_LIMIT=$3
  section() { "$BIN/llvm-size" -A "$ELF" | awk -v s="$1" '$1 == s { print $2 }'; }
  local FLASH=$(( $(section .vector_table) + $(section .text) + $(section .rodata) + $(section .data) ))
  local RAM=$(( $(section .data) + $(section .bss) + $(section .uninit) ))
  echo "== board $name: flash $FLASH B (limit $FLASH_LIMIT B), static RAM $RAM B (+ stack)"
  "$BIN/llvm-size" -A "$ELF" | grep -E '^(\.vector_table|\.text|\.rodata|\.data|\.bss|\.uninit) '

  echo "== $name: where the flash goes (bytes per group, firmware/size-groups.awk)"
  "$BIN/llvm-nm" --size-sort --radix=d -S -C "$ELF" | awk -f size-groups.awk

  echo "== $name: largest symbols (bytes)"
  "$BIN/llvm-nm" --size-sort --radix=d -S -C "$ELF" | awk '$3 ~ /^[tTrRdD]$/' | tail -25 |
    awk '{ n = $4; for (i = 5; i <= NF; i++) n = n " " $i; printf "%7d  %s\n", $2, substr(n, 1, 110) }'

  echo "== $name: functions from which a panic can be reached (must be none)"
  local PANICS
  PANICS=$("$BIN/llvm-objdump" -d -C --no-show-raw-insn "$ELF" | awk -f panic-callers.awk | sort | uniq -c)
  if [ -n "$PANICS" ]; then
    echo "$PANICS"
    echo "error: the $name release ELF has panic branches left" >&2
    exit 1
  fi
  echo "none"
  if "$BIN/llvm-nm" -C "$ELF" | grep -q rust_begin_unwind; then
    echo "(the panic handler is linked, but unreachable)"
  else
    echo "(the panic handler is not even linked: nothing refers to it)"
  fi

  if [ "$FLASH" -gt "$FLASH_LIMIT" ]; then
    echo "error: $name flash $FLASH B exceeds the budget of $FLASH_LIMIT B" >&2
    exit 1
  fi
}
check_board qemu-mps2-an386 target/thumbv7em-none-eabihf/release/wtdr-firmware "$FLASH_LIMIT_MPS2"
check_board stm32f405 target/stm32f4/thumbv7em-none-eabihf/release/wtdr-firmware "$FLASH_LIMIT_STM32F4"

# One execution trace per board gives both the table and the profile (a trace of the two-link
# step takes minutes under -singlestep).
echo "== cycles per control step (QEMU -icount shift=0 and an execution trace, both boards),"
echo "== and where the instructions of the WTDR step go"
(cd "$ROOT" && cargo run --quiet -- mcu-cost --profile --top 6)

echo "== stack high-water mark (paint and scan on QEMU)"
cd "$ROOT"
cargo test --test qemu_stack -- --nocapture 2>&1 | grep -E 'stack high-water mark|test result|panicked|error' 
test "${PIPESTATUS[0]}" -eq 0
