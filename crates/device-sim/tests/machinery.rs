//! Tests of the shared scene machinery: the run table and its CSV, the charts, the report files.

use device_sim::chart::{self, Axis, HeatMap, Panel, Series};
use device_sim::{record, Scene, Snapshot, Table, Wall1dSnapshot};

/// A scene whose exact answer is known: x(t) = t^2 sampled at T.
struct Parabola {
    k: usize,
}

impl Scene for Parabola {
    fn name(&self) -> &'static str {
        "parabola"
    }
    fn model(&self) -> String {
        "x = t^2".into()
    }
    fn period(&self) -> f64 {
        0.01
    }
    fn columns(&self) -> Vec<&'static str> {
        vec!["x", "f"]
    }
    fn time(&self) -> f64 {
        self.k as f64 * 0.01
    }
    fn step(&mut self, row: &mut [f64]) {
        let t = self.time();
        row[0] = t * t;
        row[1] = -1.0;
        self.k += 1;
    }
    fn reset(&mut self) {
        self.k = 0;
    }
    fn snapshot(&self) -> Snapshot {
        Snapshot::Wall1d(Wall1dSnapshot::default())
    }
}

#[test]
fn record_keeps_time_first_and_decimates() {
    let mut s = Parabola { k: 0 };
    // 1 s at 10 ms is 100 samples; every 10th kept is 10 rows at t = 0, 0.1, ..., 0.9.
    let t = record(&mut s, 1.0, 10);
    assert_eq!(t.names(), ["t", "x", "f"]);
    assert_eq!(t.len(), 10);
    for (i, (&ti, &xi)) in t.t().iter().zip(t.column("x").unwrap()).enumerate() {
        let want = i as f64 * 0.1;
        assert!((ti - want).abs() < 1e-12);
        assert!((xi - want * want).abs() < 1e-12);
    }
}

#[test]
fn csv_round_trips_values_exactly() {
    let mut t = Table::new(&["x", "energy"]);
    let vals = [0.1 + 0.2, -1.0 / 3.0, 1e-300, f64::NAN];
    for (i, v) in vals.iter().enumerate() {
        t.push(i as f64, &[*v, -*v]);
    }
    let mut buf = Vec::new();
    t.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,energy"));
    for (v, line) in vals.iter().zip(lines) {
        let x: f64 = line.split(',').nth(1).unwrap().parse().unwrap();
        assert!(x.to_bits() == v.to_bits() || (x.is_nan() && v.is_nan()));
    }
}

#[test]
fn short_rows_fill_with_nan_not_shift() {
    let mut t = Table::new(&["a", "b"]);
    t.push(0.0, &[1.0]);
    assert_eq!(t.column("a").unwrap(), [1.0]);
    assert!(t.column("b").unwrap()[0].is_nan());
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("device-sim-{}-{name}", std::process::id()));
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
    };
    chart::heat_map(&p, &map).unwrap();
    assert!(is_png(&p));
    let mut empty = map.clone();
    empty.x.values.clear();
    empty.z.clear();
    let e = chart::heat_map(&d.join("empty.png"), &empty).unwrap_err();
    assert!(e.0.contains("zero cells"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn summary_and_report_are_written_whole() {
    use device_sim::report::{num, write_summary, Report, Verdict};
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
