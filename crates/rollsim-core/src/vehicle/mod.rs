//! The plant: parameters, HSRI tyres, steer-by-wire actuator, chassis
//! equations with the rollover coefficient, longitudinal inputs and the tip phase.
pub mod actuator;
pub mod chassis;
pub mod longitudinal;
pub mod model;
pub mod params;
pub mod tyre;

pub use actuator::Actuator;
pub use chassis::{AxleForceDemand, Chassis, ChassisEval, ChassisState};
pub use model::{idx, PhaseEvent, StateVector, VehicleModel, VehicleState, N_STATES};
pub use params::{ParamError, Preset, VehicleParams, G};
pub use tyre::HsriTyre;
