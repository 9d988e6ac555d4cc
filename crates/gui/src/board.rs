//! Processor-in-the-loop from the app: a thread that owns the serial link (a board's port, the
//! firmware on QEMU, or any port handed in), runs a scene with every control step on the device
//! (the scene's own plant code: [`WallFollow::read`] / [`WallFollow::apply`], [`Wall1dPlant`]'s
//! `read` / `apply`, as `wtdr pil` runs them), and publishes the link's health and the run's rows.
//! A link that fails mid-run (a port that vanishes) stops the run and says why.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use device_sim::wall1d::{Wall1dParams, Wall1dPlant};
use device_sim::wall_follow::{ControlStep, WallFollow, WallFollowParams, COLUMNS};
use firmware_link::frame::Counters;
use firmware_link::host::{firmware_elf, Link, LinkError, Qemu};
use firmware_link::pil::{quantile, Stepper};
use serialport::SerialPort;
use wtdr_core::controller::{Method, Params};

use device_sim::History;

/// Longest wait for one reply.
pub const REPLY_TIMEOUT: Duration = Duration::from_secs(2);
/// Longest wait for the handshake (QEMU reads its pty about once a second).
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);
/// One handshake attempt: the link thread sees a disconnect between attempts.
const CONNECT_ATTEMPT: Duration = Duration::from_millis(200);
/// Round trips kept for the latency quantiles.
const LATENCY_WINDOW: usize = 2000;

/// Where the link is, and what it is doing.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LinkState {
    /// Opening the port and shaking hands.
    Connecting,
    /// Connected to the named board, idle.
    Connected(String),
    /// A processor-in-the-loop run is going.
    Running,
    /// The link is closed; the text says why (a finished run, a stop, or an error).
    Closed(String),
}

/// What the panel shows.
#[derive(Clone, Debug)]
pub struct BoardStatus {
    /// The link's state.
    pub state: LinkState,
    /// Host-side frame counters: sent, received, corrupt, lost, out of order.
    pub counters: Counters,
    /// Median and 99th-percentile round trip (sample out, command back) of the recent steps.
    pub round_trip: Option<(Duration, Duration)>,
    /// Control steps done by the device in the current or last run.
    pub steps: usize,
    /// Simulated time of the run, s.
    pub sim_time: f64,
}

struct Published {
    status: BoardStatus,
    /// The run's recent rows.
    history: History,
    /// Their column names: `wtdr scene wall_follow`'s, or [`WALL1D_COLUMNS`].
    columns: &'static [&'static str],
}

/// The scene a run is of.
pub enum RunOf {
    /// The 1-DOF wall.
    Wall1d(Box<Wall1dParams>),
    /// The two-link brake device.
    WallFollow(Box<WallFollowParams>),
}

enum Order {
    Run(RunOf, f64),
    Close,
}

/// Rows kept of a run.
const HISTORY_ROWS: usize = 20_000;

/// The link thread and what it publishes. Dropping it never waits for the thread: it tells the
/// thread to close, which the thread sees between handshake attempts and between control steps
/// (so within one reply timeout at most), and lets it end on its own.
pub struct Board {
    status: Arc<Mutex<Published>>,
    orders: std::sync::mpsc::Sender<Order>,
    /// Stop the current run (the link stays open).
    stop: Arc<AtomicBool>,
    /// Close the link.
    close: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

fn lock(s: &Mutex<Published>) -> MutexGuard<'_, Published> {
    s.lock().unwrap_or_else(|e| e.into_inner())
}

/// How the link thread gets its port.
pub enum Source {
    /// A serial device path (a board running the firmware).
    Path(String),
    /// The built firmware on QEMU (`qemu-system-arm`).
    Qemu,
    /// A port already open (tests hand in one end of a pty pair).
    Port(Box<dyn SerialPort>),
}

impl Board {
    /// Starts the link thread on `source`; after the handshake it sets the device's watchdog
    /// period to `watchdog_ms` (`None`: the device keeps its own).
    pub fn connect(source: Source, watchdog_ms: Option<u16>) -> Self {
        let status = Arc::new(Mutex::new(Published {
            status: BoardStatus {
                state: LinkState::Connecting,
                counters: Counters::default(),
                round_trip: None,
                steps: 0,
                sim_time: 0.0,
            },
            history: History::new(COLUMNS, 1).expect("a history of one row is valid"),
            columns: COLUMNS,
        }));
        let (orders, rx) = std::sync::mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let close = Arc::new(AtomicBool::new(false));
        let st = Arc::clone(&status);
        let flags = Flags {
            stop: Arc::clone(&stop),
            close: Arc::clone(&close),
        };
        let thread = std::thread::Builder::new()
            .name("wtdr-board".into())
            .spawn(move || {
                let why = serve(source, watchdog_ms, &st, &rx, &flags);
                lock(&st).status.state = LinkState::Closed(why);
            })
            .ok();
        Self {
            status,
            orders,
            stop,
            close,
            thread,
        }
    }

    /// Whether the link thread has ended (after a close, its port and any QEMU are gone).
    pub fn finished(&self) -> bool {
        self.thread.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// A copy of what the thread published.
    pub fn status(&self) -> BoardStatus {
        lock(&self.status).status.clone()
    }

    /// Reads the run's recent rows and their column names (keep it short: the link thread
    /// waits meanwhile).
    pub fn with_history<R>(&self, f: impl FnOnce(&History, &[&str]) -> R) -> R {
        let p = lock(&self.status);
        f(&p.history, p.columns)
    }

    /// Runs `scene` for `duration` seconds with every control step on the device.
    pub fn run(&self, scene: RunOf, duration: f64) {
        self.stop.store(false, Ordering::Relaxed);
        let _ = self.orders.send(Order::Run(scene, duration));
    }

    /// Stops the run after its current step; the link stays open.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Tells the link thread to close the link, without waiting for it ([`Board::finished`]
    /// says when it has).
    pub fn close(&self) {
        self.close.store(true, Ordering::Relaxed);
        self.stop.store(true, Ordering::Relaxed);
        let _ = self.orders.send(Order::Close);
    }
}

impl Drop for Board {
    fn drop(&mut self) {
        self.close();
        // Only a thread that has ended is joined: the UI thread never waits for a reply.
        if let Some(t) = self.thread.take_if(|t| t.is_finished()) {
            let _ = t.join();
        }
    }
}

/// What the link thread is told while it works.
struct Flags {
    /// Stop the run.
    stop: Arc<AtomicBool>,
    /// Close the link.
    close: Arc<AtomicBool>,
}

impl Flags {
    fn closing(&self) -> bool {
        self.close.load(Ordering::Relaxed)
    }
}

/// Why the link thread ended when it was told to.
const CLOSED: &str = "closed";

/// The link thread: connect, then run what is ordered until closed; returns why it closed.
fn serve(
    source: Source,
    watchdog_ms: Option<u16>,
    status: &Mutex<Published>,
    orders: &std::sync::mpsc::Receiver<Order>,
    flags: &Flags,
) -> String {
    // QEMU lives as long as this thread: dropping it kills the emulator.
    let mut _qemu = None;
    let link = match source {
        Source::Path(p) => Link::open(&p, REPLY_TIMEOUT).map_err(|e| e.to_string()),
        Source::Port(port) => Ok(Link::new(port, REPLY_TIMEOUT)),
        Source::Qemu => match Qemu::spawn(&firmware_elf(), CONNECT_TIMEOUT) {
            Ok(q) => {
                let l = Link::open(q.pty(), REPLY_TIMEOUT).map_err(|e| e.to_string());
                _qemu = Some(q);
                l
            }
            Err(e) => Err(e.to_string()),
        },
    };
    if flags.closing() {
        return CLOSED.to_owned();
    }
    let mut link = match link {
        Ok(l) => l,
        Err(e) => return format!("could not open the link: {e}"),
    };
    // The handshake in short attempts, so that a disconnect does not wait for the whole timeout.
    let deadline = Instant::now() + CONNECT_TIMEOUT;
    let info = loop {
        if flags.closing() {
            return CLOSED.to_owned();
        }
        match link.connect(CONNECT_ATTEMPT) {
            Err(LinkError::Timeout { .. }) if Instant::now() < deadline => {}
            Err(LinkError::Timeout { request, .. }) => {
                let e = LinkError::Timeout {
                    request,
                    after: CONNECT_TIMEOUT,
                };
                return format!("no answer to the handshake: {e}");
            }
            Err(e) => return format!("no answer to the handshake: {e}"),
            Ok(info) => break info,
        }
    };
    if let Some(ms) = watchdog_ms {
        if let Err(e) = link.set_watchdog(ms) {
            return format!("the device refused the watchdog period of {ms} ms: {e}");
        }
    }
    lock(status).status.state = LinkState::Connected(info.board_name().to_owned());
    let board = match &lock(status).status.state {
        LinkState::Connected(b) => b.clone(),
        _ => String::new(),
    };
    loop {
        match orders.recv() {
            Ok(Order::Run(p, duration)) => {
                lock(status).status.state = LinkState::Running;
                match pil(&mut link, &p, duration, status, flags) {
                    Ok(()) => {
                        let mut s = lock(status);
                        s.status.counters = link.counters();
                        s.status.state = LinkState::Connected(board.clone());
                    }
                    Err(e) => {
                        lock(status).status.counters = link.counters();
                        return e;
                    }
                }
            }
            Ok(Order::Close) | Err(_) => return CLOSED.to_owned(),
        }
    }
}

/// A scene run in the loop: its plant here, each control step on the device.
trait InLoop {
    /// Names of the row's columns.
    fn columns(&self) -> &'static [&'static str];
    /// Sample period, s.
    fn period(&self) -> f64;
    /// Time of the state the next row describes, s.
    fn time(&self) -> f64;
    /// One sample: read the plant, the device's step (timed: its round trip is returned), apply.
    fn step(&mut self, link: &mut Link, row: &mut [f64]) -> Result<Duration, LinkError>;
}

impl InLoop for WallFollow {
    fn columns(&self) -> &'static [&'static str] {
        COLUMNS
    }
    fn period(&self) -> f64 {
        WallFollow::period(self)
    }
    fn time(&self) -> f64 {
        WallFollow::time(self)
    }
    fn step(&mut self, link: &mut Link, row: &mut [f64]) -> Result<Duration, LinkError> {
        let reading = self.read();
        let t0 = Instant::now();
        let command = link.step(&reading.sample)?;
        let trip = t0.elapsed();
        let (telemetry, two_link) = link.two_link_telemetry()?;
        let control = ControlStep {
            command,
            telemetry,
            two_link,
        };
        self.apply(&reading, &control, row);
        Ok(trip)
    }
}

/// Columns of a `wall1d` run in the loop: the scene's own names for them.
pub const WALL1D_COLUMNS: &[&str] = &["x", "f", "energy"];

/// `wall1d`'s plant (`device-sim`'s, with its hand and encoder) and its sample count.
struct Wall1dInLoop {
    plant: Wall1dPlant,
    period: f64,
    k: u64,
}

impl InLoop for Wall1dInLoop {
    fn columns(&self) -> &'static [&'static str] {
        WALL1D_COLUMNS
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn time(&self) -> f64 {
        self.k as f64 * self.period
    }
    fn step(&mut self, link: &mut Link, row: &mut [f64]) -> Result<Duration, LinkError> {
        let reading = self.plant.read();
        let t0 = Instant::now();
        let command = link.step(&reading.sample)?;
        let trip = t0.elapsed();
        let f = command.output[0] as f64;
        // As the scene's row: the state at the sample, the force held after it, the energy
        // up to the sample.
        for (r, v) in row.iter_mut().zip([reading.x, f, self.plant.energy()]) {
            *r = v;
        }
        self.plant.apply(f);
        self.k += 1;
        Ok(trip)
    }
}

/// The scene of an order at its start, with the controller parameters to send to the device.
fn in_loop(run: &RunOf) -> Result<(Box<dyn InLoop>, Method, Params), String> {
    let refused = |e: wtdr_core::Error| format!("scene refused: {e}");
    Ok(match run {
        RunOf::WallFollow(p) => {
            let scene = WallFollow::new(p).map_err(refused)?;
            let (method, params) = (scene.config().method(), *scene.config().params());
            (Box::new(scene), method, params)
        }
        RunOf::Wall1d(p) => {
            let (plant, method, params) = Wall1dPlant::new(p).map_err(refused)?;
            // Times n·T with T as given, as the scene's own time column.
            let period = device_sim::table::f32_decimal(params.period);
            let scene = Wall1dInLoop {
                plant,
                period,
                k: 0,
            };
            (Box::new(scene), method, params)
        }
    })
}

/// One run, published as it goes; an error ends the link (the text says after how many steps).
fn pil(
    link: &mut Link,
    run: &RunOf,
    duration: f64,
    status: &Mutex<Published>,
    flags: &Flags,
) -> Result<(), String> {
    let (mut scene, method, params) = in_loop(run)?;
    link.set_params(method, &params)
        .map_err(|e| format!("the device refused the parameters: {e}"))?;
    let steps = device_sim::scene::steps_for(duration, scene.period());
    let columns = scene.columns();
    {
        let mut s = lock(status);
        s.history = History::new(columns, HISTORY_ROWS).map_err(|e| e.to_string())?;
        s.columns = columns;
        s.status.steps = 0;
        s.status.sim_time = 0.0;
        s.status.round_trip = None;
    }
    let mut row = vec![0.0; columns.len()];
    let mut trips: Vec<Duration> = Vec::with_capacity(LATENCY_WINDOW);
    let mut pending: Vec<(f64, Vec<f64>)> = Vec::new();
    for k in 0..steps {
        if flags.stop.load(Ordering::Relaxed) || flags.closing() {
            return Ok(());
        }
        let t = scene.time();
        let trip = scene
            .step(link, &mut row)
            .map_err(|e| format!("link lost after {k} steps: {e}"))?;
        if trips.len() == LATENCY_WINDOW {
            trips.remove(0);
        }
        trips.push(trip);
        pending.push((t, row.clone()));
        if pending.len() >= 20 || k + 1 == steps {
            let mut s = lock(status);
            for (t, r) in pending.drain(..) {
                s.history.push(t, &r);
            }
            s.status.steps = k + 1;
            s.status.sim_time = scene.time();
            s.status.counters = link.counters();
            s.status.round_trip = Some((quantile(&trips, 0.5), quantile(&trips, 0.99)));
        }
    }
    Ok(())
}
