//! One integration step of the plant: RK4 ([`crate::numerics::rk4_from_k1`])
//! on the full state vector, followed by the projection onto the state bounds.

use super::model::StageSeed;
use super::{AxleForceDemand, ChassisEval, StateVector, VehicleModel, VehicleState};
use crate::numerics::rk4_from_k1;

/// One RK4 step of the vehicle with the command `delta_at(fraction of the
/// step)` \[rad] and a held axle force demand, followed by the projection
/// onto the state bounds.
pub fn rk4_vehicle(
    model: &VehicleModel,
    state: &mut VehicleState,
    dt: f64,
    demand: AxleForceDemand,
    delta_at: impl Fn(f64) -> f64,
) {
    let mut seed = StageSeed::default();
    let k1 = model
        .derivative_seeded(state, delta_at(0.0), demand, &mut seed)
        .0;
    rk4_vehicle_from_k1(model, state, dt, demand, delta_at, k1, seed);
}

/// [`rk4_vehicle`] for a state on four wheels or tipping whose chassis
/// evaluation `eval` (at this state and `demand`) the caller already has: it
/// serves as the first RK4 stage instead of solving the chassis again.
pub(crate) fn rk4_vehicle_with_eval(
    model: &VehicleModel,
    state: &mut VehicleState,
    dt: f64,
    demand: AxleForceDemand,
    eval: &ChassisEval,
    delta_at: impl Fn(f64) -> f64,
) {
    let k1 = model.derivative_with_eval(state, delta_at(0.0), eval);
    rk4_vehicle_from_k1(
        model,
        state,
        dt,
        demand,
        delta_at,
        k1,
        StageSeed::after(eval),
    );
}

/// Stages 2–4 of [`rk4_vehicle`] and the update, given the first stage `k1`
/// and what its evaluation left in `seed` ([`StageSeed`]).
#[inline]
fn rk4_vehicle_from_k1(
    model: &VehicleModel,
    state: &mut VehicleState,
    dt: f64,
    demand: AxleForceDemand,
    delta_at: impl Fn(f64) -> f64,
    k1: StateVector,
    mut seed: StageSeed,
) {
    let base = *state;
    state.x = rk4_from_k1(base.x, k1, dt, |x, frac| {
        let s = VehicleState { x: *x, ..base };
        model
            .derivative_seeded(&s, delta_at(frac), demand, &mut seed)
            .0
    });
    model.project(state);
}
