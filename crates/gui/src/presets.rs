//! The presets of `device-sim` (the paper's figures and the map corners the report discusses,
//! the same ones `wtdr reproduce` runs), with the methods the app compares them against.

use device_sim::presets::{self, PresetScene};
use device_sim::wall1d::Wall1dMethod;
use wtdr_core::controller::Method;

use crate::session::{SceneKind, SceneParams};

/// A preset as the app loads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// Name, as `device-sim` and the CLI spell it (`fig5`, ...).
    pub name: &'static str,
    /// One line on what it shows.
    pub about: &'static str,
    /// The scene's parameters.
    pub params: SceneParams,
    /// Method of run A (the preset's), and of run B: WTDR against the conventional wall.
    pub methods: (Wall1dMethod, Option<Wall1dMethod>),
}

/// The `wall1d` method name of a controller method (the two-link scene has no `damped`).
fn method_of(m: Method) -> Wall1dMethod {
    match m {
        Method::Conventional => Wall1dMethod::Conventional,
        Method::Wtdr => Wall1dMethod::Wtdr,
        Method::Tdpa => Wall1dMethod::Tdpa,
        Method::TdpaVelocity => Wall1dMethod::TdpaVelocity,
    }
}

/// The other side of the default comparison: conventional against WTDR.
fn other(m: Wall1dMethod) -> Wall1dMethod {
    if m == Wall1dMethod::Wtdr {
        Wall1dMethod::Conventional
    } else {
        Wall1dMethod::Wtdr
    }
}

/// Every preset of `device-sim`, in its order.
pub fn all() -> Vec<Preset> {
    presets::all()
        .into_iter()
        .map(|p| {
            let (params, a) = match p.scene {
                PresetScene::Wall1d(w) => (
                    SceneParams {
                        kind: SceneKind::Wall1d,
                        wall1d: w,
                        ..SceneParams::default()
                    },
                    w.method,
                ),
                PresetScene::WallFollow(w) => (
                    SceneParams {
                        kind: SceneKind::WallFollow,
                        wall_follow: w,
                        ..SceneParams::default()
                    },
                    method_of(w.method),
                ),
            };
            Preset {
                name: p.name,
                about: p.title,
                params,
                methods: (a, Some(other(a))),
            }
        })
        .collect()
}
