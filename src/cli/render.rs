//! `rollsim render` (placeholder until implemented).

/// Arguments of `rollsim render`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`rollsim render` is not implemented yet")
}
