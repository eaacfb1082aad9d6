//! `auv`: plan optimal, collision-free trajectories for an autonomous underwater vehicle
//! with the Gauss pseudospectral method and SQP, and check them in a physics simulation.
//!
//! This binary only parses the command line and dispatches; each subcommand lives in its own
//! module under [`commands`], and [`exit`] maps outcomes and errors to exit codes.

#![deny(clippy::float_cmp)]

mod commands;
mod exit;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Command line of `auv`.
#[derive(Debug, Parser)]
#[command(
    name = "auv",
    version,
    about = "Optimal, collision-free trajectory planning for autonomous underwater vehicles",
    long_about = "Optimal, collision-free trajectory planning for autonomous underwater vehicles.\n\n\
        A scenario file (TOML) describes the vehicle, the area, start and goal states, bounds, \
        elliptical obstacles and one or more objectives J = w1*tf + w2*integral(Tu^2+Tv^2+Tr^2) dt. \
        The planner transcribes the problem with the Gauss pseudospectral method and solves it \
        by SQP (after W. Gan, L. Su and Z. Chu, \"Trajectory Planning of Autonomous Underwater \
        Vehicles Based on Gauss Pseudospectral Method\", Sensors 23(4), 2350, 2023).",
    after_help = "Exit status: 0 success, 1 internal failure, 2 invalid input (scenario file or \
        arguments), 3 plan did not converge or is unsafe (status unsafe: its continuous path could \
        not be proved clear), 4 a plan reported safe touches an obstacle in `auv run`, `auv \
        paper` or `auv campaign` (certifier or PD-tracked run).\n\n\
        Start with:\n    auv check scenarios/*.toml\n    auv paper\n\n\
        See docs/SCENARIOS.md for the scenario format and docs/OUTPUTS.md for the files \
        written."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
enum Command {
    // Each command's help text sits on its `Args` struct (a doc comment here would
    // override it).
    Check(commands::check::Args),
    Plan(commands::plan::Args),
    Run(commands::run::Args),
    Paper(commands::paper::Args),
    Bench(commands::bench::Args),
    Campaign(commands::campaign::Args),
    View(commands::view::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version are not errors; usage errors are invalid input (2)
            let _ = e.print();
            return if e.use_stderr() {
                exit::Status::InvalidInput.into()
            } else {
                exit::Status::Success.into()
            };
        }
    };
    let result = match &cli.command {
        Command::Check(args) => commands::check::run(args),
        Command::Plan(args) => commands::plan::run(args),
        Command::Run(args) => commands::run::run(args),
        Command::Paper(args) => commands::paper::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::Campaign(args) => commands::campaign::run(args),
        Command::View(args) => commands::view::run(args),
    };
    exit::finish(result)
}
