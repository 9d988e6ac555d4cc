//! Bounds on the work and memory of one run, stated once: the CLI, the report and the app check
//! a run against them before allocating or stepping, so no input (a period of 1e-30 s, a grid of
//! 2^64 cells) can make the simulator hang, abort on a failed allocation or panic.
//!
//! Each check returns a [`LimitError`] that names the parameter, the amount the run needs and
//! the bound.

use std::fmt;

/// Most samples (control steps) in one run or one sweep cell: 10^8 is a day at 1 kHz, and
/// about a minute of CPU time for `wall1d`.
pub const MAX_SAMPLES: u64 = 100_000_000;

/// Most cells in one stability grid (`nx * ny`).
pub const MAX_GRID_CELLS: u64 = 1_000_000;

/// Most samples of a whole sweep (cells times samples per cell): 10^10, hours of CPU at most.
pub const MAX_SWEEP_SAMPLES: u64 = 10_000_000_000;

/// Most integration substeps per sample period (`wall_follow --substeps`).
pub const MAX_SUBSTEPS: u64 = 10_000;

/// Most integration steps of one `wall_follow` run (samples times substeps).
pub const MAX_INTEGRATION_STEPS: u64 = 1_000_000_000;

/// Most rows a table or a recorded run keeps in memory.
pub const MAX_ROWS: u64 = 20_000_000;

/// Most bytes a table or a recorded run may allocate (estimated before allocating): 1 GiB.
pub const MAX_TABLE_BYTES: u64 = 1 << 30;

/// A run that would exceed one of the bounds of this module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LimitError {
    /// `parameter` asks for `needed` units of `what`, over the bound `limit`.
    Exceeds {
        /// The option or field that sets the amount (`--period`, `--nx`).
        parameter: &'static str,
        /// What is counted (`samples`, `cells`, `bytes`).
        what: &'static str,
        /// What the run needs (saturated at `u64::MAX`).
        needed: u64,
        /// The bound.
        limit: u64,
    },
    /// `parameter` gives a run of zero samples (a duration shorter than half a period).
    NoSamples {
        /// The option or field.
        parameter: &'static str,
    },
}

impl fmt::Display for LimitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            LimitError::Exceeds {
                parameter,
                what,
                needed,
                limit,
            } => {
                let n = if needed == u64::MAX {
                    "more than 2^64".to_string()
                } else {
                    needed.to_string()
                };
                write!(
                    f,
                    "{parameter}: the run needs {n} {what}, the limit is {limit}"
                )
            }
            LimitError::NoSamples { parameter } => write!(
                f,
                "{parameter}: the run has zero samples (the duration is shorter than half a period)"
            ),
        }
    }
}

impl std::error::Error for LimitError {}

/// `x` as a count, saturated at `u64::MAX` (NaN counts as too many: it cannot be bounded).
fn count(x: f64) -> u64 {
    if x.is_nan() || x >= u64::MAX as f64 {
        u64::MAX
    } else if x <= 0.0 {
        0
    } else {
        x as u64
    }
}

/// `needed` against `limit`, or the error naming `parameter`.
pub fn check(
    parameter: &'static str,
    what: &'static str,
    needed: u64,
    limit: u64,
) -> Result<u64, LimitError> {
    if needed > limit {
        Err(LimitError::Exceeds {
            parameter,
            what,
            needed,
            limit,
        })
    } else {
        Ok(needed)
    }
}

/// Samples of a run of `duration` s at `period` s (rounded to the nearest, as
/// [`crate::scene::steps_for`] counts them), at least one and at most [`MAX_SAMPLES`].
/// `parameter` names the options that set them (`--duration / --period`).
pub fn samples(duration: f64, period: f64, parameter: &'static str) -> Result<usize, LimitError> {
    let n = check(
        parameter,
        "samples",
        count((duration / period).round()),
        MAX_SAMPLES,
    )?;
    if n == 0 {
        return Err(LimitError::NoSamples { parameter });
    }
    // MAX_SAMPLES fits a usize on every target this crate builds for (32 bits and up).
    Ok(n as usize)
}

/// Cells of an `nx` by `ny` grid, at most [`MAX_GRID_CELLS`].
pub fn grid_cells(nx: usize, ny: usize) -> Result<usize, LimitError> {
    let n = (nx as u64).saturating_mul(ny as u64);
    Ok(check("--nx * --ny", "grid cells", n, MAX_GRID_CELLS)? as usize)
}

/// Samples of a whole sweep of `cells` cells of `per_cell` samples, at most [`MAX_SWEEP_SAMPLES`].
pub fn sweep_samples(cells: usize, per_cell: usize) -> Result<u64, LimitError> {
    let n = (cells as u64).saturating_mul(per_cell as u64);
    check(
        "--nx * --ny * --duration / --period",
        "samples in the sweep",
        n,
        MAX_SWEEP_SAMPLES,
    )
}

/// Substeps per sample (at most [`MAX_SUBSTEPS`]) and in the whole run of `samples` samples
/// (at most [`MAX_INTEGRATION_STEPS`]).
pub fn substeps(substeps: usize, samples: usize) -> Result<(), LimitError> {
    check(
        "--substeps",
        "substeps per sample",
        substeps as u64,
        MAX_SUBSTEPS,
    )?;
    let n = (substeps as u64).saturating_mul(samples as u64);
    check(
        "--substeps * --duration / --period",
        "integration steps",
        n,
        MAX_INTEGRATION_STEPS,
    )?;
    Ok(())
}

/// Rows kept in memory (at most [`MAX_ROWS`]), each of `row_bytes` bytes (the memory estimate,
/// at most [`MAX_TABLE_BYTES`]); `parameter` names what sets the row count.
pub fn rows(rows: usize, row_bytes: usize, parameter: &'static str) -> Result<(), LimitError> {
    rows_within(rows, row_bytes, MAX_ROWS, parameter)
}

/// [`rows`] with at most `max_rows` rows (a lower bound than [`MAX_ROWS`] that a caller chose;
/// a higher one is still [`MAX_ROWS`]).
pub fn rows_within(
    rows: usize,
    row_bytes: usize,
    max_rows: u64,
    parameter: &'static str,
) -> Result<(), LimitError> {
    check(parameter, "rows", rows as u64, max_rows.min(MAX_ROWS))?;
    let bytes = (rows as u64).saturating_mul(row_bytes as u64);
    check(parameter, "bytes of table", bytes, MAX_TABLE_BYTES)?;
    Ok(())
}

/// Bytes of one row of a [`crate::Table`] of `columns` columns after `t` (one `f64` each).
pub fn table_row_bytes(columns: usize) -> usize {
    (columns + 1) * std::mem::size_of::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2 s at 1 ms is 2000 samples, as `steps_for` counts them; 1e-30 s periods are refused
    /// before any allocation, with the bound in the message.
    #[test]
    fn samples_are_counted_and_bounded() {
        assert_eq!(samples(2.0, 1e-3, "d"), Ok(2000));
        assert_eq!(
            samples(2.0, 1e-3, "d").unwrap(),
            crate::scene::steps_for(2.0, 1e-3)
        );
        let e = samples(2.0, 1e-30, "--period").unwrap_err();
        assert!(matches!(
            e,
            LimitError::Exceeds {
                limit: MAX_SAMPLES,
                ..
            }
        ));
        assert!(e.to_string().contains("--period"));
        assert!(e.to_string().contains("100000000"));
        assert_eq!(
            samples(1e-9, 1e-3, "--duration"),
            Err(LimitError::NoSamples {
                parameter: "--duration"
            })
        );
        assert!(samples(f64::NAN, 1e-3, "d").is_err());
    }

    /// usize::MAX cells overflow u64 products; they are refused, not wrapped.
    #[test]
    fn grid_products_do_not_wrap() {
        assert_eq!(grid_cells(100, 60), Ok(6000));
        assert!(grid_cells(usize::MAX, 60).is_err());
        assert!(grid_cells(1 << 40, 1).is_err());
        assert!(sweep_samples(usize::MAX, usize::MAX).is_err());
        assert!(substeps(4_000_000_000, 1).is_err());
        assert!(substeps(20, 60_000_000).is_err());
        assert!(substeps(20, 30_000).is_ok());
    }
}
