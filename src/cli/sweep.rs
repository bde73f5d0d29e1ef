//! `rollsim sweep SCENARIO --set KEY=START:STOP:STEP|a,b,c ... [--controller
//! a,b,c] [--epsilon E] [--dt S] --out DIR [--jobs N] [--shard K/N]`: the full
//! grid of the `--set` values (the first key outermost) times the
//! controllers, in parallel (rayon). Each run is `rollsim run SCENARIO --set
//! …` with that cell's values (the same loading and simulation code,
//! without telemetry).
//!
//! Writes into DIR:
//! - `sweep.json`: what was swept (the scenario as resolved before the sweep's
//!   values, the keys and their values, the controllers, dt, the columns,
//!   rollsim's version and git commit);
//! - `sweep.csv`: one row per cell and controller (cell-major, controllers in
//!   the order given): `cell`, `controller`, the swept values, then every
//!   metric of the run's summary (nested ones as `controller_stats.samples`;
//!   not the wall time nor the event list);
//! - for two swept keys: `heatmap_<metric>_<controller>.png` and `.svg` of
//!   `max_abs_r`, `outcome` (upright / lift / rollover) and, with a
//!   controller, `override_fraction` (more keys: the worst over the others).
//!
//! A sweep whose `sweep.csv` already holds rows continues: those runs are
//! skipped (the rows are appended as runs finish, and the file is sorted
//! when the sweep is complete). With `--shard K/N` only the K-th of N slices
//! of the cells runs and no heatmap is drawn; `rollsim merge` joins the
//! slices into the files one unsharded sweep writes, byte for byte.

use std::collections::{BTreeMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context};
use rayon::prelude::*;
use rollsim_core::control::ControllerKind;
use rollsim_core::experiments::output::write_files;
use rollsim_core::numfmt::Short;
use rollsim_core::scenario::Setting;

use super::choices::ControllerArg;
use rollsim_core::sim::{check_figure, Summary, FIGURE_RANGES};
use serde::{Deserialize, Serialize};

use super::heatmap::{Heatmap, Scale};
use super::progress::Progress;
use super::run::{load_edited, load_with_edits, simulate};
use super::scenario_args::ScenarioEdits;
use super::shard::Shard;

/// Most values of one swept key.
pub const MAX_AXIS_VALUES: usize = 10_000;
/// Most cells of a sweep (the product of the keys' value counts).
pub const MAX_CELLS: usize = 1_000_000;

/// Arguments of `rollsim sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// A swept key (repeatable): `KEY=START:STOP:STEP` (STOP included),
    /// `KEY=a,b,c` or a single `KEY=VALUE`; values are validated like the file.
    #[arg(
        long = "set",
        value_name = "KEY=START:STOP:STEP|a,b,c",
        required = true
    )]
    pub set: Vec<Axis>,
    /// Controllers to run every cell with, comma separated (none,
    /// rac-discrete, rac-predictive, rac-backup; default: the scenario's,
    /// after the cell's `--set`s).
    #[arg(long, value_name = "KIND,...", value_delimiter = ',', value_enum)]
    pub controller: Vec<ControllerArg>,
    /// Boundary-layer width ε of the controllers (not applied to `none`).
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// Physics step in seconds (sets the scenario's `sim.dt`).
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run only the K-th of N deterministic slices of the cells (join with `rollsim merge`).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
}

/// One swept key and its values (as written, each a TOML value).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Axis {
    /// Dotted scenario key.
    pub key: String,
    /// Its values, in sweep order.
    pub values: Vec<String>,
}

/// Decimals written in a number's text (`0.15` → 2), `None` with an exponent.
fn decimals(text: &str) -> Option<usize> {
    if text.contains(['e', 'E']) {
        return None;
    }
    Some(text.split_once('.').map(|(_, d)| d.len()).unwrap_or(0))
}

/// The values of `START:STOP:STEP` (STOP included when the steps reach it),
/// written with as many decimals as the most precise of the three.
fn range_values(key: &str, raw: &str) -> Result<Vec<String>, String> {
    let parts: Vec<&str> = raw.split(':').map(str::trim).collect();
    let bad = |why: &str| format!("`{key}`: `{raw}`: {why}");
    if parts.len() != 3 {
        return Err(bad("a range is START:STOP:STEP, e.g. 60:100:10"));
    }
    let mut nums = [0.0; 3];
    for (n, p) in nums.iter_mut().zip(&parts) {
        *n = p
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("`{p}` is not a finite number")))?;
    }
    let [start, stop, step] = nums;
    if step == 0.0 || (stop - start) * step < 0.0 {
        return Err(bad("STEP must be non-zero and go from START towards STOP"));
    }
    let steps = ((stop - start) / step * (1.0 + 1e-12) + 1e-9).floor();
    if steps + 1.0 > MAX_AXIS_VALUES as f64 {
        return Err(bad(&format!(
            "{} values; at most {MAX_AXIS_VALUES} per key",
            steps + 1.0
        )));
    }
    let dec = parts
        .iter()
        .map(|p| decimals(p))
        .collect::<Option<Vec<_>>>();
    Ok((0..=steps as usize)
        .map(|i| {
            let v = start + i as f64 * step;
            match &dec {
                Some(d) => {
                    let s = format!("{v:.*}", d.iter().copied().max().unwrap_or(0));
                    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
                        s[1..].to_string()
                    } else {
                        s
                    }
                }
                None => format!("{v:e}"),
            }
        })
        .collect())
}

impl std::str::FromStr for Axis {
    type Err = String;
    /// Parses `KEY=START:STOP:STEP`, `KEY=a,b,c` or `KEY=VALUE`.
    fn from_str(s: &str) -> Result<Self, String> {
        let (key, raw) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}`: a swept key is KEY=START:STOP:STEP, KEY=a,b,c or KEY=VALUE, e.g. vehicle.h=1.2:1.8:0.2"))?;
        let (key, raw) = (key.trim(), raw.trim());
        let values: Vec<String> = if raw.starts_with(['[', '"', '\'']) {
            vec![raw.to_string()]
        } else if raw.contains(':') {
            range_values(key, raw)?
        } else {
            raw.split(',').map(|v| v.trim().to_string()).collect()
        };
        if values.len() > MAX_AXIS_VALUES {
            return Err(format!(
                "`{key}`: {} values; at most {MAX_AXIS_VALUES} per key",
                values.len()
            ));
        }
        for (i, v) in values.iter().enumerate() {
            if v.is_empty() {
                return Err(format!("`{key}`: `{raw}` has an empty value"));
            }
            if values[..i].contains(v) {
                return Err(format!(
                    "`{key}`: `{v}` is listed twice (each value is one cell)"
                ));
            }
            format!("{key}={v}").parse::<Setting>()?;
        }
        Ok(Self {
            key: key.to_string(),
            values,
        })
    }
}

/// `sweep.json`: everything that defines a sweep (equal for every shard).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// rollsim's version.
    pub rollsim_version: String,
    /// The git commit the binary was built from.
    pub git_commit: String,
    /// The scenario file.
    pub scenario: PathBuf,
    /// The scenario as resolved before the sweep's values (TOML).
    pub scenario_toml: String,
    /// Physics step \[s] (the scenario's or `--dt`; a swept `sim.dt` is in the rows).
    pub dt: f64,
    /// The swept keys, the first outermost.
    pub axes: Vec<Axis>,
    /// The controllers every cell runs with.
    pub controllers: Vec<ControllerKind>,
    /// No `--controller`: each cell runs the scenario's controller (after
    /// its `--set`s, so `controller.kind` and its keys can be swept too).
    pub controller_from_scenario: bool,
    /// ε of the controllers.
    pub epsilon: Option<f64>,
    /// Cells (grid points).
    pub cells: usize,
    /// Runs (cells × controllers).
    pub runs: usize,
    /// The columns of `sweep.csv`.
    pub columns: Vec<String>,
}

/// `shard.json` of a sharded sweep or campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardFile {
    /// Which slice this folder holds.
    pub shard: Shard,
}

/// Summary fields that are not a sweep metric: the wall time (not
/// reproducible), the event list, and names the row holds already.
const NOT_METRICS: [&str; 4] = ["wall_time_s", "events", "scenario", "controller"];

/// A summary's scalar fields by flattened name (`controller_stats.samples`).
fn flatten(prefix: &str, v: &serde_json::Value, out: &mut BTreeMap<String, serde_json::Value>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, v) in m {
                if prefix.is_empty() && NOT_METRICS.contains(&k.as_str()) {
                    continue;
                }
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, v, out);
            }
        }
        serde_json::Value::Array(_) => {}
        v => {
            out.insert(prefix.to_string(), v.clone());
        }
    }
}

/// The metric columns of a summary (`divergence` always, last).
fn metric_columns(s: &Summary) -> anyhow::Result<Vec<String>> {
    let mut m = BTreeMap::new();
    flatten("", &serde_json::to_value(s)?, &mut m);
    let mut cols: Vec<String> = m.into_keys().filter(|k| k != "divergence").collect();
    cols.push("divergence".into());
    Ok(cols)
}

/// A CSV field: quoted when it holds a comma, quote or line break.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Splits one CSV line into its fields (RFC 4180 quotes); `None` when a quote is unclosed.
pub fn csv_split(line: &str) -> Option<Vec<String>> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cur.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => cur.push(c),
            (false, '"') if cur.is_empty() => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut cur)),
            (false, c) => cur.push(c),
        }
    }
    if quoted {
        return None;
    }
    fields.push(cur);
    Some(fields)
}

fn json_field(v: Option<&serde_json::Value>) -> String {
    match v {
        None | Some(serde_json::Value::Null) => String::new(),
        Some(serde_json::Value::String(s)) => csv_field(s),
        Some(v) => v.to_string(),
    }
}

impl SweepSpec {
    /// The values of cell `cell` (mixed radix, the last key fastest).
    pub fn cell_values(&self, mut cell: usize) -> Vec<&str> {
        let mut v = vec![""; self.axes.len()];
        for (slot, axis) in v.iter_mut().zip(&self.axes).rev() {
            *slot = &axis.values[cell % axis.values.len()];
            cell /= axis.values.len();
        }
        v
    }

    /// The `--set`s of cell `cell` and controller `controller`.
    pub fn edits(&self, cell: usize, controller: &str) -> anyhow::Result<ScenarioEdits> {
        let set = self
            .axes
            .iter()
            .zip(self.cell_values(cell))
            .map(|(a, v)| {
                format!("{}={v}", a.key)
                    .parse::<Setting>()
                    .map_err(anyhow::Error::msg)
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let kind = ControllerKind::from_name(controller).with_context(|| {
            format!(
                "controller `{controller}`: allowed are {}",
                ControllerKind::names()
            )
        })?;
        Ok(ScenarioEdits {
            set,
            controller: (!self.controller_from_scenario).then_some(ControllerArg(kind)),
            epsilon: self.epsilon.filter(|_| kind != ControllerKind::None),
        })
    }

    /// The CSV header line (without the line break).
    pub fn header(&self) -> String {
        self.columns
            .iter()
            .map(|c| csv_field(c))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// Position of `controller` in the sweep's list (the rows' order).
    pub fn controller_index(&self, controller: &str) -> Option<usize> {
        self.controllers.iter().position(|c| c.name() == controller)
    }

    /// One row of `sweep.csv` (without the line break).
    fn row(&self, cell: usize, controller: &str, s: &Summary) -> anyhow::Result<String> {
        let mut m = BTreeMap::new();
        flatten("", &serde_json::to_value(s)?, &mut m);
        let mut fields = vec![cell.to_string(), csv_field(controller)];
        fields.extend(self.cell_values(cell).iter().map(|v| csv_field(v)));
        let skip = 2 + self.axes.len();
        fields.extend(self.columns[skip..].iter().map(|c| json_field(m.get(c))));
        Ok(fields.join(","))
    }

    /// Reads `DIR/sweep.json`.
    pub fn read(dir: &Path) -> anyhow::Result<Self> {
        let path = dir.join("sweep.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not a sweep.json", path.display()))
    }

    /// `sweep.json` as written (pretty JSON with a final line break).
    pub fn to_text(&self) -> anyhow::Result<String> {
        Ok(serde_json::to_string_pretty(self)? + "\n")
    }
}

/// A row of `sweep.csv`: its run and its line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Row {
    /// Cell index.
    pub cell: usize,
    /// Controller.
    pub controller: String,
    /// The whole line (no line break).
    pub line: String,
}

/// Reads the complete rows of a `sweep.csv` written for `spec` (a
/// half-written last line of an interrupted sweep is dropped). The header
/// must be `spec`'s.
pub fn read_rows(path: &Path, spec: &SweepSpec) -> anyhow::Result<Vec<Row>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.split_inclusive('\n');
    let header = lines.next().unwrap_or("").trim_end_matches(['\n', '\r']);
    if header != spec.header() {
        bail!(
            "{}: its columns are not this sweep's (written by another sweep or rollsim version): use another --out or remove it",
            path.display()
        );
    }
    let mut rows = Vec::new();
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
            _ => bail!(
                "{}: `{}` is not a cell of this sweep",
                path.display(),
                fields[0]
            ),
        };
        if spec.controller_index(&fields[1]).is_none() {
            bail!(
                "{}: controller `{}` is not one of this sweep's ({})",
                path.display(),
                fields[1],
                spec.controllers
                    .iter()
                    .map(|c| c.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        check_row(spec, cell, &fields).map_err(|why| {
            anyhow::anyhow!(
                "{}: the row of cell {cell} ({}) {why}: the file was edited; remove it (or the row) and rerun",
                path.display(),
                fields[1]
            )
        })?;
        if rows
            .iter()
            .any(|r: &Row| r.cell == cell && r.controller == fields[1])
        {
            bail!(
                "{}: cell {cell} ({}) has two rows: the file was edited; remove one and rerun",
                path.display(),
                fields[1]
            );
        }
        rows.push(Row {
            cell,
            controller: fields[1].clone(),
            line: line.to_string(),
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

/// Writes `DIR/sweep.csv` (rows sorted by cell, then controller, through a
/// temporary file) and, for a complete sweep, the heatmaps.
pub fn write_results(
    dir: &Path,
    spec: &SweepSpec,
    rows: &mut [Row],
    complete: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    rows.sort_by_key(|r| (r.cell, spec.controller_index(&r.controller)));
    let mut text = spec.header() + "\n";
    for r in rows.iter() {
        text.push_str(&r.line);
        text.push('\n');
    }
    let path = dir.join("sweep.csv");
    write_files(dir, &[("sweep.csv", text.into_bytes())])?;
    let mut written = vec![path];
    if complete {
        written.extend(write_heatmaps(dir, spec, rows)?);
    }
    Ok(written)
}

/// The heatmaps of a complete sweep with at least two swept keys (the first
/// two with more than one value; the worst over the other keys).
pub fn write_heatmaps(dir: &Path, spec: &SweepSpec, rows: &[Row]) -> anyhow::Result<Vec<PathBuf>> {
    let swept: Vec<usize> = (0..spec.axes.len())
        .filter(|&i| spec.axes[i].values.len() > 1)
        .collect();
    let [ax, ay] = match swept[..] {
        [a, b, ..] => [a, b],
        _ => return Ok(Vec::new()),
    };
    let others: Vec<&str> = swept[2..]
        .iter()
        .map(|&i| spec.axes[i].key.as_str())
        .collect();
    let col = |name: &str| spec.columns.iter().position(|c| c == name);
    let (Some(c_r), Some(c_lift), Some(c_roll), Some(c_ovr), Some(c_end)) = (
        col("max_abs_r"),
        col("wheel_lift"),
        col("rolled_over"),
        col("override_fraction"),
        col("end_reason"),
    ) else {
        bail!("sweep.csv lacks a summary column the heatmaps need");
    };
    let (nx, ny) = (spec.axes[ax].values.len(), spec.axes[ay].values.len());
    let index_of = |cell: usize, axis: usize| {
        let inner: usize = spec.axes[axis + 1..]
            .iter()
            .map(|a| a.values.len())
            .product();
        cell / inner % spec.axes[axis].values.len()
    };
    let mut written = Vec::new();
    for controller in spec.controllers.iter().map(|c| c.name()) {
        let mut grids = vec![vec![vec![None::<f64>; ny]; nx]; 3];
        for r in rows.iter().filter(|r| r.controller == controller) {
            let f = csv_split(&r.line).unwrap_or_default();
            let num = |c: usize| f.get(c).and_then(|v| v.parse::<f64>().ok());
            let outcome = if f.get(c_end).is_some_and(|e| e == "diverged") {
                3.0
            } else if f.get(c_roll).is_some_and(|v| v == "true") {
                2.0
            } else if f.get(c_lift).is_some_and(|v| v == "true") {
                1.0
            } else {
                0.0
            };
            let (i, j) = (index_of(r.cell, ax), index_of(r.cell, ay));
            for (g, v) in grids.iter_mut().zip([num(c_r), Some(outcome), num(c_ovr)]) {
                if let Some(v) = v {
                    let slot = &mut g[i][j];
                    *slot = Some(slot.map_or(v, |o: f64| o.max(v)));
                }
            }
        }
        let worst = if others.is_empty() {
            String::new()
        } else {
            format!(", worst over {}", others.join(", "))
        };
        let name = spec
            .scenario
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let metrics = [
            ("max_abs_r", "max |R|", Scale::Continuous { max: 1.0 }),
            ("outcome", "outcome", Scale::Outcome),
            (
                "override_fraction",
                "override fraction",
                Scale::Continuous { max: 1.0 },
            ),
        ];
        for ((metric, label, scale), values) in metrics.into_iter().zip(grids) {
            if metric == "override_fraction" && controller == "none" {
                continue;
            }
            let scale = match scale {
                Scale::Continuous { .. } if metric == "override_fraction" => Scale::Continuous {
                    max: values
                        .iter()
                        .flatten()
                        .flatten()
                        .fold(0.0f64, |a, &b| a.max(b))
                        .max(1e-3),
                },
                s => s,
            };
            let hm = Heatmap {
                title: format!("{name}: {label}, controller {controller}{worst}"),
                x_label: spec.axes[ax].key.clone(),
                y_label: spec.axes[ay].key.clone(),
                xs: spec.axes[ax].values.clone(),
                ys: spec.axes[ay].values.clone(),
                values,
                scale,
            };
            let stem = dir.join(format!("heatmap_{metric}_{controller}"));
            hm.write(&stem)?;
            written.push(stem.with_extension("png"));
            written.push(stem.with_extension("svg"));
        }
    }
    Ok(written)
}

/// Builds the sweep's definition (checks the keys, the controllers and the
/// scenario; loads the scenario once for the columns).
pub fn spec_of(args: &Args) -> anyhow::Result<SweepSpec> {
    let mut seen = HashSet::new();
    for a in &args.set {
        if !seen.insert(a.key.as_str()) {
            bail!("--set {}: the key is swept twice", a.key);
        }
        if a.key == "controller.kind" {
            bail!("--set controller.kind: sweep controllers with --controller a,b,c (each a row of every cell)");
        }
    }
    let cells = args
        .set
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
        .filter(|&n| n <= MAX_CELLS)
        .with_context(|| format!("the grid has more than {MAX_CELLS} cells"))?;
    let (base, prov) = load_with_edits(&args.scenario, &ScenarioEdits::default(), args.dt)?;
    let controllers = if args.controller.is_empty() {
        vec![base.file().controller.kind()]
    } else {
        args.controller.iter().map(|c| c.0).collect()
    };
    let mut seen = HashSet::new();
    for c in &controllers {
        if !seen.insert(*c) {
            bail!("--controller {c}: listed twice");
        }
    }
    if let Some(e) = args.epsilon {
        if controllers.iter().all(|&c| c == ControllerKind::None) {
            bail!(
                "--epsilon {}: every run of this sweep has no controller, so ε would change nothing (give --controller KIND)",
                Short(e)
            );
        }
    }
    let sim = base.build()?;
    let mut columns = vec!["cell".to_string(), "controller".to_string()];
    columns.extend(args.set.iter().map(|a| a.key.clone()));
    columns.extend(metric_columns(&sim.summary())?);
    Ok(SweepSpec {
        rollsim_version: prov.rollsim_version,
        git_commit: prov.git_commit,
        scenario: args.scenario.clone(),
        scenario_toml: prov.scenario_toml,
        dt: prov.dt,
        axes: args.set.clone(),
        runs: cells * controllers.len(),
        controllers,
        controller_from_scenario: args.controller.is_empty(),
        epsilon: args.epsilon,
        cells,
        columns,
    })
}

/// Runs one cell with one controller: `rollsim run` with its `--set`s.
fn run_cell(
    args: &Args,
    spec: &SweepSpec,
    cell: usize,
    controller: &str,
) -> anyhow::Result<String> {
    let ov = spec.edits(cell, controller)?;
    let sc = load_edited(&args.scenario, &ov, args.dt)?;
    let (_, summary) = simulate(&sc, false, false)?;
    spec.row(cell, controller, &summary)
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match args.jobs {
        Some(0) => bail!("--jobs 0: give at least one worker"),
        Some(n) if n > cores => bail!(
            "--jobs {n}: this machine has {cores} core(s); give 1 to {cores} (the default is all of them)"
        ),
        _ => {}
    }
    let spec = spec_of(&args)?;
    let mine: Vec<(usize, &str)> = (0..spec.cells)
        .filter(|&c| args.shard.is_none_or(|s| s.contains(c)))
        .flat_map(|c| spec.controllers.iter().map(move |k| (c, k.name())))
        .collect();
    // Every run is loaded (validated like the file) before anything is written.
    let checking = Progress::new("checking the cells", "runs", mine.len());
    mine.par_iter()
        .map(|&(c, k)| {
            let ov = spec.edits(c, k)?;
            let r = load_edited(&args.scenario, &ov, args.dt)
                .map(|_| ())
                .with_context(|| format!("cell {c} ({k})"));
            checking.inc();
            r
        })
        .collect::<anyhow::Result<Vec<()>>>()?;
    checking.finish();
    let dir = &args.out;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let spec_path = dir.join("sweep.json");
    if spec_path.exists() {
        let old = SweepSpec::read(dir)?;
        if old != spec {
            bail!(
                "{}: another sweep was run here (its scenario, keys, controllers or rollsim build differ): use another --out or remove it",
                spec_path.display()
            );
        }
    }
    let shard_path = dir.join("shard.json");
    let had_shard = std::fs::read_to_string(&shard_path)
        .ok()
        .and_then(|t| serde_json::from_str::<ShardFile>(&t).ok())
        .map(|f| f.shard);
    if spec_path.exists() && had_shard != args.shard {
        let name =
            |s: Option<Shard>| s.map_or("the whole sweep".to_string(), |s| format!("shard {s}"));
        bail!(
            "{}: holds {}, not {}: use another --out",
            dir.display(),
            name(had_shard),
            name(args.shard)
        );
    }
    std::fs::write(&spec_path, spec.to_text()?)
        .with_context(|| format!("cannot write {}", spec_path.display()))?;
    if let Some(shard) = args.shard {
        let text = serde_json::to_string_pretty(&ShardFile { shard })? + "\n";
        std::fs::write(&shard_path, text)
            .with_context(|| format!("cannot write {}", shard_path.display()))?;
    }
    // Rows already there (a resumed sweep).
    let csv_path = dir.join("sweep.csv");
    let mut rows = if csv_path.exists() {
        read_rows(&csv_path, &spec)?
    } else {
        Vec::new()
    };
    let done: HashSet<(usize, String)> = rows
        .iter()
        .map(|r| (r.cell, r.controller.clone()))
        .collect();
    let jobs: Vec<(usize, &str)> = mine
        .into_iter()
        .filter(|(c, k)| !done.contains(&(*c, k.to_string())))
        .collect();
    let skipped = rows.len();
    // The rows that are there, then each new one as it finishes.
    write_results(dir, &spec, &mut rows, false)?;
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv_path)
        .with_context(|| format!("cannot write {}", csv_path.display()))?;
    let out = Mutex::new(std::io::BufWriter::new(file));
    let progress = Progress::new("sweep", "runs", jobs.len());
    let start = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()?;
    let results: Vec<anyhow::Result<Row>> = pool.install(|| {
        jobs.par_iter()
            .map(|&(cell, controller)| {
                let line = run_cell(&args, &spec, cell, controller)
                    .with_context(|| format!("cell {cell} ({controller})"))?;
                {
                    let mut w = out.lock().map_err(|_| anyhow::anyhow!("writer poisoned"))?;
                    writeln!(w, "{line}")?;
                    w.flush()?;
                }
                progress.inc();
                Ok(Row {
                    cell,
                    controller: controller.to_string(),
                    line,
                })
            })
            .collect()
    });
    progress.finish();
    drop(out);
    for r in results {
        rows.push(r?);
    }
    let written = write_results(dir, &spec, &mut rows, args.shard.is_none())?;
    let heatmaps = written.len() - 1;
    println!(
        "sweep {}: {} cell(s) × {} controller(s){}: ran {} run(s) in {:.2} s{}; wrote {}{}",
        spec.scenario.display(),
        spec.cells,
        spec.controllers.len(),
        args.shard
            .map(|s| format!(", shard {s}"))
            .unwrap_or_default(),
        jobs.len(),
        start.elapsed().as_secs_f64(),
        if skipped > 0 {
            format!(" ({skipped} already in sweep.csv, skipped)")
        } else {
            String::new()
        },
        written[0].display(),
        if heatmaps > 0 {
            format!(" and {heatmaps} heatmap file(s)")
        } else {
            String::new()
        }
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_stop_and_keep_the_decimals_written() {
        let a: Axis = "vehicle.h=1.2:1.8:0.15".parse().unwrap();
        assert_eq!(a.values, ["1.20", "1.35", "1.50", "1.65", "1.80"]);
        let a: Axis = "initial.speed_kmh=60:100:10".parse().unwrap();
        assert_eq!(a.values, ["60", "70", "80", "90", "100"]);
        let a: Axis = "x=1:-1:-0.5".parse().unwrap();
        assert_eq!(a.values, ["1.0", "0.5", "0.0", "-0.5", "-1.0"]);
        let a: Axis = "controller.kind=none,rac-discrete".parse().unwrap();
        assert_eq!(a.values, ["none", "rac-discrete"]);
    }

    #[test]
    fn bad_axes_name_the_key() {
        for (s, want) in [
            (
                "vehicle.h=1:2:0",
                "`vehicle.h`: `1:2:0`: STEP must be non-zero",
            ),
            (
                "vehicle.h=2:1:0.1",
                "STEP must be non-zero and go from START towards STOP",
            ),
            (
                "vehicle.h=1:x:0.1",
                "`vehicle.h`: `1:x:0.1`: `x` is not a finite number",
            ),
            ("vehicle.h=1:2", "a range is START:STOP:STEP"),
            ("vehicle.h=1,,2", "`vehicle.h`: `1,,2` has an empty value"),
            ("vehicle.h=0:1e6:1", "at most 10000 per key"),
        ] {
            let e = s.parse::<Axis>().unwrap_err();
            assert!(e.contains(want), "{s}: {e}");
        }
    }

    #[test]
    fn csv_fields_round_trip() {
        let fields = ["a", "b,c", "say \"hi\"", ""];
        let line: Vec<String> = fields.iter().map(|f| csv_field(f)).collect();
        assert_eq!(csv_split(&line.join(",")).unwrap(), fields);
        assert_eq!(csv_split("\"open"), None);
    }
}
