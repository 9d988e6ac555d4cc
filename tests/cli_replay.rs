//! `wtdr pil --log` and `wtdr replay`: the host controller re-run over a logged session gives
//! every recorded command bit for bit (the controller is deterministic and the log keeps every
//! `f32` exactly); a command changed in the log is found at its sample; a damaged log is an
//! error that names its line.

mod pty_device;

use pty_device::PtyDevice;
use std::path::{Path, PathBuf};
use std::process::Command;

/// `wtdr args`: exit code, stdout, stderr.
fn wtdr(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .args(args)
        .output()
        .expect("run wtdr");
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code(), text(&out.stdout), text(&out.stderr))
}

/// A fresh folder for one test, removed at its end.
struct Dir(PathBuf);

impl Dir {
    fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("wtdr-replay-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A `pil --local` log of `extra` (0.2 s of wall1d unless `extra` says otherwise).
fn logged(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let log = dir.join(name);
    let args = [
        &[
            "pil",
            "--local",
            "--duration",
            "0.2",
            "--log",
            log.to_str().unwrap(),
        ][..],
        extra,
    ]
    .concat();
    let (code, _, err) = wtdr(&args);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    log
}

/// The log's data lines: (line number from 1, fields).
fn data_lines(log: &Path) -> Vec<(usize, Vec<String>)> {
    let body = std::fs::read_to_string(log).unwrap();
    let mut past_columns = false;
    let mut out = Vec::new();
    for (i, l) in body.lines().enumerate() {
        if l.starts_with('#') {
            continue;
        }
        if !past_columns {
            past_columns = true;
            continue;
        }
        out.push((i + 1, l.split(',').map(String::from).collect()));
    }
    out
}

/// Replaces field `col` of the data line of sample `n` by `value`.
fn alter(log: &Path, n: usize, col: usize, value: &str) -> usize {
    let lines = data_lines(log);
    let line = lines[n].0;
    let body = std::fs::read_to_string(log).unwrap();
    let mut all: Vec<String> = body.lines().map(String::from).collect();
    let mut fields = lines[n].1.clone();
    fields[col] = value.to_string();
    all[line - 1] = fields.join(",");
    std::fs::write(log, all.join("\n") + "\n").unwrap();
    line
}

#[test]
fn a_local_session_replays_with_every_command_matching() {
    let dir = Dir::new("match");
    let d = &dir.0;
    for (name, extra) in [
        ("wall1d.log", &[][..]),
        ("telemetry.log", &["--telemetry", "--hand-force", "5"][..]),
        ("wall_follow.log", &["wall_follow", "--method", "wtdr"][..]),
    ] {
        let log = logged(d, name, extra);
        // 0.2 s at 1 ms: 200 samples sent, 200 commands received.
        assert_eq!(data_lines(&log).len(), 200, "{name}");
        let (code, so, err) = wtdr(&["replay", log.to_str().unwrap()]);
        assert_eq!(code, Some(0), "{name}: {so} {err}");
        assert!(
            so.contains("200 samples") && so.contains("every command matches"),
            "{so}"
        );
    }
}

/// One recorded command changed by one unit in the last place of its `f32` (or in its status)
/// is reported at exactly that sample and line, with status 1.
#[test]
fn an_altered_command_is_reported_at_its_sample() {
    let dir = Dir::new("altered");
    let d = &dir.0;
    let log = logged(d, "run.log", &[]);
    let lines = data_lines(&log);
    // A sample in contact, where the force is not zero.
    let n = lines
        .iter()
        .position(|(_, f)| f[5].parse::<f32>().unwrap() != 0.0)
        .expect("a sample with force");
    let f: f32 = lines[n].1[5].parse().unwrap();
    let next = f32::from_bits(f.to_bits() + 1);
    let line = alter(&log, n, 5, &next.to_string());
    let (code, so, err) = wtdr(&["replay", log.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{so} {err}");
    assert!(
        so.contains(&format!("sample {n} (line {line}) differs")),
        "{so}"
    );

    // The status alone.
    let log = logged(d, "status.log", &[]);
    let m = 150;
    let status: u8 = data_lines(&log)[m].1[7].parse().unwrap();
    let line = alter(&log, m, 7, &(status ^ 2).to_string());
    let (code, so, _) = wtdr(&["replay", log.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert!(so.contains(&format!("sample {m} (line {line})")), "{so}");
}

/// A damaged log is an error (status 2, not "differs") that names the line and what is wrong.
#[test]
fn a_malformed_log_names_the_line() {
    let dir = Dir::new("malformed");
    let d = &dir.0;
    let good = logged(d, "good.log", &[]);
    let refused = |log: &Path, needles: &[&str]| {
        let (code, _, err) = wtdr(&["replay", log.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{err}");
        for n in needles {
            assert!(err.contains(n), "'{n}' not in: {err}");
        }
    };
    let copy = |name: &str| {
        let p = d.join(name);
        std::fs::copy(&good, &p).unwrap();
        p
    };
    let bad = copy("field.log");
    let line = alter(&bad, 40, 3, "three");
    refused(&bad, &[&format!("line {line}"), "hand0", "three"]);

    let bad = copy("count.log");
    let line = alter(&bad, 12, 7, "4,4");
    refused(&bad, &[&format!("line {line}"), "9 fields"]);

    let bad = copy("order.log");
    let line = alter(&bad, 30, 0, "31");
    refused(&bad, &[&format!("line {line}"), "sample 31", "30"]);

    // One hex digit of the parameters changed: the frame's CRC catches it.
    let bad = d.join("params.log");
    let body = std::fs::read_to_string(&good).unwrap();
    let (at, l) = body
        .lines()
        .enumerate()
        .find(|(_, l)| l.starts_with("# params-frame: "))
        .unwrap();
    let last = l.len() - 4;
    let digit = if &l[last..last + 1] == "0" { "1" } else { "0" };
    let changed = format!("{}{digit}{}", &l[..last], &l[last + 1..]);
    std::fs::write(&bad, body.replacen(l, &changed, 1)).unwrap();
    refused(&bad, &[&format!("line {}", at + 1), "params-frame"]);

    let bad = d.join("not.log");
    std::fs::write(&bad, "t,x\n0,1\n").unwrap();
    refused(&bad, &["line 1", "not a wtdr session log"]);
    refused(&d.join("missing.log"), &["missing.log"]);
}

/// The `b` of a log's `# params:` header line.
fn logged_b(log: &Path) -> String {
    let body = std::fs::read_to_string(log).unwrap();
    let line = body.lines().find(|l| l.starts_with("# params: ")).unwrap();
    let b = line.split("wave_impedance: ").nth(1).unwrap();
    b.split(',').next().unwrap().to_string()
}

#[test]
fn link_log_records_the_exchange_and_the_parameters_the_device_holds() {
    // `wtdr link` sends no samples: its log has no sample lines, the device's parameters after
    // the action in the header, and the requests as comments. b = 30 N·s/m lies inside the
    // eq. (29) band (0.333 kT, 3.58 kT) = (3.3, 35.8) at k = 10 kN/m, T = 1 ms, so the device
    // takes it; b = 100 lies outside, so it refuses it and keeps b = 30.
    let dir = Dir::new("link");
    let dev = PtyDevice::start(firmware_link::wire::WATCHDOG_MAX_MS);
    let log = dir.0.join("set.log");
    let (code, out, err) = wtdr(&[
        "link",
        "--port",
        &dev.path,
        "--log",
        log.to_str().unwrap(),
        "set",
        "--b",
        "30",
    ]);
    assert_eq!(code, Some(0), "{out} {err}");
    assert_eq!(logged_b(&log), "30.0");
    assert!(data_lines(&log).is_empty());
    let body = std::fs::read_to_string(&log).unwrap();
    assert!(body.contains("# link: sent Hello;") && body.contains("# link: sent SetParams"));
    let (code, out, _) = wtdr(&["replay", log.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("no samples"), "{out}");

    let refused = dir.0.join("refused.log");
    let (code, _, err) = wtdr(&[
        "link",
        "--port",
        &dev.path,
        "--log",
        refused.to_str().unwrap(),
        "set",
        "--b",
        "100",
    ]);
    assert_ne!(code, Some(0));
    assert!(err.contains("refused"), "{err}");
    assert_eq!(logged_b(&refused), "30.0");
    let body = std::fs::read_to_string(&refused).unwrap();
    assert!(body.contains("# stopped: refused"), "{body}");
}
