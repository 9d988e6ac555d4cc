//! `wtdr pil` and `wtdr link` from the command line: PIL with the host controller reproduces
//! `wtdr scene` exactly, and every missing piece ends with a clear message and a non-zero exit.

mod common;
mod pty_device;

use common::{wtdr, wtdr_ok};
use std::process::Command;

fn csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (head, rows)
}

#[test]
fn pil_with_the_host_controller_reproduces_wtdr_scene() {
    // The same plant map and controller, split into a lock-step loop: every shared column of
    // the two CSV files must agree to the last printed digit.
    let dir = std::env::temp_dir().join(format!("wtdr-cli-pil-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("pil.csv"), dir.join("scene.csv"));
    for method in ["wtdr", "conventional", "tdpa"] {
        wtdr_ok(&[
            "pil",
            "--local",
            "--telemetry",
            "--method",
            method,
            "--duration",
            "0.5",
            "--csv",
            a.to_str().unwrap(),
        ]);
        wtdr_ok(&[
            "scene",
            "wall1d",
            "--method",
            method,
            "--duration",
            "0.5",
            "--csv",
            b.to_str().unwrap(),
        ]);
        let (ha, ra) = csv(&a);
        let (hb, rb) = csv(&b);
        assert_eq!(ra.len(), rb.len());
        assert_eq!(ra.len(), 500);
        let mut compared = 0;
        for (ia, name) in ha.iter().enumerate() {
            let ib = hb
                .iter()
                .position(|h| h == name)
                .expect("scene has the column");
            for (x, y) in ra.iter().zip(&rb) {
                assert_eq!(x[ia], y[ib], "{method}: column {name}");
            }
            compared += 1;
        }
        assert_eq!(compared, 13, "t and 12 of the scene's 14 columns");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// PIL drives the scene's own plant, so every hand model runs in the loop: with a passive hand
/// (mass, damper and spring to a set point) the host-controller PIL trace is `wtdr scene
/// wall1d`'s with the same hand, bit for bit (shortest round-trip printing: equal text is equal
/// bits). The hand column is the hand channel sent to the controller, which is `f32`: it equals
/// the scene's `f64` hand force rounded to `f32`.
#[test]
fn pil_wall1d_with_a_passive_hand_matches_wtdr_scene() {
    let dir = std::env::temp_dir().join(format!("wtdr-cli-pil-hand-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("pil.csv"), dir.join("scene.csv"));
    let hand = [
        "--hand-stiffness",
        "400",
        "--hand-damping",
        "3",
        "--hand-mass",
        "0.2",
        "--hand-setpoint",
        "0.008",
        "--duration",
        "0.5",
    ];
    for method in ["wtdr", "conventional"] {
        let mut pil = vec!["pil", "--local", "--telemetry", "--method", method];
        pil.extend(hand);
        pil.extend(["--csv", a.to_str().unwrap()]);
        wtdr_ok(&pil);
        let mut scene = vec!["scene", "wall1d", "--method", method];
        scene.extend(hand);
        scene.extend(["--csv", b.to_str().unwrap()]);
        wtdr_ok(&scene);
        let (ha, ra) = csv(&a);
        let (hb, rb) = csv(&b);
        assert_eq!((ra.len(), rb.len()), (500, 500));
        let col = |h: &[String], name: &str| h.iter().position(|c| c == name).unwrap();
        // The hand moves: the run is not the constant-force scene in disguise.
        let f_hand: Vec<f64> = rb
            .iter()
            .map(|r| r[col(&hb, "f_hand")].parse().unwrap())
            .collect();
        assert!(
            f_hand.iter().any(|&f| (f - f_hand[0]).abs() > 0.1),
            "{method}"
        );
        for name in &ha {
            let (ia, ib) = (col(&ha, name), col(&hb, name));
            for (k, (x, y)) in ra.iter().zip(&rb).enumerate() {
                if name == "f_hand" {
                    // Written at the channel's own precision: it reads back as that f32.
                    let sent: f32 = x[ia].parse().unwrap();
                    let exact: f64 = y[ib].parse().unwrap();
                    assert_eq!(sent, exact as f32, "{method}: f_hand at row {k}");
                } else {
                    assert_eq!(x[ia], y[ib], "{method}: column {name} at row {k}");
                }
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_controller_choice_missing_elf_and_missing_port_fail_clearly() {
    let out = wtdr(&["pil", "wall1d"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--port PATH, --qemu or --local"));

    let out = Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .args(["pil", "--qemu"])
        .env("WTDR_FIRMWARE_ELF", "/nonexistent/wtdr-firmware")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/wtdr-firmware not found"),
        "{err}"
    );

    let out = wtdr(&["link", "--port", "/nonexistent/tty", "ping"]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("cannot open serial port /nonexistent/tty")
    );

    let out = wtdr(&["pil", "wall_follow", "--method", "tdpa", "--local"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("conventional or wtdr"));
}

#[test]
fn wall_follow_pil_with_the_host_controller_writes_the_scene_csv() {
    // The scene's plant code with the controller behind the PIL loop: the CSV file must be the
    // one `wtdr scene wall_follow` writes, byte for byte (same columns, same values).
    let dir = std::env::temp_dir().join(format!("wtdr-cli-pil2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("pil.csv"), dir.join("scene.csv"));
    for method in ["wtdr", "conventional"] {
        for (cmd, path) in [(&["pil", "--local"][..], &a), (&["scene"][..], &b)] {
            // Both take the scene the same way: its name, first.
            let mut args = cmd.to_vec();
            args.push("wall_follow");
            args.extend([
                "--method",
                method,
                "--duration",
                "0.3",
                "--csv",
                path.to_str().unwrap(),
            ]);
            wtdr_ok(&args);
        }
        let (ha, ra) = csv(&a);
        assert_eq!(ra.len(), 300);
        assert!(ha.len() > 20, "{ha:?}");
        assert_eq!(
            std::fs::read(&a).unwrap(),
            std::fs::read(&b).unwrap(),
            "{method}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pil_watchdog_sets_the_device_period_within_the_protocol_bound() {
    // The protocol bounds the period to 1..=1000 ms (WATCHDOG_MIN_MS, WATCHDOG_MAX_MS); the host
    // controller has no watchdog. A device that starts at 100 ms reports the period it was set
    // to in its Hello after the run.
    for (ms, want) in [
        ("0", "--watchdog must be within"),
        ("1001", "--watchdog must be within"),
    ] {
        let out = wtdr(&["pil", "--port", "/nonexistent/tty", "--watchdog", ms]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{ms}: {err}");
    }
    let out = wtdr(&["pil", "--local", "--watchdog", "500"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--watchdog applies to a device"));

    let dev = pty_device::PtyDevice::start(100);
    let out = wtdr(&["link", "--port", &dev.path, "info"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("watchdog 100 ms"));
    let out = wtdr(&[
        "pil",
        "--port",
        &dev.path,
        "--watchdog",
        "700",
        "--duration",
        "0.05",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = wtdr(&["link", "--port", &dev.path, "info"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("watchdog 700 ms"), "{text}");
}

#[test]
fn pil_csv_streams_the_rows_the_run_made() {
    // Rows are written as they come: 0.05 s at T = 1 ms is 50 rows, the time column n T.
    let dir = std::env::temp_dir().join(format!("wtdr-pil-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pil.csv");
    wtdr_ok(&[
        "pil",
        "--local",
        "--duration",
        "0.05",
        "--csv",
        path.to_str().unwrap(),
    ]);
    let (header, rows) = csv(&path);
    assert_eq!(header[0], "t");
    assert_eq!(rows.len(), 50);
    for (n, r) in rows.iter().enumerate() {
        let t: f64 = r[0].parse().unwrap();
        assert!((t - n as f64 * 1e-3).abs() < 1e-12, "{t} at row {n}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
