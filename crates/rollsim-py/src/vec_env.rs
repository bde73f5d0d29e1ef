//! The native vector environment behind `rollsim.gym.RolloverAvoidanceVector`:
//! N simulations stepped one controller sample at a time in Rust threads,
//! the GIL released, with batched observations, rewards and flags.
//!
//! Each environment is what `rollsim.gym.RolloverAvoidance` builds (the same
//! `build_with`, the agent in the controller slot) and computes the same
//! observation, reward and end flags from the same snapshot, so an episode
//! is identical, bit for bit, to the single environment's with the same
//! drive and actions (tests/test_vector_env.py). Python keeps the episode
//! RNGs and autoreset bookkeeping (which drive each reset picks); this module
//! builds, steps and observes.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rollsim_core::control::{
    BrakeRequest, ControllerStats, Decision, SampleInput, SteeringController,
};
use rollsim_core::sim::Simulation;
use rollsim_core::vehicle::{idx, ContactPhase, VehicleParams};

use crate::controller::brake_share_request;
use crate::scenario::PyScenario;
use crate::sim::build_with;

/// Entries of one observation (`rollsim.gym.OBSERVATION_NAMES`, and
/// `SENSOR_OBSERVATION_NAMES`: the `sensors.csv` channels without its two times).
pub const OBS_LEN: usize = 10;
const _: () = assert!(rollsim_core::sense::SENSOR_COLUMNS.len() == OBS_LEN + 2);

/// "No override" in an [`AgentController`]'s command cell (actions are finite).
const NO_COMMAND: u64 = f64::NAN.to_bits();

/// The agent in the controller slot: every sample it overrides the driver
/// with the command the environment stored, or passes the driver's, and
/// asks for the brake share stored (`action_type="steer+brake"`; 0 otherwise).
/// Like the single environment's Python `_AgentController` through
/// [`crate::controller::PyController`]: named `agent`, ε unknown (NaN), one
/// sample counted per call, the brake request by [`brake_share_request`].
struct AgentController {
    sample_period: f64,
    command: Arc<AtomicU64>,
    /// Brake demand share \[1] (f64 bits), as the action gave it.
    brake: Arc<AtomicU64>,
    request: BrakeRequest,
    stats: ControllerStats,
}

impl SteeringController for AgentController {
    fn name(&self) -> &'static str {
        "agent"
    }
    fn sample_period(&self) -> f64 {
        self.sample_period
    }
    fn epsilon(&self) -> f64 {
        f64::NAN
    }
    fn sample(&mut self, _input: &SampleInput<'_>) -> Decision {
        self.stats.samples += 1;
        self.request = brake_share_request(f64::from_bits(self.brake.load(Ordering::Relaxed)));
        let c = f64::from_bits(self.command.load(Ordering::Relaxed));
        if c.is_nan() {
            Decision::Driver
        } else {
            Decision::Override(c)
        }
    }
    fn stats(&self) -> ControllerStats {
        self.stats
    }
    fn brake_request(&self) -> BrakeRequest {
        self.request
    }
}

/// What one environment step produced.
#[derive(Clone, Copy, Default)]
struct Outcome {
    obs: [f64; OBS_LEN],
    reward: f64,
    terminated: bool,
    truncated: bool,
    lifted: bool,
    t: f64,
    delta_cmd: f64,
    delta_drv: f64,
    /// Brake demand share of the step's action after clipping \[1] (0
    /// without `steer+brake`).
    brake: f64,
}

/// What an action is (`action_type`).
#[derive(Clone, Copy, PartialEq, Eq)]
enum ActionType {
    /// `[angle]`: the road-wheel command as a fraction of ξ1,max.
    Angle,
    /// `[flag, angle]`: flag > 0 overrides with angle · ξ1,max.
    Override,
    /// `[angle, brake]`: the command as `Angle`, and the brake demand share.
    SteerBrake,
}

impl ActionType {
    fn parse(s: &str) -> PyResult<Self> {
        match s {
            "angle" => Ok(Self::Angle),
            "override" => Ok(Self::Override),
            "steer+brake" => Ok(Self::SteerBrake),
            _ => Err(PyValueError::new_err(format!(
                "action_type={s:?}: allowed are 'angle', 'override' and 'steer+brake'"
            ))),
        }
    }
    /// Entries of one action.
    fn len(self) -> usize {
        match self {
            Self::Angle => 1,
            Self::Override | Self::SteerBrake => 2,
        }
    }
}

/// How actions become commands and steps become rewards (the single
/// environment's arguments).
#[derive(Clone, Copy)]
struct Rules {
    /// ξ1,max \[rad]: the command of action angle 1.
    angle_max: f64,
    action_type: ActionType,
    /// |δ_cmd − δ_drv| \[rad] at which the authority reward reaches 0.
    authority_scale: f64,
    lift_penalty: f64,
    /// Subtracted per step times the brake demand share (`steer+brake`).
    brake_penalty: f64,
    terminate_on_lift: bool,
    /// Observe the measurements (`observation="sensors"`) instead of the state.
    sensors: bool,
}

/// One environment: its simulation, the agent's command cell, its last outcome.
struct Env {
    sim: Option<Simulation>,
    command: Arc<AtomicU64>,
    brake: Arc<AtomicU64>,
    steps_per_sample: u64,
    out: Outcome,
}

impl Env {
    fn observe(&mut self, sensors: bool) {
        let Some(sim) = &self.sim else { return };
        self.out.t = sim.time();
        if sensors {
            // The measured channels (`sensors.csv` without its two times);
            // zeros before the first measurement arrives.
            self.out.obs = [0.0; OBS_LEN];
            if let Some(m) = sim.last_measurement() {
                for (o, v) in self.out.obs.iter_mut().zip(m.values().into_iter().skip(2)) {
                    *o = v;
                }
            }
            return;
        }
        let st = sim.state();
        let s = sim.snapshot();
        let x = &st.x;
        self.out.obs = [
            x[idx::V],
            x[idx::BETA],
            x[idx::R],
            x[idx::PHI],
            x[idx::PHI_DOT],
            x[idx::XI1],
            x[idx::XI2],
            x[idx::XI3],
            s.rollover_coefficient,
            s.delta_drv,
        ];
    }

    /// One controller sample with `action` (already checked finite).
    fn step(&mut self, action: &[f64], rules: &Rules) {
        let Some(sim) = &mut self.sim else { return };
        let command = match rules.action_type {
            ActionType::Override => {
                (action[0] > 0.0).then(|| action[1].clamp(-1.0, 1.0) * rules.angle_max)
            }
            ActionType::Angle | ActionType::SteerBrake => {
                Some(action[0].clamp(-1.0, 1.0) * rules.angle_max)
            }
        };
        let brake = match rules.action_type {
            ActionType::SteerBrake => action[1],
            ActionType::Angle | ActionType::Override => 0.0,
        };
        self.command
            .store(command.map_or(NO_COMMAND, f64::to_bits), Ordering::Relaxed);
        self.brake.store(brake.to_bits(), Ordering::Relaxed);
        let brake = brake_share_request(brake).brake;
        let was_on_wheels = sim.state().phase == ContactPhase::FourWheel;
        for _ in 0..self.steps_per_sample {
            sim.step();
        }
        let s = sim.snapshot();
        let lifted = was_on_wheels && sim.state().phase != ContactPhase::FourWheel;
        let deviation = (s.delta_cmd - s.delta_drv).abs();
        let mut reward = 1.0 - (deviation / rules.authority_scale).min(1.0);
        if lifted {
            reward -= rules.lift_penalty;
        }
        if rules.action_type == ActionType::SteerBrake {
            reward -= rules.brake_penalty * brake;
        }
        let terminated = s.rolled_over || (lifted && rules.terminate_on_lift);
        let truncated = sim.is_finished() && !terminated;
        self.out.reward = reward;
        self.out.terminated = terminated;
        self.out.truncated = truncated;
        self.out.lifted = lifted;
        self.out.delta_cmd = s.delta_cmd;
        self.out.delta_drv = s.delta_drv;
        self.out.brake = brake;
        self.observe(rules.sensors);
    }
}

/// A job for a worker: step its environments with these actions.
struct Job {
    actions: Arc<Vec<f64>>,
    /// Whether each environment steps (false: it was reset this call).
    stepping: Arc<Vec<bool>>,
}

/// A persistent worker thread owning a share of the environments' stepping.
struct Worker {
    jobs: Option<mpsc::Sender<Job>>,
    done: Mutex<mpsc::Receiver<()>>,
    handle: Option<JoinHandle<()>>,
}

/// The environments in chunks (one per thread, the caller's thread taking
/// the first) and the workers of the other chunks.
struct Pool {
    chunks: Vec<Arc<Mutex<Vec<Env>>>>,
    workers: Vec<Worker>,
    /// First environment index of each chunk.
    starts: Vec<usize>,
    action_len: usize,
}

fn step_chunk(envs: &mut [Env], start: usize, job: &Job, action_len: usize, rules: &Rules) {
    for (k, env) in envs.iter_mut().enumerate() {
        let i = start + k;
        if job.stepping[i] {
            env.step(&job.actions[i * action_len..(i + 1) * action_len], rules);
        }
    }
}

impl Pool {
    fn new(envs: Vec<Env>, threads: usize, action_len: usize, rules: Rules) -> Self {
        let n = envs.len();
        let threads = threads.clamp(1, n.max(1));
        let mut chunks = Vec::with_capacity(threads);
        let mut starts = Vec::with_capacity(threads);
        let mut it = envs.into_iter();
        let mut start = 0;
        for c in 0..threads {
            let size = n / threads + usize::from(c < n % threads);
            chunks.push(Arc::new(Mutex::new(
                it.by_ref().take(size).collect::<Vec<Env>>(),
            )));
            starts.push(start);
            start += size;
        }
        let workers = (1..threads)
            .map(|c| {
                let (jobs, rx) = mpsc::channel::<Job>();
                let (tx_done, done) = mpsc::channel();
                let chunk = chunks[c].clone();
                let start = starts[c];
                let handle = std::thread::Builder::new()
                    .name(format!("rollsim-vec-{c}"))
                    .spawn(move || {
                        while let Ok(job) = rx.recv() {
                            if let Ok(mut envs) = chunk.lock() {
                                step_chunk(&mut envs, start, &job, action_len, &rules);
                            }
                            if tx_done.send(()).is_err() {
                                break;
                            }
                        }
                    })
                    .expect("spawn a vector-environment worker");
                Worker {
                    jobs: Some(jobs),
                    done: Mutex::new(done),
                    handle: Some(handle),
                }
            })
            .collect();
        Self {
            chunks,
            workers,
            starts,
            action_len,
        }
    }

    /// Runs `f` on every environment with its index (on the caller's thread).
    fn for_each(&self, mut f: impl FnMut(usize, &mut Env)) -> PyResult<()> {
        for (c, chunk) in self.chunks.iter().enumerate() {
            let mut envs = chunk
                .lock()
                .map_err(|_| PyRuntimeError::new_err("a vector-environment worker panicked"))?;
            for (k, env) in envs.iter_mut().enumerate() {
                f(self.starts[c] + k, env);
            }
        }
        Ok(())
    }

    /// Steps every environment marked in `stepping`, in parallel.
    fn step(&self, actions: Vec<f64>, stepping: Vec<bool>, rules: &Rules) -> PyResult<()> {
        let job = Job {
            actions: Arc::new(actions),
            stepping: Arc::new(stepping),
        };
        for w in &self.workers {
            let sent = w.jobs.as_ref().map(|tx| {
                tx.send(Job {
                    actions: job.actions.clone(),
                    stepping: job.stepping.clone(),
                })
            });
            if !matches!(sent, Some(Ok(()))) {
                return Err(PyRuntimeError::new_err(
                    "a vector-environment worker stopped",
                ));
            }
        }
        {
            let mut envs = self.chunks[0]
                .lock()
                .map_err(|_| PyRuntimeError::new_err("a vector-environment worker panicked"))?;
            step_chunk(&mut envs, 0, &job, self.action_len, rules);
        }
        for w in &self.workers {
            let done = w.done.lock().map(|rx| rx.recv().is_ok()).unwrap_or(false);
            if !done {
                return Err(PyRuntimeError::new_err(
                    "a vector-environment worker panicked",
                ));
            }
        }
        Ok(())
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        for w in &mut self.workers {
            w.jobs.take();
            if let Some(h) = w.handle.take() {
                let _ = h.join();
            }
        }
    }
}

/// The Rust half of `rollsim.gym.RolloverAvoidanceVector` (not for direct use).
#[pyclass(name = "_VectorCore", module = "rollsim")]
pub struct PyVectorCore {
    drives: Vec<(PyScenario, VehicleParams)>,
    sample_period: f64,
    rules: Rules,
    pool: Pool,
    num_envs: usize,
}

impl PyVectorCore {
    fn build(&self, py: Python<'_>, env: &mut Env, drive: usize) -> PyResult<()> {
        let (sc, plant) = self.drives.get(drive).ok_or_else(|| {
            PyValueError::new_err(format!(
                "drive {drive}: there are {} drives",
                self.drives.len()
            ))
        })?;
        env.command.store(NO_COMMAND, Ordering::Relaxed);
        env.brake.store(0.0f64.to_bits(), Ordering::Relaxed);
        let agent = AgentController {
            sample_period: self.sample_period,
            command: env.command.clone(),
            brake: env.brake.clone(),
            request: BrakeRequest::NONE,
            stats: ControllerStats::default(),
        };
        let mut sim = build_with(py, sc, Some(Box::new(agent)), plant.clone())?;
        sim.set_recording(false);
        let dt = sim.dt();
        env.steps_per_sample = ((self.sample_period / dt).round() as u64).max(1);
        env.sim = Some(sim);
        env.out = Outcome::default();
        env.observe(self.rules.sensors);
        Ok(())
    }

    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let n = self.num_envs;
        let mut obs = Vec::with_capacity(n * OBS_LEN);
        let mut reward = vec![0.0; n];
        let mut term = vec![false; n];
        let mut trunc = vec![false; n];
        let mut lifted = vec![false; n];
        let mut t = vec![0.0; n];
        let mut dcmd = vec![0.0; n];
        let mut ddrv = vec![0.0; n];
        let mut brake = vec![0.0; n];
        let mut rows: Vec<[f64; OBS_LEN]> = vec![[0.0; OBS_LEN]; n];
        self.pool.for_each(|i, env| {
            rows[i] = env.out.obs;
            reward[i] = env.out.reward;
            term[i] = env.out.terminated;
            trunc[i] = env.out.truncated;
            lifted[i] = env.out.lifted;
            t[i] = env.out.t;
            dcmd[i] = env.out.delta_cmd;
            ddrv[i] = env.out.delta_drv;
            brake[i] = env.out.brake;
        })?;
        for r in &rows {
            obs.extend_from_slice(r);
        }
        let obs = numpy::ndarray::Array2::from_shape_vec((n, OBS_LEN), obs)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let obs: Bound<'py, PyArray2<f64>> = obs.into_pyarray(py);
        let f = |v: Vec<f64>| -> Bound<'py, PyArray1<f64>> { v.into_pyarray(py) };
        let b = |v: Vec<bool>| -> Bound<'py, PyArray1<bool>> { v.into_pyarray(py) };
        pyo3::types::PyTuple::new(
            py,
            [
                obs.into_any(),
                f(reward).into_any(),
                b(term).into_any(),
                b(trunc).into_any(),
                f(t).into_any(),
                f(dcmd).into_any(),
                f(ddrv).into_any(),
                b(lifted).into_any(),
                f(brake).into_any(),
            ],
        )
    }
}

#[pymethods]
impl PyVectorCore {
    /// `num_envs` environments over `drives` (`(Scenario, plant parameters)`
    /// are resolved here, once), stepped on `threads` threads.
    /// `sample_period` [s], `angle_max` (ξ1,max) [rad], `action_type`
    /// (`"angle"`, `"override"`, `"steer+brake"`), `authority_scale` [rad],
    /// `lift_penalty` and `brake_penalty` (≥ 0, per step times the brake
    /// share) as the single environment's.
    #[new]
    #[pyo3(signature = (drives, num_envs, *, sample_period, angle_max, action_type, authority_scale, lift_penalty, terminate_on_lift, threads, sensors = false, brake_penalty = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        drives: Vec<PyRef<'_, PyScenario>>,
        num_envs: usize,
        sample_period: f64,
        angle_max: f64,
        action_type: &str,
        authority_scale: f64,
        lift_penalty: f64,
        terminate_on_lift: bool,
        threads: usize,
        sensors: bool,
        brake_penalty: f64,
    ) -> PyResult<Self> {
        let action_type = ActionType::parse(action_type)?;
        if !(brake_penalty.is_finite() && brake_penalty >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "brake_penalty={brake_penalty}: must be a finite number ≥ 0"
            )));
        }
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        if drives.is_empty() {
            return Err(PyValueError::new_err("no drives"));
        }
        if !(sample_period > 0.0 && sample_period <= 0.1) {
            return Err(PyValueError::new_err(format!(
                "sample_period {sample_period}: must be in (0, 0.1] s"
            )));
        }
        let drives = drives
            .into_iter()
            .map(|sc| {
                let plant = sc.default_plant(py)?;
                Ok((sc.clone(), plant))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let rules = Rules {
            angle_max,
            action_type,
            authority_scale,
            lift_penalty,
            brake_penalty,
            terminate_on_lift,
            sensors,
        };
        let envs = (0..num_envs)
            .map(|_| Env {
                sim: None,
                command: Arc::new(AtomicU64::new(NO_COMMAND)),
                brake: Arc::new(AtomicU64::new(0.0f64.to_bits())),
                steps_per_sample: 1,
                out: Outcome::default(),
            })
            .collect();
        let action_len = action_type.len();
        Ok(Self {
            drives,
            sample_period,
            rules,
            pool: Pool::new(envs, threads, action_len, rules),
            num_envs,
        })
    }

    /// Starts a new episode on drive `drives[k]` in every environment
    /// `envs[k]`, then returns the outputs of all (see `step`).
    fn reset<'py>(
        &self,
        py: Python<'py>,
        envs: Vec<usize>,
        drives: Vec<usize>,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        if envs.len() != drives.len() {
            return Err(PyValueError::new_err("envs and drives differ in length"));
        }
        for (&e, &d) in envs.iter().zip(&drives) {
            if e >= self.num_envs {
                return Err(PyValueError::new_err(format!(
                    "env {e}: there are {} environments",
                    self.num_envs
                )));
            }
            let mut res = Ok(());
            self.pool.for_each(|i, env| {
                if i == e && res.is_ok() {
                    res = self.build(py, env, d);
                }
            })?;
            res?;
        }
        self.outputs(py)
    }

    /// One controller sample of every environment: those with `reset[i] ≥ 0`
    /// start a new episode on that drive instead (Gymnasium's next-step
    /// autoreset; reward 0, not done), the others apply `actions[i]`
    /// (shape (num_envs, 1) or (num_envs, 2), as the single environment's)
    /// in parallel with the GIL released. Returns `(obs, reward,
    /// terminated, truncated, t, delta_cmd, delta_drv, lifted, brake)` as
    /// arrays (`brake`: the brake demand share after clipping, 0 without
    /// `steer+brake`).
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        reset: Vec<i64>,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let n = self.num_envs;
        let a = actions.as_array();
        let action_len = self.rules.action_type.len();
        if a.shape() != [n, action_len] || reset.len() != n {
            return Err(PyValueError::new_err(format!(
                "actions must have shape ({n}, {action_len}) and reset {n} entries, got {:?} and {}",
                a.shape(),
                reset.len()
            )));
        }
        if a.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err("actions must be finite"));
        }
        let flat: Vec<f64> = a.iter().copied().collect();
        let mut stepping = vec![true; n];
        let mut res = Ok(());
        self.pool.for_each(|i, env| {
            if reset[i] >= 0 && res.is_ok() {
                stepping[i] = false;
                res = self.build(py, env, reset[i] as usize);
            } else if env.sim.is_none() && res.is_ok() {
                res = Err(PyRuntimeError::new_err("call reset() before step()"));
            }
        })?;
        res?;
        let (pool, rules) = (&self.pool, self.rules);
        py.detach(move || pool.step(flat, stepping, &rules))?;
        self.outputs(py)
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Physics steps per environment step of environment `i` (after a reset).
    fn steps_per_sample(&self, i: usize) -> PyResult<u64> {
        let mut k = None;
        self.pool.for_each(|j, env| {
            if j == i {
                k = Some(env.steps_per_sample);
            }
        })?;
        k.ok_or_else(|| PyValueError::new_err(format!("env {i}: out of range")))
    }
}
