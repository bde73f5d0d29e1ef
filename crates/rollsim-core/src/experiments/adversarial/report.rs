//! Aggregates over a suite's runs: lifts, rollovers, override on all, benign and quiet drives, timing.

use serde::Serialize;

use crate::sim::Summary;

use super::*;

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
    /// Runs that ended `diverged` (with braking: the truck spun, β beyond
    /// ±π, outside the model; their figures are those up to that instant).
    pub diverged: usize,
    /// Mean override fraction.
    pub mean_override_fraction: f64,
    /// Mean of the runs' RMS override at the steering wheel \[deg].
    pub mean_rms_override_deg: f64,
    /// Mean fraction of the time the controller braked.
    pub mean_brake_fraction: f64,
    /// Mean speed lost per run \[km/h].
    pub mean_speed_lost_kmh: f64,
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
            diverged: runs.iter().filter(|r| r.1.end_reason == "diverged").count(),
            mean_override_fraction: runs.iter().map(|r| r.1.override_fraction).sum::<f64>() / nf,
            mean_rms_override_deg: runs.iter().map(|r| r.1.rms_override_deg).sum::<f64>() / nf,
            mean_brake_fraction: runs.iter().map(|r| r.1.brake_fraction).sum::<f64>() / nf,
            mean_speed_lost_kmh: runs.iter().map(|r| r.1.speed_lost_kmh).sum::<f64>() / nf,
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
pub(super) fn override_on(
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
