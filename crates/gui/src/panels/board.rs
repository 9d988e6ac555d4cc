//! The board panel: connect to a serial port or start the built firmware on QEMU, run the
//! two-link scene processor-in-the-loop, and watch the link's health.

use egui::Ui;
use egui_plot::{Legend, Line, Plot};

use crate::board::{Board, LinkState, Source};
use crate::session::SceneKind;
use crate::shared::Shared;

/// Button labels.
pub mod buttons {
    /// Open the serial port typed in the field.
    pub const CONNECT: &str = "Connect port";
    /// Start QEMU with the firmware.
    pub const QEMU: &str = "Start QEMU";
    /// Close the link.
    pub const DISCONNECT: &str = "Disconnect";
    /// Start a processor-in-the-loop run.
    pub const RUN: &str = "Run on the board";
    /// Stop the run.
    pub const STOP: &str = "Stop run";
}

/// The board panel.
pub struct BoardPanel {
    /// Serial port path.
    pub port: String,
    /// Length of a run, s.
    pub duration: f64,
    board: Option<Board>,
}

impl Default for BoardPanel {
    fn default() -> Self {
        Self {
            port: "/dev/ttyACM0".to_owned(),
            duration: 3.0,
            board: None,
        }
    }
}

impl BoardPanel {
    /// Starts the link on `source` (tests hand in one end of a pty pair).
    pub fn connect(&mut self, source: Source) {
        self.board = Some(Board::connect(source));
    }

    /// The link, if one was started.
    pub fn board(&self) -> Option<&Board> {
        self.board.as_ref()
    }

    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut Ui, shared: &mut Shared) {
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
                self.board = None;
            }
        });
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
                let p = *shared.session().params();
                if p.kind == SceneKind::WallFollow {
                    let method = shared.session().methods()[0];
                    if let Some(b) = &self.board {
                        b.run(p.wall_follow_for(method), self.duration);
                    }
                } else {
                    shared.refuse(
                        "the board runs the two-link scene from the app: pick wall_follow \
                         (for wall1d: `wtdr pil --scene wall1d --qemu`)",
                    );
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
        let col = |name: &str| {
            device_sim::wall_follow::COLUMNS
                .iter()
                .position(|c| *c == name)
        };
        if let (Some(pen), Some(f), Some(board)) = (col("penetration"), col("f"), &self.board) {
            let (mm, force) = board.with_history(|h| {
                let mm: Vec<[f64; 2]> = h
                    .points(pen, 0, 2000)
                    .into_iter()
                    .map(|[t, y]| [t, y * 1e3])
                    .collect();
                (mm, h.points(f, 0, 2000))
            });
            Plot::new("board run")
                .legend(Legend::default())
                .x_axis_label("t (s)")
                .y_axis_label("penetration (mm), force (N)")
                .show(ui, |plot| {
                    plot.line(Line::new("penetration (mm)", mm));
                    plot.line(Line::new("f_d (N)", force));
                });
        }
    }
}
