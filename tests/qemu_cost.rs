//! The MCU cost of the control step (`wtdr mcu-cost`): the firmware's cost build under
//! `qemu-system-arm -icount shift=0` on both boards. Needs the cost builds (`.ci/firmware.sh`
//! builds them); without them these tests fail (`cargo test -- --skip qemu` leaves them out).

#[path = "../src/cli_mcu_cost.rs"]
#[allow(dead_code)]
mod cli_mcu_cost;
#[path = "../src/mcu_profile.rs"]
#[allow(dead_code)]
mod mcu_profile;
mod qemu_common;

use firmware_link::host::Machine;

/// Core clock SysTick counts on each machine, Hz: mps2-an386's FPGA image SYSCLK (25 MHz)
/// and the STM32F405's 168 MHz that QEMU's netduinoplus2 runs at (DESIGN.md).
fn core_hz(machine: Machine) -> f64 {
    match machine {
        Machine::Netduinoplus2 => 168e6,
        _ => 25e6,
    }
}

/// Under `-icount shift=0` an instruction is 1 ns of virtual time (QEMU's definition of
/// icount), so the loop of known length must read instructions * f_core / 1 GHz ticks: the
/// calibration the cost table rests on, checked within 1 % on both boards.
#[test]
fn qemu_cost_calibration_loop_counts_within_one_percent() {
    let _guard = qemu_common::lock();
    for machine in Machine::ALL {
        let r = cli_mcu_cost::measure(machine).unwrap_or_else(|e| qemu_common::missing(e));
        let expected = r.calibration_instructions as f64 * core_hz(machine) / 1e9;
        let err = (r.calibration_ticks as f64 - expected).abs() / expected;
        assert!(
            err < 0.01,
            "{}: {} ticks for {} instructions, expected {expected:.1}",
            machine.name(),
            r.calibration_ticks,
            r.calibration_instructions
        );
        // Every method on both devices was timed (none refused its default parameters).
        assert_eq!(r.runs.len(), 8, "{:?}", r.runs);
    }
}

/// Two independent counts of the same instructions agree within 1 %: QEMU's instruction
/// counter read through SysTick and the calibration loop, and the execution trace (one log
/// line per instruction executed, cut at the cost build's marks). The trace's cycle bound is
/// at least one cycle per instruction plus 13 more per VDIV.F32 and VSQRT.F32 (14 cycles
/// each, Cortex-M4 TRM table 7-1).
#[test]
fn qemu_cost_trace_counts_what_the_instruction_counter_counts() {
    let _guard = qemu_common::lock();
    for machine in Machine::ALL {
        let r = cli_mcu_cost::measure_traced(machine).unwrap_or_else(|e| qemu_common::missing(e));
        assert_eq!(r.runs.len(), 8, "{:?}", r.runs);
        for run in &r.runs {
            let t = run.traced.as_ref().expect("every run traced");
            let err = (t.instructions - run.instructions).abs() / run.instructions;
            assert!(
                err < 0.01,
                "{} {} {}: trace {} vs counter {} instructions per step",
                machine.name(),
                run.device,
                run.method,
                t.instructions,
                run.instructions
            );
            let floor = t.instructions + 13.0 * (t.divides + t.square_roots);
            assert!(t.cycles >= floor, "{run:?}");
        }
    }
}

/// Instruction counts do not depend on the host's load: two runs print the same table. (The
/// instruction counter's table: the trace of the same build counts the same instructions,
/// which the test above checks.)
#[test]
fn qemu_cost_table_is_identical_on_two_runs() {
    let _guard = qemu_common::lock();
    let once = || {
        let reports: Vec<_> = Machine::ALL
            .into_iter()
            .map(|m| cli_mcu_cost::measure(m).unwrap_or_else(|e| qemu_common::missing(e)))
            .collect();
        cli_mcu_cost::table(&reports)
    };
    let (a, b) = (once(), once());
    assert_eq!(a, b);
    assert!(a.lines().count() > 16, "{a}");
}
