//! What can go wrong with a sweep: one variant per class, each message
//! naming the key, the cell or the file.

use std::path::PathBuf;

use crate::control::ControllerKind;
use crate::experiments::output::OutputError;
use crate::experiments::shard::{Shard, ShardError};
use crate::scenario::ScenarioError;

/// A sweep that cannot run, resume or merge.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A swept key's values do not parse.
    #[error("`{key}`: {why}")]
    Axis {
        /// The key (or the whole argument when it has no `=`).
        key: String,
        /// What is wrong.
        why: String,
    },
    /// A value is not a setting of its key.
    #[error("{why}")]
    Setting {
        /// The setting's own message.
        why: String,
    },
    /// One key swept twice.
    #[error("--set {key}: the key is swept twice")]
    KeyTwice {
        /// The key.
        key: String,
    },
    /// `controller.kind` given as a swept key.
    #[error("--set controller.kind: sweep controllers with --controller a,b,c (each a row of every cell)")]
    KindSwept,
    /// The grid is too large.
    #[error("the grid has more than {max} cells")]
    TooManyCells {
        /// The limit.
        max: usize,
    },
    /// A controller listed twice.
    #[error("--controller {kind}: listed twice")]
    ControllerTwice {
        /// The controller.
        kind: ControllerKind,
    },
    /// ε given where every run has no controller.
    #[error("--epsilon {epsilon}: every run of this sweep has no controller, so ε would change nothing (give --controller KIND)")]
    EpsilonUnused {
        /// The ε as written.
        epsilon: String,
    },
    /// A worker count outside 1..=cores.
    #[error("--jobs {jobs}: {}", if *.jobs == 0 { "give at least one worker".to_string() } else { format!("this machine has {cores} core(s); give 1 to {cores} (the default is all of them)") })]
    Jobs {
        /// What was asked.
        jobs: usize,
        /// The machine's cores.
        cores: usize,
    },
    /// A cell's scenario does not load or build.
    #[error("cell {cell} ({controller}): {source}")]
    Cell {
        /// The cell.
        cell: usize,
        /// Its controller.
        controller: ControllerKind,
        /// Why.
        source: Box<ScenarioError>,
    },
    /// The sweep's scenario does not load.
    #[error(transparent)]
    Scenario(Box<ScenarioError>),
    /// A file cannot be read or written.
    #[error("cannot {verb} {}: {source}", path.display())]
    Io {
        /// `read` or `write`.
        verb: &'static str,
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The output folder cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A slice marker that cannot be read.
    #[error(transparent)]
    Shard(#[from] ShardError),
    /// A file read back that is not what this sweep writes.
    #[error("{}: {why}", path.display())]
    FileBack {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// The folder holds another sweep.
    #[error("{}: another sweep was run here (its scenario, keys, controllers or rollsim build differ): use another --out or remove it", path.display())]
    OtherSweep {
        /// Its `sweep.json`.
        path: PathBuf,
    },
    /// The folder holds another slice (or the whole sweep).
    #[error("{}: holds {}, not {}: use another --out", dir.display(), slice_name(*had), slice_name(*want))]
    OtherSlice {
        /// The folder.
        dir: PathBuf,
        /// What it holds.
        had: Option<Shard>,
        /// What was asked.
        want: Option<Shard>,
    },
    /// Slices of different sweeps.
    #[error("{}: another sweep than {} (scenario, keys, controllers or rollsim build differ)", dir.display(), first.display())]
    SlicesDiffer {
        /// The folder.
        dir: PathBuf,
        /// The first slice's folder.
        first: PathBuf,
    },
    /// A run in two slices.
    #[error("{}: cell {cell} ({controller}) is in two slices", dir.display())]
    InTwoSlices {
        /// The folder.
        dir: PathBuf,
        /// The cell.
        cell: usize,
        /// Its controller.
        controller: ControllerKind,
    },
    /// Slices that do not hold every run.
    #[error("the slices hold {have} of the sweep's {want} runs: finish the slices first (a rerun of `rollsim sweep --shard K/N` continues one)")]
    Incomplete {
        /// Runs found.
        have: usize,
        /// Runs of the sweep.
        want: usize,
    },
}

fn slice_name(s: Option<Shard>) -> String {
    s.map_or("the whole sweep".to_string(), |s| format!("shard {s}"))
}

impl From<ScenarioError> for SweepError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(Box::new(e))
    }
}
