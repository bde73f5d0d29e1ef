//! `rollsim calibrate` (placeholder until implemented).

/// Arguments of `rollsim calibrate`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`rollsim calibrate` is not implemented yet")
}
