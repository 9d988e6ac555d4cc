//! The samples the firmware's cost build replays (`firmware/src/cost_samples.rs`) are the ones
//! the host simulation of `wall1d` and `wall_follow` records, with each scene's parameters as
//! the host sends them: the file is regenerated from the scenes here and compared.

#[path = "../src/cli_mcu_cost.rs"]
#[allow(dead_code)]
mod cli_mcu_cost;
#[path = "../src/mcu_profile.rs"]
#[allow(dead_code)]
mod mcu_profile;

#[test]
fn cost_samples_are_the_host_recording() {
    let want = cli_mcu_cost::samples_source().expect("recording");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/firmware/src/cost_samples.rs");
    let have = std::fs::read_to_string(path).expect("firmware/src/cost_samples.rs");
    assert!(
        have == want,
        "{path} is not what the scenes record now: \
         `cargo run --release -- mcu-cost --write-samples firmware/src/cost_samples.rs`"
    );
}
