//! Sweeps (grid validation, parallel run, verdict counts) and the accuracy measures against
//! independent computations.

use device_sim::accuracy::{impedance_error, params_at, steady_errors, BAND_HZ};
use device_sim::stability::{BandSplit, Grid, GridAxis, ScanPoint, StableRange, SweepParam};
use device_sim::wall1d::{Wall1dMethod, Wall1dParams};
use std::sync::atomic::{AtomicUsize, Ordering};

fn axis(param: SweepParam, lo: f64, hi: f64, n: usize, log: bool) -> GridAxis {
    GridAxis {
        param,
        lo,
        hi,
        n,
        log,
    }
}

#[test]
fn a_small_wtdr_map_splits_at_the_lower_band_edge() {
    // At m_d = 1 kg the lower stability edge is the lower passive edge b = kT/3 (eq. (27a) at
    // w = 0 changes sign there), so b/(kT) = 0.32 (4 % below) is unstable and 0.35 (5 % above)
    // is stable, at every stiffness.
    let grid = Grid {
        base: Wall1dParams::paper(Wall1dMethod::Wtdr),
        x: axis(SweepParam::ImpedanceRatio, 0.32, 0.35, 2, true),
        y: axis(SweepParam::Stiffness, 5e3, 2e4, 3, true),
        duration: 3.0,
    };
    let calls = AtomicUsize::new(0);
    let r = grid
        .run(&|| {
            calls.fetch_add(1, Ordering::Relaxed);
        })
        .unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 6);
    assert_eq!(r.cells.len(), 2);
    assert!(r.cells[0].iter().all(|c| !c.sim_stable));
    assert!(r.cells[1].iter().all(|c| c.sim_stable));
    assert_eq!(r.with_radius(), 6);
    assert_eq!(r.disagreements(), 0);
    // The band b/(kT) > 1/3 (eq. (29)'s lower edge, no upper edge) holds the stable column and
    // none of the unstable one: sufficient and necessary on this map.
    let split = r.band_split(1.0 / 3.0, None).unwrap();
    assert_eq!(
        split,
        BandSplit {
            inside: 3,
            inside_stable: 3,
            outside: 3,
            outside_unstable: 3
        }
    );
    assert!(split.sufficient() && split.necessary());
    // Each cell carries its own parameters: the stiffness axis is log-spaced 5e3, 1e4, 2e4.
    assert!((r.cells[0][1].y - 1e4).abs() < 1e-6);
}

#[test]
fn a_grid_with_zero_cells_is_refused() {
    let grid = Grid {
        base: Wall1dParams::paper(Wall1dMethod::Wtdr),
        x: axis(SweepParam::ImpedanceRatio, 0.1, 1.0, 0, true),
        y: axis(SweepParam::Mass, 0.1, 1.0, 3, true),
        duration: 3.0,
    };
    assert!(grid.run(&|| ()).unwrap_err().to_string().contains("x axis"));
    let mut g = grid;
    g.x.n = 2;
    g.y.lo = -1.0;
    assert!(g.validate().is_err());
}

/// Zero-order hold of a held sample sequence at theta = wT: (1 - e^{-j theta})/(j theta).
fn zoh(theta: f64) -> (f64, f64) {
    (theta.sin() / theta, (theta.cos() - 1.0) / theta)
}

#[test]
fn conventional_wall_impedance_error_is_the_hold_alone() {
    // The conventional wall's sampled transfer function is exactly k, so its displayed impedance
    // differs from the spring only by the hold: error(w) = |ZOH(wT) - 1|; the damped device adds
    // j w b_d. Computed here on the same frequency grid (whole samples per period).
    for method in [Wall1dMethod::Conventional, Wall1dMethod::Damped] {
        let p = params_at(method, 1000.0);
        let n = 5;
        let mut sum = 0.0;
        for i in 0..n {
            let f = BAND_HZ.0 * (BAND_HZ.1 / BAND_HZ.0).powf(i as f64 / (n - 1) as f64);
            let per = (1000.0 / f).round();
            let theta = std::f64::consts::TAU / per;
            let (zr, zi) = zoh(theta);
            let damper = theta * 1000.0 * p.device_damping / 10_000.0;
            sum += (zr - 1.0).powi(2) + (zi + damper).powi(2);
        }
        let want = (sum / n as f64).sqrt();
        let got = impedance_error(&p, n).unwrap();
        assert!(
            (got - want).abs() < 1e-3 * want,
            "{method:?}: {got} vs {want}"
        );
    }
}

#[test]
fn wtdr_renders_the_steady_spring_without_injecting_energy() {
    // Fig. 9a scene at 1 kHz: settles at f_h/k and its stored energy never goes negative.
    let (pen, injected) = steady_errors(&params_at(Wall1dMethod::Wtdr, 1000.0)).unwrap();
    assert!(pen < 1e-3, "penetration error {pen}");
    assert_eq!(injected, 0.0);
    // The conventional wall at the same rate injects energy and misses the rest position.
    let (pen_c, inj_c) = steady_errors(&params_at(Wall1dMethod::Conventional, 1000.0)).unwrap();
    assert!(pen_c > 1.0 && inj_c > 0.0);
}

/// The stable range of a scan names its first and last stable value, says when the scan is
/// stable up to its end, and whether a gap lies between.
#[test]
fn stable_range_of_a_scan() {
    let scan = |v: &[(f64, bool)]| -> Vec<ScanPoint> {
        v.iter()
            .map(|&(value, stable)| ScanPoint { value, stable })
            .collect()
    };
    let r = StableRange::of(&scan(&[
        (0.1, false),
        (0.5, true),
        (1.0, true),
        (2.0, false),
    ]))
    .unwrap();
    assert_eq!((r.lo, r.hi, r.contiguous), (0.5, Some(1.0), true));
    assert!(!r.reaches_scan_end());
    let r = StableRange::of(&scan(&[(0.1, true), (0.5, false), (1.0, true)])).unwrap();
    assert_eq!((r.lo, r.hi, r.contiguous), (0.1, None, false));
    assert!(r.reaches_scan_end());
    assert!(StableRange::of(&scan(&[(0.1, false)])).is_none());
}
