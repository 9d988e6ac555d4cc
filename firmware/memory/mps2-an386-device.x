/* Interrupt handlers of the board: every one of the 32 interrupts of mps2-an386 goes to
   DefaultHandler, whose table `__INTERRUPTS` is in src/board/mps2_an386.rs. */
