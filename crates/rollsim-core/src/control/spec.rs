//! One typed description of a controller, [`ControllerSpec`] (its kind and
//! every parameter), and the only factory that turns it into a running
//! [`SteeringController`]. A scenario's `[controller]` table, a campaign's
//! controllers, a recording's override and the command line's `--controller`
//! are all this one type, so a request means the same everywhere.

use serde::{Deserialize, Serialize};

use super::{
    BackupInputs, ControlParamError, EpsilonSpec, Handback, LoadBox, RacBackup, RacBackupParams,
    RacContinuous, RacContinuousParams, RacDiscrete, RacDiscreteParams, RacPredictive,
    RacPredictiveParams, RscBrake, RscBrakeParams, SteeringController,
};
use crate::vehicle::VehicleModel;

/// The kind of a controller, as named in scenario files and on the command
/// line (`none`, `rac-discrete`, `rac-predictive`, `rac-backup`, `rac-continuous`,
/// `rsc-brake`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// No controller: the driver always steers.
    None,
    /// The paper's discrete-time RAC (Theorem 2, eqs. 11–16).
    RacDiscrete,
    /// rollsim's predictive safety filter.
    RacPredictive,
    /// rollsim's backup-manoeuvre safety filter.
    RacBackup,
    /// The paper's continuous-time RAC (eqs. 4–10).
    RacContinuous,
    /// The industry's roll stability control: brakes and derates, never steers.
    RscBrake,
}

impl ControllerKind {
    /// Every kind, in the order the help lists them.
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::None,
        ControllerKind::RacDiscrete,
        ControllerKind::RacPredictive,
        ControllerKind::RacBackup,
        ControllerKind::RacContinuous,
        ControllerKind::RscBrake,
    ];

    /// The name in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::RacDiscrete => "rac-discrete",
            Self::RacPredictive => "rac-predictive",
            Self::RacBackup => "rac-backup",
            Self::RacContinuous => "rac-continuous",
            Self::RscBrake => "rsc-brake",
        }
    }

    /// The kind called `name` (`None` for an unknown name).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The allowed names, comma-separated (for messages).
    pub fn names() -> String {
        Self::ALL.map(Self::name).join(", ")
    }

    /// This kind with every parameter at its default.
    pub fn default_spec(self) -> ControllerSpec {
        match self {
            Self::None => ControllerSpec::None,
            Self::RacDiscrete => ControllerSpec::RacDiscrete(Default::default()),
            Self::RacPredictive => ControllerSpec::RacPredictive(Default::default()),
            Self::RacBackup => ControllerSpec::RacBackup(Default::default()),
            Self::RacContinuous => ControllerSpec::RacContinuous(Default::default()),
            Self::RscBrake => ControllerSpec::RscBrake(Default::default()),
        }
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::from_name(s).ok_or_else(|| {
            format!(
                "unknown controller `{s}`: allowed are {}",
                ControllerKind::names()
            )
        })
    }
}

/// A controller: its kind and all its parameters (`[controller]` in a
/// scenario: `kind = "none" | "rac-discrete" | "rac-predictive" | "rac-backup"
/// | "rac-continuous" | "rsc-brake"` and that kind's keys).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// No controller: the driver always steers.
    #[default]
    None,
    /// The paper's discrete-time RAC (Theorem 2).
    RacDiscrete(RacDiscreteParams),
    /// rollsim's predictive safety filter.
    RacPredictive(RacPredictiveParams),
    /// rollsim's backup-manoeuvre safety filter.
    RacBackup(RacBackupParams),
    /// The paper's continuous-time RAC (eqs. 4–10).
    RacContinuous(RacContinuousParams),
    /// The industry's roll stability control (brakes, derates, never steers).
    RscBrake(RscBrakeParams),
}

/// A controller that cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControllerError {
    /// A parameter outside its range.
    #[error(transparent)]
    Param(#[from] ControlParamError),
    /// `epsilon = "theorem2"` where eq. (12) gives ε ≥ 1.
    #[error("{0}")]
    Theorem2(String),
}

impl ControllerError {
    /// The parameter the error is about (`epsilon`, `sample_period`, ...).
    pub fn field(&self) -> &'static str {
        match self {
            Self::Param(e) => e.field,
            Self::Theorem2(_) => "epsilon",
        }
    }
}

impl ControllerSpec {
    /// Its kind.
    pub fn kind(&self) -> ControllerKind {
        match self {
            Self::None => ControllerKind::None,
            Self::RacDiscrete(_) => ControllerKind::RacDiscrete,
            Self::RacPredictive(_) => ControllerKind::RacPredictive,
            Self::RacBackup(_) => ControllerKind::RacBackup,
            Self::RacContinuous(_) => ControllerKind::RacContinuous,
            Self::RscBrake(_) => ControllerKind::RscBrake,
        }
    }

    /// The scenario name of its kind.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// Checks the parameters (the same checks for a scenario file, a
    /// recording, a campaign and a library caller).
    pub fn validate(&self) -> Result<(), ControlParamError> {
        match self {
            Self::None => Ok(()),
            Self::RacDiscrete(p) => p.validate(),
            Self::RacContinuous(p) => p.validate(),
            Self::RacPredictive(p) => p.validate(),
            Self::RacBackup(p) => p.validate(),
            Self::RscBrake(p) => p.validate(),
        }
    }

    /// ε as written (`None` for `none` and `rsc-brake`, which do not steer).
    pub fn epsilon(&self) -> Option<EpsilonSpec> {
        match self {
            Self::None | Self::RscBrake(_) => None,
            Self::RacDiscrete(p) => Some(p.epsilon),
            Self::RacPredictive(p) => Some(EpsilonSpec::Value(p.epsilon)),
            Self::RacBackup(p) => Some(EpsilonSpec::Value(p.epsilon)),
            Self::RacContinuous(p) => Some(EpsilonSpec::Value(p.epsilon)),
        }
    }

    /// The sample period Δt \[s] (`None` for `none`).
    pub fn sample_period(&self) -> Option<f64> {
        match self {
            Self::None => None,
            Self::RacDiscrete(p) => Some(p.sample_period),
            Self::RacPredictive(p) => Some(p.sample_period),
            Self::RacBackup(p) => Some(p.sample_period),
            Self::RacContinuous(p) => Some(p.sample_period),
            Self::RscBrake(p) => Some(p.sample_period),
        }
    }

    /// ε as a number where it is one (`None` for `none` and `"theorem2"`).
    pub fn epsilon_value(&self) -> Option<f64> {
        match self.epsilon()? {
            EpsilonSpec::Value(e) => Some(e),
            EpsilonSpec::Named(_) => None,
        }
    }

    /// This kind with every parameter at its default but ε (`none` and
    /// `rsc-brake` have no ε).
    pub fn with_epsilon(kind: ControllerKind, epsilon: f64) -> Self {
        let mut spec = kind.default_spec();
        match &mut spec {
            Self::None | Self::RscBrake(_) => {}
            Self::RacDiscrete(p) => p.epsilon = EpsilonSpec::Value(epsilon),
            Self::RacPredictive(p) => p.epsilon = epsilon,
            Self::RacBackup(p) => p.epsilon = epsilon,
            Self::RacContinuous(p) => p.epsilon = epsilon,
        }
        spec
    }

    /// Whether every parameter but ε is at its default.
    fn only_epsilon_set(&self) -> bool {
        match self.epsilon_value() {
            Some(e) => *self == Self::with_epsilon(self.kind(), e),
            None => matches!(self, Self::None),
        }
    }

    /// A label such as `rac-discrete ε=0.10`: the kind and ε, and the other
    /// parameters where they are not the defaults.
    pub fn label(&self) -> String {
        if let Self::RacBackup(p) = self {
            if p.inputs != BackupInputs::Steer {
                let steering = RacBackupParams {
                    inputs: BackupInputs::Steer,
                    brake_level: RacBackupParams::default().brake_level,
                    ..p.clone()
                };
                let level = if p.brake_level != steering.brake_level {
                    format!(" u_b={:.2}", p.brake_level)
                } else {
                    String::new()
                };
                return format!(
                    "{} inputs={}{level}",
                    Self::RacBackup(steering).label(),
                    p.inputs.name()
                );
            }
            if p.load_box == LoadBox::Fixed {
                let estimator_box = RacBackupParams {
                    load_box: LoadBox::Estimator,
                    ..p.clone()
                };
                return format!("{} box=fixed", Self::RacBackup(estimator_box).label());
            }
        }
        let name = self.name();
        match self {
            Self::None => name.into(),
            Self::RscBrake(p) if *p == RscBrakeParams::default() => name.into(),
            Self::RscBrake(p) => format!(
                "{name} {} u0={:.2} derate={:.2}",
                p.threshold_g
                    .map(|g| format!("a_on={g:.2}g"))
                    .unwrap_or_else(|| format!("k_on={:.2}", p.threshold_share)),
                p.brake_level,
                p.derate
            ),
            Self::RacDiscrete(p) => {
                let e = match p.epsilon {
                    EpsilonSpec::Value(e) => format!("{e:.2}"),
                    EpsilonSpec::Named(_) => "theorem2".into(),
                };
                let handback = if p.handback == Handback::DriverAngle {
                    " (driver-angle)"
                } else {
                    ""
                };
                let dt = if p.sample_period != RacDiscreteParams::default().sample_period {
                    format!(" Δt={:.3}", p.sample_period)
                } else {
                    String::new()
                };
                format!("{name}{handback} ε={e}{dt}")
            }
            _ if self.only_epsilon_set() => {
                format!("{name} ε={:.2}", self.epsilon_value().unwrap_or_default())
            }
            Self::RacPredictive(p) => format!(
                "{name} ε={:.2} H={:.2} h_p={:.3} ρ={:.2}",
                p.epsilon, p.horizon, p.prediction_step, p.robust_box
            ),
            Self::RacBackup(p) if backup_margin_only(p) => format!(
                "{name} ε={:.2} ε_lift={:.2}",
                p.epsilon,
                p.lift_margin.unwrap_or(p.epsilon)
            ),
            Self::RacBackup(p) => format!(
                "{name} ε={:.2} H={:.2} h_b={:.3} k={:.2} ρ={:.2}{}",
                p.epsilon,
                p.horizon,
                p.prediction_step,
                p.roll_rate_gain,
                p.robust_box,
                p.lift_margin
                    .map(|m| format!(" ε_lift={m:.2}"))
                    .unwrap_or_default()
            ),
            Self::RacContinuous(p) => format!(
                "{name} ε={:.2} Δt={:.3}{}",
                p.epsilon,
                p.sample_period,
                p.u_bound.map(|u| format!(" U={u:.3}")).unwrap_or_default()
            ),
        }
    }

    /// The only factory of controllers: checks the parameters, resolves ε
    /// (`"theorem2"`: eq. 12 for the nominal `model`) and builds the
    /// controller with the nominal `model` (`None` for `none`).
    pub fn build(
        &self,
        model: &VehicleModel,
    ) -> Result<Option<Box<dyn SteeringController>>, ControllerError> {
        self.validate()?;
        Ok(match self {
            Self::None => None,
            Self::RacDiscrete(p) => {
                let eps = match p.epsilon {
                    EpsilonSpec::Value(e) => e,
                    EpsilonSpec::Named(_) => super::theorem2_epsilon(model, p.sample_period)
                        .map_err(|e| ControllerError::Theorem2(e.to_string()))?,
                };
                Some(Box::new(RacDiscrete::new(p.clone(), model.clone(), eps)))
            }
            Self::RacContinuous(p) => Some(Box::new(RacContinuous::new(p.clone(), model.clone()))),
            Self::RacPredictive(p) => Some(Box::new(RacPredictive::new(p.clone(), model.clone()))),
            Self::RacBackup(p) => Some(Box::new(RacBackup::new(p.clone(), model.clone()))),
            Self::RscBrake(p) => Some(Box::new(RscBrake::new(p.clone(), model.clone()))),
        })
    }
}

/// rac-backup with only ε and `lift_margin` set.
fn backup_margin_only(p: &RacBackupParams) -> bool {
    p.lift_margin.is_some()
        && *p
            == RacBackupParams {
                epsilon: p.epsilon,
                lift_margin: p.lift_margin,
                ..RacBackupParams::default()
            }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_round_trips_through_its_name() {
        for k in ControllerKind::ALL {
            assert_eq!(ControllerKind::from_name(k.name()), Some(k));
            assert_eq!(k.default_spec().kind(), k);
            assert_eq!(k.name().parse::<ControllerKind>(), Ok(k));
        }
        let e = "bogus".parse::<ControllerKind>().unwrap_err();
        assert!(e.contains("bogus") && e.contains("rac-backup"), "{e}");
    }

    #[test]
    fn labels_name_what_differs_from_the_defaults() {
        let b = ControllerSpec::with_epsilon(ControllerKind::RacBackup, 0.1);
        assert_eq!(b.label(), "rac-backup ε=0.10");
        let m = ControllerSpec::RacBackup(RacBackupParams {
            lift_margin: Some(0.05),
            ..Default::default()
        });
        assert_eq!(m.label(), "rac-backup ε=0.10 ε_lift=0.05");
        let f = ControllerSpec::RacBackup(RacBackupParams {
            load_box: LoadBox::Fixed,
            ..Default::default()
        });
        assert_eq!(f.label(), "rac-backup ε=0.10 box=fixed");
        let sb = ControllerSpec::RacBackup(RacBackupParams {
            inputs: BackupInputs::SteerBrake,
            ..Default::default()
        });
        assert_eq!(sb.label(), "rac-backup ε=0.10 inputs=steer+brake");
        let d = ControllerSpec::RacDiscrete(RacDiscreteParams {
            handback: Handback::DriverAngle,
            epsilon: EpsilonSpec::Value(0.2),
            ..Default::default()
        });
        assert_eq!(d.label(), "rac-discrete (driver-angle) ε=0.20");
        assert_eq!(ControllerSpec::None.label(), "none");
        let p = ControllerSpec::RacPredictive(RacPredictiveParams {
            horizon: 1.0,
            ..Default::default()
        });
        assert_eq!(p.label(), "rac-predictive ε=0.10 H=1.00 h_p=0.020 ρ=0.10");
    }

    #[test]
    fn the_factory_refuses_what_validate_refuses() {
        let bad = ControllerSpec::RacBackup(RacBackupParams {
            epsilon: 1.5,
            ..Default::default()
        });
        let model = VehicleModel::new(crate::vehicle::Preset::Truck.params()).unwrap();
        let e = bad.build(&model).err().expect("refused");
        assert_eq!(e.field(), "epsilon");
        assert!(ControllerSpec::None.build(&model).unwrap().is_none());
    }
}
