//! rollsim's predictive RAC (model.md §4.3). Placeholder until implemented.
use super::{Decision, RacPredictiveParams, SampleInput, SteeringController};
use crate::vehicle::VehicleModel;

/// Predictive safety filter with a backup policy.
pub struct RacPredictive {
    params: RacPredictiveParams,
    #[allow(dead_code)]
    model: VehicleModel,
}

impl RacPredictive {
    /// Builds the controller with the nominal model.
    pub fn new(params: RacPredictiveParams, model: VehicleModel) -> Self {
        Self { params, model }
    }
}

impl SteeringController for RacPredictive {
    fn name(&self) -> &'static str {
        "rac-predictive"
    }
    fn sample_period(&self) -> f64 {
        self.params.sample_period
    }
    fn epsilon(&self) -> f64 {
        self.params.epsilon
    }
    fn sample(&mut self, _input: &SampleInput<'_>) -> Decision {
        Decision::Driver
    }
}
