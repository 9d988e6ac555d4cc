//! What the command-line tests share: running the built `wtdr`, its error text, and fresh
//! folders for what it writes.

// Each test binary uses a part of this module.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the built `wtdr` with `args`.
pub fn wtdr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .args(args)
        .output()
        .expect("run wtdr")
}

/// The words of a command line (for arguments without spaces).
pub fn words(line: &str) -> Vec<&str> {
    // As a shell splits them: at white space, except inside single quotes (which go).
    let mut out = Vec::new();
    let mut rest = line.trim_start();
    while !rest.is_empty() {
        let (word, after) = match rest.strip_prefix('\'') {
            Some(quoted) => {
                let end = quoted.find('\'').expect("a closing single quote");
                (&quoted[..end], &quoted[end + 1..])
            }
            None => rest.split_at(rest.find(char::is_whitespace).unwrap_or(rest.len())),
        };
        out.push(word);
        rest = after.trim_start();
    }
    out
}

/// The words of `line`, then `path` (which may hold spaces).
pub fn words_then<'a>(line: &'a str, path: &'a Path) -> Vec<&'a str> {
    let mut w = words(line);
    w.push(path.to_str().expect("a UTF-8 path"));
    w
}

/// Runs `wtdr` with the words of `line`, which writes a CSV to stdout: its header's columns
/// and its rows.
pub fn csv_on_stdout(line: &str) -> (Vec<String>, Vec<String>) {
    let out = wtdr_ok(&words(line));
    let text = String::from_utf8(out.stdout).expect("UTF-8 CSV");
    let mut lines = text.lines().map(String::from);
    let header = lines.next().expect("a header");
    (
        header.split(',').map(String::from).collect(),
        lines.collect(),
    )
}

/// The error output of a run, as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Runs `wtdr` with `args`, which must succeed: the test fails with its error output otherwise.
pub fn wtdr_ok(args: &[&str]) -> Output {
    let out = wtdr(args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    out
}

/// A path of this test process under the system's temporary folder, with nothing there.
pub fn tmp(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wtdr-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `wtdr reproduce --quick --quiet --out DIR`.
pub fn reproduce_quick(dir: &Path) -> Output {
    wtdr(&words_then("reproduce --quick --quiet --out", dir))
}

/// The JSON file at `path`.
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A screenshot of the app, `w` × `h` RGBA pixels row by row, shows the plots: it is not blank
/// (more than 100 colours) and each run's colour (`runs`, RGBA) is drawn in more than 300
/// pixels of the columns `plot_area`. `what` names the window or page.
pub fn assert_shows_the_plots(
    what: &str,
    (w, h, px): (u32, u32, &[[u8; 4]]),
    plot_area: std::ops::Range<usize>,
    runs: &[[u8; 4]],
) {
    assert!(w >= 800 && h >= 500, "{w} x {h}");
    let mut colours = px.to_vec();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        colours.len() > 100,
        "a blank {what} has few colours: {}",
        colours.len()
    );
    let near = |p: &[u8; 4], c: &[u8; 4]| (0..3).all(|k| (p[k] as i32 - c[k] as i32).abs() <= 12);
    for (run, colour) in runs.iter().enumerate() {
        let count = (0..h as usize)
            .flat_map(|y| plot_area.clone().map(move |x| (x, y)))
            .filter(|&(x, y)| near(&px[y * w as usize + x], colour))
            .count();
        assert!(
            count > 300,
            "run {run}: {count} pixels of its colour in the plot area"
        );
    }
}
