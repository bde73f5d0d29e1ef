//! Steering controllers that sit between the driver and the actuator: the
//! [`SteeringController`] trait and its implementations.
//!
//! The decision unit of the paper (Fig. 1) runs every sample period Δt: it
//! either passes the driver's road-wheel command δ^drv or overrides it with
//! its own angle, which is then held until the next sample.

use crate::estimate::LoadEstimate;
use crate::vehicle::{AxleForceDemand, VehicleState};

/// The decision of one controller sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Decision {
    /// Pass the driver's command through (the driver has full authority).
    Driver,
    /// Override: command this road-wheel angle \[rad] until the next sample.
    Override(f64),
}

/// What a controller asks of the brakes and the drive (a braking
/// controller such as `rsc-brake`; steering controllers ask nothing). It
/// takes effect with the controller's decision of the same sample and is
/// held until the next sample; the sim applies it through the same brake
/// system as the driver's pedal (`vehicle::brakes`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BrakeRequest {
    /// Brake demand as a share of a full application \[0, 1] (combined with
    /// the driver's pedal by select-high).
    pub brake: f64,
    /// Drive derate \[0, 1]: the share of the driver's or the cruise
    /// controller's drive force removed (1: no drive torque).
    pub derate: f64,
}

impl BrakeRequest {
    /// Nothing asked: no brake, full drive.
    pub const NONE: Self = Self {
        brake: 0.0,
        derate: 0.0,
    };

    /// Whether it asks for anything (brake or derate above 0).
    pub fn acts(&self) -> bool {
        self.brake > 0.0 || self.derate > 0.0
    }
}

/// Work counters of a controller, for the summary and benchmarks.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ControllerStats {
    /// Samples taken.
    pub samples: u64,
    /// Total model prediction steps (predictive controllers; 0 otherwise).
    pub prediction_steps: u64,
    /// Largest number of prediction steps in one sample.
    pub worst_prediction_steps: u64,
}

impl ControllerStats {
    /// Counts one sample that took `steps` model prediction steps (0 for a
    /// controller that predicts nothing).
    pub fn record_sample(&mut self, steps: u64) {
        self.samples += 1;
        self.prediction_steps += steps;
        self.worst_prediction_steps = self.worst_prediction_steps.max(steps);
    }
}

/// What a controller sees at a sample instant.
#[derive(Clone, Copy, Debug)]
pub struct SampleInput<'a> {
    /// Sample time \[s].
    pub t: f64,
    /// Measured plant state (the controller uses its own nominal model).
    pub state: &'a VehicleState,
    /// Driver's road-wheel angle command δ^drv \[rad].
    pub delta_drv: f64,
    /// Current longitudinal axle force demand.
    pub demand: AxleForceDemand,
    /// The estimator's load with its uncertainty (`[estimator] kind =
    /// "ekf"`; then `state` is the estimate too). `None` with the oracle:
    /// the controller keeps its nominal `[vehicle]` load.
    pub load: Option<LoadEstimate>,
}

/// A steering controller with a fixed sample period.
pub trait SteeringController: Send {
    /// Short name as in scenario files (`rac-discrete`, ...).
    fn name(&self) -> &'static str;
    /// Sample period Δt \[s].
    fn sample_period(&self) -> f64;
    /// Boundary-layer width ε: the controller may override once |R| ≥ 1 − ε.
    fn epsilon(&self) -> f64;
    /// One sample of the decision and calculation units.
    fn sample(&mut self, input: &SampleInput<'_>) -> Decision;
    /// Work counters so far.
    fn stats(&self) -> ControllerStats {
        ControllerStats::default()
    }
    /// Whether it steers (false for a braking controller such as
    /// rsc-brake: it has no boundary layer ε to show or record).
    fn steers(&self) -> bool {
        true
    }
    /// The brake and drive request of the last sample (asked right after
    /// [`Self::sample`]); steering controllers ask nothing.
    fn brake_request(&self) -> BrakeRequest {
        BrakeRequest::NONE
    }
    /// Tells a braking controller the brake system it commands (called by
    /// the sim when it is built and whenever its brakes are set); the others
    /// ignore it.
    fn use_brakes(&mut self, _config: &crate::vehicle::brakes::BrakeConfig) {}
}

pub mod params;
pub use params::*;
pub mod ecu_brake;
pub mod rac_backup;
pub mod rac_continuous;
pub use rac_continuous::{RacContinuous, RacContinuousParams};
pub mod invariance;
pub mod prediction;
pub mod rac_discrete;
pub mod rac_predictive;
pub use invariance::{invariance_angle, InvarianceAngle};
pub use prediction::{Prediction, Predictor};
pub use rac_backup::{BackupChecker, BackupPolicy, RacBackup};
pub use rac_discrete::RacDiscrete;
pub use rac_predictive::RacPredictive;
pub mod rsc_brake;
pub use rsc_brake::{RscBrake, RscBrakeParams};
pub mod design;
pub mod smoothness;
pub mod spec;
pub use smoothness::{command_smoothness, Smoothness};
pub use spec::{ControllerError, ControllerKind, ControllerSpec};

/// Keeps a RAC's nominal model on the estimator's load: with a
/// [`LoadEstimate`] in the sample (`[estimator] kind = "ekf"`) the model's
/// m2 and h become the estimate's, J_x and J_z by the payload rule
/// ([`crate::estimate::load_params`], `[vehicle]` read as the truck half
/// laden); without one (the oracle) the model stays `[vehicle]`'s, untouched.
#[derive(Clone, Debug)]
pub struct LoadRefresh {
    base: crate::vehicle::VehicleModel,
    body: Option<crate::vehicle::payload::Body>,
    last: Option<(f64, f64)>,
}

impl LoadRefresh {
    /// For a RAC whose nominal model is `base`.
    pub fn new(base: &crate::vehicle::VehicleModel) -> Self {
        Self {
            base: base.clone(),
            body: crate::vehicle::payload::Body::of(base.params()).ok(),
            last: None,
        }
    }

    /// Rebuilds `model` with the load of `input`, if it carries one that
    /// differs from the last (a load the parameters refuse keeps the model).
    pub fn refresh(&mut self, model: &mut crate::vehicle::VehicleModel, input: &SampleInput<'_>) {
        let (Some(load), Some(body)) = (input.load, self.body.as_ref()) else {
            return;
        };
        if self.last == Some((load.m2, load.h)) {
            return;
        }
        let p = crate::estimate::load_params(self.base.params(), body, load.m2, load.h);
        if let Ok(m) = crate::vehicle::VehicleModel::new(p) {
            *model = m
                .with_longitudinal(self.base.longitudinal())
                .with_actuator_order(self.base.actuator_order());
            self.last = Some((load.m2, load.h));
        }
    }
}

/// The decision of a model-based RAC outside the four-wheel model's validity
/// (§1.3): `None` on four wheels (decide normally); the driver once rolled
/// over (nothing is left to protect); while tipping, eq. (13) with the
/// four-wheel model towards the inner boundary `sgn(tip) · bound` on the
/// tipping side.
pub fn off_four_wheel_decision(
    model: &crate::vehicle::VehicleModel,
    input: &SampleInput<'_>,
    bound: f64,
    drv: f64,
) -> Option<Decision> {
    let st = input.state;
    match st.phase {
        crate::vehicle::ContactPhase::FourWheel => None,
        crate::vehicle::ContactPhase::RolledOver => Some(Decision::Driver),
        crate::vehicle::ContactPhase::Tipping => {
            let target = st.tip_side * bound;
            let inv = invariance_angle(model, &st.chassis(), input.demand, target, drv);
            Some(Decision::Override(inv.angle))
        }
    }
}

/// ε of Theorem 2, eq. (12), for the nominal `model` and sample period Δt:
/// ε = Ṙ^max (T^d + 2Δt) with T^d measured on the actuator (worst case over the
/// angle changes the RAC can ask for) and Ṙ^max estimated over the operating
/// set and a ±10 % parameter box by the design tool ([`design::design`] with
/// [`design::theorem2_config`]). `Err` with the explanation where ε ≥ 1:
/// Theorem 2 then certifies nothing.
pub fn theorem2_epsilon(
    model: &crate::vehicle::VehicleModel,
    sample_period: f64,
) -> Result<f64, Theorem2Error> {
    let report = design::design(model.params(), &design::theorem2_config(sample_period));
    if report.certifies {
        Ok(report.epsilon)
    } else {
        Err(Theorem2Error {
            explanation: report.explanation(),
        })
    }
}

/// Theorem 2 certifies nothing for this truck and sample period (ε ≥ 1).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("\"theorem2\" gives ε ≥ 1, give a number in (0, 1) instead: {explanation}")]
pub struct Theorem2Error {
    /// The design report's explanation.
    pub explanation: String,
}
