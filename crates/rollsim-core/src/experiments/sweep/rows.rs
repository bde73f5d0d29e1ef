//! `sweep.csv`: one row per cell and controller, its typed outcome, the
//! checks of a file read back (a resumed or merged sweep) and the writer.

use std::path::{Path, PathBuf};

use super::csv::csv_split;
use super::{SweepError, SweepSpec};
use crate::control::ControllerKind;
use crate::experiments::output::write_files;
use crate::sim::{check_figure, EndReason, Summary, FIGURE_RANGES};

/// How a run ended, worst last.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// All wheels stayed on the ground.
    Upright,
    /// A wheel lifted, the truck stayed upright.
    Lift,
    /// The truck rolled over.
    Rollover,
    /// The state diverged (the numbers are not real).
    Diverged,
}

impl Outcome {
    /// Every outcome, in order.
    pub const ALL: [Outcome; 4] = [Self::Upright, Self::Lift, Self::Rollover, Self::Diverged];

    /// Its name in figures (`upright`, `lift`, `rollover`, `diverged`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Upright => "upright",
            Self::Lift => "lift",
            Self::Rollover => "rollover",
            Self::Diverged => "diverged",
        }
    }

    /// Of a run's summary.
    pub fn of(s: &Summary) -> Self {
        if s.end_reason == Some(EndReason::Diverged) {
            Self::Diverged
        } else if s.rolled_over {
            Self::Rollover
        } else if s.wheel_lift {
            Self::Lift
        } else {
            Self::Upright
        }
    }
}

/// What a sweep's figures show of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellOutcome {
    /// How the run ended.
    pub outcome: Outcome,
    /// max |R| (`None` where the run has no real value).
    pub max_abs_r: Option<f64>,
    /// Fraction of the time the controller overrode the driver (`None` likewise).
    pub override_fraction: Option<f64>,
}

fn real(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

impl CellOutcome {
    /// Of a run's summary.
    pub fn of(s: &Summary) -> Self {
        Self {
            outcome: Outcome::of(s),
            max_abs_r: real(s.max_abs_r),
            override_fraction: real(s.override_fraction),
        }
    }

    /// Of a row's fields, as [`CellOutcome::of`] gives it for the run that wrote them.
    fn of_fields(spec: &SweepSpec, f: &[String]) -> Self {
        let field = |name: &str| spec.column(name).and_then(|c| f.get(c));
        let is = |name: &str, v: &str| field(name).is_some_and(|x| x == v);
        let num = |name: &str| field(name).and_then(|v| v.parse::<f64>().ok());
        let outcome = if is("end_reason", "diverged") {
            Outcome::Diverged
        } else if is("rolled_over", "true") {
            Outcome::Rollover
        } else if is("wheel_lift", "true") {
            Outcome::Lift
        } else {
            Outcome::Upright
        };
        Self {
            outcome,
            max_abs_r: num("max_abs_r"),
            override_fraction: num("override_fraction"),
        }
    }
}

/// A row of `sweep.csv`: its run, its line and its outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Cell index.
    pub cell: usize,
    /// Controller.
    pub controller: ControllerKind,
    /// The whole line (no line break).
    pub line: String,
    /// What the figures show of it.
    pub outcome: CellOutcome,
}

impl Row {
    /// The row of a finished run.
    pub fn of(spec: &SweepSpec, cell: usize, controller: ControllerKind, s: &Summary) -> Self {
        Self {
            cell,
            controller,
            line: spec.row(cell, controller, s),
            outcome: CellOutcome::of(s),
        }
    }
}

/// The columns the heatmaps need, checked when a sweep starts.
pub const FIGURE_COLUMNS: [&str; 5] = [
    "max_abs_r",
    "wheel_lift",
    "rolled_over",
    "override_fraction",
    "end_reason",
];

/// Reads the complete rows of a `sweep.csv` written for `spec` (a
/// half-written last line of an interrupted sweep is dropped). The header
/// must be `spec`'s; every row is checked ([`check_row`]) and none may appear twice.
pub fn read_rows(path: &Path, spec: &SweepSpec) -> Result<Vec<Row>, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
        verb: "read",
        path: path.to_path_buf(),
        source,
    })?;
    let back = |why: String| SweepError::FileBack {
        path: path.to_path_buf(),
        why,
    };
    let mut lines = text.split_inclusive('\n');
    let header = lines.next().unwrap_or("").trim_end_matches(['\n', '\r']);
    if header != spec.header() {
        return Err(back("its columns are not this sweep's (written by another sweep or rollsim version): use another --out or remove it".into()));
    }
    let mut rows: Vec<Row> = Vec::new();
    for line in lines {
        let Some(line) = line.strip_suffix('\n') else {
            continue; // interrupted mid-line
        };
        let Some(fields) = csv_split(line) else {
            continue;
        };
        if fields.len() != spec.columns.len() {
            continue;
        }
        let cell: usize = match fields[0].parse() {
            Ok(c) if c < spec.cells => c,
            _ => return Err(back(format!("`{}` is not a cell of this sweep", fields[0]))),
        };
        let Some(controller) =
            ControllerKind::from_name(&fields[1]).filter(|&k| spec.controller_index(k).is_some())
        else {
            return Err(back(format!(
                "controller `{}` is not one of this sweep's ({})",
                fields[1],
                spec.controller_names()
            )));
        };
        check_row(spec, cell, &fields).map_err(|why| {
            back(format!(
                "the row of cell {cell} ({controller}) {why}: the file was edited; remove it (or the row) and rerun"
            ))
        })?;
        if rows
            .iter()
            .any(|r| r.cell == cell && r.controller == controller)
        {
            return Err(back(format!(
                "cell {cell} ({controller}) has two rows: the file was edited; remove one and rerun"
            )));
        }
        rows.push(Row {
            cell,
            controller,
            line: line.to_string(),
            outcome: CellOutcome::of_fields(spec, &fields),
        });
    }
    Ok(rows)
}

/// Checks a row read back: its swept values are its cell's, no number is
/// NaN or infinite, and the figures of the core's [`FIGURE_RANGES`] are numbers in range.
fn check_row(spec: &SweepSpec, cell: usize, fields: &[String]) -> Result<(), String> {
    for (i, want) in spec.cell_values(cell).iter().enumerate() {
        if fields[2 + i] != *want {
            return Err(format!(
                "has {} = `{}` where the cell's value is `{want}`",
                spec.axes[i].key,
                fields[2 + i]
            ));
        }
    }
    for (name, v) in spec.columns.iter().zip(fields) {
        let lower = v.to_ascii_lowercase();
        let non_finite = v.parse::<f64>().is_ok_and(|x| !x.is_finite())
            || ["nan", "inf", "-inf", "+inf", "infinity", "-infinity"].contains(&lower.as_str());
        if non_finite {
            return Err(format!("has {name} = {v}, not a real number"));
        }
        if FIGURE_RANGES.iter().any(|c| c.0 == name) {
            let x = v
                .parse::<f64>()
                .map_err(|_| format!("has {name} = `{v}`, not a figure a run gives"))?;
            check_figure(name, x).map_err(|e| format!("has {e}"))?;
        }
    }
    Ok(())
}

/// Sorts `rows` by cell, then controller (the sweep's order), and writes
/// `DIR/sweep.csv` all or nothing; returns its path.
pub fn write_rows(dir: &Path, spec: &SweepSpec, rows: &mut [Row]) -> Result<PathBuf, SweepError> {
    rows.sort_by_key(|r| (r.cell, spec.controller_index(r.controller)));
    let mut text = spec.header() + "\n";
    for r in rows.iter() {
        text.push_str(&r.line);
        text.push('\n');
    }
    write_files(dir, &[("sweep.csv", text.into_bytes())])?;
    Ok(dir.join("sweep.csv"))
}
