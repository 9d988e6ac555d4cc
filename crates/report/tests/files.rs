//! The report's files: PNG charts of every kind, `summary.json` and `REPORT.md` written whole.

use wtdr_report::chart::{self, Axis, ChartError, HeatMap, Panel, Series};

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("wtdr-report-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn is_png(p: &std::path::Path) -> bool {
    std::fs::read(p).is_ok_and(|b| b.len() > 1000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

#[test]
fn charts_write_png_files() {
    let d = tmpdir("charts");
    let xs: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    let ys: Vec<f64> = xs.iter().map(|x| x.sin()).collect();
    let p = d.join("lines.png");
    let panel = Panel {
        title: "sine".into(),
        y_label: "y".into(),
        series: vec![Series::new("sin", &xs, &ys)],
    };
    chart::line_panels(&p, "t", "x", &[panel.clone(), panel], 2).unwrap();
    assert!(is_png(&p));
    let ax = Axis {
        label: "x".into(),
        values: (1..=20).map(|i| i as f64).collect(),
        log: true,
    };
    let z: Vec<Vec<f64>> = ax
        .values
        .iter()
        .map(|x| ax.values.iter().map(|y| x - y).collect())
        .collect();
    let p = d.join("heat.png");
    let map = HeatMap {
        title: "x - y".into(),
        x: ax.clone(),
        y: ax.clone(),
        z,
        clip: 10.0,
        z_label: "z".into(),
        contour: 0.0,
        overlays: vec![],
        cell_text: None,
    };
    chart::heat_map(&p, &map).unwrap();
    assert!(is_png(&p));
    let mut empty = map.clone();
    empty.x.values.clear();
    empty.z.clear();
    let e = chart::heat_map(&d.join("empty.png"), &empty).unwrap_err();
    assert_eq!(e, ChartError::EmptyGrid);
    assert!(e.to_string().contains("zero cells"));
    // A field with one column fewer than its x axis: the error gives both shapes.
    let mut short = map.clone();
    short.z.pop();
    let e = chart::heat_map(&d.join("short.png"), &short).unwrap_err();
    assert_eq!(
        e,
        ChartError::GridShape {
            cells: (19, 20),
            axes: (20, 20)
        }
    );
    let e = chart::line_panels(&d.join("none.png"), "t", "x", &[], 1).unwrap_err();
    assert_eq!(e, ChartError::NoPanels);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn summary_and_report_are_written_whole() {
    use wtdr_report::markdown::{Report, Verdict};
    use wtdr_report::summary::{num, write_summary};
    let d = tmpdir("report");
    let v =
        serde_json::json!({"band": {"b_min_ratio": num(0.5), "b_max_ratio": num(f64::INFINITY)}});
    write_summary(&d.join("summary.json"), &v).unwrap();
    let back: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(back["band"]["b_min_ratio"], 0.5);
    assert!(back["band"]["b_max_ratio"].is_null());
    let mut r = Report::new("R", "intro");
    r.row("q", "1", "2", Verdict::Differs, "a|b");
    r.write(&d.join("REPORT.md")).unwrap();
    let md = std::fs::read_to_string(d.join("REPORT.md")).unwrap();
    assert!(md.contains("| q | 1 | 2 | **differs** | a\\|b |"));
    assert!(!d.join(".REPORT.md.partial").exists());
    let bad = d.join("no/such/dir/summary.json");
    assert!(write_summary(&bad, &v).is_err());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn output_errors_name_the_folder_and_keep_their_cause() {
    let d = tmpdir("errors");
    let file = d.join("not-a-dir");
    std::fs::write(&file, b"x").unwrap();
    let target = file.join("out");
    let opts = wtdr_report::reproduce::Options::quick(&target);
    let e = wtdr_report::reproduce::run(&opts, &|_, _| {}).unwrap_err();
    assert!(
        matches!(&e, wtdr_report::Error::CreateDir { dir, .. } if *dir == target),
        "{e:?}"
    );
    assert!(std::error::Error::source(&e).is_some());
    assert!(e.to_string().contains("cannot create output directory"));
    std::fs::remove_dir_all(&d).unwrap();
}

/// The tally at the top counts the table's verdicts, and each row that differs is repeated in
/// one line under it with its reason: counted here from the rows the test adds.
#[test]
fn report_opens_with_the_tally_and_the_rows_that_differ() {
    use wtdr_report::markdown::{Report, Verdict};
    let mut r = Report::new("R", "intro");
    let rows = [
        ("a", Verdict::Matches),
        ("b", Verdict::Differs),
        ("c", Verdict::Matches),
        ("d", Verdict::New),
        ("e", Verdict::Matches),
    ];
    for (q, v) in rows {
        r.row(q, "1", "2", v, format!("reason {q}"));
    }
    let md = r.to_markdown();
    let tally = md.find("**At a glance:** of 5 rows, 3 match the paper, 1 differs from it, and 1 is not in the paper.");
    let table = md.find("| quantity |");
    assert!(
        tally.is_some_and(|t| table.is_some_and(|tb| t < tb)),
        "{md}"
    );
    let listed = md
        .find("- **b**: paper 1, reproduced 2. reason b")
        .expect("the differing row");
    assert!(listed < table.unwrap());
    assert!(
        !md.contains("- **a**:"),
        "a matching row is not listed: {md}"
    );
}

/// REPORT.md and summary.json name the version and the commit they were built from: the version
/// of the package and an abbreviation of the checkout's HEAD, as git itself reports it.
#[test]
fn report_is_stamped_with_version_and_commit() {
    let (version, commit) = wtdr_report::markdown::provenance();
    assert_eq!(version, env!("CARGO_PKG_VERSION"));
    let head = std::process::Command::new("git")
        .args(["-C", env!("CARGO_MANIFEST_DIR"), "rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned());
    match head {
        Some(head) => {
            let hash = commit.strip_suffix("-modified").unwrap_or(commit);
            assert!(
                hash.len() >= 7 && head.starts_with(hash),
                "{commit} is not HEAD {head}"
            );
        }
        None => assert_eq!(commit, "unknown"),
    }
    let md = wtdr_report::markdown::Report::new("R", "intro").to_markdown();
    assert!(
        md.contains(&format!("wtdr {version}, commit {commit}")),
        "{md}"
    );
}
