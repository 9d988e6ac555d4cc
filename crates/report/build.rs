//! Stamps the commit the report is built from into `WTDR_COMMIT` (`git describe`: an
//! abbreviated hash, `-modified` when tracked files differ from it), or `unknown` outside a git
//! checkout. REPORT.md and summary.json carry it, so a report can be traced to its source.

use std::path::Path;
use std::process::Command;

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(args)
        .output()
        .ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    (out.status.success() && !text.trim().is_empty()).then(|| text.trim().to_owned())
}

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let commit = git(
        dir,
        &[
            "describe",
            "--always",
            "--abbrev=12",
            "--dirty=-modified",
            "--exclude=*",
        ],
    )
    .unwrap_or_else(|| "unknown".to_owned());
    println!("cargo:rustc-env=WTDR_COMMIT={commit}");
    // Build again when HEAD moves, the branch it names moves, or the index changes.
    for name in ["HEAD", "index", "packed-refs"] {
        if let Some(path) = git(dir, &["rev-parse", "--git-path", name]) {
            println!("cargo:rerun-if-changed={}", dir.join(path).display());
        }
    }
    if let Some(branch) = git(dir, &["symbolic-ref", "-q", "HEAD"]) {
        if let Some(path) = git(dir, &["rev-parse", "--git-path", &branch]) {
            println!("cargo:rerun-if-changed={}", dir.join(path).display());
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
