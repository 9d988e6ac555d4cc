//! One-click scenes: the paper's figures and the stability-map corners the report discusses.

use device_sim::wall1d::{Wall1dMethod, Wall1dParams};
use device_sim::wall_follow::WallFollowParams;

use crate::session::{SceneKind, SceneParams};

/// A scene with the methods of run A and (optionally) run B.
pub struct Preset {
    /// Button label.
    pub name: &'static str,
    /// Tooltip: what the preset shows.
    pub about: &'static str,
    /// The scene's parameters.
    pub params: fn() -> SceneParams,
    /// Method of run A, and of run B when the preset compares two.
    pub methods: (Wall1dMethod, Option<Wall1dMethod>),
}

fn wall1d(p: Wall1dParams) -> SceneParams {
    SceneParams {
        kind: SceneKind::Wall1d,
        wall1d: p,
        ..SceneParams::default()
    }
}

fn wall_follow(p: WallFollowParams) -> SceneParams {
    SceneParams {
        kind: SceneKind::WallFollow,
        wall_follow: p,
        ..SceneParams::default()
    }
}

fn fig9b() -> SceneParams {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.controller.delay = 0.01;
    wall1d(p)
}

/// `wall1d` at the paper's `k` and `T` with `b = ratio · kT` and device mass `mass`.
fn corner(ratio: f32, mass: f64) -> SceneParams {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.controller.wave_impedance = ratio * p.controller.stiffness * p.controller.period;
    p.mass = mass;
    wall1d(p)
}

/// Every preset, in button order.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "fig. 5",
        about: "conventional wall, k = 10 kN/m, T = 1 ms, m_d = 1 kg, f_h = 3 N: the wall is active",
        params: || wall1d(Wall1dParams::paper(Wall1dMethod::Conventional)),
        methods: (Wall1dMethod::Conventional, Some(Wall1dMethod::Wtdr)),
    },
    Preset {
        name: "fig. 9a",
        about: "WTDR with b = 35 N·s/m, no delay: passive contact",
        params: || wall1d(Wall1dParams::paper(Wall1dMethod::Wtdr)),
        methods: (Wall1dMethod::Wtdr, Some(Wall1dMethod::Conventional)),
    },
    Preset {
        name: "fig. 9b",
        about: "WTDR with b = 35 N·s/m and a transmission delay T_d = 10 ms",
        params: fig9b,
        methods: (Wall1dMethod::Wtdr, None),
    },
    Preset {
        name: "fig. 12",
        about: "two-link brake device, conventional wall: the handle chatters along the wall",
        params: || wall_follow(WallFollowParams { method: wtdr_core::controller::Method::Conventional, ..WallFollowParams::default() }),
        methods: (Wall1dMethod::Conventional, Some(Wall1dMethod::Wtdr)),
    },
    Preset {
        name: "fig. 14",
        about: "two-link brake device through WTDR (b = 35 N·s/m): the handle follows the wall",
        params: || wall_follow(WallFollowParams::default()),
        methods: (Wall1dMethod::Wtdr, None),
    },
    Preset {
        name: "light device in band",
        about: "m_d = 5 g with b = kT, inside the passive band: unstable all the same (the band is not sufficient for light devices)",
        params: || corner(1.0, 0.005),
        methods: (Wall1dMethod::Wtdr, Some(Wall1dMethod::Conventional)),
    },
    Preset {
        name: "b below band",
        about: "m_d = 1 kg with b = 0.2 kT, below the passive band",
        params: || corner(0.2, 1.0),
        methods: (Wall1dMethod::Wtdr, Some(Wall1dMethod::Conventional)),
    },
    Preset {
        name: "b above band",
        about: "m_d = 1 kg with b = 5 kT, above the passive band",
        params: || corner(5.0, 1.0),
        methods: (Wall1dMethod::Wtdr, Some(Wall1dMethod::Conventional)),
    },
];
