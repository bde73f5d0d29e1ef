//! `rollsim merge DIR... --out DIR`: joins the slices of a sharded sweep
//! (`rollsim sweep --shard K/N`) or campaign (`rollsim campaign N --shard
//! K/N --out DIR`) through the core's [`merge`], draws a sweep's heatmaps
//! and prints one line.

use std::path::PathBuf;

use rollsim_core::experiments::merge::{merge, Merged};

use super::heatmap::write_heatmaps;

/// Arguments of `rollsim merge`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The slices' output folders (each with shard.json and sweep.json or campaign.json).
    #[arg(required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the joined result.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    match merge(&args.dirs, &args.out)? {
        Merged::Sweep(m) => {
            let heatmaps = write_heatmaps(&args.out, &m.spec, &m.rows)?.len();
            println!(
                "merged {} slice(s): {} run(s); wrote {}, {} and {heatmaps} heatmap file(s)",
                args.dirs.len(),
                m.rows.len(),
                m.json.display(),
                m.csv.display(),
            );
        }
        Merged::Campaign(campaign, path) => println!(
            "merged {} slice(s): {} drive(s) × {} controller(s); wrote {}",
            args.dirs.len(),
            campaign.drives.len(),
            campaign.config.controllers.len(),
            path.display()
        ),
    }
    Ok(())
}
