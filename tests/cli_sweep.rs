//! `wtdr sweep` refuses a grid whose axes cannot mean what they say, naming the axis and the fix.

mod common;

use common::{stderr, words, wtdr};

fn refused(line: &str) -> String {
    let out = wtdr(&words(line));
    assert_eq!(out.status.code(), Some(2), "{line}: {}", stderr(&out));
    stderr(&out)
}

#[test]
fn the_same_parameter_on_both_axes_is_refused() {
    let err = refused("sweep --method wtdr --x mass --y mass --nx 2 --ny 2 --quiet");
    assert!(err.contains("--x and --y both sweep mass"), "{err}");
}

/// b/(kT) is read by WTDR alone (the wave impedance b of eqs. (1)-(2)); on another method's map
/// every column would be the same run.
#[test]
fn a_ratio_axis_is_refused_for_methods_without_a_wave_impedance() {
    for method in ["conventional", "damped", "tdpa", "tdpa-velocity"] {
        let err = refused(&format!(
            "sweep --method {method} --x ratio --nx 2 --ny 2 --quiet"
        ));
        assert!(
            err.contains("--x ratio") && err.contains(&format!("--method {method}")),
            "{err}"
        );
    }
    let err = refused("sweep --method conventional --x damping --y ratio --nx 2 --ny 2 --quiet");
    assert!(err.contains("--y ratio"), "{err}");
}

/// A log-spaced axis needs both ends above zero; the error says how to get an even one.
#[test]
fn a_log_axis_through_zero_suggests_the_linear_scale() {
    let err = refused("sweep --method wtdr --x ratio --x-range 0,10 --nx 2 --ny 2 --quiet");
    assert!(
        err.contains("--x-range 0,10") && err.contains("--x-scale lin"),
        "{err}"
    );
    let err = refused("sweep --method wtdr --y mass --y-range -1,1 --nx 2 --ny 2 --quiet");
    assert!(err.contains("--y-scale lin"), "{err}");
}

#[test]
fn an_option_an_axis_overrides_is_refused() {
    let err = refused("sweep --method wtdr --y mass --mass 0.2 --nx 2 --ny 2 --quiet");
    assert!(err.contains("--mass") && err.contains("--y"), "{err}");
}

/// The map's JSON records what every cell shares, as given on the command line: here the mass
/// and the period (given as a rate, 1/2000 s), and not the two swept parameters; its CSV names
/// the cell index `cell` and the axes by their parameters.
#[test]
fn the_maps_json_records_its_fixed_parameters() {
    let d = common::tmp("sweep", "fixed");
    let out = wtdr(&common::words_then(
        "sweep --quiet --method wtdr --x ratio --y stiffness --mass 0.5 --rate 2000 --nx 2 --ny 2 \
         --duration 0.5 --name m --out",
        &d,
    ));
    assert!(out.status.success(), "{}", stderr(&out));
    let j = common::read_json(&d.join("m.json"));
    let fixed = &j["fixed"];
    assert_eq!(fixed["method"], "wtdr");
    assert_eq!(fixed["mass"], 0.5);
    assert_eq!(fixed["period"], 1.0 / 2000.0);
    assert_eq!(fixed["duration"], 0.5);
    assert_eq!(fixed["hand_force"], 3.0);
    for swept in ["stiffness", "wave_impedance"] {
        assert!(fixed.get(swept).is_none(), "{swept} is swept: {fixed}");
    }
    let csv = std::fs::read_to_string(d.join("m.csv")).unwrap();
    assert!(csv.starts_with("cell,ratio,stiffness,sim_stable,"), "{csv}");
    std::fs::remove_dir_all(&d).unwrap();
}
