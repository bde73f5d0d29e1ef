//! The adversarial campaign's options (`rollsim campaign N`, and
//! `rollsim design`, which shares `--seed`, `--error-box`, `--json` and
//! `--continuous-epsilon`), checked and turned into the core's
//! [`CampaignConfig`].

use std::path::PathBuf;

use rollsim_core::control::ControllerSpec;
use rollsim_core::experiments::adversarial::{
    CampaignConfig, CampaignController, SuiteConfig, TruckEstimator, UnknownTruck,
    UnknownTruckError,
};
use rollsim_core::experiments::run_folder;
use rollsim_core::experiments::shard::Shard;
use rollsim_core::numfmt::Short;
use rollsim_core::sense::SensorKind;
use rollsim_core::vehicle::BrakeKind;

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
    /// Also run rac-backup with these `inputs` (comma separated, of
    /// `steer`, `brake`, `steer+brake`): the backup may brake (issue 22);
    /// `steer` (the paper's) is always run.
    #[arg(long, value_delimiter = ',', value_name = "I,I,...", value_parser = ["steer", "brake", "steer+brake"])]
    pub backup_inputs: Vec<String>,
    /// Also run `rsc-brake`, the industry's braking roll stability control.
    #[arg(long)]
    pub rsc_brake: bool,
    /// The plant's brake system (`ideal`: applied at once; `air`: 0.1 s
    /// delay, 0.35 s rise; `ebs`: 0.02 s, 0.12 s) [default: ideal].
    #[arg(long, value_name = "ideal|air|ebs", value_parser = ["ideal", "air", "ebs"])]
    pub brakes: Option<String>,
    /// Worker threads for the drives (default: all cores; the result is the
    /// same whatever the number).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Leave rac-predictive out of the suite (it costs ~10× the others).
    #[arg(long)]
    pub no_predictive: bool,
    /// Controller decisions delayed by this many samples in the suite [default: 0].
    #[arg(long, value_name = "SAMPLES", visible_alias = "delay-samples")]
    pub delay: Option<u32>,
    /// `unknown`: every drive's truck carries a payload drawn over
    /// empty…top-heavy (issue 21; the controllers keep `[vehicle]`'s, half
    /// laden, and learn of it what --estimator says) [default: the preset].
    #[arg(long, value_name = "unknown", value_parser = ["unknown"])]
    pub load: Option<String>,
    /// With --load unknown: the sensor model on the plant (`ideal`: none;
    /// `imu`: the SMI7-grade cluster of `[sensors]`) [default: ideal].
    #[arg(long, value_name = "ideal|imu", value_parser = ["ideal", "imu"])]
    pub sensors: Option<String>,
    /// With --load unknown: what the controllers read: `oracle` (true state
    /// and true load), `oracle-state` (true state, the load not told), `ekf`
    /// (the EKF's estimate; needs --sensors imu) [default: oracle].
    #[arg(long, value_name = "oracle|oracle-state|ekf", value_parser = ["oracle", "oracle-state", "ekf"])]
    pub estimator: Option<String>,
    /// With --estimator ekf: start from a converged load estimate (the true
    /// m2, h with σ 1 % / 0.5 %) instead of the prior (cold).
    #[arg(long)]
    pub warm: bool,
    /// With --sensors imu: scale every sensor error but the quantisation
    /// (noise, offsets, drift; the EKF is not told) [default: 1].
    #[arg(long, value_name = "K")]
    pub noise_scale: Option<f64>,
    /// With --estimator ekf: the filter's fading memory of the chassis states
    /// and offsets while its NIS is above the gate, in 1/s (`[estimator]
    /// fade_rate`, docs/estimation.md) [default: 0, off].
    #[arg(long, value_name = "RATE")]
    pub fade_rate: Option<f64>,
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
    pub shard: Option<Shard>,
    /// Write drive K (0-based) as DIR/scenario.toml (plant errors in
    /// `[plant]`) and DIR/profile.csv, with its campaign metrics in
    /// DIR/campaign_drive.json, instead of running the campaign.
    #[arg(long, num_args = 2, value_names = ["K", "DIR"], conflicts_with_all = ["out", "shard", "json"])]
    pub export: Option<Vec<String>>,
}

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
            truck: self.truck(),
            brakes: match self.brakes.as_deref() {
                Some("air") => BrakeKind::Air,
                Some("ebs") => BrakeKind::Ebs,
                _ => BrakeKind::Ideal,
            },
            ..SuiteConfig::default()
        }
    }

    /// The unknown-truck setting of `--load unknown` (with `--sensors`,
    /// `--estimator`, `--warm`, `--noise-scale`), `None` without it.
    pub fn truck(&self) -> Option<UnknownTruck> {
        self.load.as_ref()?;
        let sensors = match self.sensors.as_deref() {
            Some("imu") => SensorKind::Imu,
            _ => SensorKind::Ideal,
        };
        let estimator = match self.estimator.as_deref() {
            Some("ekf") => TruckEstimator::Ekf,
            Some("oracle-state") => TruckEstimator::OracleState,
            _ => TruckEstimator::Oracle,
        };
        Some(UnknownTruck {
            sensors,
            noise_scale: self.noise_scale.unwrap_or(1.0),
            estimator,
            warm: self.warm,
            fade_rate: self
                .fade_rate
                .unwrap_or(rollsim_core::estimate::DEFAULT_FADE_RATE),
        })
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
            ("--load", self.load.is_some()),
            ("--sensors", self.sensors.is_some()),
            ("--estimator", self.estimator.is_some()),
            ("--warm", self.warm),
            ("--noise-scale", self.noise_scale.is_some()),
            ("--fade-rate", self.fade_rate.is_some()),
            ("--backup-inputs", !self.backup_inputs.is_empty()),
            ("--rsc-brake", self.rsc_brake),
            ("--brakes", self.brakes.is_some()),
            ("--jobs", self.jobs.is_some()),
        ];
        given.iter().filter(|g| g.1).map(|g| g.0).collect()
    }

    /// Checks the options' ranges (before any work starts).
    pub fn validate(&self) -> anyhow::Result<()> {
        if let Err(e) = self.suite_config().validate() {
            let option = match e.field {
                "error_box" => "--error-box",
                "delay_samples" => "--delay",
                "brakes" => "--brakes",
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
        let truck_only = [
            ("--sensors", self.sensors.is_some()),
            ("--estimator", self.estimator.is_some()),
            ("--warm", self.warm),
            ("--noise-scale", self.noise_scale.is_some()),
            ("--fade-rate", self.fade_rate.is_some()),
        ];
        match self.truck() {
            None => {
                if let Some((option, _)) = truck_only.iter().find(|g| g.1) {
                    anyhow::bail!("{option} needs --load unknown (the unknown-truck campaign)");
                }
            }
            Some(t) => {
                if let Err(e) = t.validate(self.suite_config().dt) {
                    let option = match e {
                        UnknownTruckError::NoiseScale(_) => "--noise-scale",
                        UnknownTruckError::FadeRate(_) | UnknownTruckError::FadeWithoutEkf => {
                            "--fade-rate"
                        }
                        UnknownTruckError::EkfWithoutImu => "--estimator ekf",
                        UnknownTruckError::WarmWithoutEkf => "--warm",
                        UnknownTruckError::Sensors(_) => "--sensors imu",
                    };
                    anyhow::bail!("{option}: {e}");
                }
            }
        }
        Ok(())
    }
}

/// The controllers of the suite, in the table's order (`none` first), each
/// checked by the core's [`ControllerSpec::validate`] with the option that set it named.
pub fn choices(args: &SuiteArgs) -> anyhow::Result<Vec<ControllerSpec>> {
    use rollsim_core::control::{BackupInputs, ControllerKind as K, LoadBox, RacBackupParams};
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
    for inputs in &args.backup_inputs {
        let inputs = match inputs.as_str() {
            "brake" => BackupInputs::Brake,
            "steer+brake" => BackupInputs::SteerBrake,
            _ => continue,
        };
        let p = RacBackupParams {
            epsilon: args.backup_epsilon(),
            inputs,
            ..Default::default()
        };
        choices.push((
            format!("--backup-inputs {}", inputs.name()),
            ControllerSpec::RacBackup(p),
        ));
    }
    if args.rsc_brake {
        choices.push(("--rsc-brake".into(), K::RscBrake.default_spec()));
    }
    if args.load.is_some() {
        // The unknown truck: rac-backup also with a box that ignores the
        // estimator's σ of the load.
        let p = RacBackupParams {
            epsilon: args.backup_epsilon(),
            load_box: LoadBox::Fixed,
            ..Default::default()
        };
        choices.push((
            format!("--backup-epsilon {}", Short(args.backup_epsilon())),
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
pub fn campaign_config(args: &SuiteArgs, n: usize) -> anyhow::Result<CampaignConfig> {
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
        truck: suite.truck,
        brakes: suite.brakes,
    })
}
