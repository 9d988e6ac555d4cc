/* Interrupt handlers of the board: its table `__INTERRUPTS` (up to UART0 RX, the only
   interrupt it unmasks, handled by DefaultHandler) is in src/board/mps2_an386.rs, so nothing
   is provided here. */
