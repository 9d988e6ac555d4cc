//! Tests of the shared scene machinery: the run table and its CSV.

use device_sim::{record, Scene, Snapshot, Table, Wall1dSnapshot};

/// A scene whose exact answer is known: x(t) = t^2 sampled at T.
struct Parabola {
    n: usize,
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
        self.n as f64 * 0.01
    }
    fn step(&mut self, row: &mut [f64]) {
        let t = self.time();
        row[0] = t * t;
        row[1] = -1.0;
        self.n += 1;
    }
    fn reset(&mut self) {
        self.n = 0;
    }
    fn snapshot(&self) -> Snapshot {
        Snapshot::Wall1d(Wall1dSnapshot::default())
    }
}

#[test]
fn record_keeps_time_first_and_decimates() {
    let mut s = Parabola { n: 0 };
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
