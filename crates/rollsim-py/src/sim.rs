//! Simulations and runs: `Simulation` steps the core, `run`/`run_many` run
//! scenarios to their end with the GIL released, `Run` holds the results.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use numpy::IntoPyArray;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyString};
use rollsim_core::control::{ControllerKind, ControllerSpec, SteeringController};
use rollsim_core::driver::{DriverCommand, ProfileDriver};
use rollsim_core::estimate::{EstimateRecord, ESTIMATOR_COLUMNS};
use rollsim_core::experiments::adversarial::{generate_suite, open_road, run_case, SuiteConfig};
use rollsim_core::experiments::run_folder::{self, Provenance, SummaryFile};
use rollsim_core::sense::{Measurement, SensorGeometry, SENSOR_COLUMNS};
use rollsim_core::sim::{write_csv, Simulation, TelemetryRow, TELEMETRY_HEADER};
use rollsim_core::vehicle::{VehicleParams, VehicleState};

use crate::controller::{ErrorSlot, PyController};
use crate::errors::scenario_error;
use crate::scenario::{scenario_arg, PyScenario};
use crate::state::{apply_params, model_from, phase_name, PyState, PyVehicleModel};

/// A built simulation with the error slot of its Python controller.
pub struct Built {
    sim: Simulation,
    errors: Option<Arc<ErrorSlot>>,
}

/// The plant argument: `None` (the scenario's, with a drive's errors), a
/// dict of parameters by name over the nominal ones, or a `VehicleModel`.
fn plant_arg(
    py: Python<'_>,
    sc: &PyScenario,
    plant: Option<&Bound<'_, PyAny>>,
) -> PyResult<VehicleParams> {
    match plant {
        None => sc.default_plant(py),
        Some(p) if p.is_none() => sc.default_plant(py),
        Some(p) => {
            if let Ok(m) = p.cast::<PyVehicleModel>() {
                return Ok(m.get().model.params().clone());
            }
            if let Ok(d) = p.cast::<PyDict>() {
                let mut params = sc.nominal_params(py)?;
                apply_params(&mut params, d)?;
                return Ok(params);
            }
            Err(PyTypeError::new_err(
                "plant must be None, a dict of vehicle parameters or a rollsim.VehicleModel",
            ))
        }
    }
}

/// Builds `sc` through the core's scenario builder (controllers from the
/// core's factory), with `plant` parameters and optionally a Python controller
/// in place of the scenario's.
pub fn build(
    py: Python<'_>,
    sc: &PyScenario,
    controller: Option<&Bound<'_, PyAny>>,
    plant: Option<&Bound<'_, PyAny>>,
    sample_period: Option<f64>,
) -> PyResult<Built> {
    let controller = controller.filter(|c| !c.is_none());
    // A kind or a `[controller]` table: the core's factory builds it.
    let by_name =
        controller.filter(|c| c.is_instance_of::<PyString>() || c.is_instance_of::<PyDict>());
    if let Some(c) = by_name {
        let section = if c.is_instance_of::<PyString>() {
            let d = PyDict::new(py);
            d.set_item("kind", c)?;
            d.into_any()
        } else {
            c.clone()
        };
        let sc = sc.with_set(py, "controller", &section)?;
        return build(py, &sc, None, plant, sample_period);
    }
    let plant = plant_arg(py, sc, plant)?;
    let errors = controller.map(|_| Arc::new(ErrorSlot::default()));
    let custom = match (controller, &errors) {
        (Some(c), Some(slot)) => Some(Box::new(PyController::new(c, sample_period, slot.clone())?)
            as Box<dyn SteeringController>),
        _ => None,
    };
    let sim = build_with(py, sc, custom, plant)?;
    Ok(Built { sim, errors })
}

/// Builds `sc` on the `plant` parameters, with `custom` in the controller
/// slot in place of the scenario's controller if given (a Python controller,
/// or the vector environment's agent). The one place a Python simulation is
/// built from a scenario or a drive of the adversarial suite.
pub fn build_with(
    py: Python<'_>,
    sc: &PyScenario,
    custom: Option<Box<dyn SteeringController>>,
    plant: VehicleParams,
) -> PyResult<Simulation> {
    let sim = if let Some(drive) = &sc.drive {
        // The drive's open-loop profile on the open road, as the core's
        // `adversarial::build_case` builds it, with the scenario's vehicle
        // as nominal model and its controller from the core's factory.
        let nominal = model_from(sc.nominal_params(py)?)?;
        let plant = model_from(plant)?;
        let controller = match custom {
            Some(c) => Some(c),
            None => sc
                .inner
                .controller(&nominal)
                .map_err(|e| scenario_error(py, &e))?,
        };
        let mut config = sc.inner.sim_config();
        if sc.inner.file().end.x_end.is_none() {
            config.x_end = f64::INFINITY;
        }
        let geometry = SensorGeometry {
            track: plant.params().track,
            l_f: plant.params().l_f,
        };
        let mut sim = Simulation::new(
            sc.inner.name(),
            plant,
            VehicleState::new(0.0, 0.0, sc.inner.initial_speed()),
            open_road(),
            Box::new(ProfileDriver {
                profile: drive.case.profile.clone(),
            }),
            controller,
            config,
        );
        // The drive's `[sensors]` and `[estimator]`, as the core's builder installs them.
        let err = |e: rollsim_core::scenario::ScenarioError| scenario_error(py, &e);
        if let Some(sensors) = sc.inner.sensor_model(geometry).map_err(err)? {
            sim.set_sensors(sensors);
        }
        if let Some(ekf) = sc.inner.estimator(&nominal).map_err(err)? {
            sim.set_estimator(ekf);
        }
        sim
    } else if let Some(c) = custom {
        // The core's builder, with a placeholder controller slot that the
        // custom controller then takes (the scenario's own controller, if
        // any, is dropped).
        let base = if sc.inner.file().controller.name() == "none" {
            let d = PyDict::new(py);
            d.set_item("kind", "rac-discrete")?;
            sc.with_set(py, "controller", &d)?
        } else {
            sc.clone()
        };
        let mut sim = base
            .inner
            .build_with_plant(plant)
            .map_err(|e| scenario_error(py, &e))?;
        let mut c = Some(c);
        sim.wrap_controller(|_| c.take().expect("wrapped once"));
        sim
    } else {
        sc.inner
            .build_with_plant(plant)
            .map_err(|e| scenario_error(py, &e))?
    };
    Ok(sim)
}

/// `sc` with the `sensors` and `estimator` arguments applied, in the core's
/// order (sensors, then estimator, before any other override): a kind
/// (`"ideal"`/`"imu"`, `"oracle"`/`"ekf"`: the CLI's `--sensors` and
/// `--estimator`, i.e. `sensors.kind`, `estimator.kind`) or a dict (the whole
/// `[sensors]` / `[estimator]` table). `None` leaves the scenario's.
pub fn with_sensing(
    py: Python<'_>,
    sc: PyScenario,
    sensors: Option<&Bound<'_, PyAny>>,
    estimator: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyScenario> {
    let mut sc = sc;
    for (section, arg) in [("sensors", sensors), ("estimator", estimator)] {
        let Some(v) = arg.filter(|v| !v.is_none()) else {
            continue;
        };
        sc = if v.is_instance_of::<PyString>() {
            sc.with_set(py, &format!("{section}.kind"), v)?
        } else if v.is_instance_of::<PyDict>() {
            sc.with_set(py, section, v)?
        } else {
            return Err(PyTypeError::new_err(format!(
                "{section} must be a kind (a str) or a dict of [{section}] keys"
            )));
        };
    }
    Ok(sc)
}

/// Steps `sim` `steps` times (until its end for `None`), with `command`
/// (driver's road-wheel angle, rad) in place of the scenario's driver if
/// given; the GIL is released. Stops early when the Python controller
/// raised, and re-raises it. Returns the wall time [s].
fn advance(
    py: Python<'_>,
    sim: &mut Simulation,
    errors: &Option<Arc<ErrorSlot>>,
    steps: Option<u64>,
    command: Option<f64>,
) -> PyResult<f64> {
    let i_s = sim.model().params().steering_ratio;
    let start = Instant::now();
    py.detach(|| {
        let mut n = 0u64;
        loop {
            match steps {
                Some(k) if n >= k => break,
                None if sim.is_finished() => break,
                _ => {}
            }
            match command {
                Some(d) => sim.step_with(DriverCommand::steer(d * i_s)),
                None => sim.step(),
            }
            n += 1;
            if errors.as_ref().is_some_and(|e| e.raised()) {
                break;
            }
        }
    });
    let wall = start.elapsed().as_secs_f64();
    if let Some(e) = errors.as_ref().and_then(|e| e.take()) {
        return Err(e);
    }
    Ok(wall)
}

/// The results of a run: telemetry, summary (as `summary.json`) and the course.
#[pyclass(name = "Run", module = "rollsim", frozen)]
pub struct PyRun {
    rows: Vec<TelemetryRow>,
    /// The sensor samples (`[sensors] kind = "imu"`; empty otherwise).
    sensors: Vec<Measurement>,
    /// The estimator's records (`[estimator] kind = "ekf"`; empty otherwise).
    estimates: Vec<EstimateRecord>,
    summary: rollsim_core::sim::Summary,
    course: rollsim_core::world::Course,
    /// Where the numbers came from, where a scenario describes the run
    /// (not with a Python controller or a plant given in Python).
    provenance: Option<Provenance>,
}

impl PyRun {
    fn from_sim(sim: &Simulation, wall: f64) -> PyResult<Self> {
        let mut summary = sim.summary();
        summary.wall_time_s = wall;
        Ok(Self {
            rows: sim.telemetry().to_vec(),
            sensors: sim.sensor_log().to_vec(),
            estimates: sim.estimate_log().to_vec(),
            summary,
            course: sim.course().clone(),
            provenance: None,
        })
    }

    /// This run with the provenance of running `sc` as it is.
    fn described_by(mut self, sc: &PyScenario) -> PyResult<Self> {
        if sc.drive.is_none() {
            self.provenance = Some(
                Provenance::of(&sc.inner, Vec::new())
                    .map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
            );
        }
        Ok(self)
    }

    fn summary_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.summary)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }
}

/// Telemetry rows as a dict of numpy arrays, one per CSV column (`mode` as uint8).
fn telemetry_dict<'py>(py: Python<'py>, rows: &[TelemetryRow]) -> PyResult<Bound<'py, PyDict>> {
    let names: Vec<&str> = TELEMETRY_HEADER.split(',').collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(rows.len()); names.len() - 1];
    let mut mode = Vec::with_capacity(rows.len());
    for r in rows {
        let v = r.values();
        for (c, x) in cols.iter_mut().zip(v.iter()) {
            c.push(*x);
        }
        mode.push(r.mode.as_index());
    }
    let d = PyDict::new(py);
    for (name, c) in names.iter().zip(cols) {
        d.set_item(name, c.into_pyarray(py))?;
    }
    d.set_item(names[names.len() - 1], mode.into_pyarray(py))?;
    Ok(d)
}

fn json_loads<'py>(py: Python<'py>, s: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (s,))
}

fn csv_bytes(rows: &[TelemetryRow]) -> PyResult<Vec<u8>> {
    let mut buf = Vec::with_capacity(rows.len() * 300 + 256);
    write_csv(&mut buf, rows).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(buf)
}

#[pymethods]
impl PyRun {
    /// Telemetry as a dict of numpy arrays, one per `telemetry.csv` column
    /// (SI units, radians; `mode` uint8, 0 driver / 1 override). A new dict per access.
    #[getter]
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        telemetry_dict(py, &self.rows)
    }
    /// The sensor samples as a dict of numpy arrays, one per `sensors.csv`
    /// column (SI units, radians; one row per delivered sample), where the
    /// scenario has `[sensors] kind = "imu"`; empty arrays otherwise.
    #[getter]
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut cols: Vec<Vec<f64>> =
            vec![Vec::with_capacity(self.sensors.len()); SENSOR_COLUMNS.len()];
        for m in &self.sensors {
            for (c, x) in cols.iter_mut().zip(m.values()) {
                c.push(x);
            }
        }
        let d = PyDict::new(py);
        for (col, c) in SENSOR_COLUMNS.iter().zip(cols) {
            d.set_item(col.name, c.into_pyarray(py))?;
        }
        Ok(d)
    }
    /// The estimates as a dict of numpy arrays, one per `estimator.csv`
    /// column (`est_*`, `sigma_*`, `nis`; one row per processed
    /// measurement), where the scenario has `[estimator] kind = "ekf"`;
    /// empty arrays otherwise.
    #[getter]
    fn estimator<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut cols: Vec<Vec<f64>> =
            vec![Vec::with_capacity(self.estimates.len()); ESTIMATOR_COLUMNS.len()];
        for e in &self.estimates {
            for (c, x) in cols.iter_mut().zip(e.row.values()) {
                c.push(x);
            }
        }
        let d = PyDict::new(py);
        for (col, c) in ESTIMATOR_COLUMNS.iter().zip(cols) {
            d.set_item(col.name, c.into_pyarray(py))?;
        }
        Ok(d)
    }
    /// The summary as a dict, equal to the CLI's `summary.json` (but `wall_time_s`,
    /// the wall time of the simulation here).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.summary_json()?)
    }
    /// `summary.json` as the CLI writes it.
    #[pyo3(name = "summary_json")]
    fn py_summary_json(&self) -> PyResult<String> {
        self.summary_json()
    }
    /// The course (road, pylons, reference path) as a dict, as `scene.json`.
    #[getter]
    fn course<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.course)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        json_loads(py, &text)
    }
    /// `telemetry.csv` as the CLI writes it (bytes, byte for byte).
    fn telemetry_csv<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &csv_bytes(&self.rows)?))
    }
    /// Writes `telemetry.csv`, `summary.json` and `scene.json` (and
    /// `sensors.csv` where the run has sensors, `estimator.csv` where it
    /// has an estimator) into `out` (created if
    /// missing) as `rollsim run` does, all or nothing. The
    /// summary has its `provenance` (the resolved scenario, plant, version,
    /// commit, dt) where a scenario describes the run: `rollsim run
    /// --from-summary` reruns it. With a Python controller or plant it is the
    /// bare summary (no scenario reproduces a Python callable).
    fn write(&self, out: PathBuf) -> PyResult<()> {
        let err = |e: rollsim_core::experiments::run_folder::RunFolderError| {
            PyRuntimeError::new_err(e.to_string())
        };
        match &self.provenance {
            Some(p) => {
                let file = SummaryFile::new(&self.summary, p.clone()).map_err(err)?;
                run_folder::write_recorded(
                    &out,
                    &self.rows,
                    &self.sensors,
                    &self.estimates,
                    &self.course,
                    &file,
                )
                .map_err(err)
            }
            None => run_folder::write_recorded(
                &out,
                &self.rows,
                &self.sensors,
                &self.estimates,
                &self.course,
                &self.summary,
            )
            .map_err(err),
        }
    }
    /// The telemetry as a `pandas.DataFrame` (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err(
                "Run.to_pandas() needs pandas: pip install pandas",
            )
        })?;
        pd.call_method1("DataFrame", (telemetry_dict(py, &self.rows)?,))
    }
    /// Number of telemetry rows.
    fn __len__(&self) -> usize {
        self.rows.len()
    }
    fn __repr__(&self) -> String {
        format!("Run(rows={})", self.rows.len())
    }
}

/// A simulation stepped from Python: plant, driver, controller and course of a scenario.
///
/// `controller`: `None` keeps the scenario's controller; a kind
/// (`"rac-discrete"`) or a `[controller]` table as a dict
/// (`{"kind": "rac-discrete", "epsilon": 0.2}`) replaces it through the core's
/// controller factory (validated like the file); a callable
/// `controller(state, delta_drv) -> float | None` replaces it and is called
/// every sample period (its `sample_period` attribute or argument, default
/// 0.01 s) with the measured `State` and the driver's road-wheel command [rad];
/// a float overrides the driver with that road-wheel angle [rad] until the
/// next sample, `None` leaves the driver in charge. A tuple
/// `(angle_or_None, brake)` steers the same way and brakes: `brake` is the
/// controller's brake demand, a share of a full application (clipped to
/// [0, 1], finite), held until the next sample, combined with the driver's
/// pedal by select-high and applied through the scenario's `[brakes]`; while
/// it is > 0 the drive is fully derated (telemetry `brake_rac`, `derate` = 1).
/// A plain float or `None` does not brake. Optional attributes `name`
/// and `epsilon` appear in the summary. An exception in the callable, or a
/// return value of any other kind (or a NaN/inf angle or brake), stops the
/// stepping and is raised from `step`/`run_to_end`.
///
/// `plant`: `None` (the scenario's vehicle; a drive's plant errors), a dict of
/// parameters by name over the nominal ones, or a `VehicleModel`; the driver
/// and controller keep the scenario's nominal model.
#[pyclass(name = "Simulation", module = "rollsim")]
pub struct PySimulation {
    sim: Mutex<Simulation>,
    errors: Option<Arc<ErrorSlot>>,
    #[cfg(feature = "render")]
    renderer: Mutex<Option<rollsim_render::OffscreenRenderer>>,
}

impl PySimulation {
    fn with<T>(&self, f: impl FnOnce(&mut Simulation) -> PyResult<T>) -> PyResult<T> {
        let mut g = self.sim.try_lock().map_err(|_| {
            PyRuntimeError::new_err(
                "the simulation is stepping (a controller cannot use the Simulation it runs in)",
            )
        })?;
        f(&mut g)
    }
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (scenario, controller = None, plant = None, *, sample_period = None, record = true, sensors = None, estimator = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        controller: Option<&Bound<'_, PyAny>>,
        plant: Option<&Bound<'_, PyAny>>,
        sample_period: Option<f64>,
        record: bool,
        sensors: Option<&Bound<'_, PyAny>>,
        estimator: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let sc = with_sensing(py, scenario_arg(py, scenario)?, sensors, estimator)?;
        let mut b = build(py, &sc, controller, plant, sample_period)?;
        b.sim.set_recording(record);
        Ok(Self {
            sim: Mutex::new(b.sim),
            errors: b.errors,
            #[cfg(feature = "render")]
            renderer: Mutex::new(None),
        })
    }
    /// Advances `steps` physics steps (default 1). `command`: the driver's
    /// road-wheel angle [rad] in place of the scenario's driver (cruise
    /// control holds the speed); `None` lets the scenario's driver steer.
    /// Returns whether the run has ended.
    #[pyo3(signature = (command = None, steps = 1))]
    fn step(&self, py: Python<'_>, command: Option<f64>, steps: u64) -> PyResult<bool> {
        if let Some(c) = command {
            if !c.is_finite() {
                return Err(PyValueError::new_err(
                    "command must be a finite angle [rad]",
                ));
            }
        }
        self.with(|sim| {
            advance(py, sim, &self.errors, Some(steps), command)?;
            Ok(sim.is_finished())
        })
    }
    /// Runs to the end of the scenario (GIL released) and returns the `Run`.
    fn run_to_end(&self, py: Python<'_>) -> PyResult<PyRun> {
        self.with(|sim| {
            let wall = advance(py, sim, &self.errors, None, None)?;
            PyRun::from_sim(sim, wall)
        })
    }
    /// The results so far as a `Run`.
    fn result(&self) -> PyResult<PyRun> {
        self.with(|sim| PyRun::from_sim(sim, 0.0))
    }
    /// The plant state now.
    #[getter]
    fn state(&self) -> PyResult<PyState> {
        self.with(|sim| {
            Ok(PyState {
                state: *sim.state(),
                demand: Default::default(),
                t: sim.time(),
            })
        })
    }
    /// The rollover coefficient R of the last step (paper eq. 3, clamped to ±1).
    #[getter]
    fn rollover_coefficient(&self) -> PyResult<f64> {
        self.with(|sim| Ok(sim.snapshot().rollover_coefficient))
    }
    /// Simulation time [s].
    #[getter]
    fn time(&self) -> PyResult<f64> {
        self.with(|sim| Ok(sim.time()))
    }
    /// Physics step [s].
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        self.with(|sim| Ok(sim.dt()))
    }
    /// Steps taken.
    #[getter]
    fn steps(&self) -> PyResult<u64> {
        self.with(|sim| Ok(sim.steps()))
    }
    /// Whether the run reached an end condition.
    #[getter]
    fn finished(&self) -> PyResult<bool> {
        self.with(|sim| Ok(sim.is_finished()))
    }
    /// Physics steps per controller sample (1 without a controller).
    #[getter]
    fn steps_per_sample(&self) -> PyResult<u64> {
        self.with(|sim| {
            let dt = sim.dt();
            let mut period = None;
            sim.wrap_controller(|c| {
                period = Some(c.sample_period());
                c
            });
            Ok(period
                .map(|p| ((p / dt).round() as u64).max(1))
                .unwrap_or(1))
        })
    }
    /// The latest measurement that reached the ECU as a dict of the
    /// `sensors.csv` columns (`[sensors] kind = "imu"`), recording on or off;
    /// `None` before the first one arrives or without sensors.
    #[getter]
    fn measurement<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let m = self.with(|sim| Ok(sim.last_measurement().copied()))?;
        let Some(m) = m else { return Ok(None) };
        let d = PyDict::new(py);
        for (col, x) in SENSOR_COLUMNS.iter().zip(m.values()) {
            d.set_item(col.name, x)?;
        }
        Ok(Some(d))
    }
    /// The state of the last step as a dict (the renderer's `Snapshot`:
    /// pose, rates, R, steering angles, mode, events so far).
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.with(|sim| Ok(sim.snapshot()))?;
        let d = PyDict::new(py);
        d.set_item("t", s.t)?;
        d.set_item("x", s.x)?;
        d.set_item("y", s.y)?;
        d.set_item("psi", s.psi)?;
        d.set_item("v", s.v)?;
        d.set_item("beta", s.beta)?;
        d.set_item("r", s.r)?;
        d.set_item("phi", s.phi)?;
        d.set_item("phi_dot", s.phi_dot)?;
        d.set_item("a_y", s.a_y)?;
        d.set_item("a_x", s.a_x)?;
        d.set_item("rollover_coefficient", s.rollover_coefficient)?;
        d.set_item("tip_angle", s.tip_angle)?;
        d.set_item("phase", phase_name(s.phase))?;
        d.set_item("steering_wheel_driver", s.steering_wheel_driver)?;
        d.set_item("steering_wheel_command", s.steering_wheel_command)?;
        d.set_item("delta_drv", s.delta_drv)?;
        d.set_item("delta_cmd", s.delta_cmd)?;
        d.set_item("delta_wheel", s.delta_wheel)?;
        d.set_item("throttle", s.throttle)?;
        d.set_item("brake", s.brake)?;
        d.set_item("brake_rac", s.brake_rac)?;
        d.set_item("brake_force_front", s.brake_force_front)?;
        d.set_item("brake_force_rear", s.brake_force_rear)?;
        d.set_item("derate", s.derate)?;
        d.set_item("mode", s.mode.as_index())?;
        d.set_item("controller_active", s.controller_active)?;
        d.set_item("epsilon", s.epsilon)?;
        d.set_item("pylons_hit", s.pylons_hit)?;
        d.set_item("wheel_lift", s.wheel_lift)?;
        d.set_item("rolled_over", s.rolled_over)?;
        d.set_item("left_road", s.left_road)?;
        d.set_item("finished", s.finished)?;
        Ok(d)
    }
    /// The summary so far as a dict (as `summary.json`, `wall_time_s` 0).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.with(|sim| {
            serde_json::to_string(&sim.summary())
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))
        })?;
        json_loads(py, &s)
    }
    /// Telemetry so far as a dict of numpy arrays.
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rows = self.with(|sim| Ok(sim.telemetry().to_vec()))?;
        telemetry_dict(py, &rows)
    }
    /// The plant model (may differ from the nominal one).
    #[getter]
    fn plant_model(&self) -> PyResult<PyVehicleModel> {
        self.with(|sim| {
            Ok(PyVehicleModel {
                model: sim.model().clone(),
            })
        })
    }
    /// Turns the controller on or off (RAC on/off).
    fn set_controller_enabled(&self, on: bool) -> PyResult<()> {
        self.with(|sim| {
            sim.set_controller_enabled(on);
            Ok(())
        })
    }
    /// The current state drawn by the off-screen renderer as an
    /// (height, width, 3) uint8 array (needs a build with the `render`
    /// feature, `rollsim.HAS_RENDER`). `camera`: `"chase"` or `"driver"`.
    /// The renderer (adapter, device) is created at the first call and kept;
    /// a new size makes a new one.
    #[pyo3(signature = (width = 640, height = 360, camera = "chase"))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
        camera: &str,
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        #[cfg(feature = "render")]
        {
            let kind: rollsim_render::CameraKind = camera.parse().map_err(PyValueError::new_err)?;
            let (scene, snap) = self.with(|sim| Ok((sim.scene_info(), sim.snapshot())))?;
            let mut guard = self
                .renderer
                .lock()
                .map_err(|_| PyRuntimeError::new_err("renderer poisoned"))?;
            let slot: &mut Option<rollsim_render::OffscreenRenderer> = &mut guard;
            let img = py.detach(|| -> Result<_, rollsim_render::RenderError> {
                if slot.as_ref().map(|r| r.size()) != Some([width, height]) {
                    *slot = Some(rollsim_render::OffscreenRenderer::new(width, height)?);
                }
                let r = slot.as_mut().expect("renderer just made");
                r.render_png(&scene, &snap, kind)
            });
            let img = img.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            let (w, h) = (img.width() as usize, img.height() as usize);
            let rgb: Vec<u8> = img
                .into_raw()
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect();
            let arr = numpy::ndarray::Array3::from_shape_vec((h, w, 3), rgb)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            Ok(numpy::IntoPyArray::into_pyarray(arr, py))
        }
        #[cfg(not(feature = "render"))]
        {
            let _ = (py, width, height, camera);
            Err(pyo3::exceptions::PyNotImplementedError::new_err(
                "this build of rollsim has no off-screen renderer (rollsim.HAS_RENDER is False): \
                 it was built with --no-default-features; the default build renders \
                 (`maturin develop --release` in crates/rollsim-py)",
            ))
        }
    }
    fn __repr__(&self) -> String {
        match self.sim.try_lock() {
            Ok(s) => format!("Simulation(t={:.3}, steps={})", s.time(), s.steps()),
            Err(_) => "Simulation(<stepping>)".into(),
        }
    }
}

/// Runs `scenario` (a `Scenario` or a path) to its end and returns the `Run`.
///
/// `overrides` set scenario keys, `__` separating the parts of a dotted key:
/// `run("scenarios/pylon_course.toml", vehicle__h=2.0, controller__kind="rac-discrete")`.
/// `controller` and `plant` as for `Simulation`. The GIL is released while
/// the core simulates (a Python controller takes it for its calls only).
#[pyfunction]
#[pyo3(signature = (scenario, *, controller = None, plant = None, sample_period = None, sensors = None, estimator = None, **overrides))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    controller: Option<&Bound<'_, PyAny>>,
    plant: Option<&Bound<'_, PyAny>>,
    sample_period: Option<f64>,
    sensors: Option<&Bound<'_, PyAny>>,
    estimator: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRun> {
    let sc = with_sensing(py, scenario_arg(py, scenario)?, sensors, estimator)?
        .with_overrides(py, overrides)?;
    let described = controller.is_none() && plant.is_none() && sample_period.is_none();
    let Built { mut sim, errors } = build(py, &sc, controller, plant, sample_period)?;
    let wall = advance(py, &mut sim, &errors, None, None)?;
    let run = PyRun::from_sim(&sim, wall)?;
    if described {
        run.described_by(&sc)
    } else {
        Ok(run)
    }
}

/// Runs many scenarios in parallel in Rust (`workers` threads, default: the
/// CPU count) with the same `overrides`, returning their `Run`s in order.
/// Every scenario is built before any runs, so a bad one raises at once.
#[pyfunction]
#[pyo3(signature = (scenarios, *, workers = None, plant = None, **overrides))]
pub fn run_many(
    py: Python<'_>,
    scenarios: &Bound<'_, PyAny>,
    workers: Option<usize>,
    plant: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<PyRun>> {
    let mut sims = Vec::new();
    let mut scenarios_run = Vec::new();
    for obj in scenarios.try_iter()? {
        let sc = scenario_arg(py, &obj?)?.with_overrides(py, overrides)?;
        sims.push(Mutex::new((build(py, &sc, None, plant, None)?.sim, 0.0)));
        scenarios_run.push(sc);
    }
    let n = sims.len();
    let workers = workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |w| w.get()))
        .clamp(1, n.max(1));
    let next = AtomicUsize::new(0);
    py.detach(|| {
        std::thread::scope(|s| {
            for _ in 0..workers {
                s.spawn(|| loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n {
                        break;
                    }
                    let mut g = sims[i].lock().unwrap_or_else(|p| p.into_inner());
                    let start = Instant::now();
                    g.0.run_to_end();
                    g.1 = start.elapsed().as_secs_f64();
                });
            }
        })
    });
    sims.into_iter()
        .zip(&scenarios_run)
        .map(|(m, sc)| {
            let (sim, wall) = m.into_inner().unwrap_or_else(|p| p.into_inner());
            let run = PyRun::from_sim(&sim, wall)?;
            if plant.is_none() {
                run.described_by(sc)
            } else {
                Ok(run)
            }
        })
        .collect()
}

fn suite_config(
    seed: u64,
    error_box: f64,
    duration: f64,
    dt: f64,
    delay_samples: u32,
) -> SuiteConfig {
    SuiteConfig {
        seed,
        error_box,
        duration,
        dt,
        delay_samples,
        ..SuiteConfig::default()
    }
}

/// The first `n` drives of the seeded adversarial suite (the one `rollsim
/// design --adversarial` and the core's tests run) as `Scenario`s: random
/// steering, bang-bang, fishhooks and sine sweeps at 50–90 km/h on both
/// presets, with plant parameter errors uniform in ±`error_box`. They have no
/// controller: set one (`scenario.set("controller.kind", "rac-discrete")`) or pass a callable.
#[pyfunction]
#[pyo3(signature = (n, seed = 1, *, error_box = 0.1, duration = 5.0, dt = 0.002, delay_samples = 0))]
pub fn adversarial_suite(
    py: Python<'_>,
    n: usize,
    seed: u64,
    error_box: f64,
    duration: f64,
    dt: f64,
    delay_samples: u32,
) -> PyResult<Vec<PyScenario>> {
    if !(0.0..0.5).contains(&error_box) {
        return Err(PyValueError::new_err("error_box must be in [0, 0.5)"));
    }
    let cfg = suite_config(seed, error_box, duration, dt, delay_samples);
    generate_suite(&cfg, n)
        .into_iter()
        .map(|case| PyScenario::from_drive(py, case, cfg.clone()))
        .collect()
}

/// Reference for the tests: the core's own `adversarial::run_case` of drives
/// `0..n` with `rac-discrete` at `epsilon` (state hand-back), or without a
/// controller for `epsilon = None`; summaries as dicts.
#[pyfunction]
#[pyo3(signature = (n, seed = 1, epsilon = None))]
pub fn _reference_adversarial<'py>(
    py: Python<'py>,
    n: usize,
    seed: u64,
    epsilon: Option<f64>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let cfg = SuiteConfig {
        seed,
        ..SuiteConfig::default()
    };
    let choice = match epsilon {
        Some(epsilon) => ControllerSpec::with_epsilon(ControllerKind::RacDiscrete, epsilon),
        None => ControllerSpec::None,
    };
    let cases = generate_suite(&cfg, n);
    let jsons: Vec<String> = py
        .detach(|| {
            cases
                .iter()
                .map(|c| {
                    run_case(c, &choice, &cfg)
                        .map(|s| serde_json::to_string(&s).unwrap_or_default())
                        .map_err(|e| e.to_string())
                })
                .collect::<Result<Vec<String>, String>>()
        })
        .map_err(PyValueError::new_err)?;
    jsons.iter().map(|s| json_loads(py, s)).collect()
}
