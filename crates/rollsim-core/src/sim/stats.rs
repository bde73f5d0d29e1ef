//! Run statistics of a [`super::Simulation`] (extremes, wheel lifts,
//! overrides, pylon hits, road departures) and the [`Summary`] made of them.

use serde::Serialize;

use super::{EndReason, Event};
use crate::control::ControllerStats;

/// Figures of a finished (or running) simulation, written to `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Controller name (`none` without one).
    pub controller: String,
    /// The controller's boundary-layer width ε (`null` without a controller).
    pub epsilon: Option<f64>,
    /// Largest |R| over the run (saturates at 1 once wheels lift).
    pub max_abs_r: f64,
    /// Smallest margin 1 − |R|.
    pub min_margin: f64,
    /// Wheels lifted at least once.
    pub wheel_lift: bool,
    /// Number of separate wheel-lift episodes.
    pub wheel_lift_count: u32,
    /// The truck rolled over.
    pub rolled_over: bool,
    /// Pylons hit.
    pub pylons_hit: u32,
    /// A wheel left the road: the outer face of a tyre (±width/2 beside the
    /// front or rear axle) was beyond a road edge at some time.
    pub left_road: bool,
    /// Time with at least one wheel beyond a road edge \[s].
    pub off_road_time_s: f64,
    /// Largest lateral deviation |y − y_ref(x)| of the CG from the course's
    /// reference path, measured across the road \[m].
    pub max_lateral_deviation_m: f64,
    /// Reached the end of the course (x_end, or the time limit) upright and
    /// without a wheel ever leaving the road.
    pub completed: bool,
    /// Why the run ended (`null` if still running).
    pub end_reason: Option<EndReason>,
    /// Simulated time \[s].
    pub sim_time_s: f64,
    /// Wall-clock time the caller measured \[s] (0 if not set).
    pub wall_time_s: f64,
    /// Physics steps.
    pub steps: u64,
    /// Physics step \[s].
    pub dt: f64,
    /// Fraction of time the RAC overrode the driver.
    pub override_fraction: f64,
    /// Number of override episodes.
    pub override_episodes: u32,
    /// RMS of (δ_cmd − δ_drv) at the steering wheel over the whole run \[deg].
    pub rms_override_deg: f64,
    /// Fraction of time the controller asked for the brakes (`brake_rac` >
    /// 0: rsc-brake, rac-backup with `inputs` that brake; 0 for the others).
    #[serde(default)]
    pub brake_fraction: f64,
    /// Speed at the start less speed at the end \[km/h] (negative where the
    /// truck ended faster).
    #[serde(default)]
    pub speed_lost_kmh: f64,
    /// Lateral acceleration at the first lift-off \[m/s²] (`null` without lift).
    pub lift_a_y: Option<f64>,
    /// Largest |a_y| \[m/s²].
    pub max_abs_a_y: f64,
    /// Largest |φ| \[rad].
    pub max_abs_phi: f64,
    /// Mean model prediction steps per controller sample (predictive RAC).
    pub mean_prediction_steps: f64,
    /// Worst prediction steps in one sample.
    pub worst_prediction_steps: u64,
    /// Controller work counters.
    pub controller_stats: ControllerStats,
    /// Why the numbers are not real when `end_reason` is `diverged`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub divergence: Option<super::Divergence>,
    /// The FMVSS No. 136 J-turn verdict, where the scenario is that test
    /// (`[fmvss136]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fmvss136: Option<super::Fmvss136Verdict>,
    /// Events in time order.
    pub events: Vec<Event>,
}

/// The figures of a [`Summary`] that always hold a number, each with the
/// range a run gives it: what a file read back (a campaign, a sweep) may hold.
pub const FIGURE_RANGES: [(&str, f64, f64); 9] = [
    ("max_abs_r", 0.0, 1.0),
    ("override_fraction", 0.0, 1.0),
    ("brake_fraction", 0.0, 1.0),
    ("min_margin", f64::NEG_INFINITY, 1.0),
    ("rms_override_deg", 0.0, f64::INFINITY),
    ("max_abs_a_y", 0.0, f64::INFINITY),
    ("max_abs_phi", 0.0, f64::INFINITY),
    ("sim_time_s", 0.0, f64::INFINITY),
    ("steps", 0.0, f64::INFINITY),
];

/// Checks figure `name` = `v` read back from a file: finite and in its
/// [`FIGURE_RANGES`] range (any finite number for a name not listed there).
pub fn check_figure(name: &str, v: f64) -> Result<(), FigureError> {
    let (lo, hi) = FIGURE_RANGES
        .iter()
        .find(|r| r.0 == name)
        .map_or((f64::NEG_INFINITY, f64::INFINITY), |r| (r.1, r.2));
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(FigureError {
            name: name.to_string(),
            value: v,
            lo,
            hi,
        })
    }
}

/// A figure read back that no run gives ([`check_figure`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{name}` = {}: not a figure a run gives (a finite number in [{}, {}])", crate::numfmt::Short(*value), crate::numfmt::Short(*lo), crate::numfmt::Short(*hi))]
pub struct FigureError {
    /// The figure's name.
    pub name: String,
    /// What was read.
    pub value: f64,
    /// Its lowest possible value.
    pub lo: f64,
    /// Its highest possible value.
    pub hi: f64,
}

/// A run whose state diverged: its figures are not real, so every command
/// that simulates fails with this instead of reporting them.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{scenario}: {message}")]
pub struct DivergedRun {
    /// The scenario's name.
    pub scenario: String,
    /// What diverged, where and the likely cause ([`super::Divergence`]'s message).
    pub message: String,
}

impl Summary {
    /// Time of the first wheel lift \[s] (`None`: the wheels stayed down).
    pub fn first_wheel_lift(&self) -> Option<f64> {
        self.events.iter().find_map(|e| match *e {
            Event::WheelLift { t, .. } => Some(t),
            _ => None,
        })
    }

    /// Time of the rollover \[s] (`None`: the truck stayed upright).
    pub fn rollover_time(&self) -> Option<f64> {
        self.events.iter().find_map(|e| match *e {
            Event::Rollover { t, .. } => Some(t),
            _ => None,
        })
    }

    /// Time of the first RAC override \[s] (`None`: the driver always steered).
    pub fn first_override(&self) -> Option<f64> {
        self.events.iter().find_map(|e| match *e {
            Event::OverrideStart { t } => Some(t),
            _ => None,
        })
    }

    /// The RAC's override intervals \[s], from its override events; one
    /// still open at the end closes at `sim_time_s`.
    pub fn override_intervals(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let mut start = None;
        for e in &self.events {
            match *e {
                Event::OverrideStart { t } => start = Some(t),
                Event::OverrideEnd { t } => {
                    if let Some(s) = start.take() {
                        out.push((s, t));
                    }
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            out.push((s, self.sim_time_s));
        }
        out
    }

    /// `Err` when the run ended with `end_reason = "diverged"`.
    pub fn real(&self) -> Result<(), DivergedRun> {
        if self.end_reason != Some(EndReason::Diverged) {
            return Ok(());
        }
        Err(DivergedRun {
            scenario: self.scenario.clone(),
            message: match &self.divergence {
                Some(d) => d.message.clone(),
                None => "the simulation diverged".into(),
            },
        })
    }
}

/// The figures a run accumulates step by step, from which its [`Summary`] is made.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct RunStats {
    /// Largest |R| so far, clamped to 1 (1 once wheels lift).
    pub max_abs_r: f64,
    /// Largest |a_y| \[m/s²].
    pub max_abs_a_y: f64,
    /// Largest |φ| \[rad].
    pub max_abs_phi: f64,
    /// Wheel-lift episodes.
    pub wheel_lift_count: u32,
    /// a_y at the first lift-off \[m/s²].
    pub lift_a_y: Option<f64>,
    /// Steps with the RAC overriding.
    pub override_steps: u64,
    /// Override episodes.
    pub override_episodes: u32,
    /// Σ ((δ_cmd − δ_drv) i_s)² over the steps \[rad²].
    pub override_sq_sum: f64,
    /// Per pylon of the course: hit at least once.
    pub pylon_hit: Vec<bool>,
    /// A wheel left the road at some time.
    pub left_road: bool,
    /// Steps with at least one wheel beyond a road edge.
    pub off_road_steps: u64,
    /// Largest |y − y_ref(x)| \[m].
    pub max_lateral_deviation: f64,
    /// Steps with the controller's brake request above 0.
    pub brake_steps: u64,
    /// Speed at the first and at the last instant recorded \[m/s].
    pub speed: Option<(f64, f64)>,
}

impl RunStats {
    /// Statistics of a run on a course of `n_pylons` pylons, before its first step.
    pub fn new(n_pylons: usize) -> Self {
        Self {
            pylon_hit: vec![false; n_pylons],
            ..Self::default()
        }
    }

    /// Records one instant: rollover coefficient `r` (unclamped), lateral
    /// acceleration `a_y` \[m/s²], roll angle `phi` \[rad], whether the RAC
    /// overrides, and the override at the steering wheel `sw_diff` \[rad].
    #[inline]
    pub fn record_instant(&mut self, r: f64, a_y: f64, phi: f64, overriding: bool, sw_diff: f64) {
        self.max_abs_r = self.max_abs_r.max(r.abs().min(1.0));
        self.max_abs_a_y = self.max_abs_a_y.max(a_y.abs());
        self.max_abs_phi = self.max_abs_phi.max(phi.abs());
        if overriding {
            self.override_steps += 1;
        }
        self.override_sq_sum += sw_diff * sw_diff;
    }

    /// Records the speed `v` \[m/s] of an instant and whether the
    /// controller's brake request is above 0.
    #[inline]
    pub fn record_longitudinal(&mut self, v: f64, controller_brakes: bool) {
        self.speed = Some((self.speed.map_or(v, |s| s.0), v));
        if controller_brakes {
            self.brake_steps += 1;
        }
    }

    /// A wheel lift at lateral acceleration `a_y` \[m/s²].
    pub fn on_wheel_lift(&mut self, a_y: f64) {
        self.wheel_lift_count += 1;
        if self.lift_a_y.is_none() {
            self.lift_a_y = Some(a_y);
        }
        self.max_abs_r = 1.0;
    }

    /// Marks pylon `i` hit; true if it was not hit before.
    #[inline]
    pub fn hit_pylon(&mut self, i: usize) -> bool {
        !std::mem::replace(&mut self.pylon_hit[i], true)
    }

    /// One step with a wheel off the road; true if it is the first.
    #[inline]
    pub fn off_road_step(&mut self) -> bool {
        self.off_road_steps += 1;
        !std::mem::replace(&mut self.left_road, true)
    }

    /// A lateral deviation from the reference path \[m].
    #[inline]
    pub fn deviation(&mut self, d: f64) {
        self.max_lateral_deviation = self.max_lateral_deviation.max(d);
    }

    /// Pylons hit.
    #[inline]
    pub fn pylons_hit(&self) -> u32 {
        self.pylon_hit.iter().filter(|&&h| h).count() as u32
    }

    /// The hit pylons as a bit mask (the first 64).
    #[inline]
    pub fn pylon_hit_mask(&self) -> u64 {
        let mut mask = 0u64;
        for (i, &h) in self.pylon_hit.iter().enumerate().take(64) {
            if h {
                mask |= 1 << i;
            }
        }
        mask
    }
}

/// What a [`Summary`] needs besides the [`RunStats`].
pub(crate) struct RunInfo<'a> {
    /// Scenario name.
    pub scenario: &'a str,
    /// Controller name, ε and work counters (`None` without one).
    pub controller: Option<(&'static str, Option<f64>, ControllerStats)>,
    /// Why the run ended.
    pub end: Option<EndReason>,
    /// Simulated time \[s].
    pub t: f64,
    /// Steps taken.
    pub steps: u64,
    /// Physics step \[s].
    pub dt: f64,
    /// What diverged.
    pub divergence: Option<&'a super::Divergence>,
    /// Events so far.
    pub events: &'a [Event],
}

impl RunStats {
    /// The summary of the run so far (`wall_time_s` left 0).
    pub fn summary(&self, run: RunInfo<'_>) -> Summary {
        let stats = run.controller.map(|c| c.2).unwrap_or_default();
        let steps = run.steps.max(1) as f64;
        Summary {
            scenario: run.scenario.to_string(),
            controller: run.controller.map(|c| c.0).unwrap_or("none").to_string(),
            epsilon: run.controller.and_then(|c| c.1),
            max_abs_r: self.max_abs_r,
            min_margin: 1.0 - self.max_abs_r,
            wheel_lift: self.wheel_lift_count > 0,
            wheel_lift_count: self.wheel_lift_count,
            rolled_over: run.end == Some(EndReason::Rollover),
            pylons_hit: self.pylons_hit(),
            left_road: self.left_road,
            off_road_time_s: self.off_road_steps as f64 * run.dt,
            max_lateral_deviation_m: self.max_lateral_deviation,
            completed: matches!(run.end, Some(EndReason::Completed | EndReason::TimeLimit))
                && !self.left_road,
            end_reason: run.end,
            sim_time_s: run.t,
            wall_time_s: 0.0,
            steps: run.steps,
            dt: run.dt,
            override_fraction: self.override_steps as f64 / steps,
            override_episodes: self.override_episodes,
            rms_override_deg: (self.override_sq_sum / steps).sqrt().to_degrees(),
            brake_fraction: self.brake_steps as f64 / steps,
            speed_lost_kmh: self.speed.map_or(0.0, |(a, b)| (a - b) * 3.6),
            lift_a_y: self.lift_a_y,
            max_abs_a_y: self.max_abs_a_y,
            max_abs_phi: self.max_abs_phi,
            mean_prediction_steps: if stats.samples > 0 {
                stats.prediction_steps as f64 / stats.samples as f64
            } else {
                0.0
            },
            worst_prediction_steps: stats.worst_prediction_steps,
            controller_stats: stats,
            divergence: run.divergence.cloned(),
            fmvss136: None,
            events: run.events.to_vec(),
        }
    }
}
