//! The one error of the report: which output or which model step failed, with its cause.

use crate::chart::ChartError;
use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

/// Why a report, a reproduction or a sweep's files stopped; each variant names the file,
/// folder or step.
#[non_exhaustive]
#[derive(Debug)]
pub enum Error {
    /// The output directory cannot be created.
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// The output directory exists but no file can be written in it.
    NotWritable {
        /// The directory.
        dir: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// A file (CSV, JSON, Markdown) cannot be written.
    Write {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// A CSV table's columns do not fit together.
    Table {
        /// The CSV file.
        file: PathBuf,
        /// The cause.
        source: device_sim::TableError,
    },
    /// A chart cannot be drawn or written.
    Chart {
        /// The PNG file.
        file: PathBuf,
        /// The cause.
        source: ChartError,
    },
    /// A scene, sweep or analysis refused its parameters.
    Model {
        /// The step: which scene, sweep or analysis.
        step: &'static str,
        /// The parameter error of the core or the simulator.
        source: wtdr_core::Error,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::CreateDir { dir, source } => {
                write!(
                    f,
                    "cannot create output directory {}: {source}",
                    dir.display()
                )
            }
            Error::NotWritable { dir, source } => {
                write!(
                    f,
                    "output directory {} is not writable: {source}",
                    dir.display()
                )
            }
            Error::Write { file, source } => write!(f, "{}: {source}", file.display()),
            Error::Table { file, source } => write!(f, "table {}: {source}", file.display()),
            Error::Chart { file, source } => write!(f, "chart {}: {source}", file.display()),
            Error::Model { step, source } => write!(f, "{step}: {source}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::CreateDir { source, .. }
            | Error::NotWritable { source, .. }
            | Error::Write { source, .. } => Some(source),
            Error::Table { source, .. } => Some(source),
            Error::Chart { source, .. } => Some(source),
            Error::Model { source, .. } => Some(source),
        }
    }
}

/// `map_err` for a failed file write.
pub(crate) fn write_error(file: &Path) -> impl FnOnce(io::Error) -> Error + '_ {
    move |source| Error::Write {
        file: file.to_path_buf(),
        source,
    }
}

/// `map_err` for a failed chart.
pub(crate) fn chart_error(file: &Path) -> impl FnOnce(ChartError) -> Error + '_ {
    move |source| Error::Chart {
        file: file.to_path_buf(),
        source,
    }
}

/// `map_err` for a refused model step.
pub(crate) fn model_error(step: &'static str) -> impl Fn(wtdr_core::Error) -> Error + Copy {
    move |source| Error::Model { step, source }
}
