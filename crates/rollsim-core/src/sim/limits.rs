//! Documented bounds on the work of one run, checked by
//! [`SimConfig::validate`] (scenario files, `rollsim run --dt` and library
//! callers get the same errors).

use super::SimConfig;
use crate::numfmt::Short;

/// Smallest physics step \[s].
pub const MIN_DT: f64 = 1e-5;
/// Largest physics step \[s].
pub const MAX_DT: f64 = 0.01;
/// Longest run \[s of simulated time].
pub const MAX_T: f64 = 3600.0;
/// Most physics steps in one run (t_max / dt).
pub const MAX_STEPS: f64 = 2e7;
/// Most telemetry rows in one run (t_max / (dt · telemetry_every)): about
/// 640 MB in memory, 1.2 GB of CSV.
pub const MAX_TELEMETRY_ROWS: f64 = 4e6;
/// Largest controller computation delay \[samples].
pub const MAX_CONTROLLER_DELAY: u32 = 100;

/// A [`SimConfig`] outside its bounds.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{field}` = {}: {allowed}", Short(*.value))]
pub struct SimConfigError {
    /// The field (`dt`, `t_max`, `telemetry_every`, `controller_delay_samples`).
    pub field: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What is allowed.
    pub allowed: String,
}

impl SimConfig {
    /// Checks dt ∈ \[1e-5, 0.01] s, t_max ∈ (0, 3600] s, at most 2e7 steps
    /// and 4e6 telemetry rows, telemetry_every ≥ 1 and a controller delay of
    /// at most 100 samples.
    pub fn validate(&self) -> Result<(), SimConfigError> {
        let err = |field, value: f64, allowed: String| {
            Err(SimConfigError {
                field,
                value,
                allowed,
            })
        };
        if !(self.dt >= MIN_DT && self.dt <= MAX_DT) {
            return err("dt", self.dt, "must be in [1e-5, 0.01] s".into());
        }
        if !(self.t_max > 0.0 && self.t_max <= MAX_T) {
            return err("t_max", self.t_max, "must be in (0, 3600] s".into());
        }
        if self.telemetry_every == 0 {
            return err("telemetry_every", 0.0, "must be ≥ 1".into());
        }
        if self.controller_delay_samples > MAX_CONTROLLER_DELAY {
            return err(
                "controller_delay_samples",
                self.controller_delay_samples as f64,
                format!("must be ≤ {MAX_CONTROLLER_DELAY} samples"),
            );
        }
        let steps = (self.t_max / self.dt).ceil();
        if steps > MAX_STEPS {
            return err(
                "dt",
                self.dt,
                format!(
                    "t_max / dt = {} / {} = {} steps; at most {} steps a run: use a larger dt or a shorter t_max",
                    Short(self.t_max),
                    Short(self.dt),
                    Short(steps),
                    Short(MAX_STEPS)
                ),
            );
        }
        let rows = (steps / self.telemetry_every as f64).ceil();
        if rows > MAX_TELEMETRY_ROWS {
            return err(
                "telemetry_every",
                self.telemetry_every as f64,
                format!(
                    "the telemetry would hold {} rows (t_max / (dt · telemetry_every)); at most {}: raise telemetry_every to {} or more",
                    Short(rows),
                    Short(MAX_TELEMETRY_ROWS),
                    (steps / MAX_TELEMETRY_ROWS).ceil()
                ),
            );
        }
        Ok(())
    }
}
