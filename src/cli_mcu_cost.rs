//! `wtdr mcu-cost`: the instructions one control step takes on the MCU, for every method and
//! both devices, on both QEMU boards. Runs the firmware's cost build (feature `mcu-cost`,
//! `firmware/src/cost.rs`) under `qemu-system-arm -icount shift=0`, where SysTick ticks are
//! proportional to instructions executed, and converts ticks to instructions with the
//! calibration loop of known length the build times first. A second run with an execution
//! trace (`crate::mcu_profile`) counts the FP divides and square roots and bounds the cycles;
//! `--profile` prints where the instructions go, per function. Also the QEMU board choice of
//! `wtdr pil --qemu --board NAME`, and the recorder of the samples the cost build replays
//! (`--write-samples`).

use crate::mcu_profile::{self, Stretch};
use clap::Args;
use device_sim::scene::steps_for;
use device_sim::wall1d::{Wall1dParams, Wall1dPlant};
use device_sim::wall_follow::{ControlStep, WallFollow, WallFollowParams, COLUMNS};
use firmware_link::frame::{self, Frame, MAX_FRAME};
use firmware_link::host::{firmware_elf_in, run_counting, Machine};
use firmware_link::wire::{Request, WireParams};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Duration;
use wtdr_core::controller::{Config, Method, Params, Sample, Status};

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
    /// After the table: where the instructions of one method's step go, per function (its own
    /// instructions and with its callees), from the same execution trace.
    #[arg(long)]
    pub profile: bool,
    /// The method `--profile` looks at (`conventional`, `wtdr`, `tdpa`, `tdpa-velocity`).
    #[arg(long, default_value = "wtdr")]
    pub method: String,
    /// Functions `--profile` lists per device.
    #[arg(long, default_value_t = 8)]
    pub top: usize,
    /// Instead of the table: record the sample sequences the cost build replays (host
    /// simulation of `wall1d` and `wall_follow`) and write them as Rust source to this file
    /// (`firmware/src/cost_samples.rs`).
    #[arg(long, value_name = "FILE")]
    pub write_samples: Option<PathBuf>,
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
    /// Control steps the run timed.
    pub steps: u64,
    /// Instructions per control step (the run less its sample-generation baseline).
    pub instructions: f64,
    /// From the execution trace, per control step (the run less its baseline): instructions,
    /// FP divides and square roots, and the cycle bound. `None` until [`add_trace`] ran.
    pub traced: Option<Traced>,
}

/// What the execution trace says about one run, per control step.
#[derive(Clone, Debug, PartialEq)]
pub struct Traced {
    /// Instructions.
    pub instructions: f64,
    /// `VDIV.F32` executed.
    pub divides: f64,
    /// `VSQRT.F32` executed.
    pub square_roots: f64,
    /// Upper bound of the cycles (`mcu_profile::cycles`).
    pub cycles: f64,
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
            steps,
            instructions: t.saturating_sub(base) as f64 * per_tick / steps as f64,
            traced: None,
        });
    }
    Ok(Report {
        board,
        calibration_instructions: nops,
        calibration_ticks: ticks,
        runs,
    })
}

/// `machine`'s cost build, or the command that builds it.
fn existing_cost_elf(machine: Machine) -> Result<PathBuf, String> {
    let elf = cost_elf(machine);
    if elf.is_file() {
        Ok(elf)
    } else {
        Err(format!(
            "cost build {} not found: `{}`",
            elf.display(),
            build_command(machine)
        ))
    }
}

/// Runs `machine`'s cost build under QEMU and parses it (without the trace).
pub fn measure(machine: Machine) -> Result<Report, String> {
    let elf = existing_cost_elf(machine)?;
    let text = run_counting(machine, &elf, Duration::from_secs(60)).map_err(|e| e.to_string())?;
    parse(&text)
}

/// The stretches of one timed run in a trace: the steps and the baseline (the cost build
/// marks before the steps, between, and after the baseline: three stretches per run, the
/// third being the report and the next run's set-up).
fn run_stretches(stretches: &[Stretch], i: usize) -> Option<(&Stretch, &Stretch)> {
    Some((stretches.get(3 * i)?, stretches.get(3 * i + 1)?))
}

/// Runs `machine`'s cost build with an execution trace, and adds to each of `report`'s runs
/// what the trace counted ([`Traced`]). Both runs execute the same instructions (the build
/// reads nothing that varies), which the `qemu_cost` test checks.
pub fn add_trace(machine: Machine, report: &mut Report) -> Result<(), String> {
    let elf = existing_cost_elf(machine)?;
    let (stretches, _, _) = mcu_profile::trace(machine, &elf)?;
    add_stretches(report, &stretches)
}

/// Adds to each of `report`'s runs what the trace `stretches` counted.
fn add_stretches(report: &mut Report, stretches: &[Stretch]) -> Result<(), String> {
    for (i, run) in report.runs.iter_mut().enumerate() {
        let (s, b) = run_stretches(stretches, i)
            .ok_or_else(|| format!("the trace has no stretch for run {i} ({})", run.method))?;
        let per = |a: u64, z: u64| a.saturating_sub(z) as f64 / run.steps as f64;
        run.traced = Some(Traced {
            instructions: per(s.instructions, b.instructions),
            divides: per(s.divides, b.divides),
            square_roots: per(s.square_roots, b.square_roots),
            cycles: per(s.cycles, b.cycles),
        });
    }
    Ok(())
}

/// [`measure`] and [`add_trace`].
pub fn measure_traced(machine: Machine) -> Result<Report, String> {
    let mut r = measure(machine)?;
    add_trace(machine, &mut r)?;
    Ok(r)
}

/// Percent of one period at `hz` that `cycles` take at [`BUDGET_HZ`].
fn percent(cycles: f64, hz: f64) -> f64 {
    100.0 * cycles * hz / BUDGET_HZ
}

/// The table of `reports` (with the trace's columns where [`add_trace`] ran).
pub fn table(reports: &[Report]) -> String {
    let mut s = format!(
        "{:<16} {:<9} {:<14} {:>10} {:>9} {:>10} {:>13} {:>13}\n",
        "board", "device", "method", "instr/step", "div+sqrt", "bound/step", "1 kHz %", "10 kHz %"
    );
    for r in reports {
        for run in &r.runs {
            let lo = run.instructions;
            let (ds, hi) = match &run.traced {
                Some(t) => (format!("{:.2}", t.divides + t.square_roots), Some(t.cycles)),
                None => ("-".to_string(), None),
            };
            let range = |hz: f64| match hi {
                Some(hi) => format!("{:.2}-{:.2}", percent(lo, hz), percent(hi, hz)),
                None => format!("{:.2}", percent(lo, hz)),
            };
            let _ = writeln!(
                s,
                "{:<16} {:<9} {:<14} {:>10.0} {:>9} {:>10} {:>13} {:>13}",
                r.board,
                run.device,
                run.method,
                lo,
                ds,
                hi.map_or("-".to_string(), |c| format!("{c:.0}")),
                range(1e3),
                range(10e3),
            );
        }
    }
    s += "instr/step: instructions per control step (QEMU -icount), a lower bound of its cycles.\n\
          div+sqrt: VDIV.F32 and VSQRT.F32 per step (execution trace).\n\
          bound/step: upper bound of the cycles per step from the execution trace, each \
          instruction at its largest Cortex-M4F count (TRM DDI 0439B tables 3-1 and 7-1): \
          VDIV.F32 and VSQRT.F32 14, VMLA-type 3, loads and stores 2 (LDRD/STRD 3, LDM/STM/PUSH/\
          POP and VLDM/VSTM/VPUSH/VPOP 1 + one per word), SDIV/UDIV 12, multiplies 2, every \
          taken branch or PC write 3 more (pipeline refill), everything else 1.\n\
          assumed: zero-wait-state instruction and data memory (on the STM32F405 at 168 MHz \
          flash has 5 wait states: each ART-accelerator miss adds up to 5 cycles per 16-byte \
          line), no interrupt during the step.\n\
          percentages: share of one period at 1 and 10 kHz at 168 MHz, from instr/step to bound/step.\n";
    s
}

/// The profile of `method` on `machine`'s cost build: per device, the functions with the most
/// instructions per step (own, and with their callees), from the execution trace; and the
/// board's report with the trace's counts added ([`measure_traced`], from the same one trace).
pub fn profile(machine: Machine, method: &str, top: usize) -> Result<(Report, String), String> {
    let elf = existing_cost_elf(machine)?;
    let mut report = measure(machine)?;
    let (stretches, d, _) = mcu_profile::trace(machine, &elf)?;
    add_stretches(&mut report, &stretches)?;
    let mut s = String::new();
    let mut found = false;
    for (i, run) in report.runs.iter().enumerate() {
        if run.method != method {
            continue;
        }
        found = true;
        let (st, base) = run_stretches(&stretches, i)
            .ok_or_else(|| format!("the trace has no stretch for run {i}"))?;
        let n = run.steps as f64;
        let total = st.instructions.saturating_sub(base.instructions) as f64 / n;
        let _ = writeln!(
            s,
            "== {} {} {}: {:.1} instructions per step (trace; -icount: {:.1}), {:.2} VDIV, \
             {:.2} VSQRT, cycle bound {:.1}",
            report.board,
            run.device,
            run.method,
            total,
            run.instructions,
            st.divides.saturating_sub(base.divides) as f64 / n,
            st.square_roots.saturating_sub(base.square_roots) as f64 / n,
            st.cycles.saturating_sub(base.cycles) as f64 / n,
        );
        let _ = writeln!(
            s,
            "{:>10} {:>7} {:>10} {:>7}  function",
            "own/step", "own %", "incl/step", "incl %"
        );
        // Per function, less what the baseline stretch (the sample loop alone) spent there.
        let net = |m: &std::collections::HashMap<usize, u64>,
                   b: &std::collections::HashMap<usize, u64>,
                   f: usize| {
            m.get(&f)
                .copied()
                .unwrap_or(0)
                .saturating_sub(b.get(&f).copied().unwrap_or(0)) as f64
                / n
        };
        let mut fns: Vec<usize> = st.own.keys().chain(st.inclusive.keys()).copied().collect();
        fns.sort_unstable();
        fns.dedup();
        let mut rows: Vec<(f64, f64, usize)> = fns
            .into_iter()
            .map(|f| {
                (
                    net(&st.own, &base.own, f),
                    net(&st.inclusive, &base.inclusive, f),
                    f,
                )
            })
            .filter(|&(own, _, _)| own > 0.0)
            .collect();
        rows.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.2.cmp(&b.2)));
        for (own, incl, f) in rows.into_iter().take(top) {
            let _ = writeln!(
                s,
                "{:>10.1} {:>6.1}% {:>10.1} {:>6.1}%  {}",
                own,
                100.0 * own / total,
                incl,
                100.0 * incl / total,
                d.functions[f]
            );
        }
    }
    if !found {
        return Err(format!("no run of method `{method}` in the cost build"));
    }
    Ok((report, s))
}

/// Samples per device the cost build replays.
pub const RECORDED_STEPS: usize = 200;
/// Length of the host simulations the samples are cut from, s (as `wtdr pil` runs them).
const RECORDED_SECONDS: f64 = 2.0;

/// A scene recorded in closed loop with the host's controller: its parameters, and per step the
/// sample and whether the controller's command reported contact.
struct Recording {
    method: Method,
    params: Params,
    samples: Vec<Sample>,
    contact: Vec<bool>,
}

impl Recording {
    /// The [`RECORDED_STEPS`] samples around the first contact (up to half of them before it).
    fn window(&self) -> Result<&[Sample], String> {
        let k0 = self
            .contact
            .iter()
            .position(|&c| c)
            .ok_or("the scene never reaches the wall")?;
        let start = k0.saturating_sub(RECORDED_STEPS / 2);
        self.samples
            .get(start..start + RECORDED_STEPS)
            .ok_or_else(|| format!("the scene ends before {RECORDED_STEPS} steps from {start}"))
    }
}

/// `wall1d` (the paper's fig. 9a scene, WTDR) with the host's controller.
fn record_wall1d() -> Result<Recording, String> {
    let (mut plant, method, params) =
        Wall1dPlant::new(&Wall1dParams::default()).map_err(|e| e.to_string())?;
    let cfg = Config::new(method, &params).map_err(|e| e.to_string())?;
    let mut st = cfg.new_state();
    let mut r = Recording {
        method,
        params,
        samples: Vec::new(),
        contact: Vec::new(),
    };
    for _ in 0..steps_for(RECORDED_SECONDS, f64::from(params.period)) {
        let reading = plant.read();
        let c = cfg.step(&mut st, &reading.sample);
        r.samples.push(reading.sample);
        r.contact.push(c.status.contains(Status::CONTACT));
        plant.apply(f64::from(c.output[0]));
    }
    Ok(r)
}

/// `wall_follow` (its default scene, WTDR on the two-link arm) with the host's controller.
fn record_wall_follow() -> Result<Recording, String> {
    let mut scene = WallFollow::new(&WallFollowParams::default()).map_err(|e| e.to_string())?;
    let cfg = *scene.config();
    let mut st = cfg.new_state();
    let mut r = Recording {
        method: cfg.method(),
        params: *cfg.params(),
        samples: Vec::new(),
        contact: Vec::new(),
    };
    let mut row = vec![0.0; COLUMNS.len()];
    for _ in 0..steps_for(RECORDED_SECONDS, scene.period()) {
        let reading = scene.read();
        let command = cfg.step(&mut st, &reading.sample);
        r.samples.push(reading.sample);
        r.contact.push(command.status.contains(Status::CONTACT));
        let control = ControlStep {
            command,
            telemetry: st.telemetry(),
            two_link: *st.two_link(),
        };
        scene.apply(&reading, &control, &mut row);
    }
    Ok(r)
}

/// Rust source of one recording: the `SetParams` frame and the samples.
fn recording_source(s: &mut String, name: &str, scene: &str, r: &Recording) -> Result<(), String> {
    let request = Frame {
        seq: 0,
        body: Request::SetParams(WireParams::from((r.method, r.params))),
    };
    let mut buf = [0u8; MAX_FRAME];
    let bytes = frame::encode(&request, &mut buf).map_err(|e| e.to_string())?;
    let bytes = bytes.strip_suffix(&[0]).unwrap_or(bytes);
    let _ = writeln!(
        s,
        "\n/// `{scene}`: the `SetParams` frame the host sends for it (without the delimiter)."
    );
    let _ = write!(s, "pub const {name}_REQUEST: &[u8] = &[");
    for (i, b) in bytes.iter().enumerate() {
        if i % 12 == 0 {
            s.push_str("\n   ");
        }
        let _ = write!(s, " 0x{b:02x},");
    }
    s.push_str("\n];\n");
    let _ = writeln!(
        s,
        "\n/// `{scene}`: {RECORDED_STEPS} samples of the host simulation around its first contact \
         (counts, hand channel as `f32` bits)."
    );
    let _ = writeln!(s, "pub const {name}: [Sample; {RECORDED_STEPS}] = [");
    for x in r.window()? {
        let _ = writeln!(
            s,
            "    s({}, {}, 0x{:08x}, 0x{:08x}),",
            x.counts[0],
            x.counts[1],
            x.hand[0].to_bits(),
            x.hand[1].to_bits()
        );
    }
    s.push_str("];\n");
    Ok(())
}

/// The source of `firmware/src/cost_samples.rs`: both recordings.
pub fn samples_source() -> Result<String, String> {
    let mut s = String::from(
        "//! The samples the cost build (`src/cost.rs`) replays: for each device, a stretch of the \
         host\n//! simulation of one scene around its first contact, and the scene's parameters. \
         Written by\n//! `wtdr mcu-cost --write-samples firmware/src/cost_samples.rs`; \
         `tests/cost_samples.rs` checks it is\n//! what the host simulation records.\n\n\
         use wtdr_core::controller::Sample;\n\n\
         /// One sample: encoder counts and the bits of the hand channel.\n\
         const fn s(c0: i32, c1: i32, h0: u32, h1: u32) -> Sample {\n    \
         Sample {\n        counts: [c0, c1],\n        \
         hand: [f32::from_bits(h0), f32::from_bits(h1)],\n    }\n}\n",
    );
    recording_source(&mut s, "WALL1D", "wall1d", &record_wall1d()?)?;
    recording_source(&mut s, "WALL_FOLLOW", "wall_follow", &record_wall_follow()?)?;
    Ok(s)
}

/// Runs `wtdr mcu-cost`.
pub fn run(args: &McuCostArgs) -> Result<(), String> {
    if let Some(path) = &args.write_samples {
        let text = samples_source()?;
        return device_sim::atomic::write_bytes(path, text.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()));
    }
    let machines: Vec<Machine> = match args.board {
        Some(m) => vec![m],
        None => Machine::ALL.to_vec(),
    };
    if args.profile {
        // One trace per board gives both the table and the profile.
        let (reports, profiles): (Vec<_>, Vec<_>) = machines
            .into_iter()
            .map(|m| profile(m, &args.method, args.top))
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .unzip();
        print!("{}", table(&reports));
        for p in profiles {
            print!("{p}");
        }
        return Ok(());
    }
    let reports = machines
        .into_iter()
        .map(measure_traced)
        .collect::<Result<Vec<_>, _>>()?;
    print!("{}", table(&reports));
    Ok(())
}
