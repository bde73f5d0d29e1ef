//! A campaign's file (`campaign.json`): its controllers, configuration, every drive's metrics, the table, and the checks of a file read back.

use serde::{Deserialize, Serialize};

use crate::control::{ControllerError, ControllerSpec};
use crate::sim::Summary;
use crate::vehicle::{Preset, ERROR_PARAMS};

use super::*;

/// A campaign's controller: the [`ControllerSpec`] every drive runs with
/// (kind and every parameter) and its row label.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignController {
    /// The row's label ([`ControllerSpec::label`] of `spec`).
    pub label: String,
    /// The controller.
    pub spec: ControllerSpec,
}

impl CampaignController {
    /// The campaign's record of `spec`.
    pub fn of(spec: &ControllerSpec) -> Self {
        Self {
            label: spec.label(),
            spec: spec.clone(),
        }
    }

    /// Checks a record read back from a file: the parameters in range and
    /// the label the one its spec has (an edited label would relabel a row).
    pub fn validate(&self) -> Result<(), String> {
        self.spec.validate().map_err(|e| e.to_string())?;
        if self.label != self.spec.label() {
            return Err(format!(
                "label `{}` is not the controller's (`{}`)",
                self.label,
                self.spec.label()
            ));
        }
        Ok(())
    }
}

/// What defines a campaign (equal for every shard of it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignConfig {
    /// The rollsim version and git commit that ran it (set by the caller;
    /// slices of different builds do not merge).
    #[serde(default)]
    pub rollsim: String,
    /// Master seed.
    pub seed: u64,
    /// Drives (indices `0..drives`).
    pub drives: usize,
    /// Relative plant error bound (0.1 = ±10 %).
    pub error_box: f64,
    /// Length of each drive \[s].
    pub duration: f64,
    /// Physics step \[s].
    pub dt: f64,
    /// Controller decisions delayed by this many samples.
    pub delay_samples: u32,
    /// Lowest and highest speed \[km/h].
    pub speed_kmh: (f64, f64),
    /// The controllers every drive runs with; the first is `none`.
    pub controllers: Vec<CampaignController>,
    /// The unknown-truck setting ([`UnknownTruck`]); absent in the file
    /// (and in files of rollsim before it): none, the plant is the preset
    /// with the errors.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truck: Option<UnknownTruck>,
    /// The plant's brake system (`--brakes`); absent in the file (and in
    /// files of rollsim before it): `ideal`.
    #[serde(default, skip_serializing_if = "is_ideal")]
    pub brakes: crate::vehicle::BrakeKind,
}

fn is_ideal(k: &crate::vehicle::BrakeKind) -> bool {
    *k == crate::vehicle::BrakeKind::Ideal
}

impl CampaignConfig {
    /// The suite configuration of the drives.
    pub fn suite(&self) -> SuiteConfig {
        SuiteConfig {
            seed: self.seed,
            error_box: self.error_box,
            duration: self.duration,
            dt: self.dt,
            delay_samples: self.delay_samples,
            speed_kmh: self.speed_kmh,
            truck: self.truck.clone(),
            brakes: self.brakes,
        }
    }
}

/// One drive with one controller: the summary's figures (no wall-clock timing).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriveMetrics {
    /// Controller label.
    pub controller: String,
    /// A wheel lifted.
    pub wheel_lift: bool,
    /// Wheel lifts.
    pub wheel_lift_count: u32,
    /// Rolled over.
    pub rolled_over: bool,
    /// Largest |R|.
    pub max_abs_r: f64,
    /// Smallest margin 1 − |R|.
    pub min_margin: f64,
    /// Largest |φ| \[rad].
    pub max_abs_phi: f64,
    /// Largest |a_y| \[m/s²].
    pub max_abs_a_y: f64,
    /// Fraction of the time the controller overrode the driver.
    pub override_fraction: f64,
    /// Override episodes.
    pub override_episodes: u32,
    /// RMS override at the steering wheel \[deg].
    pub rms_override_deg: f64,
    /// Fraction of the time the controller asked for the brakes (absent in
    /// files of rollsim before brakes: 0).
    #[serde(default)]
    pub brake_fraction: f64,
    /// Speed lost over the drive \[km/h] (absent in older files: 0).
    #[serde(default)]
    pub speed_lost_kmh: f64,
    /// Controller samples.
    pub samples: u64,
    /// Model prediction steps (predictive controllers).
    pub prediction_steps: u64,
    /// Most prediction steps in one sample.
    pub worst_prediction_steps: u64,
    /// Physics steps.
    pub steps: u64,
    /// Why the run ended (`completed`, `time-limit`, `rolled-over`, `diverged`, ...).
    pub end_reason: String,
}

impl DriveMetrics {
    /// The figures of a run's summary.
    pub fn of(controller: &str, s: &Summary) -> Self {
        Self {
            controller: controller.to_string(),
            wheel_lift: s.wheel_lift,
            wheel_lift_count: s.wheel_lift_count,
            rolled_over: s.rolled_over,
            max_abs_r: s.max_abs_r,
            min_margin: s.min_margin,
            max_abs_phi: s.max_abs_phi,
            max_abs_a_y: s.max_abs_a_y,
            override_fraction: s.override_fraction,
            override_episodes: s.override_episodes,
            rms_override_deg: s.rms_override_deg,
            brake_fraction: s.brake_fraction,
            speed_lost_kmh: s.speed_lost_kmh,
            samples: s.controller_stats.samples,
            prediction_steps: s.controller_stats.prediction_steps,
            worst_prediction_steps: s.worst_prediction_steps,
            steps: s.steps,
            end_reason: s
                .end_reason
                .and_then(|r| serde_json::to_value(r).ok())
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
        }
    }
}

impl DriveMetrics {
    /// Checks figures read back from a file: the label `label`, every
    /// figure as a run gives it ([`crate::sim::check_figure`]), the end
    /// reason one rollsim writes.
    pub fn validate(&self, label: &str) -> Result<(), String> {
        if self.controller != label {
            return Err(format!(
                "`controller` = `{}`: expected `{label}`",
                self.controller
            ));
        }
        let figures = [
            ("max_abs_r", self.max_abs_r),
            ("override_fraction", self.override_fraction),
            ("brake_fraction", self.brake_fraction),
            ("speed_lost_kmh", self.speed_lost_kmh),
            ("min_margin", self.min_margin),
            ("max_abs_phi", self.max_abs_phi),
            ("max_abs_a_y", self.max_abs_a_y),
            ("rms_override_deg", self.rms_override_deg),
        ];
        for (name, v) in figures {
            crate::sim::check_figure(name, v).map_err(|e| e.to_string())?;
        }
        if self.wheel_lift != (self.wheel_lift_count > 0) || (self.rolled_over && !self.wheel_lift)
        {
            return Err(
                "`wheel_lift`, `wheel_lift_count` and `rolled_over` contradict each other".into(),
            );
        }
        let known = self.end_reason.is_empty()
            || serde_json::from_value::<crate::sim::EndReason>(serde_json::Value::String(
                self.end_reason.clone(),
            ))
            .is_ok();
        if !known {
            return Err(format!(
                "`end_reason` = `{}`: not a reason rollsim writes",
                self.end_reason
            ));
        }
        Ok(())
    }
}

/// One drive of a campaign: how it was generated and its runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignDrive {
    /// Index in the suite.
    pub index: usize,
    /// Drive kind.
    pub kind: DriveKind,
    /// Vehicle preset (the nominal model).
    pub preset: Preset,
    /// Initial and cruise speed \[km/h].
    pub speed_kmh: f64,
    /// The plant's relative parameter errors by name ([`ERROR_PARAMS`]).
    pub plant_errors: std::collections::BTreeMap<String, f64>,
    /// The drawn payload and sensor seed of an unknown-truck campaign.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truck: Option<DrawnTruck>,
    /// One entry per controller, in the campaign's order.
    pub runs: Vec<DriveMetrics>,
}

impl CampaignDrive {
    /// The drive of `case` with its runs (`summaries` in the controllers' order).
    pub fn of(case: &AdversarialCase, runs: Vec<DriveMetrics>) -> Self {
        Self {
            index: case.index,
            kind: case.kind,
            preset: case.preset,
            speed_kmh: case.speed_kmh,
            plant_errors: ERROR_PARAMS
                .iter()
                .zip(case.errors)
                .map(|(n, e)| (n.to_string(), e))
                .collect(),
            truck: case.truck,
            runs,
        }
    }
}

/// One controller's line of a campaign (no wall-clock figures, so a campaign
/// is the same file however it was run).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignRow {
    /// Controller label.
    pub controller: String,
    /// Drives run.
    pub runs: usize,
    /// Drives with a wheel lift.
    pub lifts: usize,
    /// Drives that rolled over.
    pub rollovers: usize,
    /// Drives that ended `diverged` (absent in older files: 0).
    #[serde(default)]
    pub diverged: usize,
    /// Mean override fraction over all drives.
    pub mean_override_fraction: f64,
    /// Drives that do not lift without a controller.
    pub benign_runs: usize,
    /// Mean override fraction on those (`None` without any).
    pub benign_override_fraction: Option<f64>,
    /// Mean RMS override at the steering wheel \[deg].
    pub mean_rms_override_deg: f64,
    /// Mean fraction of the time the controller braked (absent in older files: 0).
    #[serde(default)]
    pub mean_brake_fraction: f64,
    /// Mean speed lost per drive \[km/h] (absent in older files: 0).
    #[serde(default)]
    pub mean_speed_lost_kmh: f64,
    /// Largest |R| over all drives.
    pub max_abs_r: f64,
    /// Mean prediction steps per sample.
    pub mean_prediction_steps: f64,
    /// Most prediction steps in a sample.
    pub worst_prediction_steps: u64,
    /// Indices of the drives that lifted.
    pub lifted: Vec<usize>,
    /// Authority ceiling on `truck` and `truck-high-cg`.
    pub ceiling: [AuthorityCeiling; 2],
}

/// A campaign's file (`campaign.json`): its definition, the table (empty in
/// a shard) and every drive's metrics with every controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Campaign {
    /// What defines it.
    pub config: CampaignConfig,
    /// One row per controller (empty in a shard: `rollsim merge` fills it).
    pub table: Vec<CampaignRow>,
    /// The drives, by index.
    pub drives: Vec<CampaignDrive>,
}

impl Campaign {
    /// A campaign of `drives` (any order; sorted by index); `complete`: with
    /// the table (aggregates over the drives, authority ceilings).
    /// `Err` where a controller of `config` cannot be built (its parameters
    /// out of range).
    pub fn new(
        config: CampaignConfig,
        mut drives: Vec<CampaignDrive>,
        complete: bool,
    ) -> Result<Self, ControllerError> {
        drives.sort_by_key(|d| d.index);
        let table = if complete {
            Self::table(&config, &drives)?
        } else {
            Vec::new()
        };
        Ok(Self {
            config,
            table,
            drives,
        })
    }

    /// Checks a campaign read back from a file (a slice to merge): the
    /// controllers valid and `none` first, every drive one of the campaign's
    /// (its kind, preset, speed and plant errors regenerated from the seed
    /// and its index must match), one run per controller under its label,
    /// and every figure possible (finite; |R|, override fraction in \[0, 1]).
    /// The message names the drive and the field.
    pub fn validate(&self) -> Result<(), String> {
        let c = &self.config;
        if c.controllers.first().map(|c| &c.spec) != Some(&ControllerSpec::None) {
            return Err("config.controllers: the first controller must be `none`".into());
        }
        for (k, ctl) in c.controllers.iter().enumerate() {
            ctl.validate()
                .map_err(|e| format!("config.controllers[{k}]: {e}"))?;
        }
        c.suite()
            .validate()
            .map_err(|e| format!("config: {e}: not a value rollsim writes"))?;
        if let Some(t) = &c.truck {
            t.validate(c.dt)
                .map_err(|e| format!("config.truck: {e}: not a value rollsim writes"))?;
        }
        let suite = c.suite();
        for d in &self.drives {
            let at = |field: &str| format!("drive {}: `{field}`", d.index);
            if d.index >= c.drives {
                return Err(format!(
                    "{}: the campaign has drives 0..={}",
                    at("index"),
                    c.drives.saturating_sub(1)
                ));
            }
            let want = CampaignDrive::of(&generate_case(&suite, d.index), Vec::new());
            if (
                want.kind,
                want.preset,
                want.speed_kmh,
                &want.plant_errors,
                want.truck,
            ) != (d.kind, d.preset, d.speed_kmh, &d.plant_errors, d.truck)
            {
                return Err(format!(
                    "{}: kind, preset, speed, plant errors or drawn truck are not those of drive {} of this campaign (seed {})",
                    at("index"),
                    d.index,
                    c.seed
                ));
            }
            if d.runs.len() != c.controllers.len() {
                return Err(format!(
                    "{}: {} runs for {} controllers",
                    at("runs"),
                    d.runs.len(),
                    c.controllers.len()
                ));
            }
            for (r, ctl) in d.runs.iter().zip(&c.controllers) {
                r.validate(&ctl.label)
                    .map_err(|e| format!("drive {} ({}): {e}", d.index, ctl.label))?;
            }
        }
        Ok(())
    }

    fn table(
        config: &CampaignConfig,
        drives: &[CampaignDrive],
    ) -> Result<Vec<CampaignRow>, ControllerError> {
        let open_loop_lifted: Vec<usize> = drives
            .iter()
            .filter(|d| d.runs.first().is_some_and(|r| r.wheel_lift))
            .map(|d| d.index)
            .collect();
        config
            .controllers
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let runs: Vec<(usize, &DriveMetrics)> = drives
                    .iter()
                    .filter_map(|d| d.runs.get(k).map(|r| (d.index, r)))
                    .collect();
                let (benign_runs, benign_override_fraction) = override_on(
                    runs.iter().map(|r| (r.0, r.1.override_fraction)),
                    &open_loop_lifted,
                    false,
                );
                let [truck, high_cg] =
                    [Preset::Truck, Preset::TruckHighCg].map(|p| authority_ceiling(p, &c.spec));
                let stats = SuiteStats::from_metrics(c.label.clone(), &runs);
                Ok(CampaignRow {
                    controller: stats.controller,
                    runs: stats.runs,
                    lifts: stats.lifts,
                    rollovers: stats.rollovers,
                    diverged: stats.diverged,
                    mean_override_fraction: stats.mean_override_fraction,
                    benign_runs,
                    benign_override_fraction,
                    mean_rms_override_deg: stats.mean_rms_override_deg,
                    mean_brake_fraction: stats.mean_brake_fraction,
                    mean_speed_lost_kmh: stats.mean_speed_lost_kmh,
                    max_abs_r: stats.max_abs_r,
                    mean_prediction_steps: stats.mean_prediction_steps,
                    worst_prediction_steps: stats.worst_prediction_steps,
                    lifted: stats.lifted,
                    ceiling: [truck?, high_cg?],
                })
            })
            .collect()
    }
}
