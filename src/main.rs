//! `wtdr`: reproduce the WTDR paper, analyse passivity bands, run scenes, talk to firmware.

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

mod args;
mod cli_app;
mod cli_band;
mod cli_link;
mod cli_mcu_cost;
mod cli_pil;
mod cli_replay;
mod cli_reproduce;
mod cli_scene;
mod cli_sweep;
mod cli_zwidth;
mod mcu_profile;
mod pil_plant;
mod pil_wall_follow;
mod preset_args;
mod progress;
mod session_log;

/// Wave transformation with unit-delayed reflection (WTDR) for stable haptic rendering.
#[derive(Parser)]
#[command(name = "wtdr", version, about)]
struct Cli {
    /// With no command, the desktop app opens.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// The desktop app (also what `wtdr` with no command opens).
    App(cli_app::AppArgs),
    /// Passive range of the wave impedance b for a wall of stiffness k sampled at period T.
    Band(cli_band::BandArgs),
    /// Reproduce the paper: the 1-DOF wall (figs. 5, 8, 9a, 9b, eq. (29), stability maps,
    /// accuracy vs speed) and the two-link device (figs. 12, 14), with REPORT.md.
    Reproduce(cli_reproduce::ReproduceArgs),
    /// Run one scene and write its table as CSV.
    Scene(cli_scene::SceneArgs),
    /// Stability map of wall1d over two parameters.
    Sweep(cli_sweep::SweepArgs),
    /// Z-width chart: the (k, B) walls every method renders stably and passively for one device.
    Zwidth(cli_zwidth::ZwidthArgs),
    /// Processor-in-the-loop: the plant on the host, each control step on the firmware.
    Pil(cli_pil::PilArgs),
    /// Talk to a board running the firmware.
    Link(cli_link::LinkArgs),
    /// Re-run the host's controller over a `pil --log` session log and compare every command
    /// bit for bit (exit 1 at the first that differs).
    Replay(cli_replay::ReplayArgs),
    /// Shell completions: `wtdr completions bash > ~/.local/share/bash-completion/completions/wtdr`
    /// (zsh: a file `_wtdr` on `$fpath`; fish: `~/.config/fish/completions/wtdr.fish`).
    Completions {
        /// The shell to write completions for.
        shell: clap_complete::Shell,
    },
    /// Instructions per control step on the MCU (QEMU -icount), every method, both boards.
    McuCost(cli_mcu_cost::McuCostArgs),
}

/// `println!` panics when stdout is a closed pipe (Rust ignores SIGPIPE): that is the reader
/// leaving early (`wtdr band | head -1`), so the process ends quietly with status 0, as Unix tools
/// do; any other panic keeps the default report.
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to stdout") && msg.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    quiet_on_broken_pipe();
    let matches = Cli::command().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let given = matches
        .subcommand()
        .map(|(_, m)| args::Given::from_matches(m))
        .unwrap_or_default();
    let command = cli
        .command
        .unwrap_or_else(|| Command::App(cli_app::AppArgs::default()));
    let result = match command {
        Command::App(args) => cli_app::run(&args),
        Command::Band(args) => cli_band::run(&args, &given),
        Command::Reproduce(args) => cli_reproduce::run(&args),
        Command::Scene(args) => cli_scene::run(&args, &given),
        Command::Sweep(args) => cli_sweep::run(&args, &given),
        Command::Zwidth(args) => cli_zwidth::run(&args),
        Command::Pil(args) => cli_pil::run(&args, &given),
        Command::Link(args) => cli_link::run(&args),
        Command::McuCost(args) => cli_mcu_cost::run(&args),
        Command::Completions { shell } => {
            clap_complete::generate(shell, &mut Cli::command(), "wtdr", &mut std::io::stdout());
            Ok(())
        }
        Command::Replay(args) => match cli_replay::run(&args) {
            // A command that differs is the answer, not a failure to give one: status 1, as
            // `cmp` and `diff` say "different".
            Ok(false) => return ExitCode::from(1),
            r => r.map(drop),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
