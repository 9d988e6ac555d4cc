//! The board panel: connect to a serial port or start the built firmware on QEMU, run the
//! two-link scene processor-in-the-loop, and watch the link's health.

use egui::Ui;
use egui_plot::{Legend, Line, Plot};
use firmware_link::wire::WATCHDOG_MAX_MS;

use crate::board::{Board, LinkState, RunOf, Source};
use crate::session::SceneKind;
use crate::shared::Shared;

/// Button labels.
pub mod buttons {
    /// Open the serial port typed in the field.
    pub const CONNECT: &str = "Connect port";
    /// List the serial ports of the machine again.
    pub const REFRESH: &str = "Refresh ports";
    /// Start QEMU with the firmware.
    pub const QEMU: &str = "Start QEMU";
    /// Close the link.
    pub const DISCONNECT: &str = "Disconnect";
    /// Start a processor-in-the-loop run.
    pub const RUN: &str = "Run on the board";
    /// Stop the run.
    pub const STOP: &str = "Stop run";
}

/// Label of the switch to the longest device watchdog period.
pub const WATCHDOG: &str = "longest device watchdog (1 s), for a loaded host";

/// Label of the list of the machine's serial ports.
pub const LISTED: &str = "listed ports";

/// The board panel.
pub struct BoardPanel {
    /// Serial port path (typed, or picked from [`BoardPanel::ports`]).
    pub port: String,
    /// The machine's serial ports, as `serialport` listed them at the last refresh (a pty is
    /// not among them: type its path).
    pub ports: Vec<String>,
    /// Length of a run, s.
    pub duration: f64,
    /// The device's watchdog period set at connect, ms (`None`: the device keeps its own).
    pub watchdog_ms: Option<u16>,
    board: Option<Board>,
    /// Links told to close whose threads have not ended yet (kept until they have).
    closing: Vec<Board>,
}

impl Default for BoardPanel {
    fn default() -> Self {
        Self {
            port: "/dev/ttyACM0".to_owned(),
            ports: Vec::new(),
            duration: 3.0,
            watchdog_ms: None,
            board: None,
            closing: Vec::new(),
        }
    }
}

impl BoardPanel {
    /// Starts the link on `source` (tests hand in one end of a pty pair).
    pub fn connect(&mut self, source: Source) {
        self.disconnect();
        self.board = Some(Board::connect(source, self.watchdog_ms));
    }

    /// Lists the machine's serial ports again (on the button, not every frame: it reads sysfs or
    /// the registry); a failure is said on the message line.
    pub fn refresh_ports(&mut self, shared: &mut Shared) {
        match serialport::available_ports() {
            Ok(ports) => {
                self.ports = ports.into_iter().map(|p| p.port_name).collect();
                shared.notify(format!("{} serial ports found", self.ports.len()));
            }
            Err(e) => shared.refuse(format!("could not list the serial ports: {e}")),
        }
    }

    /// Closes the link without waiting for its thread.
    pub fn disconnect(&mut self) {
        if let Some(b) = self.board.take() {
            b.close();
            self.closing.push(b);
        }
    }

    /// How many closed links still have a thread winding down (a reply or QEMU's start it
    /// waits for); none once each has ended, its port closed and its QEMU gone.
    pub fn closing(&mut self) -> usize {
        self.closing.retain(|b| !b.finished());
        self.closing.len()
    }

    /// The link, if one was started.
    pub fn board(&self) -> Option<&Board> {
        self.board.as_ref()
    }

    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut Ui, shared: &mut Shared) {
        self.closing();
        ui.heading("Board: processor-in-the-loop");
        ui.label(
            "The plant runs here; every control step runs on the device: a board with the \
             firmware on a serial port, or the firmware on QEMU (build it with \
             `cd firmware && cargo build --release`).",
        );
        let status = self.board.as_ref().map(Board::status);
        let open = status
            .as_ref()
            .is_some_and(|s| !matches!(s.state, LinkState::Closed(_)));
        ui.horizontal(|ui| {
            let label = ui.label("serial port");
            ui.add_enabled(
                !open,
                egui::TextEdit::singleline(&mut self.port).desired_width(160.0),
            )
            .labelled_by(label.id);
            ui.add_enabled_ui(!open, |ui| {
                egui::ComboBox::from_label(LISTED)
                    .selected_text("pick")
                    .show_ui(ui, |ui| {
                        if self.ports.is_empty() {
                            ui.label("no ports listed: Refresh ports");
                        }
                        for p in &self.ports {
                            ui.selectable_value(&mut self.port, p.clone(), p);
                        }
                    });
            });
            if ui
                .add_enabled(!open, egui::Button::new(buttons::REFRESH))
                .clicked()
            {
                self.refresh_ports(shared);
            }
            if ui
                .add_enabled(!open, egui::Button::new(buttons::CONNECT))
                .clicked()
            {
                self.connect(Source::Path(self.port.clone()));
            }
            if ui
                .add_enabled(!open, egui::Button::new(buttons::QEMU))
                .clicked()
            {
                self.connect(Source::Qemu);
            }
            if ui
                .add_enabled(open, egui::Button::new(buttons::DISCONNECT))
                .clicked()
            {
                self.disconnect();
            }
        });
        let mut longest = self.watchdog_ms.is_some();
        ui.add_enabled_ui(!open, |ui| {
            ui.checkbox(&mut longest, WATCHDOG)
                .on_hover_text("set at connect; otherwise the device keeps its own period");
        });
        self.watchdog_ms = longest.then_some(WATCHDOG_MAX_MS);
        let Some(status) = status else {
            return;
        };
        if open {
            ui.ctx().request_repaint_after(crate::shared::FRAME);
        }
        let state = match &status.state {
            LinkState::Connecting => "connecting…".to_owned(),
            LinkState::Connected(b) => format!("connected to '{b}'"),
            LinkState::Running => "running".to_owned(),
            LinkState::Closed(why) => format!("link closed: {why}"),
        };
        let closed = matches!(status.state, LinkState::Closed(_));
        if closed {
            ui.colored_label(ui.visuals().error_fg_color, state);
        } else {
            ui.label(state);
        }
        let c = status.counters;
        ui.label(format!(
            "frames: {} sent, {} received · {} corrupt · {} lost · {} out of order",
            c.sent, c.received, c.corrupt, c.lost, c.out_of_order
        ));
        if let Some((p50, p99)) = status.round_trip {
            ui.label(format!(
                "round trip: median {:.3} ms, 99 % {:.3} ms",
                p50.as_secs_f64() * 1e3,
                p99.as_secs_f64() * 1e3
            ));
        }
        ui.label(format!(
            "{} control steps on the device, t = {:.3} s",
            status.steps, status.sim_time
        ));
        let running = status.state == LinkState::Running;
        let connected = matches!(status.state, LinkState::Connected(_));
        ui.horizontal(|ui| {
            ui.add(
                egui::Slider::new(&mut self.duration, 0.01..=60.0)
                    .logarithmic(true)
                    .suffix(" s")
                    .text("run length"),
            );
            if ui
                .add_enabled(connected, egui::Button::new(buttons::RUN))
                .clicked()
            {
                let (p, method) = {
                    let s = shared.session();
                    (*s.params(), s.methods()[0])
                };
                let scene = match p.kind {
                    SceneKind::WallFollow => RunOf::WallFollow(Box::new(p.wall_follow_for(method))),
                    SceneKind::Wall1d => RunOf::Wall1d(Box::new(p.wall1d_for(method))),
                };
                if let Some(b) = &self.board {
                    b.run(scene, self.duration);
                }
            }
            if ui
                .add_enabled(running, egui::Button::new(buttons::STOP))
                .clicked()
            {
                if let Some(b) = &self.board {
                    b.stop();
                }
            }
        });
        if let Some(board) = &self.board {
            // Penetration (wall_follow) or position (wall1d, wall at x = 0), and the force.
            let (pos, force) = board.with_history(|h, cols| {
                let col = |name: &str| cols.iter().position(|c| *c == name);
                let mm = |c: Option<usize>| -> Vec<[f64; 2]> {
                    c.map(|c| {
                        h.points(c, 0, 2000)
                            .into_iter()
                            .map(|[t, y]| [t, y * 1e3])
                            .collect()
                    })
                    .unwrap_or_default()
                };
                let pos = mm(col("penetration").or(col("x")));
                let force = col("f").map(|c| h.points(c, 0, 2000)).unwrap_or_default();
                (pos, force)
            });
            Plot::new("board run")
                .legend(Legend::default())
                .x_axis_label("t (s)")
                .y_axis_label("penetration (mm), force (N)")
                .show(ui, |plot| {
                    plot.line(Line::new("penetration (mm)", pos));
                    plot.line(Line::new("f_d (N)", force));
                });
        }
    }
}
