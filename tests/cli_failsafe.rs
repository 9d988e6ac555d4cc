//! The CLI refuses, with a non-zero exit and the name of the parameter, every run whose work or
//! memory exceeds the bounds of `device_sim::limits` (issue 10), and a write that fails partway
//! (a file-size limit, as on a full disk) leaves no truncated file under the final name.

mod common;

use common::{words, words_then, wtdr};
use device_sim::limits::{MAX_GRID_CELLS, MAX_SAMPLES, MAX_SUBSTEPS};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh empty folder under the system's temporary one.
fn scratch(name: &str) -> PathBuf {
    let d = common::tmp("cli-failsafe", name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `args` fail with a non-zero exit, no panic (exit 101) or abort (a signal), and every needle in
/// the error message.
fn refused(args: &[&str], needles: &[&str]) {
    let out = wtdr(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        matches!(out.status.code(), Some(c) if c != 0 && c != 101),
        "{args:?}: status {:?}, stderr {err}",
        out.status
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{n}' not in: {err}");
    }
}

/// The cases of issue 10 that grew, hung, panicked or aborted: each is refused before any
/// allocation, naming the parameter and the bound.
#[test]
fn unbounded_work_is_refused_with_the_parameter_and_the_limit() {
    let samples = MAX_SAMPLES.to_string();
    let cells = MAX_GRID_CELLS.to_string();
    let substeps = MAX_SUBSTEPS.to_string();
    let out = scratch("sweep");
    let out = out.to_str().unwrap();
    for (args, needles) in [
        (
            vec!["scene", "wall1d", "--period", "1e-30"],
            vec!["--period", &samples],
        ),
        (
            vec!["scene", "wall1d", "--duration", "3600", "-T", "1e-9"],
            vec!["--period", &samples],
        ),
        (
            vec![
                "sweep",
                "--quiet",
                "--out",
                out,
                "--nx",
                "18446744073709551615",
            ],
            vec!["--nx", &cells],
        ),
        (
            vec!["sweep", "--quiet", "--out", out, "--nx", "1099511627776"],
            vec!["--nx", &cells],
        ),
        (
            vec!["sweep", "--quiet", "--out", out, "--duration", "1e9"],
            vec!["--duration", &samples],
        ),
        (
            vec!["pil", "--local", "--duration", "1e9"],
            vec!["--duration", &samples],
        ),
        (
            vec!["pil", "--local", "--period", "1e-30"],
            vec!["--period", &samples],
        ),
        (
            vec![
                "pil",
                "--local",
                "wall_follow",
                "--method",
                "wtdr",
                "--duration",
                "1e9",
            ],
            vec!["--duration", &samples],
        ),
        (
            vec![
                "scene",
                "wall_follow",
                "--method",
                "wtdr",
                "--substeps",
                "4000000000",
            ],
            vec!["--substeps", &substeps],
        ),
    ] {
        refused(&args, &needles);
    }
    // A refused sweep writes nothing at all.
    assert_eq!(std::fs::read_dir(out).unwrap().count(), 0);
}

/// A duration shorter than half a period is zero steps: an error, not "0 rows; final x = NaN".
#[test]
fn zero_steps_are_an_error() {
    refused(
        &["scene", "wall1d", "--duration", "1e-9"],
        &["--duration", "zero samples"],
    );
    refused(
        &["pil", "--local", "--duration", "1e-9"],
        &["--duration", "zero samples"],
    );
    let out = scratch("zero");
    refused(
        &[
            "sweep",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
            "--duration",
            "1e-9",
        ],
        &["--duration", "zero samples"],
    );
}

/// Runs `wtdr args` in `sh` under a file-size limit of `blocks` (the shell's units: 512 or
/// 1024 B), with SIGXFSZ ignored so that the write fails with EFBIG as on a full disk.
fn under_file_limit(blocks: u32, args: &[&str]) -> Output {
    let mut script = format!("trap '' XFSZ; ulimit -f {blocks}; exec \"$0\"");
    for i in 0..args.len() {
        script.push_str(&format!(" \"${{{}}}\"", i + 1));
    }
    let mut cmd = Command::new("sh");
    cmd.arg("-c").arg(script).arg(env!("CARGO_BIN_EXE_wtdr"));
    cmd.args(args).output().expect("run sh")
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// 2 s of wall1d is 2000 rows of ~13 numbers, about 400 KB: a 16-block file limit stops the write
/// partway. The command fails, the old file under the final name is unchanged and no temporary
/// file is left.
#[test]
fn a_write_that_fails_partway_leaves_no_partial_file_under_the_final_name() {
    let dir = scratch("full");
    let csv = dir.join("run.csv");
    std::fs::write(&csv, b"old\n").unwrap();
    let out = under_file_limit(16, &["scene", "wall1d", "--csv", csv.to_str().unwrap()]);
    assert!(!out.status.success(), "{:?}", out.status);
    assert!(String::from_utf8_lossy(&out.stderr).contains("run.csv"));
    assert_eq!(std::fs::read(&csv).unwrap(), b"old\n");
    assert_eq!(names(&dir), ["run.csv"]);

    // The same through the sweep's CSV, PNG and JSON: no file under a final name is truncated.
    let sweep = dir.join("sweep");
    let out = under_file_limit(
        16,
        &words_then(
            "sweep --quiet --nx 200 --ny 60 --duration 0.05 --out",
            &sweep,
        ),
    );
    assert!(!out.status.success(), "{:?}", out.status);
    for n in names(&sweep) {
        assert!(!n.starts_with(".partial-"), "left behind: {n}");
    }
}

/// Options the run does not read, and values that make it meaningless, are errors naming the
/// option (issue 10, "values silently ignored or accepted"; "errors that name the wrong thing").
#[test]
fn every_option_applies_or_is_refused_by_name() {
    let d = scratch("options");
    let escape = d.join("out");
    let escape = escape.to_str().unwrap();
    for (args, needles) in [
        (
            words("scene wall_follow --method wtdr --delay nan --force-limit -1 --x0 5"),
            vec!["--delay", "does not apply"],
        ),
        (
            vec!["scene", "wall_follow", "--method", "wtdr", "--x0", "5"],
            vec!["--x0", "does not apply"],
        ),
        (
            vec!["scene", "wall1d", "--cutoff", "nan"],
            vec!["--cutoff", "filtered"],
        ),
        (
            vec!["scene", "wall1d", "--hand-damping", "nan"],
            vec!["--hand-damping", "--hand-stiffness"],
        ),
        (
            vec!["scene", "wall1d", "--substeps", "3"],
            vec!["--substeps", "wall_follow"],
        ),
        (
            vec!["scene", "wall1d", "--method", "conventional", "-b", "40"],
            vec!["--impedance", "wtdr"],
        ),
        (
            vec!["sweep", "--quiet", "--out", escape, "-b", "30"],
            vec!["--impedance", "sweeps it"],
        ),
        (
            vec!["sweep", "--quiet", "--out", escape, "--name", "../escape"],
            vec!["--name", "file name"],
        ),
        (
            vec!["sweep", "--quiet", "--out", escape, "--name", "/tmp/escape"],
            vec!["--name", "file name"],
        ),
        (
            words("pil --local wall_follow --method wtdr --mass 2"),
            vec!["--mass", "does not apply"],
        ),
        // f32 overflow in the wave variables: an error, not NaN in a CSV.
        (
            vec!["scene", "wall1d", "-b", "3e38", "--duration", "0.01"],
            vec!["non-finite"],
        ),
        // The product of the two is wrong, so both are named (not "position limit" alone).
        (
            vec!["scene", "wall1d", "--counts-per-metre", "1e30"],
            vec!["--counts-per-metre", "--position-limit", "16777216"],
        ),
        // 10 s at 1 ms is 10 000 samples: a whole number, too many for the 64-sample line.
        (
            vec!["scene", "wall1d", "--delay", "10"],
            vec![
                "10000 samples",
                &wtdr_core::controller::MAX_DELAY_SAMPLES.to_string(),
            ],
        ),
        // `--local` meets the device's validation, as `--qemu` does: b outside the band of eq. (29)
        // (0.333 < b/(kT) < 3.58 at kT = 10 N·s/m) and a setting whose band it cannot check.
        (
            vec!["pil", "--local", "-b", "100"],
            vec!["device refuses", "b = 100"],
        ),
        (
            vec!["pil", "--local", "--velocity", "backward"],
            vec!["device refuses", "Tustin"],
        ),
    ] {
        refused(&args, &needles);
    }
    assert!(!d.join("escape.csv").exists() && !Path::new("/tmp/escape.csv").exists());
}

/// A reader that leaves early (`| head -1`) ends the run quietly with status 0, as Unix tools do,
/// both for the CSV on stdout and for printed text.
#[test]
fn a_closed_pipe_on_stdout_ends_quietly_with_status_zero() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    for args in [
        &["scene", "wall1d", "--duration", "20", "--csv", "-"][..],
        &["band"][..],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_wtdr"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut first)
            .unwrap();
        // The reader is dropped here: the next write meets a closed pipe.
        let out = child.wait_with_output().unwrap();
        assert!(!first.is_empty());
        assert!(out.status.success(), "{args:?}: {:?}", out.status);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !err.contains("Broken pipe") && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

/// `wtdr scene --help` lists every flag bit of the `status` column with the value the controller
/// uses for it.
#[test]
fn scene_help_documents_the_status_bits() {
    use wtdr_core::controller::Status;
    let help = String::from_utf8(wtdr(&["scene", "--help"]).stdout).unwrap();
    for (bit, word) in [
        (Status::FAULT, "fault"),
        (Status::SATURATED, "saturated"),
        (Status::CONTACT, "contact"),
    ] {
        assert!(
            help.contains(&format!("{}  {word}", bit.0)),
            "{word}: {help}"
        );
    }
}

/// A reproduce that fails partway (a file-size limit) leaves an existing output folder exactly
/// as it was, old files and all, and keeps what it wrote in a folder marked incomplete.
#[test]
fn a_failed_reproduce_leaves_the_old_folder_untouched() {
    let dir = scratch("reproduce");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("fig5.csv"), b"good\n").unwrap();
    std::fs::write(out.join("REPORT.md"), b"old report\n").unwrap();
    let r = under_file_limit(16, &words_then("reproduce --quick --quiet --out", &out));
    assert!(!r.status.success(), "{:?}", r.status);
    assert_eq!(names(&out), ["REPORT.md", "fig5.csv"]);
    assert_eq!(std::fs::read(out.join("fig5.csv")).unwrap(), b"good\n");
    assert_eq!(
        std::fs::read(out.join("REPORT.md")).unwrap(),
        b"old report\n"
    );
    assert!(dir.join(".out.incomplete").is_dir());
    assert!(String::from_utf8_lossy(&r.stderr).contains("unchanged"));
}

/// A period that leaves a filtered estimate's cut-off at or above the Nyquist frequency
/// (f_c·T >= 1/2) is an error naming the period and the cut-off, not "filter cut-off is out of
/// range" alone (the period is what was wrong with `-T 1e30`).
#[test]
fn a_period_above_a_filters_nyquist_names_the_period_and_the_cutoff() {
    for (args, needles) in [
        (
            "pil --local wall_follow --method wtdr -T 1e30 --duration 1e31"
                .split(' ')
                .collect(),
            vec!["-T/--period = 1e30 s", "--normal-cutoff"],
        ),
        // 100 Hz (the shaft filter) at 10 ms: f_c·T = 1.
        (
            vec![
                "scene",
                "wall_follow",
                "--method",
                "wtdr",
                "--normal-velocity",
                "tustin",
                "-T",
                "0.01",
            ],
            vec!["-T/--period", "--shaft-cutoff"],
        ),
        // 600 Hz at 1 ms: f_c·T = 0.6.
        (
            vec![
                "scene",
                "wall_follow",
                "--method",
                "wtdr",
                "--normal-cutoff",
                "600",
            ],
            vec!["-T/--period", "--normal-cutoff"],
        ),
        (
            vec![
                "scene",
                "wall1d",
                "--velocity",
                "filtered",
                "--cutoff",
                "100",
                "-T",
                "0.01",
            ],
            vec!["-T/--period", "--cutoff"],
        ),
    ] {
        refused(&args, &needles);
    }
}

/// `wall_follow` validates values derived from its options under their own names (counts per
/// radian, the shaft angle range, the brake torque limit, "filter cut-off" for either filter):
/// the error names the option that was given.
#[test]
fn wall_follow_errors_name_the_option_given() {
    let wf = ["scene", "wall_follow", "--method", "wtdr"];
    for (extra, needles) in [
        // 2·10^7 counts over the shafts' ±2 turns: more than 2^24.
        (
            &["--counts-per-rev", "1e7"][..],
            &["--counts-per-rev", "16777216"][..],
        ),
        (&["--counts-per-rev", "1e40"], &["--counts-per-rev"]),
        (&["--brake-torque", "0"], &["--brake-torque"]),
        (&["--normal-cutoff", "-5"], &["--normal-cutoff", "> 0"]),
        (&["--shaft-cutoff", "nan"], &["--shaft-cutoff", "> 0"]),
        (&["--brake-lag", "-1"], &["--brake-lag"]),
        (&["--grip-damping", "-1"], &["--grip-damping"]),
        // A wall1d option is refused by its own name, as every other one is.
        (&["--xdot0", "1"], &["--xdot0", "does not apply"]),
    ] {
        refused(&[&wf[..], extra].concat(), needles);
    }
}

/// The number of data rows of a CSV file (its lines after the header).
fn csv_rows(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count() - 1
}

/// A run with more rows than may be kept streams them to its CSV: every sample is written
/// (0.5 s at 1 ms is 500 samples; every 3rd of them is 167), byte for byte what the kept table
/// would write, atomically; keeping them (--png) is what the row bound refuses.
#[test]
fn a_csv_run_longer_than_the_kept_rows_streams_every_sample() {
    let d = scratch("stream");
    let path = |name: &str| d.join(name).to_str().unwrap().to_string();
    let run = |extra: &[&str]| {
        let args = [&["scene", "wall1d", "--duration", "0.5"][..], extra].concat();
        let out = wtdr(&args);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{args:?}: {err}");
        err
    };
    let (streamed, every, kept) = (path("streamed.csv"), path("every.csv"), path("kept.csv"));
    let err = run(&["--max-rows", "100", "--csv", &streamed]);
    assert_eq!(csv_rows(Path::new(&streamed)), 500);
    assert!(err.contains("500 rows"), "{err}");
    run(&["--max-rows", "100", "--every", "3", "--csv", &every]);
    assert_eq!(csv_rows(Path::new(&every)), 500usize.div_ceil(3));
    // The kept table (for --png) writes the same bytes.
    run(&["--csv", &kept, "--png", &path("run.png")]);
    assert_eq!(
        std::fs::read(&kept).unwrap(),
        std::fs::read(&streamed).unwrap()
    );

    // Keeping 500 rows under a bound of 100 is refused, naming what keeps them and the bound.
    let png = path("refused.png");
    refused(
        &[
            "scene",
            "wall1d",
            "--duration",
            "0.5",
            "--max-rows",
            "100",
            "--png",
            &png,
        ],
        &["--png", "500 rows", "100"],
    );
    refused(
        &["scene", "wall1d", "--max-rows", "20000001"],
        &["--max-rows", "20000000"],
    );
    // A streamed run that turns non-finite leaves no file, partial or final.
    let bad = path("bad.csv");
    refused(
        &[
            "scene",
            "wall1d",
            "-b",
            "3e38",
            "--duration",
            "0.01",
            "--csv",
            &bad,
        ],
        &["non-finite"],
    );
    assert!(
        !names(&d).iter().any(|n| n.contains("bad.csv")),
        "{:?}",
        names(&d)
    );
}

/// The CSV's numbers: the controller's `f32` columns are the shortest decimal that reads back as
/// the same `f32` (Rust's `{}` of `f32`), the plant's `f64` columns the shortest that reads back
/// as the same `f64`, and the time column is `n·T` with `T = 0.001` as given.
#[test]
fn csv_numbers_are_shortest_at_their_own_precision_and_time_is_n_t() {
    let out = wtdr(&["scene", "wall1d", "--duration", "0.2", "--csv", "-"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let names: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| names.iter().position(|c| *c == n).unwrap();
    let mut rows = 0;
    for (n, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(
            cells[col("t")].parse::<f64>().unwrap(),
            n as f64 * 0.001,
            "{line}"
        );
        for name in ["f", "u", "v", "x_env", "xdot_est"] {
            let cell = cells[col(name)];
            let x: f32 = cell.parse().unwrap();
            assert_eq!(cell, x.to_string(), "{name} in row {n}");
        }
        for name in ["x", "xdot", "energy"] {
            let cell = cells[col(name)];
            let x: f64 = cell.parse().unwrap();
            assert_eq!(cell, x.to_string(), "{name} in row {n}");
        }
        rows += 1;
    }
    assert_eq!(rows, 200);
    let row1 = text.lines().nth(2).unwrap();
    assert!(
        row1.starts_with("0.001,"),
        "the time of row 1 reads 0.001: {row1}"
    );
}
