//! The MCU cost of the control step (build feature `mcu-cost`): instead of the link loop, runs
//! [`STEPS`] control steps of every method on both devices over a fixed sample sequence, timing
//! each run with SysTick (free-running, core clock), and prints one line per run through
//! semihosting, then exits. Under `qemu-system-arm -icount shift=0` every instruction advances
//! virtual time by 1 ns, so SysTick ticks are instructions times f_core / 1 GHz; the line
//! `calibration` times a straight run of [`CALIBRATION_NOPS`] `nop`s, from which the host
//! converts ticks to instructions (`wtdr mcu-cost`). On a real board the same build reads
//! cycles: see the README (DWT CYCCNT).

use cortex_m::peripheral::{syst::SystClkSource, SYST};
use cortex_m_semihosting::{debug, hprintln};
use wtdr_core::controller::{Config, Device, Method, Params, Sample};
use wtdr_core::two_link::TwoLinkParams;

/// Control steps per timed run.
pub const STEPS: u32 = 1000;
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

/// SysTick ticks `f` took (down-counter, 24 bits: the runs stay far below a wrap).
fn ticks(syst: &mut SYST, f: impl FnOnce()) -> u32 {
    syst.clear_current();
    let start = SYST::get_current();
    f();
    let end = SYST::get_current();
    start.wrapping_sub(end) & SYST_MAX
}

/// Sample `k` of the sequence: encoder counts on a triangle from free space (-400 counts) into
/// the wall (+400) and back, the hand channel a slow ramp, so contact and release both occur.
fn sample(k: u32) -> Sample {
    let phase = (k % 400) as i32;
    let c = if phase < 200 {
        phase * 4 - 400
    } else {
        1200 - phase * 4
    };
    Sample {
        counts: [c, -c / 2],
        hand: [(k % 100) as f32 * 0.01, 0.0],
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
    let devices = [
        ("one-dof", Device::default()),
        ("two-link", Device::TwoLink(TwoLinkParams::default())),
    ];
    for (device_name, device) in devices {
        for method in [
            Method::Conventional,
            Method::Wtdr,
            Method::Tdpa,
            Method::TdpaVelocity,
        ] {
            let p = Params {
                device,
                ..Params::default()
            };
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
            let t = ticks(&mut syst, || {
                for k in 0..STEPS {
                    let c = config.step(&mut st, &sample(k));
                    sink += c.output[0];
                }
            });
            let baseline = ticks(&mut syst, || {
                for k in 0..STEPS {
                    sink += core::hint::black_box(sample(k)).hand[0];
                }
            });
            hprintln!(
                "cost board={} device={} method={} steps={} ticks={} baseline={} check={}",
                board,
                device_name,
                method.name(),
                STEPS,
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
