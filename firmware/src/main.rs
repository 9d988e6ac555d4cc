//! WTDR firmware: runs the `firmware-link` device handler (decode, validate, step the
//! `wtdr-core` controller, encode) on the board's UART, with the protocol watchdog, a hardware
//! watchdog and the safe state.
#![no_std]
#![no_main]
// The cost build (`mcu-cost`) times the control step alone: the board's link, clock and
// watchdog are unused there.
#![cfg_attr(feature = "mcu-cost", allow(dead_code))]

/// `defmt::info!` with the `defmt` feature; nothing (not even the arguments) without it.
#[allow(unused_macros)] // unused in the cost build
macro_rules! log_info {
    ($($arg:tt)*) => {
        #[cfg(feature = "defmt")]
        defmt::info!($($arg)*);
    };
}

/// `defmt::error!` with the `defmt` feature; nothing without it.
macro_rules! log_error {
    ($($arg:tt)*) => {
        #[cfg(feature = "defmt")]
        defmt::error!($($arg)*);
    };
}

mod board;
#[cfg(feature = "mcu-cost")]
mod cost;
mod mem;
#[cfg(feature = "mcu-cost")]
#[rustfmt::skip]
mod cost_samples;

use board::bsp;
#[cfg(not(feature = "mcu-cost"))]
use board::bsp::Board;
#[cfg(not(feature = "mcu-cost"))]
use board::{Actuators, Clock, HardwareWatchdog, Uart};
use core::panic::PanicInfo;
// The RTT transport of the defmt log (a debug probe reads it).
#[cfg(feature = "defmt")]
use defmt_rtt as _;
#[cfg(not(feature = "mcu-cost"))]
use firmware_link::device::{board_name, Device, DEFAULT_WATCHDOG_MS};
#[cfg(not(feature = "mcu-cost"))]
use firmware_link::frame::MAX_FRAME;
use firmware_link::wire::Fault;
#[cfg(not(feature = "mcu-cost"))]
use firmware_link::wire::{DeviceInfo, PROTOCOL_VERSION};
#[cfg(not(feature = "mcu-cost"))]
use wtdr_core::controller::{Config, Method, Params, MAX_DELAY_SAMPLES};

#[cortex_m_rt::entry]
fn main() -> ! {
    #[cfg(feature = "mcu-cost")]
    cost::run(bsp::NAME);
    #[cfg(not(feature = "mcu-cost"))]
    run()
}

/// The board's name in [`DeviceInfo`], evaluated at compile time.
#[cfg(not(feature = "mcu-cost"))]
const BOARD_NAME: [u8; 16] = board_name(bsp::NAME);

/// The link loop.
#[cfg(not(feature = "mcu-cost"))]
fn run() -> ! {
    let Some(mut board) = Board::take() else {
        bsp::fatal(Fault::HardFault)
    };
    let info = DeviceInfo {
        protocol: PROTOCOL_VERSION,
        firmware: [0, 2, 0],
        board: BOARD_NAME,
        watchdog_ms: DEFAULT_WATCHDOG_MS,
        delay_capacity: MAX_DELAY_SAMPLES as u32,
    };
    // The paper's fig. 9a scene until the host sends its own parameters.
    let Ok(config) = Config::new(Method::Wtdr, &Params::default()) else {
        bsp::fatal(Fault::RefusedParams)
    };
    let mut device = Device::new(config, info);
    let mut out = [0u8; MAX_FRAME];
    board.watchdog.start();
    log_info!(
        "wtdr firmware on {=str}: protocol {=u16}, hardware watchdog {=u32} ms",
        bsp::NAME,
        PROTOCOL_VERSION,
        period_ms(&board.watchdog)
    );
    loop {
        // Bounded work per pass (at most RX_BYTES_PER_PASS bytes and one reply), so the
        // watchdog check in `pass` and the actuator update below run at least once per tick.
        device.pass(&mut board.uart, board.clock.now_ms(), &mut out);
        device.note_uart_overruns(board.uart.take_overruns());
        board.actuators.apply(device.output());
        #[cfg(feature = "test-faults")]
        test_fault(device.test_fault());
        board.watchdog.feed();
        board.wait();
    }
}

/// The period of a hardware watchdog, ms.
#[cfg(all(feature = "defmt", not(feature = "mcu-cost")))]
fn period_ms<W: HardwareWatchdog>(_: &W) -> u32 {
    W::PERIOD_MS
}

/// Brings about the failure a `TestFault` request asked for (test builds only).
#[cfg(feature = "test-faults")]
fn test_fault(fault: Option<firmware_link::wire::TestFault>) {
    use firmware_link::wire::TestFault;
    match fault {
        Some(TestFault::Panic) => panic!("test panic"),
        Some(TestFault::HardFault) => cortex_m::asm::udf(),
        #[allow(clippy::empty_loop)]
        Some(TestFault::Stall) => loop {},
        None => {}
    }
}

#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    bsp::fatal(Fault::Panic)
}
