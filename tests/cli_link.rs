//! `wtdr link set --cutoff`: the cut-off reaches the device when a filtered estimator uses it,
//! and is refused, naming `--cutoff`, when none would (an option applies or is refused).

mod pty_device;

use pty_device::PtyDevice;
use std::process::Command;

/// `wtdr link --port PORT --log LOG set ARGS`: exit code, stderr, and the log's `# params:` line.
fn set(port: &str, log: &std::path::Path, args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .args([
            "link",
            "--port",
            port,
            "--log",
            log.to_str().unwrap(),
            "set",
        ])
        .args(args)
        .output()
        .expect("run wtdr");
    let body = std::fs::read_to_string(log).unwrap_or_default();
    let params = body
        .lines()
        .find(|l| l.starts_with("# params: "))
        .unwrap_or_default()
        .to_string();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        params,
    )
}

#[test]
fn cutoff_applies_to_the_filtered_estimator_or_is_refused() {
    let dir = std::env::temp_dir().join(format!("wtdr-link-cutoff-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("link.log");
    let dev = PtyDevice::start(firmware_link::wire::WATCHDOG_MAX_MS);

    // The device starts with the default estimator (Tustin), which has no cut-off.
    let (code, err, _) = set(&dev.path, &log, &["--cutoff", "50"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("--cutoff"), "{err}");
    let (code, err, _) = set(
        &dev.path,
        &log,
        &["--estimator", "backward", "--cutoff", "50"],
    );
    assert_ne!(code, Some(0));
    assert!(
        err.contains("--cutoff") && err.contains("backward"),
        "{err}"
    );

    // Named with the filtered estimator, the cut-off is what the device holds afterwards; alone,
    // it retunes the device's filtered estimator. (The device's WTDR takes the Tustin estimate
    // only, whose band it can check: the filtered one goes with the conventional wall.)
    let (code, err, params) = set(
        &dev.path,
        &log,
        &[
            "--method",
            "conventional",
            "--estimator",
            "filtered",
            "--cutoff",
            "50",
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(params.contains("Filtered { cutoff_hz: 50.0 }"), "{params}");
    let (code, err, params) = set(&dev.path, &log, &["--cutoff", "80"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(params.contains("Filtered { cutoff_hz: 80.0 }"), "{params}");
    let _ = std::fs::remove_dir_all(&dir);
}
