//! `wtdr reproduce --out DIR`: the paper's 1-DOF figures (5, 8, 9a, 9b, eq. (29)), the
//! stability maps and accuracy against speed, the two-link figures (12, 14) with the anchoring
//! and robustness sweeps, as PNG + CSV, with `summary.json` and `REPORT.md`.

use crate::progress::CellBar;
use clap::Args;
use std::path::{Path, PathBuf};
use wtdr_report::reproduce::{run as reproduce, Options};

/// Arguments of `wtdr reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Output directory (created if missing).
    #[arg(long, default_value = "reproduce-out")]
    pub out: PathBuf,
    /// Coarse maps and scans (seconds instead of tens of seconds); same files.
    #[arg(long)]
    pub quick: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `wtdr reproduce`.
pub fn run(a: &ReproduceArgs) -> Result<(), String> {
    // Every file goes into a fresh folder beside --out, which replaces --out only once the whole
    // run has succeeded: a failed run never leaves old and new files mixed.
    let staging = sibling(&a.out, "partial")?;
    if staging.exists() {
        std::fs::remove_dir_all(&staging)
            .map_err(|e| format!("cannot clear {}: {e}", staging.display()))?;
    }
    let opts = if a.quick {
        Options::quick(&staging)
    } else {
        Options::full(&staging)
    };
    let start = std::time::Instant::now();
    let bar = CellBar::new(!a.quiet);
    let s = match reproduce(&opts, &|done, total| bar.update(done, total)) {
        Ok(s) => s,
        Err(e) => {
            let incomplete = sibling(&a.out, "incomplete")?;
            let _ = std::fs::remove_dir_all(&incomplete);
            let kept = match std::fs::rename(&staging, &incomplete) {
                Ok(()) => format!("the partial output is in {}", incomplete.display()),
                Err(_) => format!("the partial output is in {}", staging.display()),
            };
            return Err(format!("{e}; {} is unchanged, {kept}", a.out.display()));
        }
    };
    replace_dir(&staging, &a.out)?;
    // Four significant digits: what the report itself prints (summary.json keeps them all).
    let num = |v: &serde_json::Value| {
        v.as_f64()
            .map_or_else(|| "none".to_string(), |x| format!("{x:.4}"))
    };
    println!(
        "eq. (29) band: {} < b/(kT) < {}",
        num(&s["band"]["b_min_ratio"]),
        num(&s["band"]["b_max_ratio"])
    );
    println!(
        "fig. 5: min energy {} J; fig. 9a: min energy {} J, settling {} s; fig. 9b: settling {} s",
        num(&s["fig5"]["min_energy"]),
        num(&s["fig9a"]["min_energy"]),
        num(&s["fig9a"]["settling_time"]),
        num(&s["fig9b"]["settling_time"])
    );
    println!(
        "wrote {}/REPORT.md, summary.json, PNG and CSV files in {:.1} s",
        a.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `.NAME.TAG` beside `out` (same parent, so the renames stay on one file system).
fn sibling(out: &Path, tag: &str) -> Result<PathBuf, String> {
    let name = out
        .file_name()
        .ok_or_else(|| format!("--out {} has no folder name", out.display()))?;
    let mut s = std::ffi::OsString::from(".");
    s.push(name);
    s.push(".");
    s.push(tag);
    Ok(out.with_file_name(s))
}

/// Puts the finished folder `fresh` in the place of `out`: the old `out` (if any) is moved
/// aside first and removed only after the new one is in place.
fn replace_dir(fresh: &Path, out: &Path) -> Result<(), String> {
    let old = sibling(out, "old")?;
    let _ = std::fs::remove_dir_all(&old);
    let had_old = out.exists();
    if had_old {
        std::fs::rename(out, &old)
            .map_err(|e| format!("cannot move {} aside: {e}", out.display()))?;
    }
    if let Err(e) = std::fs::rename(fresh, out) {
        if had_old {
            let _ = std::fs::rename(&old, out);
        }
        return Err(format!(
            "cannot move {} to {}: {e}",
            fresh.display(),
            out.display()
        ));
    }
    if had_old {
        std::fs::remove_dir_all(&old)
            .map_err(|e| format!("cannot remove {}: {e}", old.display()))?;
    }
    Ok(())
}
