//! `wtdr scene wall_follow`: options of the two-link brake device scene (figs. 10-14) beyond the
//! ones it shares with `wall1d` (`--method`, `-b`, `-k`, `-T`, `--duration`).

use crate::cli_band::Velocity;
use crate::cli_scene::{MethodArg, Wall1dArgs};
use clap::{Args, ValueEnum};
use device_sim::wall_follow::WallFollowParams;
use wtdr_core::controller::Method;
use wtdr_core::two_link::Anchor;
use wtdr_core::velocity::Estimator;

/// Anchoring of the WTDR environment, as the CLI names it.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum AnchorArg {
    /// No anchor: the environment only follows the wave (drifts; free space rings).
    None,
    /// Put at the measured position (waves at free motion, no force) whenever outside the wall.
    FreeSpace,
    /// As free-space, but only once the environment has left the wall too.
    Released,
}

/// Options of `wall_follow` (defaults: `WallFollowParams::default()`).
#[derive(Args, Debug, Clone)]
pub struct WallFollowArgs {
    /// wall_follow: velocity estimate along the wall normal (the wall and WTDR see it).
    #[arg(long, value_enum, default_value = "filtered")]
    pub normal_velocity: Velocity,
    /// wall_follow: cut-off of the filtered normal-velocity estimate, Hz.
    #[arg(long, default_value_t = 300.0, allow_negative_numbers = true)]
    pub normal_cutoff: f32,
    /// wall_follow: cut-off of the filtered brake-shaft speed estimate (stick-slip), Hz.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub shaft_cutoff: f32,
    /// wall_follow: time constant of the brake torque, s.
    #[arg(long, default_value_t = 10e-3, allow_negative_numbers = true)]
    pub brake_lag: f64,
    /// wall_follow: largest brake torque, N·m.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub brake_torque: f64,
    /// wall_follow: force with which the hand presses into the wall, N.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub press_force: f64,
    /// wall_follow: stiffness of the hand toward its moving target, N/m.
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    pub grip_stiffness: f64,
    /// wall_follow: damping of the hand, N·s/m.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub grip_damping: f64,
    /// wall_follow: speed of the hand along +x, m/s.
    #[arg(long, default_value_t = 0.04, allow_negative_numbers = true)]
    pub hand_speed: f64,
    /// wall_follow: time at which the hand lets go of the wall, s (default: never).
    #[arg(long, allow_negative_numbers = true)]
    pub release_time: Option<f64>,
    /// wall_follow: encoder counts per brake-shaft revolution.
    #[arg(long, default_value_t = 10_000.0, allow_negative_numbers = true)]
    pub counts_per_rev: f64,
    /// wall_follow: factor on every mass and inertia of the arm.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub mass_scale: f64,
    /// wall_follow: anchoring of the WTDR environment.
    #[arg(long, value_enum, default_value = "free-space")]
    pub anchor: AnchorArg,
    /// wall_follow: integration steps per sample period.
    #[arg(long, default_value_t = 20)]
    pub substeps: usize,
    /// wall_follow: the controller does not read the hand force.
    #[arg(long)]
    pub no_hand_sensor: bool,
}

fn estimator(v: Velocity, cutoff: f32) -> Estimator {
    match v {
        Velocity::Tustin => Estimator::Tustin,
        Velocity::Backward => Estimator::Backward,
        Velocity::Filtered => Estimator::Filtered { cutoff_hz: cutoff },
    }
}

impl WallFollowArgs {
    /// The scene parameters; `WallFollow::new` validates them.
    pub fn params(&self, shared: &Wall1dArgs, duration: f64) -> Result<WallFollowParams, String> {
        let method = match shared.method {
            MethodArg::Conventional => Method::Conventional,
            MethodArg::Wtdr => Method::Wtdr,
            other => {
                return Err(format!(
                    "wall_follow renders with --method conventional or wtdr, not {other:?}"
                ))
            }
        };
        if !(self.mass_scale.is_finite() && self.mass_scale > 0.0) {
            return Err(format!("--mass-scale must be > 0, got {}", self.mass_scale));
        }
        let d = WallFollowParams::default();
        let s = self.mass_scale;
        Ok(WallFollowParams {
            method,
            wave_impedance: shared.impedance,
            stiffness: shared.stiffness,
            wall_damping: shared.wall_damping,
            period: shared.period,
            duration,
            link_mass: [d.link_mass[0] * s, d.link_mass[1] * s],
            handle_mass: d.handle_mass * s,
            rotor_inertia: d.rotor_inertia * s,
            brake_max_torque: self.brake_torque,
            brake_lag: self.brake_lag,
            counts_per_rev: self.counts_per_rev,
            hand_stiffness: self.grip_stiffness,
            hand_damping: self.grip_damping,
            press_force: self.press_force,
            hand_speed: self.hand_speed,
            release_time: self.release_time.unwrap_or(f64::INFINITY),
            hand_sensor: !self.no_hand_sensor,
            estimator: estimator(self.normal_velocity, self.normal_cutoff),
            shaft_estimator: Estimator::Filtered {
                cutoff_hz: self.shaft_cutoff,
            },
            anchor: match self.anchor {
                AnchorArg::None => Anchor::None,
                AnchorArg::FreeSpace => Anchor::FreeSpace,
                AnchorArg::Released => Anchor::Released,
            },
            substeps: self.substeps,
            ..d
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli_scene::SceneArgs;
    use clap::{FromArgMatches, Parser};

    #[derive(Parser)]
    struct Wrap {
        #[command(flatten)]
        scene: SceneArgs,
    }

    /// `wtdr scene wall_follow --method wtdr` with no other option runs the documented scene:
    /// every option's default is the field of `WallFollowParams::default()` it sets (the
    /// duration, which the CLI chooses, aside).
    #[test]
    fn cli_defaults_are_the_scene_defaults() {
        let m = <Wrap as clap::CommandFactory>::command()
            .try_get_matches_from(["wtdr", "wall_follow", "--method", "wtdr"])
            .unwrap();
        let a = Wrap::from_arg_matches(&m).unwrap().scene;
        let p = a.wall_follow.params(&a.wall1d, a.duration).unwrap();
        let d = WallFollowParams::default();
        assert_eq!(
            p,
            WallFollowParams {
                duration: a.duration,
                ..d
            }
        );
    }
}
