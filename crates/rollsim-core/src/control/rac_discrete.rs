//! The paper's discrete-time RAC (Theorem 2, eqs. 11–16). Placeholder until implemented.
use super::{Decision, RacDiscreteParams, SampleInput, SteeringController};
use crate::vehicle::VehicleModel;

/// The paper's discrete-time rollover avoidance controller.
pub struct RacDiscrete {
    params: RacDiscreteParams,
    #[allow(dead_code)]
    model: VehicleModel,
    epsilon: f64,
}

impl RacDiscrete {
    /// Builds the controller with the nominal model; `epsilon` is the resolved ε.
    pub fn new(params: RacDiscreteParams, model: VehicleModel, epsilon: f64) -> Self {
        Self {
            params,
            model,
            epsilon,
        }
    }
}

impl SteeringController for RacDiscrete {
    fn name(&self) -> &'static str {
        "rac-discrete"
    }
    fn sample_period(&self) -> f64 {
        self.params.sample_period
    }
    fn epsilon(&self) -> f64 {
        self.epsilon
    }
    fn sample(&mut self, _input: &SampleInput<'_>) -> Decision {
        Decision::Driver
    }
}
