//! The one atomic file writer of the workspace: every output file (CSV, PNG, JSON, Markdown) is
//! written to a temporary name in its own folder and renamed to its final name only once it is
//! complete, so a failed write (disk full, `ulimit -f`, an interrupted run) never leaves a
//! truncated file under the final name.

use std::ffi::OsString;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary name [`write_with`] uses for `path`: `.partial-NAME` in the same folder (the
/// same file system, so the rename is atomic; the extension stays, for writers that choose the
/// format by it, as the PNG encoder does).
pub fn partial_path(path: &Path) -> io::Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let mut tmp = OsString::from(".partial-");
    tmp.push(name);
    Ok(path.with_file_name(tmp))
}

/// Writes `path` through `write` into a temporary file beside it, flushed and synced, then
/// renamed; on any error the temporary file is removed and `path` is left as it was.
pub fn write_with<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let tmp = partial_path(path)?;
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        write(&mut w)?;
        w.flush()?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        // The temporary file is ours and incomplete; failing to remove it changes nothing
        // about the error the caller gets.
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes `bytes` to `path` atomically (see [`write_with`]).
pub fn write_bytes(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_with(path, |w| w.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A writer that fails halfway leaves neither the final name nor the temporary one, and an
    /// old file under the final name survives unchanged.
    #[test]
    fn a_failed_write_keeps_the_old_file() {
        let dir = std::env::temp_dir().join(format!("wtdr-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.csv");
        write_bytes(&path, b"old\n").unwrap();
        let r = write_with(&path, |w| {
            w.write_all(b"new, half")?;
            Err(io::Error::other("disk full"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old\n");
        assert!(!partial_path(&path).unwrap().exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
