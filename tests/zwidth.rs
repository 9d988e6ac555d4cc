//! The Z-width chart (`device_sim::zwidth`, `wtdr zwidth`) against what is known of it
//! independently: Colgate's bound derived by hand for the conventional wall, the Jury test of
//! the hand-derived closed loop of a sampled spring on a mass, and eq. (29).

mod common;

use common::{stderr, words_then, wtdr};
use device_sim::stability::{GridAxis, SweepParam};
use device_sim::wall1d::Wall1dMethod;
use device_sim::zwidth::{WtdrRule, Zwidth};
use wtdr_core::analysis::required_damping;
use wtdr_core::passivity::{band_closed_form, colgate_min_damping};
use wtdr_core::renderer::{Method, RendererParams};
use wtdr_core::velocity::Estimator;
use wtdr_report::reproduce::zwidth::paper_zwidth;

const T: f64 = 1e-3;

/// A small chart at the paper's device (m_d = 1 kg, T = 1 ms) with `estimator`, device damping
/// `bd`, short runs.
fn chart(estimator: Estimator, bd: f64, nk: usize, nb: usize) -> Zwidth {
    let mut z = paper_zwidth((nk, nb), 1.0);
    z.base.controller.estimator = estimator;
    z.base.device_damping = bd;
    z.frequencies.n = 4;
    z
}

/// Eq. (13) for the conventional wall `f = k x + B v̂` by hand. With the backward difference
/// `v̂ = (1 − z⁻¹)x/T`: Re{(1 − z⁻¹)H}/(1 − cos θ) = k − (2B/T) cos θ, since
/// Re{(1 − z⁻¹)²} = −2 cos θ (1 − cos θ); so the right-hand side is `kT/2 − B cos θ`, whose
/// supremum over `0 < θ < π` is `kT/2 + |B|`: Colgate's bound, exactly. With the Tustin
/// estimate `v̂ = (2/T)(1 − z⁻¹)/(1 + z⁻¹) x = (2/T) j tan(θ/2) x`, Re{(1 − z⁻¹) j tan(θ/2)} =
/// −2 sin²(θ/2): the right-hand side is `kT/2 − B` at every θ. So the Tustin damper is itself
/// passive, and Colgate's line holds only at B = 0 (the controller refuses B < 0).
#[test]
fn conventional_eq13_is_colgates_bound_with_the_backward_difference_and_kt2_minus_b_with_tustin() {
    for k in [300.0, 1e4, 2e5] {
        for b in [0.0, 0.5, 3.0, 7.0, 12.0] {
            let p = |estimator| RendererParams {
                stiffness: k as f32,
                wall_damping: b as f32,
                estimator,
                ..RendererParams::default()
            };
            let (k32, b32) = (k as f32 as f64, b as f32 as f64);
            let backward = required_damping(Method::Conventional, &p(Estimator::Backward)).unwrap();
            let colgate = colgate_min_damping(k32, T as f32 as f64, b32);
            assert!(
                (backward - colgate).abs() <= 1e-6 * colgate.max(1.0),
                "k {k}, B {b}: eq. (13) {backward}, Colgate {colgate}"
            );
            let tustin = required_damping(Method::Conventional, &p(Estimator::Tustin)).unwrap();
            let by_hand = 0.5 * k32 * (T as f32 as f64) - b32;
            assert!(
                (tustin - by_hand).abs() <= 1e-6 * by_hand.abs().max(1.0),
                "k {k}, B {b}: eq. (13) {tustin}, kT/2 - B {by_hand}"
            );
        }
    }
}

/// The chart's passive set of the conventional and damped walls with the backward difference is
/// the region below Colgate's line `b_d > kT/2 + |B|` (every cell away from the line by more than
/// the eq. (13) test's resolution).
#[test]
fn the_conventional_passive_set_is_colgates_region_with_the_backward_difference() {
    let z = chart(Estimator::Backward, 8.0, 9, 9);
    let r = z.run(&|_, _| {}).unwrap();
    for method in [Wall1dMethod::Conventional, Wall1dMethod::Damped] {
        let m = r.method(method).unwrap();
        let mut inside = 0;
        for j in 0..z.damping.n {
            for i in 0..z.stiffness.n {
                let (k, b) = (z.stiffness.value(i), z.damping.value(j));
                let need = colgate_min_damping(k as f32 as f64, T, b as f32 as f64);
                if (need - m.device_damping).abs() < 1e-6 * need.max(1.0) {
                    continue;
                }
                let colgate = m.device_damping > need;
                inside += colgate as usize;
                assert_eq!(m.passive(j, i), Some(colgate), "{method:?} k {k} B {b}");
            }
        }
        assert!(inside > 0, "{method:?}: no cell below Colgate's line");
    }
}

/// The conventional spring at B = 0 on a mass `m` with damping `b_d` and a zero-order hold: with
/// `e = exp(−b_d T/m)` the exact one-period map of `[x, v]` under a held force `−k x(n)` is
/// `v' = e v − (1 − e)/b_d · k x`, `x' = x + (m/b_d)(1 − e) v − (T − (m/b_d)(1 − e))/b_d · k x`.
/// Its 2×2 matrix is stable (Jury) iff `|det| < 1` and `|tr| < 1 + det`. With no damping
/// (`e → 1`) `det = 1 + kT²/(2m) > 1`: the undamped sampled spring is unstable for every k.
/// The chart's conventional row at B = 0 is checked against this at every grid k whose
/// spectral radius by hand is clear of 1 by 1e-6.
#[test]
fn the_conventional_stable_set_at_zero_damping_is_the_jury_region_of_the_sampled_spring() {
    for bd in [0.0, 6.0] {
        let z = Zwidth {
            damping: GridAxis {
                param: SweepParam::Stiffness,
                lo: 0.0,
                hi: 0.0,
                n: 1,
                log: false,
            },
            ..chart(Estimator::Tustin, bd, 25, 1)
        };
        let r = z.run(&|_, _| {}).unwrap();
        let m = r.method(Wall1dMethod::Conventional).unwrap();
        let mass = z.base.mass;
        let mut checked = 0;
        for i in 0..z.stiffness.n {
            let k = z.stiffness.value(i) as f32 as f64;
            let (a, bb, c, d) = if bd == 0.0 {
                (1.0 - k * T * T / (2.0 * mass), T, -k * T / mass, 1.0)
            } else {
                let e = (-bd * T / mass).exp();
                let g = (mass / bd) * (1.0 - e);
                (1.0 - (T - g) / bd * k, g, -(1.0 - e) / bd * k, e)
            };
            let (tr, det) = (a + d, a * d - bb * c);
            let disc = tr * tr - 4.0 * det;
            let rho = if disc >= 0.0 {
                (0.5 * (tr.abs() + disc.sqrt())).abs()
            } else {
                det.sqrt()
            };
            let jury = det.abs() < 1.0 && tr.abs() < 1.0 + det;
            assert_eq!(jury, rho < 1.0, "k {k}: the Jury test and the radius agree");
            if (rho - 1.0).abs() < 1e-6 {
                continue;
            }
            checked += 1;
            assert_eq!(
                m.stable[0][i], jury,
                "b_d {bd}, k {k}: radius by hand {rho}"
            );
        }
        assert!(checked >= 20, "{checked}");
        if bd == 0.0 {
            assert!(m.stable[0].iter().all(|s| !s), "undamped: nothing stable");
        }
    }
}

/// WTDR's b follows its stiffness inside eq. (29)'s band (the rule of the chart), and with the
/// Tustin estimate and the trapezoidal environment, the pair whose eq. (13) reproduces eq.
/// (29) (DESIGN.md), every k of the chart is passive at B = 0 with no device damping.
#[test]
fn wtdr_b_lies_in_the_eq29_band_and_every_k_is_passive_at_zero_damping() {
    let z = Zwidth {
        damping: GridAxis {
            param: SweepParam::Stiffness,
            lo: 0.0,
            hi: 4.0,
            n: 3,
            log: false,
        },
        ..chart(Estimator::Tustin, 0.0, 9, 3)
    };
    for i in 0..z.stiffness.n {
        let k = z.stiffness.value(i);
        let band = band_closed_form(k, T).unwrap();
        let b = WtdrRule::default().impedance(k, T).unwrap();
        assert!(
            b > band.lo && b < band.hi.unwrap(),
            "k {k}: b {b} outside {band:?}"
        );
        let g = z.row_grid(Wall1dMethod::Wtdr, 0).unwrap();
        let p = g.params_at(g.x.value(i), g.y.value(0));
        let rel = (p.controller.wave_impedance as f64 - b).abs() / b;
        assert!(
            rel < 1e-6,
            "k {k}: cell b {} vs {b}",
            p.controller.wave_impedance
        );
    }
    let r = z.run(&|_, _| {}).unwrap();
    let w = r.method(Wall1dMethod::Wtdr).unwrap();
    assert_eq!(z.damping.value(0), 0.0);
    for i in 0..z.stiffness.n {
        assert_eq!(w.passive(0, i), Some(true), "k {}", z.stiffness.value(i));
    }
    // TDPA is not linear: no eq. (13) set.
    assert!(r
        .method(Wall1dMethod::Tdpa)
        .unwrap()
        .passive(0, 0)
        .is_none());
}

/// `wtdr zwidth` writes its PNGs, CSVs and JSON; the edges CSV has the dictionary's columns
/// and one row per method and B; a bad range or mass is refused naming the flag.
#[test]
fn cli_zwidth_writes_its_files_and_refuses_bad_input_naming_the_flag() {
    let d = common::tmp("zwidth", "files");
    let out = wtdr(&words_then(
        "zwidth --quiet --nk 4 --nb 3 --nf 3 --duration 0.3 --out",
        &d,
    ));
    assert!(out.status.success(), "{}", stderr(&out));
    for f in [
        "zwidth.png",
        "zwidth_envelope.png",
        "zwidth.csv",
        "zwidth_envelope.csv",
        "zwidth.json",
    ] {
        assert!(d.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(d.join("zwidth.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let doc = device_sim::columns::for_file("zwidth.csv").unwrap();
    assert!(doc.matches(&header), "{header:?}");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 5 * 3);
    for row in &rows {
        assert_eq!(row.len(), header.len());
        for v in &row[1..] {
            v.parse::<f64>().unwrap();
        }
    }
    let j = common::read_json(&d.join("zwidth.json"));
    assert_eq!(j["fixed"]["mass"], 1.0);
    assert!(j["fixed"].get("stiffness").is_none());
    assert_eq!(
        j["methods"]["wtdr"]["stable_k_max"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    for (line, flag) in [
        ("zwidth --quiet --k-range 0,100", "--k-range"),
        ("zwidth --quiet --mass -1", "--mass"),
        ("zwidth --quiet --nb 0", "--nb"),
        ("zwidth --quiet --b-range -1,5", "--b-range"),
        ("zwidth --quiet --f-range 1,600", "--f-range"),
    ] {
        let out = wtdr(&common::words(line));
        assert_eq!(out.status.code(), Some(2), "{line}");
        assert!(stderr(&out).contains(flag), "{line}: {}", stderr(&out));
    }
    std::fs::remove_dir_all(&d).unwrap();
}
