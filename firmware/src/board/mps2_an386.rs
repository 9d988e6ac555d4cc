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

/// A register of CMSDK UART0 (at 0x4000_4000), by its offset.
#[derive(Clone, Copy)]
#[repr(usize)]
enum Uart0 {
    Data = 0x00,
    State = 0x04,
    Ctrl = 0x08,
    IntClear = 0x0C,
    BaudDiv = 0x10,
}

/// A register of the CMSDK watchdog (at 0x4000_8000), by its offset.
#[derive(Clone, Copy)]
#[repr(usize)]
enum Wdog {
    Load = 0x00,
    Control = 0x08,
    IntClr = 0x0C,
    Lock = 0xC00,
}

impl Uart0 {
    const BASE: usize = 0x4000_4000;

    fn read(self) -> u32 {
        read_reg(Self::BASE + self as usize)
    }

    fn write(self, value: u32) {
        write_reg(Self::BASE + self as usize, value)
    }
}

impl Wdog {
    const BASE: usize = 0x4000_8000;

    fn write(self, value: u32) {
        write_reg(Self::BASE + self as usize, value)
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

fn read_reg(addr: usize) -> u32 {
    // SAFETY: callers pass a register of UART0 or the watchdog ([`Uart0`], [`Wdog`]), which
    // exist at these addresses on mps2-an386; 32-bit aligned MMIO.
    unsafe { read_volatile(addr as *const u32) }
}

fn write_reg(addr: usize, value: u32) {
    // SAFETY: as in `read_reg`.
    unsafe { write_volatile(addr as *mut u32, value) }
}

/// CMSDK UART0.
pub struct CmsdkUart {
    overruns: u32,
}

impl super::Port for CmsdkUart {
    fn read(&mut self) -> Option<u8> {
        let state = Uart0::State.read();
        if state & STATE_OVERRUNS != 0 {
            if state & STATE_RX_OVERRUN != 0 {
                self.overruns = self.overruns.wrapping_add(1);
            }
            Uart0::State.write(STATE_OVERRUNS);
        }
        if state & STATE_RX_FULL != 0 {
            Some(Uart0::Data.read() as u8)
        } else {
            None
        }
    }

    fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            while Uart0::State.read() & STATE_TX_FULL != 0 {}
            Uart0::Data.write(u32::from(b));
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
        Wdog::Lock.write(WDOG_UNLOCK_KEY);
        f();
        Wdog::Lock.write(0);
    }
}

impl super::HardwareWatchdog for CmsdkWatchdog {
    /// NMI (outputs zero, report, halt) after 250 ms without a feed, reset 250 ms later. The
    /// main loop feeds it every pass (at least every 1 ms tick), so only a hung firmware lets
    /// it run out; the margin covers a host that deschedules the emulator for a while.
    const PERIOD_MS: u32 = 250;

    fn start(&mut self) {
        Self::unlocked(|| {
            Wdog::Load.write(CORE_HZ / 1000 * Self::PERIOD_MS);
            Wdog::Control.write(WDOG_INTEN | WDOG_RESEN);
        });
    }

    fn feed(&mut self) {
        Self::unlocked(|| Wdog::IntClr.write(1));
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
        Uart0::Ctrl.write(0);
        Uart0::BaudDiv.write(CORE_HZ / BAUD);
        Uart0::Ctrl.write(CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN);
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
        if Uart0::State.read() & STATE_RX_FULL == 0 {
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
        while Uart0::State.read() & STATE_TX_FULL != 0 && spins < FATAL_TX_SPINS {
            spins += 1;
        }
        Uart0::Data.write(u32::from(b));
    })
}

/// Number of external interrupts of the machine (QEMU's `mps2-an386`: 32).
const IRQS: usize = 32;

extern "C" {
    fn DefaultHandler();
}

/// The interrupt part of the vector table: all of them go to `DefaultHandler`. (Without a
/// device crate cortex-m-rt would reserve all 240 entries, 832 bytes more of flash.)
#[link_section = ".vector_table.interrupts"]
#[no_mangle]
static __INTERRUPTS: [unsafe extern "C" fn(); IRQS] = [DefaultHandler; IRQS];

#[exception]
fn SysTick() {
    shared::tick();
}

#[exception]
unsafe fn DefaultHandler(_irqn: i16) {
    Uart0::IntClear.write(INT_RX);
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
