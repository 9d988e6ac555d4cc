//! Host and firmware link the very same maths: the crates shared by the workspace and
//! `firmware/` resolve to the same versions in both lockfiles (a drift would void the
//! bit-identity of host and MCU results that `tests/pil_qemu.rs` checks).

use std::collections::BTreeMap;

fn versions(lock: &str) -> BTreeMap<String, Vec<String>> {
    let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut name = None;
    for line in lock.lines() {
        if let Some(n) = line.strip_prefix("name = ") {
            name = Some(n.trim_matches('"').to_string());
        } else if let Some(v) = line.strip_prefix("version = ") {
            if let Some(n) = name.take() {
                out.entry(n)
                    .or_default()
                    .push(v.trim_matches('"').to_string());
            }
        }
    }
    out
}

#[test]
fn shared_crates_have_the_same_versions_in_both_lockfiles() {
    let root = env!("CARGO_MANIFEST_DIR");
    let host = versions(&std::fs::read_to_string(format!("{root}/Cargo.lock")).unwrap());
    let fw = versions(&std::fs::read_to_string(format!("{root}/firmware/Cargo.lock")).unwrap());
    for name in [
        "libm",
        "glam",
        "postcard",
        "serde",
        "crc",
        "crc-catalog",
        "heapless",
    ] {
        let h = host
            .get(name)
            .unwrap_or_else(|| panic!("{name} not in Cargo.lock"));
        let f = fw
            .get(name)
            .unwrap_or_else(|| panic!("{name} not in firmware/Cargo.lock"));
        assert_eq!(h, f, "{name}: host {h:?} vs firmware {f:?}");
    }
}
