//! `rollsim sweep SCENARIO --set KEY=START:STOP:STEP|a,b,c ... [--controller
//! a,b,c] [--epsilon E] [--dt S] --out DIR [--jobs N] [--shard K/N]`: the full
//! grid of the `--set` values (the first key outermost) times the
//! controllers, run by the core's [`run_sweep`] (see
//! [`rollsim_core::experiments::sweep`] for the files it writes); this
//! module parses, draws the heatmaps of a complete sweep over two keys and
//! prints one line.

use std::path::PathBuf;

use rollsim_core::experiments::shard::Shard;
use rollsim_core::experiments::sweep::{run_sweep, Axis, SweepRequest};

use super::choices::ControllerArg;
use super::heatmap::write_heatmaps;
use super::progress::Reporter;

/// Arguments of `rollsim sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// A swept key (repeatable): `KEY=START:STOP:STEP` (STOP included),
    /// `KEY=a,b,c` or a single `KEY=VALUE`; values are validated like the file.
    #[arg(
        long = "set",
        value_name = "KEY=START:STOP:STEP|a,b,c",
        required = true
    )]
    pub set: Vec<Axis>,
    /// Controllers to run every cell with, comma separated (none,
    /// rac-discrete, rac-predictive, rac-backup; default: the scenario's,
    /// after the cell's `--set`s).
    #[arg(long, value_name = "KIND,...", value_delimiter = ',', value_enum)]
    pub controller: Vec<ControllerArg>,
    /// Boundary-layer width ε of the controllers (not applied to `none`).
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// Physics step in seconds (sets the scenario's `sim.dt`).
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run only the K-th of N deterministic slices of the cells (join with `rollsim merge`).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let req = SweepRequest {
        scenario: args.scenario,
        axes: args.set,
        controllers: args.controller.iter().map(|c| c.0).collect(),
        epsilon: args.epsilon,
        dt: args.dt,
        jobs: args.jobs,
        shard: args.shard,
    };
    let done = run_sweep(&req, &args.out, &Reporter::default())?;
    let heatmaps = if done.complete() && req.shard.is_none() {
        write_heatmaps(&args.out, &done.spec, &done.rows)?.len()
    } else {
        0
    };
    println!(
        "sweep {}: {} cell(s) × {} controller(s){}: ran {} run(s) in {:.2} s{}; wrote {}{}",
        done.spec.scenario.display(),
        done.spec.cells,
        done.spec.controllers.len(),
        req.shard
            .map(|s| format!(", shard {s}"))
            .unwrap_or_default(),
        done.ran,
        done.wall_s,
        if done.skipped > 0 {
            format!(" ({} already in sweep.csv, skipped)", done.skipped)
        } else {
            String::new()
        },
        done.csv.display(),
        if heatmaps > 0 {
            format!(" and {heatmaps} heatmap file(s)")
        } else {
            String::new()
        }
    );
    Ok(())
}
