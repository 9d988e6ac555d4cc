//! A setup as a link: the scene, the methods and the parameters as one short string, the URL
//! fragment of the web page and the "copy link" of the desktop app.
//!
//! # Format, version 1
//!
//! `v1&scene=wall1d&m=conventional,wtdr&b=35&k=10000&T=0.001&...`: `&`-separated, the version
//! first, then `key=value` pairs in any order, each key at most once.
//!
//! - `scene`: `wall1d` or `wall_follow` (default `wall1d`).
//! - `m`: method A, or methods A and B separated by a comma (A/B compare); the names of
//!   `wtdr scene --method` (default `conventional,wtdr`).
//! - `est`: velocity estimator `backward`, `tustin`, or `filtered:F` with the cut-off `F` in Hz.
//! - `hand` (wall1d): `force` (a constant push `f_h`) or `impedance` (a spring-damper to a set
//!   point: then `m_h`, `b_h`, `k_h` and `x_h` are all required).
//! - Every numeric field of the scene ([`crate::fields`], the controls panel's fields) under its
//!   key, in SI units (s, not ms):
//!   wall1d `b k T B m_d b_d T_d enc f_h` (or the four hand keys), wall_follow
//!   `b k T B lag brake mass press k_h b_h v_h enc` (`B` the wall damping, `brake` the largest
//!   brake torque in N·m, `mass` the factor on the arm's masses of `wtdr scene --mass-scale`).
//!
//! A key left out keeps the value of [`SceneParams::default`]. Unknown keys, keys of the other
//! scene, repeated keys, numbers that do not parse or are not finite, and values the scene
//! refuses are errors ([`LinkError`]): a link never half-applies.

use std::fmt;

use device_sim::wall1d::{Hand, Wall1dMethod};
use wtdr_core::velocity::Estimator;

use crate::fields;
use crate::session::{SceneKind, SceneParams, Session};
use crate::shared::Shared;

/// The format version written first in every link.
pub const VERSION: &str = "v1";

/// What a link sets: the scene's parameters and the runs' methods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setup {
    /// The scene and its parameters.
    pub params: SceneParams,
    /// Methods of run A and run B.
    pub methods: [Wall1dMethod; 2],
    /// Whether run B runs (A/B compare).
    pub compare: bool,
}

impl Default for Setup {
    fn default() -> Self {
        Self {
            params: SceneParams::default(),
            methods: [Wall1dMethod::Conventional, Wall1dMethod::Wtdr],
            compare: true,
        }
    }
}

impl Setup {
    /// The setup `session` runs.
    pub fn of(session: &Session) -> Self {
        Self {
            params: *session.params(),
            methods: session.methods(),
            compare: session.compare(),
        }
    }
}

/// Why a link was refused.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum LinkError {
    /// The string does not start with a version this build reads.
    Version(String),
    /// A part without `=`.
    NotKeyValue(String),
    /// A key this version does not know, or one of the other scene.
    UnknownKey {
        /// The key.
        key: String,
        /// The scene the link sets.
        scene: &'static str,
    },
    /// A key given twice.
    Repeated(String),
    /// No scene of that name.
    UnknownScene(String),
    /// No method of that name, or one the scene does not have.
    UnknownMethod(String),
    /// `m` with more than two methods.
    TooManyMethods(String),
    /// No estimator of that name, or a bad cut-off.
    UnknownEstimator(String),
    /// No hand model of that name.
    UnknownHand(String),
    /// A value that is not a finite number.
    NotANumber {
        /// The key.
        key: String,
        /// The text given.
        text: String,
    },
    /// A key the hand model needs is missing.
    Missing(&'static str),
    /// The scene refuses the parameters.
    Refused(wtdr_core::Error),
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinkError::Version(v) => write!(f, "link version '{v}' is not {VERSION}"),
            LinkError::NotKeyValue(p) => write!(f, "'{p}' is not key=value"),
            LinkError::UnknownKey { key, scene } => {
                write!(f, "unknown key '{key}' for scene {scene}")
            }
            LinkError::Repeated(k) => write!(f, "key '{k}' given twice"),
            LinkError::UnknownScene(s) => write!(f, "unknown scene '{s}'"),
            LinkError::UnknownMethod(m) => write!(f, "unknown method '{m}' for this scene"),
            LinkError::TooManyMethods(m) => write!(f, "m='{m}': at most two methods (A,B)"),
            LinkError::UnknownEstimator(e) => write!(f, "unknown estimator '{e}'"),
            LinkError::UnknownHand(h) => write!(f, "unknown hand '{h}' (force or impedance)"),
            LinkError::NotANumber { key, text } => {
                write!(f, "{key}: '{text}' is not a finite number")
            }
            LinkError::Missing(k) => write!(f, "key '{k}' is required by hand=impedance"),
            LinkError::Refused(e) => write!(f, "the scene refuses the setup: {e}"),
        }
    }
}

impl std::error::Error for LinkError {}

/// Shortest text that reads back to exactly `v` (the f32 fields stay short).
fn number(v: f64) -> String {
    if (v as f32) as f64 == v {
        format!("{}", v as f32)
    } else {
        format!("{v}")
    }
}

fn estimator(p: &SceneParams) -> Estimator {
    match p.kind {
        SceneKind::Wall1d => p.wall1d.controller.estimator,
        SceneKind::WallFollow => p.wall_follow.estimator,
    }
}

/// The link of `setup` (without the `#`).
pub fn to_fragment(setup: &Setup) -> String {
    let p = &setup.params;
    let mut out = format!(
        "{VERSION}&scene={}&m={}",
        p.kind.name(),
        setup.methods[0].name()
    );
    if setup.compare {
        out += &format!(",{}", setup.methods[1].name());
    }
    out += &match estimator(p) {
        Estimator::Filtered { cutoff_hz } => format!("&est=filtered:{}", number(cutoff_hz as f64)),
        e => format!("&est={}", e.name()),
    };
    if p.kind == SceneKind::Wall1d {
        out += match p.wall1d.hand {
            Hand::Force(_) => "&hand=force",
            Hand::Impedance { .. } => "&hand=impedance",
        };
    }
    for f in fields::of(p) {
        out += &format!("&{}={}", f.key, number((f.get)(p)));
    }
    out
}

fn method(name: &str, kind: SceneKind) -> Result<Wall1dMethod, LinkError> {
    Wall1dMethod::parse(name)
        .filter(|m| kind.methods().contains(m))
        .ok_or_else(|| LinkError::UnknownMethod(name.to_owned()))
}

fn parse_estimator(text: &str) -> Result<Estimator, LinkError> {
    let bad = || LinkError::UnknownEstimator(text.to_owned());
    match text.split_once(':') {
        None => match text {
            "backward" => Ok(Estimator::Backward),
            "tustin" => Ok(Estimator::Tustin),
            _ => Err(bad()),
        },
        Some(("filtered", f)) => match f.parse::<f32>() {
            Ok(cutoff_hz) if cutoff_hz.is_finite() => Ok(Estimator::Filtered { cutoff_hz }),
            _ => Err(bad()),
        },
        Some(_) => Err(bad()),
    }
}

/// The setup of `link` (a leading `#` is skipped), checked against the scene it sets.
pub fn from_fragment(link: &str) -> Result<Setup, LinkError> {
    let link = link.strip_prefix('#').unwrap_or(link);
    let mut parts = link.split('&');
    let version = parts.next().unwrap_or("");
    if version != VERSION {
        return Err(LinkError::Version(version.to_owned()));
    }
    let mut pairs: Vec<(&str, &str)> = Vec::new();
    for part in parts.filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| LinkError::NotKeyValue(part.to_owned()))?;
        if pairs.iter().any(|(seen, _)| *seen == k) {
            return Err(LinkError::Repeated(k.to_owned()));
        }
        pairs.push((k, v));
    }
    let value = |key: &str| pairs.iter().find(|(k, _)| *k == key).map(|(_, v)| *v);

    let mut setup = Setup::default();
    let p = &mut setup.params;
    if let Some(s) = value("scene") {
        p.kind = SceneKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| LinkError::UnknownScene(s.to_owned()))?;
    }
    if let Some(m) = value("m") {
        let names: Vec<&str> = m.split(',').collect();
        match names[..] {
            [a] => {
                setup.methods[0] = method(a, p.kind)?;
                setup.compare = false;
            }
            [a, b] => setup.methods = [method(a, p.kind)?, method(b, p.kind)?],
            _ => return Err(LinkError::TooManyMethods(m.to_owned())),
        }
    }
    if let Some(e) = value("est") {
        let e = parse_estimator(e)?;
        match p.kind {
            SceneKind::Wall1d => p.wall1d.controller.estimator = e,
            SceneKind::WallFollow => p.wall_follow.estimator = e,
        }
    }
    let mut known = vec!["scene", "m", "est"];
    if p.kind == SceneKind::Wall1d {
        known.push("hand");
        match value("hand") {
            None | Some("force") => {}
            Some("impedance") => {
                for key in ["m_h", "b_h", "k_h", "x_h"] {
                    if value(key).is_none() {
                        return Err(LinkError::Missing(key));
                    }
                }
                p.wall1d.hand = Hand::Impedance {
                    mass: 0.0,
                    damping: 0.0,
                    stiffness: 0.0,
                    setpoint: 0.0,
                };
            }
            Some(h) => return Err(LinkError::UnknownHand(h.to_owned())),
        }
    }
    let fields = fields::of(p);
    for (key, text) in &pairs {
        if known.contains(key) {
            continue;
        }
        let Some(field) = fields.iter().find(|f| f.key == *key) else {
            return Err(LinkError::UnknownKey {
                key: (*key).to_owned(),
                scene: p.kind.name(),
            });
        };
        let v = text
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| LinkError::NotANumber {
                key: (*key).to_owned(),
                text: (*text).to_owned(),
            })?;
        (field.set)(p, v);
    }
    // The scenes are the judges of their parameters: build both runs as the session would.
    let n = if setup.compare { 2 } else { 1 };
    for &m in &setup.methods[..n] {
        let mut probe = Session::new(setup.params).map_err(LinkError::Refused)?;
        probe
            .set_methods([m, m], false)
            .map_err(LinkError::Refused)?;
    }
    Ok(setup)
}

/// Makes the session run `setup` (from its start); says what happened on the message line.
pub fn apply(shared: &mut Shared, setup: &Setup) -> Result<(), wtdr_core::Error> {
    let r = {
        let mut s = shared.session();
        // The methods first when the scene changes: the old ones may not exist in the new one.
        s.set_methods(setup.methods, setup.compare)
            .and_then(|_| s.set_params(setup.params).map(|_| ()))
            .or_else(|_| {
                s.set_params(setup.params)?;
                s.set_methods(setup.methods, setup.compare)
            })
            .map(|()| s.reset())
    };
    match &r {
        Ok(()) => shared.notify("setup loaded from the link"),
        Err(e) => shared.refuse(format!("link refused: {e}")),
    }
    r
}

/// Label of the button that copies the current setup's link.
pub const COPY: &str = "Copy link";
/// Label of the button that loads the link typed into the box.
pub const LOAD: &str = "Load link";

/// The link box of the controls panel: the current setup as text, copy, and paste-and-load.
#[derive(Default)]
pub struct LinkBox {
    text: String,
    editing: bool,
}

impl LinkBox {
    /// Draws the box.
    pub fn ui(&mut self, ui: &mut egui::Ui, shared: &mut Shared) {
        let current = to_fragment(&Setup::of(&shared.session()));
        let label = ui.label("setup link");
        let resp = ui
            .add(
                egui::TextEdit::singleline(&mut self.text)
                    .desired_width(f32::INFINITY)
                    .hint_text("v1&scene=..."),
            )
            .labelled_by(label.id);
        if resp.has_focus() {
            self.editing = true;
        } else if !self.editing {
            self.text = current.clone();
        }
        ui.horizontal(|ui| {
            if ui
                .button(COPY)
                .on_hover_text("the scene, methods and parameters as one string")
                .clicked()
            {
                ui.ctx().copy_text(current.clone());
                self.text = current.clone();
                self.editing = false;
                shared.notify("setup link copied");
            }
            if ui
                .button(LOAD)
                .on_hover_text("paste a link into the field above, then load it")
                .clicked()
            {
                self.editing = false;
                match from_fragment(self.text.trim()) {
                    Ok(setup) => {
                        let _ = apply(shared, &setup);
                    }
                    Err(e) => shared.refuse(format!("link refused: {e}")),
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filtered_impedance_setup() -> Setup {
        let mut s = Setup::default();
        s.params.wall1d.controller.wave_impedance = 20.0;
        s.params.wall1d.controller.stiffness = 5000.0;
        s.params.wall1d.controller.estimator = Estimator::Filtered { cutoff_hz: 250.0 };
        s.params.wall1d.hand = Hand::Impedance {
            mass: 0.1,
            damping: 2.0,
            stiffness: 200.0,
            setpoint: 0.015,
        };
        s.methods = [Wall1dMethod::Tdpa, Wall1dMethod::Wtdr];
        s
    }

    #[test]
    fn round_trip_is_exact_for_both_scenes() {
        let mut wf = Setup::default();
        wf.params.kind = SceneKind::WallFollow;
        wf.params.wall_follow.brake_lag = 0.013;
        wf.params.wall_follow.wave_impedance = 1.0 / 3.0;
        wf.methods = [Wall1dMethod::TdpaVelocity, Wall1dMethod::Wtdr];
        wf.compare = false;
        for s in [Setup::default(), filtered_impedance_setup(), wf] {
            let text = to_fragment(&s);
            let back = from_fragment(&text).unwrap_or_else(|e| panic!("{text}: {e}"));
            // A single-method link does not carry method B: compare what the link sets.
            let n = if s.compare { 2 } else { 1 };
            assert_eq!(back.params, s.params, "{text}");
            assert_eq!(back.compare, s.compare, "{text}");
            assert_eq!(back.methods[..n], s.methods[..n], "{text}");
            assert_eq!(to_fragment(&back), text);
        }
    }

    #[test]
    fn the_documented_example_sets_what_it_says() {
        let s = from_fragment("#v1&scene=wall1d&m=wtdr&b=35&k=10000&T=0.001").unwrap();
        let c = s.params.wall1d.controller;
        assert_eq!(s.params.kind, SceneKind::Wall1d);
        assert_eq!((s.methods[0], s.compare), (Wall1dMethod::Wtdr, false));
        assert_eq!(
            (c.wave_impedance, c.stiffness, c.period),
            (35.0, 10000.0, 0.001)
        );
        assert!(to_fragment(&s).starts_with("v1&scene=wall1d&m=wtdr&"));
    }

    #[test]
    fn bad_links_are_refused_with_what_is_wrong() {
        let cases: [(&str, LinkError); 10] = [
            ("scene=wall1d", LinkError::Version("scene=wall1d".into())),
            ("v2&b=35", LinkError::Version("v2".into())),
            (
                "v1&colour=red",
                LinkError::UnknownKey {
                    key: "colour".into(),
                    scene: "wall1d",
                },
            ),
            (
                "v1&scene=wall1d&lag=0.01",
                LinkError::UnknownKey {
                    key: "lag".into(),
                    scene: "wall1d",
                },
            ),
            ("v1&b=35&b=36", LinkError::Repeated("b".into())),
            ("v1&b", LinkError::NotKeyValue("b".into())),
            (
                "v1&k=stiff",
                LinkError::NotANumber {
                    key: "k".into(),
                    text: "stiff".into(),
                },
            ),
            (
                "v1&k=inf",
                LinkError::NotANumber {
                    key: "k".into(),
                    text: "inf".into(),
                },
            ),
            // The two-link device has no physical damper: `damped` is a wall1d method.
            (
                "v1&scene=wall_follow&m=damped",
                LinkError::UnknownMethod("damped".into()),
            ),
            ("v1&hand=impedance&m_h=0.1", LinkError::Missing("b_h")),
        ];
        for (text, want) in cases {
            assert_eq!(from_fragment(text), Err(want), "{text}");
        }
        assert_eq!(
            from_fragment("v1&scene=wall2d"),
            Err(LinkError::UnknownScene("wall2d".into()))
        );
        assert_eq!(
            from_fragment("v1&est=kalman"),
            Err(LinkError::UnknownEstimator("kalman".into()))
        );
        assert_eq!(
            from_fragment("v1&m=wtdr,tdpa,conventional"),
            Err(LinkError::TooManyMethods("wtdr,tdpa,conventional".into()))
        );
    }

    #[test]
    fn values_the_scene_refuses_are_refused() {
        // A negative sample period and a zero device mass are not physical.
        for text in ["v1&T=-0.001", "v1&m_d=0"] {
            assert!(
                matches!(from_fragment(text), Err(LinkError::Refused(_))),
                "{text}: {:?}",
                from_fragment(text)
            );
        }
    }

    #[test]
    fn apply_makes_the_session_run_the_link() {
        let setup = filtered_impedance_setup();
        let mut shared = Shared::inline();
        apply(&mut shared, &setup).unwrap();
        assert_eq!(Setup::of(&shared.session()), setup);
    }
}
