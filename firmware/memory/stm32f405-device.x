/* Interrupt handlers of the STM32F405 build: its table `__INTERRUPTS` (up to USART1, the only
   interrupt it unmasks) is in src/board/stm32f4.rs and names its handlers itself, so nothing
   is provided here. (The PAC's `rt` feature, not used, would bring a table of all 82.) */
