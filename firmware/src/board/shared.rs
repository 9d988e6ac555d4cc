//! What every board implements the same way: the millisecond count its SysTick handler
//! advances, actuator outputs held in RAM (until a board wires a DAC or PWM), the one-time
//! claim of the peripherals, and the end of the fault path (the `Halted` report and the halt).

use core::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use cortex_m::peripheral::DCB;
use firmware_link::frame::{self, Frame, MAX_FRAME};
use firmware_link::wire::{Fault, Response};

static TAKEN: AtomicBool = AtomicBool::new(false);
static MILLIS: AtomicU32 = AtomicU32::new(0);
/// The actuator outputs as f32 bits: the board's output registers.
static OUTPUTS: [AtomicU32; 2] = [AtomicU32::new(0), AtomicU32::new(0)];

/// Whether this is the first call (a board's peripherals are taken once).
pub fn first_take() -> bool {
    !TAKEN.swap(true, Ordering::AcqRel)
}

/// One millisecond more; the board's SysTick handler calls it.
pub fn tick() {
    MILLIS.fetch_add(1, Ordering::Relaxed);
}

/// SysTick-driven millisecond counter.
pub struct SysTickClock {
    _private: (),
}

impl SysTickClock {
    /// The clock; the board programs SysTick for a 1 kHz interrupt that calls [`tick`].
    pub(super) fn new() -> Self {
        Self { _private: () }
    }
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

impl RamActuators {
    /// The outputs (the board drives them to their safe state first, [`safe_outputs`]).
    pub(super) fn new() -> Self {
        Self { _private: () }
    }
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

/// The end of every fault path, with interrupts masked: outputs to their safe state first,
/// then a [`Response::Halted`] report with the outputs read back, sent byte by byte through
/// `send` (which must give up on a stuck transmitter), then a halt. With a debugger attached
/// (C_DEBUGEN in DHCSR) it ends the session through semihosting; without one a semihosting
/// call would itself fault, so it waits until the hardware watchdog, no longer fed, resets the
/// chip (outputs zero from reset on).
pub fn fatal(why: Fault, mut send: impl FnMut(u8)) -> ! {
    cortex_m::interrupt::disable();
    safe_outputs();
    log_error!("halted, outputs zero: {=str}", fault_name(why));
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
            send(b);
        }
    }
    if DCB::is_debugger_attached() {
        cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    }
    loop {
        cortex_m::asm::wfi();
    }
}

/// The name of a fault, for the log.
#[cfg(feature = "defmt")]
fn fault_name(why: Fault) -> &'static str {
    match why {
        Fault::Watchdog => "watchdog",
        Fault::NonFinite => "non-finite value",
        Fault::RefusedParams => "parameters refused",
        Fault::Panic => "panic",
        Fault::HardFault => "HardFault",
        Fault::LoopStalled => "main loop stalled",
    }
}
