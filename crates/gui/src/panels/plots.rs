//! Live plots (egui_plot) over a rolling window: position, velocity, force, the wave variables
//! and the stored energy, with linked time axes; run A and run B drawn in the same plots.
//!
//! Each plot's legend is a row above it, so it never hides a trace. A run has one colour; in a
//! plot of two quantities the first is a solid line in the full colour and the second a dashed
//! line in a lighter shade, and the legend draws each line's sample.

use egui::{Color32, Id, Stroke, Ui};
use egui_plot::{Line, LineStyle, Plot};

use crate::session::{Run, SceneKind};
use crate::shared::Shared;

/// Colour of run A and run B.
pub const RUN_COLORS: [Color32; 2] = [
    Color32::from_rgb(70, 140, 230),
    Color32::from_rgb(235, 120, 40),
];

/// Size of the legend's text, points.
const LEGEND_FONT_SIZE: f32 = 12.5;

/// How line `index` of a plot (0: the first quantity, 1: the second) of a run coloured `run`
/// is drawn: its colour, width and style. The second quantity's shade moves away from the
/// background: lighter on a dark one, darker on a light one.
pub fn line_look(run: Color32, index: usize, dark_background: bool) -> (Color32, f32, LineStyle) {
    if index == 0 {
        (run, 1.6, LineStyle::Solid)
    } else {
        let (toward, amount) = if dark_background {
            (Color32::WHITE, 0.5)
        } else {
            (Color32::BLACK, 0.4)
        };
        (
            run.lerp_to_gamma(toward, amount),
            1.3,
            LineStyle::Dashed { length: 7.0 },
        )
    }
}

/// One plot: a quantity with its unit, and the columns drawn in it.
pub struct PlotSpec {
    /// Title and y-axis label.
    pub title: &'static str,
    /// Unit of the y axis.
    pub unit: &'static str,
    /// `(legend name, column)` of each line per run.
    pub lines: &'static [(&'static str, &'static str)],
}

const fn plot(
    title: &'static str,
    unit: &'static str,
    lines: &'static [(&'static str, &'static str)],
) -> PlotSpec {
    PlotSpec { title, unit, lines }
}

/// The plots both scenes share: the wave variables and the stored energy.
const WAVES: PlotSpec = plot("wave variables", "√W", &[("u", "u"), ("v", "v")]);
const ENERGY: PlotSpec = plot("stored energy", "J", &[("E", "energy")]);

const WALL1D_PLOTS: [PlotSpec; 5] = [
    plot(
        "position",
        "m",
        &[("device x", "x"), ("environment x_e", "x_env")],
    ),
    plot("velocity", "m/s", &[("device dx/dt", "xdot")]),
    plot("force", "N", &[("f_d", "f")]),
    WAVES,
    ENERGY,
];

const WALL_FOLLOW_PLOTS: [PlotSpec; 5] = [
    plot(
        "normal position",
        "m",
        &[("handle y", "y"), ("environment", "env_position")],
    ),
    plot("normal velocity", "m/s", &[("handle dy/dt", "ydot")]),
    plot(
        "normal force",
        "N",
        &[("f_d", "f"), ("displayed F_y", "fy_displayed")],
    ),
    WAVES,
    ENERGY,
];

/// The plots of a scene.
pub fn specs(kind: SceneKind) -> &'static [PlotSpec; 5] {
    match kind {
        SceneKind::Wall1d => &WALL1D_PLOTS,
        SceneKind::WallFollow => &WALL_FOLLOW_PLOTS,
    }
}

/// A line as it was drawn in the last frame.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawnLine {
    /// The plot it is in.
    pub plot: &'static str,
    /// Its legend name (it names the run's method).
    pub name: String,
    /// The quantity it shows, as in the legend (e.g. `handle y`).
    pub quantity: &'static str,
    /// Which run it belongs to (0 = A, 1 = B).
    pub run: usize,
    /// Which of the plot's quantities it is (0: the first, drawn solid; 1: the second, dashed).
    pub index: usize,
    /// Its points `[t (s), value]`.
    pub points: Vec<[f64; 2]>,
}

/// The live plots.
pub struct PlotsPanel {
    /// Width of the rolling window, s.
    pub window: f64,
    /// Most points per line (the history is decimated to it).
    pub max_points: usize,
    drawn: Vec<DrawnLine>,
    rects: Vec<(&'static str, egui::Rect)>,
}

impl Default for PlotsPanel {
    fn default() -> Self {
        Self {
            window: 2.0,
            max_points: 1500,
            drawn: Vec::new(),
            rects: Vec::new(),
        }
    }
}

/// The legend name of column `name` of `run` (which is run `index`: 0 = A, 1 = B).
pub fn line_name(index: usize, run: &Run, name: &str) -> String {
    let ab = if index == 0 { "A" } else { "B" };
    format!("{ab} {}: {name}", run.method().name())
}

impl PlotsPanel {
    /// The lines drawn in the last frame.
    pub fn drawn(&self) -> &[DrawnLine] {
        &self.drawn
    }

    /// Where plot `title` was drawn in the last frame (its screen rectangle).
    pub fn plot_rect(&self, title: &str) -> Option<egui::Rect> {
        self.rects.iter().find(|(t, _)| *t == title).map(|r| r.1)
    }

    /// Draws the plots of every run.
    pub fn ui(&mut self, ui: &mut Ui, shared: &mut Shared) {
        ui.add(
            egui::Slider::new(&mut self.window, 0.05..=20.0)
                .logarithmic(true)
                .suffix(" s")
                .text("time window"),
        );
        self.drawn.clear();
        self.rects.clear();
        let s = shared.session();
        let Some(first) = s.runs().first() else {
            return;
        };
        let kind = first.kind();
        let t_end = first.history().latest().map_or(0.0, |(t, _)| t);
        let t_start = t_end - self.window;
        for (ri, run) in s.runs().iter().enumerate() {
            let h = run.history();
            let from = h.first_at_or_after(t_start);
            for spec in specs(kind) {
                for (index, &(name, col)) in spec.lines.iter().enumerate() {
                    if let Some(c) = run.column(col) {
                        self.drawn.push(DrawnLine {
                            plot: spec.title,
                            name: line_name(ri, run, name),
                            quantity: name,
                            run: ri,
                            index,
                            points: h.points(c, from, self.max_points),
                        });
                    }
                }
            }
        }
        drop(s);
        let n = specs(kind).len() as f32;
        let spacing = ui.spacing().item_spacing.y;
        // A legend row is as tall as a row of buttons (a horizontal layout's least height).
        let legend_height = ui.spacing().interact_size.y.max(LEGEND_FONT_SIZE + 4.0);
        let height = ((ui.available_height() - (2.0 * spacing + legend_height) * n) / n).max(60.0);
        let group = Id::unique("time axis");
        let dark = ui.visuals().dark_mode;
        for spec in specs(kind) {
            let unit = spec.unit;
            let title = spec.title;
            self.legend_row(ui, title);
            let shown = Plot::new(title)
                .height(height)
                .link_axis(group, [true, false])
                .link_cursor(group, [true, false])
                .include_x(t_start.max(0.0))
                .include_x(t_end.max(self.window.min(t_end + self.window)))
                .y_axis_label(format!("{title} ({unit})"))
                .x_axis_label("t (s)")
                .label_formatter(move |pos| {
                    let (name, p) = match pos {
                        egui_plot::HoverPosition::NearDataPoint {
                            plot_name,
                            position,
                            ..
                        } => (*plot_name, *position),
                        egui_plot::HoverPosition::Elsewhere { position } => ("", *position),
                    };
                    Some(format!("{name}\nt = {:.4} s\n{:.5} {unit}", p.x, p.y))
                })
                .allow_scroll(false)
                .show(ui, |plot| {
                    for line in self.drawn.iter().filter(|l| l.plot == title) {
                        let (color, width, style) =
                            line_look(RUN_COLORS[line.run], line.index, dark);
                        plot.line(
                            Line::new(line.name.clone(), line.points.clone())
                                .color(color)
                                .width(width)
                                .style(style),
                        );
                    }
                });
            self.rects.push((title, shown.response.rect));
        }
    }

    /// The legend of plot `title`, as one row above it: per run, its name in its colour, then a
    /// sample of each of its lines and the quantity it shows.
    fn legend_row(&self, ui: &mut Ui, title: &str) {
        let font = egui::FontId::proportional(LEGEND_FONT_SIZE);
        let h = LEGEND_FONT_SIZE;
        let text_color = ui.visuals().text_color();
        ui.horizontal(|ui| {
            ui.spacing_mut().item_spacing.x = 4.0;
            // Clear of the y-axis label, which may reach above a short plot.
            ui.add_space(40.0);
            let mut last_run = None;
            for line in self.drawn.iter().filter(|l| l.plot == title) {
                let run_color = RUN_COLORS[line.run];
                if last_run != Some(line.run) {
                    if last_run.is_some() {
                        ui.add_space(12.0);
                    }
                    last_run = Some(line.run);
                    let run_name = line
                        .name
                        .strip_suffix(line.quantity)
                        .unwrap_or(&line.name)
                        .trim_end_matches([' ', ':']);
                    ui.label(
                        egui::RichText::new(run_name)
                            .font(font.clone())
                            .color(run_color),
                    );
                }
                let (color, width, style) =
                    line_look(run_color, line.index, ui.visuals().dark_mode);
                let (rect, _) = ui.allocate_exact_size(egui::vec2(24.0, h), egui::Sense::hover());
                let y = rect.center().y;
                let stroke = Stroke::new(width + 0.4, color);
                let (a, b) = (egui::pos2(rect.left(), y), egui::pos2(rect.right(), y));
                if matches!(style, LineStyle::Dashed { .. }) {
                    ui.painter()
                        .extend(egui::Shape::dashed_line(&[a, b], stroke, 5.0, 3.0));
                } else {
                    ui.painter().line_segment([a, b], stroke);
                }
                ui.label(
                    egui::RichText::new(line.quantity)
                        .font(font.clone())
                        .color(text_color),
                );
            }
        });
    }
}
