//! `wtdr replay LOG`: runs the host's controller (the same `wtdr-core` controller, set up as a
//! device sets itself up from the parameters in the log's header) over the samples a session
//! log recorded ([`crate::session_log`]), and reports the first sample whose recorded command
//! differs from the replayed one, bit for bit, or that all match.

use crate::session_log::{Entry, Reader};
use clap::Args;
use firmware_link::device::Controller as DeviceController;
use firmware_link::host::describe;
use firmware_link::wire::{WireCommand, WireParams, WireSample};
use std::path::PathBuf;
use wtdr_core::controller::Config;

/// Arguments of `wtdr replay`.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// A session log written by `wtdr pil --log` or `wtdr link --log`.
    pub log: PathBuf,
}

/// Runs `wtdr replay`: `Ok(true)` when every command matches, `Ok(false)` at the first that
/// differs (reported on stdout).
pub fn run(a: &ReplayArgs) -> Result<bool, String> {
    let name = a.log.display();
    let file = std::fs::File::open(&a.log).map_err(|e| format!("cannot read {name}: {e}"))?;
    let (header, mut reader) =
        Reader::new(std::io::BufReader::new(file)).map_err(|e| format!("{name}: {e}"))?;
    let wire = WireParams::from((header.method, header.params));
    let ctrl = <Config as DeviceController>::configure(&wire).map_err(|e| {
        format!(
            "{name}: the parameters of the header are refused: {}",
            describe(&e)
        )
    })?;
    let mut state = <Config as DeviceController>::new_state(&ctrl);
    let mut samples = 0u64;
    while let Some(Entry { n, sample, command }) =
        reader.next_entry().map_err(|e| format!("{name}: {e}"))?
    {
        let recorded = WireCommand::from(command);
        let replayed =
            <Config as DeviceController>::step(&ctrl, &mut state, &WireSample::from(sample));
        if !same_bits(&recorded, &replayed) {
            println!(
                "{name}: sample {n} (line {}) differs: recorded output {:?} status {}, \
                 replayed output {:?} status {} (bits {} vs {})",
                reader.line(),
                recorded.output,
                recorded.status,
                replayed.output,
                replayed.status,
                bits(&recorded),
                bits(&replayed)
            );
            return Ok(false);
        }
        samples += 1;
    }
    if samples == 0 {
        println!(
            "{name}: no samples in {} ({}); its parameters ({:?}) pass the host controller's \
             validation, the device's own",
            header.scene, header.controller, header.method
        );
    } else {
        println!(
            "{name}: {samples} samples of {} ({}) replayed on the host controller ({:?}): \
             every command matches bit for bit",
            header.scene, header.controller, header.method
        );
    }
    if let Some(why) = reader.stopped() {
        println!("the session stopped after its last sample: {why}");
    }
    Ok(true)
}

/// Whether two commands are the same bits (NaNs with the same payload are equal, 0 and -0 not).
fn same_bits(a: &WireCommand, b: &WireCommand) -> bool {
    a.status == b.status
        && a.output
            .iter()
            .zip(&b.output)
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

fn bits(c: &WireCommand) -> String {
    let o: Vec<String> = c
        .output
        .iter()
        .map(|x| format!("{:#010x}", x.to_bits()))
        .collect();
    o.join(" ")
}
