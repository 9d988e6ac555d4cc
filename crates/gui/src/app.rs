//! The app: the panels side by side, the keyboard shortcuts, the export buttons, and (with the
//! inline driver) the per-frame advance of the session.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use egui::{Key, Ui};

use crate::driver::{advance_within, WORK_BUDGET};
use crate::export;
#[cfg(not(target_arch = "wasm32"))]
use crate::panels::board::BoardPanel;
use crate::panels::controls::ControlsPanel;
use crate::panels::map::MapPanel;
use crate::panels::plots::PlotsPanel;
use crate::panels::top_view::TopView;
use crate::session::SceneKind;
use crate::shared::{Shared, FRAME};

/// The central view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tab {
    /// Plots, and the top view for the two-link scene.
    Live,
    /// The stability map.
    Map,
    /// The board (processor-in-the-loop).
    Board,
}

/// The whole app.
pub struct App {
    /// What the panels share.
    pub shared: Shared,
    /// Scene, method, commands and parameters.
    pub controls: ControlsPanel,
    /// The live plots.
    pub plots: PlotsPanel,
    /// The two-link top view.
    pub top_view: TopView,
    /// The stability map.
    pub map: MapPanel,
    /// The board panel.
    #[cfg(not(target_arch = "wasm32"))]
    pub board: BoardPanel,
    /// The central view shown.
    pub tab: Tab,
    /// Where exports go.
    pub export_dir: PathBuf,
    screenshot_note: Arc<Mutex<Option<String>>>,
    autoshot: Option<AutoShot>,
}

/// Where the outcome of a self-screenshot lands: `None` until the PNG is written or failed.
pub type ShotResult = Arc<Mutex<Option<Result<(), String>>>>;

/// A screenshot the app takes of itself after a while, then closes (for scripts and tests
/// under Xvfb).
struct AutoShot {
    path: PathBuf,
    at: std::time::Instant,
    requested: bool,
    done: ShotResult,
}

impl App {
    /// The app over `shared`.
    pub fn new(shared: Shared) -> Self {
        Self {
            shared,
            controls: ControlsPanel::default(),
            plots: PlotsPanel::default(),
            top_view: TopView::default(),
            map: MapPanel::default(),
            #[cfg(not(target_arch = "wasm32"))]
            board: BoardPanel::default(),
            tab: Tab::Live,
            export_dir: PathBuf::from("."),
            screenshot_note: Arc::new(Mutex::new(None)),
            autoshot: None,
        }
    }

    /// Makes the app write a screenshot of its window to `path` as PNG `after` the first frame,
    /// then close; [`App::autoshot_result`] tells how it went.
    pub fn screenshot_and_close(&mut self, path: PathBuf, after: std::time::Duration) {
        self.autoshot = Some(AutoShot {
            path,
            at: std::time::Instant::now() + after,
            requested: false,
            done: Arc::new(Mutex::new(None)),
        });
    }

    /// The outcome of [`App::screenshot_and_close`], shared with the caller.
    pub fn autoshot_result(&self) -> Option<ShotResult> {
        self.autoshot.as_ref().map(|a| Arc::clone(&a.done))
    }

    fn autoshot(&mut self, ui: &Ui) {
        let Some(shot) = &mut self.autoshot else {
            return;
        };
        let finished = shot
            .done
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .is_some();
        if finished {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        } else if !shot.requested && std::time::Instant::now() >= shot.at {
            shot.requested = true;
            let (path, done, ctx) = (shot.path.clone(), Arc::clone(&shot.done), ui.ctx().clone());
            ui.ctx().request_screenshot(move |image| {
                let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
                let r = export::write_png(&path, image.size, &bytes)
                    .map_err(|e| format!("{}: {e}", path.display()));
                *done.lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                ctx.request_repaint();
            });
        }
        ui.ctx().request_repaint_after(FRAME);
    }

    /// The app with the inline driver: each frame advances the session by the frame's time
    /// step, so headless tests are deterministic.
    pub fn headless() -> Self {
        Self::new(Shared::inline())
    }

    fn shortcuts(&mut self, ui: &Ui) {
        // Keys belong to a text field while one has the focus.
        if ui.ctx().memory(|m| m.focused().is_some()) {
            return;
        }
        let (space, right, r) = ui.input(|i| {
            (
                i.key_pressed(Key::Space),
                i.key_pressed(Key::ArrowRight),
                i.key_pressed(Key::R),
            )
        });
        let mut s = self.shared.session();
        if space {
            s.toggle_play();
        }
        if right {
            s.step_once();
        }
        if r {
            s.reset();
        }
    }

    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    fn export_csv(&mut self) {
        let s = self.shared.session();
        let mut written = Vec::new();
        let mut failed = None;
        for (i, run) in s.runs().iter().enumerate() {
            let ab = if i == 0 { "A" } else { "B" };
            let path = self.export_dir.join(format!(
                "wtdr-{}-{ab}-{}.csv",
                run.kind().name(),
                run.method().name()
            ));
            let r = export::write_csv_file(&path, run);
            match r {
                Ok(()) => written.push(path.display().to_string()),
                Err(e) => failed = Some(format!("{}: {e}", path.display())),
            }
        }
        drop(s);
        match failed {
            Some(e) => self.shared.refuse(format!("CSV export failed: {e}")),
            None => self.shared.notify(format!("wrote {}", written.join(", "))),
        }
    }

    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    fn export_png(&mut self, ui: &Ui) {
        let path = self.export_dir.join("wtdr-app.png");
        let note = Arc::clone(&self.screenshot_note);
        let ctx = ui.ctx().clone();
        ui.ctx().request_screenshot(move |image| {
            let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
            let text = match export::write_png(&path, image.size, &bytes) {
                Ok(()) => format!("wrote {}", path.display()),
                Err(e) => format!("PNG export failed: {}: {e}", path.display()),
            };
            *note.lock().unwrap_or_else(|e| e.into_inner()) = Some(text);
            ctx.request_repaint();
        });
    }

    /// Draws one frame of the app.
    pub fn show(&mut self, ui: &mut Ui) {
        self.shortcuts(ui);
        self.autoshot(ui);
        if let Some(t) = self
            .screenshot_note
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
        {
            self.shared.notify(t);
        }
        let dt = ui.input(|i| i.stable_dt) as f64;
        let playing = {
            let mut s = self.shared.session();
            if self.shared.is_inline() {
                advance_within(&mut s, dt, WORK_BUDGET);
            }
            s.playing()
        };
        if playing {
            // About 60 frames per second while the runs move (no faster, also without vsync:
            // the worker needs the other core).
            ui.ctx().request_repaint_after(FRAME);
        }
        egui::Panel::left("controls")
            .default_size(330.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls.ui(ui, &mut self.shared));
            });
        egui::Panel::top("tabs").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.selectable_value(&mut self.tab, Tab::Live, "Live");
                ui.selectable_value(&mut self.tab, Tab::Map, "Stability map");
                #[cfg(not(target_arch = "wasm32"))]
                ui.selectable_value(&mut self.tab, Tab::Board, "Board");
                #[cfg(target_arch = "wasm32")]
                ui.label("Board (processor-in-the-loop): in the desktop app");
                ui.separator();
                // A page has no files to write to.
                #[cfg(not(target_arch = "wasm32"))]
                if ui
                    .button("Save CSV")
                    .on_hover_text("each run's history, the columns of `wtdr scene`")
                    .clicked()
                {
                    self.export_csv();
                }
                #[cfg(not(target_arch = "wasm32"))]
                if ui
                    .button("Save PNG")
                    .on_hover_text("a screenshot of the window")
                    .clicked()
                {
                    self.export_png(ui);
                }
            });
        });
        egui::CentralPanel::default().show(ui, |ui| match self.tab {
            Tab::Live => {
                let two_link = self.shared.session().params().kind == SceneKind::WallFollow;
                if two_link {
                    let w = ui.available_width() * 0.42;
                    egui::Panel::right("top view")
                        .default_size(w)
                        .show(ui, |ui| self.top_view.ui(ui, &mut self.shared));
                }
                self.plots.ui(ui, &mut self.shared);
            }
            Tab::Map => self.map.ui(ui, &mut self.shared),
            #[cfg(not(target_arch = "wasm32"))]
            Tab::Board => self.board.ui(ui, &mut self.shared),
            #[cfg(target_arch = "wasm32")]
            Tab::Board => {}
        });
    }
}

#[cfg(feature = "native")]
impl eframe::App for App {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    /// A screenshot the app takes of itself shows the app, not wherever the display's pointer
    /// happens to rest (under Xvfb, the middle of the screen, over a plot): the pointer is kept
    /// out of it.
    fn raw_input_hook(&mut self, _ctx: &egui::Context, raw_input: &mut egui::RawInput) {
        if self.autoshot.is_some() {
            raw_input.events.retain(|e| {
                !matches!(
                    e,
                    egui::Event::PointerMoved(_)
                        | egui::Event::MouseMoved(_)
                        | egui::Event::PointerButton { .. }
                )
            });
            raw_input.events.push(egui::Event::PointerGone);
        }
    }
}
