//! Autonomy versus override: one recorded drive replayed twice in lockstep,
//! with the RAC on (the controlled truck) and off (the ghost). Each run is
//! stepped exactly like a separate `rollsim replay --rac on|off` (the same
//! [`ReplayRun`] loop), so both are bit-identical to those replays; the
//! compare view only reads their snapshots.

use rollsim_core::control::ControllerKind;
use rollsim_core::scenario::ControllerSpec;
use rollsim_core::sim::{SceneInfo, Simulation, Snapshot, SteeringMode, Summary};
use rollsim_render::hud::{CompareHud, Timeline};
use serde::Serialize;

use super::controller_choice::choose_controller;
use super::recording::{RacReplay, Recording, ReplayRun};

/// Seconds the history goes on after both replays have stopped, so a
/// rollover's fall is on screen (the fall is animated, not recorded).
pub const FALL_TAIL: f64 = 2.5;

/// The two replays of one recording, stepped together.
pub struct CompareReplay {
    /// RAC on: the controlled truck.
    pub on: ReplayRun,
    /// RAC off: the ghost.
    pub off: ReplayRun,
    /// Each run's summary, taken when its replay stopped (as a separate replay's).
    summaries: [Option<Summary>; 2],
    /// What runs as the RAC, in words.
    pub controller_note: String,
}

impl CompareReplay {
    /// Both replays of `rec`; `controller` as `rollsim drive --controller`
    /// (`None`, auto: the recording's controller, or rac-backup where it has
    /// none).
    pub fn new(rec: &Recording, controller: Option<ControllerKind>) -> anyhow::Result<Self> {
        let (sc, choice) = choose_controller(&rec.scenario()?, controller, &[])?;
        if matches!(sc.file().controller, ControllerSpec::None) {
            anyhow::bail!(
                "--controller none: a compare replay needs a RAC for the controlled truck"
            );
        }
        let on = rec.start(RacReplay::On, sc.clone())?;
        let off = rec.start(RacReplay::Off, sc)?;
        Ok(CompareReplay {
            on,
            off,
            summaries: [None, None],
            controller_note: choice.note,
        })
    }

    /// Whether either replay has steps left.
    pub fn active(&self) -> bool {
        self.on.active() || self.off.active()
    }

    /// One lockstep step: each replay still active steps once; a replay that
    /// stopped keeps its summary, and a rolled-over truck keeps falling
    /// (animation only: [`Simulation::step`] records nothing after the end).
    pub fn step(&mut self) {
        for (k, run) in [&mut self.on, &mut self.off].into_iter().enumerate() {
            if run.active() {
                run.step();
            } else if run.sim.is_finished() {
                run.sim.step();
            }
            if !run.active() && self.summaries[k].is_none() {
                self.summaries[k] = Some(run.sim.summary());
            }
        }
    }

    /// The current snapshots (RAC on, RAC off).
    pub fn snapshots(&self) -> (Snapshot, Snapshot) {
        (self.on.sim.snapshot(), self.off.sim.snapshot())
    }

    /// Summary of the RAC-on replay as a separate replay gives it (`None` while it runs).
    pub fn summary_on(&self) -> Option<&Summary> {
        self.summaries[0].as_ref()
    }

    /// Summary of the RAC-off replay (`None` while it runs).
    pub fn summary_off(&self) -> Option<&Summary> {
        self.summaries[1].as_ref()
    }

    /// Steps both replays to their ends, then [`FALL_TAIL`] seconds more,
    /// keeping every step's pair of snapshots; returns them with the two
    /// simulations (RAC on, RAC off: their telemetry).
    pub fn run_to_end(mut self) -> (CompareHistory, Simulation, Simulation) {
        let scene = self.on.sim.scene_info();
        let dt = self.on.sim.dt();
        let mut frames = vec![self.snapshots()];
        while self.active() {
            self.step();
            frames.push(self.snapshots());
        }
        let tail = (FALL_TAIL / dt).round() as usize;
        for _ in 0..tail {
            self.step();
            frames.push(self.snapshots());
        }
        let on = self.summaries[0]
            .take()
            .unwrap_or_else(|| self.on.sim.summary());
        let off = self.summaries[1]
            .take()
            .unwrap_or_else(|| self.off.sim.summary());
        let timeline = timeline(&on, &off, frames.len() as f64 * dt);
        let history = CompareHistory {
            scene,
            dt,
            frames,
            on,
            off,
            timeline,
            controller_note: self.controller_note,
        };
        (history, self.on.sim, self.off.sim)
    }
}

/// A finished compare replay: every step's snapshots and both summaries.
pub struct CompareHistory {
    /// The scene both trucks drive.
    pub scene: SceneInfo,
    /// Physics step \[s].
    pub dt: f64,
    /// (RAC on, RAC off) at step k = index.
    pub frames: Vec<(Snapshot, Snapshot)>,
    /// Summary of the RAC-on replay.
    pub on: Summary,
    /// Summary of the RAC-off replay.
    pub off: Summary,
    /// Override intervals, ghost lift and rollover.
    pub timeline: Timeline,
    /// What runs as the RAC, in words.
    pub controller_note: String,
}

impl CompareHistory {
    /// Index of the frame at time `t` \[s] (clamped to the history).
    pub fn index_at(&self, t: f64) -> usize {
        let k = (t / self.dt).round();
        if k.is_finite() && k > 0.0 {
            (k as usize).min(self.frames.len() - 1)
        } else {
            0
        }
    }

    /// Time of the last frame \[s].
    pub fn duration(&self) -> f64 {
        (self.frames.len() - 1) as f64 * self.dt
    }

    /// The HUD data of frame `k`; the controlled truck solid or the other.
    pub fn hud(&self, k: usize, solid_is_controlled: bool) -> CompareHud {
        let (on, off) = self.frames[k.min(self.frames.len() - 1)];
        let (on_label, off_label) = if solid_is_controlled {
            ("", " (ghost)")
        } else {
            (" (ghost)", "")
        };
        CompareHud {
            controlled: on,
            uncontrolled: off,
            solid_is_controlled,
            controlled_label: format!("RAC ON, {}{on_label}", self.on.controller),
            uncontrolled_label: format!("RAC OFF{off_label}"),
            timeline: self.timeline.clone(),
        }
    }

    /// The figures of `compare.json`.
    pub fn report(&self) -> CompareReport {
        CompareReport {
            controller: self.on.controller.clone(),
            epsilon: self.on.epsilon,
            first_override_t: self.timeline.overrides.first().map(|o| o.0),
            rac_on: RunFigures::of(&self.on),
            rac_off: RunFigures::of(&self.off),
        }
    }
}

/// The override intervals of the RAC-on run, the ghost's first wheel lift and
/// its rollover; `end` is the end of the strip \[s].
pub fn timeline(on: &Summary, off: &Summary, end: f64) -> Timeline {
    Timeline {
        end,
        overrides: on.override_intervals(),
        ghost_lift: off.first_wheel_lift(),
        ghost_rollover: off.rollover_time(),
    }
}

/// `compare.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareReport {
    /// The controlled truck's controller.
    pub controller: String,
    /// Its ε.
    pub epsilon: Option<f64>,
    /// When the RAC first took over \[s].
    pub first_override_t: Option<f64>,
    /// The controlled truck.
    pub rac_on: RunFigures,
    /// The ghost.
    pub rac_off: RunFigures,
}

/// One run's figures in `compare.json`; every field has the name and value
/// of the same field in that replay's `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunFigures {
    /// Controller (`none` never: the ghost's controller is present but off).
    pub controller: String,
    /// At least one wheel lifted.
    pub wheel_lift: bool,
    /// Wheel lifts.
    pub wheel_lift_count: u32,
    /// Rolled over.
    pub rolled_over: bool,
    /// Reached the end of the course.
    pub completed: bool,
    /// Pylons hit.
    pub pylons_hit: u32,
    /// max |R|.
    pub max_abs_r: f64,
    /// Fraction of steps the RAC overrode.
    pub override_fraction: f64,
    /// Override episodes.
    pub override_episodes: u32,
    /// RMS of δ^cmd − δ^drv at the steering wheel \[deg].
    pub rms_override_deg: f64,
    /// Simulated time \[s].
    pub sim_time_s: f64,
    /// Steps.
    pub steps: u64,
    /// First wheel lift \[s].
    pub wheel_lift_t: Option<f64>,
    /// Rollover \[s].
    pub rollover_t: Option<f64>,
}

impl RunFigures {
    /// The figures of a summary.
    pub fn of(s: &Summary) -> Self {
        RunFigures {
            controller: s.controller.clone(),
            wheel_lift: s.wheel_lift,
            wheel_lift_count: s.wheel_lift_count,
            rolled_over: s.rolled_over,
            completed: s.completed,
            pylons_hit: s.pylons_hit,
            max_abs_r: s.max_abs_r,
            override_fraction: s.override_fraction,
            override_episodes: s.override_episodes,
            rms_override_deg: s.rms_override_deg,
            sim_time_s: s.sim_time_s,
            steps: s.steps,
            wheel_lift_t: s.first_wheel_lift(),
            rollover_t: s.rollover_time(),
        }
    }
}

/// The scenario of the demo recording, relative to the repository root.
pub const DEMO_SCENARIO: &str = "scenarios/pylon_course_rac_backup.toml";

/// Overrides of [`DEMO_SCENARIO`] for the demo: 1 km/h above the course
/// speed and the aggressive driver, where the same driver inputs roll the
/// truck over without the RAC (with the normal driver, at 86–90 km/h, the
/// ghost of a rac-backup drive only lifts its wheels).
pub const DEMO_OVERRIDES: [&str; 2] = ["initial.speed_kmh=88", "driver.preset=aggressive"];

/// The demo recording (`examples/demo_drive/`): [`DEMO_SCENARIO`] with
/// [`DEMO_OVERRIDES`] driven by
/// its scripted path follower with its RAC (`rac-backup`, the drive's
/// default), every step's command recorded ([`Recording::from_scripted`]). The path stored in
/// it is relative, so the file does not depend on where the repository lies.
pub fn demo_recording(root: &std::path::Path) -> anyhow::Result<Recording> {
    let overrides: Vec<rollsim_core::scenario::Setting> = DEMO_OVERRIDES
        .iter()
        .map(|o| o.parse().map_err(anyhow::Error::msg))
        .collect::<anyhow::Result<_>>()?;
    let sc = rollsim_core::scenario::Scenario::load(&root.join(DEMO_SCENARIO))?
        .with_settings(&overrides)?;
    let mut rec = Recording::from_scripted(&sc, None)?;
    rec.scenario_path = DEMO_SCENARIO.into();
    Ok(rec)
}

/// Whether the controlled truck's RAC overrides in `s`.
pub fn overriding(s: &Snapshot) -> bool {
    s.mode == SteeringMode::Override
}
