//! `wtdr reproduce`, `wtdr scene` and `wtdr sweep` end to end: the files, the paper's facts in
//! `summary.json`, and clear errors with a non-zero exit for bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

fn wtdr(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .args(args)
        .output()
        .expect("run wtdr")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wtdr-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn is_png(p: &Path) -> bool {
    std::fs::read(p).is_ok_and(|b| b.len() > 5000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn reproduce_quick_writes_every_figure_and_the_papers_facts() {
    let d = tmp("repro");
    let out = wtdr(&[
        "reproduce",
        "--quick",
        "--quiet",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for name in [
        "fig5",
        "fig8",
        "fig9a",
        "fig9b",
        "map_wtdr_mass",
        "map_wtdr_stiffness",
        "map_damped_mass",
        "map_tdpa_mass",
        "accuracy_speed",
    ] {
        assert!(is_png(&d.join(format!("{name}.png"))), "{name}.png");
        let csv = std::fs::read_to_string(d.join(format!("{name}.csv"))).unwrap();
        assert!(csv.lines().count() > 2, "{name}.csv");
    }
    let fig5 = std::fs::read_to_string(d.join("fig5.csv")).unwrap();
    assert!(fig5.starts_with("t,x,xdot,f,u,v,energy,"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    let f = |path: &str| -> f64 {
        path.split('.')
            .fold(&s, |v, k| &v[k])
            .as_f64()
            .unwrap_or_else(|| panic!("{path} missing"))
    };
    // Eq. (27a) vanishes at b = kT/3: the band's lower edge; the upper edge is 3.5796 (eq. 29).
    assert!((f("band.b_min_ratio") - 1.0 / 3.0).abs() < 1e-6);
    assert!((f("band.b_max_ratio") - 3.5796).abs() < 1e-3);
    // Fig. 5: active wall; fig. 9a: passive, settled, u = -v = f_h/sqrt(2b) (eq. 1).
    assert!(f("fig5.min_energy") < 0.0);
    assert!(f("fig5.max_penetration") > 3e-4);
    assert!(f("fig9a.min_energy") >= 0.0);
    let u = 3.0 / 70f64.sqrt();
    assert!((f("fig9a.steady_u") - u).abs() < 0.01 * u);
    assert!((f("fig9a.steady_v") + u).abs() < 0.01 * u);
    assert!((f("fig9a.final_force") - 3.0).abs() < 0.01);
    assert!(f("fig9b.settling_time") > f("fig9a.settling_time"));
    assert!(f("fig9b.position_error").abs() > 3e-5);
    // Colgate's kT/2 = 5 N·s/m, found by simulation to within the stability rule's resolution.
    assert!((f("damped.critical_damping") - 5.0).abs() < 0.5);
    let r = &s["wtdr"]["stable_ratio_range_m1"];
    assert!(r["lo"].as_f64().unwrap() < 0.5);
    assert!(r["hi"].is_null() == r["hi_at_grid_edge"].as_bool().unwrap());
    assert!(s["wave_magnitude"]["paper"].as_f64() == Some(0.118));
    let report = std::fs::read_to_string(d.join("REPORT.md")).unwrap();
    assert!(report.contains("0.118") && report.contains("![fig 5](fig5.png)"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn reproduce_refuses_an_unwritable_directory() {
    let d = tmp("file");
    std::fs::write(&d, b"not a directory").unwrap();
    let target = d.join("out");
    let out = wtdr(&[
        "reproduce",
        "--quick",
        "--quiet",
        "--out",
        target.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("cannot create output directory"),
        "{}",
        stderr(&out)
    );
    std::fs::remove_file(&d).unwrap();
}

#[test]
fn scene_writes_csv_to_stdout() {
    let out = wtdr(&[
        "scene",
        "wall1d",
        "--method",
        "conventional",
        "--duration",
        "0.01",
        "--csv",
        "-",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("t,x,xdot,f,u,v,energy"));
    // 0.01 s at 1 ms: 10 rows.
    assert_eq!(lines.count(), 10);
}

#[test]
fn scene_errors_name_what_is_wrong() {
    let out = wtdr(&["scene", "wall2d"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("unknown scene 'wall2d'"));
    let out = wtdr(&["scene", "wall1d", "--mass", "-1"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("mass"), "{}", stderr(&out));
    let out = wtdr(&["scene", "wall1d", "--method", "magic"]);
    assert!(!out.status.success());
    let out = wtdr(&["scene", "wall1d", "--delay", "0.0105"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("delay"), "{}", stderr(&out));
}

#[test]
fn sweep_writes_a_map_and_refuses_an_empty_grid() {
    let d = tmp("sweep");
    let out = wtdr(&[
        "sweep",
        "--quiet",
        "--nx",
        "3",
        "--ny",
        "2",
        "--duration",
        "1",
        "--out",
        d.to_str().unwrap(),
        "--name",
        "m",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(is_png(&d.join("m.png")));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("m.json")).unwrap()).unwrap();
    assert_eq!(j["cells"], 6);
    let out = wtdr(&["sweep", "--nx", "0", "--out", d.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("zero cells"));
    std::fs::remove_dir_all(&d).unwrap();
}
