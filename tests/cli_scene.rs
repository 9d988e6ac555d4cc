//! `wtdr scene`: presets that are `wtdr reproduce`'s figures byte for byte, `--rate` as the
//! period's other spelling, and the refused combinations, each naming the option at fault.

mod common;

use common::{stderr, tmp, words, words_then, wtdr, wtdr_ok};
use std::path::Path;

/// Runs `wtdr` with the words of `line`, which must fail with exit status 2 and an error that
/// contains every one of `needles`.
fn refused(line: &str, needles: &[&str]) {
    let out = wtdr(&words(line));
    assert_eq!(out.status.code(), Some(2), "{line}: {}", stderr(&out));
    let e = stderr(&out);
    for n in needles {
        assert!(e.contains(n), "{line}: {n:?} not in {e}");
    }
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `wtdr scene --preset NAME` for each of the paper's figures writes the CSV and the PNG that
/// `wtdr reproduce` writes for that figure, byte for byte: the same scene, the same duration,
/// the same chart. Every other preset runs the scene `device_sim::presets` defines for it, for
/// its duration: the CSV is that run's table as the library writes it.
#[test]
fn presets_are_reproduces_figures_byte_for_byte() {
    let d = tmp("scene", "presets");
    let repro = d.join("reproduce");
    let out = common::reproduce_quick(&repro);
    assert!(out.status.success(), "{}", stderr(&out));
    for name in ["fig5", "fig9a", "fig9b", "fig12", "fig14"] {
        let (csv, png) = (d.join(format!("{name}.csv")), d.join(format!("{name}.png")));
        let line = format!("scene --preset {name} --csv");
        let mut args = words_then(&line, &csv);
        args.push("--png");
        args.push(png.to_str().unwrap());
        wtdr_ok(&args);
        assert!(
            read(&csv) == read(&repro.join(format!("{name}.csv"))),
            "{name}.csv differs from reproduce's"
        );
        assert!(
            read(&png) == read(&repro.join(format!("{name}.png"))),
            "{name}.png differs from reproduce's"
        );
    }
    every_regenerate_line_of_the_report_regenerates_its_csv_and_png(&repro, &d);
    for p in device_sim::presets::all() {
        if p.name.starts_with("fig") {
            continue;
        }
        let csv = d.join(format!("{}.csv", p.name));
        wtdr_ok(&words_then(
            &format!("scene --preset {} --csv", p.name),
            &csv,
        ));
        let mut want = Vec::new();
        p.record().unwrap().write_csv(&mut want).unwrap();
        assert!(read(&csv) == want, "{}", p.name);
        // The run is the preset's whole duration, every sample: duration / T rows and a header.
        let period = p.build().unwrap().period();
        let rows = (p.duration / period).round() as usize;
        assert_eq!(read(&csv).iter().filter(|&&b| b == b'\n').count(), rows + 1);
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Each `*Regenerate:*` line of REPORT.md under a figure of `wtdr scene` or `wtdr sweep` is a
/// command that writes that figure's CSV and PNG as `wtdr reproduce` wrote them, byte for byte
/// (run as written, in a folder of its own).
fn every_regenerate_line_of_the_report_regenerates_its_csv_and_png(repro: &Path, d: &Path) {
    let report = std::fs::read_to_string(repro.join("REPORT.md")).unwrap();
    let run_dir = d.join("regenerate");
    std::fs::create_dir_all(&run_dir).unwrap();
    let mut checked = 0;
    for line in report.lines() {
        let Some(cmd) = line
            .strip_prefix("*Regenerate:* `wtdr ")
            .and_then(|l| l.split('`').next())
        else {
            continue;
        };
        let args = words(cmd);
        let csv = match args[0] {
            "scene" => {
                let name = args[args.iter().position(|a| *a == "--preset").unwrap() + 1];
                run_dir.join(format!("{name}.csv"))
            }
            "sweep" => {
                let name = args[args.iter().position(|a| *a == "--name").unwrap() + 1];
                run_dir.join("maps").join(format!("{name}.csv"))
            }
            "zwidth" => {
                let dir = args[args.iter().position(|a| *a == "--out").unwrap() + 1];
                run_dir.join(dir).join("zwidth.csv")
            }
            _ => continue,
        };
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_wtdr"))
            .args(&args)
            .current_dir(&run_dir)
            .output()
            .unwrap();
        assert!(out.status.success(), "{cmd}: {}", stderr(&out));
        // The CSV and the PNG beside it, as `reproduce` wrote them (the map's title included).
        for file in [csv.clone(), csv.with_extension("png")] {
            let name = file.file_name().unwrap().to_str().unwrap().to_string();
            assert!(
                read(&file) == read(&repro.join(&name)),
                "{cmd}: {name} differs"
            );
        }
        checked += 1;
    }
    // Figs. 5, 9a, 9b, 12, 14, every stability map of the run and the Z-width chart.
    let maps = std::fs::read_dir(repro)
        .unwrap()
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            let name = name.to_str().unwrap();
            name.starts_with("map_") && name.ends_with(".csv")
        })
        .count();
    assert!(maps >= 5, "{maps} maps");
    assert_eq!(checked, 5 + maps + 1);
}

/// Fig. 9b's preset runs the paper's fig. 9b: WTDR with T_d = 10 ms for the 10 s its slow
/// oscillation needs (presets.rs), not the 2 s default of `wtdr scene`.
#[test]
fn the_fig9b_preset_runs_ten_seconds_at_one_millisecond() {
    let out = wtdr_ok(&words("scene --preset fig9b --every 1000 --csv -"));
    let text = String::from_utf8(out.stdout).unwrap();
    let t: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    // 10 s at 1 ms is 10 000 samples; every 1000th from the first: t = 0, 1, ..., 9 s.
    assert_eq!(t, ["0", "1", "2", "3", "4", "5", "6", "7", "8", "9"]);
}

/// `--rate 1000` is `-T 0.001`: IEEE division is correctly rounded, so 1/1000 is the double
/// nearest 0.001, the very value `0.001` parses to; the runs are the same bytes.
#[test]
fn rate_1000_is_a_period_of_one_millisecond() {
    let a = wtdr_ok(&words("scene wall1d --duration 0.2 --rate 1000 --csv -")).stdout;
    let b = wtdr_ok(&words("scene wall1d --duration 0.2 -T 0.001 --csv -")).stdout;
    assert!(a == b);
    // 2 kHz is not the default 1 ms: 0.2 s gives 400 rows, and the run differs.
    let c = wtdr_ok(&words("scene wall1d --duration 0.2 --rate 2000 --csv -")).stdout;
    assert_eq!(c.iter().filter(|&&b| b == b'\n').count(), 401);
    let band = |args: &str| wtdr_ok(&words(&format!("band {args}"))).stdout;
    assert!(band("-k 5000 --rate 10000") == band("-k 5000 -T 1e-4"));
}

#[test]
fn rate_and_period_together_or_a_bad_rate_are_refused() {
    refused("scene wall1d --rate 1000 -T 0.001", &["--rate", "--period"]);
    refused("band --rate 1000 --period 0.001", &["--rate", "--period"]);
    for bad in ["0", "-1000", "inf", "nan", "1e-320", "fast"] {
        refused(&format!("scene wall1d --rate {bad}"), &["--rate"]);
    }
    // A sweep over the period overrides the rate as it would the period.
    refused(
        "sweep --quiet --y period --rate 2000 --nx 2 --ny 2",
        &["--rate does not apply", "--y period"],
    );
}

/// With `--preset` only the output options apply: a scene parameter, the duration or a scene
/// name is refused, by name.
#[test]
fn scene_options_with_a_preset_are_refused() {
    for (line, option) in [
        ("scene --preset fig9b --mass 2", "--mass"),
        ("scene --preset fig9b --duration 3", "--duration"),
        ("scene --preset fig9a -b 20", "-b/--impedance"),
        ("scene --preset fig5 --rate 2000", "--rate"),
        ("scene --preset fig5 -T 0.002", "-T/--period"),
        ("scene --preset fig12 --method wtdr", "--method"),
        ("scene --preset fig14 --brake-lag 0.02", "--brake-lag"),
    ] {
        refused(line, &[option, "does not apply", "--preset"]);
    }
    refused("scene wall1d --preset fig9b", &["--preset", "SCENE"]);
    refused("scene --preset fig99", &["fig99", "fig9b"]);
    refused("scene", &["SCENE"]);
}

/// A refused option names the command line that runs the preset from the CLI's defaults, to
/// vary it from there: that line writes the preset's CSV, byte for byte.
#[test]
fn a_refusal_names_the_command_line_of_the_preset() {
    let d = tmp("scene", "preset-line");
    std::fs::create_dir_all(&d).unwrap();
    for p in device_sim::presets::all() {
        let out = wtdr(&words(&format!("scene --preset {} --mass 2", p.name)));
        let e = stderr(&out);
        let line = e
            .split("start from `")
            .nth(1)
            .and_then(|r| r.split('`').next())
            .unwrap_or_else(|| panic!("{}: no command line in {e}", p.name));
        let (a, b) = (d.join("preset.csv"), d.join("line.csv"));
        wtdr_ok(&words_then(&format!("scene --preset {} --csv", p.name), &a));
        let mut args = words(line.strip_prefix("wtdr ").unwrap());
        args.push("--csv");
        args.push(b.to_str().unwrap());
        wtdr_ok(&args);
        assert!(read(&a) == read(&b), "{}: {line}", p.name);
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// An option of the other scene names the option and both scenes; `wtdr pil` refuses it alike.
#[test]
fn an_option_of_the_other_scene_is_refused() {
    for line in [
        "scene wall1d --normal-cutoff 200",
        "scene wall1d --brake-lag 0.02",
        "pil wall1d --local --anchor none",
    ] {
        refused(line, &["does not apply", "scene wall_follow", "is wall1d"]);
    }
    for line in [
        "scene wall_follow --mass 2",
        "scene wall_follow --rate 1000 --delay 0.01",
        "pil wall_follow --local --hand-force 1",
    ] {
        refused(line, &["does not apply", "scene wall1d", "is wall_follow"]);
    }
}

/// A method that `wall_follow` does not render is named as the CLI spells it.
#[test]
fn errors_name_methods_as_the_cli_spells_them() {
    refused(
        "scene wall_follow --method tdpa-velocity",
        &["not tdpa-velocity"],
    );
    refused("pil wall_follow --local --method tdpa", &["not tdpa"]);
    let out = wtdr(&words("scene wall_follow --method tdpa-velocity"));
    assert!(!stderr(&out).contains("TdpaVelocity"), "{}", stderr(&out));
}

/// A PNG cannot go to standard output: `--png -` is refused before anything runs, and no file
/// called `-` is written.
#[test]
fn png_to_stdout_is_refused() {
    let d = tmp("scene", "png-stdout");
    std::fs::create_dir_all(&d).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .args(words("scene wall1d --duration 0.01 --png -"))
        .current_dir(&d)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--png -"), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    assert!(!d.join("-").exists());
    refused("scene --preset fig5 --png -", &["--png -", "stdout"]);
    std::fs::remove_dir_all(&d).unwrap();
}

/// `scene --help` puts each scene's options under its own heading and lists every column of
/// the two scenes' CSVs with its unit, from the dictionary the column tests check.
#[test]
fn help_groups_options_by_scene_and_lists_the_columns() {
    let help = String::from_utf8(wtdr_ok(&["scene", "--help"]).stdout).unwrap();
    let at = |s: &str| help.find(s).unwrap_or_else(|| panic!("{s:?} not in help"));
    let (shared, wall1d, wall_follow) = (
        at("\nScene options (wall1d and wall_follow):"),
        at("\nwall1d options:"),
        at("\nwall_follow options:"),
    );
    // Each option sits in its scene's section: --mass and --delay are wall1d's, --brake-lag is
    // wall_follow's, -k is both's.
    assert!(shared < at("--stiffness") && at("--stiffness") < wall1d);
    assert!(wall1d < at("--mass <") && at("--mass <") < wall_follow);
    assert!(wall_follow < at("--brake-lag"));
    for scene in ["wall1d", "wall_follow"] {
        let doc = device_sim::columns::for_scene(scene).unwrap();
        for c in &doc.columns {
            assert!(
                help.contains(&format!("  {} ({})", c.name, c.unit)),
                "{}",
                c.name
            );
        }
    }
    // The short help stays short: the headings and the status bits, without the columns.
    let short = String::from_utf8(wtdr_ok(&["scene", "-h"]).stdout).unwrap();
    assert!(short.contains("wall1d options:") && short.contains("4  contact"));
    assert!(!short.contains("controller_energy (J)"));
}
