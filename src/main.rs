//! `wtdr`: reproduce the WTDR paper, analyse passivity bands, run scenes, talk to firmware.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cli_band;

/// Wave transformation with unit-delayed reflection (WTDR) for stable haptic rendering.
#[derive(Parser)]
#[command(name = "wtdr", version, about, arg_required_else_help = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Passive range of the wave impedance b for a wall of stiffness k sampled at period T.
    Band(cli_band::BandArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Band(args) => cli_band::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
