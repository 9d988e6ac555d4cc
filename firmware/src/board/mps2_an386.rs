//! QEMU `mps2-an386` (Cortex-M4F, 25 MHz): CMSDK UART0 at 0x4000_4000, SysTick as the
//! millisecond clock, the CMSDK watchdog at 0x4000_8000 as the hardware watchdog, actuator
//! outputs held in RAM (the emulator has no DAC), and the fatal stop.
//!
//! CMSDK APB UART registers (ARM DDI 0479C, 4.3): DATA +0x00, STATE +0x04 (bit 0 TX full,
//! bit 1 RX full, bits 2/3 TX/RX overrun, write 1 to clear), CTRL +0x08 (bit 0 TX enable, bit 1
//! RX enable, bit 3 RX interrupt enable), INTSTATUS/INTCLEAR +0x0C, BAUDDIV +0x10 (>= 16).
//! UART0 RX is interrupt 0 of this machine.
//!
//! CMSDK APB watchdog (ARM DDI 0479C, 4.6): LOAD +0x00, CONTROL +0x08 (bit 0 INTEN, bit 1
//! RESEN), INTCLR +0x0C (a write clears the interrupt and reloads the counter), LOCK +0xC00
//! (0x1ACCE551 unlocks, anything else locks). Counting WDOGCLK (25 MHz here) down from LOAD, it
//! raises its interrupt (wired to NMI on this machine) at zero, reloads, and resets the system
//! when it reaches zero again with the interrupt still set. QEMU 7.2 models both.
#![allow(unsafe_code)]

use super::shared::{self, RamActuators, SysTickClock};
use core::ptr::{read_volatile, write_volatile};
use cortex_m::interrupt::InterruptNumber;
use cortex_m::peripheral::{syst::SystClkSource, NVIC};
use cortex_m_rt::exception;
use firmware_link::wire::Fault;

/// Board name reported in `Hello`.
pub const NAME: &str = "qemu-mps2-an386";

/// Core clock, Hz (the FPGA images' SYSCLK; also WDOGCLK).
const CORE_HZ: u32 = 25_000_000;
/// Serial rate the UART is programmed for; QEMU's pty ignores it, a real link at 1 kHz needs
/// about 1 Mbaud (see the README).
const BAUD: u32 = 115_200;

/// The registers used, by address: CMSDK UART0 at 0x4000_4000, the CMSDK watchdog at
/// 0x4000_8000 (offsets as in the module documentation).
#[derive(Clone, Copy)]
#[repr(usize)]
enum Reg {
    UartData = 0x4000_4000,
    UartState = 0x4000_4004,
    UartCtrl = 0x4000_4008,
    UartIntClear = 0x4000_400C,
    UartBaudDiv = 0x4000_4010,
    WdogLoad = 0x4000_8000,
    WdogControl = 0x4000_8008,
    WdogIntClr = 0x4000_800C,
    WdogLock = 0x4000_8C00,
}

impl Reg {
    fn read(self) -> u32 {
        // SAFETY: every `Reg` is a register of UART0 or the watchdog, which exist at these
        // addresses on mps2-an386; 32-bit aligned MMIO.
        unsafe { read_volatile(self as usize as *const u32) }
    }

    fn write(self, value: u32) {
        // SAFETY: as in `read`.
        unsafe { write_volatile(self as usize as *mut u32, value) }
    }
}

// UART STATE and CTRL bits, INTCLEAR's receive bit.
const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const STATE_RX_OVERRUN: u32 = 1 << 3;
const STATE_OVERRUNS: u32 = 0b1100;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;
const CTRL_RX_INT_EN: u32 = 1 << 3;
const INT_RX: u32 = 1 << 1;
// Watchdog unlock key and CONTROL bits.
const WDOG_UNLOCK_KEY: u32 = 0x1ACC_E551;
const WDOG_INTEN: u32 = 1 << 0;
const WDOG_RESEN: u32 = 1 << 1;

/// Polls of a full transmitter before the fatal path gives up on its report (a stuck UART must
/// not keep the core from halting): far more than one byte time at any rate.
const FATAL_TX_SPINS: u32 = 100_000;

#[derive(Clone, Copy)]
struct Irq(u16);
// SAFETY: 0 is a valid interrupt number of this machine (UART0 RX).
unsafe impl InterruptNumber for Irq {
    fn number(self) -> u16 {
        self.0
    }
}
const UART0_RX_IRQ: Irq = Irq(0);

/// CMSDK UART0.
pub struct CmsdkUart {
    overruns: u32,
}

impl super::Port for CmsdkUart {
    fn read(&mut self) -> Option<u8> {
        let state = Reg::UartState.read();
        if state & STATE_OVERRUNS != 0 {
            if state & STATE_RX_OVERRUN != 0 {
                self.overruns = self.overruns.wrapping_add(1);
            }
            Reg::UartState.write(STATE_OVERRUNS);
        }
        if state & STATE_RX_FULL != 0 {
            Some(Reg::UartData.read() as u8)
        } else {
            None
        }
    }

    fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            while Reg::UartState.read() & STATE_TX_FULL != 0 {}
            Reg::UartData.write(u32::from(b));
        }
    }
}

impl super::Uart for CmsdkUart {
    fn take_overruns(&mut self) -> u32 {
        core::mem::replace(&mut self.overruns, 0)
    }
}

/// The CMSDK watchdog.
pub struct CmsdkWatchdog {
    _private: (),
}

impl CmsdkWatchdog {
    fn unlocked(f: impl FnOnce()) {
        Reg::WdogLock.write(WDOG_UNLOCK_KEY);
        f();
        Reg::WdogLock.write(0);
    }
}

impl super::HardwareWatchdog for CmsdkWatchdog {
    /// NMI (outputs zero, report, halt) after 250 ms without a feed, reset 250 ms later. The
    /// main loop feeds it every pass (at least every 1 ms tick), so only a hung firmware lets
    /// it run out; the margin covers a host that deschedules the emulator for a while.
    const PERIOD_MS: u32 = 250;

    fn start(&mut self) {
        Self::unlocked(|| {
            Reg::WdogLoad.write(CORE_HZ / 1000 * Self::PERIOD_MS);
            Reg::WdogControl.write(WDOG_INTEN | WDOG_RESEN);
        });
    }

    fn feed(&mut self) {
        Self::unlocked(|| Reg::WdogIntClr.write(1));
    }
}

/// The board's peripherals.
pub struct Board {
    /// Host link.
    pub uart: CmsdkUart,
    /// Millisecond clock.
    pub clock: SysTickClock,
    /// Outputs.
    pub actuators: RamActuators,
    /// Hardware watchdog (not started).
    pub watchdog: CmsdkWatchdog,
}

impl Board {
    /// Initialises UART0 (RX interrupt on, to wake `wait`) and a 1 kHz SysTick, outputs zero.
    /// Returns `None` when called twice.
    pub fn take() -> Option<Board> {
        if !shared::first_take() {
            return None;
        }
        shared::safe_outputs();
        let mut cp = cortex_m::Peripherals::take()?;
        Reg::UartCtrl.write(0);
        Reg::UartBaudDiv.write(CORE_HZ / BAUD);
        Reg::UartCtrl.write(CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN);
        cp.SYST.set_clock_source(SystClkSource::Core);
        cp.SYST.set_reload(CORE_HZ / 1000 - 1);
        cp.SYST.clear_current();
        cp.SYST.enable_interrupt();
        cp.SYST.enable_counter();
        // SAFETY: the handler below only clears the UART's interrupt flag; no shared state.
        unsafe { NVIC::unmask(UART0_RX_IRQ) };
        Some(Board {
            uart: CmsdkUart { overruns: 0 },
            clock: SysTickClock::new(),
            actuators: RamActuators::new(),
            watchdog: CmsdkWatchdog { _private: () },
        })
    }

    /// Sleeps until the next interrupt (a received byte or the 1 ms tick). Interrupts are
    /// masked between the check and `wfi`, so a byte arriving in between still wakes it.
    pub fn wait(&self) {
        cortex_m::interrupt::disable();
        if Reg::UartState.read() & STATE_RX_FULL == 0 {
            cortex_m::asm::wfi();
        }
        // SAFETY: re-enables what `disable` masked; no critical section is open here.
        unsafe { cortex_m::interrupt::enable() };
    }
}

/// The end of every fault path ([`shared::fatal`]), the report through UART0.
pub fn fatal(why: Fault) -> ! {
    shared::fatal(why, |b| {
        let mut spins = 0;
        while Reg::UartState.read() & STATE_TX_FULL != 0 && spins < FATAL_TX_SPINS {
            spins += 1;
        }
        Reg::UartData.write(u32::from(b));
    })
}

/// Entries of the interrupt table: up to UART0 RX (interrupt 0), the only interrupt this
/// firmware unmasks; the machine has 32. An interrupt past the table's end is never enabled, so
/// it cannot be taken (the full table would take 124 bytes more of flash).
const IRQS: usize = UART0_RX_IRQ.0 as usize + 1;

extern "C" {
    fn DefaultHandler();
}

/// The interrupt part of the vector table: `DefaultHandler`. (Without a device crate
/// cortex-m-rt would reserve all 240 entries, 956 bytes more of flash.)
#[link_section = ".vector_table.interrupts"]
#[no_mangle]
static __INTERRUPTS: [unsafe extern "C" fn(); IRQS] = [DefaultHandler; IRQS];

#[exception]
fn SysTick() {
    shared::tick();
}

#[exception]
unsafe fn DefaultHandler(_irqn: i16) {
    Reg::UartIntClear.write(INT_RX);
}

/// The hardware watchdog's first expiry: the main loop has stopped.
#[exception]
unsafe fn NonMaskableInt() {
    fatal(Fault::LoopStalled)
}

#[exception]
unsafe fn HardFault(_frame: &cortex_m_rt::ExceptionFrame) -> ! {
    fatal(Fault::HardFault)
}
