//! The controls panel: scene and method pickers, play/pause/step/reset and speed, presets, and a
//! validated field for every scene parameter, with the passive band of `b` next to it.

use std::collections::HashMap;

use device_sim::wall1d::{Hand, Wall1dMethod};
use device_sim::wall_follow::{self, WallFollowParams};
use egui::{Color32, RichText, TextEdit, Ui};
use wtdr_core::controller::Params;
use wtdr_core::passivity::{self, Band};
use wtdr_core::velocity::Estimator;
use wtdr_core::{analysis, Error};

use crate::fields;
use crate::presets::{self, Preset};
use crate::session::{Retune, SceneKind, SceneParams, Speed};
use crate::shared::Shared;

/// Text of the warning shown when `b` is outside the passive band.
pub const OUTSIDE_BAND: &str = "outside the passive band";

/// Where the findings on the two-link scene's band are written up (from the workspace root).
pub const WALL_FOLLOW_FINDINGS: &str = "docs/wall-follow-findings.md";

/// Why `wall_follow` with a damped (filtered) estimate has no passive `b`, shown with its warning.
pub const NO_BAND_NOTE: &str = "why: the filtered estimate's lag makes eq. (13) ask for device \
    damping at every b; brakes cannot inject energy, so it is no stability risk for them";

/// Tooltip texts, with the keyboard shortcut of each command.
pub mod tips {
    /// Play / pause.
    pub const PLAY: &str = "Play or pause the simulation (Space)";
    /// One sample.
    pub const STEP: &str = "Advance exactly one sample period T (Right arrow)";
    /// Reset.
    pub const RESET: &str = "Back to the scene's start (R)";
}

/// Labels of the command buttons.
pub mod buttons {
    /// Play (shown while paused).
    pub const PLAY: &str = "Play";
    /// Pause (shown while playing).
    pub const PAUSE: &str = "Pause";
    /// Single step.
    pub const STEP: &str = "Step";
    /// Reset.
    pub const RESET: &str = "Reset";
}

/// The passive band of `b` for the current `k`, `T`, estimator and delay.
#[derive(Clone, Debug, PartialEq)]
pub struct BandInfo {
    /// Eq. (29) in closed form (exact velocity, trapezoidal environment).
    pub paper: Result<Band, Error>,
    /// Eq. (13) applied to the implemented renderer with the scene's estimator and delay.
    pub implemented: Result<Option<Band>, Error>,
}

impl BandInfo {
    /// The band of the scene's parameters (for wall_follow: along the wall normal).
    pub fn of(p: &SceneParams) -> Self {
        let paper = passivity::band_closed_form(p.stiffness(), p.period());
        let implemented = match p.kind {
            SceneKind::Wall1d => analysis::implemented_band(&p.wall1d.controller.renderer_params()),
            SceneKind::WallFollow => {
                wall_follow::normal_passivity(&p.wall_follow_for(Wall1dMethod::Wtdr)).map(|r| r.1)
            }
        };
        Self { paper, implemented }
    }

    /// Whether `b` lies inside the implemented band (`false` when no `b` is passive).
    pub fn contains(&self, b: f64) -> bool {
        match self.implemented {
            Ok(Some(band)) => band.lo < b && band.hi.is_none_or(|hi| b < hi),
            _ => false,
        }
    }
}

fn band_text(b: &Band) -> String {
    match b.hi {
        Some(hi) => format!("{:.3} < b < {:.3} N·s/m", b.lo, hi),
        None => format!("b > {:.3} N·s/m", b.lo),
    }
}

/// What the band depends on: every parameter of the scene that runs but `b` itself (the band is
/// a range of `b`, so typing a `b` does not recompute it).
#[derive(Clone, Copy, Debug, PartialEq)]
enum BandKey {
    Wall1d(Params),
    WallFollow(WallFollowParams),
}

fn band_key(p: &SceneParams) -> BandKey {
    match p.kind {
        SceneKind::Wall1d => BandKey::Wall1d(Params {
            wave_impedance: 1.0,
            ..p.wall1d.controller
        }),
        // The parameters the band is computed from (masses scaled).
        SceneKind::WallFollow => BandKey::WallFollow(WallFollowParams {
            wave_impedance: 1.0,
            ..p.wall_follow_for(Wall1dMethod::Wtdr)
        }),
    }
}

/// Scene, method, run commands and parameters.
#[derive(Default)]
pub struct ControlsPanel {
    buffers: HashMap<&'static str, String>,
    /// The field being typed into.
    editing: Option<&'static str>,
    band: Option<(BandKey, BandInfo)>,
    /// The setup as a link: copy and paste.
    link: crate::link::LinkBox,
}

/// The text typed into field `key` once its edit ends (focus left it), if it differs from the
/// value shown; otherwise keeps `buf` showing `shown`, the current value.
fn commit(
    editing: &mut Option<&'static str>,
    key: &'static str,
    resp: &egui::Response,
    buf: &mut String,
    shown: String,
) -> Option<String> {
    if resp.has_focus() {
        *editing = Some(key);
        return None;
    }
    let ended = *editing == Some(key);
    if ended {
        *editing = None;
    }
    let text = buf.trim().to_owned();
    *buf = shown.clone();
    (ended && text != shown).then_some(text)
}

fn show(v: f64) -> String {
    // Shortest text that parses back to the same f32 the controller holds.
    format!("{}", v as f32)
}

impl ControlsPanel {
    /// The band shown for `p` (computed again only when a parameter other than `b` changes).
    pub fn band(&mut self, p: &SceneParams) -> &BandInfo {
        let key = band_key(p);
        if self.band.as_ref().is_none_or(|(k, _)| *k != key) {
            self.band = Some((key, BandInfo::of(p)));
        }
        &self.band.as_ref().expect("just set").1
    }

    /// Draws the panel and applies what the user changed.
    pub fn ui(&mut self, ui: &mut Ui, shared: &mut Shared) {
        self.commands(ui, shared);
        ui.separator();
        self.pickers(ui, shared);
        ui.separator();
        self.presets(ui, shared);
        ui.separator();
        self.parameters(ui, shared);
        ui.separator();
        self.link.ui(ui, shared);
        if let Some(m) = &shared.message {
            ui.separator();
            let color = if m.error {
                ui.visuals().error_fg_color
            } else {
                ui.visuals().warn_fg_color
            };
            ui.label(RichText::new(&m.text).color(color));
        }
    }

    fn commands(&mut self, ui: &mut Ui, shared: &mut Shared) {
        let mut s = shared.session();
        ui.horizontal(|ui| {
            let play = if s.playing() {
                buttons::PAUSE
            } else {
                buttons::PLAY
            };
            if ui.button(play).on_hover_text(tips::PLAY).clicked() {
                s.toggle_play();
            }
            if ui.button(buttons::STEP).on_hover_text(tips::STEP).clicked() {
                s.step_once();
            }
            if ui
                .button(buttons::RESET)
                .on_hover_text(tips::RESET)
                .clicked()
            {
                s.reset();
            }
        });
        let mut speed = s.speed();
        egui::ComboBox::from_label("speed")
            .selected_text(speed.label())
            .show_ui(ui, |ui| {
                for c in Speed::CHOICES {
                    ui.selectable_value(&mut speed, c, c.label());
                }
            });
        if speed != s.speed() {
            s.set_speed(speed);
        }
        let t = s.time();
        let period = s.period();
        ui.label(format!(
            "t = {t:.3} s · {} samples of T = {} ms",
            s.samples(),
            show(period * 1e3)
        ));
    }

    fn pickers(&mut self, ui: &mut Ui, shared: &mut Shared) {
        let (mut params, methods, compare) = {
            let s = shared.session();
            (*s.params(), s.methods(), s.compare())
        };
        let mut kind = params.kind;
        ui.horizontal(|ui| {
            ui.label("scene");
            for k in SceneKind::ALL {
                ui.selectable_value(&mut kind, k, k.name());
            }
        });
        let (mut a, mut b, mut cmp) = (methods[0], methods[1], compare);
        let allowed = kind.methods();
        if !allowed.contains(&a) {
            a = Wall1dMethod::Conventional;
        }
        if !allowed.contains(&b) {
            b = Wall1dMethod::Wtdr;
        }
        method_combo(ui, "method A", &mut a, allowed);
        ui.horizontal(|ui| {
            ui.checkbox(&mut cmp, "compare with B");
        });
        ui.add_enabled_ui(cmp, |ui| method_combo(ui, "method B", &mut b, allowed));
        if kind != params.kind {
            params.kind = kind;
            let mut s = shared.session();
            // The methods first: the old ones may not exist in the new scene.
            let r = s
                .set_methods([a, b], cmp)
                .and(s.set_params(params).map(|_| ()));
            let r = r.or_else(|_| {
                s.set_params(params)?;
                s.set_methods([a, b], cmp)
            });
            drop(s);
            if let Err(e) = r {
                shared.refuse(format!("scene {} refused: {e}", kind.name()));
            }
        } else if [a, b] != methods || cmp != compare {
            let r = shared.session().set_methods([a, b], cmp);
            if let Err(e) = r {
                shared.refuse(format!("method refused: {e}"));
            }
        }
    }

    fn presets(&mut self, ui: &mut Ui, shared: &mut Shared) {
        ui.label("presets");
        ui.horizontal_wrapped(|ui| {
            for preset in presets::all() {
                if ui.button(preset.name).on_hover_text(preset.about).clicked() {
                    load_preset(shared, &preset);
                }
            }
        });
    }

    fn parameters(&mut self, ui: &mut Ui, shared: &mut Shared) {
        let params = *shared.session().params();
        let mut changed: Option<(String, SceneParams)> = None;
        egui::Grid::new("parameters").num_columns(3).show(ui, |ui| {
            for f in fields::of(&params) {
                let value = (f.get)(&params) * f.scale;
                let label = ui.label(f.label);
                let buf = self.buffers.entry(f.key).or_insert_with(|| show(value));
                let resp = ui
                    .add_sized([96.0, 20.0], TextEdit::singleline(buf))
                    .labelled_by(label.id);
                ui.label(f.unit);
                ui.end_row();
                if let Some(text) = commit(&mut self.editing, f.key, &resp, buf, show(value)) {
                    match text.parse::<f64>() {
                        Ok(v) => {
                            let mut p = params;
                            (f.set)(&mut p, v / f.scale);
                            changed = Some((format!("{} = {text} {}", f.key, f.unit), p));
                        }
                        Err(_) => {
                            shared.refuse(format!("{}: '{text}' is not a number", f.label));
                        }
                    }
                }
            }
        });
        self.band_info(ui, &params);
        if params.kind == SceneKind::Wall1d {
            let mut p = params;
            let mut impedance = matches!(p.wall1d.hand, Hand::Impedance { .. });
            if ui
                .checkbox(
                    &mut impedance,
                    "passive hand (spring-damper to a set point)",
                )
                .changed()
            {
                p.wall1d.hand = if impedance {
                    Hand::Impedance {
                        mass: 0.1,
                        damping: 2.0,
                        stiffness: 200.0,
                        setpoint: 0.015,
                    }
                } else {
                    Hand::Force(3.0)
                };
                changed = Some(("hand model".to_owned(), p));
            }
        }
        let est = match params.kind {
            SceneKind::Wall1d => params.wall1d.controller.estimator,
            SceneKind::WallFollow => params.wall_follow.estimator,
        };
        let mut new_est = est;
        egui::ComboBox::from_label("velocity estimator")
            .selected_text(est.name())
            .show_ui(ui, |ui| {
                let filtered = match est {
                    Estimator::Filtered { .. } => est,
                    _ => Estimator::Filtered { cutoff_hz: 300.0 },
                };
                for e in [Estimator::Backward, Estimator::Tustin, filtered] {
                    ui.selectable_value(&mut new_est, e, e.name());
                }
            });
        if let Estimator::Filtered { cutoff_hz } = est {
            ui.horizontal(|ui| {
                let label = ui.label("filter cut-off");
                let buf = self
                    .buffers
                    .entry("f_c")
                    .or_insert_with(|| show(cutoff_hz as f64));
                let resp = ui
                    .add_sized([96.0, 20.0], TextEdit::singleline(buf))
                    .labelled_by(label.id);
                ui.label("Hz");
                if let Some(text) =
                    commit(&mut self.editing, "f_c", &resp, buf, show(cutoff_hz as f64))
                {
                    match text.parse::<f32>() {
                        Ok(v) => new_est = Estimator::Filtered { cutoff_hz: v },
                        Err(_) => {
                            shared.refuse(format!("filter cut-off: '{text}' is not a number"))
                        }
                    }
                }
            });
        }
        if new_est != est {
            let mut p = params;
            match p.kind {
                SceneKind::Wall1d => p.wall1d.controller.estimator = new_est,
                SceneKind::WallFollow => p.wall_follow.estimator = new_est,
            }
            changed = Some((format!("estimator {}", new_est.name()), p));
        }
        if let Some((what, p)) = changed {
            apply(shared, &what, p);
        }
    }

    fn band_info(&mut self, ui: &mut Ui, params: &SceneParams) {
        let b = params.wave_impedance();
        let info = self.band(params).clone();
        ui.group(|ui| {
            ui.label(match params.kind {
                SceneKind::Wall1d => "passive band of b at this k and T",
                SceneKind::WallFollow => "passive band of b along the wall normal",
            });
            match &info.paper {
                Ok(band) => ui.label(format!("eq. (29): {}", band_text(band))),
                Err(e) => ui.label(format!("eq. (29): {e}")),
            };
            match &info.implemented {
                Ok(Some(band)) => ui.label(format!("implemented, eq. (13): {}", band_text(band))),
                Ok(None) => ui.label("implemented, eq. (13): no b is passive"),
                Err(e) => ui.label(format!("implemented: {e}")),
            };
            if !info.contains(b) {
                ui.label(
                    RichText::new(format!("warning: b = {} N·s/m is {OUTSIDE_BAND}", show(b)))
                        .color(Color32::from_rgb(230, 140, 0)),
                );
                let filtered = matches!(params.wall_follow.estimator, Estimator::Filtered { .. });
                if params.kind == SceneKind::WallFollow && filtered && info.implemented == Ok(None)
                {
                    ui.label(
                        RichText::new(format!("{NO_BAND_NOTE} ({WALL_FOLLOW_FINDINGS})")).small(),
                    );
                }
            }
        });
    }
}

fn method_combo(ui: &mut Ui, label: &str, m: &mut Wall1dMethod, allowed: &[Wall1dMethod]) {
    egui::ComboBox::from_label(label)
        .selected_text(m.name())
        .show_ui(ui, |ui| {
            for &c in allowed {
                ui.selectable_value(m, c, c.name());
            }
        });
}

/// Applies `p` to the session; a refused value leaves everything as it was and says why.
pub fn apply(shared: &mut Shared, what: &str, p: SceneParams) {
    let r = shared.session().set_params(p);
    match r {
        Ok(Retune::Live) => shared.notify(format!("{what}: applied to the running scene")),
        Ok(Retune::Reset) => shared.notify(format!("{what}: the scene restarted from its start")),
        Err(e) => shared.refuse(format!("{what} refused: {e}")),
    }
}

/// Loads a preset's scene and methods.
pub fn load_preset(shared: &mut Shared, preset: &Preset) {
    let p = preset.params;
    let r = {
        let mut s = shared.session();
        let compare = preset.methods.1.is_some();
        let methods = [preset.methods.0, preset.methods.1.unwrap_or(s.methods()[1])];
        s.set_params(p)
            .and_then(|_| s.set_methods(methods, compare))
    };
    match r {
        Ok(()) => shared.notify(format!("preset {}: {}", preset.name, preset.about)),
        Err(e) => shared.refuse(format!("preset {}: {e}", preset.name)),
    }
}
