//! The `rollsim` command line.
use clap::{Parser, Subcommand};

mod cli;

/// rollsim: a truck driving simulator for rollover avoidance by Invariance Control.
#[derive(Parser, Debug)]
#[command(name = "rollsim", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Drive a scenario interactively (window, wheel/gamepad/keyboard, force feedback).
    Drive(cli::drive::Args),
    /// Run a scenario headless and write telemetry.csv and summary.json.
    Run(cli::run::Args),
    /// Replay a recorded drive bit-exactly, with the RAC as recorded, on or off.
    Replay(cli::replay::Args),
    /// Run a scenario over a grid of parameter values (and controllers): sweep.csv and heatmaps.
    Sweep(cli::sweep::Args),
    /// Join the slices of a sharded sweep or adversarial campaign (`--shard K/N`).
    Merge(cli::merge::Args),
    /// The RAC design tool: T^d, Ṙ^max and ε of Theorem 2 (`--adversarial N`: the campaign).
    Design(cli::design::Args),
    /// The seeded adversarial campaign: every controller on N drives built to lift the wheels.
    Campaign(cli::campaign::Args),
    /// Run one scenario with every controller: one table, a CSV and a figure.
    CompareControllers(cli::compare_controllers::Args),
    /// Plot the paper's Fig. 5 (trajectory) and Fig. 6 (R, steering) from run folders.
    Plot(cli::plot::Args),
    /// Render PNG frames of a scenario off-screen.
    Render(cli::render::Args),
    /// Read the live axes of a wheel or gamepad and write the calibration file.
    Calibrate(cli::calibrate::Args),
}

/// Errors print on one line with their causes (`Error: what: why`), so the
/// reason is on the first line; the exit status is 1.
fn main() -> std::process::ExitCode {
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Drive(a) => cli::drive::run(a),
        Command::Run(a) => cli::run::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
        Command::Merge(a) => cli::merge::run(a),
        Command::Design(a) => match cli::design::adversarial_alias(&a)? {
            Some(n) => cli::campaign::run_campaign(&a.suite, n),
            None => cli::design::run(a),
        },
        Command::Campaign(a) => cli::campaign::run(a),
        Command::CompareControllers(a) => cli::compare_controllers::run(a),
        Command::Plot(a) => cli::plot::run(a),
        Command::Replay(a) => cli::replay::run(a),
        Command::Render(a) => cli::render::run(a),
        Command::Calibrate(a) => cli::calibrate::run(a),
    }
}
