//! `rollsim compare-controllers SCENARIO [--controllers a,b,c] [--out DIR]`:
//! the same scenario (driver, course, vehicle, actuator) run with every
//! controller, one table printed, written as `compare_controllers.csv`, and
//! a figure `compare_controllers.png` (R over time with ±(1 − ε); the
//! steering-wheel angles, δ^drv solid and δ^cmd dashed).
//!
//! Columns: wheel lifts, rollover, override fraction, RMS override at the
//! steering wheel, minimum margin 1 − |R|, the largest lateral distance
//! from the uncontrolled run's path (at the same x), the authority ceiling
//! (highest |R| of a slow ramp steer on the scenario's preset before the
//! first override, `experiments::adversarial::authority_ceiling_with_actuator`,
//! with the controller's parameters from the scenario) and the CPU time per
//! controller evaluation (thread CPU time around each `sample` call, mean
//! and worst).

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use anyhow::Context;
use rollsim_core::control::ControllerKind;
use rollsim_core::experiments::adversarial::{
    authority_ceiling_with_actuator, wall_clock_s, SampleTiming, TimedController,
};

use super::choices::ControllerArg;
use rollsim_core::scenario::{ControllerSpec, Scenario};
use rollsim_core::sim::Summary;
use rollsim_core::vehicle::Preset;

use super::charts::{draw_rollover, RunData};

/// Arguments of `rollsim compare-controllers`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario file (TOML): its driver, course, vehicle and actuator for every run.
    pub scenario: PathBuf,
    /// Controllers, comma separated (a scenario's own parameters are kept for
    /// the kind it runs; the others get their defaults).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "none,rac-discrete,rac-continuous,rac-predictive,rac-backup"
    )]
    #[arg(value_enum)]
    pub controllers: Vec<ControllerArg>,
    /// Set a key of the scenario, validated like the file (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<rollsim_core::scenario::Setting>,
    /// Output folder (default: out/<scenario-name>/compare-controllers/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Leave out the authority ceiling (a slow ramp steer of up to 60 s per controller).
    #[arg(long)]
    pub no_ceiling: bool,
}

/// Thread CPU time \[s] (Linux: `CLOCK_THREAD_CPUTIME_ID`; elsewhere wall clock).
fn thread_cpu_s() -> f64 {
    #[cfg(target_os = "linux")]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime writes one timespec through a valid pointer.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        if rc == 0 {
            return ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64;
        }
    }
    wall_clock_s()
}

/// One controller's row.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    /// Controller kind.
    pub controller: String,
    /// The run's summary.
    #[serde(skip)]
    pub summary: Summary,
    /// Largest |y − y_none(x)| \[m].
    pub max_lateral_deviation_m: f64,
    /// Authority ceiling (max |R| before the first override; `None`: not measured or no controller).
    pub authority_ceiling: Option<f64>,
    /// Controller evaluation CPU time.
    pub timing: SampleTiming,
}

/// y of the path `(x, y)` (x increasing) at `x`, linearly interpolated, held at the ends.
fn y_at(path: &[(f64, f64)], x: f64) -> f64 {
    let i = path.partition_point(|p| p.0 < x);
    if i == 0 {
        return path.first().map(|p| p.1).unwrap_or(0.0);
    }
    if i >= path.len() {
        return path.last().map(|p| p.1).unwrap_or(0.0);
    }
    let (a, b) = (path[i - 1], path[i]);
    if b.0 - a.0 <= 0.0 {
        return a.1;
    }
    a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
}

/// Runs the scenario with `kind`: the summary, the telemetry for the figure, the timing.
fn run_one(sc: &Scenario) -> anyhow::Result<(Summary, RunData, SampleTiming)> {
    let kind = sc.file().controller.name();
    let mut sim = sc.build()?;
    sim.set_recording(false);
    let timing = Arc::new(Mutex::new(SampleTiming::default()));
    let t2 = timing.clone();
    sim.wrap_controller(move |inner| {
        Box::new(TimedController::new(inner, t2).with_clock(thread_cpu_s))
    });
    let mut data = RunData {
        label: kind.to_string(),
        controller: kind.to_string(),
        epsilon: None,
        steering_ratio: sim.model().params().steering_ratio,
        course: Some(sim.course().clone()),
        ..RunData::default()
    };
    while !sim.is_finished() {
        let s = sim.snapshot();
        data.epsilon = s.epsilon;
        data.t.push(s.t);
        data.x.push(s.x);
        data.y.push(s.y);
        data.rollover_coefficient.push(s.rollover_coefficient);
        data.delta_drv.push(s.delta_drv);
        data.delta_cmd.push(s.delta_cmd);
        sim.step();
    }
    let summary = sim.summary();
    summary
        .real()
        .with_context(|| format!("compare-controllers: the run with {kind}"))?;
    data.overrides = summary.override_intervals();
    if let Some(e) = data.epsilon {
        data.label = format!("{kind} ε = {e}");
    }
    let timing = timing.lock().map(|t| *t).unwrap_or_default();
    Ok((summary, data, timing))
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let base = Scenario::load(&args.scenario)?.with_settings(&args.set)?;
    if args.controllers.is_empty() {
        anyhow::bail!("--controllers: give at least one controller");
    }
    if let Some(twice) = args
        .controllers
        .iter()
        .enumerate()
        .find(|(i, c)| args.controllers[..*i].contains(c))
    {
        anyhow::bail!("--controllers: {} is listed twice", twice.1 .0);
    }
    let order = base.actuator_order()?;
    let preset = base.file().vehicle.preset.unwrap_or(Preset::Truck);
    // Every controller's scenario first, so that a bad name fails before any run.
    let scenarios = args
        .controllers
        .iter()
        .map(|kind| {
            base.with_controller(Some(kind.0), None)
                .with_context(|| format!("--controllers {}", kind.0))
        })
        .collect::<anyhow::Result<Vec<Scenario>>>()?;
    // The uncontrolled path is the reference of the lateral deviation.
    let (_, reference, _) = run_one(&base.with_controller(Some(ControllerKind::None), None)?)?;
    let path: Vec<(f64, f64)> = reference
        .x
        .iter()
        .copied()
        .zip(reference.y.iter().copied())
        .collect();
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    for (kind, sc) in args.controllers.iter().zip(&scenarios) {
        let (summary, data, timing) = run_one(sc)?;
        let dev = data
            .x
            .iter()
            .zip(&data.y)
            .map(|(&x, &y)| (y - y_at(&path, x)).abs())
            .fold(0.0f64, f64::max);
        let ceiling = if args.no_ceiling {
            None
        } else {
            match &sc.file().controller {
                ControllerSpec::None => None,
                spec => Some(authority_ceiling_with_actuator(preset, spec, order)?.max_abs_r),
            }
        };
        rows.push(Row {
            controller: kind.0.name().to_string(),
            summary,
            max_lateral_deviation_m: dev,
            authority_ceiling: ceiling,
            timing,
        });
        figures.push(data);
    }
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("out")
            .join(base.name())
            .join("compare-controllers")
    });
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let header = [
        "controller",
        "lifts",
        "rollover",
        "override_percent",
        "rms_override_deg",
        "min_margin",
        "max_lateral_deviation_m",
        "authority_ceiling",
        "cpu_us_per_eval_mean",
        "cpu_us_per_eval_worst",
    ];
    let mut csv = header.join(",") + "\n";
    println!(
        "compare-controllers: {} (actuator order {}, {} preset for the ceiling)",
        base.name(),
        order.number(),
        match preset {
            Preset::Truck => "truck",
            Preset::TruckHighCg => "truck-high-cg",
        }
    );
    println!(
        "{:<16} {:>5} {:>8} {:>10} {:>10} {:>10} {:>13} {:>9} {:>18}",
        "controller",
        "lifts",
        "rollover",
        "override %",
        "RMS ovr °",
        "min margin",
        "max |Δy| [m]",
        "ceiling",
        "CPU µs/eval (worst)"
    );
    for r in &rows {
        let s = &r.summary;
        let ceiling = r
            .authority_ceiling
            .map(|c| format!("{c:.3}"))
            .unwrap_or_else(|| "-".into());
        let (mean_us, worst_us) = (r.timing.mean_s() * 1e6, r.timing.worst_s * 1e6);
        let cpu = if r.timing.samples > 0 {
            format!("{mean_us:.1} ({worst_us:.0})")
        } else {
            "-".into()
        };
        println!(
            "{:<16} {:>5} {:>8} {:>10.2} {:>10.2} {:>10.3} {:>13.3} {:>9} {:>18}",
            r.controller,
            s.wheel_lift_count,
            if s.rolled_over { "yes" } else { "no" },
            100.0 * s.override_fraction,
            s.rms_override_deg,
            s.min_margin,
            r.max_lateral_deviation_m,
            ceiling,
            cpu
        );
        csv += &format!(
            "{},{},{},{:.4},{:.4},{:.5},{:.4},{},{},{}\n",
            r.controller,
            s.wheel_lift_count,
            s.rolled_over,
            100.0 * s.override_fraction,
            s.rms_override_deg,
            s.min_margin,
            r.max_lateral_deviation_m,
            r.authority_ceiling
                .map(|c| format!("{c:.4}"))
                .unwrap_or_default(),
            if r.timing.samples > 0 {
                format!("{mean_us:.3}")
            } else {
                String::new()
            },
            if r.timing.samples > 0 {
                format!("{worst_us:.1}")
            } else {
                String::new()
            },
        );
    }
    let csv_path = out.join("compare_controllers.csv");
    std::fs::write(&csv_path, csv).with_context(|| format!("writing {}", csv_path.display()))?;
    let png = out.join("compare_controllers.png");
    draw_rollover(&figures, &png, (1400, 700))?;
    println!("wrote {} and {}", csv_path.display(), png.display());
    Ok(())
}
