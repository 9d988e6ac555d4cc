//! `wtdr pil`: processor-in-the-loop. The scene's plant (`wall1d` or `wall_follow`) runs on the
//! host; every control step is computed by the firmware over a serial port (`--port`), by the
//! firmware on QEMU (`--qemu`), or by the host's own controller (`--local`), in lock step.

use crate::args::{Given, SceneName, Wall1dArgs, WallFollowArgs, SHARED_HEADING};
use crate::pil_plant::PilWall1d;
use crate::session_log::{with_log, Header};
use clap::Args;
use device_sim::{limits, Table};
use firmware_link::device::Controller as DeviceController;
use firmware_link::frame::{self, Frame, MAX_FRAME};
use firmware_link::host::{describe, Link, LinkError, Qemu, DEFAULT_BAUD};
use firmware_link::pil::{self, Local, Stepper};
use firmware_link::wire::{
    DeviceStatus, Request, Response, WireCommand, WireParams, WireSample, WireTelemetry,
    WireTwoLinkTelemetry, WATCHDOG_MAX_MS, WATCHDOG_MIN_MS,
};
use std::path::PathBuf;
use std::time::Duration;
use wtdr_core::controller::{Command, Config, Device, Method, Params, Sample, Telemetry};
use wtdr_core::two_link::TwoLinkTelemetry;

/// Arguments of `wtdr pil`.
#[derive(Args, Debug)]
pub struct PilArgs {
    /// Scene, as `wtdr scene` takes it.
    #[arg(value_enum, default_value = "wall1d")]
    pub scene: SceneName,
    /// Serial port of a board running the firmware.
    #[arg(long, conflicts_with_all = ["qemu", "local"])]
    pub port: Option<String>,
    /// Run the firmware ELF (`$WTDR_FIRMWARE_ELF` or firmware/target/...) on qemu-system-arm.
    #[arg(long, conflicts_with = "local")]
    pub qemu: bool,
    /// QEMU machine, with its board's firmware build: mps2-an386 or netduinoplus2 (STM32F405).
    #[arg(long, default_value = "mps2-an386", requires = "qemu", value_parser = crate::cli_mcu_cost::parse_machine)]
    pub board: firmware_link::host::Machine,
    /// Compute the steps with the host's own controller (no firmware).
    #[arg(long)]
    pub local: bool,
    /// wall1d: also read the controller's telemetry after every step (one more round trip) and
    /// write the wave variables and environment columns too (wall_follow always reads it: its
    /// table needs it).
    #[arg(long)]
    pub telemetry: bool,
    /// Simulated duration, s.
    #[arg(long, default_value_t = 2.0)]
    pub duration: f64,
    /// Device watchdog period, ms, within the protocol's bound (1..=1000; --qemu and --port:
    /// the host controller has none). Without it the device keeps its own (100 ms at start).
    #[arg(long, value_name = "MS")]
    pub watchdog: Option<u16>,
    /// Write the trace as CSV (rows are written as they come, none kept in memory).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Log the session: the parameters sent, then every sample sent and command received, for
    /// `wtdr replay`.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// The scene's options, as `wtdr scene` takes them (last: their headings follow).
    #[command(flatten, next_help_heading = SHARED_HEADING)]
    pub wall1d: Wall1dArgs,
    /// The options of `wtdr scene wall_follow`.
    #[command(flatten)]
    pub wall_follow: WallFollowArgs,
}

/// The bounds every command from the controller must keep, checked on the host: a device that
/// sends a non-finite or out-of-range output stops the run with a fault.
#[derive(Clone, Copy, Debug)]
struct OutputBounds {
    /// 1-DOF: |force| at most this, N; two-link: each current in [0, this], A.
    limit: f32,
    two_link: bool,
}

impl OutputBounds {
    fn of(p: &Params) -> Self {
        match &p.device {
            Device::OneDof(_) => Self {
                limit: p.force_limit,
                two_link: false,
            },
            Device::TwoLink(tl) => Self {
                limit: tl.brake.max_current(),
                two_link: true,
            },
        }
    }

    /// The command, or the fault that names the bad output.
    fn check(&self, c: &Command) -> Result<(), String> {
        for (i, &y) in c.output.iter().enumerate() {
            let ok = if self.two_link {
                (0.0..=self.limit).contains(&y)
            } else {
                y.is_finite() && y.abs() <= self.limit
            };
            if !ok {
                let (what, range) = if self.two_link {
                    ("brake current", format!("[0, {}] A", self.limit))
                } else {
                    ("force", format!("[-{0}, {0}] N", self.limit))
                };
                return Err(format!(
                    "fault: the controller commanded {what} output[{i}] = {y}, outside {range}; run stopped"
                ));
            }
        }
        Ok(())
    }
}

/// Where the control steps are computed, behind one [`Stepper`] whose errors are messages.
enum Controller {
    /// The host's own controller.
    Local(Box<Local>),
    /// The firmware on QEMU, and the bounds of its commands.
    Qemu(Link, Qemu, OutputBounds),
    /// The firmware on a board, and the bounds of its commands.
    Port(Link, OutputBounds),
}

impl Controller {
    /// Opens the controller the arguments choose and sends it `method` and `p`; also returns
    /// its name.
    fn open(args: &PilArgs, method: Method, p: &Params) -> Result<(Self, String), String> {
        if args.local {
            // The device's own validation (as `--qemu` and `--port` meet it), through the wire
            // parameters the device would receive, so the host controller runs only what a
            // board would accept.
            let wire: WireParams = (method, *p).into();
            <Config as DeviceController>::configure(&wire)
                .map_err(|e| format!("the device refuses the parameters: {}", describe(&e)))?;
            let local = Local::new(method, p).map_err(|e| e.to_string())?;
            Ok((Controller::Local(Box::new(local)), "host controller".into()))
        } else if args.qemu {
            let elf = args.board.firmware_elf();
            let mut qemu = Qemu::spawn_on(args.board, &elf, Duration::from_secs(10))
                .map_err(|e| e.to_string())?;
            let (mut link, info) = qemu
                .link(Duration::from_secs(2), Duration::from_secs(10))
                .map_err(|e| in_qemu(&mut qemu, e))?;
            if let Some(ms) = args.watchdog {
                link.set_watchdog(ms).map_err(|e| in_qemu(&mut qemu, e))?;
            }
            link.set_params(method, p)
                .map_err(|e| in_qemu(&mut qemu, e))?;
            let name = format!("{} on QEMU ({})", info.board_name(), elf.display());
            Ok((Controller::Qemu(link, qemu, OutputBounds::of(p)), name))
        } else if let Some(port) = &args.port {
            let mut link = Link::open(port, Duration::from_secs(1)).map_err(|e| e.to_string())?;
            let info = link
                .connect(Duration::from_secs(3))
                .map_err(|e| e.to_string())?;
            if let Some(ms) = args.watchdog {
                link.set_watchdog(ms).map_err(|e| e.to_string())?;
            }
            link.set_params(method, p).map_err(|e| e.to_string())?;
            let name = format!("{} on {port}", info.board_name());
            Ok((Controller::Port(link, OutputBounds::of(p)), name))
        } else {
            Err("choose where the controller runs: --port PATH, --qemu or --local".into())
        }
    }

    fn link_error(&mut self, e: LinkError) -> String {
        match self {
            Controller::Qemu(_, qemu, _) => in_qemu(qemu, e),
            _ => e.to_string(),
        }
    }

    fn report_link(&self) {
        if let Controller::Qemu(link, ..) | Controller::Port(link, _) = self {
            report_link(link);
        }
    }
}

impl Stepper for Controller {
    type Error = String;

    fn step(&mut self, sample: &Sample) -> Result<Command, String> {
        let r = match self {
            Controller::Local(l) => {
                let Ok(c) = l.step(sample);
                return Ok(c);
            }
            Controller::Qemu(link, _, bounds) | Controller::Port(link, bounds) => {
                link.step(sample).map(|c| (c, *bounds))
            }
        };
        let (c, bounds) = r.map_err(|e| self.link_error(e))?;
        bounds.check(&c)?;
        Ok(c)
    }

    fn telemetry(&mut self) -> Result<Telemetry, String> {
        let r = match self {
            Controller::Local(l) => {
                let Ok(t) = l.telemetry();
                return Ok(t);
            }
            Controller::Qemu(link, ..) | Controller::Port(link, _) => Stepper::telemetry(link),
        };
        r.map_err(|e| self.link_error(e))
    }

    fn two_link_telemetry(&mut self) -> Result<(Telemetry, TwoLinkTelemetry), String> {
        let r = match self {
            Controller::Local(l) => {
                let Ok(t) = l.two_link_telemetry();
                return Ok(t);
            }
            Controller::Qemu(link, ..) | Controller::Port(link, _) => link.two_link_telemetry(),
        };
        r.map_err(|e| self.link_error(e))
    }
}

/// Runs `wtdr pil`.
pub fn run(args: &PilArgs, given: &Given) -> Result<(), String> {
    match args.scene {
        SceneName::Wall1d => args.wall1d.check_applies(given)?,
        SceneName::WallFollow => {
            args.wall_follow.check_applies(&args.wall1d, given)?;
            given.refuse(&["telemetry"], "wall_follow always reads the telemetry")?;
        }
    }
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(format!("--duration must be > 0 s, got {}", args.duration));
    }
    if let Some(ms) = args.watchdog {
        if args.local {
            return Err(
                "--watchdog applies to a device (--qemu or --port): the host \
                        controller of --local has no watchdog"
                    .into(),
            );
        }
        if !(WATCHDOG_MIN_MS..=WATCHDOG_MAX_MS).contains(&ms) {
            return Err(format!(
                "--watchdog must be within the protocol's {WATCHDOG_MIN_MS}..={WATCHDOG_MAX_MS} \
                 ms, got {ms}"
            ));
        }
    }
    match args.scene {
        SceneName::Wall1d => run_wall1d(args),
        SceneName::WallFollow => run_wall_follow(args),
    }
}

fn run_wall1d(args: &PilArgs) -> Result<(), String> {
    let (mut plant, method, p) = PilWall1d::new(&args.wall1d.params()?)?;
    // The time column is n·T with T as given, as `wtdr scene wall1d` writes it.
    let period = device_sim::table::f32_decimal(p.period);
    let steps = limits::samples(args.duration, period, "--duration / --period")
        .map_err(|e| e.to_string())?;
    // Rows go to the CSV as they come; only the round-trip times are kept.
    limits::rows(
        steps,
        std::mem::size_of::<Duration>(),
        "--duration / --period",
    )
    .map_err(|e| e.to_string())?;
    let (mut ctl, source) = Controller::open(args, method, &p)?;
    let header = log_header("wall1d", &source, method, &p);
    let mut last = None;
    let run = with_log(args.log.as_deref(), &header, &mut ctl, |s| {
        let Some(path) = &args.csv else {
            return pil::run_with(&mut plant, s, period, steps, args.telemetry, |r| {
                last = Some(*r);
                Ok(())
            });
        };
        stream_csv(path, args.telemetry, |rows| {
            pil::run_with(&mut plant, s, period, steps, args.telemetry, |r| {
                last = Some(*r);
                rows(r)
            })
        })
    })?;
    ctl.report_link();
    report(&run.round_trips, run.elapsed, &source, period);
    if let Some(path) = &args.log {
        println!("session log: {}", path.display());
    }
    if let Some(last) = last {
        println!(
            "final: x {:.6} m, force {:.4} N, energy {:.6} J",
            last.x, last.force, last.energy
        );
    }
    if let Some(path) = &args.csv {
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Runs `body` with a writer of CSV rows into `path` (written under a temporary name and renamed
/// when complete: a failed run leaves no CSV); the columns are those of [`csv_shape`].
fn stream_csv<T>(
    path: &std::path::Path,
    telemetry: bool,
    body: impl FnOnce(&mut dyn FnMut(&pil::Row) -> Result<(), String>) -> Result<T, String>,
) -> Result<T, String> {
    stream_rows(path, &csv_shape(telemetry), |push| {
        body(&mut |row| push(row.t, &csv_values(row, telemetry)))
    })
}

/// Runs `body` with a writer of CSV rows (time, then the values under `shape`'s columns) into
/// `path`, written under a temporary name and renamed when complete: a failed run leaves no CSV.
fn stream_rows<T>(
    path: &std::path::Path,
    shape: &Table,
    body: impl FnOnce(&mut dyn FnMut(f64, &[f64]) -> Result<(), String>) -> Result<T, String>,
) -> Result<T, String> {
    let mut result = None;
    let written = device_sim::atomic::write_with(path, |w| {
        let mut csv = device_sim::table::CsvRows::new(w, shape)?;
        let r = body(&mut |t, values| {
            csv.push(t, values)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))
        });
        let failed = r.is_err();
        result = Some(r);
        if failed {
            return Err(std::io::Error::other("the run stopped"));
        }
        csv.finish().map(|_| ())
    });
    match (result, written) {
        (Some(Err(e)), _) => Err(e),
        (_, Err(e)) => Err(format!("cannot write {}: {e}", path.display())),
        (Some(Ok(v)), Ok(())) => Ok(v),
        (None, Ok(())) => Err(format!("cannot write {}", path.display())),
    }
}

fn run_wall_follow(args: &PilArgs) -> Result<(), String> {
    let wp = args.wall_follow.params(&args.wall1d, args.duration)?;
    let steps = limits::samples(args.duration, wp.period, "--duration / --period")
        .map_err(|e| e.to_string())?;
    limits::substeps(wp.substeps, steps).map_err(|e| e.to_string())?;
    // Rows go to the CSV as they come; only the round-trip times are kept.
    limits::rows(
        steps,
        std::mem::size_of::<Duration>(),
        "--duration / --period",
    )
    .map_err(|e| e.to_string())?;
    let (mut scene, method, p) = crate::pil_wall_follow::scene(&wp)?;
    let (mut ctl, source) = Controller::open(args, method, &p)?;
    let header = log_header("wall_follow", &source, method, &p);
    let (round_trips, elapsed) = with_log(args.log.as_deref(), &header, &mut ctl, |s| {
        let Some(path) = &args.csv else {
            return crate::pil_wall_follow::run_with(&mut scene, s, args.duration, |_, _| Ok(()));
        };
        let shape = Table::new(device_sim::wall_follow::COLUMNS)
            .with_f32_columns(&device_sim::wall_follow::F32_COLUMNS);
        stream_rows(path, &shape, |push| {
            crate::pil_wall_follow::run_with(&mut scene, s, args.duration, |t, row| push(t, row))
        })
    })?;
    ctl.report_link();
    report(&round_trips, elapsed, &source, wp.period);
    if let Some(path) = &args.log {
        println!("session log: {}", path.display());
    }
    let (nr, ns) = telemetry_frame_sizes();
    println!(
        "telemetry after every step: request {nr} B, two-link status {ns} B (typical); with it, \
         a lock-step loop at {:.0} Hz needs > {:.0} baud",
        1.0 / wp.period,
        (frame_sizes().0 + frame_sizes().1 + nr + ns) as f64 * 10.0 / wp.period
    );
    let h = scene.handle();
    println!(
        "final: handle ({:.6}, {:.6}) m, {:.3} mm from the wall",
        h.x,
        h.y,
        (h.y - wp.wall_y) * 1e3
    );
    if let Some(path) = &args.csv {
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// The header of a session log of `scene` run by `controller` with `method` and `p`.
fn log_header(scene: &str, controller: &str, method: Method, p: &Params) -> Header {
    Header {
        scene: scene.into(),
        controller: controller.into(),
        method,
        params: *p,
    }
}

/// A link error, with QEMU's exit status and output when the emulator has ended.
fn in_qemu(qemu: &mut Qemu, e: firmware_link::host::LinkError) -> String {
    match qemu.exited() {
        Some(status) => format!(
            "{e}; QEMU exited ({status}): the firmware stopped (fatal error); output: {}",
            qemu.output()
        ),
        None => e.to_string(),
    }
}

fn report_link(link: &Link) {
    let c = link.counters();
    println!(
        "link: sent {} received {} corrupt {} lost {} out-of-order {}",
        c.sent, c.received, c.corrupt, c.lost, c.out_of_order
    );
}

/// Bytes of a sample request and a command reply on the wire (typical values: small counts).
pub fn frame_sizes() -> (usize, usize) {
    let mut buf = [0u8; MAX_FRAME];
    let s = Frame {
        seq: 1000,
        body: Request::Sample(WireSample {
            counts: [1500, 0],
            hand: [3.0, 0.0],
        }),
    };
    let ns = frame::encode(&s, &mut buf).map(|b| b.len()).unwrap_or(0);
    let c = Frame {
        seq: 1000,
        body: Response::Command(WireCommand {
            output: [3.1, 0.0],
            status: 4,
        }),
    };
    let nc = frame::encode(&c, &mut buf).map(|b| b.len()).unwrap_or(0);
    (ns, nc)
}

/// Bytes of a telemetry request and of a two-link status reply for typical values: sequence 1000,
/// no fault, frame counters in the millions (only varints change size; f32 fields are 4 bytes).
pub fn telemetry_frame_sizes() -> (usize, usize) {
    let mut buf = [0u8; MAX_FRAME];
    let r = Frame {
        seq: 1000,
        body: Request::GetTelemetry,
    };
    let nr = frame::encode(&r, &mut buf).map(|b| b.len()).unwrap_or(0);
    let big = 1 << 21;
    let s = Frame {
        seq: 1000,
        body: Response::Status(DeviceStatus {
            telemetry: WireTelemetry {
                position: 0.2,
                energy: 1e-3,
                ..WireTelemetry::default()
            },
            fault: None,
            counters: firmware_link::Counters {
                sent: big,
                received: big,
                corrupt: 0,
                lost: 0,
                out_of_order: 0,
            },
            two_link: Some(WireTwoLinkTelemetry {
                joints: [0.5, 1.5],
                ..WireTwoLinkTelemetry::default()
            }),
            output: [0.5, 0.25],
            uart_overruns: 0,
            now_ms: big,
            fed_ms: big,
            fault_ms: 0,
        }),
    };
    let ns = frame::encode(&s, &mut buf).map(|b| b.len()).unwrap_or(0);
    (nr, ns)
}

fn report(round_trips: &[Duration], elapsed: Duration, source: &str, period: f64) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let q = |x| ms(pil::quantile(round_trips, x));
    println!("controller: {source}");
    println!(
        "{} steps in {:.3} s: {:.0} steps/s",
        round_trips.len(),
        elapsed.as_secs_f64(),
        round_trips.len() as f64 / elapsed.as_secs_f64().max(1e-12)
    );
    println!(
        "round trip ms: p50 {:.3}  p90 {:.3}  p99 {:.3}  max {:.3}",
        q(0.5),
        q(0.9),
        q(0.99),
        q(1.0)
    );
    let (ns, nc) = frame_sizes();
    // 10 bits per byte (8N1); in lock step both frames must cross within one period.
    let baud = (ns + nc) as f64 * 10.0 / period;
    println!(
        "frames: sample {ns} B, command {nc} B; a lock-step loop at {:.0} Hz needs > {:.0} baud \
         before any compute time (a real link: {DEFAULT_BAUD})",
        1.0 / period,
        baud
    );
}

/// The columns of `wtdr scene wall1d` that a PIL run knows without telemetry.
pub const COLUMNS: [&str; 5] = ["x", "xdot", "f", "energy", "status"];

/// The columns of `wtdr scene wall1d` of the passivity observer, which stays on the device.
pub const OBSERVER_COLUMNS: [&str; 2] = ["tdpa_energy", "tdpa_damping"];

/// With telemetry: every column of `wtdr scene wall1d` but the passivity observer's.
pub fn telemetry_columns() -> Vec<&'static str> {
    device_sim::wall1d::COLUMNS
        .into_iter()
        .filter(|c| !OBSERVER_COLUMNS.contains(c))
        .collect()
}

/// The CSV's columns, as `wtdr scene wall1d` writes its table (same writer, a subset of its
/// columns): all but the observer's with `telemetry`, else [`COLUMNS`].
fn csv_shape(telemetry: bool) -> Table {
    if telemetry {
        Table::new(&telemetry_columns())
    } else {
        Table::new(&COLUMNS)
    }
    .with_f32_columns(&device_sim::wall1d::F32_COLUMNS)
    // The hand channel, as the sample sent it.
    .with_f32_columns(&["f_hand"])
}

/// One row's values in the columns of [`csv_shape`] (after the time).
fn csv_values(r: &pil::Row, telemetry: bool) -> Vec<f64> {
    let f = f64::from(r.force);
    let status = f64::from(r.status);
    match r.telemetry {
        Some(t) if telemetry => vec![
            r.x,
            r.xdot,
            f,
            f64::from(t.forward_wave),
            f64::from(t.backward_wave),
            r.energy,
            f64::from(t.env_position),
            f64::from(t.env_force),
            f64::from(t.velocity),
            f64::from(r.hand),
            f64::from(t.energy),
            status,
        ],
        _ => vec![r.x, r.xdot, f, r.energy, status],
    }
}

#[cfg(test)]
mod tests {
    use super::{telemetry_columns, COLUMNS};

    /// The PIL CSV is a subset of `wtdr scene wall1d`'s, in the same order, so the two load into
    /// the same pandas columns.
    #[test]
    fn pil_columns_are_scene_columns_in_order() {
        for cols in [&COLUMNS[..], &telemetry_columns()[..]] {
            let mut at = 0;
            for c in cols {
                let i = device_sim::wall1d::COLUMNS[at..]
                    .iter()
                    .position(|s| s == c)
                    .unwrap_or_else(|| panic!("{c} is not a wall1d column after index {at}"));
                at += i + 1;
            }
        }
    }
}
