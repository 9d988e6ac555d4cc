//! `wtdr scene`: run one scene (`wall1d`) with every parameter settable, write its table as CSV
//! (`-` for stdout) and optionally a PNG chart. The scene flags are shared with `wtdr sweep`.

use crate::cli_band::{Velocity, WallIntegrator};
use clap::{Args, ValueEnum};
use device_sim::wall1d::{Hand, Wall1d, Wall1dMethod, Wall1dParams, DEFAULT_DAMPED_DAMPING};
use device_sim::wall_follow::WallFollow;
use device_sim::{record, Scene};
use std::path::PathBuf;
use wtdr_core::controller::Params;
use wtdr_core::velocity::Estimator;
use wtdr_core::wall::Integrator;
use wtdr_report::chart::{self, Panel, Series};
use wtdr_report::reproduce::two_link::figure_chart;

/// Rendering method of `wall1d`, as the CLI names it.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MethodArg {
    /// The conventional sampled spring (fig. 5).
    Conventional,
    /// The conventional spring on a device with physical damping (--damping).
    Damped,
    /// Wave transformation with delayed reflection (fig. 9).
    Wtdr,
    /// The conventional spring with the time-domain passivity observer/controller.
    Tdpa,
    /// TDPA with Hannaford & Ryu's original velocity observer (baseline).
    TdpaVelocity,
}

impl MethodArg {
    fn method(self) -> Wall1dMethod {
        match self {
            MethodArg::Conventional => Wall1dMethod::Conventional,
            MethodArg::Damped => Wall1dMethod::Damped,
            MethodArg::Wtdr => Wall1dMethod::Wtdr,
            MethodArg::Tdpa => Wall1dMethod::Tdpa,
            MethodArg::TdpaVelocity => Wall1dMethod::TdpaVelocity,
        }
    }
}

/// Parameters of the `wall1d` scene (defaults: the paper's fig. 9a).
#[derive(Args, Debug, Clone)]
pub struct Wall1dArgs {
    /// Rendering method.
    #[arg(long, value_enum, default_value = "wtdr")]
    pub method: MethodArg,
    /// Wave impedance b, N·s/m (wtdr).
    #[arg(
        long,
        short = 'b',
        default_value_t = 35.0,
        allow_negative_numbers = true
    )]
    pub impedance: f64,
    /// Transmission delay T_d, s, a whole number of periods (wtdr).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub delay: f64,
    /// Device mass m_d, kg.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub mass: f64,
    /// Physical device damping b_d, N·s/m (default: 0, or 6 for --method damped).
    #[arg(long, allow_negative_numbers = true)]
    pub damping: Option<f64>,
    /// Wall stiffness k, N/m.
    #[arg(
        long,
        short = 'k',
        default_value_t = 10_000.0,
        allow_negative_numbers = true
    )]
    pub stiffness: f64,
    /// Virtual wall damping B, N·s/m.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub wall_damping: f64,
    /// Sample period T, s.
    #[arg(
        long,
        short = 'T',
        default_value_t = 1e-3,
        allow_negative_numbers = true
    )]
    pub period: f64,
    /// Velocity estimator.
    #[arg(long, value_enum, default_value = "tustin")]
    pub velocity: Velocity,
    /// Cut-off of the filtered estimator, Hz.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub cutoff: f32,
    /// Environment integrator (wtdr).
    #[arg(long, value_enum, default_value = "trapezoidal")]
    pub integrator: WallIntegrator,
    /// Encoder resolution, counts per metre (the finest the controller takes over the
    /// ±--position-limit range is 2^24 / limit).
    #[arg(long, default_value_t = 1.6e8, allow_negative_numbers = true)]
    pub counts_per_metre: f64,
    /// Position range, m: beyond it the controller faults.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub position_limit: f64,
    /// Force limit of the controller, N.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub force_limit: f64,
    /// Constant hand force, N (positive pushes into the wall).
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub hand_force: f64,
    /// Passive hand instead of a constant force: hand spring stiffness, N/m.
    #[arg(long, allow_negative_numbers = true)]
    pub hand_stiffness: Option<f64>,
    /// Passive hand: damping, N·s/m.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub hand_damping: f64,
    /// Passive hand: mass moving with the device, kg.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub hand_mass: f64,
    /// Passive hand: set point of the hand spring, m (default: where it pushes with --hand-force at x = 0).
    #[arg(long, allow_negative_numbers = true)]
    pub hand_setpoint: Option<f64>,
    /// Initial position, m (the wall surface is at 0).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub x0: f64,
    /// Initial velocity, m/s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub v0: f64,
}

/// `x` as the controller's `f32`, or an error naming the parameter if it does not fit.
pub(crate) fn to_f32(x: f64, name: &str) -> Result<f32, String> {
    let y = x as f32;
    if x.is_finite() && !y.is_finite() {
        return Err(format!("{name} = {x} does not fit the controller's f32"));
    }
    Ok(y)
}

impl Wall1dArgs {
    /// The scene parameters; the scene validates them (see [`Wall1d::new`]).
    pub fn params(&self) -> Result<Wall1dParams, String> {
        let method = self.method.method();
        let base = Wall1dParams::paper(method);
        let hand = match self.hand_stiffness {
            None => Hand::Force(self.hand_force),
            Some(ks) => Hand::Impedance {
                mass: self.hand_mass,
                damping: self.hand_damping,
                stiffness: ks,
                setpoint: self.hand_setpoint.unwrap_or(if ks > 0.0 {
                    self.hand_force / ks
                } else {
                    0.0
                }),
            },
        };
        let p = Wall1dParams {
            method,
            controller: Params {
                wave_impedance: to_f32(self.impedance, "impedance b")?,
                delay: to_f32(self.delay, "delay")?,
                stiffness: to_f32(self.stiffness, "stiffness k")?,
                wall_damping: to_f32(self.wall_damping, "wall damping")?,
                period: to_f32(self.period, "period T")?,
                estimator: match self.velocity {
                    Velocity::Tustin => Estimator::Tustin,
                    Velocity::Backward => Estimator::Backward,
                    Velocity::Filtered => Estimator::Filtered {
                        cutoff_hz: self.cutoff,
                    },
                },
                integrator: match self.integrator {
                    WallIntegrator::Trapezoidal => Integrator::Trapezoidal,
                    WallIntegrator::BackwardEuler => Integrator::BackwardEuler,
                },
                counts_per_unit: to_f32(self.counts_per_metre, "counts per metre")?,
                force_limit: to_f32(self.force_limit, "force limit")?,
                position_limit: to_f32(self.position_limit, "position limit")?,
                ..base.controller
            },
            mass: self.mass,
            device_damping: self.damping.unwrap_or(if method == Wall1dMethod::Damped {
                DEFAULT_DAMPED_DAMPING
            } else {
                0.0
            }),
            hand,
            x0: self.x0,
            v0: self.v0,
        };
        Wall1d::new(&p).map_err(|e| e.to_string())?;
        Ok(p)
    }
}

/// Arguments of `wtdr scene`.
#[derive(Args, Debug)]
pub struct SceneArgs {
    /// Scene name: wall1d, wall_follow.
    pub scene: String,
    #[command(flatten)]
    pub wall1d: Wall1dArgs,
    #[command(flatten)]
    pub wall_follow: crate::cli_wall_follow::WallFollowArgs,
    /// Simulated time, s.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Keep every N-th sample in the table.
    #[arg(long, default_value_t = 1)]
    pub every: usize,
    /// Write the table as CSV to this file (`-` for stdout).
    #[arg(long)]
    pub csv: Option<String>,
    /// Also draw the run as a PNG chart.
    #[arg(long)]
    pub png: Option<PathBuf>,
}

/// Scenes `wtdr scene` knows.
pub const SCENES: [&str; 2] = ["wall1d", "wall_follow"];

/// Runs `wtdr scene`.
pub fn run(a: &SceneArgs) -> Result<(), String> {
    let mut scene: Box<dyn Scene> = match a.scene.as_str() {
        "wall1d" => Box::new(Wall1d::new(&a.wall1d.params()?).map_err(|e| e.to_string())?),
        "wall_follow" => Box::new(
            WallFollow::new(&a.wall_follow.params(&a.wall1d, a.duration)?)
                .map_err(|e| e.to_string())?,
        ),
        other => {
            return Err(format!(
                "unknown scene '{other}' (known: {})",
                SCENES.join(", ")
            ))
        }
    };
    if !(a.duration.is_finite() && a.duration > 0.0 && a.duration <= 3600.0) {
        return Err(format!(
            "duration must be in (0, 3600] s, got {}",
            a.duration
        ));
    }
    if a.every == 0 {
        return Err("--every must be >= 1".into());
    }
    let table = record(scene.as_mut(), a.duration, a.every);
    match a.csv.as_deref() {
        Some("-") => table
            .write_csv(std::io::stdout().lock())
            .map_err(|e| format!("stdout: {e}"))?,
        Some(path) => table
            .write_csv_file(std::path::Path::new(path))
            .map_err(|e| format!("cannot write {path}: {e}"))?,
        None => {}
    }
    if let (Some(png), "wall_follow") = (&a.png, a.scene.as_str()) {
        let p = a.wall_follow.params(&a.wall1d, a.duration)?;
        let title = format!("wall_follow, {}", p.method.name());
        figure_chart(png, &title, &table, &p)
            .map_err(|e| format!("cannot write {}: {e}", png.display()))?;
    } else if let Some(png) = &a.png {
        let t = table.t();
        let col = |n: &str| table.column(n).unwrap_or(&[]);
        let panels = [
            (
                "Position",
                "x (m)",
                vec![("x", "x"), ("x_env", "environment")],
            ),
            (
                "Velocity",
                "xdot (m/s)",
                vec![("xdot", "exact"), ("xdot_est", "estimated")],
            ),
            (
                "Force",
                "f (N)",
                vec![("f", "f_d"), ("f_env", "environment")],
            ),
            ("Energy", "E (J)", vec![("energy", "plant side")]),
        ]
        .map(|(title, y, cols)| Panel {
            title: title.into(),
            y_label: y.into(),
            series: cols
                .into_iter()
                .map(|(c, name)| Series::new(name, t, col(c)))
                .collect(),
        });
        // The model's first clause fits a chart title; the whole model goes to stderr.
        let model = scene.model();
        let title = model.split(';').next().unwrap_or(scene.name());
        chart::line_panels(png, title, "t (s)", &panels, 2)
            .map_err(|e| format!("cannot write {}: {e}", png.display()))?;
    }
    if a.csv.as_deref() != Some("-") {
        eprintln!("{}", scene.model());
        eprintln!(
            "{} rows; final x = {:.6e} m, f = {:.6} N, energy = {:.6e} J",
            table.len(),
            table.last("x"),
            table.last("f"),
            table.last("energy")
        );
    }
    Ok(())
}
