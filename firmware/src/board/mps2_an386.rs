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

use core::ptr::{read_volatile, write_volatile};
use core::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use cortex_m::interrupt::InterruptNumber;
use cortex_m::peripheral::{syst::SystClkSource, DCB, NVIC};
use cortex_m_rt::exception;
use firmware_link::frame::{self, Frame, MAX_FRAME};
use firmware_link::wire::{Fault, Response};

/// Board name reported in `Hello`.
pub const NAME: &str = "qemu-mps2-an386";

/// Core clock, Hz (the FPGA images' SYSCLK; also WDOGCLK).
const CORE_HZ: u32 = 25_000_000;
/// Serial rate the UART is programmed for; QEMU's pty ignores it, a real link at 1 kHz needs
/// about 1 Mbaud (see the README).
const BAUD: u32 = 115_200;

const UART0: usize = 0x4000_4000;
const DATA: usize = 0x00;
const STATE: usize = 0x04;
const CTRL: usize = 0x08;
const INTCLEAR: usize = 0x0C;
const BAUDDIV: usize = 0x10;
const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const STATE_RX_OVERRUN: u32 = 1 << 3;
const STATE_OVERRUNS: u32 = 0b1100;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;
const CTRL_RX_INT_EN: u32 = 1 << 3;
const INT_RX: u32 = 1 << 1;

const WDOG: usize = 0x4000_8000;
const WDOG_LOAD: usize = 0x00;
const WDOG_CONTROL: usize = 0x08;
const WDOG_INTCLR: usize = 0x0C;
const WDOG_LOCK: usize = 0xC00;
const WDOG_UNLOCK_KEY: u32 = 0x1ACC_E551;
const WDOG_INTEN: u32 = 1 << 0;
const WDOG_RESEN: u32 = 1 << 1;

/// Polls of a full transmitter before the fatal path gives up on its report (a stuck UART must
/// not keep the core from halting): far more than one byte time at any rate.
const FATAL_TX_SPINS: u32 = 100_000;

static TAKEN: AtomicBool = AtomicBool::new(false);
static MILLIS: AtomicU32 = AtomicU32::new(0);
/// The actuator outputs as f32 bits: the emulated board's output registers.
static OUTPUTS: [AtomicU32; 2] = [AtomicU32::new(0), AtomicU32::new(0)];

#[derive(Clone, Copy)]
struct Irq(u16);
// SAFETY: 0 is a valid interrupt number of this machine (UART0 RX).
unsafe impl InterruptNumber for Irq {
    fn number(self) -> u16 {
        self.0
    }
}
const UART0_RX_IRQ: Irq = Irq(0);

fn read_reg(base: usize, offset: usize) -> u32 {
    // SAFETY: callers pass UART0 or WDOG, whose registers exist at these addresses on
    // mps2-an386; 32-bit aligned MMIO.
    unsafe { read_volatile((base + offset) as *const u32) }
}

fn write_reg(base: usize, offset: usize, value: u32) {
    // SAFETY: as in `read_reg`.
    unsafe { write_volatile((base + offset) as *mut u32, value) }
}

/// CMSDK UART0.
pub struct CmsdkUart {
    overruns: u32,
}

impl super::Port for CmsdkUart {
    fn read(&mut self) -> Option<u8> {
        let state = read_reg(UART0, STATE);
        if state & STATE_OVERRUNS != 0 {
            if state & STATE_RX_OVERRUN != 0 {
                self.overruns = self.overruns.wrapping_add(1);
            }
            write_reg(UART0, STATE, STATE_OVERRUNS);
        }
        if state & STATE_RX_FULL != 0 {
            Some(read_reg(UART0, DATA) as u8)
        } else {
            None
        }
    }

    fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            while read_reg(UART0, STATE) & STATE_TX_FULL != 0 {}
            write_reg(UART0, DATA, u32::from(b));
        }
    }
}

impl super::Uart for CmsdkUart {
    fn take_overruns(&mut self) -> u32 {
        core::mem::replace(&mut self.overruns, 0)
    }
}

/// SysTick-driven millisecond counter.
pub struct SysTickClock {
    _private: (),
}

impl super::Clock for SysTickClock {
    fn now_ms(&self) -> u32 {
        MILLIS.load(Ordering::Relaxed)
    }
}

/// The outputs, held in [`OUTPUTS`].
pub struct RamActuators {
    _private: (),
}

impl super::Actuators for RamActuators {
    fn apply(&mut self, output: [f32; 2]) {
        for (reg, o) in OUTPUTS.iter().zip(output) {
            reg.store(o.to_bits(), Ordering::Relaxed);
        }
    }
}

/// Drives every output to its safe state (zero); callable from any handler.
pub fn safe_outputs() {
    for reg in &OUTPUTS {
        reg.store(0, Ordering::Relaxed);
    }
}

/// The outputs the actuators hold.
pub fn outputs() -> [f32; 2] {
    [
        f32::from_bits(OUTPUTS[0].load(Ordering::Relaxed)),
        f32::from_bits(OUTPUTS[1].load(Ordering::Relaxed)),
    ]
}

/// The CMSDK watchdog.
pub struct CmsdkWatchdog {
    _private: (),
}

impl CmsdkWatchdog {
    fn unlocked(f: impl FnOnce()) {
        write_reg(WDOG, WDOG_LOCK, WDOG_UNLOCK_KEY);
        f();
        write_reg(WDOG, WDOG_LOCK, 0);
    }
}

impl super::HardwareWatchdog for CmsdkWatchdog {
    /// NMI (outputs zero, report, halt) after 250 ms without a feed, reset 250 ms later. The
    /// main loop feeds it every pass (at least every 1 ms tick), so only a hung firmware lets
    /// it run out; the margin covers a host that deschedules the emulator for a while.
    const PERIOD_MS: u32 = 250;

    fn start(&mut self) {
        Self::unlocked(|| {
            write_reg(WDOG, WDOG_LOAD, CORE_HZ / 1000 * Self::PERIOD_MS);
            write_reg(WDOG, WDOG_CONTROL, WDOG_INTEN | WDOG_RESEN);
        });
    }

    fn feed(&mut self) {
        Self::unlocked(|| write_reg(WDOG, WDOG_INTCLR, 1));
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
        if TAKEN.swap(true, Ordering::AcqRel) {
            return None;
        }
        safe_outputs();
        let mut cp = cortex_m::Peripherals::take()?;
        write_reg(UART0, CTRL, 0);
        write_reg(UART0, BAUDDIV, CORE_HZ / BAUD);
        write_reg(UART0, CTRL, CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN);
        cp.SYST.set_clock_source(SystClkSource::Core);
        cp.SYST.set_reload(CORE_HZ / 1000 - 1);
        cp.SYST.clear_current();
        cp.SYST.enable_interrupt();
        cp.SYST.enable_counter();
        // SAFETY: the handler below only clears the UART's interrupt flag; no shared state.
        unsafe { NVIC::unmask(UART0_RX_IRQ) };
        Some(Board {
            uart: CmsdkUart { overruns: 0 },
            clock: SysTickClock { _private: () },
            actuators: RamActuators { _private: () },
            watchdog: CmsdkWatchdog { _private: () },
        })
    }

    /// Sleeps until the next interrupt (a received byte or the 1 ms tick). Interrupts are
    /// masked between the check and `wfi`, so a byte arriving in between still wakes it.
    pub fn wait(&self) {
        cortex_m::interrupt::disable();
        if read_reg(UART0, STATE) & STATE_RX_FULL == 0 {
            cortex_m::asm::wfi();
        }
        // SAFETY: re-enables what `disable` masked; no critical section is open here.
        unsafe { cortex_m::interrupt::enable() };
    }
}

/// The end of every fault path: outputs to their safe state first, then a [`Response::Halted`]
/// report with the outputs read back, then a halt. With a debugger attached (C_DEBUGEN in
/// DHCSR) it ends the session through semihosting; without one a semihosting call would itself
/// fault, so it waits with interrupts masked until the hardware watchdog, no longer fed,
/// resets the chip (outputs zero from reset on).
pub fn fatal(why: Fault) -> ! {
    cortex_m::interrupt::disable();
    safe_outputs();
    let report = Frame {
        seq: 0,
        body: Response::Halted {
            why,
            outputs: outputs(),
        },
    };
    let mut buf = [0u8; MAX_FRAME];
    if let Ok(bytes) = frame::encode(&report, &mut buf) {
        for &b in bytes {
            let mut spins = 0;
            while read_reg(UART0, STATE) & STATE_TX_FULL != 0 && spins < FATAL_TX_SPINS {
                spins += 1;
            }
            write_reg(UART0, DATA, u32::from(b));
        }
    }
    if DCB::is_debugger_attached() {
        cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    }
    loop {
        cortex_m::asm::wfi();
    }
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
    MILLIS.fetch_add(1, Ordering::Relaxed);
}

#[exception]
unsafe fn DefaultHandler(_irqn: i16) {
    write_reg(UART0, INTCLEAR, INT_RX);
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
