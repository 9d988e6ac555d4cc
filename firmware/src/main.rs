//! WTDR firmware: runs the `firmware-link` device handler (decode, validate, step the
//! `wtdr-core` controller, encode) on the board's UART, with watchdog and safe state.
#![no_std]
#![no_main]

mod board;

use board::mps2_an386::{self as bsp, Board};
use board::{Actuators, Clock, Uart};
use core::panic::PanicInfo;
use firmware_link::device::{board_name, Controller, Device, DEFAULT_WATCHDOG_MS};
use firmware_link::frame::MAX_FRAME;
use firmware_link::wire::*;

/// Bring-up controller: echoes the hand channel as the output.
struct Echo(WireParams);

impl Controller for Echo {
    type State = WireTelemetry;
    fn configure(p: &WireParams) -> Result<Self, ErrorCode> {
        Ok(Echo(*p))
    }
    fn params(&self) -> WireParams {
        self.0
    }
    fn new_state(&self) -> WireTelemetry {
        WireTelemetry::default()
    }
    fn step(&self, _state: &mut WireTelemetry, sample: &WireSample) -> WireCommand {
        WireCommand {
            output: sample.hand,
            status: 0,
        }
    }
    fn telemetry(state: &WireTelemetry) -> WireTelemetry {
        *state
    }
}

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
        delay_capacity: 0,
    };
    let params = WireParams {
        method: WireMethod::Wtdr,
        wave_impedance: 35.0,
        delay: 0.0,
        stiffness: 1e4,
        wall_damping: 0.0,
        wall_position: 0.0,
        period: 1e-3,
        estimator: WireEstimator::Backward,
        counts_per_unit: 1e5,
        force_limit: 50.0,
        position_limit: 0.1,
    };
    let mut device = Device::new(Echo(params), info);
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
