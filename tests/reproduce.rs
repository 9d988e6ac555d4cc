//! `wtdr reproduce`, `wtdr scene` and `wtdr sweep` end to end: the files, the paper's facts in
//! `summary.json`, and clear errors with a non-zero exit for bad input.

mod common;

use common::{csv_on_stdout, read_json, reproduce_quick, stderr, words_then, wtdr, wtdr_ok};
use std::path::Path;

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("reproduce", name)
}

fn is_png(p: &Path) -> bool {
    std::fs::read(p).is_ok_and(|b| b.len() > 5000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

#[test]
fn reproduce_quick_writes_every_figure_and_the_papers_facts() {
    let d = tmp("repro");
    let out = reproduce_quick(&d);
    assert!(out.status.success(), "{}", stderr(&out));
    for name in [
        "fig5",
        "fig8",
        "fig9a",
        "fig9b",
        "map_wtdr_mass",
        "map_wtdr_stiffness",
        "map_wtdr_damping_mass",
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
    let s = read_json(&d.join("summary.json"));
    // Both files name the build they came from (the stamp itself is tested in wtdr-report).
    let (version, commit) = wtdr_report::markdown::provenance();
    assert_eq!(s["provenance"]["version"], version);
    assert_eq!(s["provenance"]["commit"], commit);
    let md = std::fs::read_to_string(d.join("REPORT.md")).unwrap();
    assert!(md.contains(&format!("commit {commit}")));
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
    fig9a_ripple_is_at_half_the_sample_rate(&d);
    assert!(f("fig9b.settling_time") > f("fig9a.settling_time"));
    assert!(f("fig9b.position_error").abs() > 3e-5);
    // Colgate's kT/2 = 5 N·s/m, found by simulation to within the stability rule's resolution.
    assert!((f("damped.critical_damping") - 5.0).abs() < 0.5);
    // The b/(kT) scan at 1 kg: `--quick` takes 24 points log-spaced over [0.05, 30]. Eq. (27a):
    // Q(b, 0) changes sign at b = kT/3, so the lowest stable point is the first grid point above
    // 1/3; the closed loop stays stable up to the grid's end (the band is not necessary; the
    // spectral radius at b/(kT) = 30 is checked by an independent model in
    // crates/report/tests/claims.rs).
    let grid: Vec<f64> = (0..24)
        .map(|i| 0.05 * (30.0f64 / 0.05).powf(i as f64 / 23.0))
        .collect();
    let first_above = grid.iter().copied().find(|&r| r > 1.0 / 3.0).unwrap();
    let r = &s["wtdr"]["stable_ratio_range_m1"];
    assert!(
        (r["lo"].as_f64().unwrap() - first_above).abs() < 1e-9,
        "{r}"
    );
    assert_eq!(r["hi_at_grid_edge"], true, "{r}");
    assert_eq!(r["contiguous"], true, "{r}");
    // Sec. 4.2 prints a steady wave magnitude of 0.118. Eq. (1) with xdot = 0 gives
    // |u| = f/sqrt(2b): 0.118 needs b = f^2/(2 0.118^2) at f = 3 N, or f = 0.118 sqrt(2b) at b = 35.
    let paper_wave = 0.118;
    assert!((f("wave_magnitude.eq1") - u).abs() < 1e-12);
    assert!(
        (f("wave_magnitude.b_for_paper_value") - 9.0 / (2.0 * paper_wave * paper_wave)).abs()
            < 1e-9
    );
    assert!((f("wave_magnitude.b_for_paper_value") - 323.2).abs() < 0.1);
    assert!((f("wave_magnitude.force_for_paper_value") - paper_wave * 70f64.sqrt()).abs() < 1e-9);
    assert!((f("wave_magnitude.force_for_paper_value") - 0.987).abs() < 1e-3);
    let report = std::fs::read_to_string(d.join("REPORT.md")).unwrap();
    let row = report
        .lines()
        .find(|l| l.starts_with("| fig. 9: steady wave magnitude"))
        .expect("wave magnitude row");
    // The simulated 3/sqrt(70) = 0.359 is three times the printed 0.118: the row says so.
    assert!(row.contains("**differs**"), "{row}");
    assert!(report.contains("![fig 5](fig5.png)"));
    counts_match_their_csv(&d, &s);
    every_csv_has_its_columns_in_the_dictionary(&d);
    std::fs::remove_dir_all(&d).unwrap();
}

/// Every CSV file of the run has a section in the column dictionary, docs/csv-columns.md (as
/// `device_sim::columns` reads it), and its header is that section's columns: the page lists
/// each column written, in order, and nothing more.
fn every_csv_has_its_columns_in_the_dictionary(d: &Path) {
    let mut files = 0;
    for entry in std::fs::read_dir(d).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        if !name.ends_with(".csv") {
            continue;
        }
        let doc = device_sim::columns::for_file(&name)
            .unwrap_or_else(|| panic!("{name} has no section in docs/csv-columns.md"));
        let text = std::fs::read_to_string(&path).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        assert!(doc.matches(&header), "{name}: {header:?}");
        files += 1;
    }
    // At least figs. 5, 8, 9a, 9b, 12, 14, the anchoring runs, five maps, accuracy and the two
    // wall_follow sweeps.
    assert!(files >= 15, "{files} CSV files");
}

/// Fig. 9a's last 0.1 s: f_d keeps a ripple while the position has settled, and the two-sample
/// mean (1 + z^-1)/2, whose only zero is at z = -1, removes most of it: the ripple is at fs/2.
fn fig9a_ripple_is_at_half_the_sample_rate(d: &Path) {
    let text = std::fs::read_to_string(d.join("fig9a.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (ix, i_f) = (col("x"), col("f"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let tail = &rows[rows.len() - 100..];
    let pp = |v: &[f64]| {
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let f: Vec<f64> = tail.iter().map(|r| r[i_f]).collect();
    let x: Vec<f64> = tail.iter().map(|r| r[ix]).collect();
    let mean2: Vec<f64> = f.windows(2).map(|p| 0.5 * (p[0] + p[1])).collect();
    let ripple = pp(&f);
    assert!(ripple > 1e-3, "ripple {ripple} N");
    assert!(pp(&mean2) < 0.2 * ripple, "{} vs {ripple}", pp(&mean2));
    // Settled: the position varies by under 1 % of the rest penetration f_h/k = 0.3 mm.
    assert!(pp(&x) < 0.01 * 3e-4, "{}", pp(&x));
}

/// The robustness and chatter-map counts of summary.json (and REPORT.md), recounted from the
/// per-point switch counts of their CSV files with the chatter rule (at least
/// `chatter_transitions` contact switches).
fn counts_match_their_csv(d: &Path, s: &serde_json::Value) {
    let wf = &s["wall_follow"];
    let limit = wf["chatter_transitions"].as_u64().unwrap() as f64;
    let rows = |name: &str| -> (Vec<String>, Vec<Vec<String>>) {
        let text = std::fs::read_to_string(d.join(name)).unwrap();
        let mut lines = text.lines();
        let head = lines.next().unwrap().split(',').map(String::from).collect();
        let body = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        (head, body)
    };
    let (head, body) = rows("wall_follow_sweep.csv");
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let (conv, wtdr) = (col("conv_transitions"), col("wtdr_transitions"));
    let num = |r: &Vec<String>, i: usize| r[i].parse::<f64>().unwrap();
    let conv_chatters = body.iter().filter(|r| num(r, conv) >= limit).count();
    let both = body
        .iter()
        .filter(|r| num(r, conv) >= limit && num(r, wtdr) < limit)
        .count();
    let sweep = &wf["sweep"];
    assert_eq!(sweep["points"], body.len());
    assert_eq!(sweep["conventional_chatters"], conv_chatters);
    // WTDR must also touch the wall to follow it: never more than the switch rule allows.
    assert!(sweep["paper_holds"].as_u64().unwrap() as usize <= both);
    let (head, body) = rows("wall_follow_chatter.csv");
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let (conv, wtdr) = (col("conv_transitions"), col("wtdr_transitions"));
    let map = &wf["chatter_map"];
    assert_eq!(map["cells"], body.len());
    assert_eq!(
        map["conventional_chatters"],
        body.iter().filter(|r| num(r, conv) >= limit).count()
    );
    assert!(
        map["wtdr_chatters"].as_u64().unwrap() as usize
            >= body.iter().filter(|r| num(r, wtdr) >= limit).count()
    );
    let report = std::fs::read_to_string(d.join("REPORT.md")).unwrap();
    assert!(report.contains(&format!(
        "conventional chatters in {} of {} cells",
        map["conventional_chatters"], map["cells"]
    )));
    assert!(report.contains(&format!(
        "at {} of {} points",
        sweep["paper_holds"], sweep["points"]
    )));
}

#[test]
fn reproduce_refuses_an_unwritable_directory() {
    let d = tmp("file");
    std::fs::write(&d, b"not a directory").unwrap();
    let out = reproduce_quick(&d.join("out"));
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
    let (header, rows) =
        csv_on_stdout("scene wall1d --method conventional --duration 0.01 --csv -");
    assert!(header.join(",").starts_with("t,x,xdot,f,u,v,energy"));
    // 0.01 s at 1 ms: 10 rows.
    assert_eq!(rows.len(), 10);
}

#[test]
fn scene_errors_name_what_is_wrong() {
    let out = wtdr(&["scene", "wall2d"]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(
        e.contains("'wall2d'") && e.contains("wall1d, wall_follow"),
        "{e}"
    );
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
    wtdr_ok(&words_then(
        "sweep --quiet --nx 3 --ny 2 --duration 1 --name m --out",
        &d,
    ));
    assert!(is_png(&d.join("m.png")));
    let j = read_json(&d.join("m.json"));
    assert_eq!(j["cells"], 6);
    let out = wtdr(&["sweep", "--nx", "0", "--out", d.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("zero cells"));
    std::fs::remove_dir_all(&d).unwrap();
}
