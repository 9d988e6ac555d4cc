//! `wtdr mcu-cost`: the instructions one control step takes on the MCU, for every method and
//! both devices, on both QEMU boards. Runs the firmware's cost build (feature `mcu-cost`,
//! `firmware/src/cost.rs`) under `qemu-system-arm -icount shift=0`, where SysTick ticks are
//! proportional to instructions executed, and converts ticks to instructions with the
//! calibration loop of known length the build times first. Also the QEMU board choice of
//! `wtdr pil --qemu --board NAME`.

use clap::Args;
use firmware_link::host::{firmware_elf_in, run_counting, Machine};
use std::path::PathBuf;
use std::time::Duration;

/// Clock the loop budget is stated for, Hz (STM32F405/F407 maximum).
const BUDGET_HZ: f64 = 168e6;

/// Parses a QEMU machine name (`mps2-an386`, `netduinoplus2`) for clap.
pub fn parse_machine(name: &str) -> Result<Machine, String> {
    Machine::parse(name).map_err(|e| e.to_string())
}

/// Arguments of `wtdr mcu-cost`.
#[derive(Args, Debug)]
pub struct McuCostArgs {
    /// Only this QEMU board (default: both).
    #[arg(long, value_parser = parse_machine)]
    pub board: Option<Machine>,
}

/// The cost build of `machine`'s board: `$WTDR_FIRMWARE_ELF_MCU_COST[_STM32F4]` or
/// `firmware/target/mcu-cost[-stm32f4]/...`.
pub fn cost_elf(machine: Machine) -> PathBuf {
    match machine {
        Machine::Netduinoplus2 => {
            firmware_elf_in("WTDR_FIRMWARE_ELF_MCU_COST_STM32F4", "mcu-cost-stm32f4")
        }
        _ => firmware_elf_in("WTDR_FIRMWARE_ELF_MCU_COST", "mcu-cost"),
    }
}

/// The command that builds [`cost_elf`].
fn build_command(machine: Machine) -> &'static str {
    match machine {
        Machine::Netduinoplus2 => "cd firmware && cargo build --release --no-default-features --features board-stm32f4,mcu-cost --target-dir target/mcu-cost-stm32f4",
        _ => "cd firmware && cargo build --release --features mcu-cost --target-dir target/mcu-cost",
    }
}

/// One timed run of the cost build.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Device (`one-dof`, `two-link`).
    pub device: String,
    /// Method name.
    pub method: String,
    /// Instructions per control step (the run less its sample-generation baseline).
    pub instructions: f64,
}

/// What one board's cost build reported.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Board name.
    pub board: String,
    /// Length of the calibration loop, instructions.
    pub calibration_instructions: u64,
    /// SysTick ticks the calibration loop took.
    pub calibration_ticks: u64,
    /// The runs.
    pub runs: Vec<Run>,
}

fn field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(key)?.strip_prefix('='))
}

fn number(line: &str, key: &str) -> Result<u64, String> {
    field(line, key)
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| format!("cost line without a number `{key}`: {line}"))
}

/// Parses the cost build's output.
pub fn parse(text: &str) -> Result<Report, String> {
    let mut lines = text.lines().filter(|l| l.starts_with("cost "));
    let calib = lines
        .next()
        .filter(|l| l.contains(" calibration "))
        .ok_or_else(|| format!("no calibration line in: {text}"))?;
    let (nops, ticks) = (number(calib, "nops")?, number(calib, "ticks")?);
    if ticks == 0 {
        return Err(format!(
            "SysTick did not advance (QEMU without -icount?): {calib}"
        ));
    }
    let per_tick = nops as f64 / ticks as f64;
    let board = field(calib, "board").unwrap_or("?").to_string();
    let mut runs = Vec::new();
    for l in lines {
        if l.ends_with(" refused") {
            continue;
        }
        let steps = number(l, "steps")?;
        let (t, base) = (number(l, "ticks")?, number(l, "baseline")?);
        runs.push(Run {
            device: field(l, "device").unwrap_or("?").to_string(),
            method: field(l, "method").unwrap_or("?").to_string(),
            instructions: t.saturating_sub(base) as f64 * per_tick / steps as f64,
        });
    }
    Ok(Report {
        board,
        calibration_instructions: nops,
        calibration_ticks: ticks,
        runs,
    })
}

/// Runs `machine`'s cost build under QEMU and parses it.
pub fn measure(machine: Machine) -> Result<Report, String> {
    let elf = cost_elf(machine);
    if !elf.is_file() {
        return Err(format!(
            "cost build {} not found: `{}`",
            elf.display(),
            build_command(machine)
        ));
    }
    let text = run_counting(machine, &elf, Duration::from_secs(60)).map_err(|e| e.to_string())?;
    parse(&text)
}

/// The table of `reports`.
pub fn table(reports: &[Report]) -> String {
    let mut s = format!(
        "{:<16} {:<9} {:<14} {:>12} {:>10} {:>10}\n",
        "board", "device", "method", "instr/step", "1 kHz %", "10 kHz %"
    );
    for r in reports {
        for run in &r.runs {
            let cycles_per_period_1k = BUDGET_HZ / 1e3;
            s += &format!(
                "{:<16} {:<9} {:<14} {:>12.0} {:>10.2} {:>10.2}\n",
                r.board,
                run.device,
                run.method,
                run.instructions,
                100.0 * run.instructions / cycles_per_period_1k,
                1000.0 * run.instructions / cycles_per_period_1k,
            );
        }
    }
    s += "instructions taken as cycles at 168 MHz (a lower bound: FP divide and square root, \
          flash wait states and loads take more than one cycle on a Cortex-M4F)\n";
    s
}

/// Runs `wtdr mcu-cost`.
pub fn run(args: &McuCostArgs) -> Result<(), String> {
    let machines: Vec<Machine> = match args.board {
        Some(m) => vec![m],
        None => Machine::ALL.to_vec(),
    };
    let reports = machines
        .into_iter()
        .map(measure)
        .collect::<Result<Vec<_>, _>>()?;
    print!("{}", table(&reports));
    Ok(())
}
