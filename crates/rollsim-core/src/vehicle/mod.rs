//! The plant: parameters, HSRI tyres, steer-by-wire actuator, chassis
//! equations with the rollover coefficient, longitudinal inputs, the tip phase
//! and the payload aboard.
pub mod actuator;
pub mod brakes;
pub mod chassis;
pub mod contact;
pub mod integrate;
pub mod longitudinal;
pub mod model;
pub mod params;
pub mod payload;
pub mod tyre;

pub use actuator::{Actuator, ActuatorOrder};
pub use brakes::{BrakeConfig, BrakeKind, BrakeSystem};
pub use chassis::{AxleForceDemand, Chassis, ChassisEval, ChassisSeed, ChassisState};
pub use contact::ContactPhase;
pub use integrate::rk4_vehicle;
pub use longitudinal::Longitudinal;
pub use model::{idx, PhaseEvent, StageSeed, StateVector, VehicleModel, VehicleState, N_STATES};
pub use params::{param_name, ParamError, Preset, VehicleParams, ERROR_PARAMS, G, N_PARAMS};
pub use payload::{LoadPreset, Payload, PayloadError};
pub use tyre::{HsriOperatingPoint, HsriTyre};

/// One RK4 step of the plant with a held command (benchmarks and tools).
pub fn rk4_step_bench(
    model: &VehicleModel,
    state: &mut VehicleState,
    dt: f64,
    demand: AxleForceDemand,
    delta: f64,
) {
    rk4_vehicle(model, state, dt, demand, |_| delta);
}
