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
