//! `rollsim campaign N`: the seeded adversarial campaign (N drives) for no
//! controller, rac-discrete over a grid of ε, rac-predictive, rac-backup and
//! rac-continuous: lifts, rollovers, override fraction on all drives, on the
//! drives that do not lift without a controller and on those that stay quiet,
//! RMS override, max |R|, the controller's cost per sample (wall clock, mean
//! and worst) and its authority ceiling (the highest |R| a slow ramp steer on
//! the nominal truck reaches before the first override, both presets).
//! Reproducible: every case depends only on the seed and its index, and the
//! results (all but the timing) do not depend on how rayon spreads the runs
//! over threads. `rollsim design --adversarial N` is the same command (kept
//! as an alias).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;
use rollsim_core::control::ControllerSpec;
use rollsim_core::experiments::adversarial::{
    export_case, generate_case, run_case, run_case_timed, AuthorityCeiling, Campaign,
    CampaignConfig, CampaignController, CampaignDrive, CaseRun, DriveMetrics, OpenLoop,
    SuiteConfig, SuiteReport, EXPORTED_PROFILE,
};
use rollsim_core::experiments::output::check_writable;
use rollsim_core::experiments::run_folder;
use rollsim_core::numfmt::Short;

use super::progress::Progress;

/// Arguments of `rollsim campaign`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Drives of the campaign (1 to 100 000).
    #[arg(value_name = "N")]
    pub drives: usize,
    #[command(flatten)]
    pub suite: SuiteArgs,
}

/// The campaign's options (shared with `rollsim design`, whose `--seed`,
/// `--error-box`, `--json` and `--continuous-epsilon` they are too).
#[derive(clap::Args, Debug)]
pub struct SuiteArgs {
    /// Relative parameter error bound of the box ℛ (on m2, h, J_x, c_φ, d_φ, C_α,f, C_α,r, μ0).
    #[arg(long, default_value_t = 0.1)]
    pub error_box: f64,
    /// Seed of the sampling and of the adversarial suite.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// ε values of rac-discrete in the suite, comma separated [default: 0.05,0.1,0.2,0.3,0.5].
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "E,E,...",
        allow_negative_numbers = true
    )]
    pub epsilons: Option<Vec<f64>>,
    /// ε of rac-predictive in the suite [default: 0.1].
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub predictive_epsilon: Option<f64>,
    /// ε of rac-backup in the suite [default: 0.1].
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub backup_epsilon: Option<f64>,
    /// Also run rac-backup with these robust margins ε_lift (`lift_margin`,
    /// each in (0, ε]), comma separated: the robust R keeps 1 − ε_lift.
    #[arg(long, value_delimiter = ',', value_name = "M,M,...")]
    pub backup_lift_margins: Vec<f64>,
    /// Leave rac-predictive out of the suite (it costs ~10× the others).
    #[arg(long)]
    pub no_predictive: bool,
    /// Controller decisions delayed by this many samples in the suite [default: 0].
    #[arg(long, value_name = "SAMPLES")]
    pub delay: Option<u32>,
    /// Length of each suite drive in seconds [default: 5].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// ε of rac-continuous (its design and the suite).
    #[arg(long, default_value_t = 0.1)]
    pub continuous_epsilon: f64,
    /// Leave rac-continuous out of the suite.
    #[arg(long)]
    pub no_continuous: bool,
    /// Write the campaign (every drive's metrics with every controller, the
    /// table, dt) to DIR/campaign.json.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run only the K-th of N deterministic slices of the drives (needs
    /// --out; join the slices with `rollsim merge`).
    #[arg(long, value_name = "K/N", requires = "out")]
    pub shard: Option<super::shard::Shard>,
    /// Write drive K (0-based) as DIR/scenario.toml (plant errors in
    /// `[plant]`) and DIR/profile.csv, with its campaign metrics in
    /// DIR/campaign_drive.json, instead of running the campaign.
    #[arg(long, num_args = 2, value_names = ["K", "DIR"], conflicts_with_all = ["out", "shard", "json"])]
    pub export: Option<Vec<String>>,
}

/// Most drives of the adversarial suite (each runs once per controller).
pub const MAX_ADVERSARIAL: usize = 100_000;

impl SuiteArgs {
    /// `--epsilons` or its default.
    pub fn epsilons(&self) -> Vec<f64> {
        self.epsilons
            .clone()
            .unwrap_or_else(|| vec![0.05, 0.1, 0.2, 0.3, 0.5])
    }
    /// `--predictive-epsilon` or its default.
    pub fn predictive_epsilon(&self) -> f64 {
        self.predictive_epsilon.unwrap_or(0.1)
    }
    /// `--backup-epsilon` or its default.
    pub fn backup_epsilon(&self) -> f64 {
        self.backup_epsilon.unwrap_or(0.1)
    }
    /// `--delay` or its default.
    pub fn delay(&self) -> u32 {
        self.delay.unwrap_or(0)
    }
    /// `--duration` or its default \[s].
    pub fn duration(&self) -> f64 {
        self.duration.unwrap_or(5.0)
    }

    /// The suite these options describe.
    pub fn suite_config(&self) -> SuiteConfig {
        SuiteConfig {
            seed: self.seed,
            error_box: self.error_box,
            delay_samples: self.delay(),
            duration: self.duration(),
            ..SuiteConfig::default()
        }
    }

    /// The options that only the campaign uses, where given (`rollsim design`
    /// without `--adversarial` refuses them rather than drop them).
    pub fn campaign_only_given(&self) -> Vec<&'static str> {
        let given = [
            ("--epsilons", self.epsilons.is_some()),
            ("--predictive-epsilon", self.predictive_epsilon.is_some()),
            ("--backup-epsilon", self.backup_epsilon.is_some()),
            (
                "--backup-lift-margins",
                !self.backup_lift_margins.is_empty(),
            ),
            ("--no-predictive", self.no_predictive),
            ("--no-continuous", self.no_continuous),
            ("--delay", self.delay.is_some()),
            ("--duration", self.duration.is_some()),
            ("--out", self.out.is_some()),
            ("--shard", self.shard.is_some()),
            ("--export", self.export.is_some()),
        ];
        given.iter().filter(|g| g.1).map(|g| g.0).collect()
    }

    /// Checks the options' ranges (before any work starts).
    pub fn validate(&self) -> anyhow::Result<()> {
        if let Err(e) = self.suite_config().validate() {
            let option = match e.field {
                "error_box" => "--error-box",
                "delay_samples" => "--delay",
                _ => "--duration",
            };
            anyhow::bail!("{option} {}: {}", Short(e.value), e.allowed);
        }
        for (option, e) in [
            ("--predictive-epsilon", self.predictive_epsilon()),
            ("--backup-epsilon", self.backup_epsilon()),
        ] {
            if !(e > 0.0 && e < 1.0) {
                anyhow::bail!("{option} {}: must be in (0, 1)", Short(e));
            }
        }
        if let Some(e) = self.epsilons().iter().find(|e| !(**e > 0.0 && **e < 1.0)) {
            anyhow::bail!("--epsilons: {} is not in (0, 1)", Short(*e));
        }
        if !(self.continuous_epsilon >= 0.0 && self.continuous_epsilon < 1.0) {
            anyhow::bail!(
                "--continuous-epsilon {}: must be in [0, 1)",
                Short(self.continuous_epsilon)
            );
        }
        if self.shard.is_some() && self.out.is_none() {
            anyhow::bail!("--shard K/N needs --out DIR (join the slices with `rollsim merge`)");
        }
        Ok(())
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    args.suite.validate()?;
    run_campaign(&args.suite, args.drives)
}

/// The controllers of the suite, in the table's order (`none` first), each
/// checked by the core's [`ControllerSpec::validate`] with the option that set it named.
fn choices(args: &SuiteArgs) -> anyhow::Result<Vec<ControllerSpec>> {
    use rollsim_core::control::{ControllerKind as K, RacBackupParams};
    let mut choices: Vec<(String, ControllerSpec)> = vec![("".into(), ControllerSpec::None)];
    for e in args.epsilons() {
        choices.push((
            format!("--epsilons {}", Short(e)),
            ControllerSpec::with_epsilon(K::RacDiscrete, e),
        ));
    }
    if !args.no_predictive {
        choices.push((
            format!("--predictive-epsilon {}", Short(args.predictive_epsilon())),
            ControllerSpec::with_epsilon(K::RacPredictive, args.predictive_epsilon()),
        ));
    }
    choices.push((
        format!("--backup-epsilon {}", Short(args.backup_epsilon())),
        ControllerSpec::with_epsilon(K::RacBackup, args.backup_epsilon()),
    ));
    for &m in &args.backup_lift_margins {
        let p = RacBackupParams {
            epsilon: args.backup_epsilon(),
            lift_margin: Some(m),
            ..Default::default()
        };
        choices.push((
            format!("--backup-lift-margins {}", Short(m)),
            ControllerSpec::RacBackup(p),
        ));
    }
    if !args.no_continuous {
        choices.push((
            format!("--continuous-epsilon {}", Short(args.continuous_epsilon)),
            ControllerSpec::with_epsilon(K::RacContinuous, args.continuous_epsilon),
        ));
    }
    choices
        .into_iter()
        .map(|(option, spec)| {
            spec.validate().map_err(|e| {
                anyhow::anyhow!("{option}: {} `{}`: {}", spec.name(), e.field, e.allowed)
            })?;
            Ok(spec)
        })
        .collect()
}

/// The campaign's definition from the command line.
fn campaign_config(args: &SuiteArgs, n: usize) -> anyhow::Result<CampaignConfig> {
    let suite = args.suite_config();
    Ok(CampaignConfig {
        rollsim: format!("{} {}", run_folder::ROLLSIM_VERSION, run_folder::GIT_COMMIT),
        seed: suite.seed,
        drives: n,
        error_box: suite.error_box,
        duration: suite.duration,
        dt: suite.dt,
        delay_samples: suite.delay_samples,
        speed_kmh: suite.speed_kmh,
        controllers: choices(args)?.iter().map(CampaignController::of).collect(),
    })
}

/// Writes `campaign.json` (pretty JSON, final line break) into `dir`.
pub fn write_campaign(dir: &Path, campaign: &Campaign) -> anyhow::Result<PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let path = dir.join("campaign.json");
    std::fs::write(&path, serde_json::to_string_pretty(campaign)? + "\n")
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// Runs (a slice of) the campaign of `n` drives: the table, `campaign.json`
/// with `--out`, or one drive with `--export`.
pub fn run_campaign(args: &SuiteArgs, n: usize) -> anyhow::Result<()> {
    if n == 0 || n > MAX_ADVERSARIAL {
        anyhow::bail!("campaign {n}: the number of drives must be in 1..={MAX_ADVERSARIAL}");
    }
    let config = campaign_config(args, n)?;
    let cfg = config.suite();
    let choices = choices(args)?;
    if let Some((k, dir)) = export_target(args)? {
        return export(&config, k, &dir);
    }
    let indices: Vec<usize> = (0..n)
        .filter(|&i| args.shard.is_none_or(|s| s.contains(i)))
        .collect();
    if let Some(dir) = &args.out {
        check_writable(dir)?;
    }
    let pb = Progress::new("campaign", "runs", indices.len() * choices.len());
    let start = Instant::now();
    let mut all: Vec<(ControllerSpec, Vec<CaseRun>)> = Vec::new();
    for choice in &choices {
        // Cases are generated as they are run (each depends only on the seed
        // and its index), not allocated up front; the events are dropped.
        let runs: Vec<CaseRun> = indices
            .par_iter()
            .map(|&i| {
                let c = generate_case(&cfg, i);
                let mut r = run_case_timed(&c, choice, &cfg)?;
                r.summary.events = Vec::new();
                pb.inc();
                Ok(r)
            })
            .collect::<Result<_, rollsim_core::control::ControllerError>>()?;
        all.push((choice.clone(), runs));
    }
    pb.finish();
    let drives: Vec<CampaignDrive> = indices
        .par_iter()
        .enumerate()
        .map(|(j, &i)| {
            let runs = all
                .iter()
                .map(|(choice, runs)| DriveMetrics::of(&choice.label(), &runs[j].summary))
                .collect();
            CampaignDrive::of(&generate_case(&cfg, i), runs)
        })
        .collect();
    if let Some(shard) = args.shard {
        let dir = args.out.as_deref().context("--shard needs --out DIR")?;
        let campaign = Campaign::new(config, drives, false)?;
        let path = write_campaign(dir, &campaign)?;
        let text = serde_json::to_string_pretty(&super::sweep::ShardFile { shard })? + "\n";
        std::fs::write(dir.join("shard.json"), text)?;
        println!(
            "adversarial campaign shard {shard}: {} of {n} drives × {} controllers at dt {} ms in {:.1} s; wrote {} (join the shards with `rollsim merge`)",
            indices.len(),
            choices.len(),
            cfg.dt * 1e3,
            start.elapsed().as_secs_f64(),
            path.display()
        );
        return Ok(());
    }
    let campaign = Campaign::new(config, drives, true)?;
    let written = match &args.out {
        Some(dir) => Some(write_campaign(dir, &campaign)?),
        None => None,
    };
    // What the drives do without a controller (its row is the first), for
    // the bound 1 − ε.
    let open_loop_for = |bound: f64| {
        OpenLoop::of_summaries(
            campaign
                .drives
                .iter()
                .map(|d| (d.index, d.runs[0].wheel_lift, d.runs[0].max_abs_r)),
            bound,
        )
    };
    let table: Vec<Row> = all
        .iter()
        .zip(&campaign.table)
        .map(|((choice, runs), row)| {
            // "Quiet" drives stay below this controller's own bound 1 − ε.
            let eps = choice.epsilon_value().unwrap_or(0.1);
            let open_loop = open_loop_for(1.0 - eps);
            Row {
                report: SuiteReport::from_runs(choice.label(), runs, Some(&open_loop)),
                ceiling: row.ceiling,
            }
        })
        .collect();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&table)?);
        return Ok(());
    }
    let lifted = &campaign.table[0].lifted;
    println!(
        "adversarial suite: {n} drives (seed {}), {} s each at dt {} ms, plant errors ±{:.0} %, controller delay {} sample(s); {:.1} s",
        cfg.seed,
        cfg.duration,
        cfg.dt * 1e3,
        100.0 * cfg.error_box,
        cfg.delay_samples,
        start.elapsed().as_secs_f64()
    );
    println!(
        "{} of the drives do not lift without a controller (\"benign\"), {} stay below |R| = 0.9 (\"quiet\", for ε = 0.1; each controller's own 1 − ε is used); authority ceiling: max |R| of a slow ramp steer (nominal truck, 80 km/h) before the first override, truck / truck-high-cg",
        n - lifted.len(),
        open_loop_for(0.9).quiet.len()
    );
    println!(
        "{:<26} {:>6} {:>6} {:>9} {:>10} {:>12} {:>12} {:>10} {:>7} {:>13} {:>16} {:>14}",
        "controller",
        "runs",
        "lifts",
        "rollovers",
        "override %",
        "benign ovr %",
        "quiet ovr %",
        "RMS ovr °",
        "max|R|",
        "ceiling",
        "µs/sample (≤)",
        "steps/sample"
    );
    for row in &table {
        let st = &row.report.stats;
        let ceiling = row
            .ceiling
            .iter()
            .map(|c| format!("{:.3}", c.max_abs_r))
            .collect::<Vec<_>>()
            .join(" / ");
        println!(
            "{:<26} {:>6} {:>6} {:>9} {:>10.1} {:>12} {:>12} {:>10.1} {:>7.3} {:>13} {:>16} {:>14}",
            st.controller,
            st.runs,
            st.lifts,
            st.rollovers,
            100.0 * st.mean_override_fraction,
            row.report
                .benign_override_fraction
                .map(|f| format!("{:.2}", 100.0 * f))
                .unwrap_or_else(|| "-".into()),
            row.report
                .quiet_override_fraction
                .map(|f| format!("{:.2}", 100.0 * f))
                .unwrap_or_else(|| "-".into()),
            st.mean_rms_override_deg,
            st.max_abs_r,
            ceiling,
            if row.report.mean_sample_us > 0.0 {
                format!(
                    "{:.1} ({:.0})",
                    row.report.mean_sample_us, row.report.worst_sample_us
                )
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
    if let Some(path) = written {
        println!("every drive's metrics: {}", path.display());
    }
    Ok(())
}

/// `--export K DIR`, parsed.
fn export_target(args: &SuiteArgs) -> anyhow::Result<Option<(usize, PathBuf)>> {
    let Some(v) = &args.export else {
        return Ok(None);
    };
    let k: usize = v[0]
        .parse()
        .map_err(|_| anyhow::anyhow!("--export {}: K is a drive index (0, 1, …)", v[0]))?;
    Ok(Some((k, PathBuf::from(&v[1]))))
}

/// Writes drive `k` of the campaign as a scenario and its profile, and the
/// drive's campaign metrics (it is run with every controller).
fn export(config: &CampaignConfig, k: usize, dir: &Path) -> anyhow::Result<()> {
    if k >= config.drives {
        anyhow::bail!(
            "--export {k}: the campaign has drives 0..={} ({} drives)",
            config.drives - 1,
            config.drives
        );
    }
    let cfg = config.suite();
    let case = generate_case(&cfg, k);
    let files = export_case(&case, &cfg).map_err(anyhow::Error::msg)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let scenario = dir.join("scenario.toml");
    std::fs::write(&scenario, &files.scenario_toml)
        .with_context(|| format!("cannot write {}", scenario.display()))?;
    std::fs::write(dir.join(EXPORTED_PROFILE), &files.profile_csv)
        .with_context(|| format!("cannot write {}", dir.join(EXPORTED_PROFILE).display()))?;
    let runs: Vec<DriveMetrics> = config
        .controllers
        .par_iter()
        .map(|c| Ok(DriveMetrics::of(&c.label, &run_case(&case, &c.spec, &cfg)?)))
        .collect::<Result<_, rollsim_core::control::ControllerError>>()?;
    let drive = CampaignDrive::of(&case, runs);
    let json = dir.join("campaign_drive.json");
    std::fs::write(&json, serde_json::to_string_pretty(&drive)? + "\n")
        .with_context(|| format!("cannot write {}", json.display()))?;
    let none = &drive.runs[0];
    println!(
        "drive {k} ({}, {:?}, {:.1} km/h, {} s at dt {} s) of the campaign (seed {}): {} without a controller (max |R| {:.3}); wrote {}, {} and {}. `rollsim run {}` reruns it; add `--controller KIND --epsilon E` for a controller's run.",
        case.kind.name(),
        case.preset,
        case.speed_kmh,
        case.duration,
        cfg.dt,
        cfg.seed,
        if none.rolled_over {
            "rolls over"
        } else if none.wheel_lift {
            "lifts"
        } else {
            "stays down"
        },
        none.max_abs_r,
        scenario.display(),
        dir.join(EXPORTED_PROFILE).display(),
        json.display(),
        scenario.display()
    );
    Ok(())
}

/// One controller's line of the suite table.
#[derive(serde::Serialize)]
struct Row {
    report: SuiteReport,
    /// Authority ceiling on truck and truck-high-cg.
    ceiling: [AuthorityCeiling; 2],
}
