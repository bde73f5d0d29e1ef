//! Running a drive with a controller: the simulation of a case, its run (timed per controller sample) and the authority ceiling.

use serde::{Deserialize, Serialize};

use crate::control::{ControllerError, ControllerSpec, SteeringController};
use crate::driver::ProfileDriver;
use crate::sim::{SimConfig, Simulation, Summary};
use crate::vehicle::{ActuatorOrder, Preset, VehicleModel, VehicleState};

use super::*;

/// Builds the simulation of one case (telemetry off).
pub fn build_case(
    case: &AdversarialCase,
    choice: &ControllerSpec,
    cfg: &SuiteConfig,
) -> Result<Simulation, ControllerError> {
    build_case_with_actuator(case, choice, cfg, ActuatorOrder::Third)
}

/// [`build_case`] with a steering actuator of `order` for plant and nominal
/// model; with an unknown truck ([`SuiteConfig::truck`], validated for
/// `cfg.dt`) its sensors and estimator or told load installed ([`install_truck`]).
pub fn build_case_with_actuator(
    case: &AdversarialCase,
    choice: &ControllerSpec,
    cfg: &SuiteConfig,
    order: ActuatorOrder,
) -> Result<Simulation, ControllerError> {
    let nominal = VehicleModel::new(case.nominal_params())
        .expect("preset is valid")
        .with_actuator_order(order);
    let plant = VehicleModel::new(case.plant_params())
        .expect("errors within the box keep the plant valid")
        .with_actuator_order(order);
    let controller = choice.build(&nominal)?;
    let mut sim = Simulation::new(
        format!("adversarial-{}-{}", case.index, case.kind.name()),
        plant,
        VehicleState::new(0.0, 0.0, case.speed_kmh / 3.6),
        open_road(),
        Box::new(ProfileDriver {
            profile: case.profile.clone(),
        }),
        controller,
        SimConfig {
            dt: cfg.dt,
            t_max: case.duration,
            controller_delay_samples: cfg.delay_samples,
            ..SimConfig::default()
        },
    );
    sim.set_recording(false);
    if cfg.brakes != crate::vehicle::BrakeKind::Ideal {
        let brakes = crate::vehicle::BrakeConfig::of_kind(cfg.brakes);
        // SuiteConfig::validate refuses a delay off the dt grid; here it
        // would fall back to ideal brakes rather than panic.
        if let Ok(system) = crate::vehicle::BrakeSystem::new(brakes, cfg.dt) {
            sim.set_brakes(system);
        }
    }
    if let (Some(truck), Some(drawn)) = (&cfg.truck, &case.truck) {
        install_truck(
            &mut sim,
            truck,
            drawn,
            &nominal,
            &case.plant_params(),
            cfg.dt,
        );
    }
    Ok(sim)
}

/// Runs one case with `choice` and returns its summary.
pub fn run_case(
    case: &AdversarialCase,
    choice: &ControllerSpec,
    cfg: &SuiteConfig,
) -> Result<Summary, ControllerError> {
    let mut sim = build_case(case, choice, cfg)?;
    sim.run_to_end();
    Ok(sim.summary())
}

/// Wall-clock cost of a controller's samples (measured outside the
/// controller with [`std::time::Instant`]; results never depend on it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SampleTiming {
    /// Samples timed.
    pub samples: u64,
    /// Their total time \[s].
    pub total_s: f64,
    /// The longest one \[s].
    pub worst_s: f64,
}

impl SampleTiming {
    /// Adds another timing.
    pub fn merge(&mut self, other: &SampleTiming) {
        self.samples += other.samples;
        self.total_s += other.total_s;
        self.worst_s = self.worst_s.max(other.worst_s);
    }
    /// Mean time per sample \[s] (0 without samples).
    pub fn mean_s(&self) -> f64 {
        if self.samples > 0 {
            self.total_s / self.samples as f64
        } else {
            0.0
        }
    }
}

/// Seconds on a monotonic wall clock since its first use in this process.
pub fn wall_clock_s() -> f64 {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64()
}

/// A controller wrapped so that each [`SteeringController::sample`] is
/// timed: on the wall clock by default ([`wall_clock_s`]), or another clock
/// ([`TimedController::with_clock`], e.g. the thread's CPU time). The
/// figures accumulate in a [`SampleTiming`]; every single time can be kept
/// too ([`TimedController::keeping_every_sample`], for percentiles).
pub struct TimedController {
    inner: Box<dyn SteeringController>,
    timing: std::sync::Arc<std::sync::Mutex<SampleTiming>>,
    clock: fn() -> f64,
    every: Option<std::sync::Arc<std::sync::Mutex<Vec<f64>>>>,
}

impl TimedController {
    /// Wraps `inner`; the timing accumulates in `timing`.
    pub fn new(
        inner: Box<dyn SteeringController>,
        timing: std::sync::Arc<std::sync::Mutex<SampleTiming>>,
    ) -> Self {
        Self {
            inner,
            timing,
            clock: wall_clock_s,
            every: None,
        }
    }
    /// Times with `clock` (seconds, monotonic) instead of the wall clock.
    pub fn with_clock(mut self, clock: fn() -> f64) -> Self {
        self.clock = clock;
        self
    }
    /// Also appends every sample's time \[s] to `every`.
    pub fn keeping_every_sample(
        mut self,
        every: std::sync::Arc<std::sync::Mutex<Vec<f64>>>,
    ) -> Self {
        self.every = Some(every);
        self
    }
}

impl SteeringController for TimedController {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn sample_period(&self) -> f64 {
        self.inner.sample_period()
    }
    fn epsilon(&self) -> f64 {
        self.inner.epsilon()
    }
    fn sample(&mut self, input: &crate::control::SampleInput<'_>) -> crate::control::Decision {
        let t0 = (self.clock)();
        let d = self.inner.sample(input);
        let e = ((self.clock)() - t0).max(0.0);
        if let Ok(mut tm) = self.timing.lock() {
            tm.samples += 1;
            tm.total_s += e;
            tm.worst_s = tm.worst_s.max(e);
        }
        if let Some(Ok(mut v)) = self.every.as_ref().map(|v| v.lock()) {
            v.push(e);
        }
        d
    }
    fn stats(&self) -> crate::control::ControllerStats {
        self.inner.stats()
    }
    fn brake_request(&self) -> crate::control::BrakeRequest {
        self.inner.brake_request()
    }
    fn steers(&self) -> bool {
        self.inner.steers()
    }
    fn use_brakes(&mut self, config: &crate::vehicle::BrakeConfig) {
        self.inner.use_brakes(config);
    }
}

/// One case run: its index, summary and the controller's sample timing.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseRun {
    /// Case index.
    pub index: usize,
    /// The run's summary.
    pub summary: Summary,
    /// Controller sample timing (empty without a controller).
    pub timing: SampleTiming,
}

/// Runs one case with `choice`, timing each controller sample.
pub fn run_case_timed(
    case: &AdversarialCase,
    choice: &ControllerSpec,
    cfg: &SuiteConfig,
) -> Result<CaseRun, ControllerError> {
    run_case_timed_with_actuator(case, choice, cfg, ActuatorOrder::Third)
}

/// [`run_case_timed`] with a steering actuator of `order` for plant and nominal model.
pub fn run_case_timed_with_actuator(
    case: &AdversarialCase,
    choice: &ControllerSpec,
    cfg: &SuiteConfig,
    order: ActuatorOrder,
) -> Result<CaseRun, ControllerError> {
    let mut sim = build_case_with_actuator(case, choice, cfg, order)?;
    let timing = std::sync::Arc::new(std::sync::Mutex::new(SampleTiming::default()));
    sim.wrap_controller(|inner| Box::new(TimedController::new(inner, timing.clone())));
    sim.run_to_end();
    let timing = timing.lock().map(|t| *t).unwrap_or_default();
    Ok(CaseRun {
        index: case.index,
        summary: sim.summary(),
        timing,
    })
}

/// The authority ceiling of a controller: the highest |R| the driver
/// reaches in a slow ramp steer on the nominal truck before the first
/// override (the setup of `scenarios/ramp_steer.toml`: 80 km/h, 6 °/s at the
/// steering wheel from 0.5 s, up to 400°, until lift-off or 60 s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AuthorityCeiling {
    /// Highest |R| before the first override (or over the whole run without one).
    pub max_abs_r: f64,
    /// Time of the first override \[s] (`None`: never overrode).
    pub first_override_t: Option<f64>,
    /// The wheels lifted before any override.
    pub lifted: bool,
}

/// Measures the [`AuthorityCeiling`] of `choice` on the nominal `preset`.
pub fn authority_ceiling(
    preset: Preset,
    choice: &ControllerSpec,
) -> Result<AuthorityCeiling, ControllerError> {
    authority_ceiling_with_actuator(preset, choice, ActuatorOrder::Third)
}

/// [`authority_ceiling`] with a steering actuator of `order`.
pub fn authority_ceiling_with_actuator(
    preset: Preset,
    choice: &ControllerSpec,
    order: ActuatorOrder,
) -> Result<AuthorityCeiling, ControllerError> {
    use crate::driver::{OpenLoopManoeuvre, RampSteer};
    use crate::sim::SteeringMode;
    let model = VehicleModel::new(preset.params())
        .expect("preset is valid")
        .with_actuator_order(order);
    let controller = choice.build(&model)?;
    let mut sim = Simulation::new(
        format!("authority-ceiling-{}", choice.label()),
        model,
        VehicleState::new(0.0, 0.0, 80.0 / 3.6),
        open_road(),
        Box::new(OpenLoopManoeuvre::Ramp(RampSteer {
            start: 0.5,
            rate: 6f64.to_radians(),
            max_angle: 400f64.to_radians(),
        })),
        controller,
        SimConfig {
            dt: 1e-3,
            t_max: 60.0,
            stop_on_wheel_lift: true,
            ..SimConfig::default()
        },
    );
    sim.set_recording(false);
    let mut max_abs_r = 0.0f64;
    while !sim.is_finished() {
        let snap = sim.snapshot();
        if snap.mode == SteeringMode::Override {
            return Ok(AuthorityCeiling {
                max_abs_r,
                first_override_t: Some(snap.t),
                lifted: false,
            });
        }
        max_abs_r = max_abs_r.max(snap.rollover_coefficient.abs());
        sim.step();
    }
    let s = sim.summary();
    Ok(AuthorityCeiling {
        max_abs_r: max_abs_r.max(s.max_abs_r),
        first_override_t: None,
        lifted: s.wheel_lift,
    })
}
