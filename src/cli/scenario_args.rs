//! The options every command that takes a scenario shares: `--set KEY=VALUE`
//! (repeatable), `--controller KIND`, `--epsilon E`. They are applied through
//! the core's [`Scenario::with_overrides`] / [`Scenario::with_controller`], so
//! an override is validated exactly like the file.

use rollsim_core::scenario::{Override, Scenario};

/// Scenario overrides on the command line.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ScenarioOverrides {
    /// Override a scenario key, validated like the file (repeatable):
    /// `--set vehicle.h=2.0 --set initial.speed_kmh=90`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<Override>,
    /// Run this controller instead of the scenario's (none, rac-discrete,
    /// rac-predictive, ...; the scenario's parameters stay when it already runs it).
    #[arg(long, value_name = "KIND")]
    pub controller: Option<String>,
    /// Boundary-layer width ε of the controller.
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
}

impl ScenarioOverrides {
    /// `sc` with the overrides applied (`--set` first, then `--controller` and
    /// `--epsilon`). Says on stderr when building it will take seconds (a
    /// controller design, [`Scenario::pending_design`]).
    pub fn apply(&self, sc: Scenario) -> Result<Scenario, rollsim_core::scenario::ScenarioError> {
        let sc = if self.set.is_empty() {
            sc
        } else {
            sc.with_overrides(&self.set)?
        };
        let sc = if self.controller.is_none() && self.epsilon.is_none() {
            sc
        } else {
            sc.with_controller(self.controller.as_deref(), self.epsilon)?
        };
        if let Some(note) = sc.pending_design()? {
            eprintln!("{note}");
        }
        Ok(sc)
    }

    /// The overrides as `KEY=VALUE`, in the order they are applied (for the provenance).
    pub fn applied(&self) -> Vec<String> {
        let mut v: Vec<String> = self.set.iter().map(|o| o.to_string()).collect();
        v.extend(
            self.controller
                .iter()
                .map(|c| format!("controller.kind={c}")),
        );
        v.extend(
            self.epsilon
                .iter()
                .map(|e| format!("controller.epsilon={e}")),
        );
        v
    }
}
