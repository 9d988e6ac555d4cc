//! `wtdr scene wall_follow` and the two-link part of `wtdr reproduce` end to end.

mod common;

use common::{csv_on_stdout, read_json, reproduce_quick, stderr, words, wtdr};

/// One row per 1 ms sample (0.5 s -> 500 rows), the columns the figures need, and a handle that
/// starts 5 mm below the wall y = 0.2 m (the scene's start).
#[test]
fn scene_writes_the_table() {
    let (header, rows) =
        csv_on_stdout("scene wall_follow --method conventional --duration 0.5 --csv -");
    for c in words("t x y ydot f fy_desired fy_displayed hand_fy u v energy") {
        assert!(header.iter().any(|h| h == c), "missing {c}");
    }
    assert_eq!(rows.len(), 500);
    let y0: f64 = rows[0].split(',').nth(2).unwrap().parse().unwrap();
    assert!((y0 - 0.195).abs() < 1e-12);
}

/// Bad input: a clear message naming the parameter and a non-zero exit.
#[test]
fn bad_parameters_are_refused() {
    for (args, word) in [
        (vec!["--brake-lag", "-1"], "brake lag"),
        (vec!["--method", "tdpa"], "conventional or wtdr"),
        (vec!["--mass-scale", "0"], "mass-scale"),
        (vec!["--counts-per-rev", "0"], "counts per revolution"),
        (vec!["-b", "0"], "wave impedance"),
    ] {
        let mut a = vec!["scene", "wall_follow", "--duration", "0.1"];
        a.extend(args.iter());
        let out = wtdr(&a);
        assert!(!out.status.success(), "{args:?}");
        let err = stderr(&out);
        assert!(err.contains(word), "{args:?}: {err}");
    }
}

/// `reproduce` writes figs. 12 and 14 and the summary keys of the issue.
#[test]
fn reproduce_has_figs_12_and_14() {
    let dir = common::tmp("cli-wall-follow", "reproduce");
    let out = reproduce_quick(&dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = read_json(&dir.join("summary.json"));
    for fig in ["fig12", "fig14"] {
        assert!(s[fig]["contact_transitions"].as_u64().is_some(), "{fig}");
        assert!(s[fig]["penetration_std"].as_f64().unwrap() > 0.0, "{fig}");
        assert!(s[fig]["y_velocity_rms"].as_f64().unwrap() > 0.0, "{fig}");
    }
    assert!(s["wall_follow"]["sweep"]["points"].as_u64().unwrap() > 20);
    assert_eq!(s["wall_follow"]["chatter_map"]["cells"].as_u64(), Some(35));
    for f in [
        "fig12.csv",
        "fig14.csv",
        "fig12.png",
        "fig14.png",
        "fig12_14_path.png",
        "fig14_anchor.png",
        "wall_follow_sweep.csv",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
