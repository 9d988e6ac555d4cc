//! Top view of the two-link device: links, brakes, the wall, the handle's path, the desired and
//! the displayed force vectors, the brake states; dragging with the mouse sets the hand's target
//! (the scene's own spring-damper hand pulls the handle toward it).

use egui::{pos2, vec2, Align2, Color32, FontId, Painter, Pos2, Rect, Sense, Stroke, Ui};
use glam::DVec2;

use device_sim::snapshot::{BrakeState, Snapshot};

use crate::panels::plots::RUN_COLORS;
use crate::session::{Run, SceneKind};
use crate::shared::Shared;

/// Metres of arrow per newton of force.
const ARROW_M_PER_N: f64 = 0.01;

/// Maps metres in the device's plane to points on the screen (y up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    rect: Rect,
    origin: Pos2,
    /// Points per metre.
    scale: f32,
}

impl View {
    /// The view of the region x ∈ [-0.3, 0.3] m, y ∈ [-0.05, 0.32] m fitted into `rect`.
    pub fn fit(rect: Rect) -> Self {
        let (w, h) = (0.62f32, 0.39f32);
        let scale = (rect.width() / w).min(rect.height() / h);
        let origin = pos2(
            rect.center().x,
            rect.center().y + 0.5 * h * scale - 0.04 * scale,
        );
        Self {
            rect,
            origin,
            scale,
        }
    }

    /// Screen point of `p` (m).
    pub fn to_screen(&self, p: DVec2) -> Pos2 {
        pos2(
            self.origin.x + p.x as f32 * self.scale,
            self.origin.y - p.y as f32 * self.scale,
        )
    }

    /// Plane point (m) under the screen point `s`.
    pub fn to_plane(&self, s: Pos2) -> DVec2 {
        DVec2::new(
            ((s.x - self.origin.x) / self.scale) as f64,
            ((self.origin.y - s.y) / self.scale) as f64,
        )
    }

    /// The screen rectangle drawn in.
    pub fn rect(&self) -> Rect {
        self.rect
    }
}

/// The two-link top view.
#[derive(Default)]
pub struct TopView {
    view: Option<View>,
    dragging: bool,
}

impl TopView {
    /// The mapping used in the last frame (for tests and the export).
    pub fn view(&self) -> Option<View> {
        self.view
    }

    /// Draws the device of every run; a drag sets the hand target.
    pub fn ui(&mut self, ui: &mut Ui, shared: &mut Shared) {
        let size = ui.available_size().max(vec2(200.0, 150.0));
        let (response, painter) = ui.allocate_painter(size, Sense::drag());
        let view = View::fit(response.rect);
        self.view = Some(view);
        painter.rect_filled(response.rect, 4.0, ui.visuals().extreme_bg_color);
        let mut s = shared.session();
        if s.params().kind != SceneKind::WallFollow {
            painter.text(
                response.rect.center(),
                Align2::CENTER_CENTER,
                "the top view shows the two-link scene (wall_follow)",
                FontId::proportional(14.0),
                ui.visuals().text_color(),
            );
            return;
        }
        // A pointer position is finite, so the target is never refused.
        if response.dragged() || response.drag_started() {
            if let Some(p) = response.interact_pointer_pos() {
                let _ = s.set_hand_target(Some(view.to_plane(p)));
                self.dragging = true;
            }
        } else if self.dragging {
            let _ = s.set_hand_target(None);
            self.dragging = false;
        }
        let wall_y = s.params().wall_follow.wall_y;
        let fg = ui.visuals().text_color();
        draw_wall(&painter, &view, wall_y, fg);
        // B first and wider, so that where both arms overlap A shows on top of B.
        for (i, run) in s.runs().iter().enumerate().rev() {
            draw_run(&painter, &view, run, RUN_COLORS[i], i);
        }
        if let Some(t) = s.hand_target() {
            let p = view.to_screen(t);
            painter.circle_stroke(p, 6.0, Stroke::new(1.5, fg));
            painter.text(
                p + vec2(8.0, -8.0),
                Align2::LEFT_BOTTOM,
                "hand",
                FontId::proportional(12.0),
                fg,
            );
        }
        painter.text(
            response.rect.left_top() + vec2(6.0, 4.0),
            Align2::LEFT_TOP,
            "drag: the hand · force arrows, 1 cm per N:\nthin desired, thick displayed",
            FontId::proportional(12.0),
            fg,
        );
    }
}

fn draw_wall(painter: &Painter, view: &View, wall_y: f64, color: Color32) {
    let a = view.to_screen(DVec2::new(-0.3, wall_y));
    let b = view.to_screen(DVec2::new(0.3, wall_y));
    painter.line_segment([a, b], Stroke::new(2.0, color));
    let n = 30;
    for i in 0..=n {
        let x = a.x + (b.x - a.x) * i as f32 / n as f32;
        painter.line_segment(
            [pos2(x, a.y), pos2(x + 6.0, a.y - 6.0)],
            Stroke::new(1.0, color),
        );
    }
    painter.text(
        b + vec2(-4.0, -10.0),
        Align2::RIGHT_BOTTOM,
        format!("wall y = {wall_y} m"),
        FontId::proportional(12.0),
        color,
    );
}

fn arrow(painter: &Painter, view: &View, from: DVec2, force: DVec2, stroke: Stroke) {
    if !(force.is_finite() && force.length() > 1e-6) {
        return;
    }
    let a = view.to_screen(from);
    let b = view.to_screen(from + force * ARROW_M_PER_N);
    painter.arrow(a, b - a, stroke);
}

/// What the brake disc shows.
pub fn brake_name(state: BrakeState) -> &'static str {
    match state {
        BrakeState::Holding => "holding",
        BrakeState::Slipping => "slipping",
        BrakeState::Released => "released",
    }
}

fn draw_run(painter: &Painter, view: &View, run: &Run, color: Color32, index: usize) {
    let h = run.history();
    if let (Some(cx), Some(cy)) = (run.column("x"), run.column("y")) {
        let from = h.len().saturating_sub(5000);
        let path: Vec<Pos2> = h
            .points(cx, from, 800)
            .iter()
            .zip(h.points(cy, from, 800))
            .map(|(x, y)| view.to_screen(DVec2::new(x[1], y[1])))
            .collect();
        painter.add(egui::Shape::line(
            path,
            Stroke::new(1.0, color.gamma_multiply(0.6)),
        ));
    }
    let Snapshot::WallFollow(snap) = run.snapshot() else {
        return;
    };
    let base = view.to_screen(DVec2::ZERO);
    let e = view.to_screen(snap.elbow);
    let p = view.to_screen(snap.handle);
    let width = if index == 0 { 3.0 } else { 7.0 };
    painter.line_segment([base, e], Stroke::new(width, color));
    painter.line_segment([e, p], Stroke::new(width - 1.0, color));
    painter.circle_filled(e, 3.0, color);
    painter.circle_filled(p, 5.0, color);
    arrow(
        painter,
        view,
        snap.handle,
        snap.desired_force,
        Stroke::new(1.0, color),
    );
    arrow(
        painter,
        view,
        snap.handle,
        snap.displayed_force,
        Stroke::new(3.0, color),
    );
    // Both brakes sit at the base (coupled tendon drive): one disc per brake below it.
    let ab = if index == 0 { "A" } else { "B" };
    for (k, (state, current)) in snap.brakes.iter().zip(snap.currents).enumerate() {
        let c = base + vec2((k as f32 - 0.5) * 70.0 + index as f32 * 160.0 - 80.0, 24.0);
        let r = 9.0;
        match state {
            BrakeState::Holding => {
                painter.circle_filled(c, r, color);
            }
            BrakeState::Slipping => {
                painter.circle_filled(c, r, color.gamma_multiply(0.35));
                painter.circle_stroke(c, r, Stroke::new(2.0, color));
            }
            BrakeState::Released => {
                painter.circle_stroke(c, r, Stroke::new(1.0, color.gamma_multiply(0.6)));
            }
        }
        painter.text(
            c + vec2(0.0, 12.0),
            Align2::CENTER_TOP,
            format!(
                "{ab} brake {}\n{}\n{current:.2} A",
                k + 1,
                brake_name(*state)
            ),
            FontId::proportional(11.0),
            color,
        );
    }
}
