//! Parameter sweeps (`rollsim sweep`): the full grid of swept scenario keys
//! (the first key outermost) times the controllers, each run exactly as
//! `rollsim run SCENARIO --set …` with that cell's values, without
//! telemetry; run in parallel, resumable, sliceable for a cluster
//! (`--shard K/N`) and joined again ([`merge_sweeps`]) byte for byte.
//!
//! A sweep folder holds `sweep.json` ([`SweepSpec`]), `sweep.csv` (one
//! [`Row`] per cell and controller: `cell`, `controller`, the swept values,
//! then every metric of the run's summary, nested ones as
//! `controller_stats.samples`, not the wall time nor the event list) and,
//! drawn by the caller, heatmaps of each row's [`CellOutcome`].

mod axis;
mod csv;
mod error;
mod rows;
mod run;
mod spec;

pub use axis::{Axis, MAX_AXIS_VALUES};
pub use csv::{csv_field, csv_split};
pub use error::SweepError;
pub use rows::{read_rows, write_rows, CellOutcome, Outcome, Row, FIGURE_COLUMNS};
pub use run::{merge_sweeps, run_sweep, SweepMerge, SweepRun};
pub use spec::{SweepRequest, SweepSpec, MAX_CELLS};
