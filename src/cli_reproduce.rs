//! `wtdr reproduce --out DIR`: the paper's 1-DOF figures (5, 8, 9a, 9b) as PNG + CSV, the
//! stability maps, accuracy against speed, `summary.json` and `REPORT.md`.

use crate::progress::CellBar;
use clap::Args;
use std::path::PathBuf;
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
    let opts = if a.quick {
        Options::quick(&a.out)
    } else {
        Options::full(&a.out)
    };
    let start = std::time::Instant::now();
    let bar = CellBar::new(!a.quiet);
    let s = reproduce(&opts, &|done, total| bar.update(done, total)).map_err(|e| e.to_string())?;
    println!(
        "eq. (29) band: {} < b/(kT) < {}",
        s["band"]["b_min_ratio"], s["band"]["b_max_ratio"]
    );
    println!(
        "fig. 5: min energy {} J; fig. 9a: min energy {} J, settling {} s; fig. 9b: settling {} s",
        s["fig5"]["min_energy"],
        s["fig9a"]["min_energy"],
        s["fig9a"]["settling_time"],
        s["fig9b"]["settling_time"]
    );
    println!(
        "wrote {}/REPORT.md, summary.json, PNG and CSV files in {:.1} s",
        a.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
