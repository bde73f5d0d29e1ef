//! The seeded adversarial suite: drives built to lift the truck's wheels, with
//! random parameter errors applied to the *plant* while controllers keep the
//! nominal model. Shared by the tests and `rollsim design --adversarial`.
//!
//! Every case is generated from `(seed, index)` alone (ChaCha8, one stream per
//! index), so a suite is reproducible and independent of how runs are spread
//! over threads. Drives (steering-wheel angles, open loop, cruise control on):
//! - [`DriveKind::RandomSteering`]: random ramps and holds up to the actuator's
//!   angle limit, at rates up to its rate limit;
//! - [`DriveKind::BangBang`]: full-rate switches between ±A at random times;
//! - [`DriveKind::Fishhook`]: steer to A (up to 270°) at 720 °/s, reverse after a
//!   random time, dwell, return;
//! - [`DriveKind::SineSweep`]: a chirp of amplitude up to 270° from ~0.2–0.5 Hz to ~0.8–1.5 Hz.
//!
//! Speeds 50–90 km/h, presets `truck` and `truck-high-cg`, relative errors
//! uniform in ±`error_box` on m2, h, J_x, c_φ, d_φ, C_α,f, C_α,r and μ0.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::control::{ControllerError, ControllerSpec, SteeringController};
use crate::driver::{ProfileDriver, SteeringProfile};
use crate::sim::{SimConfig, Simulation, Summary};
use crate::vehicle::{
    ActuatorOrder, Preset, VehicleModel, VehicleParams, VehicleState, ERROR_PARAMS,
};
use crate::world::{Course, Road};

/// Largest fishhook / sweep amplitude at the steering wheel \[deg].
pub const MAX_MANOEUVRE_DEG: f64 = 270.0;
/// Fishhook steering rate \[deg/s].
pub const FISHHOOK_RATE_DEG_S: f64 = 720.0;

/// The kind of an adversarial drive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DriveKind {
    /// Random ramps and holds up to the actuator's limits.
    RandomSteering,
    /// Full-rate switching between ±A.
    BangBang,
    /// Fishhook with random timing and amplitude.
    Fishhook,
    /// Sine sweep (chirp).
    SineSweep,
}

impl DriveKind {
    /// All kinds, in generation order.
    pub const ALL: [DriveKind; 4] = [
        DriveKind::RandomSteering,
        DriveKind::BangBang,
        DriveKind::Fishhook,
        DriveKind::SineSweep,
    ];
    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            DriveKind::RandomSteering => "random",
            DriveKind::BangBang => "bang-bang",
            DriveKind::Fishhook => "fishhook",
            DriveKind::SineSweep => "sine-sweep",
        }
    }
}

/// How a suite is generated and run.
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteConfig {
    /// Master seed.
    pub seed: u64,
    /// Relative parameter error bound of the plant (0.1 = ±10 %).
    pub error_box: f64,
    /// Length of each run \[s].
    pub duration: f64,
    /// Physics step \[s].
    pub dt: f64,
    /// Controller decisions delayed by this many samples (the controller is not told).
    pub delay_samples: u32,
    /// Lowest and highest speed \[km/h].
    pub speed_kmh: (f64, f64),
}

impl Default for SuiteConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            error_box: 0.1,
            duration: 5.0,
            dt: 2e-3,
            delay_samples: 0,
            speed_kmh: (50.0, 90.0),
        }
    }
}

/// One adversarial drive.
#[derive(Clone, Debug, PartialEq)]
pub struct AdversarialCase {
    /// Index within the suite.
    pub index: usize,
    /// Vehicle preset (nominal model).
    pub preset: Preset,
    /// Initial and cruise speed \[km/h].
    pub speed_kmh: f64,
    /// Drive kind.
    pub kind: DriveKind,
    /// Steering-wheel angle over time \[rad].
    pub profile: SteeringProfile,
    /// Relative errors of the plant, in [`ERROR_PARAMS`] order.
    pub errors: [f64; ERROR_PARAMS.len()],
    /// Run length \[s].
    pub duration: f64,
}

impl AdversarialCase {
    /// The nominal parameters (what controllers and the design know).
    pub fn nominal_params(&self) -> VehicleParams {
        self.preset.params()
    }
    /// The plant's parameters: nominal with the relative errors applied.
    pub fn plant_params(&self) -> VehicleParams {
        let mut p = self.nominal_params();
        p.apply_relative_errors(ERROR_PARAMS.iter().zip(self.errors));
        p
    }
}

/// Generates case `index` of the suite `cfg` (depends only on `cfg.seed`,
/// `cfg.error_box`, `cfg.duration`, `cfg.speed_kmh` and `index`).
pub fn generate_case(cfg: &SuiteConfig, index: usize) -> AdversarialCase {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    rng.set_stream(index as u64);
    let kind = DriveKind::ALL[index % DriveKind::ALL.len()];
    let preset = if rng.random_bool(0.5) {
        Preset::Truck
    } else {
        Preset::TruckHighCg
    };
    let (v0, v1) = cfg.speed_kmh;
    let speed_kmh = rng.random_range(v0..=v1);
    let mut errors = [0.0; ERROR_PARAMS.len()];
    for e in errors.iter_mut() {
        *e = if cfg.error_box > 0.0 {
            rng.random_range(-cfg.error_box..=cfg.error_box)
        } else {
            0.0
        };
    }
    let p = preset.params();
    let i_s = p.steering_ratio;
    let amax = p.xi_max * i_s; // steering-wheel angle at the actuator's angle limit
    let rate_max = p.xi_rate_max * i_s; // steering-wheel rate at its rate limit
    let t_end = cfg.duration;
    let t0 = rng.random_range(0.2..0.8);
    let mut pts: Vec<(f64, f64)> = vec![(0.0, 0.0), (t0, 0.0)];
    let deg = f64::to_radians;
    // Amplitudes log-uniform between a moderate and the largest angle.
    let log_uniform = |rng: &mut ChaCha8Rng, lo: f64, hi: f64| -> f64 {
        (rng.random_range(lo.ln()..=hi.ln())).exp()
    };
    let sign = |rng: &mut ChaCha8Rng| if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    match kind {
        DriveKind::RandomSteering => {
            let a_lim = log_uniform(&mut rng, deg(60.0), amax);
            let (mut t, mut a) = (t0, 0.0);
            while t < t_end {
                let target: f64 = rng.random_range(-a_lim..=a_lim);
                let rate = rng.random_range(0.2..=1.0) * rate_max;
                t += ((target - a).abs() / rate).max(1e-3);
                a = target;
                pts.push((t, a));
                t += rng.random_range(0.05..0.8);
                pts.push((t, a));
            }
        }
        DriveKind::BangBang => {
            let amp = log_uniform(&mut rng, deg(60.0), amax);
            let mut a = 0.0;
            let mut t = t0;
            let mut s = sign(&mut rng);
            while t < t_end {
                let target = s * amp;
                t += (target - a).abs() / rate_max;
                a = target;
                pts.push((t, a));
                t += rng.random_range(0.3..2.0);
                pts.push((t, a));
                s = -s;
            }
        }
        DriveKind::Fishhook => {
            let amp = rng.random_range(deg(90.0)..=deg(MAX_MANOEUVRE_DEG)) * sign(&mut rng);
            let rate = deg(FISHHOOK_RATE_DEG_S);
            let ramp = amp.abs() / rate;
            let t1 = t0 + ramp;
            let t_rev = t1 + rng.random_range(0.3..1.5);
            let t2 = t_rev + 2.0 * ramp;
            let t3 = t2 + rng.random_range(0.5..3.0);
            let t4 = t3 + ramp;
            pts.extend([(t1, amp), (t_rev, amp), (t2, -amp), (t3, -amp), (t4, 0.0)]);
        }
        DriveKind::SineSweep => {
            let amp = rng.random_range(deg(60.0)..=deg(MAX_MANOEUVRE_DEG)) * sign(&mut rng);
            let f0 = rng.random_range(0.2..0.5);
            let f1 = rng.random_range(0.8..1.5);
            let len = (t_end - t0).max(0.1);
            let n = (len / 0.01).ceil() as usize;
            for k in 1..=n {
                let tau = k as f64 * len / n as f64;
                // Linear chirp: phase = 2π (f0 τ + (f1 − f0) τ² / (2 len)).
                let phase =
                    2.0 * std::f64::consts::PI * (f0 * tau + 0.5 * (f1 - f0) * tau * tau / len);
                pts.push((t0 + tau, amp * phase.sin()));
            }
        }
    }
    pts.dedup_by(|b, a| b.0 <= a.0);
    let profile = SteeringProfile::new(pts).expect("generated profile is valid");
    AdversarialCase {
        index,
        preset,
        speed_kmh,
        kind,
        profile,
        errors,
        duration: cfg.duration,
    }
}

/// Generates cases `0..n`.
pub fn generate_suite(cfg: &SuiteConfig, n: usize) -> Vec<AdversarialCase> {
    (0..n).map(|i| generate_case(cfg, i)).collect()
}

/// The open road the drives run on (no pylons; wide enough never to leave it).
pub fn open_road() -> Course {
    Course {
        road: Road {
            length: 1e5,
            lanes: 1,
            lane_width: 4e3,
        },
        pylons: Vec::new(),
        path: Vec::new(),
    }
}

/// Builds the simulation of one case (telemetry off).
pub fn build_case(
    case: &AdversarialCase,
    choice: &ControllerSpec,
    cfg: &SuiteConfig,
) -> Result<Simulation, ControllerError> {
    build_case_with_actuator(case, choice, cfg, ActuatorOrder::Third)
}

/// [`build_case`] with a steering actuator of `order` for plant and nominal model.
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

/// Aggregate figures of a controller over a suite.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SuiteStats {
    /// Controller label.
    pub controller: String,
    /// Runs.
    pub runs: usize,
    /// Runs with at least one wheel lift.
    pub lifts: usize,
    /// Runs that rolled over.
    pub rollovers: usize,
    /// Mean override fraction.
    pub mean_override_fraction: f64,
    /// Mean of the runs' RMS override at the steering wheel \[deg].
    pub mean_rms_override_deg: f64,
    /// Largest |R| over all runs.
    pub max_abs_r: f64,
    /// Mean prediction steps per sample (predictive).
    pub mean_prediction_steps: f64,
    /// Worst prediction steps in a sample.
    pub worst_prediction_steps: u64,
    /// Indices of the runs that lifted.
    pub lifted: Vec<usize>,
}

impl SuiteStats {
    /// Aggregates `(case index, summary)` pairs (in any order; sorted by index).
    pub fn from_runs(controller: String, runs: &[(usize, Summary)]) -> Self {
        let metrics: Vec<(usize, DriveMetrics)> = runs
            .iter()
            .map(|(i, s)| (*i, DriveMetrics::of(&controller, s)))
            .collect();
        let refs: Vec<(usize, &DriveMetrics)> = metrics.iter().map(|(i, m)| (*i, m)).collect();
        Self::from_metrics(controller, &refs)
    }

    /// Aggregates `(case index, metrics)` pairs (in any order; sorted by
    /// index): the one place the suite's and the campaign's tables are summed.
    pub fn from_metrics(controller: String, runs: &[(usize, &DriveMetrics)]) -> Self {
        let mut runs: Vec<&(usize, &DriveMetrics)> = runs.iter().collect();
        runs.sort_by_key(|r| r.0);
        let n = runs.len();
        let nf = n.max(1) as f64;
        let lifted: Vec<usize> = runs
            .iter()
            .filter(|r| r.1.wheel_lift)
            .map(|r| r.0)
            .collect();
        let samples: u64 = runs.iter().map(|r| r.1.samples).sum();
        let steps: u64 = runs.iter().map(|r| r.1.prediction_steps).sum();
        Self {
            controller,
            runs: n,
            lifts: lifted.len(),
            rollovers: runs.iter().filter(|r| r.1.rolled_over).count(),
            mean_override_fraction: runs.iter().map(|r| r.1.override_fraction).sum::<f64>() / nf,
            mean_rms_override_deg: runs.iter().map(|r| r.1.rms_override_deg).sum::<f64>() / nf,
            max_abs_r: runs.iter().map(|r| r.1.max_abs_r).fold(0.0, f64::max),
            mean_prediction_steps: if samples > 0 {
                steps as f64 / samples as f64
            } else {
                0.0
            },
            worst_prediction_steps: runs
                .iter()
                .map(|r| r.1.worst_prediction_steps)
                .max()
                .unwrap_or(0),
            lifted,
        }
    }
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

/// Indices of the runs that lifted a wheel.
pub fn lifted_indices(runs: &[CaseRun]) -> Vec<usize> {
    let mut v: Vec<usize> = runs
        .iter()
        .filter(|r| r.summary.wheel_lift)
        .map(|r| r.index)
        .collect();
    v.sort_unstable();
    v
}

/// What the drives of a suite do without a controller: the two sets on
/// which a controller's authority is measured.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct OpenLoop {
    /// Drives that lift a wheel (sorted indices); the others are "benign".
    pub lifted: Vec<usize>,
    /// Drives whose |R| stays below the bound 1 − ε throughout (sorted
    /// indices): nothing needs protecting, so ideally the controller never
    /// acts. (A benign drive may spend time between 1 − ε and 1, where a
    /// controller that keeps |R| ≤ 1 − ε must act.)
    pub quiet: Vec<usize>,
}

impl OpenLoop {
    /// The sets of `runs` (made without a controller) for the bound
    /// `1 − ε` = `bound`.
    pub fn of(runs: &[CaseRun], bound: f64) -> Self {
        Self::of_summaries(
            runs.iter()
                .map(|r| (r.index, r.summary.wheel_lift, r.summary.max_abs_r)),
            bound,
        )
    }
    /// The sets from (index, wheel lift, max |R|) of each drive.
    pub fn of_summaries(drives: impl Iterator<Item = (usize, bool, f64)>, bound: f64) -> Self {
        let mut o = Self::default();
        for (i, lift, max_r) in drives {
            if lift {
                o.lifted.push(i);
            }
            if max_r < bound {
                o.quiet.push(i);
            }
        }
        o.lifted.sort_unstable();
        o.quiet.sort_unstable();
        o
    }
}

/// Mean override fraction over the runs whose index is in `set` (sorted)
/// (`inside`) or not in it, with the number of those runs (`None`: no such
/// run); `runs` are (index, override fraction).
fn override_on(
    runs: impl Iterator<Item = (usize, f64)>,
    set: &[usize],
    inside: bool,
) -> (usize, Option<f64>) {
    let sel: Vec<f64> = runs
        .filter(|r| set.binary_search(&r.0).is_ok() == inside)
        .map(|r| r.1)
        .collect();
    let n = sel.len();
    (n, (n > 0).then(|| sel.iter().sum::<f64>() / n as f64))
}

/// A controller's figures over a suite, with authority and cost.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SuiteReport {
    /// Lifts, rollovers, override (all drives), RMS override, max |R|, work.
    pub stats: SuiteStats,
    /// Drives that do not lift without a controller.
    pub benign_runs: usize,
    /// Mean override fraction on those drives (`None` when not known or none).
    pub benign_override_fraction: Option<f64>,
    /// Drives whose |R| stays below 1 − ε without a controller ([`OpenLoop::quiet`]).
    pub quiet_runs: usize,
    /// Mean override fraction on those drives (`None` when not known or none).
    pub quiet_override_fraction: Option<f64>,
    /// Mean controller sample time \[µs].
    pub mean_sample_us: f64,
    /// Longest controller sample \[µs].
    pub worst_sample_us: f64,
}

impl SuiteReport {
    /// Aggregates case runs; `open_loop` is what the same cases do without
    /// a controller ([`OpenLoop::of`] a run with [`ControllerSpec::None`]).
    pub fn from_runs(controller: String, runs: &[CaseRun], open_loop: Option<&OpenLoop>) -> Self {
        let pairs: Vec<(usize, Summary)> =
            runs.iter().map(|r| (r.index, r.summary.clone())).collect();
        let stats = SuiteStats::from_runs(controller, &pairs);
        let mut timing = SampleTiming::default();
        for r in runs {
            timing.merge(&r.timing);
        }
        let ((benign_runs, benign_override_fraction), (quiet_runs, quiet_override_fraction)) =
            match open_loop {
                Some(o) => {
                    let of = || runs.iter().map(|r| (r.index, r.summary.override_fraction));
                    (
                        override_on(of(), &o.lifted, false),
                        override_on(of(), &o.quiet, true),
                    )
                }
                None => ((0, None), (0, None)),
            };
        Self {
            stats,
            benign_runs,
            benign_override_fraction,
            quiet_runs,
            quiet_override_fraction,
            mean_sample_us: timing.mean_s() * 1e6,
            worst_sample_us: timing.worst_s * 1e6,
        }
    }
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

/// A campaign's controller: the [`ControllerSpec`] every drive runs with
/// (kind and every parameter) and its row label.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignController {
    /// The row's label ([`ControllerSpec::label`] of `spec`).
    pub label: String,
    /// The controller.
    pub spec: ControllerSpec,
}

impl CampaignController {
    /// The campaign's record of `spec`.
    pub fn of(spec: &ControllerSpec) -> Self {
        Self {
            label: spec.label(),
            spec: spec.clone(),
        }
    }

    /// Checks a record read back from a file: the parameters in range and
    /// the label the one its spec has (an edited label would relabel a row).
    pub fn validate(&self) -> Result<(), String> {
        self.spec.validate().map_err(|e| e.to_string())?;
        if self.label != self.spec.label() {
            return Err(format!(
                "label `{}` is not the controller's (`{}`)",
                self.label,
                self.spec.label()
            ));
        }
        Ok(())
    }
}

/// What defines a campaign (equal for every shard of it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignConfig {
    /// The rollsim version and git commit that ran it (set by the caller;
    /// slices of different builds do not merge).
    #[serde(default)]
    pub rollsim: String,
    /// Master seed.
    pub seed: u64,
    /// Drives (indices `0..drives`).
    pub drives: usize,
    /// Relative plant error bound (0.1 = ±10 %).
    pub error_box: f64,
    /// Length of each drive \[s].
    pub duration: f64,
    /// Physics step \[s].
    pub dt: f64,
    /// Controller decisions delayed by this many samples.
    pub delay_samples: u32,
    /// Lowest and highest speed \[km/h].
    pub speed_kmh: (f64, f64),
    /// The controllers every drive runs with; the first is `none`.
    pub controllers: Vec<CampaignController>,
}

impl CampaignConfig {
    /// The suite configuration of the drives.
    pub fn suite(&self) -> SuiteConfig {
        SuiteConfig {
            seed: self.seed,
            error_box: self.error_box,
            duration: self.duration,
            dt: self.dt,
            delay_samples: self.delay_samples,
            speed_kmh: self.speed_kmh,
        }
    }
}

/// One drive with one controller: the summary's figures (no wall-clock timing).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriveMetrics {
    /// Controller label.
    pub controller: String,
    /// A wheel lifted.
    pub wheel_lift: bool,
    /// Wheel lifts.
    pub wheel_lift_count: u32,
    /// Rolled over.
    pub rolled_over: bool,
    /// Largest |R|.
    pub max_abs_r: f64,
    /// Smallest margin 1 − |R|.
    pub min_margin: f64,
    /// Largest |φ| \[rad].
    pub max_abs_phi: f64,
    /// Largest |a_y| \[m/s²].
    pub max_abs_a_y: f64,
    /// Fraction of the time the controller overrode the driver.
    pub override_fraction: f64,
    /// Override episodes.
    pub override_episodes: u32,
    /// RMS override at the steering wheel \[deg].
    pub rms_override_deg: f64,
    /// Controller samples.
    pub samples: u64,
    /// Model prediction steps (predictive controllers).
    pub prediction_steps: u64,
    /// Most prediction steps in one sample.
    pub worst_prediction_steps: u64,
    /// Physics steps.
    pub steps: u64,
    /// Why the run ended (`completed`, `time-limit`, `rolled-over`, `diverged`, ...).
    pub end_reason: String,
}

impl DriveMetrics {
    /// The figures of a run's summary.
    pub fn of(controller: &str, s: &Summary) -> Self {
        Self {
            controller: controller.to_string(),
            wheel_lift: s.wheel_lift,
            wheel_lift_count: s.wheel_lift_count,
            rolled_over: s.rolled_over,
            max_abs_r: s.max_abs_r,
            min_margin: s.min_margin,
            max_abs_phi: s.max_abs_phi,
            max_abs_a_y: s.max_abs_a_y,
            override_fraction: s.override_fraction,
            override_episodes: s.override_episodes,
            rms_override_deg: s.rms_override_deg,
            samples: s.controller_stats.samples,
            prediction_steps: s.controller_stats.prediction_steps,
            worst_prediction_steps: s.worst_prediction_steps,
            steps: s.steps,
            end_reason: s
                .end_reason
                .and_then(|r| serde_json::to_value(r).ok())
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
        }
    }
}

impl DriveMetrics {
    /// Checks figures read back from a file: the label `label`, every
    /// number finite, |R| and the override fraction in \[0, 1], the end
    /// reason one rollsim writes.
    pub fn validate(&self, label: &str) -> Result<(), String> {
        if self.controller != label {
            return Err(format!(
                "`controller` = `{}`: expected `{label}`",
                self.controller
            ));
        }
        let unit = [
            ("max_abs_r", self.max_abs_r),
            ("override_fraction", self.override_fraction),
        ];
        for (field, v) in unit {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!(
                    "`{field}` = {}: must be in [0, 1]",
                    crate::numfmt::Short(v)
                ));
            }
        }
        let nonneg = [
            ("max_abs_phi", self.max_abs_phi),
            ("max_abs_a_y", self.max_abs_a_y),
            ("rms_override_deg", self.rms_override_deg),
        ];
        for (field, v) in nonneg {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(format!(
                    "`{field}` = {}: must be a finite number ≥ 0",
                    crate::numfmt::Short(v)
                ));
            }
        }
        if !(self.min_margin.is_finite() && self.min_margin <= 1.0) {
            return Err(format!(
                "`min_margin` = {}: must be finite and ≤ 1",
                crate::numfmt::Short(self.min_margin)
            ));
        }
        if self.wheel_lift != (self.wheel_lift_count > 0) || (self.rolled_over && !self.wheel_lift)
        {
            return Err(
                "`wheel_lift`, `wheel_lift_count` and `rolled_over` contradict each other".into(),
            );
        }
        let known = self.end_reason.is_empty()
            || serde_json::from_value::<crate::sim::EndReason>(serde_json::Value::String(
                self.end_reason.clone(),
            ))
            .is_ok();
        if !known {
            return Err(format!(
                "`end_reason` = `{}`: not a reason rollsim writes",
                self.end_reason
            ));
        }
        Ok(())
    }
}

/// One drive of a campaign: how it was generated and its runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignDrive {
    /// Index in the suite.
    pub index: usize,
    /// Drive kind.
    pub kind: DriveKind,
    /// Vehicle preset (the nominal model).
    pub preset: Preset,
    /// Initial and cruise speed \[km/h].
    pub speed_kmh: f64,
    /// The plant's relative parameter errors by name ([`ERROR_PARAMS`]).
    pub plant_errors: std::collections::BTreeMap<String, f64>,
    /// One entry per controller, in the campaign's order.
    pub runs: Vec<DriveMetrics>,
}

impl CampaignDrive {
    /// The drive of `case` with its runs (`summaries` in the controllers' order).
    pub fn of(case: &AdversarialCase, runs: Vec<DriveMetrics>) -> Self {
        Self {
            index: case.index,
            kind: case.kind,
            preset: case.preset,
            speed_kmh: case.speed_kmh,
            plant_errors: ERROR_PARAMS
                .iter()
                .zip(case.errors)
                .map(|(n, e)| (n.to_string(), e))
                .collect(),
            runs,
        }
    }
}

/// One controller's line of a campaign (no wall-clock figures, so a campaign
/// is the same file however it was run).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignRow {
    /// Controller label.
    pub controller: String,
    /// Drives run.
    pub runs: usize,
    /// Drives with a wheel lift.
    pub lifts: usize,
    /// Drives that rolled over.
    pub rollovers: usize,
    /// Mean override fraction over all drives.
    pub mean_override_fraction: f64,
    /// Drives that do not lift without a controller.
    pub benign_runs: usize,
    /// Mean override fraction on those (`None` without any).
    pub benign_override_fraction: Option<f64>,
    /// Mean RMS override at the steering wheel \[deg].
    pub mean_rms_override_deg: f64,
    /// Largest |R| over all drives.
    pub max_abs_r: f64,
    /// Mean prediction steps per sample.
    pub mean_prediction_steps: f64,
    /// Most prediction steps in a sample.
    pub worst_prediction_steps: u64,
    /// Indices of the drives that lifted.
    pub lifted: Vec<usize>,
    /// Authority ceiling on `truck` and `truck-high-cg`.
    pub ceiling: [AuthorityCeiling; 2],
}

/// A campaign's file (`campaign.json`): its definition, the table (empty in
/// a shard) and every drive's metrics with every controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Campaign {
    /// What defines it.
    pub config: CampaignConfig,
    /// One row per controller (empty in a shard: `rollsim merge` fills it).
    pub table: Vec<CampaignRow>,
    /// The drives, by index.
    pub drives: Vec<CampaignDrive>,
}

impl Campaign {
    /// A campaign of `drives` (any order; sorted by index); `complete`: with
    /// the table (aggregates over the drives, authority ceilings).
    /// `Err` where a controller of `config` cannot be built (its parameters
    /// out of range).
    pub fn new(
        config: CampaignConfig,
        mut drives: Vec<CampaignDrive>,
        complete: bool,
    ) -> Result<Self, ControllerError> {
        drives.sort_by_key(|d| d.index);
        let table = if complete {
            Self::table(&config, &drives)?
        } else {
            Vec::new()
        };
        Ok(Self {
            config,
            table,
            drives,
        })
    }

    /// Checks a campaign read back from a file (a slice to merge): the
    /// controllers valid and `none` first, every drive one of the campaign's
    /// (its kind, preset, speed and plant errors regenerated from the seed
    /// and its index must match), one run per controller under its label,
    /// and every figure possible (finite; |R|, override fraction in \[0, 1]).
    /// The message names the drive and the field.
    pub fn validate(&self) -> Result<(), String> {
        let c = &self.config;
        if c.controllers.first().map(|c| &c.spec) != Some(&ControllerSpec::None) {
            return Err("config.controllers: the first controller must be `none`".into());
        }
        for (k, ctl) in c.controllers.iter().enumerate() {
            ctl.validate()
                .map_err(|e| format!("config.controllers[{k}]: {e}"))?;
        }
        let checks = [
            ("config.dt", c.dt, c.dt > 0.0 && c.dt <= 0.01),
            (
                "config.duration",
                c.duration,
                c.duration > 0.0 && c.duration <= 600.0,
            ),
            (
                "config.error_box",
                c.error_box,
                (0.0..0.5).contains(&c.error_box),
            ),
            (
                "config.speed_kmh",
                c.speed_kmh.0,
                c.speed_kmh.0 > 0.0 && c.speed_kmh.0 <= c.speed_kmh.1 && c.speed_kmh.1 <= 200.0,
            ),
        ];
        for (field, v, ok) in checks {
            if !(ok && v.is_finite()) {
                return Err(format!(
                    "{field} = {}: not a value rollsim writes",
                    crate::numfmt::Short(v)
                ));
            }
        }
        let suite = c.suite();
        for d in &self.drives {
            let at = |field: &str| format!("drive {}: `{field}`", d.index);
            if d.index >= c.drives {
                return Err(format!(
                    "{}: the campaign has drives 0..={}",
                    at("index"),
                    c.drives.saturating_sub(1)
                ));
            }
            let want = CampaignDrive::of(&generate_case(&suite, d.index), Vec::new());
            if (want.kind, want.preset, want.speed_kmh, &want.plant_errors)
                != (d.kind, d.preset, d.speed_kmh, &d.plant_errors)
            {
                return Err(format!(
                    "{}: kind, preset, speed or plant errors are not those of drive {} of this campaign (seed {})",
                    at("index"),
                    d.index,
                    c.seed
                ));
            }
            if d.runs.len() != c.controllers.len() {
                return Err(format!(
                    "{}: {} runs for {} controllers",
                    at("runs"),
                    d.runs.len(),
                    c.controllers.len()
                ));
            }
            for (r, ctl) in d.runs.iter().zip(&c.controllers) {
                r.validate(&ctl.label)
                    .map_err(|e| format!("drive {} ({}): {e}", d.index, ctl.label))?;
            }
        }
        Ok(())
    }

    fn table(
        config: &CampaignConfig,
        drives: &[CampaignDrive],
    ) -> Result<Vec<CampaignRow>, ControllerError> {
        let open_loop_lifted: Vec<usize> = drives
            .iter()
            .filter(|d| d.runs.first().is_some_and(|r| r.wheel_lift))
            .map(|d| d.index)
            .collect();
        config
            .controllers
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let runs: Vec<(usize, &DriveMetrics)> = drives
                    .iter()
                    .filter_map(|d| d.runs.get(k).map(|r| (d.index, r)))
                    .collect();
                let (benign_runs, benign_override_fraction) = override_on(
                    runs.iter().map(|r| (r.0, r.1.override_fraction)),
                    &open_loop_lifted,
                    false,
                );
                let [truck, high_cg] =
                    [Preset::Truck, Preset::TruckHighCg].map(|p| authority_ceiling(p, &c.spec));
                let stats = SuiteStats::from_metrics(c.label.clone(), &runs);
                Ok(CampaignRow {
                    controller: stats.controller,
                    runs: stats.runs,
                    lifts: stats.lifts,
                    rollovers: stats.rollovers,
                    mean_override_fraction: stats.mean_override_fraction,
                    benign_runs,
                    benign_override_fraction,
                    mean_rms_override_deg: stats.mean_rms_override_deg,
                    max_abs_r: stats.max_abs_r,
                    mean_prediction_steps: stats.mean_prediction_steps,
                    worst_prediction_steps: stats.worst_prediction_steps,
                    lifted: stats.lifted,
                    ceiling: [truck?, high_cg?],
                })
            })
            .collect()
    }
}

/// A drive written as files: a scenario (TOML) that runs exactly the drive
/// through [`crate::scenario::Scenario`], and its steering profile (CSV of
/// `t_s,steer_deg`, the scenario's `driver.file`).
#[derive(Clone, Debug, PartialEq)]
pub struct ExportedDrive {
    /// `scenario.toml`.
    pub scenario_toml: String,
    /// `profile.csv`.
    pub profile_csv: String,
}

/// File name of an exported drive's profile (next to its scenario).
pub const EXPORTED_PROFILE: &str = "profile.csv";

/// The degrees whose `to_radians()` is exactly `rad` (the nearest such
/// float to `rad.to_degrees()`), so that a profile written in degrees reads
/// back bit for bit.
fn exact_degrees(rad: f64) -> f64 {
    let d = rad.to_degrees();
    if d.to_radians() == rad || !d.is_finite() || d == 0.0 {
        return d;
    }
    for k in 1..=64u64 {
        for bits in [d.to_bits().wrapping_add(k), d.to_bits().wrapping_sub(k)] {
            let c = f64::from_bits(bits);
            if c.signum() == d.signum() && c.to_radians() == rad {
                return c;
            }
        }
    }
    d
}

/// Drive `case` of the suite `cfg` as a scenario with controller `none`:
/// its preset as the nominal `[vehicle]`, its plant errors as `[plant]`, its
/// steering profile as `driver.file`, the suite's open road (40 lanes of
/// 100 m: the same ±2 km edges), speed, dt, delay and duration. Running it
/// gives the campaign's `none` run of the drive exactly; with `--controller
/// KIND --epsilon E`, that controller's run.
pub fn export_case(case: &AdversarialCase, cfg: &SuiteConfig) -> Result<ExportedDrive, String> {
    use crate::scenario::{
        DriverKind, DriverSection, EndSection, InitialSection, PlantSection, RoadSection,
        ScenarioFile, SimSection, VehicleSection, MAX_STEERING_WHEEL_DEG,
    };
    let road = open_road().road;
    let lane_width = 100.0;
    let file = ScenarioFile {
        name: Some(format!("adversarial-{}-{}", case.index, case.kind.name())),
        description: Some(format!(
            "Drive {} ({}) of the adversarial suite: seed {}, plant errors within ±{} %, {} s at dt {} s, exported by `rollsim design --adversarial N --export {} DIR`",
            case.index,
            case.kind.name(),
            cfg.seed,
            100.0 * cfg.error_box,
            case.duration,
            cfg.dt,
            case.index
        )),
        vehicle: VehicleSection {
            preset: Some(case.preset),
            ..VehicleSection::default()
        },
        road: RoadSection {
            length: road.length,
            lanes: (road.width() / lane_width).round() as u32,
            lane_width,
        },
        initial: InitialSection {
            speed_kmh: case.speed_kmh,
            lane: 0,
            x: 0.0,
            y: Some(0.0),
        },
        driver: DriverSection {
            kind: DriverKind::Profile,
            file: Some(EXPORTED_PROFILE.into()),
            max_angle_deg: Some(MAX_STEERING_WHEEL_DEG),
            ..DriverSection::default()
        },
        sim: SimSection {
            dt: cfg.dt,
            telemetry_every: 1,
            controller_delay_samples: cfg.delay_samples,
        },
        end: EndSection {
            t_max: case.duration,
            x_end: None,
            stop_on_wheel_lift: false,
        },
        plant: PlantSection::from_errors(ERROR_PARAMS.iter().copied().zip(case.errors)),
        ..ScenarioFile::default()
    };
    let scenario_toml = toml::to_string(&file).map_err(|e| e.to_string())?;
    let mut profile_csv = String::from("t_s,steer_deg\n");
    for &(t, a) in case.profile.points() {
        profile_csv.push_str(&format!("{t},{}\n", exact_degrees(a)));
    }
    Ok(ExportedDrive {
        scenario_toml,
        profile_csv,
    })
}
