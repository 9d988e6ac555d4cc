//! `summary.json` and the atomic file writes every output of the crate goes through: a nested
//! JSON summary in SI units, written to a temporary name in the target directory and renamed
//! when complete, so an interrupted run never leaves a half-written file under the final name.

use serde_json::Value;
use std::io;
use std::path::Path;

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename
/// (the workspace's one atomic writer, [`device_sim::atomic::write_bytes`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    device_sim::atomic::write_bytes(path, bytes)
}

/// Writes a JSON summary, pretty-printed, to `path`.
pub fn write_summary(path: &Path, summary: &Value) -> io::Result<()> {
    let mut s = serde_json::to_string_pretty(summary).map_err(io::Error::other)?;
    s.push('\n');
    write_atomic(path, s.as_bytes())
}

/// A finite number as JSON, or `null` for NaN and infinities (JSON has no such values).
pub fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}
