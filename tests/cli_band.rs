//! `wtdr band` end to end: eq. (29) in its JSON, and clear errors with a non-zero exit.

mod common;

use common::wtdr;
use std::process::Command;

#[test]
fn band_json_has_eq29_and_colgate() {
    let out = wtdr(&["band", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Eq. (29): 0.333 < b/(kT) < 3.579; eq. (14): kT/2 = 5 N·s/m for k = 10 kN/m, T = 1 ms.
    assert!((v["b_min_ratio"].as_f64().unwrap() - 1.0 / 3.0).abs() < 1e-6);
    assert!((v["b_max_ratio"].as_f64().unwrap() - 3.579).abs() < 1e-3);
    assert!((v["b_min"].as_f64().unwrap() - 10.0 / 3.0).abs() < 1e-5);
    assert!((v["conventional_damping_min"].as_f64().unwrap() - 5.0).abs() < 1e-12);
    assert!(v["b_max"].as_f64().is_some());
}

#[test]
fn band_reports_none_for_backward_difference() {
    let out = wtdr(&["band", "--velocity", "backward", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["b_min"].is_null() && v["b_max"].is_null());
    let text = String::from_utf8(wtdr(&["band", "--velocity", "backward"]).stdout).unwrap();
    assert!(text.contains("none"));
}

#[test]
fn bad_parameters_exit_non_zero_and_name_the_parameter() {
    for (args, needle) in [
        (vec!["band", "-k", "-1"], "stiffness k"),
        (
            vec!["band", "-k", "0", "--velocity", "tustin"],
            "stiffness k",
        ),
        (vec!["band", "-T", "0"], "period T"),
        (vec!["band", "-T", "nan"], "period T"),
        (
            vec!["band", "-b", "-2", "--velocity", "tustin"],
            "wave impedance b",
        ),
        (
            vec!["band", "--velocity", "filtered", "--cutoff", "700"],
            "filter cut-off",
        ),
    ] {
        let out = wtdr(&args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn wtdr_help_lists_the_commands() {
    let out = wtdr(&["--help"]);
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success());
    assert!(text.contains("Usage"));
    assert!(text.contains("band"));
    assert!(text.contains("app"));
}

/// Bare `wtdr` opens the app; with no display it must fail and say what to run instead.
#[test]
fn bare_wtdr_without_a_display_names_reproduce() {
    let out = Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run wtdr");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("wtdr reproduce"), "{err}");
    if cfg!(all(feature = "gui", target_os = "linux")) {
        assert!(err.contains("no display"), "{err}");
    }
}
