/* STM32F405RG (QEMU netduinoplus2, a Nucleo/Feather F405): 1 MiB flash at 0x08000000,
   SRAM1 + SRAM2 = 128 KiB contiguous at 0x20000000 (the 64 KiB CCM at 0x10000000 is unused).
   A Nucleo-F446RE has 512 KiB of flash: set FLASH LENGTH = 512K for it. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1M
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
