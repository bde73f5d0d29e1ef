//! The vehicle state as Python sees it, and the nominal model's R and δ^inv.

use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rollsim_core::control::invariance_angle;
use rollsim_core::sim::ContactPhase;
use rollsim_core::vehicle::{
    idx, AxleForceDemand, Preset, VehicleModel, VehicleParams, VehicleState,
};

/// The plant state at one instant (SI units, radians), immutable.
///
/// A controller callable receives one every sample, with the longitudinal
/// axle force demand of that instant (`demand_front`, `demand_rear` [N]); a
/// state read from `Simulation.state` has a zero demand.
#[pyclass(name = "State", module = "rollsim", frozen)]
#[derive(Clone, Copy)]
pub struct PyState {
    /// The core's state.
    pub state: VehicleState,
    /// Axle force demand of the instant.
    pub demand: AxleForceDemand,
    /// Time [s].
    pub t: f64,
}

#[pymethods]
impl PyState {
    /// Position along the road X [m].
    #[getter]
    fn x(&self) -> f64 {
        self.state.x[idx::X]
    }
    /// Lateral position Y [m] (0 = road centre line, left positive).
    #[getter]
    fn y(&self) -> f64 {
        self.state.x[idx::Y]
    }
    /// Heading ψ [rad].
    #[getter]
    fn psi(&self) -> f64 {
        self.state.x[idx::PSI]
    }
    /// Speed v [m/s].
    #[getter]
    fn v(&self) -> f64 {
        self.state.x[idx::V]
    }
    /// Side-slip angle β [rad].
    #[getter]
    fn beta(&self) -> f64 {
        self.state.x[idx::BETA]
    }
    /// Yaw rate r [rad/s].
    #[getter]
    fn r(&self) -> f64 {
        self.state.x[idx::R]
    }
    /// Roll angle φ [rad] (> 0: load rolled to the right, left turn).
    #[getter]
    fn phi(&self) -> f64 {
        self.state.x[idx::PHI]
    }
    /// Roll rate φ̇ [rad/s].
    #[getter]
    fn phi_dot(&self) -> f64 {
        self.state.x[idx::PHI_DOT]
    }
    /// Actual road-wheel angle ξ1 [rad].
    #[getter]
    fn delta_wheel(&self) -> f64 {
        self.state.x[idx::XI1]
    }
    /// Road-wheel rate ξ2 [rad/s].
    #[getter]
    fn xi2(&self) -> f64 {
        self.state.x[idx::XI2]
    }
    /// Road-wheel acceleration ξ3 [rad/s²].
    #[getter]
    fn xi3(&self) -> f64 {
        self.state.x[idx::XI3]
    }
    /// Tip angle θ ≥ 0 about the outer contact line [rad].
    #[getter]
    fn theta(&self) -> f64 {
        self.state.x[idx::THETA]
    }
    /// Tip rate θ̇ [rad/s].
    #[getter]
    fn theta_dot(&self) -> f64 {
        self.state.x[idx::THETA_DOT]
    }
    /// Time [s].
    #[getter]
    fn t(&self) -> f64 {
        self.t
    }
    /// Contact phase: `"four-wheel"`, `"tipping"` or `"rolled-over"`.
    #[getter]
    fn phase(&self) -> &'static str {
        phase_name(self.state.phase)
    }
    /// Side of the tip: +1 about the right wheels (R = +1), −1 about the left, 0 on four wheels.
    #[getter]
    fn tip_side(&self) -> f64 {
        self.state.tip_side
    }
    /// Front axle force demand [N] (positive drives, negative brakes).
    #[getter]
    fn demand_front(&self) -> f64 {
        self.demand.front
    }
    /// Rear axle force demand [N].
    #[getter]
    fn demand_rear(&self) -> f64 {
        self.demand.rear
    }
    /// The 13 continuous states as a float64 array, in the order
    /// x, y, psi, v, beta, r, phi, phi_dot, xi1, xi2, xi3, theta, theta_dot.
    fn as_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.state.x.as_slice().to_vec().into_pyarray(py)
    }
    fn __repr__(&self) -> String {
        let x = &self.state.x;
        format!(
            "State(t={:.3}, x={:.2}, y={:.3}, v={:.2}, phi={:.4}, delta_wheel={:.4}, phase='{}')",
            self.t,
            x[idx::X],
            x[idx::Y],
            x[idx::V],
            x[idx::PHI],
            x[idx::XI1],
            phase_name(self.state.phase)
        )
    }
}

/// The scenario name of a contact phase.
pub fn phase_name(p: ContactPhase) -> &'static str {
    match p {
        ContactPhase::FourWheel => "four-wheel",
        ContactPhase::Tipping => "tipping",
        ContactPhase::RolledOver => "rolled-over",
    }
}

/// A vehicle model (parameters, chassis, actuator): evaluates the rollover
/// coefficient R(q_x, δ) (paper eq. 3) and the invariance angle δ^inv (eq. 13)
/// exactly as the built-in controllers do.
#[pyclass(name = "VehicleModel", module = "rollsim", frozen)]
#[derive(Clone)]
pub struct PyVehicleModel {
    /// The core's model.
    pub model: VehicleModel,
}

/// Parameters of `preset` with `overrides` (scenario names, SI units).
pub fn params_from(preset: &str, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<VehicleParams> {
    let preset = Preset::from_name(preset).ok_or_else(|| {
        let names: Vec<&str> = Preset::ALL.iter().map(|p| p.0).collect();
        PyValueError::new_err(format!(
            "unknown preset `{preset}`: allowed are {}",
            names.join(", ")
        ))
    })?;
    let mut p = preset.params();
    if let Some(d) = overrides {
        apply_params(&mut p, d)?;
    }
    Ok(p)
}

/// Sets parameters by scenario name; unknown names are a `ValueError`.
pub fn apply_params(p: &mut VehicleParams, d: &Bound<'_, PyDict>) -> PyResult<()> {
    for (k, v) in d.iter() {
        let name: String = k.extract()?;
        let value: f64 = v.extract()?;
        match p.field_mut(&name) {
            Some(slot) => *slot = value,
            None => {
                return Err(PyValueError::new_err(format!(
                    "unknown vehicle parameter `{name}`: allowed are {}",
                    VehicleParams::FIELDS.join(", ")
                )))
            }
        }
    }
    Ok(())
}

/// A model from parameters, with the core's validation as a `ValueError`.
pub fn model_from(p: VehicleParams) -> PyResult<VehicleModel> {
    VehicleModel::new(p).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The parameters as a dict (scenario names → SI values).
pub fn params_dict<'py>(py: Python<'py>, p: &VehicleParams) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let mut copy = p.clone();
    for name in VehicleParams::FIELDS {
        if let Some(v) = copy.field_mut(name) {
            d.set_item(name, *v)?;
        }
    }
    Ok(d)
}

#[pymethods]
impl PyVehicleModel {
    /// `VehicleModel(preset="truck", **params)`: a preset (`"truck"`,
    /// `"truck-high-cg"`) with parameters overridden by name (SI units).
    #[new]
    #[pyo3(signature = (preset = "truck", **params))]
    fn new(preset: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(Self {
            model: model_from(params_from(preset, params)?)?,
        })
    }
    /// The parameters as a dict (scenario names → SI values).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_dict(py, self.model.params())
    }
    /// Road-wheel angle limit ξ1,max [rad].
    #[getter]
    fn angle_max(&self) -> f64 {
        self.model.actuator().angle_max
    }
    /// Steering ratio i_s (steering-wheel angle / road-wheel angle).
    #[getter]
    fn steering_ratio(&self) -> f64 {
        self.model.params().steering_ratio
    }
    /// R(q_x, δ) of paper eq. (3) for the chassis part of `state` at road-wheel
    /// angle `delta` [rad] with the state's axle force demand. Not clamped.
    fn rollover_coefficient(&self, state: &PyState, delta: f64) -> f64 {
        self.model
            .rollover_coefficient_with(&state.state.chassis(), delta, state.demand)
    }
    /// The invariance angle of eq. (13) [rad]: the road-wheel angle with
    /// R(q_x, δ) = `target_r`, searched from `delta_drv` towards the angle
    /// that unloads the front tyres (the built-in `rac-discrete`'s calculation
    /// unit); where no root exists, the admissible angle minimising |R|.
    fn invariance_angle(&self, state: &PyState, target_r: f64, delta_drv: f64) -> f64 {
        self.invariance(state, target_r, delta_drv).angle
    }
    /// Like `invariance_angle`, as a dict: `angle`, `root_found`, `r`, `evaluations`.
    fn invariance_angle_info<'py>(
        &self,
        py: Python<'py>,
        state: &PyState,
        target_r: f64,
        delta_drv: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let inv = self.invariance(state, target_r, delta_drv);
        let d = PyDict::new(py);
        d.set_item("angle", inv.angle)?;
        d.set_item("root_found", inv.root_found)?;
        d.set_item("r", inv.r)?;
        d.set_item("evaluations", inv.evaluations)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let p = self.model.params();
        format!("VehicleModel(h={}, m2={}, track={})", p.h, p.m2, p.track)
    }
}

impl PyVehicleModel {
    fn invariance(
        &self,
        state: &PyState,
        target_r: f64,
        delta_drv: f64,
    ) -> rollsim_core::control::InvarianceAngle {
        invariance_angle(
            &self.model,
            &state.state.chassis(),
            state.demand,
            target_r,
            delta_drv,
        )
    }
}
