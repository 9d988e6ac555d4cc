//! Host side (feature `host`): the request/response [`Link`] over a serial port, with
//! timeouts, typed errors and link counters, and the [`Qemu`] launcher that runs the firmware
//! on an emulated `mps2-an386` and hands back its pty.

use crate::frame::{self, Counters, Decoder, EncodeError, Frame, SeqCheck, SeqTracker, MAX_FRAME};
use crate::wire::*;
use serialport::SerialPort;
use std::collections::VecDeque;
use std::fmt;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command as Process, Stdio};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};
use wtdr_core::controller::{Command, Method, Params, Sample};

/// Serial rate used when opening a real port (a pty ignores it). At 1 kHz the lock-step loop
/// sends a sample and receives a command every period: see the README for the arithmetic.
pub const DEFAULT_BAUD: u32 = 921_600;

/// Why a link operation failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum LinkError {
    /// The serial port could not be opened.
    Open {
        /// Port path.
        path: String,
        /// Cause.
        source: serialport::Error,
    },
    /// Reading or writing the port failed.
    Io(std::io::Error),
    /// No reply within the timeout.
    Timeout {
        /// What was asked.
        request: &'static str,
        /// How long the host waited.
        after: Duration,
    },
    /// The device speaks another protocol version.
    VersionMismatch {
        /// Host version.
        host: u16,
        /// Device version.
        device: u16,
    },
    /// The device refused the request.
    Device(ErrorCode),
    /// The device answered with a reply that does not fit the request.
    Unexpected(Box<Response>),
    /// The request could not be encoded.
    Encode(EncodeError),
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinkError::Open { path, source } => {
                write!(f, "cannot open serial port {path}: {source}")
            }
            LinkError::Io(e) => write!(f, "serial I/O error: {e}"),
            LinkError::Timeout { request, after } => {
                write!(f, "no reply to {request} within {} ms", after.as_millis())
            }
            LinkError::VersionMismatch { host, device } => write!(
                f,
                "protocol version mismatch: host speaks {host}, device speaks {device}; \
                 flash a firmware built from this source"
            ),
            LinkError::Device(code) => write!(f, "device refused: {}", describe(code)),
            LinkError::Unexpected(r) => write!(f, "unexpected reply {r:?}"),
            LinkError::Encode(e) => write!(f, "cannot encode request: {e}"),
        }
    }
}

impl std::error::Error for LinkError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LinkError::Open { source, .. } => Some(source),
            LinkError::Io(e) => Some(e),
            _ => None,
        }
    }
}

/// A device error code in words.
pub fn describe(code: &ErrorCode) -> String {
    match *code {
        ErrorCode::VersionMismatch { device } => format!("protocol version {device} expected"),
        ErrorCode::NonFinite(p) => format!("{} must be finite", p.name()),
        ErrorCode::NonPositive(p) => format!("{} must be > 0", p.name()),
        ErrorCode::Negative(p) => format!("{} must be >= 0", p.name()),
        ErrorCode::OutOfRange(p) => format!("{} is out of range", p.name()),
        ErrorCode::DelayNotWholeSamples => {
            "delay T_d must be a whole number of sample periods T".into()
        }
        ErrorCode::DelayTooLong { needed, capacity } => {
            format!("delay T_d needs {needed} samples but the delay line holds {capacity}")
        }
        ErrorCode::NotPassive {
            b,
            required_damping,
        } => format!(
            "wave impedance b = {b} N·s/m is outside the passivity band of the configured \
             estimator and integrator (eq. (13) would need {required_damping:.4} N·s/m of device damping)"
        ),
        ErrorCode::BandNotChecked => "WTDR on this 1-DOF device needs the setting whose band it can \
             check (eqs. (27)-(29)): Tustin velocity estimator, trapezoidal integrator, no wall damping"
            .into(),
        ErrorCode::SafeState(f) => format!("device is in its safe state ({})", fault_name(f)),
        ErrorCode::Unsupported => "request not supported by this device".into(),
        ErrorCode::WatchdogPeriod { min_ms, max_ms } => {
            format!("watchdog period must be {min_ms}..={max_ms} ms")
        }
        ErrorCode::Malformed(e) => format!("the device received a malformed request: {e}"),
    }
}

/// A fault in words.
pub fn fault_name(f: Fault) -> &'static str {
    match f {
        Fault::Watchdog => "watchdog: the host fell silent",
        Fault::NonFinite => "non-finite value",
        Fault::RefusedParams => "parameters refused",
        Fault::Panic => "firmware panic",
        Fault::HardFault => "processor fault",
        Fault::LoopStalled => "hardware watchdog: the firmware's main loop stopped",
    }
}

fn request_name(r: &Request) -> &'static str {
    match r {
        Request::Hello { .. } => "hello",
        Request::SetParams(_) => "set-params",
        Request::GetParams => "get-params",
        Request::Sample(_) => "sample",
        Request::GetTelemetry => "get-telemetry",
        Request::SetWatchdog { .. } => "set-watchdog",
        Request::Reset => "reset",
        Request::TestFault(_) => "test-fault",
    }
}

/// Request/response link to a device running the [`crate::device`] handler.
pub struct Link {
    port: Box<dyn SerialPort>,
    decoder: Decoder<MAX_FRAME>,
    inbox: VecDeque<Frame<Response>>,
    tracker: SeqTracker,
    next_seq: u32,
    sent: u32,
    lost: u32,
    out_of_order: u32,
    timeout: Duration,
    faults: Vec<Fault>,
}

impl Link {
    /// Opens `path` at [`DEFAULT_BAUD`].
    pub fn open(path: &str, timeout: Duration) -> Result<Link, LinkError> {
        let port = serialport::new(path, DEFAULT_BAUD)
            .timeout(timeout)
            .open()
            .map_err(|source| LinkError::Open {
                path: path.into(),
                source,
            })?;
        Ok(Link::new(port, timeout))
    }

    /// A link over an open port; `timeout` bounds every reply.
    pub fn new(port: Box<dyn SerialPort>, timeout: Duration) -> Link {
        Link {
            port,
            decoder: Decoder::new(),
            inbox: VecDeque::new(),
            tracker: SeqTracker::new(),
            next_seq: 1,
            sent: 0,
            lost: 0,
            out_of_order: 0,
            timeout,
            faults: Vec::new(),
        }
    }

    /// Link counters of the host side.
    pub fn counters(&self) -> Counters {
        Counters {
            sent: self.sent,
            received: self.decoder.received(),
            corrupt: self.decoder.corrupt(),
            lost: self.lost,
            out_of_order: self.out_of_order,
        }
    }

    /// Faults the device reported on its own (unsolicited), oldest first.
    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }

    /// Sends `request` and waits up to the link timeout for its reply.
    pub fn request(&mut self, request: Request) -> Result<Response, LinkError> {
        self.request_within(request, self.timeout)
    }

    /// Sends `request` and waits up to `timeout` for the reply carrying its sequence number.
    /// Unsolicited fault reports are recorded; stale replies are counted and dropped.
    pub fn request_within(
        &mut self,
        request: Request,
        timeout: Duration,
    ) -> Result<Response, LinkError> {
        let seq = self.next_seq;
        self.next_seq = self.next_seq.wrapping_add(1);
        let mut buf = [0u8; MAX_FRAME];
        let bytes =
            frame::encode(&Frame { seq, body: request }, &mut buf).map_err(LinkError::Encode)?;
        self.port.write_all(bytes).map_err(LinkError::Io)?;
        self.sent = self.sent.wrapping_add(1);
        let deadline = Instant::now() + timeout;
        loop {
            while let Some(f) = self.inbox.pop_front() {
                if self.record_unsolicited(&f.body) {
                    continue;
                }
                let mut c = Counters::default();
                match self.tracker.check(f.seq, &mut c) {
                    SeqCheck::Stale => self.out_of_order = self.out_of_order.wrapping_add(1),
                    SeqCheck::Gap(n) => self.lost = self.lost.wrapping_add(n),
                    SeqCheck::InOrder => {}
                }
                if f.seq == seq {
                    return Ok(f.body);
                }
            }
            let now = Instant::now();
            if now >= deadline {
                self.lost = self.lost.wrapping_add(1);
                self.tracker.expect(seq.wrapping_add(1));
                return Err(LinkError::Timeout {
                    request: request_name(&request),
                    after: timeout,
                });
            }
            self.fill(deadline - now)?;
        }
    }

    /// Waits up to `timeout` for an unsolicited fault report.
    pub fn wait_fault(&mut self, timeout: Duration) -> Result<Fault, LinkError> {
        match self.wait_unsolicited(timeout)? {
            Response::Fault(f) | Response::Halted { why: f, .. } => Ok(f),
            other => Err(unexpected(other)),
        }
    }

    /// Waits up to `timeout` for an unsolicited frame (`Fault` or `Halted`) and returns it;
    /// replies to requests that arrive meanwhile are counted as out of order.
    pub fn wait_unsolicited(&mut self, timeout: Duration) -> Result<Response, LinkError> {
        let deadline = Instant::now() + timeout;
        loop {
            while let Some(f) = self.inbox.pop_front() {
                if self.record_unsolicited(&f.body) {
                    return Ok(f.body);
                }
                self.out_of_order = self.out_of_order.wrapping_add(1);
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(LinkError::Timeout {
                    request: "fault report",
                    after: timeout,
                });
            }
            self.fill(deadline - now)?;
        }
    }

    /// Records an unsolicited frame; `false` for a reply to a request.
    fn record_unsolicited(&mut self, body: &Response) -> bool {
        match *body {
            Response::Fault(fault) | Response::Halted { why: fault, .. } => {
                self.faults.push(fault);
                true
            }
            _ => false,
        }
    }

    /// Reads what arrives within `wait` into the inbox.
    fn fill(&mut self, wait: Duration) -> Result<(), LinkError> {
        self.port
            .set_timeout(wait.max(Duration::from_millis(1)))
            .map_err(|e| LinkError::Io(e.into()))?;
        let mut chunk = [0u8; 256];
        match self.port.read(&mut chunk) {
            Ok(n) => {
                for &b in chunk.get(..n).unwrap_or(&[]) {
                    if let Some(Ok(f)) = self.decoder.push::<Frame<Response>>(b) {
                        self.inbox.push_back(f);
                    }
                }
                Ok(())
            }
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => Ok(()),
            Err(e) => Err(LinkError::Io(e)),
        }
    }

    /// Writes `bytes` to the line as they are, outside the protocol (tests of how a device
    /// copes with line noise).
    pub fn send_raw(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        self.port.write_all(bytes).map_err(LinkError::Io)
    }

    /// Version handshake.
    pub fn hello(&mut self) -> Result<DeviceInfo, LinkError> {
        self.hello_within(self.timeout)
    }

    fn hello_within(&mut self, timeout: Duration) -> Result<DeviceInfo, LinkError> {
        match self.request_within(
            Request::Hello {
                protocol: PROTOCOL_VERSION,
            },
            timeout,
        )? {
            Response::Hello(info) if info.protocol == PROTOCOL_VERSION => Ok(info),
            Response::Hello(info) => Err(LinkError::VersionMismatch {
                host: PROTOCOL_VERSION,
                device: info.protocol,
            }),
            Response::Error(ErrorCode::VersionMismatch { device }) => {
                Err(LinkError::VersionMismatch {
                    host: PROTOCOL_VERSION,
                    device,
                })
            }
            other => Err(unexpected(other)),
        }
    }

    /// Repeats the handshake until the device answers or `total` has passed: bytes written
    /// before the far end reads the line (QEMU polls an unconnected pty about once a second)
    /// are lost, so a single attempt is not enough right after start.
    pub fn connect(&mut self, total: Duration) -> Result<DeviceInfo, LinkError> {
        let deadline = Instant::now() + total;
        // A leading delimiter ends any partial frame left at the device.
        self.port.write_all(&[0]).map_err(LinkError::Io)?;
        loop {
            match self.hello_within(Duration::from_millis(200)) {
                Err(LinkError::Timeout { .. }) if Instant::now() < deadline => {}
                Err(LinkError::Timeout { .. }) => {
                    return Err(LinkError::Timeout {
                        request: "hello",
                        after: total,
                    })
                }
                other => return other,
            }
        }
    }

    /// Sends the controller method and parameters; the device validates them (refused: old
    /// ones kept).
    pub fn set_params(&mut self, method: Method, p: &Params) -> Result<(), LinkError> {
        // The device checks the parameters before it answers (eq. 29 for WTDR): allow it time.
        let t = self.timeout.max(Duration::from_secs(10));
        expect_ack(self.request_within(Request::SetParams((method, *p).into()), t)?)
    }

    /// The device's active method and parameters.
    pub fn params(&mut self) -> Result<(Method, Params), LinkError> {
        match self.request(Request::GetParams)? {
            Response::Params(p) => Ok(p.into()),
            other => Err(unexpected(other)),
        }
    }

    /// One control step on the device.
    pub fn step(&mut self, s: &Sample) -> Result<Command, LinkError> {
        match self.request(Request::Sample((*s).into()))? {
            Response::Command(c) => Ok(c.into()),
            other => Err(unexpected(other)),
        }
    }

    /// Telemetry, fault state and the device's link counters.
    pub fn status(&mut self) -> Result<DeviceStatus, LinkError> {
        match self.request(Request::GetTelemetry)? {
            Response::Status(s) => Ok(s),
            other => Err(unexpected(other)),
        }
    }

    /// Sets the device watchdog period, ms (within the protocol's `WATCHDOG_MIN_MS..=WATCHDOG_MAX_MS`).
    pub fn set_watchdog(&mut self, period_ms: u16) -> Result<(), LinkError> {
        expect_ack(self.request(Request::SetWatchdog { period_ms })?)
    }

    /// Leaves the safe state and restarts the controller.
    pub fn reset(&mut self) -> Result<(), LinkError> {
        expect_ack(self.request(Request::Reset)?)
    }
}

fn unexpected(r: Response) -> LinkError {
    match r {
        Response::Error(code) => LinkError::Device(code),
        other => LinkError::Unexpected(Box::new(other)),
    }
}

fn expect_ack(r: Response) -> Result<(), LinkError> {
    match r {
        Response::Ack => Ok(()),
        other => Err(unexpected(other)),
    }
}

/// Environment variable naming the firmware ELF.
pub const FIRMWARE_ELF_VAR: &str = "WTDR_FIRMWARE_ELF";

/// Where `cd firmware && cargo build --release` puts the ELF, relative to the repository root.
pub const DEFAULT_FIRMWARE_ELF: &str =
    "firmware/target/thumbv7em-none-eabihf/release/wtdr-firmware";

/// The firmware ELF: `$WTDR_FIRMWARE_ELF`, else the default build location (`firmware/target`,
/// relative to the current directory, then to this source tree), else the same build under
/// `$CARGO_TARGET_DIR` (where `cargo build` inside `firmware/` puts it when that variable is
/// set). When none exists, the first candidate, so the error names where it was looked for.
pub fn firmware_elf() -> PathBuf {
    firmware_elf_in(FIRMWARE_ELF_VAR, "")
}

/// As [`firmware_elf`] for a build in `firmware/target/<sub>` (e.g. `cargo build --release
/// --target-dir target/test-faults`), named by the environment variable `var`.
pub fn firmware_elf_in(var: &str, sub: &str) -> PathBuf {
    if let Some(p) = std::env::var_os(var) {
        return PathBuf::from(p);
    }
    let tail = Path::new("thumbv7em-none-eabihf/release/wtdr-firmware");
    let mut candidates = vec![
        Path::new("firmware/target").join(sub).join(tail),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../firmware/target")
            .join(sub)
            .join(tail),
    ];
    if let Some(dir) = std::env::var_os("CARGO_TARGET_DIR") {
        candidates.push(PathBuf::from(dir).join(sub).join(tail));
    }
    candidates
        .iter()
        .find(|p| p.is_file())
        .unwrap_or(&candidates[0])
        .clone()
}

/// The QEMU machines the firmware has a board module for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Machine {
    /// `mps2-an386` (Cortex-M4F, CMSDK UART0): the default firmware build.
    Mps2An386,
    /// `netduinoplus2` (STM32F405, USART1): the `board-stm32f4` build.
    Netduinoplus2,
}

/// An unknown machine name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownMachine(pub String);

impl fmt::Display for UnknownMachine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown QEMU board `{}`: expected one of {}",
            self.0,
            Machine::ALL.map(Machine::name).join(", ")
        )
    }
}

impl std::error::Error for UnknownMachine {}

impl Machine {
    /// Every machine, the default first.
    pub const ALL: [Machine; 2] = [Machine::Mps2An386, Machine::Netduinoplus2];

    /// QEMU's name of the machine (`-machine NAME`).
    pub fn name(self) -> &'static str {
        match self {
            Machine::Mps2An386 => "mps2-an386",
            Machine::Netduinoplus2 => "netduinoplus2",
        }
    }

    /// The board name the firmware reports in `Hello` on this machine.
    pub fn board_name(self) -> &'static str {
        match self {
            Machine::Mps2An386 => "qemu-mps2-an386",
            Machine::Netduinoplus2 => "stm32f405",
        }
    }

    /// The machine named `name` (QEMU's name).
    pub fn parse(name: &str) -> Result<Machine, UnknownMachine> {
        Machine::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| UnknownMachine(name.to_string()))
    }

    /// The QEMU arguments that select it (`-cpu` only where the machine has a choice).
    pub fn args(self) -> &'static [&'static str] {
        match self {
            Machine::Mps2An386 => &["-machine", "mps2-an386", "-cpu", "cortex-m4"],
            Machine::Netduinoplus2 => &["-machine", "netduinoplus2"],
        }
    }

    /// Environment variable naming this machine's release ELF.
    pub fn elf_var(self) -> &'static str {
        match self {
            Machine::Mps2An386 => FIRMWARE_ELF_VAR,
            Machine::Netduinoplus2 => "WTDR_FIRMWARE_ELF_STM32F4",
        }
    }

    /// The build directory below `firmware/target` (`cargo build-stm32f4` for the STM32F4).
    pub fn target_sub(self) -> &'static str {
        match self {
            Machine::Mps2An386 => "",
            Machine::Netduinoplus2 => "stm32f4",
        }
    }

    /// The command that builds this machine's release ELF.
    pub fn build_command(self) -> &'static str {
        match self {
            Machine::Mps2An386 => "cd firmware && cargo build --release",
            Machine::Netduinoplus2 => "cd firmware && cargo build-stm32f4",
        }
    }

    /// This machine's release ELF (as [`firmware_elf_in`]).
    pub fn firmware_elf(self) -> PathBuf {
        firmware_elf_in(self.elf_var(), self.target_sub())
    }
}

/// Why QEMU could not be started.
#[derive(Debug)]
#[non_exhaustive]
pub enum QemuError {
    /// The firmware ELF does not exist.
    MissingElf(PathBuf),
    /// `qemu-system-arm` is not installed.
    MissingQemu,
    /// Spawning or reading QEMU failed.
    Io(std::io::Error),
    /// QEMU did not report its pty in time (its output so far is attached).
    NoPty {
        /// How long the launcher waited.
        after: Duration,
        /// QEMU's output.
        output: String,
    },
    /// The firmware did not exit within the time given (its output so far is attached).
    NoExit {
        /// How long the launcher waited.
        after: Duration,
        /// QEMU's output.
        output: String,
    },
}

impl fmt::Display for QemuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            QemuError::MissingElf(p) => write!(
                f,
                "firmware ELF {} not found: build it with `cd firmware && cargo build --release` \
                 or set {FIRMWARE_ELF_VAR}",
                p.display()
            ),
            QemuError::MissingQemu => write!(
                f,
                "qemu-system-arm not found: install it (apt-get install qemu-system-arm)"
            ),
            QemuError::Io(e) => write!(f, "QEMU: {e}"),
            QemuError::NoPty { after, output } => write!(
                f,
                "QEMU did not report a pty within {} ms; output: {output}",
                after.as_millis()
            ),
            QemuError::NoExit { after, output } => write!(
                f,
                "the firmware did not exit within {} ms; output: {output}",
                after.as_millis()
            ),
        }
    }
}

impl std::error::Error for QemuError {}

/// Runs `elf` on `machine` under `-icount shift=0` (SysTick then counts instructions,
/// identically on every run) with the UART disconnected, until the firmware exits through
/// semihosting or `timeout` passes (QEMU is then killed), and returns what it printed.
pub fn run_counting(machine: Machine, elf: &Path, timeout: Duration) -> Result<String, QemuError> {
    let (mut child, output) =
        start_qemu(machine, elf, &["-icount", "shift=0"], "none", "null", None)?;
    let end = std::time::Instant::now() + timeout;
    let status = loop {
        if let Some(status) = child.try_wait().map_err(QemuError::Io)? {
            break status;
        }
        if std::time::Instant::now() > end {
            let _ = child.kill();
            let _ = child.wait();
            return Err(QemuError::NoExit {
                after: timeout,
                output: output.lock().map(|s| s.clone()).unwrap_or_default(),
            });
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    // The readers end with QEMU's pipes; give them a moment to hand over the last lines.
    std::thread::sleep(Duration::from_millis(50));
    let text = output.lock().map(|s| s.clone()).unwrap_or_default();
    if status.success() {
        Ok(text)
    } else {
        Err(QemuError::Io(std::io::Error::other(format!(
            "firmware exited with {status}: {text}"
        ))))
    }
}

/// A running `qemu-system-arm` with the firmware, its first UART on a pty.
/// Killed on drop; on Linux also when the thread that spawned it ends or the process dies
/// (parent-death signal), so Ctrl-C or a crash never leaves QEMU behind.
pub struct Qemu {
    child: Child,
    pty: String,
    output: Arc<Mutex<String>>,
}

impl Qemu {
    /// Starts QEMU on `elf` and waits up to `timeout` for the pty line.
    pub fn spawn(elf: &Path, timeout: Duration) -> Result<Qemu, QemuError> {
        Self::spawn_inner(Machine::Mps2An386, elf, timeout, None, &[])
    }

    /// As [`Qemu::spawn`] on `machine`.
    pub fn spawn_on(machine: Machine, elf: &Path, timeout: Duration) -> Result<Qemu, QemuError> {
        Self::spawn_inner(machine, elf, timeout, None, &[])
    }

    /// As [`Qemu::spawn_on`] with `-icount shift=0`: every instruction advances virtual time
    /// by 1 ns, so SysTick counts instructions, identically on every run.
    pub fn spawn_counting(
        machine: Machine,
        elf: &Path,
        timeout: Duration,
    ) -> Result<Qemu, QemuError> {
        Self::spawn_inner(machine, elf, timeout, None, &["-icount", "shift=0"])
    }

    /// As [`Qemu::spawn`], with the QEMU monitor on the Unix socket `monitor` (QEMU listens;
    /// e.g. `pmemsave ADDR SIZE FILE` dumps guest memory).
    pub fn spawn_with_monitor(
        elf: &Path,
        timeout: Duration,
        monitor: &Path,
    ) -> Result<Qemu, QemuError> {
        Self::spawn_inner(Machine::Mps2An386, elf, timeout, Some(monitor), &[])
    }

    fn spawn_inner(
        machine: Machine,
        elf: &Path,
        timeout: Duration,
        monitor: Option<&Path>,
        extra: &[&str],
    ) -> Result<Qemu, QemuError> {
        let monitor = match monitor {
            Some(m) => format!("unix:{},server=on,wait=off", m.display()),
            None => "none".into(),
        };
        let (tx, rx) = mpsc::channel();
        let (child, output) = start_qemu(machine, elf, extra, &monitor, "pty", Some(tx))?;
        let mut qemu = Qemu {
            child,
            pty: String::new(),
            output,
        };
        match rx.recv_timeout(timeout) {
            Ok(pty) => {
                qemu.pty = pty;
                Ok(qemu)
            }
            Err(_) => Err(QemuError::NoPty {
                after: timeout,
                output: qemu.output(),
            }),
        }
    }

    /// QEMU's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The pty QEMU connected UART0 to.
    pub fn pty(&self) -> &str {
        &self.pty
    }

    /// What QEMU printed so far.
    pub fn output(&self) -> String {
        self.output.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Opens the pty and completes the handshake (retrying for up to `connect`).
    pub fn link(
        &self,
        timeout: Duration,
        connect: Duration,
    ) -> Result<(Link, DeviceInfo), LinkError> {
        let mut link = Link::open(&self.pty, timeout)?;
        let info = link.connect(connect)?;
        Ok((link, info))
    }

    /// The exit code if QEMU has ended (the firmware exits through semihosting on a fatal
    /// error).
    pub fn exited(&mut self) -> Option<std::process::ExitStatus> {
        self.child.try_wait().ok().flatten()
    }
}

impl Drop for Qemu {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `qemu-system-arm` on `machine` with the firmware `elf`, the `extra` options, the
/// monitor on `monitor` and UART0 on `serial` (QEMU's `-monitor` and `-serial` values), no
/// display and semihosting on. QEMU's output lines collect in the returned log; the pty line
/// goes to `pty`.
fn start_qemu(
    machine: Machine,
    elf: &Path,
    extra: &[&str],
    monitor: &str,
    serial: &str,
    pty: Option<mpsc::Sender<String>>,
) -> Result<(Child, Arc<Mutex<String>>), QemuError> {
    if !elf.is_file() {
        return Err(QemuError::MissingElf(elf.to_path_buf()));
    }
    let mut cmd = Process::new("qemu-system-arm");
    cmd.args(machine.args())
        .args(extra)
        .args(["-display", "none", "-monitor", monitor])
        .args(["-semihosting-config", "enable=on,target=native"])
        .args(["-serial", serial, "-kernel"])
        .arg(elf)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    kill_with_parent(&mut cmd);
    let mut child = cmd.spawn().map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => QemuError::MissingQemu,
        _ => QemuError::Io(e),
    })?;
    let output = Arc::new(Mutex::new(String::new()));
    if let Some(out) = child.stdout.take() {
        spawn_reader(out, output.clone(), pty);
    }
    if let Some(err) = child.stderr.take() {
        spawn_reader(err, output.clone(), None);
    }
    Ok((child, output))
}

/// Reads lines into `log`; the first `char device redirected to /dev/pts/N` goes to `pty`.
fn spawn_reader(
    stream: impl Read + Send + 'static,
    log: Arc<Mutex<String>>,
    pty: Option<mpsc::Sender<String>>,
) {
    std::thread::spawn(move || {
        let mut pty = pty;
        for line in BufReader::new(stream).lines().map_while(Result::ok) {
            if let Some(tx) = &pty {
                if let Some(path) = parse_pty(&line) {
                    let _ = tx.send(path.to_string());
                    pty = None;
                }
            }
            if let Ok(mut s) = log.lock() {
                s.push_str(&line);
                s.push('\n');
            }
        }
    });
}

/// The path in QEMU's `char device redirected to /dev/pts/N (label serial0)`.
pub fn parse_pty(line: &str) -> Option<&str> {
    let rest = line.split("redirected to ").nth(1)?;
    let path = rest.split_whitespace().next()?;
    path.starts_with("/dev/").then_some(path)
}

#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
fn kill_with_parent(cmd: &mut Process) {
    use std::os::unix::process::CommandExt;
    // SAFETY: prctl is async-signal-safe and touches no memory of the parent.
    unsafe {
        cmd.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            Ok(())
        });
    }
}

#[cfg(not(target_os = "linux"))]
fn kill_with_parent(_cmd: &mut Process) {}

/// Runs `device` on `port` until `stop` is set: the firmware's main loop, on the host (for
/// tests over a pty pair and for exercising a host tool without a board), with the same bounded
/// [`crate::device::Device::pass`]. The clock is the time since the call, in ms.
pub fn serve<C: crate::device::Controller>(
    port: &mut dyn SerialPort,
    device: &mut crate::device::Device<C>,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<(), std::io::Error> {
    use std::sync::atomic::Ordering;
    let start = Instant::now();
    let mut out = [0u8; MAX_FRAME];
    port.set_timeout(Duration::from_millis(1))?;
    let mut bytes = BufferedPort {
        port,
        buf: [0; 256],
        at: 0,
        len: 0,
        error: None,
    };
    while !stop.load(Ordering::Relaxed) {
        let now = u32::try_from(start.elapsed().as_millis()).unwrap_or(u32::MAX);
        device.pass(&mut bytes, now, &mut out);
        if let Some(e) = bytes.error.take() {
            return Err(e);
        }
    }
    Ok(())
}

/// A serial port as the device's byte [`crate::device::Port`]: reads in chunks (waiting at most
/// the port's timeout for one), keeps the first I/O error for the caller.
struct BufferedPort<'a> {
    port: &'a mut dyn SerialPort,
    buf: [u8; 256],
    at: usize,
    len: usize,
    error: Option<std::io::Error>,
}

impl crate::device::Port for BufferedPort<'_> {
    fn read(&mut self) -> Option<u8> {
        if self.at == self.len && self.error.is_none() {
            self.at = 0;
            self.len = match self.port.read(&mut self.buf) {
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => 0,
                Err(e) => {
                    self.error = Some(e);
                    0
                }
            };
        }
        let b = *self.buf.get(self.at).filter(|_| self.at < self.len)?;
        self.at += 1;
        Some(b)
    }

    fn write_all(&mut self, bytes: &[u8]) {
        if self.error.is_none() {
            if let Err(e) = self.port.write_all(bytes) {
                self.error = Some(e);
            }
        }
    }
}
