//! Running a sweep into its folder (resuming one that was interrupted) and
//! joining the folders of its slices.

use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use super::{read_rows, write_rows, Row, SweepError, SweepRequest, SweepSpec};
use crate::control::ControllerKind;
use crate::experiments::output::write_files;
use crate::experiments::parallel::{cores, try_map, workers};
use crate::experiments::progress::Progress;
use crate::experiments::shard::{read_shard, write_shard};

/// A sweep that ran (or a slice of it).
#[derive(Debug)]
pub struct SweepRun {
    /// Its definition (`sweep.json`).
    pub spec: SweepSpec,
    /// Every row in `sweep.csv` now, sorted.
    pub rows: Vec<Row>,
    /// Runs this call ran.
    pub ran: usize,
    /// Runs already in `sweep.csv` (a resumed sweep), skipped.
    pub skipped: usize,
    /// Wall time of the runs \[s].
    pub wall_s: f64,
    /// `sweep.csv`.
    pub csv: PathBuf,
}

impl SweepRun {
    /// Whether every run of the whole sweep is in `sweep.csv` (false for a slice).
    pub fn complete(&self) -> bool {
        self.rows.len() == self.spec.runs
    }
}

/// Runs one cell with one controller: `rollsim run` with its settings,
/// without telemetry.
fn run_cell(
    req: &SweepRequest,
    spec: &SweepSpec,
    cell: usize,
    controller: ControllerKind,
) -> Result<Row, SweepError> {
    let sc = spec.cell_scenario(cell, controller, req.dt)?;
    let mut sim = sc.build().map_err(|e| SweepError::Cell {
        cell,
        controller,
        source: Box::new(e),
    })?;
    sim.set_recording(false);
    sim.run_to_end();
    Ok(Row::of(spec, cell, controller, &sim.summary()))
}

/// Runs the sweep `req` (its slice, with `req.shard`) into `out`: checks
/// every run's scenario before anything is written, then writes
/// `sweep.json`, (`shard.json`) and `sweep.csv`, one row appended as each
/// run finishes, the file sorted at the end. A folder that already holds
/// rows of the same sweep continues it (those runs are skipped); one that
/// holds another sweep or slice is refused.
pub fn run_sweep(
    req: &SweepRequest,
    out: &Path,
    progress: &dyn Progress,
) -> Result<SweepRun, SweepError> {
    let cores = cores();
    match req.jobs {
        Some(jobs) if jobs == 0 || jobs > cores => {
            return Err(SweepError::Jobs { jobs, cores });
        }
        _ => {}
    }
    let jobs = workers(req.jobs);
    let spec = SweepSpec::of(req)?;
    let mine: Vec<(usize, ControllerKind)> = (0..spec.cells)
        .filter(|&c| req.shard.is_none_or(|s| s.contains(c)))
        .flat_map(|c| spec.controllers.iter().map(move |&k| (c, k)))
        .collect();
    // Every run is loaded (validated like the file) before anything is written.
    progress.begin("checking the cells", "runs", mine.len());
    try_map(&mine, jobs, |&(c, k)| {
        spec.cell_scenario(c, k, req.dt)?;
        progress.tick();
        Ok::<_, SweepError>(())
    })?;
    progress.end();
    let io = |verb, path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Io { verb, path, source }
    };
    std::fs::create_dir_all(out).map_err(io("create", out))?;
    let spec_path = out.join("sweep.json");
    if spec_path.exists() && SweepSpec::read(out)? != spec {
        return Err(SweepError::OtherSweep { path: spec_path });
    }
    let had = read_shard(out)?;
    if spec_path.exists() && had != req.shard {
        return Err(SweepError::OtherSlice {
            dir: out.to_path_buf(),
            had,
            want: req.shard,
        });
    }
    write_files(out, &[("sweep.json", spec.to_text().into_bytes())])?;
    if let Some(shard) = req.shard {
        write_shard(out, shard)?;
    }
    // Rows already there (a resumed sweep).
    let csv = out.join("sweep.csv");
    let mut rows = if csv.exists() {
        read_rows(&csv, &spec)?
    } else {
        Vec::new()
    };
    let done: HashSet<(usize, ControllerKind)> =
        rows.iter().map(|r| (r.cell, r.controller)).collect();
    let todo: Vec<(usize, ControllerKind)> =
        mine.into_iter().filter(|r| !done.contains(r)).collect();
    let skipped = rows.len();
    // The rows that are there, then each new one as it finishes.
    write_rows(out, &spec, &mut rows)?;
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv)
        .map_err(io("write", &csv))?;
    let appender = Mutex::new(std::io::BufWriter::new(file));
    progress.begin("sweep", "runs", todo.len());
    let start = Instant::now();
    let new = try_map(&todo, jobs, |&(cell, controller)| {
        let row = run_cell(req, &spec, cell, controller)?;
        if let Ok(mut w) = appender.lock() {
            writeln!(w, "{}", row.line)
                .and_then(|_| w.flush())
                .map_err(io("write", &csv))?;
        }
        progress.tick();
        Ok::<_, SweepError>(row)
    })?;
    progress.end();
    let wall_s = start.elapsed().as_secs_f64();
    drop(appender);
    let ran = new.len();
    rows.extend(new);
    write_rows(out, &spec, &mut rows)?;
    Ok(SweepRun {
        spec,
        rows,
        ran,
        skipped,
        wall_s,
        csv,
    })
}

/// The joined slices of a sweep.
#[derive(Debug)]
pub struct SweepMerge {
    /// The sweep's definition.
    pub spec: SweepSpec,
    /// Every run's row, sorted.
    pub rows: Vec<Row>,
    /// The `sweep.json` written.
    pub json: PathBuf,
    /// The `sweep.csv` written.
    pub csv: PathBuf,
}

/// Joins the folders `dirs` of one sweep's slices into `out` (which the
/// caller has checked is none of them): the same definition everywhere,
/// every run once, all of them there.
pub fn merge_sweeps(dirs: &[PathBuf], out: &Path) -> Result<SweepMerge, SweepError> {
    let spec = SweepSpec::read(&dirs[0])?;
    let mut rows = Vec::new();
    let mut seen = HashSet::new();
    for d in dirs {
        if SweepSpec::read(d)? != spec {
            return Err(SweepError::SlicesDiffer {
                dir: d.clone(),
                first: dirs[0].clone(),
            });
        }
        for r in read_rows(&d.join("sweep.csv"), &spec)? {
            if !seen.insert((r.cell, r.controller)) {
                return Err(SweepError::InTwoSlices {
                    dir: d.clone(),
                    cell: r.cell,
                    controller: r.controller,
                });
            }
            rows.push(r);
        }
    }
    if rows.len() != spec.runs {
        return Err(SweepError::Incomplete {
            have: rows.len(),
            want: spec.runs,
        });
    }
    write_files(out, &[("sweep.json", spec.to_text().into_bytes())])?;
    let csv = write_rows(out, &spec, &mut rows)?;
    Ok(SweepMerge {
        json: out.join("sweep.json"),
        spec,
        rows,
        csv,
    })
}
