//! STM32F405 (QEMU `netduinoplus2`; a Nucleo or Feather F405 board): USART1 on PA9 (TX) /
//! PA10 (RX) for the link, SysTick as the millisecond clock, the independent watchdog (IWDG) as
//! the hardware watchdog, actuator outputs held in RAM (wire a DAC or timer PWM here), and the
//! fatal stop. Registers through ST's maps in the `stm32f4` PAC (RM0090).
//!
//! Clocks: on the real chip, 168 MHz from the 16 MHz HSI through the PLL (M 16, N 336, P 2,
//! Q 7), AHB 168 MHz, APB1 42 MHz, APB2 84 MHz, five flash wait states. QEMU 7.2 models no RCC
//! (every read is 0) and runs the core at 168 MHz already, so a clock-ready bit would never
//! come: the set-up runs only where the RCC answers (HSIRDY reads 1 out of reset on every
//! STM32F4), and every wait on the real chip is bounded, falling back to the HSI.
#![allow(unsafe_code)]

use super::shared::{self, RamActuators, SysTickClock};
use cortex_m::peripheral::{syst::SystClkSource, NVIC};
use cortex_m_rt::exception;
use firmware_link::wire::Fault;
use stm32f4::stm32f405 as pac;

/// Board name reported in `Hello`.
pub const NAME: &str = "stm32f405";

/// Core clock with the PLL on (and QEMU's fixed core clock), Hz.
const PLL_HZ: u32 = 168_000_000;
/// Core clock out of reset (HSI), Hz: what the chip keeps when the PLL does not lock.
const HSI_HZ: u32 = 16_000_000;
/// APB2 (USART1's bus) divider from the core clock with the PLL on.
const APB2_DIV_PLL: u32 = 2;
/// Serial rate of USART1 (8N1). QEMU's pty ignores it.
const BAUD: u32 = 115_200;
/// Polls of a clock-ready flag before the set-up gives up on it (the HSI and PLL lock in
/// well under 1 ms: a few thousand polls at 16 MHz).
const READY_SPINS: u32 = 100_000;
/// Polls of a full transmitter before the fatal path gives up on its report.
const FATAL_TX_SPINS: u32 = 100_000;
/// IWDG: LSI (about 32 kHz, RM0090 5.2.5) divided by 32 gives about 1 kHz counts.
const IWDG_COUNTS_PER_MS: u32 = 1;

fn usart1() -> &'static pac::usart1::RegisterBlock {
    // SAFETY: a fixed MMIO block; every register access is a volatile read or write, and the
    // only writers are the owning `Usart1` and the fatal path (with interrupts masked).
    unsafe { &*pac::USART1::ptr() }
}

fn iwdg() -> &'static pac::iwdg::RegisterBlock {
    // SAFETY: as in `usart1`; only `Iwdg` writes it.
    unsafe { &*pac::IWDG::ptr() }
}

/// USART1.
pub struct Usart1 {
    overruns: u32,
}

impl super::Port for Usart1 {
    fn read(&mut self) -> Option<u8> {
        let u = usart1();
        let sr = u.sr.read();
        if sr.ore().bit_is_set() {
            self.overruns = self.overruns.wrapping_add(1);
        }
        // Reading SR then DR clears RXNE and ORE (RM0090 30.6.1).
        if sr.rxne().bit_is_set() || sr.ore().bit_is_set() {
            let b = u.dr.read().dr().bits() as u8;
            sr.rxne().bit_is_set().then_some(b)
        } else {
            None
        }
    }

    fn write_all(&mut self, bytes: &[u8]) {
        let u = usart1();
        for &b in bytes {
            while u.sr.read().txe().bit_is_clear() {}
            u.dr.write(|w| w.dr().bits(u16::from(b)));
        }
    }
}

impl super::Uart for Usart1 {
    fn take_overruns(&mut self) -> u32 {
        core::mem::replace(&mut self.overruns, 0)
    }
}

/// The independent watchdog: clocked by the LSI, it resets the chip on expiry. It has no early
/// interrupt: the outputs are zero again from reset on, and the host sees the device start
/// over (`Hello` after reset). QEMU 7.2 does not model it (its registers read 0 there).
pub struct Iwdg {
    _private: (),
}

impl super::HardwareWatchdog for Iwdg {
    /// Reset after 250 ms without a feed (LSI tolerance 17-47 kHz: 170-370 ms).
    const PERIOD_MS: u32 = 250;

    fn start(&mut self) {
        let w = iwdg();
        w.kr.write(|w| w.key().start());
        w.kr.write(|w| w.key().enable());
        w.pr.write(|w| w.pr().divide_by32());
        // RLR takes 12 bits; 250 fits.
        w.rlr
            .write(|w| w.rl().bits((Self::PERIOD_MS * IWDG_COUNTS_PER_MS) as u16));
        w.kr.write(|w| w.key().reset());
    }

    fn feed(&mut self) {
        iwdg().kr.write(|w| w.key().reset());
    }
}

/// The board's peripherals.
pub struct Board {
    /// Host link.
    pub uart: Usart1,
    /// Millisecond clock.
    pub clock: SysTickClock,
    /// Outputs.
    pub actuators: RamActuators,
    /// Hardware watchdog (not started).
    pub watchdog: Iwdg,
}

/// Spins until `ready` holds, at most [`READY_SPINS`] polls; whether it came.
fn wait_for(ready: impl Fn() -> bool) -> bool {
    (0..READY_SPINS).any(|_| ready())
}

/// Sets the real chip's clocks (168 MHz from the HSI through the PLL) and returns the core
/// clock. Under QEMU (no RCC: HSIRDY reads 0 although the HSI runs from reset) it changes
/// nothing and returns QEMU's 168 MHz.
fn clocks(rcc: &pac::RCC, flash: &pac::FLASH) -> u32 {
    if rcc.cr.read().hsirdy().bit_is_clear() {
        return PLL_HZ;
    }
    rcc.pllcfgr.write(|w| unsafe {
        // SAFETY: M 16, N 336, Q 7 are in their ranges (RM0090 7.3.2): VCO 336 MHz, P 2: 168 MHz.
        w.pllsrc()
            .hsi()
            .pllp()
            .div2()
            .pllm()
            .bits(16)
            .plln()
            .bits(336)
            .pllq()
            .bits(7)
    });
    rcc.cr.modify(|_, w| w.pllon().on());
    if !wait_for(|| rcc.cr.read().pllrdy().bit_is_set()) {
        rcc.cr.modify(|_, w| w.pllon().off());
        return HSI_HZ;
    }
    // Five wait states at 168 MHz and 2.7-3.6 V (RM0090 table 10), before the switch.
    flash.acr.modify(|_, w| {
        w.latency()
            .ws5()
            .prften()
            .set_bit()
            .icen()
            .set_bit()
            .dcen()
            .set_bit()
    });
    rcc.cfgr
        .modify(|_, w| w.hpre().div1().ppre1().div4().ppre2().div2());
    rcc.cfgr.modify(|_, w| w.sw().pll());
    if !wait_for(|| rcc.cfgr.read().sws().is_pll()) {
        rcc.cfgr.modify(|_, w| w.sw().hsi());
        return HSI_HZ;
    }
    PLL_HZ
}

impl Board {
    /// Sets the clocks (real chip only), USART1 on PA9/PA10 at [`BAUD`], a 1 kHz SysTick,
    /// outputs zero. Returns `None` when called twice.
    pub fn take() -> Option<Board> {
        if !shared::first_take() {
            return None;
        }
        shared::safe_outputs();
        let mut cp = cortex_m::Peripherals::take()?;
        let dp = pac::Peripherals::take()?;
        let core_hz = clocks(&dp.RCC, &dp.FLASH);
        let pclk2 = if core_hz == PLL_HZ {
            core_hz / APB2_DIV_PLL
        } else {
            core_hz
        };
        dp.RCC.ahb1enr.modify(|_, w| w.gpioaen().enabled());
        dp.RCC.apb2enr.modify(|_, w| w.usart1en().enabled());
        // PA9 = USART1_TX, PA10 = USART1_RX: alternate function 7 (datasheet table 9).
        dp.GPIOA.afrh.modify(|_, w| w.afrh9().af7().afrh10().af7());
        dp.GPIOA
            .moder
            .modify(|_, w| w.moder9().alternate().moder10().alternate());
        // Oversampling by 16: BRR = f_PCLK / baud, mantissa and fraction in one (RM0090 30.3.4).
        // SAFETY: any 16-bit value is a valid BRR.
        dp.USART1
            .brr
            .write(|w| unsafe { w.bits((pclk2 + BAUD / 2) / BAUD) });
        dp.USART1
            .cr1
            .write(|w| w.ue().enabled().te().enabled().re().enabled());
        cp.SYST.set_clock_source(SystClkSource::Core);
        cp.SYST.set_reload(core_hz / 1000 - 1);
        cp.SYST.clear_current();
        cp.SYST.enable_interrupt();
        cp.SYST.enable_counter();
        Some(Board {
            uart: Usart1 { overruns: 0 },
            clock: SysTickClock::new(),
            actuators: RamActuators::new(),
            watchdog: Iwdg { _private: () },
        })
    }

    /// Sleeps until the next interrupt (a received byte or the 1 ms tick). With interrupts
    /// masked it arms the receive interrupt (in the USART and the NVIC), checks RXNE, sleeps,
    /// and disarms it, so a byte arriving in between still wakes it and the main loop (not a
    /// handler) reads it. The USART1 handler never runs: QEMU 7.2 lowers the USART's interrupt
    /// line only on a read of DR, not when RXNEIE clears, so an enabled line would re-enter
    /// the handler until the main loop reads (it never would).
    pub fn wait(&self) {
        let u = usart1();
        cortex_m::interrupt::disable();
        if u.sr.read().rxne().bit_is_clear() {
            u.cr1.modify(|_, w| w.rxneie().enabled());
            // SAFETY: PRIMASK is set, so its handler cannot run before `mask` below.
            unsafe { NVIC::unmask(pac::Interrupt::USART1) };
            cortex_m::asm::wfi();
            NVIC::mask(pac::Interrupt::USART1);
            u.cr1.modify(|_, w| w.rxneie().disabled());
            NVIC::unpend(pac::Interrupt::USART1);
        }
        // SAFETY: re-enables what `disable` masked; no critical section is open here.
        unsafe { cortex_m::interrupt::enable() };
    }
}

/// The end of every fault path ([`shared::fatal`]), the report through USART1; the halt
/// lasts until the IWDG, no longer fed, resets the chip.
pub fn fatal(why: Fault) -> ! {
    let u = usart1();
    shared::fatal(why, |b| {
        let mut spins = 0;
        while u.sr.read().txe().bit_is_clear() && spins < FATAL_TX_SPINS {
            spins += 1;
        }
        u.dr.write(|w| w.dr().bits(u16::from(b)));
    })
}

#[exception]
fn SysTick() {
    shared::tick();
}

/// USART1's interrupt handler. Unreachable (`wait` masks it in the NVIC whenever interrupts
/// are on); should it run, it disarms the source, the main loop reads.
extern "C" fn usart1_interrupt() {
    usart1().cr1.modify(|_, w| w.rxneie().disabled());
}

/// Entries of the interrupt table: up to USART1 (position 37, RM0090 table 61), the only
/// interrupt this firmware ever unmasks. An interrupt past the table's end is never enabled,
/// so it cannot be taken; the PAC's full table (82 entries) would take 176 bytes more of flash.
const IRQS: usize = pac::Interrupt::USART1 as usize + 1;

extern "C" {
    fn DefaultHandler();
}

/// The interrupt part of the vector table: USART1's handler, `DefaultHandler` for the others.
#[link_section = ".vector_table.interrupts"]
#[no_mangle]
static __INTERRUPTS: [unsafe extern "C" fn(); IRQS] = {
    let mut table = [DefaultHandler as unsafe extern "C" fn(); IRQS];
    table[IRQS - 1] = usart1_interrupt;
    table
};

#[exception]
unsafe fn HardFault(_frame: &cortex_m_rt::ExceptionFrame) -> ! {
    fatal(Fault::HardFault)
}
