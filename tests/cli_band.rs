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
        (vec!["band", "--wall-damping", "-1"], "wall damping"),
        (vec!["band", "--wall-damping", "nan"], "wall damping"),
        (
            vec!["band", "-b", "-2", "--velocity", "tustin"],
            "wave impedance b",
        ),
        // 700 Hz at 1 ms: f_c·T = 0.7, at or above the Nyquist frequency of 500 Hz; the period
        // and the cut-off are named (the core's error says "filter cut-off" alone).
        (
            vec!["band", "--velocity", "filtered", "--cutoff", "700"],
            "-T/--period = 0.001 s",
        ),
        (
            vec!["band", "--velocity", "filtered", "--cutoff", "700"],
            "--cutoff = 700 Hz",
        ),
        (
            vec!["band", "--velocity", "filtered", "--cutoff", "nan"],
            "--cutoff must be a finite frequency",
        ),
        // The cut-off is read by the filtered estimator only: given with another, or with the
        // closed form (no --velocity), it is refused rather than ignored.
        (vec!["band", "--cutoff", "nan"], "--cutoff does not apply"),
        (
            vec!["band", "--velocity", "tustin", "--cutoff", "50"],
            "--cutoff does not apply",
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

/// Complex numbers for the test's own transfer function, as `glam` vectors `(re, im)`:
/// `rotate` is the complex product.
type Cx = glam::DVec2;

fn cx(re: f64) -> Cx {
    Cx::new(re, 0.0)
}

fn div(a: Cx, b: Cx) -> Cx {
    a.rotate(Cx::new(b.x, -b.y)) / b.length_squared()
}

/// `H(e^{jθ})` (sampled position to device force) of WTDR without delay on a spring-damper
/// environment, solved by hand from the recurrences of DESIGN.md (eqs. 15, 16, the Tustin
/// estimate and the trapezoidal environment), with `w = z⁻¹ = e^{−jθ}`:
///
/// - Tustin: `V_d = G·X`, `G = 2(1 − w)/(T(1 + w))`;
/// - environment `f_e = k·x_e + B·ẋ_e`, `x_e` integrated by the trapezoid: `F_e = Z·Ẋ_e` with
///   `Z = kT(1 + w)/(2(1 − w)) + B`;
/// - eq. (16): `Ẋ_e = (√(2b)·U − F_e)/b`, so `F_e = √(2b)·Z·U/(b + Z)`, and
///   `V = w·U − √(2/b)·F_e = R·U` with `R = w − 2Z/(b + Z)`;
/// - eq. (15): `U = √(2b)·V_d − w·V`, so `U = √(2b)·V_d/(1 + w·R)`, and
///   `F_d = b·V_d − √(2b)·V = b·V_d·(1 + w·R − 2R)/(1 + w·R)`.
fn wtdr_spring_damper(b: f64, k: f64, damping: f64, t: f64, theta: f64) -> Cx {
    let w = Cx::new(theta.cos(), -theta.sin());
    let one = cx(1.0);
    let g = div(cx(2.0 / t).rotate(one - w), one + w);
    let z = div(cx(0.5 * k * t).rotate(one + w), one - w) + cx(damping);
    let r = w - div(2.0 * z, cx(b) + z);
    let wr = w.rotate(r);
    div(b * g.rotate(one + wr - 2.0 * r), one + wr)
}

/// Eq. (13)'s right-hand side, `T/2 · Re{(1 − e^{−jθ})H}/(1 − cos θ)`, at its largest over a
/// dense grid of `θ ∈ (0, π)`: negative iff the interface is passive with no device damping.
fn eq13_sup(b: f64, k: f64, damping: f64, t: f64) -> f64 {
    const N: usize = 20_000;
    (1..N)
        .map(|i| {
            let th = std::f64::consts::PI * i as f64 / N as f64;
            let h = wtdr_spring_damper(b, k, damping, t, th);
            let one_minus_w = Cx::new(1.0 - th.cos(), th.sin());
            0.5 * t * one_minus_w.rotate(h).x / (1.0 - th.cos())
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The band of `b` passing [`eq13_sup`]: a log scan of `b/(kT) ∈ [0.05, 30]`, then bisection of
/// both edges. `None` when no scanned `b` passes; an upper edge of `None` when it is beyond 30 kT.
fn band_by_hand(k: f64, damping: f64, t: f64) -> Option<(f64, Option<f64>)> {
    let kt = k * t;
    let passive = |b: f64| eq13_sup(b, k, damping, t) < 0.0;
    let at = |i: usize| kt * 0.05 * (600f64).powf(i as f64 / 300.0);
    let first = (0..=300).find(|&i| passive(at(i)))?;
    let last = (first..=300)
        .take_while(|&i| passive(at(i)))
        .last()
        .unwrap();
    let edge = |mut fail: f64, mut pass: f64| {
        for _ in 0..60 {
            let mid = 0.5 * (fail + pass);
            if passive(mid) {
                pass = mid;
            } else {
                fail = mid;
            }
        }
        pass
    };
    let lo = if first == 0 {
        at(0)
    } else {
        edge(at(first - 1), at(first))
    };
    let hi = (last < 300).then(|| edge(at(last + 1), at(last)));
    Some((lo, hi))
}

fn band_json(args: &[&str]) -> serde_json::Value {
    let out = wtdr(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `--wall-damping B` gives the band of the damped wall: eq. (13) on the implemented WTDR agrees
/// with the test's own eq. (13) of a spring-damper environment (its H(z) solved from the
/// recurrences above), and differs from the undamped band; the output says which formula it used.
#[test]
fn wall_damping_band_is_eq13_of_the_spring_damper_environment() {
    let (k, t) = (10_000.0, 1e-3);
    let undamped = band_json(&["band", "--json"]);
    for damping in [0.0, 2.0, 10.0, 30.0] {
        let b = damping.to_string();
        let v = band_json(&[
            "band",
            "--json",
            "--velocity",
            "tustin",
            "--wall-damping",
            &b,
        ]);
        assert_eq!(v["band_method"], "eq13", "B = {b}");
        let expected = band_by_hand(k, damping, t);
        match expected {
            None => assert!(v["b_min"].is_null(), "B = {b}: {v}"),
            Some((lo, hi)) => {
                let got_lo = v["b_min"].as_f64().unwrap();
                assert!(
                    (got_lo / lo - 1.0).abs() < 1e-4,
                    "B = {b}: {got_lo} vs {lo}"
                );
                match hi {
                    Some(hi) => {
                        let got = v["b_max"].as_f64().unwrap();
                        assert!((got / hi - 1.0).abs() < 1e-4, "B = {b}: {got} vs {hi}");
                    }
                    None => assert!(v["b_max"].is_null(), "B = {b}: {v}"),
                }
            }
        }
        // Without --velocity the damped wall is not given eq. (29)'s closed form.
        let auto = band_json(&["band", "--json", "--wall-damping", &b]);
        if damping == 0.0 {
            assert_eq!(auto["band_method"], "closed-form");
            // B = 0: eq. (13) on the implementation reproduces the closed form of eq. (29),
            // 0.333 < b/(kT) < 3.579, and so does the test's own eq. (13).
            let (lo, hi) = expected.unwrap();
            assert!((lo / (k * t) - 1.0 / 3.0).abs() < 1e-4, "{lo}");
            assert!((hi.unwrap() / (k * t) - 3.579).abs() < 1e-3, "{hi:?}");
            for key in ["b_min", "b_max"] {
                let (e13, closed) = (v[key].as_f64().unwrap(), auto[key].as_f64().unwrap());
                assert!(
                    (e13 / closed - 1.0).abs() < 1e-5,
                    "{key}: {e13} vs {closed}"
                );
            }
        } else {
            assert_eq!(auto["band_method"], "eq13");
            assert_eq!(auto["b_min"], v["b_min"]);
            assert_eq!(auto["b_max"], v["b_max"]);
            assert!(auto["source"].as_str().unwrap().contains("B = 0 only"));
            assert_ne!(auto["b_min"], undamped["b_min"], "B = {b}");
        }
    }
    let text = String::from_utf8(wtdr(&["band", "--wall-damping", "10"]).stdout).unwrap();
    assert!(
        text.contains("eq. (13)") && text.contains("B = 10"),
        "{text}"
    );
    let text = String::from_utf8(wtdr(&["band"]).stdout).unwrap();
    assert!(text.contains("closed form"), "{text}");
}
