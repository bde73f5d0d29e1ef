//! The physics thread: steps the scenario's plant and controller at the fixed
//! step, paced to wall time, with the latest driver command; publishes the
//! snapshot; records the command stream so a run can be replayed bit-exactly.

use std::sync::atomic::Ordering;
use std::sync::mpsc::{Receiver, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rollsim_core::driver::CommandStream;
use rollsim_core::scenario::Scenario;
use rollsim_core::sim::{SceneInfo, Simulation, Snapshot, TelemetryRow};

use super::cells::{CommandCell, SnapshotCell};
use super::realtime;
use super::stats::PhysicsStats;

/// Called with every published snapshot (e.g. to feed force feedback).
pub type PublishHook = Box<dyn Fn(&Snapshot) + Send>;

/// Messages to the physics thread.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhysicsMsg {
    /// Start the run again from the scenario's initial state.
    Restart,
    /// Switch the RAC on or off.
    ToggleRac,
    /// Pause or resume.
    TogglePause,
    /// End the thread.
    Stop,
}

/// How the physics thread runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhysicsConfig {
    /// Simulated seconds per wall second (1 = real time). `f64::INFINITY`: as fast as possible.
    pub speed: f64,
    /// Stop after this many steps (tests); `None` runs until told to stop.
    pub max_steps: Option<u64>,
    /// Ask for real-time scheduling and a CPU wake-up latency of 0 µs
    /// where permitted (see [`super::realtime`]).
    pub realtime: bool,
    /// Steer with the scenario's own driver instead of the command cell
    /// (`drive --scripted-input`); its commands are recorded all the same.
    pub scenario_driver: bool,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self {
            speed: 1.0,
            max_steps: None,
            realtime: true,
            scenario_driver: false,
        }
    }
}

/// What the physics thread returns when it ends: the last run's telemetry and command stream.
#[derive(Debug)]
pub struct PhysicsResult {
    /// Telemetry of the last run.
    pub telemetry: Vec<TelemetryRow>,
    /// Commands the last run consumed, per step.
    pub stream: CommandStream,
    /// Steps the last run took ([`Simulation::steps`]; the telemetry has
    /// fewer rows with `telemetry_every` > 1 or after a rollover).
    pub steps: u64,
    /// Steps at which the RAC was switched, with its new state (last run).
    pub rac_toggles: Vec<(u64, bool)>,
    /// Whether the RAC was on at the start of the last run.
    pub rac_initially: bool,
}

/// A running physics thread.
pub struct PhysicsHandle {
    /// Send control messages.
    pub tx: Sender<PhysicsMsg>,
    /// Timing counters.
    pub stats: Arc<PhysicsStats>,
    /// The scene the thread simulates (course, vehicle) for the renderer.
    pub scene: SceneInfo,
    /// The thread.
    pub join: JoinHandle<anyhow::Result<PhysicsResult>>,
}

impl PhysicsHandle {
    /// Stops the thread and returns its result.
    pub fn stop(self) -> anyhow::Result<PhysicsResult> {
        let _ = self.tx.send(PhysicsMsg::Stop);
        self.join
            .join()
            .map_err(|_| anyhow::anyhow!("the physics thread panicked"))?
    }
}

/// Starts the physics thread for `scenario`; commands come from `commands`,
/// snapshots go to `out` (and to `on_publish`, e.g. the force-feedback cell).
pub fn spawn_physics(
    scenario: Scenario,
    commands: Arc<CommandCell>,
    out: Arc<SnapshotCell>,
    on_publish: Option<PublishHook>,
    config: PhysicsConfig,
    rx: Receiver<PhysicsMsg>,
    tx: Sender<PhysicsMsg>,
) -> anyhow::Result<PhysicsHandle> {
    let stats = Arc::new(PhysicsStats::default());
    let build = move |sc: &Scenario| -> anyhow::Result<Simulation> {
        let mut sim = sc.build()?;
        // Room for the whole run: no page faults in the real-time loop.
        let rows = (sc.file().end.t_max / sim.dt()).ceil() as usize
            / sc.file().sim.telemetry_every.max(1) as usize;
        sim.reserve_telemetry(rows.min(4_000_000) + 16);
        Ok(sim)
    };
    let mut sim = build(&scenario)?;
    let scene = sim.scene_info();
    let stats_t = stats.clone();
    let join = std::thread::Builder::new()
        .name("rollsim-physics".into())
        .spawn(move || -> anyhow::Result<PhysicsResult> {
            // Held for the thread's life: dropped (withdrawn) when it ends.
            let _latency_request = if config.speed.is_finite() && config.realtime {
                let prio = realtime::raise_priority();
                let request = realtime::CpuLatencyRequest::new(0);
                let what = realtime::describe(prio, &request);
                if std::env::var_os("ROLLSIM_DEBUG").is_some() {
                    eprintln!("physics thread: {what}");
                }
                let _ = stats_t.realtime.set(what);
                request.ok()
            } else {
                let _ = stats_t.realtime.set("real-time measures off".to_owned());
                None
            };
            let dt = sim.dt();
            let period = if config.speed.is_finite() {
                Duration::from_secs_f64(dt / config.speed.max(1e-3))
            } else {
                Duration::ZERO
            };
            let mut stream = CommandStream::default();
            let mut run = 0u64;
            let mut paused = false;
            let mut rac_on = true;
            let mut rac_initially = true;
            let mut rac_toggles: Vec<(u64, bool)> = Vec::new();
            let mut base = Instant::now();
            let mut k: u64 = 0;
            let mut last_sampled = None;
            // Never block behind a reader: a busy cell is retried next batch.
            let publish = |sim: &Simulation, sampled, run, paused| {
                let s = sim.snapshot();
                out.try_publish(s, sampled, run, paused);
                if let Some(f) = &on_publish {
                    f(&s);
                }
            };
            let mut cmd = rollsim_core::driver::DriverCommand::default();
            out.publish(sim.snapshot(), None, run, paused);
            loop {
                // Control messages.
                let mut stop = false;
                while let Ok(msg) = rx.try_recv() {
                    match msg {
                        PhysicsMsg::Stop => stop = true,
                        PhysicsMsg::Restart => {
                            sim = build(&scenario)?;
                            sim.set_controller_enabled(rac_on);
                            stream = CommandStream::default();
                            rac_toggles.clear();
                            rac_initially = rac_on;
                            run += 1;
                            base = Instant::now();
                            k = 0;
                        }
                        PhysicsMsg::ToggleRac => {
                            rac_on = !rac_on;
                            sim.set_controller_enabled(rac_on);
                            rac_toggles.push((sim.steps(), rac_on));
                        }
                        PhysicsMsg::TogglePause => {
                            paused = !paused;
                            if !paused {
                                base = Instant::now() - period * k as u32;
                            }
                        }
                    }
                }
                if stop || config.max_steps.is_some_and(|m| sim.steps() >= m) {
                    break;
                }
                if paused {
                    publish(&sim, last_sampled, run, true);
                    std::thread::sleep(Duration::from_millis(5));
                    continue;
                }
                // How many steps are due by now?
                let now = Instant::now();
                let due = if period.is_zero() {
                    k + 64
                } else {
                    (now.duration_since(base).as_secs_f64() / period.as_secs_f64()) as u64
                };
                if k >= due {
                    let next = base + period.mul_f64((k + 1) as f64);
                    std::thread::sleep(next.saturating_duration_since(Instant::now()));
                    let over = Instant::now().saturating_duration_since(next);
                    stats_t
                        .max_wake_late_us
                        .fetch_max(over.as_micros() as u64, Ordering::Relaxed);
                    continue;
                }
                // Catch up, but publish at least every 8 steps.
                let batch_end = due.min(k + 8);
                while k < batch_end {
                    let step = sim.steps();
                    if config.scenario_driver {
                        // A closed-loop driver is held over the step either
                        // way: the replay of its commands is bit-exact.
                        sim.step();
                        cmd = sim.last_command();
                    } else {
                        if let Some((c, sampled)) = commands.try_get() {
                            cmd = c;
                            last_sampled = sampled;
                        }
                        sim.step_with(cmd);
                    }
                    stream.push(step, cmd);
                    k += 1;
                    stats_t.steps.fetch_add(1, Ordering::Relaxed);
                    if !period.is_zero() {
                        // Step k (1-based) is due by the end of the next period.
                        let deadline = base + period.mul_f64((k + 1) as f64);
                        let late = Instant::now().saturating_duration_since(deadline);
                        if !late.is_zero() {
                            stats_t.missed.fetch_add(1, Ordering::Relaxed);
                            stats_t
                                .max_late_us
                                .fetch_max(late.as_micros() as u64, Ordering::Relaxed);
                        }
                    }
                    if config.max_steps.is_some_and(|m| sim.steps() >= m) {
                        break;
                    }
                }
                publish(&sim, last_sampled, run, false);
            }
            Ok(PhysicsResult {
                telemetry: sim.telemetry().to_vec(),
                stream,
                steps: sim.steps(),
                rac_toggles,
                rac_initially,
            })
        })?;
    Ok(PhysicsHandle {
        tx,
        stats,
        scene,
        join,
    })
}
