//! The paper's figure scenes and the stability-map corners the report discusses, as named
//! presets: parameters and run length in one place, for the report and the app alike.
//!
//! | name | scene | what it shows |
//! |---|---|---|
//! | `fig5` | `wall1d`, conventional wall, 2 s | the sampled spring generates energy |
//! | `fig9a` | `wall1d`, WTDR b = 35, 2 s | WTDR settles at the hand force |
//! | `fig9b` | `wall1d`, WTDR b = 35, `T_d` = 10 ms, 10 s | the delay drifts into an offset |
//! | `fig12` | `wall_follow`, conventional | the brake device chatters |
//! | `fig14` | `wall_follow`, WTDR | WTDR follows the wall |
//! | `light_in_band` | `wall1d`, 5 g, b = kT | inside eq. (29)'s band, yet unstable |
//! | `heavy_above_band` | `wall1d`, 1 kg, b = 30 kT | far above the band, yet stable |

use crate::scene::{record, Scene};
use crate::stability::perturbed_equilibrium;
use crate::table::Table;
use crate::wall1d::{Wall1d, Wall1dMethod, Wall1dParams};
use crate::wall_follow::{WallFollow, WallFollowParams};
use wtdr_core::controller::Method;
use wtdr_core::Error;

/// Length of the figure runs of `wall1d`, s (fig. 5's "first 2 s").
pub const FIGURE_DURATION: f64 = 2.0;
/// Length of the fig. 9b run, s: long enough for its slow oscillation to settle.
pub const FIG9B_DURATION: f64 = 10.0;
/// Transmission delay of fig. 9b, s.
pub const FIG9B_DELAY: f32 = 0.01;
/// Length of each stability run of the maps, s.
pub const MAP_DURATION: f64 = 3.0;

/// The parameters of a preset's scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PresetScene {
    /// A `wall1d` scene.
    Wall1d(Wall1dParams),
    /// A `wall_follow` scene.
    WallFollow(WallFollowParams),
}

/// A named scene with its run length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// Short name (`fig5`, ...), as the CLI and the app list it.
    pub name: &'static str,
    /// One line on what the preset shows: the title of its chart.
    pub title: &'static str,
    /// The scene's parameters.
    pub scene: PresetScene,
    /// Run length, s.
    pub duration: f64,
}

impl Preset {
    /// The scene at its start.
    pub fn build(&self) -> Result<Box<dyn Scene>, Error> {
        Ok(match &self.scene {
            PresetScene::Wall1d(p) => Box::new(Wall1d::new(p)?),
            PresetScene::WallFollow(p) => Box::new(WallFollow::new(p)?),
        })
    }

    /// The whole run, every sample kept.
    pub fn record(&self) -> Result<Table, Error> {
        let mut scene = self.build()?;
        Ok(record(scene.as_mut(), self.duration, 1))
    }

    /// The `wall1d` parameters, if the preset is a `wall1d` scene.
    pub fn wall1d(&self) -> Option<&Wall1dParams> {
        match &self.scene {
            PresetScene::Wall1d(p) => Some(p),
            PresetScene::WallFollow(_) => None,
        }
    }

    /// The `wall_follow` parameters, if the preset is a `wall_follow` scene.
    pub fn wall_follow(&self) -> Option<&WallFollowParams> {
        match &self.scene {
            PresetScene::WallFollow(p) => Some(p),
            PresetScene::Wall1d(_) => None,
        }
    }
}

/// Fig. 5: the conventional wall (caption values: k = 10 kN/m, T = 1 ms, m_d = 1 kg, f_h = 3 N).
pub fn fig5() -> Preset {
    Preset {
        name: "fig5",
        title: "Fig. 5: conventional wall (k = 10 kN/m, T = 1 ms, m_d = 1 kg, f_h = 3 N)",
        scene: PresetScene::Wall1d(Wall1dParams::paper(Wall1dMethod::Conventional)),
        duration: FIGURE_DURATION,
    }
}

/// Fig. 9a: WTDR with b = 35 N·s/m and no delay.
pub fn fig9a() -> Preset {
    Preset {
        name: "fig9a",
        title:
            "Fig. 9a: WTDR, b = 35 N·s/m, no delay (k = 10 kN/m, T = 1 ms, m_d = 1 kg, f_h = 3 N)",
        scene: PresetScene::Wall1d(Wall1dParams::paper(Wall1dMethod::Wtdr)),
        duration: FIGURE_DURATION,
    }
}

/// Fig. 9b: WTDR with b = 35 N·s/m and a transmission delay of 10 ms.
pub fn fig9b() -> Preset {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.controller.delay = FIG9B_DELAY;
    Preset {
        name: "fig9b",
        title: "Fig. 9b: WTDR, b = 35 N·s/m, transmission delay T_d = 10 ms",
        scene: PresetScene::Wall1d(p),
        duration: FIG9B_DURATION,
    }
}

/// The default `wall_follow` scene rendered with `method`.
fn wall_follow_figure(name: &'static str, title: &'static str, method: Method) -> Preset {
    let p = WallFollowParams {
        method,
        ..WallFollowParams::default()
    };
    Preset {
        name,
        title,
        scene: PresetScene::WallFollow(p),
        duration: p.duration,
    }
}

/// Fig. 12: the conventional interface on the passive brake device (the default scene).
pub fn fig12() -> Preset {
    wall_follow_figure(
        "fig12",
        "Fig. 12: conventional interface, passive brake device",
        Method::Conventional,
    )
}

/// Fig. 14: the passive brake device through WTDR (the default scene).
pub fn fig14() -> Preset {
    wall_follow_figure(
        "fig14",
        "Fig. 14: through WTDR, passive brake device",
        Method::Wtdr,
    )
}

/// A stability run of `wall1d` with WTDR at `b = ratio · kT` and device mass `mass` (kg), from
/// the perturbed equilibrium of the maps.
fn map_cell(mass: f64, ratio: f64) -> Wall1dParams {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.mass = mass;
    let kt = p.controller.stiffness as f64 * p.controller.period as f64;
    p.controller.wave_impedance = (ratio * kt) as f32;
    perturbed_equilibrium(&mut p);
    p
}

/// A light device inside eq. (29)'s band: 5 g at b = kT, which the closed loop does not hold.
pub fn light_in_band() -> Preset {
    Preset {
        name: "light_in_band",
        title: "WTDR, m_d = 5 g at b = kT: inside the band, unstable",
        scene: PresetScene::Wall1d(map_cell(0.005, 1.0)),
        duration: MAP_DURATION,
    }
}

/// The paper's 1 kg device far above eq. (29)'s band, b = 30 kT: the band is not necessary.
pub fn heavy_above_band() -> Preset {
    Preset {
        name: "heavy_above_band",
        title: "WTDR, m_d = 1 kg at b = 30 kT: above the band, stable",
        scene: PresetScene::Wall1d(map_cell(1.0, 30.0)),
        duration: MAP_DURATION,
    }
}

/// Every preset, figures first.
pub fn all() -> Vec<Preset> {
    vec![
        fig5(),
        fig9a(),
        fig9b(),
        fig12(),
        fig14(),
        light_in_band(),
        heavy_above_band(),
    ]
}

/// The preset called `name`.
pub fn by_name(name: &str) -> Option<Preset> {
    all().into_iter().find(|p| p.name == name)
}
