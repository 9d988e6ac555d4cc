//! `wtdr scene`: run one scene (`wall1d`, `wall_follow`) with every parameter settable, or a
//! named preset (`--preset fig9b`) exactly as `wtdr reproduce` runs it; write its table as CSV
//! (`-` for stdout) and optionally a PNG chart. The scene flags are shared with `wtdr pil` and
//! (those of `wall1d`) `wtdr sweep`.

use crate::args::{
    Given, SceneName, Wall1dArgs, WallFollowArgs, SHARED_HEADING, WALL1D_ONLY_IDS, WALL_FOLLOW_IDS,
};
use clap::Args;
use device_sim::atomic::write_with;
use device_sim::presets::{self, Preset};
use device_sim::scene::record_with;
use device_sim::table::CsvRows;
use device_sim::wall1d::{Wall1d, Wall1dMethod};
use device_sim::wall_follow::WallFollow;
use device_sim::{limits, record, Scene};
use std::path::PathBuf;
use wtdr_report::reproduce::one_dof::figure_chart as wall1d_figure_chart;
use wtdr_report::reproduce::preset_chart;
use wtdr_report::reproduce::two_link::figure_chart;

/// Help heading of the run length and the output options.
const OUTPUT_HEADING: &str = "Run and output";

/// Arguments of `wtdr scene`.
#[derive(Args, Debug)]
#[command(after_help = after_help(), after_long_help = columns_help())]
pub struct SceneArgs {
    /// Scene: wall1d or wall_follow (or --preset instead).
    #[arg(value_enum, required_unless_present = "preset")]
    pub scene: Option<SceneName>,
    /// A preset instead of a scene: a paper figure or a map corner, run as `wtdr reproduce` runs
    /// it, duration included (its CSV is reproduce's byte for byte, --png draws reproduce's
    /// chart). Of the options only --every, --csv, --png and --max-rows go with it (another is
    /// refused, naming the equivalent `wtdr scene` line to vary it from).
    #[arg(
        long,
        conflicts_with = "scene",
        value_parser = clap::builder::PossibleValuesParser::new(presets::all().iter().map(|p| p.name)),
        help_heading = OUTPUT_HEADING
    )]
    pub preset: Option<String>,
    #[command(flatten, next_help_heading = SHARED_HEADING)]
    pub wall1d: Wall1dArgs,
    #[command(flatten)]
    pub wall_follow: WallFollowArgs,
    /// Simulated time, s.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true, help_heading = OUTPUT_HEADING)]
    pub duration: f64,
    /// Keep every N-th sample in the table.
    #[arg(long, default_value_t = 1, help_heading = OUTPUT_HEADING)]
    pub every: usize,
    /// Write the table as CSV to this file (`-` for stdout).
    #[arg(long, help_heading = OUTPUT_HEADING)]
    pub csv: Option<String>,
    /// Also draw the run as a PNG chart to this file (not stdout; its rows are then kept in
    /// memory, see --max-rows).
    #[arg(long, help_heading = OUTPUT_HEADING)]
    pub png: Option<PathBuf>,
    /// Most rows kept in memory, for --png (at most and by default the bound of
    /// device_sim::limits::MAX_ROWS); without --png no row is kept: the CSV is written as the
    /// rows are produced, whatever the duration.
    #[arg(long, default_value_t = limits::MAX_ROWS, help_heading = OUTPUT_HEADING)]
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

/// The short help's closing part: the status bits, and where the columns are listed.
fn after_help() -> String {
    format!(
        "{STATUS_HELP}\n`wtdr scene --help` lists every column with its unit (so does \
         docs/csv-columns.md)."
    )
}

/// The long help's closing part: every column of the two scenes' tables with its unit, from the
/// one dictionary ([`device_sim::columns`]), then [`STATUS_HELP`]'s bits.
pub fn columns_help() -> String {
    let mut s = String::new();
    for scene in [SceneName::Wall1d, SceneName::WallFollow] {
        if let Some(doc) = device_sim::columns::for_scene(scene.name()) {
            s.push_str(&format!(
                "Columns of the CSV of {} (docs/csv-columns.md):\n{}\n",
                scene.name(),
                doc.text()
            ));
        }
    }
    s.push_str(STATUS_HELP);
    s
}

/// The options that set a scene's parameters (clap ids): with `--preset` none of them applies.
fn scene_parameter_ids() -> impl Iterator<Item = &'static str> {
    [
        "method",
        "impedance",
        "stiffness",
        "period",
        "rate",
        "wall_damping",
        "duration",
    ]
    .into_iter()
    .chain(WALL1D_ONLY_IDS)
    .chain(WALL_FOLLOW_IDS)
}

/// What one `wtdr scene` run simulates: the scene, its run length, and the preset it is (if
/// any).
struct Run {
    scene: Box<dyn Scene>,
    duration: f64,
    preset: Option<Preset>,
}

/// The run the arguments ask for, after the checks that need no scene: the options that apply,
/// the run length and the row bounds. Nothing is built or allocated for a run the limits refuse.
fn plan(a: &SceneArgs, given: &Given) -> Result<Run, String> {
    if a.every == 0 {
        return Err("--every must be >= 1".into());
    }
    if a.png.as_deref() == Some(std::path::Path::new("-")) {
        return Err(
            "--png -: a PNG chart cannot go to stdout; give a file name (the CSV can: --csv -)"
                .into(),
        );
    }
    if a.max_rows > limits::MAX_ROWS {
        return Err(format!(
            "--max-rows {} is above the bound of {} rows a table may keep",
            a.max_rows,
            limits::MAX_ROWS
        ));
    }
    if let Some(name) = &a.preset {
        let preset = presets::by_name(name).ok_or_else(|| format!("unknown preset '{name}'"))?;
        let ids: Vec<&str> = scene_parameter_ids().collect();
        let vary = match crate::preset_args::command_line(&preset) {
            Some(line) => format!("to vary them, start from `{line}`"),
            None => "to vary them, run `wtdr scene wall1d|wall_follow` with the options".into(),
        };
        given.refuse(
            &ids,
            &format!(
                "--preset {name} runs the preset's own parameters and duration, as `wtdr \
                 reproduce` does; {vary}"
            ),
        )?;
        let scene = preset.build().map_err(|e| e.to_string())?;
        let substeps = preset.wall_follow().map(|p| p.substeps);
        check_run(preset.duration, scene.period(), substeps)?;
        return Ok(Run {
            scene,
            duration: preset.duration,
            preset: Some(preset),
        });
    }
    let Some(name) = a.scene else {
        return Err("name a scene (wall1d, wall_follow) or a --preset".into());
    };
    match name {
        SceneName::Wall1d => a.wall1d.check_applies(given)?,
        SceneName::WallFollow => a.wall_follow.check_applies(&a.wall1d, given)?,
    }
    if !(a.duration.is_finite() && a.duration > 0.0 && a.duration <= 3600.0) {
        return Err(format!(
            "--duration must be in (0, 3600] s, got {}",
            a.duration
        ));
    }
    let substeps = (name == SceneName::WallFollow).then_some(a.wall_follow.substeps);
    check_run(a.duration, a.wall1d.wall.period(), substeps)?;
    let scene: Box<dyn Scene> = match name {
        SceneName::Wall1d => Box::new(Wall1d::new(&a.wall1d.params()?).map_err(|e| e.to_string())?),
        SceneName::WallFollow => Box::new(
            WallFollow::new(&a.wall_follow.params(&a.wall1d, a.duration)?)
                .map_err(|e| e.to_string())?,
        ),
    };
    Ok(Run {
        scene,
        duration: a.duration,
        preset: None,
    })
}

/// The bounds of a run of `duration` s at `period` s (with `substeps` integration steps per
/// sample for `wall_follow`).
fn check_run(duration: f64, period: f64, substeps: Option<usize>) -> Result<(), String> {
    let samples =
        limits::samples(duration, period, "--duration / --period").map_err(|e| e.to_string())?;
    if let Some(n) = substeps {
        limits::substeps(n, samples).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Runs `wtdr scene`.
pub fn run(a: &SceneArgs, given: &Given) -> Result<(), String> {
    let Run {
        mut scene,
        duration,
        preset,
    } = plan(a, given)?;
    let Some(png) = &a.png else {
        // Nothing to keep: the rows go to the CSV (if any) as they are produced.
        return stream(a, scene.as_mut(), duration);
    };
    // The chart needs the whole run: only then are its rows kept, within the bound.
    let samples = device_sim::scene::steps_for(duration, scene.period());
    limits::rows_within(
        samples.div_ceil(a.every),
        limits::table_row_bytes(scene.columns().len()),
        a.max_rows,
        "--png keeps --duration / (--period * --every)",
    )
    .map_err(|e| e.to_string())?;
    let table = record(scene.as_mut(), duration, a.every);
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
    let cannot = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", png.display());
    if let Some(preset) = &preset {
        preset_chart(png, preset, &table).map_err(|e| cannot(&e))?;
    } else if a.scene == Some(SceneName::WallFollow) {
        let p = a.wall_follow.params(&a.wall1d, duration)?;
        let title = format!("wall_follow, {}", p.method.name());
        figure_chart(png, &title, &table, &p).map_err(|e| cannot(&e))?;
    } else {
        // The chart of figs. 5, 9a and 9b, as `reproduce` draws them (the waves for WTDR).
        // The model's first clause fits a chart title; the whole model goes to stderr.
        let model = scene.model();
        let title = model.split(';').next().unwrap_or(scene.name());
        let waves = a.wall1d.method.method() == Wall1dMethod::Wtdr;
        wall1d_figure_chart(png, title, &table, waves).map_err(|e| cannot(&e))?;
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
fn stream(a: &SceneArgs, scene: &mut dyn Scene, duration: f64) -> Result<(), String> {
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
    let every = a.every;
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Wrap {
        #[command(flatten)]
        scene: SceneArgs,
    }

    /// With `--preset` every option but the output ones is refused: each option of `wtdr scene`
    /// is either an output option or in [`scene_parameter_ids`], so that an option added to a
    /// scene is refused with a preset too.
    #[test]
    fn every_scene_option_is_refused_with_a_preset() {
        let output = ["scene", "preset", "every", "csv", "png", "max_rows", "help"];
        let refused: Vec<&str> = scene_parameter_ids().collect();
        for arg in <Wrap as clap::CommandFactory>::command().get_arguments() {
            let id = arg.get_id().as_str();
            assert!(
                output.contains(&id) || refused.contains(&id),
                "{id} is neither an output option nor refused with --preset"
            );
        }
    }
}
