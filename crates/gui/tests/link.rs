//! The setup link carries every numeric field of the controls panel under the key the link's
//! format documents (`link.rs`, "Format, version 1"), in the documented order, for both scenes
//! and both hand models, and a value set in any field comes back exactly from the link.

use device_sim::wall1d::Hand;
use wtdr_gui::link::{self, Setup};
use wtdr_gui::session::{SceneKind, SceneParams};
use wtdr_gui::{fields, link::from_fragment};

fn impedance() -> SceneParams {
    let mut p = SceneParams::default();
    p.wall1d.hand = Hand::Impedance {
        mass: 0.1,
        damping: 2.0,
        stiffness: 200.0,
        setpoint: 0.015,
    };
    p
}

fn wall_follow() -> SceneParams {
    SceneParams {
        kind: SceneKind::WallFollow,
        ..SceneParams::default()
    }
}

fn setup(params: SceneParams) -> Setup {
    Setup {
        params,
        ..Setup::default()
    }
}

/// The keys of a link, in the order written.
fn keys(text: &str) -> Vec<&str> {
    text.split('&')
        .skip(1)
        .map(|kv| kv.split_once('=').expect("key=value").0)
        .collect()
}

#[test]
fn the_link_writes_the_documented_keys_in_order() {
    // The key lists of the format's documentation, after `scene`, `m`, `est` (and `hand`).
    let cases = [
        (
            SceneParams::default(),
            "scene m est hand b k T B m_d b_d T_d enc f_h",
        ),
        (
            impedance(),
            "scene m est hand b k T B m_d b_d T_d enc m_h b_h k_h x_h",
        ),
        (
            wall_follow(),
            "scene m est b k T B lag brake mass press k_h b_h v_h enc",
        ),
    ];
    for (p, want) in cases {
        let text = link::to_fragment(&setup(p));
        assert!(text.starts_with("v1&"), "{text}");
        assert_eq!(keys(&text).join(" "), want, "{text}");
        let panel: Vec<&str> = fields::of(&p).iter().map(|f| f.key).collect();
        assert!(want.ends_with(&panel.join(" ")), "{panel:?} vs {want}");
    }
}

#[test]
fn a_value_set_in_any_panel_field_comes_back_from_the_link() {
    for p in [SceneParams::default(), impedance(), wall_follow()] {
        for f in fields::of(&p) {
            // Three quarters of the default (1e-3 for a zero default): a value the scene accepts
            // (a shorter period keeps the filter's cut-off below Nyquist), not the default.
            let mut q = p;
            let d = (f.get)(&p);
            let v = if d == 0.0 { 1e-3 } else { 0.75 * d };
            (f.set)(&mut q, v);
            let text = link::to_fragment(&setup(q));
            let back = from_fragment(&text).unwrap_or_else(|e| panic!("{}: {text}: {e}", f.key));
            assert_eq!((f.get)(&back.params), (f.get)(&q), "{}: {text}", f.key);
            assert_ne!((f.get)(&back.params), (f.get)(&p), "{}: {text}", f.key);
            assert_eq!(back.params, q, "{}: {text}", f.key);
        }
    }
}
