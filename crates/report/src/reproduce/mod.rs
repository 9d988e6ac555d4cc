//! `wtdr reproduce`: every figure and number of the paper that the project reproduces, written
//! as PNG + CSV with a `summary.json` and a `REPORT.md` that sets the paper beside the result.
//! The 1-DOF part (figs. 5, 8, 9a, 9b, eq. (29), the stability maps, accuracy against speed) is
//! [`one_dof`]; the two-link part (figs. 12, 14, the anchoring, the robustness sweeps) is
//! [`two_link`].

use crate::error::{write_error, Error};
use crate::markdown::Report;
use crate::summary::write_summary;
use device_sim::presets::{Preset, PresetScene};
use device_sim::wall1d::Wall1dMethod;
use device_sim::Table;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

pub mod one_dof;
pub mod two_link;
pub mod zwidth;

/// What to reproduce and how finely.
#[derive(Clone, Debug)]
pub struct Options {
    /// Output directory (created if missing).
    pub out: PathBuf,
    /// Map resolution `(nx, ny)` of each stability map.
    pub map_cells: (usize, usize),
    /// Points of the b/(kT) scan for the stable range at m_d = 1 kg.
    pub ratio_points: usize,
    /// Frequencies of the impedance error.
    pub impedance_freqs: usize,
    /// Controller steps timed per method.
    pub timing_samples: usize,
    /// Z-width chart resolution `(n_k, n_B)`.
    pub zwidth_cells: (usize, usize),
}

impl Options {
    /// The full reproduction into `out`.
    pub fn full(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            map_cells: (150, 100),
            ratio_points: 160,
            impedance_freqs: 16,
            timing_samples: 400_000,
            zwidth_cells: (25, 21),
        }
    }

    /// A small, fast variant (tests): coarse maps and scans, same files.
    pub fn quick(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            map_cells: (10, 6),
            ratio_points: 24,
            impedance_freqs: 4,
            timing_samples: 20_000,
            zwidth_cells: (6, 5),
        }
    }
}
/// Progress of the cell sweeps: called with `(cells done, cells in total)` of the current
/// stage after each cell, from any thread.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// Counts finished cells and reports each to a [`Progress`] callback.
pub(crate) struct Counter<'a> {
    done: AtomicUsize,
    total: usize,
    progress: Progress<'a>,
}

impl<'a> Counter<'a> {
    pub(crate) fn new(total: usize, progress: Progress<'a>) -> Self {
        Self {
            done: AtomicUsize::new(0),
            total,
            progress,
        }
    }

    pub(crate) fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        (self.progress)(done, self.total);
    }
}

/// Runs the whole reproduction into `opts.out`; returns the summary written to `summary.json`.
pub fn run(opts: &Options, progress: Progress<'_>) -> Result<Value, Error> {
    let out = &opts.out;
    create_out_dir(out)?;
    let (mut summary, mut report): (Value, Report) = one_dof::reproduce(opts, progress)?;
    let zwidth = zwidth::reproduce(out, opts.zwidth_cells, &mut report, progress)?;
    let two_link = two_link::reproduce(out, &mut report)?;
    if let Some(map) = summary.as_object_mut() {
        map.insert("zwidth".into(), zwidth);
        map.extend(two_link);
        let (version, commit) = crate::markdown::provenance();
        map.insert(
            "provenance".into(),
            serde_json::json!({ "tool": "wtdr reproduce", "version": version, "commit": commit }),
        );
    }
    let (json, md) = (out.join("summary.json"), out.join("REPORT.md"));
    write_summary(&json, &summary).map_err(write_error(&json))?;
    report.write(&md).map_err(write_error(&md))?;
    Ok(summary)
}

/// Draws the run `table` of `preset` as the chart of its figure, titled with the preset's title:
/// `wtdr reproduce` draws figs. 5, 9a, 9b, 12 and 14 with it, `wtdr scene --preset` every preset.
pub fn preset_chart(path: &Path, preset: &Preset, table: &Table) -> Result<(), Error> {
    match &preset.scene {
        PresetScene::Wall1d(p) => {
            one_dof::figure_chart(path, preset.title, table, p.method == Wall1dMethod::Wtdr)
        }
        PresetScene::WallFollow(p) => two_link::figure_chart(path, preset.title, table, p),
    }
}

/// The line under a figure of REPORT.md that gives the command regenerating it.
pub fn regenerate(command: &str) -> String {
    format!("*Regenerate:* `{command}`")
}

/// [`regenerate`] for the figure of the preset called `name` (`wtdr scene --preset`).
pub fn regenerate_preset(name: &str) -> String {
    regenerate(&format!(
        "wtdr scene --preset {name} --csv {name}.csv --png {name}.png"
    ))
}

/// The line under a figure that only the whole reproduction makes.
pub const REPRODUCE_ONLY: &str =
    "*Regenerate:* `wtdr reproduce --out DIR` (this figure has no command of its own)";

/// Creates `dir` if missing and checks that a file can be written in it.
pub(crate) fn create_out_dir(dir: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(dir).map_err(|source| Error::CreateDir {
        dir: dir.to_path_buf(),
        source,
    })?;
    let probe = dir.join(".wtdr-write-test");
    std::fs::write(&probe, b"").map_err(|source| Error::NotWritable {
        dir: dir.to_path_buf(),
        source,
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
