//! Provenance of a run, stored in `summary.json` beside the metrics: the
//! resolved scenario (every section with its defaults filled in, after
//! presets and overrides), the plant's resolved vehicle parameters, the
//! rollsim version and git commit, and the physics step. `rollsim run
//! --from-summary FILE` reruns exactly that run from it.

use std::path::{Path, PathBuf};

use anyhow::Context;
use rollsim_core::scenario::Scenario;
use rollsim_core::sim::Summary;
use rollsim_core::vehicle::VehicleParams;
use serde::{Deserialize, Serialize};

/// Where a run's numbers came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// rollsim's version (Cargo package version).
    pub rollsim_version: String,
    /// The git commit the binary was built from (`-dirty` with local changes; `unknown` outside git).
    pub git_commit: String,
    /// The scenario file the run started from.
    pub scenario_path: PathBuf,
    /// The overrides applied to it (`KEY=VALUE`, in order).
    pub overrides: Vec<String>,
    /// The resolved scenario as TOML: what `--from-summary` loads.
    pub scenario_toml: String,
    /// The plant's vehicle parameters after preset and overrides (SI units).
    pub vehicle: VehicleParams,
    /// Physics step \[s].
    pub dt: f64,
}

impl Provenance {
    /// The provenance of running `sc` (already overridden by `overrides`).
    pub fn of(sc: &Scenario, overrides: Vec<String>) -> anyhow::Result<Self> {
        let scenario_toml = toml::to_string(&sc.file()).context("cannot serialise the scenario")?;
        Ok(Self {
            rollsim_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: env!("ROLLSIM_GIT_COMMIT").to_string(),
            scenario_path: sc.path().to_path_buf(),
            overrides,
            scenario_toml,
            vehicle: sc.plant_params()?,
            dt: sc.file().sim.dt,
        })
    }

    /// The scenario this provenance describes, validated like a file
    /// (relative file names resolve against the original scenario's folder).
    pub fn scenario(&self, summary_file: &Path) -> anyhow::Result<Scenario> {
        Scenario::from_str(&self.scenario_toml, &self.scenario_path).with_context(|| {
            format!(
                "{}: the scenario stored in `provenance.scenario_toml` does not load",
                summary_file.display()
            )
        })
    }
}

/// `summary.json`: the summary's fields and, under `provenance`, where they came from.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SummaryFile {
    /// The run's metrics.
    #[serde(flatten)]
    pub summary: serde_json::Value,
    /// Where the numbers came from.
    pub provenance: Provenance,
}

impl SummaryFile {
    /// Pairs a summary with its provenance.
    pub fn new(summary: &Summary, provenance: Provenance) -> anyhow::Result<Self> {
        Ok(Self {
            summary: serde_json::to_value(summary)?,
            provenance,
        })
    }

    /// Reads a `summary.json` written by `rollsim run`.
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| {
            format!(
                "{}: not a rollsim summary with provenance (written by `rollsim run` of this version)",
                path.display()
            )
        })
    }
}
