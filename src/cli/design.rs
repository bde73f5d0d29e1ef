//! `rollsim design [SCENARIO | --preset NAME]`: the design tool of the
//! discrete-time RAC (Theorem 2): T^d of the actuator, Ṙ^max over the
//! operating set and the parameter box ℛ, ε of eq. (12) and what it means.
//!
//! `rollsim design --controller rac-continuous [SCENARIO | --preset NAME]
//! [--actuator-order 2|3]`: design step 2 of the continuous-time RAC, the
//! constant braking bound U of eq. (8) (`control::rac_continuous::design_u_bound`).
//!
//! `rollsim design --adversarial N [--seed S]`: the seeded adversarial suite
//! (N drives) for no controller, rac-discrete over a grid of ε,
//! rac-predictive, rac-backup and rac-continuous: lifts, rollovers, override fraction on all
//! drives and on the drives that do not lift without a controller, RMS
//! override, max |R|, the controller's cost per sample (wall clock, mean and
//! worst) and its authority ceiling (the highest |R| a slow ramp steer on the
//! nominal truck reaches before the first override, both presets).
//! Reproducible: every case depends only on the seed and its index, and the
//! results (all but the timing) do not depend on how rayon spreads the runs
//! over threads.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;
use rollsim_core::control::design::{design, DesignConfig};
use rollsim_core::control::rac_continuous::design_u_bound;
use rollsim_core::control::ControllerKind;
use rollsim_core::experiments::adversarial::{
    export_case, generate_case, run_case, run_case_timed, AuthorityCeiling, Campaign,
    CampaignConfig, CampaignController, CampaignDrive, CaseRun, DriveMetrics, OpenLoop,
    SuiteConfig, SuiteReport, EXPORTED_PROFILE,
};
use rollsim_core::numfmt::Short;

use rollsim_core::experiments::output::check_writable;

use super::choices::ControllerArg;
use super::progress::Progress;
use rollsim_core::scenario::{ControllerSpec, Scenario};
use rollsim_core::vehicle::{ActuatorOrder, Preset, VehicleModel, VehicleParams};

/// Arguments of `rollsim design`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario whose vehicle (and controller sample period) to design for.
    pub scenario: Option<PathBuf>,
    /// Override a key of the scenario, validated like the file (repeatable):
    /// `--set vehicle.h=2.0`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<rollsim_core::scenario::Setting>,
    /// Vehicle preset instead of a scenario: truck or truck-high-cg.
    #[arg(long, value_enum, conflicts_with = "scenario")]
    pub preset: Option<PresetArg>,
    /// Sample period Δt in seconds (default: the scenario's controller, else 0.01).
    #[arg(long)]
    pub sample_period: Option<f64>,
    /// Relative parameter error bound of the box ℛ (on m2, h, J_x, c_φ, d_φ, C_α,f, C_α,r, μ0).
    #[arg(long, default_value_t = 0.1)]
    pub error_box: f64,
    /// Random samples of the Ṙ^max search (1 to 10 000 000).
    #[arg(long, default_value_t = 20_000)]
    pub samples: usize,
    /// Run the adversarial suite with N drives instead of the design (1 to 100 000).
    #[arg(long, value_name = "N")]
    pub adversarial: Option<usize>,
    /// Seed of the sampling and of the adversarial suite.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// ε values of rac-discrete in the suite, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "0.05,0.1,0.2,0.3,0.5")]
    pub epsilons: Vec<f64>,
    /// ε of rac-predictive in the suite.
    #[arg(long, default_value_t = 0.1)]
    pub predictive_epsilon: f64,
    /// ε of rac-backup in the suite.
    #[arg(long, default_value_t = 0.1)]
    pub backup_epsilon: f64,
    /// Also run rac-backup with these robust margins ε_lift (`lift_margin`,
    /// each in (0, ε]), comma separated: the robust R keeps 1 − ε_lift.
    #[arg(long, value_delimiter = ',', value_name = "M,M,...")]
    pub backup_lift_margins: Vec<f64>,
    /// Leave rac-predictive out of the suite (it costs ~10× the others).
    #[arg(long)]
    pub no_predictive: bool,
    /// Controller decisions delayed by this many samples in the suite.
    #[arg(long, default_value_t = 0)]
    pub delay: u32,
    /// Length of each suite drive in seconds.
    #[arg(long, default_value_t = 5.0)]
    pub duration: f64,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// The controller to design: rac-discrete (Theorem 2's ε) or
    /// rac-continuous (the constant bound U of eq. 8).
    #[arg(long, value_enum, default_value = "rac-discrete")]
    pub controller: ControllerArg,
    /// Steering actuator order for rac-continuous (default: the scenario's, else 3).
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub actuator_order: Option<u8>,
    /// ε of rac-continuous (its design and the suite).
    #[arg(long, default_value_t = 0.1)]
    pub continuous_epsilon: f64,
    /// Leave rac-continuous out of the suite.
    #[arg(long)]
    pub no_continuous: bool,
    /// Write the campaign (every drive's metrics with every controller, the
    /// table, dt) to DIR/campaign.json.
    #[arg(long, value_name = "DIR", requires = "adversarial")]
    pub out: Option<PathBuf>,
    /// Run only the K-th of N deterministic slices of the drives (needs
    /// --out; join the slices with `rollsim merge`).
    #[arg(long, value_name = "K/N", requires = "out")]
    pub shard: Option<super::shard::Shard>,
    /// Write drive K (0-based) as DIR/scenario.toml (plant errors in
    /// `[plant]`) and DIR/profile.csv, with its campaign metrics in
    /// DIR/campaign_drive.json, instead of running the campaign.
    #[arg(long, num_args = 2, value_names = ["K", "DIR"], requires = "adversarial", conflicts_with_all = ["out", "shard", "json"])]
    pub export: Option<Vec<String>>,
}

/// Most random samples of the Ṙ^max search.
pub const MAX_SAMPLES: usize = 10_000_000;
/// Most drives of the adversarial suite (each runs once per controller).
pub const MAX_ADVERSARIAL: usize = 100_000;
/// Largest controller delay of the suite \[samples].
pub const MAX_DELAY: u32 = 100;

/// `--preset`: the vehicle presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PresetArg {
    /// h = 1.15 m.
    Truck,
    /// h = 1.8 m (the paper's experiment).
    TruckHighCg,
}

impl PresetArg {
    fn preset(self) -> (&'static str, Preset) {
        match self {
            Self::Truck => ("truck", Preset::Truck),
            Self::TruckHighCg => ("truck-high-cg", Preset::TruckHighCg),
        }
    }
}

/// Checks the arguments' ranges (before any work starts).
pub fn validate(args: &Args) -> anyhow::Result<()> {
    if !(args.error_box >= 0.0 && args.error_box < 0.5) {
        anyhow::bail!("--error-box {}: must be in [0, 0.5)", Short(args.error_box));
    }
    if args.samples == 0 || args.samples > MAX_SAMPLES {
        anyhow::bail!(
            "--samples {}: must be in 1..={MAX_SAMPLES} (Theorem 2's Ṙ^max needs samples to estimate from)",
            args.samples
        );
    }
    if let Some(n) = args.adversarial {
        if n == 0 || n > MAX_ADVERSARIAL {
            anyhow::bail!("--adversarial {n}: must be in 1..={MAX_ADVERSARIAL} drives");
        }
    }
    if !(args.predictive_epsilon > 0.0 && args.predictive_epsilon < 1.0) {
        anyhow::bail!(
            "--predictive-epsilon {}: must be in (0, 1)",
            Short(args.predictive_epsilon)
        );
    }
    if let Some(e) = args.epsilons.iter().find(|e| !(**e > 0.0 && **e < 1.0)) {
        anyhow::bail!("--epsilons: {} is not in (0, 1)", Short(*e));
    }
    if !(args.continuous_epsilon >= 0.0 && args.continuous_epsilon < 1.0) {
        anyhow::bail!(
            "--continuous-epsilon {}: must be in [0, 1)",
            Short(args.continuous_epsilon)
        );
    }
    if args.delay > MAX_DELAY {
        anyhow::bail!("--delay {}: must be ≤ {MAX_DELAY} samples", args.delay);
    }
    if !(args.duration > 0.0 && args.duration <= 60.0) {
        anyhow::bail!("--duration {}: must be in (0, 60] s", Short(args.duration));
    }
    if let Some(dt) = args.sample_period {
        if !(dt > 0.0 && dt <= 0.1) {
            anyhow::bail!("--sample-period {}: must be in (0, 0.1] s", Short(dt));
        }
    }
    Ok(())
}

fn vehicle(args: &Args) -> anyhow::Result<(String, VehicleParams, Option<f64>)> {
    let sc = design_scenario(args)?;
    let p = sc.vehicle_params()?;
    let dt = match &sc.file().controller {
        ControllerSpec::RacDiscrete(c) => Some(c.sample_period),
        ControllerSpec::RacPredictive(c) => Some(c.sample_period),
        ControllerSpec::RacBackup(c) => Some(c.sample_period),
        ControllerSpec::RacContinuous(c) => Some(c.sample_period),
        ControllerSpec::None => None,
    };
    Ok((sc.name(), p, dt))
}

/// The scenario the design is for: the file, or the preset's vehicle (a
/// scenario of `[vehicle] preset = …`), with the `--set`s applied either way.
fn design_scenario(args: &Args) -> anyhow::Result<Scenario> {
    let sc = match &args.scenario {
        Some(path) => Scenario::load(path)?,
        None => {
            let (name, _) = args.preset.unwrap_or(PresetArg::TruckHighCg).preset();
            let text = format!("name = \"{name}\"\n[vehicle]\npreset = \"{name}\"\n");
            Scenario::from_str(&text, Path::new(&format!("--preset {name}")))?
        }
    };
    Ok(sc.with_settings(&args.set)?)
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    validate(&args)?;
    if let Some(n) = args.adversarial {
        return adversarial(&args, n);
    }
    match args.controller.0 {
        ControllerKind::RacContinuous => return continuous(&args),
        ControllerKind::RacDiscrete => {}
        other => anyhow::bail!(
            "--controller {other}: `rollsim design` designs rac-discrete (Theorem 2's ε) and rac-continuous (the bound U of eq. 8); for {other} run the campaign (--adversarial N)"
        ),
    }
    if args.actuator_order.is_some() {
        anyhow::bail!(
            "--actuator-order: only the rac-continuous design (--controller rac-continuous) takes it"
        );
    }
    let (name, params, scenario_dt) = vehicle(&args)?;
    let dt = args.sample_period.or(scenario_dt).unwrap_or(0.01);
    if !(dt > 0.0 && dt <= 0.1) {
        anyhow::bail!("sample period {dt}: must be in (0, 0.1] s");
    }
    let cfg = DesignConfig {
        sample_period: dt,
        samples: args.samples,
        seed: args.seed,
        error_box: DesignConfig::default()
            .error_box
            .into_iter()
            .map(|(n, _)| (n, args.error_box))
            .collect(),
        ..DesignConfig::default()
    };
    let start = Instant::now();
    let rep = design(&params, &cfg);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rep)?);
        return Ok(());
    }
    let a = &rep.actuator;
    let p = &rep.rdot.point;
    println!(
        "rollsim design: {name} (h = {} m), Δt = {dt} s, ℛ = ±{:.0} %",
        params.h,
        100.0 * args.error_box
    );
    println!(
        "  T^d (Assumption 2, within {} rad): {:.3} s for a 0.1 rad step; worst {:.3} s for {:+.2} → {:+.2} rad (rate limit alone {:.3} s)",
        a.tolerance, a.step_0_1, a.worst, a.worst_from, a.worst_to, a.worst_rate_limited
    );
    println!(
        "  Ṙ^max (eq. 11): {:.2} 1/s ({} points, best random sample {:.2} 1/s), at v = {:.1} km/h, β = {:.3}, r = {:.3} rad/s, φ = {:.3} rad, φ̇ = {:.3} rad/s, ξ1 = {:.3} rad, ξ̇1 = {:.2} rad/s, R = {:.3}",
        rep.rdot.max,
        rep.rdot.evaluations,
        rep.rdot.best_sample,
        p.v * 3.6,
        p.beta,
        p.r,
        p.phi,
        p.phi_dot,
        p.xi1,
        p.xi1_rate,
        p.rollover_coefficient
    );
    let errs: Vec<String> = cfg
        .error_box
        .iter()
        .zip(&p.errors)
        .map(|((n, _), e)| format!("{n} {:+.0} %", 100.0 * e))
        .collect();
    println!("    parameter errors there: {}", errs.join(", "));
    println!(
        "  eq. (12): ε = Ṙ^max (T^d + 2Δt) = {:.2} with the worst-case T^d, {:.2} with the 0.1 rad step",
        rep.epsilon, rep.epsilon_step_0_1
    );
    println!("  {}", rep.explanation());
    println!("  ({:.2} s)", start.elapsed().as_secs_f64());
    Ok(())
}

/// The controllers of the suite, in the table's order (`none` first), each
/// checked by the core's [`ControllerSpec::validate`] with the option that set it named.
fn choices(args: &Args) -> anyhow::Result<Vec<ControllerSpec>> {
    use rollsim_core::control::{ControllerKind as K, RacBackupParams};
    let mut choices: Vec<(String, ControllerSpec)> = vec![("".into(), ControllerSpec::None)];
    for &e in &args.epsilons {
        choices.push((
            format!("--epsilons {}", Short(e)),
            ControllerSpec::with_epsilon(K::RacDiscrete, e),
        ));
    }
    if !args.no_predictive {
        choices.push((
            format!("--predictive-epsilon {}", Short(args.predictive_epsilon)),
            ControllerSpec::with_epsilon(K::RacPredictive, args.predictive_epsilon),
        ));
    }
    choices.push((
        format!("--backup-epsilon {}", Short(args.backup_epsilon)),
        ControllerSpec::with_epsilon(K::RacBackup, args.backup_epsilon),
    ));
    for &m in &args.backup_lift_margins {
        let p = RacBackupParams {
            epsilon: args.backup_epsilon,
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
fn campaign_config(args: &Args, n: usize) -> anyhow::Result<CampaignConfig> {
    let suite = SuiteConfig {
        seed: args.seed,
        error_box: args.error_box,
        delay_samples: args.delay,
        duration: args.duration,
        ..SuiteConfig::default()
    };
    Ok(CampaignConfig {
        rollsim: format!(
            "{} {}",
            env!("CARGO_PKG_VERSION"),
            env!("ROLLSIM_GIT_COMMIT")
        ),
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

fn adversarial(args: &Args, n: usize) -> anyhow::Result<()> {
    if args.scenario.is_some() || !args.set.is_empty() || args.preset.is_some() {
        anyhow::bail!(
            "--adversarial N runs the suite's own drives on both presets: a scenario, --preset and --set do not apply to it"
        );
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
fn export_target(args: &Args) -> anyhow::Result<Option<(usize, PathBuf)>> {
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
            "--export {k}: the campaign has drives 0..={} (--adversarial {})",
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

/// `rollsim design --controller rac-continuous`: design step 2 (U of eq. 8)
/// for the scenario's or preset's vehicle and actuator order.
fn continuous(args: &Args) -> anyhow::Result<()> {
    let (name, params, _) = vehicle(args)?;
    let scenario_order = match &args.scenario {
        Some(_) => Some(design_scenario(args)?.actuator_order()?),
        None => None,
    };
    let order = match args.actuator_order {
        Some(n) => ActuatorOrder::from_number(n)
            .ok_or_else(|| anyhow::anyhow!("--actuator-order {n}: must be 2 or 3"))?,
        None => scenario_order.unwrap_or_default(),
    };
    let model = VehicleModel::new(params.clone())?.with_actuator_order(order);
    let eps = args.continuous_epsilon;
    let start = Instant::now();
    let d = design_u_bound(&model, eps);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&d)?);
        return Ok(());
    }
    let r = d.order;
    println!(
        "rollsim design --controller rac-continuous: {name} (h = {} m), actuator order {r} (relative degree r = {r}), ε = {eps}",
        params.h
    );
    println!(
        "  step 1: h = ±R − (1 − ε), z_j = L_f^(j−1) h (j = 1..{r}), ż_{r} = b + a δ, δ = (u − b)/a (eq. 6); Lie derivatives by central differences along f, step {} s",
        rollsim_core::control::rac_continuous::LIE_STEP
    );
    println!(
        "  step 2 (eq. 8): U = {:.4} 1/s^{r} (u ≥ −U), the smallest constant braking whose Υ predicts the full-braking peak within {:.3} (= {} ε) over {} operating states ({} where no constant U > 0 does, left out)",
        d.u_bound,
        d.allowance,
        rollsim_core::control::rac_continuous::MODEL_ERROR_ALLOWANCE,
        d.states,
        d.infeasible
    );
    println!(
        "    open-loop states (steps, ramps, reversals) alone: U₀ = {:.4}; closed-loop passes (the RAC with U against bang-bang and sine drivers):",
        d.open_loop_u
    );
    for (k, it) in d.iterations.iter().enumerate() {
        println!(
            "      pass {}: drove with U = {:.4}, {} design drives lifted, {} states, their smallest U(x) = {:.4}",
            k + 1,
            it.u_bound,
            it.lifts,
            it.states,
            it.u_min
        );
    }
    if !d.converged {
        println!(
            "    NOT CONVERGED: a design drive still lifts a wheel with U = {:.4} although no state lowers U (the constant-U chain does not explain that braking); U is the last pass's",
            d.u_bound
        );
    }
    if let Some(w) = d.worst {
        println!(
            "    set by: {:.0} km/h, amplitude {:.3} rad, R = {:.3}, s·(R, Ṙ, R̈) = ({:.3}, {:.3}, {:.3}), full-braking peak R = {:.3}",
            w.speed_kmh, w.amplitude, w.r, w.z[0], w.z[1], w.z[2], w.r_peak
        );
    }
    println!(
        "    the instantaneous bound of eq. (8) with δ ∈ D alone, min over the set: {:.1} 1/s^{r} (it ignores the 0.6 rad/s rate limit)",
        d.instantaneous_min
    );
    if r == 2 {
        println!("  step 3: Υ(z) = z1 + max(z2, 0)²/(2U) (Fig. 2), Ĝ = {{Υ < 0}}");
    } else {
        println!(
            "  step 3: Υ(z) = max(z1, z1(t*)), z1(t) = z1 + z2 t + z3 t²/2 − U t³/6, t* = (z3 + sqrt(z3² + 2U z2))/U; Ĝ = {{Υ < 0}}"
        );
    }
    println!(
        "  step 4 (eq. 10): δ^drv inside Ĝ and on ∂Ĝ while Υ̇(z, δ^drv) ≤ 0 (the sample after an override: while the chain one sample ahead with δ^drv stays in Ĝ), else δ^inv from Υ̇ = 0 (eq. 9)"
    );
    println!(
        "  ({:.2} s, {} chassis evaluations)",
        start.elapsed().as_secs_f64(),
        d.evaluations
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
