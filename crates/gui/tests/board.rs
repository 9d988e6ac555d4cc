//! The board panel against the firmware's request handler on the host (`firmware_link::host::
//! serve` over a pty pair: the very loop the firmware runs): a processor-in-the-loop run of the
//! two-link scene, and a port that vanishes mid-run.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use device_sim::wall_follow::{WallFollow, COLUMNS};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use firmware_link::device::{board_name, Device};
use firmware_link::host::serve;
use firmware_link::wire::{DeviceInfo, PROTOCOL_VERSION};
use serialport::TTYPort;
use wtdr_core::controller::{Config, Method, Params};
use wtdr_gui::app::Tab;
use wtdr_gui::board::{LinkState, Source};
use wtdr_gui::panels::board::buttons;
use wtdr_gui::App;

fn harness() -> Harness<'static, App> {
    Harness::builder()
        .with_size([1280.0, 900.0])
        .build_ui_state(|ui, app: &mut App| app.show(ui), App::headless())
}

/// The firmware's loop on one end of a pty pair; the other end goes to the app.
fn device() -> (TTYPort, Arc<AtomicBool>, std::thread::JoinHandle<()>) {
    let (host, mut dev) = TTYPort::pair().expect("pty pair");
    let stop = Arc::new(AtomicBool::new(false));
    let s = Arc::clone(&stop);
    let thread = std::thread::spawn(move || {
        let info = DeviceInfo {
            protocol: PROTOCOL_VERSION,
            firmware: [0, 1, 0],
            board: board_name("pty"),
            // The longest period: these tests are about the data, and a host starved of CPU
            // by other work would otherwise trip the watchdog (its own tests are elsewhere).
            watchdog_ms: firmware_link::wire::WATCHDOG_MAX_MS,
            delay_capacity: wtdr_core::controller::MAX_DELAY_SAMPLES as u32,
        };
        let mut device = Device::new(Config::new(Method::Wtdr, &Params::default()).unwrap(), info);
        // The port closes when this thread ends: that is how the port vanishes.
        let _ = serve(&mut dev, &mut device, &s);
    });
    (host, stop, thread)
}

fn wait(h: &mut Harness<'static, App>, what: &str, done: impl Fn(&App) -> bool) {
    let deadline = Instant::now() + Duration::from_secs(30);
    while !done(h.state()) {
        assert!(
            Instant::now() < deadline,
            "timed out waiting until {what}: {:?}",
            h.state()
                .board
                .board()
                .map(|b| (b.status().state, b.status().steps))
        );
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    h.step();
}

fn state(app: &App) -> LinkState {
    app.board.board().expect("a link").status().state
}

type DeviceLoop = (Arc<AtomicBool>, std::thread::JoinHandle<()>);

/// The app on the board tab, after picking `scene` (if any), connected to the firmware's loop.
fn connected(scene: Option<&str>) -> (Harness<'static, App>, DeviceLoop) {
    let (port, stop, thread) = device();
    let mut h = harness();
    h.state_mut().tab = Tab::Board;
    h.run();
    if let Some(scene) = scene {
        h.get_by_label(scene).click();
        h.run();
    }
    h.state_mut().board.connect(Source::Port(Box::new(port)));
    wait(&mut h, "connected", |a| {
        matches!(state(a), LinkState::Connected(_))
    });
    (h, (stop, thread))
}

/// Runs `steps` samples in the loop over a link that must lose nothing; the rows the app
/// recorded and the names of their columns after `t`.
fn run_in_the_loop(h: &mut Harness<'static, App>, steps: usize) -> (Vec<Vec<f64>>, Vec<String>) {
    let period = h.state().shared.session().period();
    h.state_mut().board.duration = steps as f64 * period;
    // From here: the handshake's unanswered attempts (a slow emulator) count as lost before.
    let b = h.state().board.board().unwrap().status().counters;
    h.get_by_label(buttons::RUN).click();
    wait(h, "the run is done", |a| {
        let s = a.board.board().unwrap().status();
        s.steps == steps && matches!(s.state, LinkState::Connected(_))
    });
    let c = h.state().board.board().unwrap().status().counters;
    assert_eq!(
        (c.corrupt, c.lost, c.out_of_order),
        (b.corrupt, b.lost, b.out_of_order),
        "{b:?} before the run, {c:?} after"
    );
    assert_eq!(
        c.sent - b.sent,
        c.received - b.received,
        "every request of the run has its reply: {b:?} before, {c:?} after"
    );
    let (rows, cols): (Vec<Vec<f64>>, Vec<String>) =
        h.state().board.board().unwrap().with_history(|hist, cols| {
            (
                (0..hist.len())
                    .map(|k| hist.row(k).unwrap().to_vec())
                    .collect(),
                cols.iter().map(|c| c.to_string()).collect(),
            )
        });
    assert_eq!(rows.len(), steps);
    (rows, cols)
}

/// Stops the device's loop once the app is gone.
fn disconnect(h: Harness<'static, App>, (stop, thread): DeviceLoop) {
    stop.store(true, Ordering::Relaxed);
    drop(h);
    thread.join().unwrap();
}

/// The device runs the same `wtdr-core` step in `f32` as the scene's own controller, so the
/// run on the device is the local run bit for bit, over a link that lost nothing.
#[test]
fn the_two_link_scene_runs_in_the_loop_bit_identical_over_a_clean_link() {
    let (mut h, device) = connected(Some("wall_follow"));
    let steps = 40;
    let (rows, _) = run_in_the_loop(&mut h, steps);
    // The local run of the same scene and method.
    let p = {
        let s = h.state().shared.session();
        s.params().wall_follow_for(s.methods()[0])
    };
    let mut local = WallFollow::new(&p).unwrap();
    let mut row = vec![0.0; COLUMNS.len()];
    for (k, got) in rows.iter().enumerate() {
        let t = local.time();
        local.step(&mut row);
        assert_eq!(got[0], t);
        for (i, (a, b)) in got[1..].iter().zip(&row).enumerate() {
            assert!(
                a == b || (a.is_nan() && b.is_nan()),
                "step {k}, {}: {a} vs {b}",
                COLUMNS[i]
            );
        }
    }
    assert!(h.query_by_label_contains("0 lost").is_some());
    disconnect(h, device);
}

#[test]
fn a_port_that_vanishes_mid_run_stops_the_run_cleanly() {
    let (mut h, (stop, thread)) = connected(Some("wall_follow"));
    h.state_mut().board.duration = 30.0;
    h.get_by_label(buttons::RUN).click();
    wait(&mut h, "some steps ran", |a| {
        a.board.board().unwrap().status().steps >= 20
    });
    stop.store(true, Ordering::Relaxed);
    thread.join().unwrap();
    wait(&mut h, "the link closed", |a| {
        matches!(state(a), LinkState::Closed(_))
    });
    let LinkState::Closed(why) = state(h.state()) else {
        unreachable!()
    };
    assert!(why.contains("link lost after"), "{why}");
    assert!(h.query_by_label_contains("link closed").is_some());
    // The app goes on.
    h.get_by_label(wtdr_gui::panels::controls::buttons::STEP)
        .click();
    h.run();
    assert!(h.state().shared.session().time() > 0.0);
}

/// `wall1d` in the loop: the device's steps give the local scene's position, force and energy
/// bit for bit.
#[test]
fn the_wall1d_scene_runs_in_the_loop_bit_identical() {
    let (mut h, device) = connected(None);
    let (rows, cols) = run_in_the_loop(&mut h, 300);
    let p = {
        let s = h.state().shared.session();
        s.params().wall1d_for(s.methods()[0])
    };
    let mut local = device_sim::wall1d::Wall1d::new(&p).unwrap();
    let mut row = vec![0.0; device_sim::wall1d::COLUMNS.len()];
    let at = |name: &str| {
        device_sim::wall1d::COLUMNS
            .iter()
            .position(|c| *c == name)
            .unwrap()
    };
    for got in &rows {
        let t = device_sim::Scene::time(&local);
        device_sim::Scene::step(&mut local, &mut row);
        assert_eq!(got[0], t);
        for (i, name) in cols.iter().enumerate() {
            assert_eq!(got[i + 1], row[at(name)], "t = {t}: {name}");
        }
    }
    disconnect(h, device);
}

/// "Start QEMU" runs the built firmware on an emulated Cortex-M4F and the scene in the loop
/// through it: the same handshake, the same counters, nothing lost. Needs `qemu-system-arm` and
/// the firmware ELF (`.ci/firmware.sh` builds it before `cargo test` in `scripts/test-all`); a
/// missing one fails the test with what to install or build, as the QEMU tests of the workspace
/// do (`cargo test -- --skip qemu` leaves them out).
#[test]
fn start_qemu_runs_the_scene_on_the_emulated_board() {
    let skip = "(the QEMU tests need it; `cargo test -- --skip qemu` leaves them out)";
    // The ELF the app starts: the default build, for the machine QEMU is started as.
    let machine = firmware_link::host::Machine::Mps2An386;
    let elf = firmware_link::host::firmware_elf();
    assert_eq!(elf, machine.firmware_elf());
    assert!(
        elf.is_file(),
        "firmware ELF {} not found: `{}` (or `.ci/firmware.sh`), or set {} {skip}",
        elf.display(),
        machine.build_command(),
        machine.elf_var()
    );
    let mut h = harness();
    h.state_mut().tab = Tab::Board;
    h.run();
    // The longest watchdog period keeps a host descheduled by a loaded machine from tripping
    // it, as in the workspace's QEMU tests (its timing has tests of its own).
    h.get_by_label(wtdr_gui::panels::board::WATCHDOG).click();
    h.run();
    assert_eq!(
        h.state().board.watchdog_ms,
        Some(firmware_link::wire::WATCHDOG_MAX_MS)
    );
    h.get_by_label(buttons::QEMU).click();
    h.run();
    wait(&mut h, "QEMU answers the handshake", |a| {
        let s = state(a);
        if let LinkState::Closed(why) = &s {
            panic!("{why} {skip}");
        }
        matches!(s, LinkState::Connected(_))
    });
    let LinkState::Connected(name) = state(h.state()) else {
        unreachable!()
    };
    assert_eq!(name, machine.board_name());
    let (rows, _) = run_in_the_loop(&mut h, 20);
    assert_eq!(rows.len(), 20);
    // Disconnect ends the link thread, and QEMU with it.
    h.get_by_label(buttons::DISCONNECT).click();
    h.step();
    let t0 = Instant::now();
    while h.state_mut().board.closing() > 0 {
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "QEMU's link never closed"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// A serial port whose reads hang (a USB adapter stuck in its driver): every read returns
/// only after [`HANG`]; writes go nowhere.
struct HungPort;

/// How long each read of [`HungPort`] hangs.
const HANG: Duration = Duration::from_secs(3);

impl std::io::Read for HungPort {
    fn read(&mut self, _: &mut [u8]) -> std::io::Result<usize> {
        std::thread::sleep(HANG);
        Err(std::io::ErrorKind::TimedOut.into())
    }
}

impl std::io::Write for HungPort {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl serialport::SerialPort for HungPort {
    fn name(&self) -> Option<String> {
        Some("hung".into())
    }
    fn baud_rate(&self) -> serialport::Result<u32> {
        Ok(115_200)
    }
    fn data_bits(&self) -> serialport::Result<serialport::DataBits> {
        Ok(serialport::DataBits::Eight)
    }
    fn flow_control(&self) -> serialport::Result<serialport::FlowControl> {
        Ok(serialport::FlowControl::None)
    }
    fn parity(&self) -> serialport::Result<serialport::Parity> {
        Ok(serialport::Parity::None)
    }
    fn stop_bits(&self) -> serialport::Result<serialport::StopBits> {
        Ok(serialport::StopBits::One)
    }
    fn timeout(&self) -> Duration {
        HANG
    }
    fn set_baud_rate(&mut self, _: u32) -> serialport::Result<()> {
        Ok(())
    }
    fn set_data_bits(&mut self, _: serialport::DataBits) -> serialport::Result<()> {
        Ok(())
    }
    fn set_flow_control(&mut self, _: serialport::FlowControl) -> serialport::Result<()> {
        Ok(())
    }
    fn set_parity(&mut self, _: serialport::Parity) -> serialport::Result<()> {
        Ok(())
    }
    fn set_stop_bits(&mut self, _: serialport::StopBits) -> serialport::Result<()> {
        Ok(())
    }
    fn set_timeout(&mut self, _: Duration) -> serialport::Result<()> {
        Ok(())
    }
    fn write_request_to_send(&mut self, _: bool) -> serialport::Result<()> {
        Ok(())
    }
    fn write_data_terminal_ready(&mut self, _: bool) -> serialport::Result<()> {
        Ok(())
    }
    fn read_clear_to_send(&mut self) -> serialport::Result<bool> {
        Ok(true)
    }
    fn read_data_set_ready(&mut self) -> serialport::Result<bool> {
        Ok(true)
    }
    fn read_ring_indicator(&mut self) -> serialport::Result<bool> {
        Ok(false)
    }
    fn read_carrier_detect(&mut self) -> serialport::Result<bool> {
        Ok(true)
    }
    fn bytes_to_read(&self) -> serialport::Result<u32> {
        Ok(0)
    }
    fn bytes_to_write(&self) -> serialport::Result<u32> {
        Ok(0)
    }
    fn clear(&self, _: serialport::ClearBuffer) -> serialport::Result<()> {
        Ok(())
    }
    fn try_clone(&self) -> serialport::Result<Box<dyn serialport::SerialPort>> {
        Ok(Box::new(HungPort))
    }
    fn set_break(&self) -> serialport::Result<()> {
        Ok(())
    }
    fn clear_break(&self) -> serialport::Result<()> {
        Ok(())
    }
}

/// The app on the board tab, connecting to `port`, `settle` after the link thread started.
fn connecting(port: Box<dyn serialport::SerialPort>, settle: Duration) -> Harness<'static, App> {
    let mut h = harness();
    h.state_mut().tab = Tab::Board;
    h.run();
    h.state_mut().board.connect(Source::Port(port));
    std::thread::sleep(settle);
    h.step();
    assert_eq!(state(h.state()), LinkState::Connecting);
    h
}

/// Clicks Disconnect; how long the frame that handles the click took.
fn disconnect_frame(h: &mut Harness<'static, App>) -> Duration {
    h.get_by_label(buttons::DISCONNECT).click();
    let t0 = Instant::now();
    h.step();
    let frame = t0.elapsed();
    assert!(h.state().board.board().is_none(), "the link is gone");
    frame
}

/// Disconnect while the link thread is stuck in a read of a port that hangs for 3 s: the frame
/// that handles the click does not wait for the thread (a wait would last until the read
/// returns); the thread ends on its own once the read does.
#[test]
fn disconnect_does_not_wait_for_a_link_thread_stuck_in_a_read() {
    let mut h = connecting(Box::new(HungPort), Duration::from_millis(200));
    let frame = disconnect_frame(&mut h);
    assert!(
        frame < HANG / 3,
        "the frame took {frame:?}: it waited for the read"
    );
    let t0 = Instant::now();
    while h.state_mut().board.closing() > 0 {
        assert!(t0.elapsed() < 3 * HANG, "the link thread never ended");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Disconnect while the handshake goes unanswered (a pty whose other end nobody reads): the
/// link thread sees the disconnect between its handshake attempts and ends long before the
/// handshake's own timeout, `CONNECT_TIMEOUT`, would have ended it.
#[test]
fn disconnect_during_an_unanswered_handshake_ends_the_link_thread_before_the_timeout() {
    let (host, _silent) = TTYPort::pair().expect("pty pair");
    let mut h = connecting(Box::new(host), Duration::from_millis(300));
    let t0 = Instant::now();
    disconnect_frame(&mut h);
    while h.state_mut().board.closing() > 0 {
        assert!(
            t0.elapsed() < wtdr_gui::board::CONNECT_TIMEOUT / 2,
            "the link thread waited for the handshake's timeout"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The port list: Refresh ports lists what `serialport` finds on this machine; picking an
/// entry of the list puts it into the port field, which stays free text (a pty's path is typed).
#[test]
fn a_listed_port_picked_goes_into_the_port_field() {
    let mut h = harness();
    h.state_mut().tab = Tab::Board;
    h.run();
    h.get_by_label(buttons::REFRESH).click();
    h.run();
    let found: Vec<String> = serialport::available_ports()
        .map(|p| p.into_iter().map(|p| p.port_name).collect())
        .unwrap_or_default();
    assert_eq!(h.state().board.ports, found);
    // Two ports as a machine with two adapters would list them.
    h.state_mut().board.ports = vec!["/dev/ttyUSB0".into(), "/dev/ttyUSB1".into()];
    h.get_by_label(wtdr_gui::panels::board::LISTED).click();
    h.run();
    h.get_by_label("/dev/ttyUSB1").click();
    h.run();
    assert_eq!(h.state().board.port, "/dev/ttyUSB1");
    assert_eq!(
        h.get_by_label("serial port").value().as_deref(),
        Some("/dev/ttyUSB1")
    );
}
