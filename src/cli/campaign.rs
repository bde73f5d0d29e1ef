//! `rollsim campaign N`: the seeded adversarial campaign (N drives) for no
//! controller, rac-discrete over a grid of ε, rac-predictive, rac-backup and
//! rac-continuous: lifts, rollovers, override fraction on all drives, on the
//! drives that do not lift without a controller and on those that stay quiet,
//! RMS override, max |R|, the controller's cost per sample (wall clock, mean
//! and worst) and its authority ceiling (the highest |R| a slow ramp steer on
//! the nominal truck reaches before the first override, both presets).
//! Reproducible: every case depends only on the seed and its index, and the
//! results (all but the timing) do not depend on how the core spreads the runs
//! over threads. This module parses the options into a
//! [`CampaignConfig`], calls the core's [`run_in_core`] (or
//! [`export_drive`]) and prints the table. `rollsim design --adversarial N` is the same command (kept
//! as an alias).

use std::path::PathBuf;

use rollsim_core::experiments::adversarial::{
    export_drive, run_campaign as run_in_core, CampaignConfig, CampaignRequest,
};

use super::progress::Reporter;
use super::suite_args::{campaign_config, SuiteArgs};

/// Arguments of `rollsim campaign`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Drives of the campaign (1 to 100 000).
    #[arg(value_name = "N")]
    pub drives: usize,
    #[command(flatten)]
    pub suite: SuiteArgs,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    args.suite.validate()?;
    run_campaign(&args.suite, args.drives)
}

/// Runs (a slice of) the campaign of `n` drives and prints the table (or
/// the slice's line), or writes one drive with `--export`.
pub fn run_campaign(args: &SuiteArgs, n: usize) -> anyhow::Result<()> {
    let config = campaign_config(args, n)?;
    if let Some(v) = &args.export {
        let k: usize = v[0]
            .parse()
            .map_err(|_| anyhow::anyhow!("--export {}: K is a drive index (0, 1, …)", v[0]))?;
        return export(&config, k, &PathBuf::from(&v[1]));
    }
    let cfg = config.suite();
    let req = CampaignRequest {
        config,
        shard: args.shard,
        out: args.out.clone(),
        jobs: args.jobs,
    };
    let done = run_in_core(&req, &Reporter::default())?;
    let controllers = req.config.controllers.len();
    if let (Some(shard), Some(path)) = (args.shard, &done.written) {
        println!(
            "adversarial campaign shard {shard}: {} of {n} drives × {controllers} controllers at dt {} ms in {:.1} s; wrote {} (join the shards with `rollsim merge`)",
            done.drives_run,
            cfg.dt * 1e3,
            done.wall_s,
            path.display()
        );
        return Ok(());
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&done.lines)?);
        return Ok(());
    }
    let lifted = &done.campaign.table[0].lifted;
    println!(
        "adversarial suite: {n} drives (seed {}), {} s each at dt {} ms, plant errors ±{:.0} %, controller delay {} sample(s); {:.1} s",
        cfg.seed,
        cfg.duration,
        cfg.dt * 1e3,
        100.0 * cfg.error_box,
        cfg.delay_samples,
        done.wall_s
    );
    if let Some(truck) = &cfg.truck {
        println!(
            "{}; the plant errors on every parameter but m2 and h",
            truck.describe()
        );
    }
    println!(
        "{} of the drives do not lift without a controller (\"benign\"), {} stay below |R| = 0.9 (\"quiet\", for ε = 0.1; each controller's own 1 − ε is used); authority ceiling: max |R| of a slow ramp steer (nominal truck, 80 km/h) before the first override, truck / truck-high-cg",
        n - lifted.len(),
        done.quiet_at_0_9
    );
    println!(
        "{:<38} {:>6} {:>6} {:>9} {:>8} {:>10} {:>12} {:>12} {:>10} {:>8} {:>8} {:>7} {:>13} {:>16} {:>14}",
        "controller",
        "runs",
        "lifts",
        "rollovers",
        "diverged",
        "override %",
        "benign ovr %",
        "quiet ovr %",
        "RMS ovr °",
        "brake %",
        "Δv km/h",
        "max|R|",
        "ceiling",
        "µs/sample (≤)",
        "steps/sample"
    );
    let percent = |f: Option<f64>| f.map_or_else(|| "-".into(), |f| format!("{:.2}", 100.0 * f));
    for line in &done.lines {
        let (r, st) = (&line.report, &line.report.stats);
        let ceiling = line
            .ceiling
            .iter()
            .map(|c| format!("{:.3}", c.max_abs_r))
            .collect::<Vec<_>>()
            .join(" / ");
        println!(
            "{:<38} {:>6} {:>6} {:>9} {:>8} {:>10.1} {:>12} {:>12} {:>10.1} {:>8.2} {:>8.2} {:>7.3} {:>13} {:>16} {:>14}",
            st.controller,
            st.runs,
            st.lifts,
            st.rollovers,
            st.diverged,
            100.0 * st.mean_override_fraction,
            percent(r.benign_override_fraction),
            percent(r.quiet_override_fraction),
            st.mean_rms_override_deg,
            100.0 * st.mean_brake_fraction,
            st.mean_speed_lost_kmh,
            st.max_abs_r,
            ceiling,
            if r.mean_sample_us > 0.0 {
                format!("{:.1} ({:.0})", r.mean_sample_us, r.worst_sample_us)
            } else {
                "-".into()
            },
            if st.mean_prediction_steps > 0.0 {
                format!(
                    "{:.0} (≤{})",
                    st.mean_prediction_steps, st.worst_prediction_steps
                )
            } else {
                "-".into()
            }
        );
    }
    if done.lines.iter().any(|l| l.report.stats.diverged > 0) {
        println!(
            "diverged: the run left the model (with braking under this steering, the truck spun: β beyond ±π); its figures are those up to that instant, and a spin is not a save"
        );
    }
    if let Some(path) = &done.written {
        println!("every drive's metrics: {}", path.display());
    }
    Ok(())
}

/// Writes drive `k` of the campaign as a scenario and its profile, and the
/// drive's campaign metrics (it is run with every controller).
fn export(config: &CampaignConfig, k: usize, dir: &std::path::Path) -> anyhow::Result<()> {
    let e = export_drive(config, k, dir)?;
    let (case, none) = (&e.case, &e.drive.runs[0]);
    println!(
        "drive {k} ({}, {:?}, {:.1} km/h, {} s at dt {} s) of the campaign (seed {}): {} without a controller (max |R| {:.3}); wrote {}, {} and {}. `rollsim run {}` reruns it; add `--controller KIND --epsilon E` for a controller's run.",
        case.kind.name(),
        case.preset,
        case.speed_kmh,
        case.duration,
        config.dt,
        config.seed,
        if none.rolled_over {
            "rolls over"
        } else if none.wheel_lift {
            "lifts"
        } else {
            "stays down"
        },
        none.max_abs_r,
        e.scenario.display(),
        e.profile.display(),
        e.metrics.display(),
        e.scenario.display()
    );
    Ok(())
}
