//! The MCU cost of the control step (build feature `mcu-cost`): instead of the link loop, runs
//! every method on both devices over recorded samples ([`cost_samples`]: a stretch of the host
//! simulation of `wall1d` and of `wall_follow` around the first contact, with each scene's own
//! parameters), timing each run with SysTick (free-running, core clock), and prints one line per
//! run through semihosting, then exits. Under `qemu-system-arm -icount shift=0` every
//! instruction advances virtual time by 1 ns, so SysTick ticks are instructions times
//! f_core / 1 GHz; the line `calibration` times a straight run of [`CALIBRATION_NOPS`] `nop`s,
//! from which the host converts ticks to instructions (`wtdr mcu-cost`). On a real board the
//! same build reads cycles: see the README (DWT CYCCNT).
//!
//! Every timed stretch is bracketed by calls of [`cost_mark`], so that an execution trace of
//! this build (`wtdr mcu-cost --profile`) can cut the trace into the same stretches: per run,
//! mark, the control steps, mark, the baseline, mark.

use crate::cost_samples;
use cortex_m::peripheral::{syst::SystClkSource, SYST};
use cortex_m_semihosting::{debug, hprintln};
use firmware_link::frame::{self, Frame, MAX_FRAME};
use firmware_link::wire::Request;
use wtdr_core::controller::{Config, Method, Params, Sample};

/// Length of the calibration loop, instructions: 50 passes of 1000 `nop`s, `subs` and `bne`,
/// after one `movs` (long enough that one SysTick tick is under 0.1 % of it on both boards).
pub const CALIBRATION_NOPS: u32 = 1 + 50 * 1002;
/// SysTick's 24-bit counter.
const SYST_MAX: u32 = 0x00FF_FFFF;

/// Exactly [`CALIBRATION_NOPS`] instructions.
#[allow(unsafe_code)]
#[inline(never)]
fn nops() {
    // SAFETY: touches only r0 (declared clobbered) and the flags; no memory.
    unsafe {
        core::arch::asm!(
            "movs {n}, #50",
            "2:",
            ".rept 1000",
            "nop",
            ".endr",
            "subs {n}, {n}, #1",
            "bne 2b",
            n = out(reg) _,
            options(nomem, nostack)
        )
    };
}

/// The boundary between two timed stretches, for an execution trace: a function of its own
/// (two instructions, `nop` and return) whose address the profiler finds by its name.
#[allow(unsafe_code)]
#[no_mangle]
#[inline(never)]
pub extern "C" fn cost_mark() {
    // SAFETY: a `nop`: no registers, memory or flags.
    unsafe { core::arch::asm!("nop", options(nomem, nostack, preserves_flags)) };
}

/// SysTick ticks `f` took (down-counter, 24 bits: the runs stay far below a wrap).
fn ticks(syst: &mut SYST, f: impl FnOnce()) -> u32 {
    syst.clear_current();
    let start = SYST::get_current();
    f();
    let end = SYST::get_current();
    start.wrapping_sub(end) & SYST_MAX
}

/// A scene's parameters, decoded from the `SetParams` frame the host sends for it (without
/// its delimiter), as the link loop decodes it.
fn params(request: &[u8]) -> Option<Params> {
    let mut buf = [0u8; MAX_FRAME];
    let data = buf.get_mut(..request.len())?;
    data.copy_from_slice(request);
    match frame::decode_in_place::<Frame<Request>>(data).ok()?.body {
        Request::SetParams(wire) => Some(<(Method, Params)>::from(wire).1),
        _ => None,
    }
}

/// Runs every timed run and exits QEMU.
pub fn run(board: &str) -> ! {
    let Some(cp) = cortex_m::Peripherals::take() else {
        debug::exit(debug::EXIT_FAILURE);
        #[allow(clippy::empty_loop)]
        loop {}
    };
    let mut syst = cp.SYST;
    syst.disable_interrupt();
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(SYST_MAX);
    syst.clear_current();
    syst.enable_counter();
    let empty = ticks(&mut syst, || {});
    let calib = ticks(&mut syst, nops);
    hprintln!(
        "cost board={} calibration nops={} ticks={} empty={}",
        board,
        CALIBRATION_NOPS,
        calib,
        empty
    );
    let devices: [(&str, &[u8], &[Sample]); 2] = [
        (
            "one-dof",
            cost_samples::WALL1D_REQUEST,
            &cost_samples::WALL1D,
        ),
        (
            "two-link",
            cost_samples::WALL_FOLLOW_REQUEST,
            &cost_samples::WALL_FOLLOW,
        ),
    ];
    for (device_name, bytes, samples) in devices {
        let Some(p) = params(bytes) else {
            hprintln!("cost board={} device={} undecodable", board, device_name);
            continue;
        };
        for method in [
            Method::Conventional,
            Method::Wtdr,
            Method::Tdpa,
            Method::TdpaVelocity,
        ] {
            let Ok(config) = Config::new(method, &p) else {
                hprintln!(
                    "cost board={} device={} method={} refused",
                    board,
                    device_name,
                    method.name()
                );
                continue;
            };
            let mut st = config.new_state();
            let mut sink = 0.0f32;
            cost_mark();
            let t = ticks(&mut syst, || {
                for s in samples {
                    let c = config.step(&mut st, s);
                    sink += c.output[0];
                }
            });
            cost_mark();
            let baseline = ticks(&mut syst, || {
                for s in samples {
                    sink += core::hint::black_box(s).hand[0];
                }
            });
            cost_mark();
            hprintln!(
                "cost board={} device={} method={} steps={} ticks={} baseline={} check={}",
                board,
                device_name,
                method.name(),
                samples.len(),
                t,
                baseline,
                sink.to_bits()
            );
        }
    }
    debug::exit(debug::EXIT_SUCCESS);
    #[allow(clippy::empty_loop)]
    loop {}
}
