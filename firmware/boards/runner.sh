#!/bin/sh
# The runner of `cargo run` (.cargo/config.toml): an STM32F4 build goes to the board through a
# debug probe (probe-rs flashes it, attaches, and prints semihosting and the defmt log); any
# other build runs on QEMU mps2-an386 with its UART on a pty. The board is read from the ELF's
# entry point: in the STM32's flash at 0x0800_0000 (memory/stm32f405.x), or in mps2-an386's code
# memory at 0. PROBE_RS_CHIP overrides the chip (a Nucleo-F446RE:
# STM32F446RETx, with the PAC feature `stm32f446`, see README).
elf=$1
shift
entry=$(od -An -t x4 -j 24 -N 4 "$elf" | tr -d ' ')
if [ "${entry#080}" != "$entry" ]; then
  exec probe-rs run --chip "${PROBE_RS_CHIP:-STM32F405RGTx}" "$elf" "$@"
fi
exec qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -display none -monitor none \
  -semihosting-config enable=on,target=native -serial pty -kernel "$elf" "$@"
