//! WTDR firmware: runs the `firmware-link` device handler (decode, validate, step the
//! `wtdr-core` controller, encode) on the board's UART, with watchdog and safe state.
#![no_std]
#![no_main]

mod board;

use board::mps2_an386::{self as bsp, Board};
use board::{Actuators, Clock, Uart};
use core::panic::PanicInfo;
use firmware_link::device::{board_name, Device, DEFAULT_WATCHDOG_MS};
use firmware_link::frame::MAX_FRAME;
use firmware_link::wire::{DeviceInfo, PROTOCOL_VERSION};
use wtdr_core::controller::{Config, Method, Params, MAX_DELAY_SAMPLES};

#[cortex_m_rt::entry]
fn main() -> ! {
    let Some(mut board) = Board::take() else {
        bsp::fatal()
    };
    let info = DeviceInfo {
        protocol: PROTOCOL_VERSION,
        firmware: [0, 1, 0],
        board: board_name(bsp::NAME),
        watchdog_ms: DEFAULT_WATCHDOG_MS,
        delay_capacity: MAX_DELAY_SAMPLES as u32,
    };
    // The paper's fig. 9a scene until the host sends its own parameters.
    let Ok(config) = Config::new(Method::Wtdr, &Params::default()) else {
        bsp::fatal()
    };
    let mut device = Device::new(config, info);
    let mut out = [0u8; MAX_FRAME];
    loop {
        while let Some(byte) = board.uart.read() {
            let now = board.clock.now_ms();
            if let Some(reply) = device.on_byte(byte, now, &mut out) {
                board.uart.write_all(reply);
            }
        }
        if let Some(report) = device.poll(board.clock.now_ms(), &mut out) {
            board.uart.write_all(report);
        }
        board.actuators.apply(device.output());
        board.wait();
    }
}

#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    bsp::fatal()
}
