//! `rollsim replay DIR [--rac as-recorded|on|off] [--out DIR]`: replays a
//! recorded drive bit-exactly, optionally with the RAC switched on or off.

use std::path::PathBuf;

use rollsim::app::{RacReplay, Recording};

/// Arguments of `rollsim replay`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Recording folder (or its recording.json) written by `rollsim drive`.
    pub recording: PathBuf,
    /// The RAC during the replay: as-recorded, on or off.
    #[arg(long, value_enum, default_value_t = RacReplay::AsRecorded)]
    pub rac: RacReplay,
    /// Output folder (default: <recording>/replay-<rac>/).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    use clap::ValueEnum as _;
    let rac = args.rac;
    let rac_name = rac
        .to_possible_value()
        .map(|v| v.get_name().to_string())
        .unwrap_or_default();
    let rec = Recording::load(&args.recording)?;
    let start = std::time::Instant::now();
    let sim = rec.replay(rac)?;
    let out = args.out.unwrap_or_else(|| {
        let base = if args.recording.is_dir() {
            args.recording.clone()
        } else {
            args.recording
                .parent()
                .map(PathBuf::from)
                .unwrap_or_default()
        };
        base.join(format!("replay-{rac_name}"))
    });
    let mut summary = sim.summary();
    summary.wall_time_s = start.elapsed().as_secs_f64();
    super::run::write_outputs(&sim, &summary, &out)?;
    println!("{}", super::run::describe(&summary, &out));
    super::run::fail_if_diverged(&summary)
}
