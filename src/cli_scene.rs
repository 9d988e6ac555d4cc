//! `wtdr scene`: run one scene (`wall1d`) with every parameter settable, write its table as CSV
//! (`-` for stdout) and optionally a PNG chart. The scene flags are shared with `wtdr sweep`.

use crate::args::{Given, Wall1dArgs, WallFollowArgs};
use clap::Args;
use device_sim::atomic::write_with;
use device_sim::scene::record_with;
use device_sim::table::CsvRows;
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
    /// Also draw the run as a PNG chart (its rows are then kept in memory, see --max-rows).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Most rows kept in memory, for --png (at most and by default the bound of
    /// device_sim::limits::MAX_ROWS); without --png no row is kept: the CSV is written as the
    /// rows are produced, whatever the duration.
    #[arg(long, default_value_t = limits::MAX_ROWS)]
    pub max_rows: u64,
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
    if a.max_rows > limits::MAX_ROWS {
        return Err(format!(
            "--max-rows {} is above the bound of {} rows a table may keep",
            a.max_rows,
            limits::MAX_ROWS
        ));
    }
    let Some(png) = &a.png else {
        // Nothing to keep: the rows go to the CSV (if any) as they are produced.
        return stream(a, scene.as_mut());
    };
    // The chart needs the whole run: only then are its rows kept, within the bound.
    limits::rows_within(
        samples.div_ceil(a.every),
        limits::table_row_bytes(scene.columns().len()),
        a.max_rows,
        "--png keeps --duration / (--period * --every)",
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
    if a.scene == "wall_follow" {
        let p = a.wall_follow.params(&a.wall1d, a.duration)?;
        let title = format!("wall_follow, {}", p.method.name());
        figure_chart(png, &title, &table, &p)
            .map_err(|e| format!("cannot write {}: {e}", png.display()))?;
    } else {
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
        summary(scene.as_ref(), table.len(), &|name: &str| table.last(name));
    }
    Ok(())
}

/// The model and the last row, on stderr.
fn summary(scene: &dyn Scene, rows: usize, last: &dyn Fn(&str) -> f64) {
    eprintln!("{}", scene.model());
    eprintln!(
        "{rows} rows; final x = {:.6e} m, f = {:.6} N, energy = {:.6e} J",
        last("x"),
        last("f"),
        last("energy")
    );
}

/// Why a streamed run stopped.
#[derive(Debug)]
enum StreamError {
    /// The run gave a non-finite value (the message names it).
    NonFinite(String),
    /// The CSV could not be written.
    Io(std::io::Error),
}

/// Runs `scene` with no rows kept: each row is checked and written to the CSV (if any) as it
/// is produced, so memory stays bounded whatever the duration. A file is still written
/// atomically: a run that fails leaves no file under the final name.
fn stream(a: &SceneArgs, scene: &mut dyn Scene) -> Result<(), String> {
    let names = device_sim::scene::schema(&*scene).names().to_vec();
    let mut last = vec![f64::NAN; names.len()];
    let mut rows = 0usize;
    let mut check = |t: f64, row: &[f64]| -> Result<(), StreamError> {
        if let Some(e) = non_finite(&names, t, row, rows) {
            return Err(StreamError::NonFinite(e));
        }
        last[0] = t;
        last[1..].copy_from_slice(row);
        rows += 1;
        Ok(())
    };
    let (duration, every) = (a.duration, a.every);
    let result = match a.csv.as_deref() {
        None => record_with(scene, duration, every, &mut check),
        Some("-") => {
            let shape = device_sim::scene::schema(&*scene);
            let out = std::io::BufWriter::new(std::io::stdout().lock());
            CsvRows::new(out, &shape)
                .map_err(StreamError::Io)
                .and_then(|mut csv| {
                    record_with(scene, duration, every, |t, row| {
                        check(t, row)?;
                        csv.push(t, row).map_err(StreamError::Io)
                    })?;
                    csv.finish().map(drop).map_err(StreamError::Io)
                })
        }
        Some(path) => {
            let shape = device_sim::scene::schema(&*scene);
            let mut stopped = None;
            let written = write_with(std::path::Path::new(path), |w| {
                let mut csv = CsvRows::new(w, &shape)?;
                let r = record_with(scene, duration, every, |t, row| {
                    check(t, row)?;
                    csv.push(t, row).map_err(StreamError::Io)
                });
                match r {
                    Ok(()) => csv.finish().map(drop),
                    Err(StreamError::Io(e)) => Err(e),
                    Err(e) => {
                        stopped = Some(e);
                        Err(std::io::Error::other("the run stopped"))
                    }
                }
            });
            match (stopped, written) {
                (Some(e), _) => Err(e),
                (None, r) => r.map_err(StreamError::Io),
            }
        }
    };
    match result {
        Ok(()) => {}
        // A reader that stops early (`| head`) is not an error: end quietly, as Unix tools do.
        Err(StreamError::Io(e))
            if a.csv.as_deref() == Some("-") && e.kind() == std::io::ErrorKind::BrokenPipe =>
        {
            return Ok(())
        }
        Err(StreamError::Io(e)) => {
            return Err(match a.csv.as_deref() {
                Some("-") | None => format!("stdout: {e}"),
                Some(path) => format!("cannot write {path}: {e}"),
            })
        }
        Err(StreamError::NonFinite(e)) => return Err(e),
    }
    if a.csv.as_deref() != Some("-") {
        let at = |name: &str| names.iter().position(|n| n == name);
        summary(scene, rows, &|name| at(name).map_or(f64::NAN, |i| last[i]));
    }
    Ok(())
}

/// The error for the first non-finite value of row `i` (time `t`, then `row` under `names[1..]`),
/// if any: a NaN or an infinity in a CSV is not a result.
fn non_finite(names: &[String], t: f64, row: &[f64], i: usize) -> Option<String> {
    let (j, v) = row.iter().enumerate().find(|(_, v)| !v.is_finite())?;
    Some(non_finite_message(&names[j + 1], *v, t, i))
}

fn non_finite_message(name: &str, value: f64, t: f64, i: usize) -> String {
    format!(
        "the run gives a non-finite {name} = {value} at t = {t} s (row {i}): no CSV written; \
         an input is too large for the controller's f32 or the run diverged"
    )
}

/// An error naming the first non-finite value of `table`: a NaN or an infinity in a CSV is not a
/// result (e.g. `-b 3e38` overflows the controller's f32).
fn check_finite(table: &device_sim::Table) -> Result<(), String> {
    for name in table.names() {
        let Some(col) = table.column(name) else {
            continue;
        };
        if let Some(i) = col.iter().position(|v| !v.is_finite()) {
            return Err(non_finite_message(name, col[i], table.t()[i], i));
        }
    }
    Ok(())
}
