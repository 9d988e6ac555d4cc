//! `wtdr scene`: run one scene (`wall1d`) with every parameter settable, write its table as CSV
//! (`-` for stdout) and optionally a PNG chart. The scene flags are shared with `wtdr sweep`.

use crate::args::{Given, Wall1dArgs, WallFollowArgs};
use clap::Args;
use device_sim::wall1d::Wall1d;
use device_sim::wall_follow::WallFollow;
use device_sim::{limits, record, Scene};
use std::path::PathBuf;
use wtdr_report::chart::{self, Panel, Series};
use wtdr_report::reproduce::two_link::figure_chart;

/// Arguments of `wtdr scene`.
#[derive(Args, Debug)]
#[command(after_help = STATUS_HELP)]
pub struct SceneArgs {
    /// Scene name: wall1d, wall_follow.
    pub scene: String,
    #[command(flatten)]
    pub wall1d: Wall1dArgs,
    #[command(flatten)]
    pub wall_follow: WallFollowArgs,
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

/// The `status` column, as `wtdr scene --help` documents it: the controller's flags
/// ([`wtdr_core::controller::Status`]), their sum as an integer.
pub const STATUS_HELP: &str = "\
The `status` column holds the controller's flags of each sample, added as bits:
  1  fault: the sample was refused (non-finite or out of range); the output is zero
  2  saturated: the output was clipped to its limit (--force-limit, or the brake current)
  4  contact: the device is in contact with the wall
e.g. 6 = in contact and saturated; 0 = free motion, output as computed.";

/// Scenes `wtdr scene` knows.
pub const SCENES: [&str; 2] = ["wall1d", "wall_follow"];

/// Runs `wtdr scene`.
pub fn run(a: &SceneArgs, given: &Given) -> Result<(), String> {
    match a.scene.as_str() {
        "wall1d" => a.wall1d.check_applies(given)?,
        "wall_follow" => a.wall_follow.check_applies(&a.wall1d, given)?,
        _ => {}
    }
    // Bounds first: nothing is built or allocated for a run the limits refuse.
    if !(a.duration.is_finite() && a.duration > 0.0 && a.duration <= 3600.0) {
        return Err(format!(
            "--duration must be in (0, 3600] s, got {}",
            a.duration
        ));
    }
    if a.every == 0 {
        return Err("--every must be >= 1".into());
    }
    let samples = limits::samples(a.duration, a.wall1d.wall.period, "--duration / --period")
        .map_err(|e| e.to_string())?;
    if a.scene == "wall_follow" {
        limits::substeps(a.wall_follow.substeps, samples).map_err(|e| e.to_string())?;
    }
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
    limits::rows(
        samples.div_ceil(a.every),
        limits::table_row_bytes(scene.columns().len()),
        "--duration / (--period * --every)",
    )
    .map_err(|e| e.to_string())?;
    let table = record(scene.as_mut(), a.duration, a.every);
    check_finite(&table)?;
    match a.csv.as_deref() {
        // A reader that stops early (`| head`) is not an error: end quietly, as Unix tools do.
        Some("-") => match table.write_csv(std::io::stdout().lock()) {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
            r => r.map_err(|e| format!("stdout: {e}"))?,
        },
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

/// An error naming the first non-finite value of `table`: a NaN or an infinity in a CSV is not a
/// result (e.g. `-b 3e38` overflows the controller's f32).
fn check_finite(table: &device_sim::Table) -> Result<(), String> {
    for name in table.names() {
        let Some(col) = table.column(name) else {
            continue;
        };
        if let Some(i) = col.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "the run gives a non-finite {name} = {} at t = {} s (row {i}): no CSV written; \
                 an input is too large for the controller's f32 or the run diverged",
                col[i],
                table.t()[i]
            ));
        }
    }
    Ok(())
}
