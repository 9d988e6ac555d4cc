//! QEMU `mps2-an386` (Cortex-M4F, 25 MHz): CMSDK UART0 at 0x4000_4000, SysTick as the
//! millisecond clock, no actuators, semihosting exit as the fatal stop.
//!
//! CMSDK APB UART registers (ARM DDI 0479C, 4.3): DATA +0x00, STATE +0x04 (bit 0 TX full,
//! bit 1 RX full), CTRL +0x08 (bit 0 TX enable, bit 1 RX enable, bit 3 RX interrupt enable),
//! INTSTATUS/INTCLEAR +0x0C, BAUDDIV +0x10 (>= 16). UART0 RX is interrupt 0 of this machine.
#![allow(unsafe_code)]

use core::ptr::{read_volatile, write_volatile};
use core::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use cortex_m::interrupt::InterruptNumber;
use cortex_m::peripheral::{syst::SystClkSource, NVIC};
use cortex_m_rt::exception;

/// Board name reported in `Hello`.
pub const NAME: &str = "qemu-mps2-an386";

/// Core clock, Hz (the FPGA images' SYSCLK).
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
const STATE_OVERRUNS: u32 = 0b1100;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;
const CTRL_RX_INT_EN: u32 = 1 << 3;
const INT_RX: u32 = 1 << 1;

static TAKEN: AtomicBool = AtomicBool::new(false);
static MILLIS: AtomicU32 = AtomicU32::new(0);

#[derive(Clone, Copy)]
struct Irq(u16);
// SAFETY: 0 is a valid interrupt number of this machine (UART0 RX).
unsafe impl InterruptNumber for Irq {
    fn number(self) -> u16 {
        self.0
    }
}
const UART0_RX_IRQ: Irq = Irq(0);

fn read_reg(offset: usize) -> u32 {
    // SAFETY: UART0 registers exist at this address on mps2-an386; 32-bit aligned MMIO.
    unsafe { read_volatile((UART0 + offset) as *const u32) }
}

fn write_reg(offset: usize, value: u32) {
    // SAFETY: as in `read_reg`.
    unsafe { write_volatile((UART0 + offset) as *mut u32, value) }
}

/// CMSDK UART0.
pub struct CmsdkUart {
    _private: (),
}

impl super::Uart for CmsdkUart {
    fn read(&mut self) -> Option<u8> {
        let state = read_reg(STATE);
        if state & STATE_OVERRUNS != 0 {
            write_reg(STATE, STATE_OVERRUNS);
        }
        if state & STATE_RX_FULL != 0 {
            Some(read_reg(DATA) as u8)
        } else {
            None
        }
    }

    fn write(&mut self, byte: u8) {
        while read_reg(STATE) & STATE_TX_FULL != 0 {}
        write_reg(DATA, u32::from(byte));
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

/// No actuators on the emulator.
pub struct NoActuators;

impl super::Actuators for NoActuators {
    fn apply(&mut self, _output: [f32; 2]) {}
}

/// The board's peripherals.
pub struct Board {
    /// Host link.
    pub uart: CmsdkUart,
    /// Millisecond clock.
    pub clock: SysTickClock,
    /// Outputs.
    pub actuators: NoActuators,
}

impl Board {
    /// Initialises UART0 (RX interrupt on, to wake `wait`) and a 1 kHz SysTick. Returns `None`
    /// when called twice.
    pub fn take() -> Option<Board> {
        if TAKEN.swap(true, Ordering::AcqRel) {
            return None;
        }
        let mut cp = cortex_m::Peripherals::take()?;
        write_reg(CTRL, 0);
        write_reg(BAUDDIV, CORE_HZ / BAUD);
        write_reg(CTRL, CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN);
        cp.SYST.set_clock_source(SystClkSource::Core);
        cp.SYST.set_reload(CORE_HZ / 1000 - 1);
        cp.SYST.clear_current();
        cp.SYST.enable_interrupt();
        cp.SYST.enable_counter();
        // SAFETY: the handler below only clears the UART's interrupt flag; no shared state.
        unsafe { NVIC::unmask(UART0_RX_IRQ) };
        Some(Board {
            uart: CmsdkUart { _private: () },
            clock: SysTickClock { _private: () },
            actuators: NoActuators,
        })
    }

    /// Sleeps until the next interrupt (a received byte or the 1 ms tick). Interrupts are
    /// masked between the check and `wfi`, so a byte arriving in between still wakes it.
    pub fn wait(&self) {
        cortex_m::interrupt::disable();
        if read_reg(STATE) & STATE_RX_FULL == 0 {
            cortex_m::asm::wfi();
        }
        // SAFETY: re-enables what `disable` masked; no critical section is open here.
        unsafe { cortex_m::interrupt::enable() };
    }
}

/// Ends the program: on QEMU, exits the emulator with a failure status.
pub fn fatal() -> ! {
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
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
    write_reg(INTCLEAR, INT_RX);
}

#[exception]
unsafe fn HardFault(_frame: &cortex_m_rt::ExceptionFrame) -> ! {
    fatal()
}
