//! `wtdr link`: talk to a board (or a pty) running the firmware by hand: handshake, device
//! state, parameters, watchdog, reset.
//!
//! `--log FILE` writes a session log ([`crate::session_log`], the format of `wtdr pil --log`):
//! `wtdr link` sends no samples, so the log holds the device's parameters after the action in
//! its header (read back from the device; a parameter set the device refused leaves its old
//! ones), what was sent and received as `# link:` lines, no sample lines, and a `# stopped:`
//! line when the action failed. `wtdr replay` checks its parameters against the host's
//! validation.

use crate::args::{LinkMethod, Velocity};
use crate::session_log::{write_header, Header};
use clap::{Args, Subcommand, ValueEnum};
use firmware_link::host::{describe, fault_name, Link};
use firmware_link::wire::DeviceInfo;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use wtdr_core::controller::{Method, Params};
use wtdr_core::velocity::Estimator;

/// Arguments of `wtdr link`.
#[derive(Args, Debug)]
pub struct LinkArgs {
    /// Serial port (e.g. /dev/ttyACM0 or a QEMU pty).
    #[arg(long)]
    pub port: String,
    /// Reply timeout, ms.
    #[arg(long, default_value_t = 1000)]
    pub timeout_ms: u64,
    /// Write a session log of the exchange to FILE (the format of `wtdr pil --log`; no sample
    /// lines, since `wtdr link` sends no samples): the device's parameters after the action,
    /// what was sent and received, and why it stopped if it failed.
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// What to do.
    #[command(subcommand)]
    pub action: Action,
}

/// `wtdr link` actions.
#[derive(Subcommand, Debug)]
pub enum Action {
    /// Handshake and round-trip time.
    Ping {
        /// Number of pings.
        #[arg(long, default_value_t = 10)]
        count: u32,
    },
    /// Device information, active parameters, telemetry, fault state and link counters.
    Info,
    /// Send parameters (the device validates them; refused ones keep the old set).
    Set {
        /// Rendering method.
        #[arg(long, value_enum)]
        method: Option<LinkMethod>,
        /// Wave impedance b, N·s/m.
        #[arg(long)]
        b: Option<f32>,
        /// Wall stiffness k, N/m.
        #[arg(long)]
        k: Option<f32>,
        /// Transmission delay T_d, s.
        #[arg(long)]
        delay: Option<f32>,
        /// Sample period T, s.
        #[arg(long)]
        period: Option<f32>,
        /// Force limit, N.
        #[arg(long)]
        force_limit: Option<f32>,
        /// Velocity estimator (filtered: with --cutoff).
        #[arg(long, value_enum)]
        estimator: Option<Velocity>,
        /// Cut-off of the filtered estimator, Hz (default 100 with --estimator filtered; alone,
        /// it retunes a device whose estimator is already the filtered one).
        #[arg(long)]
        cutoff: Option<f32>,
    },
    /// Set the watchdog period, ms (1..=1000; the wire cannot disable it).
    Watchdog {
        /// Period, ms.
        ms: u16,
    },
    /// Leave the safe state.
    Reset,
}

/// Runs `wtdr link`.
pub fn run(args: &LinkArgs) -> Result<(), String> {
    let mut link = Link::open(&args.port, Duration::from_millis(args.timeout_ms))
        .map_err(|e| e.to_string())?;
    let info = link
        .connect(Duration::from_secs(3))
        .map_err(|e| e.to_string())?;
    let mut said = vec![format!(
        "sent Hello; received board {} firmware {:?} protocol {} watchdog {} ms",
        info.board_name(),
        info.firmware,
        info.protocol,
        info.watchdog_ms
    )];
    let result = act(args, &mut link, &info, &mut said);
    if let Some(path) = &args.log {
        write_log(path, args, &mut link, &info, &said, result.as_ref().err())?;
        println!("session log: {}", path.display());
    }
    result
}

/// The estimator `link set` sends: the one named (the filtered one with `cutoff`, 100 Hz when
/// not given), or the device's own with its cut-off retuned. A cut-off that no filtered
/// estimator would use is refused, not dropped.
fn with_cutoff(
    current: Estimator,
    named: Option<Velocity>,
    cutoff: Option<f32>,
) -> Result<Estimator, String> {
    const DEFAULT_CUTOFF_HZ: f32 = 100.0;
    match (named, cutoff) {
        (Some(Velocity::Filtered), c) => {
            Ok(Velocity::Filtered.estimator(c.unwrap_or(DEFAULT_CUTOFF_HZ)))
        }
        (Some(v), None) => Ok(v.estimator(DEFAULT_CUTOFF_HZ)),
        (Some(v), Some(_)) => Err(format!(
            "--cutoff is used only by --estimator filtered, not by --estimator {}",
            v.to_possible_value()
                .map_or_else(String::new, |p| p.get_name().to_owned())
        )),
        (None, Some(c)) => match current {
            Estimator::Filtered { .. } => Ok(Estimator::Filtered { cutoff_hz: c }),
            other => Err(format!(
                "--cutoff is used only by the filtered estimator, and the device's is {other:?}: \
                 give --estimator filtered with it"
            )),
        },
        (None, None) => Ok(current),
    }
}

/// Prints `line` and keeps it for the log.
fn say(said: &mut Vec<String>, line: String) {
    println!("{line}");
    said.push(line);
}

/// The log of a `wtdr link` exchange: the header with the device's parameters as it holds them
/// now, each line said as a `# link:` line, and `# stopped:` when the action failed.
fn write_log(
    path: &Path,
    args: &LinkArgs,
    link: &mut Link,
    info: &DeviceInfo,
    said: &[String],
    failed: Option<&String>,
) -> Result<(), String> {
    let (method, params) = link
        .params()
        .map_err(|e| format!("cannot read the device's parameters for the log: {e}"))?;
    let header = Header {
        scene: format!("link {}", action_name(&args.action)),
        controller: format!(
            "{} on {} (wtdr link: no samples sent)",
            info.board_name(),
            args.port
        ),
        method,
        params,
    };
    device_sim::atomic::write_with(path, |w| {
        write_header(w, &header)?;
        for l in said {
            writeln!(w, "# link: {}", l.replace('\n', " "))?;
        }
        if let Some(e) = failed {
            writeln!(w, "# stopped: {}", e.replace('\n', " "))?;
        }
        Ok(())
    })
    .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The subcommand's name, as typed.
fn action_name(a: &Action) -> &'static str {
    match a {
        Action::Ping { .. } => "ping",
        Action::Info => "info",
        Action::Set { .. } => "set",
        Action::Watchdog { .. } => "watchdog",
        Action::Reset => "reset",
    }
}

/// The action itself; every line it reports goes to `said` too.
fn act(
    args: &LinkArgs,
    link: &mut Link,
    info: &DeviceInfo,
    said: &mut Vec<String>,
) -> Result<(), String> {
    match &args.action {
        Action::Ping { count } => {
            let mut times = Vec::new();
            for _ in 0..*count {
                let t = Instant::now();
                link.hello().map_err(|e| e.to_string())?;
                times.push(t.elapsed());
            }
            times.sort();
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            say(said, format!(
                "sent {count} Hello; {}: protocol {}, {} pings, round trip min {:.3} ms, median {:.3} ms, max {:.3} ms",
                info.board_name(),
                info.protocol,
                times.len(),
                times.first().map(|&d| ms(d)).unwrap_or(0.0),
                times.get(times.len() / 2).map(|&d| ms(d)).unwrap_or(0.0),
                times.last().map(|&d| ms(d)).unwrap_or(0.0)
            ));
        }
        Action::Info => {
            let [a, b, c] = info.firmware;
            say(said, format!(
                "board {}  firmware {a}.{b}.{c}  protocol {}  watchdog {} ms  delay line {} samples",
                info.board_name(),
                info.protocol,
                info.watchdog_ms,
                info.delay_capacity
            ));
            let p = link.params().map_err(|e| e.to_string())?;
            say(said, format!("sent GetParams; received params {p:?}"));
            let st = link.status().map_err(|e| e.to_string())?;
            say(
                said,
                format!("sent GetStatus; received telemetry {:?}", st.telemetry),
            );
            match st.fault {
                Some(f) => say(said, format!("SAFE STATE: {}", fault_name(f))),
                None => say(said, "running (no fault)".into()),
            }
            let c = st.counters;
            say(
                said,
                format!(
                    "device link counters: sent {} received {} corrupt {} lost {} out-of-order {}",
                    c.sent, c.received, c.corrupt, c.lost, c.out_of_order
                ),
            );
        }
        Action::Set {
            method,
            b,
            k,
            delay,
            period,
            force_limit,
            estimator,
            cutoff,
        } => {
            let (mut active, mut p): (Method, Params) = link.params().map_err(|e| e.to_string())?;
            if let Some(m) = method {
                active = m.method();
            }
            let set = |dst: &mut f32, v: &Option<f32>| {
                if let Some(v) = v {
                    *dst = *v;
                }
            };
            p.estimator = with_cutoff(p.estimator, *estimator, *cutoff)?;
            set(&mut p.wave_impedance, b);
            set(&mut p.stiffness, k);
            set(&mut p.delay, delay);
            set(&mut p.period, period);
            set(&mut p.force_limit, force_limit);
            match link.set_params(active, &p) {
                Ok(()) => say(said, format!("sent SetParams {active:?} {p:?}; accepted")),
                Err(firmware_link::host::LinkError::Device(code)) => {
                    said.push(format!("sent SetParams {active:?} {p:?}"));
                    return Err(format!(
                        "refused: {}; the device keeps its old parameters and is in its safe \
                         state until `wtdr link reset`",
                        describe(&code)
                    ));
                }
                Err(e) => return Err(e.to_string()),
            }
        }
        Action::Watchdog { ms } => {
            link.set_watchdog(*ms).map_err(|e| e.to_string())?;
            say(said, format!("sent SetWatchdog {ms} ms; accepted"));
        }
        Action::Reset => {
            link.reset().map_err(|e| e.to_string())?;
            say(said, "sent Reset; running".into());
        }
    }
    Ok(())
}
