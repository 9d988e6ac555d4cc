//! `wtdr sweep`: a stability map of `wall1d` over two parameters, each cell judged by simulation
//! and, where the loop is linear, by the spectral radius; PNG with the eq. (29) band or Colgate's
//! bound overlaid, the grid as CSV, verdict counts as JSON.

use crate::args::{flag, Given, Wall1dArgs};
use crate::progress::CellBar;
use clap::{Args, ValueEnum};
use device_sim::limits;
use device_sim::stability::{Grid, GridAxis, SweepParam};
use device_sim::wall1d::Wall1dMethod;
use std::path::PathBuf;
use wtdr_report::reproduce::one_dof::maps::sweep_to_files;

/// A swept parameter, as the CLI names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ParamArg {
    /// b/(kT).
    Ratio,
    /// b_d/(kT), physical device damping.
    Damping,
    /// Device mass, kg.
    Mass,
    /// Wall stiffness, N/m.
    Stiffness,
    /// Sample period, s.
    Period,
}

impl ParamArg {
    fn param(self) -> SweepParam {
        match self {
            ParamArg::Ratio => SweepParam::ImpedanceRatio,
            ParamArg::Damping => SweepParam::DampingRatio,
            ParamArg::Mass => SweepParam::Mass,
            ParamArg::Stiffness => SweepParam::Stiffness,
            ParamArg::Period => SweepParam::Period,
        }
    }

    /// The scene option (clap id) the sweep sets in every cell.
    fn option_id(self) -> &'static str {
        match self {
            ParamArg::Ratio => "impedance",
            ParamArg::Damping => "damping",
            ParamArg::Mass => "mass",
            ParamArg::Stiffness => "stiffness",
            ParamArg::Period => "period",
        }
    }

    /// Default range and spacing.
    fn default_range(self) -> (f64, f64, bool) {
        match self {
            ParamArg::Ratio => (0.05, 30.0, true),
            ParamArg::Damping => (0.0, 1.5, false),
            ParamArg::Mass => (1e-3, 10.0, true),
            ParamArg::Stiffness => (1e3, 1e5, true),
            ParamArg::Period => (1e-4, 1e-2, true),
        }
    }
}

/// Axis spacing.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Scale {
    /// Log-spaced (both ends > 0).
    Log,
    /// Evenly spaced.
    Lin,
}

/// Arguments of `wtdr sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Base scene (every cell starts from it).
    #[command(flatten)]
    pub base: Wall1dArgs,
    /// Horizontal parameter (default: ratio for wtdr, damping for the other methods).
    #[arg(long, value_enum)]
    pub x: Option<ParamArg>,
    /// Horizontal range `LO,HI` (default per parameter).
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub x_range: Option<(f64, f64)>,
    /// Horizontal cells.
    #[arg(long, default_value_t = 100)]
    pub nx: usize,
    /// Horizontal spacing (default per parameter).
    #[arg(long, value_enum)]
    pub x_scale: Option<Scale>,
    /// Vertical parameter.
    #[arg(long, value_enum, default_value = "mass")]
    pub y: ParamArg,
    /// Vertical range `LO,HI` (default per parameter).
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub y_range: Option<(f64, f64)>,
    /// Vertical cells.
    #[arg(long, default_value_t = 60)]
    pub ny: usize,
    /// Vertical spacing (default per parameter).
    #[arg(long, value_enum)]
    pub y_scale: Option<Scale>,
    /// Simulated time per cell, s.
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Output directory.
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
    /// Base name of the files written (default: map_METHOD_X_Y).
    #[arg(long)]
    pub name: Option<String>,
    /// Title of the map's PNG (default: "METHOD: X against Y"); the fixed parameters follow it.
    #[arg(long)]
    pub title: Option<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `--name` is the base of file names inside `--out`: one plain path component, no folder.
pub(crate) fn check_file_name(name: &str) -> Result<(), String> {
    let p = std::path::Path::new(name);
    let plain = matches!(
        p.components().collect::<Vec<_>>().as_slice(),
        [std::path::Component::Normal(c)] if *c == std::ffi::OsStr::new(name)
    );
    if !plain || name.starts_with('.') {
        return Err(format!(
            "--name must be a file name without a folder (files go into --out), got '{name}'"
        ));
    }
    Ok(())
}

/// Parses `LO,HI`.
pub(crate) fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("expected LO,HI, got '{s}'"))?;
    let p = |x: &str| x.trim().parse::<f64>().map_err(|e| format!("'{x}': {e}"));
    Ok((p(a)?, p(b)?))
}

fn axis(p: ParamArg, range: Option<(f64, f64)>, n: usize, scale: Option<Scale>) -> GridAxis {
    let (lo, hi, log) = p.default_range();
    let (lo, hi) = range.unwrap_or((lo, hi));
    GridAxis {
        param: p.param(),
        lo,
        hi,
        n,
        log: scale.map_or(log, |s| matches!(s, Scale::Log)),
    }
}

/// Runs `wtdr sweep`.
pub fn run(a: &SweepArgs, given: &Given) -> Result<(), String> {
    a.base.check_applies(given)?;
    if a.nx == 0 || a.ny == 0 {
        return Err(format!(
            "the grid has zero cells (--nx {} --ny {})",
            a.nx, a.ny
        ));
    }
    limits::grid_cells(a.nx, a.ny).map_err(|e| e.to_string())?;
    let base = a.base.params()?;
    let x = a.x.unwrap_or(if base.method == Wall1dMethod::Wtdr {
        ParamArg::Ratio
    } else {
        ParamArg::Damping
    });
    if x == a.y {
        return Err(format!(
            "--x and --y both sweep {}: choose two different parameters",
            x.param().name()
        ));
    }
    for (axis, p) in [("--x", x), ("--y", a.y)] {
        // b/(kT) is WTDR's wave impedance: no other method reads it, so every cell would be alike.
        if p == ParamArg::Ratio && base.method != Wall1dMethod::Wtdr {
            return Err(format!(
                "{axis} ratio (b/(kT), WTDR's wave impedance) does nothing for --method {}: \
                 sweep damping, mass, stiffness or period",
                base.method.name()
            ));
        }
    }
    for (axis, p, range, scale) in [
        ("--x", x, a.x_range, a.x_scale),
        ("--y", a.y, a.y_range, a.y_scale),
    ] {
        let ax = self::axis(p, range, 1, scale);
        if ax.log && !(ax.lo > 0.0 && ax.hi > 0.0) {
            return Err(format!(
                "{axis}-range {},{} is not positive at both ends, which a log-spaced axis needs: \
                 add {axis}-scale lin",
                ax.lo, ax.hi
            ));
        }
    }
    for (axis, p) in [("--x", x), ("--y", a.y)] {
        // The period may be given as a rate, which the axis overrides just the same.
        let rate = (p == ParamArg::Period && given.has("rate")).then_some("rate");
        if let Some(id) = rate.or(Some(p.option_id()).filter(|id| given.has(id))) {
            return Err(format!(
                "{} does not apply: {axis} {} sweeps it",
                flag(id),
                p.param().name()
            ));
        }
    }
    if let Some(name) = &a.name {
        check_file_name(name)?;
    }
    let grid = Grid {
        base,
        x: axis(x, a.x_range, a.nx, a.x_scale),
        y: axis(a.y, a.y_range, a.ny, a.y_scale),
        duration: a.duration,
    };
    // The finest period of the grid sets the samples of its longest cell.
    let mut period = f64::from(base.controller.period);
    for ax in [&grid.x, &grid.y] {
        if ax.param == SweepParam::Period {
            period = period.min(ax.lo.min(ax.hi));
        }
    }
    let per_cell =
        limits::samples(a.duration, period, "--duration / --period").map_err(|e| e.to_string())?;
    limits::sweep_samples(grid.len(), per_cell).map_err(|e| e.to_string())?;
    // The coarsest period of a period axis sets the samples of its shortest cell: a cell of zero
    // samples would get a stability verdict from no step of its own.
    for (range, ax) in [
        ("--duration / --x-range", &grid.x),
        ("--duration / --y-range", &grid.y),
    ] {
        if ax.param == SweepParam::Period {
            limits::samples(a.duration, ax.lo.max(ax.hi), range).map_err(|e| e.to_string())?;
        }
    }
    let name = a.name.clone().unwrap_or_else(|| {
        format!(
            "map_{}_{}_{}",
            base.method.name(),
            grid.x.param.name(),
            grid.y.param.name()
        )
    });
    let title = a.title.clone().unwrap_or_else(|| {
        format!(
            "{}: {} against {}",
            base.method.name(),
            grid.x.param.label(),
            grid.y.param.label()
        )
    });
    let bar = CellBar::new(!a.quiet);
    let r = sweep_to_files(&a.out, &name, &title, &grid, &|done, total| {
        bar.update(done, total)
    })
    .map_err(|e| e.to_string())?;
    println!(
        "{} cells: {} stable by simulation; {} with a spectral radius, {} disagree. Wrote {}/{name}.{{png,csv,json}}",
        grid.len(),
        r.sim_stable(),
        r.with_radius(),
        r.disagreements(),
        a.out.display()
    );
    Ok(())
}
