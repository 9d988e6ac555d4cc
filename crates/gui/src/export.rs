//! Export of a run as CSV (the columns of `wtdr scene`, in order) and of a screenshot as PNG.

use std::io::{self, Write};
use std::path::Path;

use device_sim::Table;

use crate::session::Run;

/// The run's history as a table: `t`, then the scene's columns.
pub fn table(run: &Run) -> Table {
    let cols = run.kind().columns();
    let mut t = Table::new(cols);
    let h = run.history();
    for i in 0..h.len() {
        if let Some(r) = h.row(i) {
            t.push(r[0], &r[1..]);
        }
    }
    t
}

/// Writes the run's history as CSV to `w`.
pub fn write_csv<W: Write>(run: &Run, w: W) -> io::Result<()> {
    table(run).write_csv(w)
}

/// Writes the run's history as CSV to `path`, atomically (a failed write leaves no truncated
/// file under the name: [`device_sim::atomic::write_with`]).
pub fn write_csv_file(path: &Path, run: &Run) -> io::Result<()> {
    device_sim::atomic::write_with(path, |w| write_csv(run, w))
}

/// Writes an RGBA image of `size` pixels as PNG to `path`, atomically.
pub fn write_png(path: &Path, size: [usize; 2], rgba: &[u8]) -> io::Result<()> {
    device_sim::atomic::write_with(path, |file| {
        let mut enc = png::Encoder::new(file, size[0] as u32, size[1] as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(io::Error::other)?;
        w.write_image_data(rgba).map_err(io::Error::other)?;
        w.finish().map_err(io::Error::other)
    })
}
