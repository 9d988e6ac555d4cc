//! Live plots (egui_plot) over a rolling window: position, velocity, force, the wave variables
//! and the stored energy, with linked time axes; run A and run B drawn in the same plots.

use egui::{Color32, Id, Ui};
use egui_plot::{Corner, Legend, Line, Plot};

use crate::session::{Run, SceneKind};
use crate::shared::Shared;

/// Colour of run A and run B.
pub const RUN_COLORS: [Color32; 2] = [
    Color32::from_rgb(70, 140, 230),
    Color32::from_rgb(235, 120, 40),
];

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
}

impl Default for PlotsPanel {
    fn default() -> Self {
        Self {
            window: 2.0,
            max_points: 1500,
            drawn: Vec::new(),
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

    /// Draws the plots of every run.
    pub fn ui(&mut self, ui: &mut Ui, shared: &mut Shared) {
        ui.add(
            egui::Slider::new(&mut self.window, 0.05..=20.0)
                .logarithmic(true)
                .suffix(" s")
                .text("time window"),
        );
        self.drawn.clear();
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
                for &(name, col) in spec.lines {
                    if let Some(c) = run.column(col) {
                        self.drawn.push(DrawnLine {
                            plot: spec.title,
                            name: line_name(ri, run, name),
                            points: h.points(c, from, self.max_points),
                        });
                    }
                }
            }
        }
        drop(s);
        let n = specs(kind).len() as f32;
        let spacing = ui.spacing().item_spacing.y;
        let height = ((ui.available_height() - spacing * n) / n).max(60.0);
        let group = Id::unique("time axis");
        for spec in specs(kind) {
            let unit = spec.unit;
            let title = spec.title;
            Plot::new(title)
                .height(height)
                .link_axis(group, [true, false])
                .link_cursor(group, [true, false])
                .include_x(t_start.max(0.0))
                .include_x(t_end.max(self.window.min(t_end + self.window)))
                .y_axis_label(format!("{title} ({unit})"))
                .x_axis_label("t (s)")
                .legend(Legend::default().position(Corner::LeftTop))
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
                        let run = usize::from(line.name.starts_with('B'));
                        let dashed = spec.lines.len() > 1
                            && spec.lines.iter().position(|(n, _)| line.name.ends_with(n))
                                == Some(1);
                        let mut l = Line::new(line.name.clone(), line.points.clone())
                            .color(RUN_COLORS[run])
                            .width(1.5);
                        if dashed {
                            l = l.style(egui_plot::LineStyle::dashed_dense());
                        }
                        plot.line(l);
                    }
                });
        }
    }
}
