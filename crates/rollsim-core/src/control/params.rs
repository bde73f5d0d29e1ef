//! Scenario-facing parameters of the rollover avoidance controllers.

use serde::{Deserialize, Serialize};

/// ε: a number, or `"theorem2"` to compute it from eq. (12) with the design tool's estimates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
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

/// Reads a number or `"theorem2"`; anything else gets the message
/// "expected a number in (0, 1) or \"theorem2\"".
impl<'de> Deserialize<'de> for EpsilonSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = EpsilonSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number in (0, 1) or \"theorem2\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<EpsilonSpec, E> {
                Ok(EpsilonSpec::Value(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<EpsilonSpec, E> {
                Ok(EpsilonSpec::Value(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<EpsilonSpec, E> {
                Ok(EpsilonSpec::Value(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<EpsilonSpec, E> {
                if v == "theorem2" {
                    Ok(EpsilonSpec::Named(EpsilonName::Theorem2))
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
        }
        d.deserialize_any(Visitor)
    }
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

/// Parameters of rollsim's backup-manoeuvre safety filter
/// (`controller.kind = "rac-backup"`, docs/model.md §4.5, docs/rac_backup.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RacBackupParams {
    /// Boundary-layer width ε: the robust |R| along every checked backup
    /// trajectory must stay ≤ 1 − ε (default 0.1).
    pub epsilon: f64,
    /// Sample period Δt \[s] (default 10 ms).
    pub sample_period: f64,
    /// Longest backup trajectory checked H \[s] (default 1.5 s; most end
    /// earlier, once the recovery has settled).
    pub horizon: f64,
    /// Integration step of the backup trajectory h_b \[s] (default 20 ms).
    pub prediction_step: f64,
    /// Cap on model (RK4) steps per sample, bounding the work (default 150;
    /// the measured cost per sample is in docs/rac_backup.md).
    pub max_steps_per_sample: u32,
    /// Roll-rate damping of the recovery manoeuvre k_φ̇ \[s]: the backup steers
    /// toward the front-unload angle minus k_φ̇ φ̇ (default 0.25 s).
    pub roll_rate_gain: f64,
    /// Relative uncertainty of m2, c_φ, d_φ the checked R is made robust
    /// against (largest |R| over that box; default 0: the nominal R, the
    /// margin comes from ε and the measured model error).
    pub robust_box: f64,
    /// Further robust box, scaled by the measured model error (0 on a plant
    /// the model matches, all of it once the disturbance estimate is at its
    /// reference level; default 0.1).
    pub adaptive_box: f64,
    /// Margin ε_lift ∈ (0, ε] below R = 1 that the robust R (the worst plant
    /// of the box, and the load form) must keep, while the nominal R keeps
    /// 1 − ε (default: none, ε_lift = ε, the robust R keeps 1 − ε too). A
    /// smaller ε_lift gives the driver more authority on a plant inside the
    /// box and less safety outside it (docs/rac_backup.md, "The robust margin").
    pub lift_margin: Option<f64>,
    /// The load's share of the robust box (`load_box = "estimator" |
    /// "fixed"`, default `"estimator"`): with `"estimator"` the box grows by
    /// min(0.5, 2·√((σ_m2/m̂2)² + (σ_h/ĥ)²)) of the estimated load
    /// (docs/estimation.md); with `"fixed"` it ignores the estimator's σ
    /// (the box is `robust_box` and the adaptive part alone, as with the
    /// oracle) while the model still follows the estimated load.
    pub load_box: LoadBox,
    /// What the RAC may actuate (`inputs = "steer" | "brake" |
    /// "steer+brake"`, default `"steer"`: the steering alone, as the paper's
    /// RAC). With `"steer+brake"` the backup manoeuvre also brakes (at
    /// `brake_level`, through the scenario's brake system with its delay and
    /// pressure rise, the drive derated), so more of the driver's commands
    /// keep a recovery and less steering is taken from the driver; with
    /// `"brake"` the RAC never steers: its backup holds the driver's command
    /// and brakes (docs/rac_backup.md, "Braking").
    pub inputs: BackupInputs,
    /// Brake demand of the backup manoeuvre, share of a full application
    /// (default 0.5: 3 m/s² on the preset trucks, like `rsc-brake`'s cap,
    /// so that the tyres keep lateral grip); ignored with `inputs = "steer"`.
    pub brake_level: f64,
}

/// What rac-backup may actuate ([`RacBackupParams::inputs`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum BackupInputs {
    /// The steering only (the default).
    #[default]
    #[serde(rename = "steer")]
    Steer,
    /// The brakes only: the driver always steers.
    #[serde(rename = "brake")]
    Brake,
    /// Steering and brakes.
    #[serde(rename = "steer+brake")]
    SteerBrake,
}

impl BackupInputs {
    /// The scenario name (`steer`, `brake`, `steer+brake`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Steer => "steer",
            Self::Brake => "brake",
            Self::SteerBrake => "steer+brake",
        }
    }

    /// Whether the RAC may brake.
    pub fn brakes(self) -> bool {
        self != Self::Steer
    }

    /// Whether the RAC may steer.
    pub fn steers(self) -> bool {
        self != Self::Brake
    }
}

/// Where rac-backup's load box comes from ([`RacBackupParams::load_box`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoadBox {
    /// The estimator's σ of the load (and the adaptive box while its NIS is
    /// above the gate).
    #[default]
    Estimator,
    /// None: the box ignores the estimated load's uncertainty.
    Fixed,
}

impl Default for RacBackupParams {
    fn default() -> Self {
        Self {
            epsilon: 0.1,
            sample_period: 0.01,
            horizon: 1.5,
            prediction_step: 0.02,
            max_steps_per_sample: 150,
            roll_rate_gain: 0.25,
            robust_box: 0.0,
            adaptive_box: 0.1,
            lift_margin: None,
            load_box: LoadBox::Estimator,
            inputs: BackupInputs::Steer,
            brake_level: 0.5,
        }
    }
}

/// A controller parameter outside its admissible range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("controller parameter `{field}` = {}: {allowed}", crate::numfmt::Short(*.value))]
pub struct ControlParamError {
    /// Field name as in the scenario file (`epsilon`, `sample_period`, ...).
    pub field: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What is allowed.
    pub allowed: String,
}

/// Largest controller sample period \[s].
pub const MAX_SAMPLE_PERIOD: f64 = 0.1;
/// Largest prediction horizon of the predictive RAC \[s].
pub const MAX_HORIZON: f64 = 5.0;
/// Smallest prediction step of the predictive RAC \[s].
pub const MIN_PREDICTION_STEP: f64 = 1e-4;
/// Range of `max_steps_per_sample` (bounds the predictive RAC's work per sample).
pub const STEPS_PER_SAMPLE_RANGE: std::ops::RangeInclusive<u32> = 10..=100_000;

/// `Ok` when `ok`, else the [`ControlParamError`] naming `field`, its `value` and what is `allowed`.
pub(crate) fn check(
    ok: bool,
    field: &'static str,
    value: f64,
    allowed: &str,
) -> Result<(), ControlParamError> {
    if ok {
        Ok(())
    } else {
        Err(ControlParamError {
            field,
            value,
            allowed: allowed.to_string(),
        })
    }
}

fn check_sample_period(dt: f64) -> Result<(), ControlParamError> {
    check(
        dt > 0.0 && dt <= MAX_SAMPLE_PERIOD,
        "sample_period",
        dt,
        "must be in (0, 0.1] s",
    )
}

impl RacDiscreteParams {
    /// Checks ε ∈ (0, 1) (or `"theorem2"`) and Δt ∈ (0, 0.1] s.
    pub fn validate(&self) -> Result<(), ControlParamError> {
        check_sample_period(self.sample_period)?;
        if let EpsilonSpec::Value(e) = self.epsilon {
            check(
                e > 0.0 && e < 1.0,
                "epsilon",
                e,
                "must be in (0, 1) or \"theorem2\"",
            )?;
        }
        Ok(())
    }
}

/// The checks every predicting RAC shares: ε ∈ (0, 1), Δt ∈ (0, 0.1] s,
/// H ∈ (0, 5] s, the prediction step in \[1e-4 s, `step_max`] (`step_allowed`
/// says so in words) and `max_steps_per_sample` ∈ \[10, 100000], which bounds
/// the work of one sample.
fn check_prediction(
    epsilon: f64,
    sample_period: f64,
    horizon: f64,
    prediction_step: (f64, f64, &str),
    max_steps_per_sample: u32,
) -> Result<(), ControlParamError> {
    let (step, step_max, step_allowed) = prediction_step;
    check_sample_period(sample_period)?;
    check(
        epsilon > 0.0 && epsilon < 1.0,
        "epsilon",
        epsilon,
        "must be in (0, 1)",
    )?;
    check(
        horizon > 0.0 && horizon <= MAX_HORIZON,
        "horizon",
        horizon,
        "must be in (0, 5] s",
    )?;
    check(
        step >= MIN_PREDICTION_STEP && step <= step_max,
        "prediction_step",
        step,
        step_allowed,
    )?;
    check(
        STEPS_PER_SAMPLE_RANGE.contains(&max_steps_per_sample),
        "max_steps_per_sample",
        max_steps_per_sample as f64,
        "must be in [10, 100000]",
    )
}

/// A relative uncertainty box `field` ∈ \[0, 0.5).
fn check_box(field: &'static str, value: f64) -> Result<(), ControlParamError> {
    check(
        (0.0..0.5).contains(&value),
        field,
        value,
        "must be in [0, 0.5)",
    )
}

impl RacPredictiveParams {
    /// Checks ε ∈ (0, 1), Δt ∈ (0, 0.1] s, H ∈ (0, 5] s, h_p ∈ \[1e-4 s, H],
    /// `max_steps_per_sample` ∈ \[10, 100000] and `robust_box` ∈ \[0, 0.5):
    /// the work of one sample is bounded by `max_steps_per_sample` model steps.
    pub fn validate(&self) -> Result<(), ControlParamError> {
        check_prediction(
            self.epsilon,
            self.sample_period,
            self.horizon,
            (
                self.prediction_step,
                self.horizon,
                "must be ≥ 1e-4 s and ≤ horizon",
            ),
            self.max_steps_per_sample,
        )?;
        check_box("robust_box", self.robust_box)
    }
}

impl RacBackupParams {
    /// Checks ε ∈ (0, 1), Δt ∈ (0, 0.1] s, H ∈ (0, 5] s, h_b ∈ \[1e-4 s, min(H, 0.05 s)],
    /// `max_steps_per_sample` ∈ \[10, 100000], `roll_rate_gain` ∈ \[0, 1] s and
    /// both boxes ∈ \[0, 0.5), `brake_level` ∈ (0, 1], `lift_margin` ∈ (0, ε]: the work of one sample is bounded by
    /// `max_steps_per_sample` model steps.
    pub fn validate(&self) -> Result<(), ControlParamError> {
        check_prediction(
            self.epsilon,
            self.sample_period,
            self.horizon,
            (
                self.prediction_step,
                self.horizon.min(0.05),
                "must be ≥ 1e-4 s and ≤ min(horizon, 0.05 s)",
            ),
            self.max_steps_per_sample,
        )?;
        check(
            (0.0..=1.0).contains(&self.roll_rate_gain),
            "roll_rate_gain",
            self.roll_rate_gain,
            "must be in [0, 1] s",
        )?;
        check_box("robust_box", self.robust_box)?;
        check_box("adaptive_box", self.adaptive_box)?;
        check(
            self.brake_level > 0.0 && self.brake_level <= 1.0,
            "brake_level",
            self.brake_level,
            "must be in (0, 1] (a share of a full brake application)",
        )?;
        match self.lift_margin {
            Some(m) => check(
                m > 0.0 && m <= self.epsilon,
                "lift_margin",
                m,
                "must be in (0, epsilon]",
            ),
            None => Ok(()),
        }
    }
}
