//! The setup link names every numeric field of the controls panel by the panel's own key, for
//! both scenes and both hand models, and reads back what the panel shows.

use device_sim::wall1d::Hand;
use wtdr_gui::link;
use wtdr_gui::panels::controls::field_accessors;
use wtdr_gui::session::{SceneKind, SceneParams};

#[test]
fn the_link_keys_are_the_controls_keys() {
    let mut impedance = SceneParams::default();
    impedance.wall1d.hand = Hand::Impedance {
        mass: 0.1,
        damping: 2.0,
        stiffness: 200.0,
        setpoint: 0.015,
    };
    let wf = SceneParams {
        kind: SceneKind::WallFollow,
        ..SceneParams::default()
    };
    for p in [SceneParams::default(), impedance, wf] {
        let panel: Vec<(&str, f64)> = field_accessors(&p)
            .iter()
            .map(|f| (f.0, (f.1)(&p)))
            .collect();
        let linked: Vec<(&str, f64)> = link::field_keys(&p)
            .iter()
            .map(|f| (f.0, (f.1)(&p)))
            .collect();
        assert_eq!(linked, panel, "{:?}", p.kind);
    }
}
