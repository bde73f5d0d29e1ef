//! Scenario-facing parameters of the rollover avoidance controllers.

use serde::{Deserialize, Serialize};

/// ε: a number, or `"theorem2"` to compute it from eq. (12) with the design tool's estimates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum EpsilonSpec {
    /// A fixed boundary-layer width.
    Value(f64),
    /// `"theorem2"`: ε = Ṙ^max (T^d + 2Δt) (eq. 12).
    Named(EpsilonName),
}

/// Named ε choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EpsilonName {
    /// ε from Theorem 2, eq. (12).
    Theorem2,
}

impl Default for EpsilonSpec {
    fn default() -> Self {
        EpsilonSpec::Value(0.1)
    }
}

/// When the discrete RAC hands control back to the driver.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Handback {
    /// The paper's rule (eq. 16): as soon as the state is back in the inner region Ĝ.
    #[default]
    State,
    /// Only when the driver's own angle would keep the state inside
    /// (R(q_x, δ^drv) within the inner region).
    DriverAngle,
}

/// Parameters of the paper's discrete-time RAC (`controller.kind = "rac-discrete"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RacDiscreteParams {
    /// Boundary-layer width ε (default 0.1, the paper's experiment).
    pub epsilon: EpsilonSpec,
    /// Sample period Δt \[s] (default 10 ms).
    pub sample_period: f64,
    /// Hand-back rule.
    pub handback: Handback,
}

impl Default for RacDiscreteParams {
    fn default() -> Self {
        Self {
            epsilon: EpsilonSpec::default(),
            sample_period: 0.01,
            handback: Handback::State,
        }
    }
}

/// Parameters of rollsim's predictive RAC (`controller.kind = "rac-predictive"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RacPredictiveParams {
    /// Boundary-layer width ε: predicted peaks must stay ≤ 1 − ε (default 0.1).
    pub epsilon: f64,
    /// Sample period Δt \[s] (default 10 ms).
    pub sample_period: f64,
    /// Prediction horizon H \[s] (default 1.5 s).
    pub horizon: f64,
    /// Prediction integration step h_p \[s] (default 20 ms).
    pub prediction_step: f64,
    /// Cap on model (RK4) steps per sample, bounding the work (default 1200).
    pub max_steps_per_sample: u32,
    /// Relative uncertainty of m2, c_φ, d_φ the predicted R is made robust
    /// against (its largest magnitude over that box; default 0.1, the design
    /// box ℛ; 0 uses the nominal R).
    pub robust_box: f64,
}

impl Default for RacPredictiveParams {
    fn default() -> Self {
        Self {
            epsilon: 0.1,
            sample_period: 0.01,
            horizon: 1.5,
            prediction_step: 0.02,
            max_steps_per_sample: 1200,
            robust_box: 0.1,
        }
    }
}
