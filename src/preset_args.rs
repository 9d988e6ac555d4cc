//! A preset as a command line: the `wtdr scene` options that set its scene and duration from
//! the CLI's defaults, so that a preset can be varied from where it stands. Each line is checked
//! by parsing it back: it is given only when it rebuilds the preset's parameters exactly.

use crate::args::{SceneName, Wall1dArgs, WallFollowArgs};
use clap::{FromArgMatches, Parser};
use device_sim::presets::{Preset, PresetScene};
use device_sim::table::f32_decimal;
use device_sim::wall1d::{Hand, Wall1dParams};
use wtdr_core::velocity::Estimator;

/// The scene options as `wtdr scene` flattens them, to parse a line back.
#[derive(Parser)]
struct SceneOptions {
    #[command(flatten)]
    wall1d: Wall1dArgs,
    #[command(flatten)]
    wall_follow: WallFollowArgs,
}

/// Parses the scene options `words` (no program name).
fn parse(words: &[String]) -> Option<SceneOptions> {
    let args = std::iter::once("wtdr".to_string()).chain(words.iter().cloned());
    let m = <SceneOptions as clap::CommandFactory>::command()
        .try_get_matches_from(args)
        .ok()?;
    SceneOptions::from_arg_matches(&m).ok()
}

/// `wtdr scene NAME OPTIONS` that runs `preset` (its scene and duration), or `None` when the
/// options cannot set its parameters exactly.
pub fn command_line(preset: &Preset) -> Option<String> {
    let (scene, words) = match &preset.scene {
        PresetScene::Wall1d(p) => (SceneName::Wall1d, wall1d_words(p)?),
        PresetScene::WallFollow(p) => {
            let words = vec!["--method".to_string(), p.method.name().to_string()];
            let o = parse(&words)?;
            let rebuilt = o.wall_follow.params(&o.wall1d, preset.duration).ok()?;
            (rebuilt == *p).then_some((SceneName::WallFollow, words))?
        }
    };
    Some(format!(
        "wtdr scene {} {} --duration {}",
        scene.name(),
        words.join(" "),
        preset.duration
    ))
}

/// The options that set `p` from the CLI's defaults for its method, checked by parsing them
/// back.
fn wall1d_words(p: &Wall1dParams) -> Option<Vec<String>> {
    let method = ["--method".to_string(), p.method.name().to_string()];
    let d = parse(&method)?.wall1d.params().ok()?;
    let mut w: Vec<String> = method.to_vec();
    let mut flag = |name: &str, value: String| {
        w.push(name.to_string());
        w.push(value);
    };
    // The controller's f32 parameters, then the plant's f64 ones, by the option that sets each.
    type Get<T> = fn(&Wall1dParams) -> T;
    let singles: [(&str, Get<f32>); 8] = [
        ("-b", |p| p.controller.wave_impedance),
        ("--delay", |p| p.controller.delay),
        ("-k", |p| p.controller.stiffness),
        ("-T", |p| p.controller.period),
        ("--wall-damping", |p| p.controller.wall_damping),
        ("--force-limit", |p| p.controller.force_limit),
        ("--counts-per-metre", Wall1dParams::counts_per_metre),
        ("--position-limit", Wall1dParams::position_limit),
    ];
    for (name, get) in singles {
        if get(p) != get(&d) {
            flag(name, f32_decimal(get(p)).to_string());
        }
    }
    let doubles: [(&str, Get<f64>); 4] = [
        ("--mass", |p| p.mass),
        ("--damping", |p| p.device_damping),
        ("--x0", |p| p.x0),
        ("--xdot0", |p| p.xdot0),
    ];
    for (name, get) in doubles {
        if get(p) != get(&d) {
            flag(name, get(p).to_string());
        }
    }
    let (c, dc) = (&p.controller, &d.controller);
    if c.estimator != dc.estimator {
        flag("--velocity", c.estimator.name().to_string());
        if let Estimator::Filtered { cutoff_hz } = c.estimator {
            flag("--cutoff", f32_decimal(cutoff_hz).to_string());
        }
    }
    if c.integrator != dc.integrator {
        flag("--integrator", c.integrator.name().to_string());
    }
    if let Hand::Force(f) = p.hand {
        if p.hand != d.hand {
            flag("--hand-force", f.to_string());
        }
    }
    if let Hand::Impedance { mass, damping, .. } = p.hand {
        flag("--hand-mass", mass.to_string());
        flag("--hand-damping", damping.to_string());
    }
    if let Hand::Impedance {
        stiffness,
        setpoint,
        ..
    } = p.hand
    {
        flag("--hand-stiffness", stiffness.to_string());
        flag("--hand-setpoint", setpoint.to_string());
    }
    let rebuilt = parse(&w)?.wall1d.params().ok()?;
    (rebuilt == *p).then_some(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every preset has a command line, and it rebuilds the preset (checked inside
    /// [`command_line`], which gives none otherwise); fig. 9b's is WTDR with its 10 ms delay for
    /// 10 s, as presets.rs defines it.
    #[test]
    fn every_preset_has_its_command_line() {
        for p in device_sim::presets::all() {
            assert!(command_line(&p).is_some(), "{}", p.name);
        }
        let fig9b = command_line(&device_sim::presets::fig9b()).unwrap();
        assert_eq!(
            fig9b,
            "wtdr scene wall1d --method wtdr --delay 0.01 --duration 10"
        );
    }
}
