//! `wtdr completions SHELL`: a completion script each shell accepts, naming every subcommand.

use std::process::Command;

fn completions(shell: &str) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .args(["completions", shell])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

const SUBCOMMANDS: [&str; 10] = [
    "app",
    "band",
    "reproduce",
    "scene",
    "sweep",
    "pil",
    "link",
    "replay",
    "mcu-cost",
    "completions",
];

#[test]
fn bash_completions_parse_in_bash_and_name_every_subcommand() {
    let script = completions("bash");
    // bash itself is the judge of the syntax: `bash -n` parses without running.
    let path = std::env::temp_dir().join(format!("wtdr-completions-{}.bash", std::process::id()));
    std::fs::write(&path, &script).unwrap();
    let check = Command::new("bash").arg("-n").arg(&path).output().unwrap();
    let _ = std::fs::remove_file(&path);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    assert!(
        script.contains("complete -F _wtdr"),
        "registers a completion function"
    );
    for sub in SUBCOMMANDS {
        assert!(script.contains(sub), "{sub} missing");
    }
    // Options of a subcommand are offered too.
    assert!(script.contains("--wall-damping"));
}

#[test]
fn zsh_and_fish_completions_have_their_shells_headers() {
    let zsh = completions("zsh");
    assert!(
        zsh.starts_with("#compdef wtdr"),
        "{}",
        &zsh[..zsh.len().min(80)]
    );
    let fish = completions("fish");
    assert!(fish.contains("complete -c wtdr"));
    for sub in SUBCOMMANDS {
        assert!(zsh.contains(sub) && fish.contains(sub), "{sub} missing");
    }
}

#[test]
fn an_unknown_shell_is_refused_with_the_choices() {
    let out = Command::new(env!("CARGO_BIN_EXE_wtdr"))
        .args(["completions", "tcsh"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("tcsh") && err.contains("bash"), "{err}");
}
