//! The stability map: `wall1d` swept over `b/(kT)` and a second parameter, painted cell by cell
//! as the job delivers them, with the passive band of eq. (29) and the current parameters
//! marked; clicking a cell loads its parameters into the live scene.

use device_sim::stability::{Category, Cell, Grid, GridAxis, SweepParam};
use device_sim::wall1d::Wall1dMethod;
use egui::{pos2, vec2, Align2, Color32, FontId, Rect, Sense, Stroke, Ui};
use wtdr_core::passivity;

use crate::session::{SceneKind, SceneParams};
use crate::shared::Shared;
use crate::sweep_job::SweepJob;

/// Label of the button that starts a sweep.
pub const COMPUTE: &str = "Compute map";
/// Label of the button that cancels it.
pub const CANCEL: &str = "Cancel";

/// The map panel.
pub struct MapPanel {
    /// Parameter of the vertical axis.
    pub y_param: SweepParam,
    /// Cells along `b/(kT)` and along the other axis.
    pub size: [usize; 2],
    /// Run length of each cell, s.
    pub duration: f64,
    job: Option<SweepJob>,
    cells: Vec<Vec<Option<Cell>>>,
    layout: Option<Rect>,
    error: Option<String>,
}

impl Default for MapPanel {
    fn default() -> Self {
        Self {
            y_param: SweepParam::Mass,
            size: [16, 10],
            duration: 1.0,
            job: None,
            cells: Vec::new(),
            layout: None,
            error: None,
        }
    }
}

fn y_axis(param: SweepParam, n: usize) -> GridAxis {
    let (lo, hi, log) = match param {
        SweepParam::Mass => (0.002, 5.0, true),
        SweepParam::DampingRatio => (0.0, 1.0, false),
        SweepParam::Stiffness => (1e3, 1e5, true),
        SweepParam::Period => (1e-4, 5e-3, true),
        _ => (0.05, 30.0, true),
    };
    GridAxis {
        param,
        lo,
        hi,
        n,
        log,
    }
}

/// The cell's colour: its verdict, shaded by the closed loop's spectral radius where there is one
/// (darker green the faster a stable cell decays, brighter red the faster an unstable one grows).
fn color(cell: &Cell) -> Color32 {
    let base = match cell.category() {
        Category::Stable => Color32::from_rgb(60, 170, 90),
        Category::Unstable => Color32::from_rgb(215, 60, 50),
        _ => return Color32::from_rgb(230, 170, 40),
    };
    match cell.radius {
        // Shade over 0.9 <= rho <= 1.1: beyond, the colour saturates.
        Some(r) if r.is_finite() => {
            // 0 at rho = 1, 1 from |rho - 1| = 0.1 on.
            let depth = ((r - 1.0).abs() / 0.1).min(1.0) as f32;
            if r < 1.0 {
                base.lerp_to_gamma(Color32::from_gray(30), 0.6 * depth)
            } else {
                base.lerp_to_gamma(Color32::WHITE, 0.35 * depth)
            }
        }
        _ => base,
    }
}

impl MapPanel {
    /// The grid the panel sweeps for the session's `wall1d` parameters (WTDR).
    pub fn grid(&self, p: &SceneParams) -> Grid {
        let mut base = p.wall1d_for(Wall1dMethod::Wtdr);
        base.method = Wall1dMethod::Wtdr;
        Grid {
            base,
            x: GridAxis {
                param: SweepParam::ImpedanceRatio,
                lo: 0.1,
                hi: 10.0,
                n: self.size[0],
                log: true,
            },
            y: y_axis(self.y_param, self.size[1]),
            duration: self.duration,
        }
    }

    /// Starts a sweep: on a thread with the worker driver, in slices per frame with the inline one.
    pub fn start(&mut self, shared: &mut Shared) {
        let grid = self.grid(shared.session().params());
        let job = if shared.is_inline() {
            SweepJob::sliced(grid)
        } else {
            SweepJob::spawn(grid)
        };
        match job {
            Ok(j) => {
                self.cells = vec![vec![None; grid.y.n]; grid.x.n];
                self.job = Some(j);
                self.error = None;
            }
            Err(e) => self.error = Some(format!("map refused: {e}")),
        }
    }

    /// The job of the last sweep.
    pub fn job(&self) -> Option<&SweepJob> {
        self.job.as_ref()
    }

    /// The screen rectangle of cell `(i, j)` in the last frame (j = 0 at the bottom).
    pub fn cell_rect(&self, i: usize, j: usize) -> Option<Rect> {
        let r = self.layout?;
        let (nx, ny) = (self.cells.len(), self.cells.first()?.len());
        if i >= nx || j >= ny {
            return None;
        }
        let (w, h) = (r.width() / nx as f32, r.height() / ny as f32);
        Some(Rect::from_min_size(
            pos2(r.left() + i as f32 * w, r.bottom() - (j + 1) as f32 * h),
            vec2(w, h),
        ))
    }

    /// Draws the controls and the map, takes the cells that arrived, loads a clicked cell.
    pub fn ui(&mut self, ui: &mut Ui, shared: &mut Shared) {
        if let Some(job) = &mut self.job {
            for (i, j, r) in job.poll(4) {
                match r {
                    Ok(c) => self.cells[i][j] = Some(c),
                    Err(e) => self.error = Some(format!("cell ({i}, {j}): {e}")),
                }
            }
            if !job.finished() {
                ui.ctx().request_repaint_after(crate::shared::FRAME);
            }
        }
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("vertical axis")
                .selected_text(self.y_param.label())
                .show_ui(ui, |ui| {
                    for p in [SweepParam::Mass, SweepParam::DampingRatio, SweepParam::Stiffness, SweepParam::Period] {
                        ui.selectable_value(&mut self.y_param, p, p.label());
                    }
                });
            let running = self.job.as_ref().is_some_and(|j| !j.finished());
            if running {
                if ui.button(CANCEL).clicked() {
                    if let Some(j) = &mut self.job {
                        j.cancel();
                    }
                }
            } else if ui.button(COMPUTE).on_hover_text("wall1d with WTDR at the current parameters, each cell judged by simulation and by the closed loop's spectral radius").clicked() {
                self.start(shared);
            }
            if let Some(job) = &self.job {
                let (d, n) = job.progress();
                let text = if job.cancelled() { format!("cancelled at {d}/{n}") } else { format!("{d}/{n} cells") };
                ui.add(egui::ProgressBar::new(d as f32 / n.max(1) as f32).text(text).desired_width(200.0));
            }
        });
        if let Some(e) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        ui.label("green: stable (darker: faster decay) · red: unstable (brighter: faster growth) · amber: simulation and spectral radius disagree · dashed: passive band of eq. (29) · + the live parameters · click a cell to load it");
        let Some(job) = &self.job else {
            self.layout = None;
            return;
        };
        let grid = *job.grid();
        let (xs, ys) = (job.axes().0.to_vec(), job.axes().1.to_vec());
        let size = ui.available_size() - vec2(0.0, 4.0);
        let (resp, painter) = ui.allocate_painter(size.max(vec2(200.0, 120.0)), Sense::click());
        let area = Rect::from_min_max(
            resp.rect.min + vec2(60.0, 8.0),
            resp.rect.max - vec2(8.0, 36.0),
        );
        self.layout = Some(area);
        let fg = ui.visuals().text_color();
        for (i, col) in self.cells.iter().enumerate() {
            for (j, c) in col.iter().enumerate() {
                if let Some(r) = self.cell_rect(i, j) {
                    let fill = c.as_ref().map_or(Color32::from_gray(90), color);
                    painter.rect_filled(r.shrink(0.5), 0.0, fill);
                }
            }
        }
        // Positions along the axes, in cell units (log axes in log units).
        let frac = |a: &GridAxis, v: f64| -> f32 {
            let s = if a.log {
                (v / a.lo).ln() / (a.hi / a.lo).ln()
            } else {
                (v - a.lo) / (a.hi - a.lo)
            };
            ((s * (a.n - 1) as f64 + 0.5) / a.n as f64) as f32
        };
        let sx = |v: f64| area.left() + frac(&grid.x, v) * area.width();
        let sy = |v: f64| area.bottom() - frac(&grid.y, v) * area.height();
        let c = &grid.base.controller;
        if let Ok(band) = passivity::band_closed_form(c.stiffness as f64, c.period as f64) {
            for b in [Some(band.lo), band.hi].into_iter().flatten() {
                let mut at = grid.base;
                at.controller.wave_impedance = b as f32;
                let x = sx(SweepParam::ImpedanceRatio.value_in(&at));
                if (area.left()..=area.right()).contains(&x) {
                    let stroke = Stroke::new(2.0, Color32::WHITE);
                    painter.add(egui::Shape::dashed_line(
                        &[pos2(x, area.top()), pos2(x, area.bottom())],
                        stroke,
                        6.0,
                        4.0,
                    ));
                }
            }
        }
        let live = *shared.session().params();
        if live.kind == SceneKind::Wall1d {
            let p = pos2(
                sx(SweepParam::ImpedanceRatio.value_in(&live.wall1d)),
                sy(grid.y.param.value_in(&live.wall1d)),
            );
            if area.expand(1.0).contains(p) {
                painter.line_segment(
                    [p - vec2(8.0, 0.0), p + vec2(8.0, 0.0)],
                    Stroke::new(3.0, Color32::BLACK),
                );
                painter.line_segment(
                    [p - vec2(0.0, 8.0), p + vec2(0.0, 8.0)],
                    Stroke::new(3.0, Color32::BLACK),
                );
            }
        }
        painter.text(
            pos2(area.center().x, resp.rect.bottom() - 2.0),
            Align2::CENTER_BOTTOM,
            format!(
                "{} from {} to {} (log)",
                grid.x.param.label(),
                grid.x.lo,
                grid.x.hi
            ),
            FontId::proportional(12.0),
            fg,
        );
        painter.text(
            pos2(resp.rect.left() + 2.0, area.center().y),
            Align2::LEFT_CENTER,
            format!("{}\n{} …\n{}", grid.y.param.label(), grid.y.lo, grid.y.hi),
            FontId::proportional(11.0),
            fg,
        );
        let hovered = resp.hover_pos().and_then(|p| self.cell_at(p));
        if let Some((i, j)) = hovered {
            let text = match &self.cells[i][j] {
                Some(c) => format!(
                    "b/(kT) = {:.3}, {} = {:.4}\nsimulation: {}\nspectral radius: {}",
                    xs[i],
                    grid.y.param.label(),
                    ys[j],
                    if c.sim_stable { "stable" } else { "unstable" },
                    c.radius
                        .map_or("not linear".to_owned(), |r| format!("{r:.6}"))
                ),
                None => format!(
                    "b/(kT) = {:.3}, {} = {:.4}: pending",
                    xs[i],
                    grid.y.param.label(),
                    ys[j]
                ),
            };
            resp.clone().on_hover_text(text);
        }
        if resp.clicked() {
            if let Some((i, j)) = resp.interact_pointer_pos().and_then(|p| self.cell_at(p)) {
                let mut p = live;
                p.kind = SceneKind::Wall1d;
                p.wall1d = grid.params_at(xs[i], ys[j]);
                let r = {
                    let mut s = shared.session();
                    let methods = [grid.base.method, s.methods()[1]];
                    let compare = s.compare();
                    s.set_params(p)
                        .and_then(|_| s.set_methods(methods, compare))
                };
                match r {
                    Ok(()) => shared.notify(format!(
                        "map cell b/(kT) = {:.3}, {} = {:.4} loaded",
                        xs[i],
                        grid.y.param.label(),
                        ys[j]
                    )),
                    Err(e) => shared.refuse(format!("map cell refused: {e}")),
                }
            }
        }
    }

    fn cell_at(&self, p: egui::Pos2) -> Option<(usize, usize)> {
        let nx = self.cells.len();
        let ny = self.cells.first()?.len();
        (0..nx)
            .flat_map(|i| (0..ny).map(move |j| (i, j)))
            .find(|&(i, j)| self.cell_rect(i, j).is_some_and(|r| r.contains(p)))
    }
}
