//! The figures of rollsim runs (plotters; PNG, SVG and PDF): the paper's
//! Fig. 5 (trajectory) and Fig. 6 (R and the steering), sized in points for
//! a two-column paper. Shared by `rollsim plot`, `compare-controllers` and
//! `replay --compare`; the run data comes from the core's run folder and
//! summary (override intervals from its events, [`Summary::override_intervals`]).
//!
//! Text is drawn by plotters (PNG: the system's "sans-serif" font through
//! fontconfig, DejaVu Sans on Debian; SVG: `font-family="sans-serif"`; PDF:
//! the standard Helvetica and Symbol fonts, see [`pdf`]), subscripts by [`rich`].

pub mod figures;
pub mod pdf;
pub mod rich;

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use rollsim_core::sim::{read_csv, Simulation, SteeringMode, Summary, TelemetryRow};
use rollsim_core::world::Course;

pub use self::figures::{err, range, write_figure, Rollover, Trajectory};
use rollsim_core::experiments::run_folder::Provenance;

/// A figure file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Raster, at `--dpi`.
    Png,
    /// Vector (plotters' SVG backend).
    Svg,
    /// Vector, one page (rollsim's minimal PDF writer).
    Pdf,
}

impl Format {
    /// The file extension.
    pub fn ext(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
            Format::Pdf => "pdf",
        }
    }
}

/// One column of a two-column paper \[pt].
pub const COLUMN_PT: f64 = 252.0;

/// One run's data for the figures.
#[derive(Clone, Debug, Default)]
pub struct RunData {
    /// Legend label (controller and ε, or `--label`).
    pub label: String,
    /// Controller name from summary.json (`none` if unknown).
    pub controller: String,
    /// ε from summary.json.
    pub epsilon: Option<f64>,
    /// Steering ratio (steering-wheel / road-wheel angle): the vehicle's, or
    /// the median ratio in the telemetry.
    pub steering_ratio: f64,
    /// Time \[s].
    pub t: Vec<f64>,
    /// x \[m].
    pub x: Vec<f64>,
    /// y \[m].
    pub y: Vec<f64>,
    /// Rollover coefficient.
    pub rollover_coefficient: Vec<f64>,
    /// Driver's road-wheel angle \[rad].
    pub delta_drv: Vec<f64>,
    /// Commanded road-wheel angle \[rad].
    pub delta_cmd: Vec<f64>,
    /// The course, if scene.json was there.
    pub course: Option<Course>,
    /// Scenario name (summary.json), empty if unknown.
    pub scenario: String,
    /// The scenario's description (its provenance), if known.
    pub description: Option<String>,
    /// Overall vehicle width \[m] (its provenance), if known.
    pub vehicle_width: Option<f64>,
    /// Intervals \[s] in which the RAC overrode the driver (the summary's
    /// [`Summary::override_intervals`]; the telemetry's `mode` only for a
    /// folder without `summary.json`).
    pub overrides: Vec<(f64, f64)>,
}

impl RunData {
    /// The figures' data of a finished simulation (its telemetry, vehicle,
    /// course and override intervals).
    pub fn of_simulation(
        sim: &Simulation,
        label: &str,
        controller: &str,
        epsilon: Option<f64>,
    ) -> Self {
        let rows = sim.telemetry();
        RunData {
            label: label.to_owned(),
            controller: controller.to_owned(),
            epsilon,
            steering_ratio: sim.model().params().steering_ratio,
            t: rows.iter().map(|r| r.t).collect(),
            x: rows.iter().map(|r| r.x).collect(),
            y: rows.iter().map(|r| r.y).collect(),
            rollover_coefficient: rows.iter().map(|r| r.rollover_coefficient).collect(),
            delta_drv: rows.iter().map(|r| r.delta_drv).collect(),
            delta_cmd: rows.iter().map(|r| r.delta_cmd).collect(),
            course: Some(sim.course().clone()),
            vehicle_width: Some(sim.model().params().width),
            overrides: sim.summary().override_intervals(),
            ..RunData::default()
        }
    }
}

/// The figures' data from typed telemetry rows (the steering ratio is the
/// median of steering-wheel / road-wheel angle where the driver steers).
pub fn run_data(rows: &[TelemetryRow]) -> anyhow::Result<RunData> {
    if rows.is_empty() {
        bail!("no telemetry rows");
    }
    let mut ratio: Vec<f64> = rows
        .iter()
        .filter(|r| r.delta_drv.abs() > 1e-4)
        .map(|r| r.steer_drv / r.delta_drv)
        .collect();
    let steering_ratio = if ratio.is_empty() {
        20.0
    } else {
        ratio.sort_by(f64::total_cmp);
        ratio[ratio.len() / 2]
    };
    Ok(RunData {
        steering_ratio,
        t: rows.iter().map(|r| r.t).collect(),
        x: rows.iter().map(|r| r.x).collect(),
        y: rows.iter().map(|r| r.y).collect(),
        rollover_coefficient: rows.iter().map(|r| r.rollover_coefficient).collect(),
        delta_drv: rows.iter().map(|r| r.delta_drv).collect(),
        delta_cmd: rows.iter().map(|r| r.delta_cmd).collect(),
        overrides: override_intervals(rows),
        controller: "none".into(),
        ..RunData::default()
    })
}

/// The intervals \[s] in which `mode` is `override`, from the first such row
/// to the first row after it (for telemetry without its summary).
pub fn override_intervals(rows: &[TelemetryRow]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = None;
    for r in rows {
        match (r.mode, start) {
            (SteeringMode::Override, None) => start = Some(r.t),
            (SteeringMode::Driver, Some(s)) => {
                out.push((s, r.t));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(last)) = (start, rows.last()) {
        out.push((s, last.t));
    }
    out
}

/// `summary.json` as `rollsim run` writes it: the typed summary and, if
/// there, its provenance.
#[derive(serde::Deserialize)]
struct SummaryJson {
    #[serde(flatten)]
    summary: Summary,
    provenance: Option<Provenance>,
}

/// The `description` of a scenario's TOML text, if it has one.
fn description(scenario_toml: &str) -> Option<String> {
    let v: toml::Value = toml::from_str(scenario_toml).ok()?;
    v.get("description")?.as_str().map(str::to_owned)
}

/// The legend label of a run without `--label`.
pub fn default_label(controller: &str, epsilon: Option<f64>) -> String {
    match (controller, epsilon) {
        ("none", _) => "no controller".to_string(),
        (c, Some(e)) => format!("{c}, ε = {e}"),
        (c, None) => c.to_string(),
    }
}

/// Loads one output folder.
pub fn load_run(dir: &Path) -> anyhow::Result<RunData> {
    let csv = dir.join("telemetry.csv");
    let rows = read_csv(&csv)?;
    let mut d = run_data(&rows).with_context(|| format!("{}", csv.display()))?;
    let summary = dir.join("summary.json");
    if summary.exists() {
        let text = std::fs::read_to_string(&summary)
            .with_context(|| format!("cannot read {}", summary.display()))?;
        let s: SummaryJson = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a rollsim summary", summary.display()))?;
        s.summary.real().with_context(|| {
            format!(
                "{}: the run diverged, its numbers are not real: nothing to plot",
                dir.display()
            )
        })?;
        d.overrides = s.summary.override_intervals();
        d.controller = s.summary.controller;
        d.epsilon = s.summary.epsilon;
        d.scenario = s.summary.scenario;
        if let Some(p) = s.provenance {
            d.description = description(&p.scenario_toml);
            d.vehicle_width = Some(p.vehicle.width);
            d.steering_ratio = p.vehicle.steering_ratio;
        }
    }
    let scene = dir.join("scene.json");
    if scene.exists() {
        let text = std::fs::read_to_string(&scene)
            .with_context(|| format!("cannot read {}", scene.display()))?;
        d.course = Some(
            serde_json::from_str(&text)
                .with_context(|| format!("{} is not a course", scene.display()))?,
        );
    }
    d.label = default_label(&d.controller, d.epsilon);
    Ok(d)
}

/// The figures' title: `--title`, else the first run's scenario description
/// up to its first `:` or `;` (shortened at a comma to fit), else its name.
pub fn title(runs: &[RunData]) -> String {
    let Some(run) = runs.first() else {
        return String::new();
    };
    let Some(desc) = run.description.as_deref() else {
        return run.scenario.replace('_', " ");
    };
    let mut t = desc.split([':', ';']).next().unwrap_or(desc).trim();
    while t.chars().count() > 48 {
        match t.rfind(", ") {
            Some(i) => t = &t[..i],
            None => break,
        }
    }
    t.to_string()
}

/// Draws Fig. 5 as a PNG `size.0` pixels wide (one column) into `path`.
pub fn draw_trajectory(runs: &[RunData], path: &Path, size: (u32, u32)) -> anyhow::Result<()> {
    let fig = Trajectory {
        runs,
        title: title(runs),
    };
    write_figure(
        &fig,
        path,
        Format::Png,
        COLUMN_PT,
        size.0 as f64 * 72.0 / COLUMN_PT,
    )
}

/// Draws Fig. 6 as a PNG `size.0` pixels wide (one column) into `path`.
pub fn draw_rollover(runs: &[RunData], path: &Path, size: (u32, u32)) -> anyhow::Result<()> {
    let fig = Rollover {
        runs,
        title: title(runs),
    };
    write_figure(
        &fig,
        path,
        Format::Png,
        COLUMN_PT,
        size.0 as f64 * 72.0 / COLUMN_PT,
    )
}

/// A bitmap chart with f64 axes (the replay's comparison figures).
pub type BitmapChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The grid, tick labels and axis descriptions of a bitmap chart.
pub fn draw_axes(
    chart: &mut BitmapChart<'_, '_>,
    x_desc: &str,
    y_desc: &str,
) -> anyhow::Result<()> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .axis_desc_style(("sans-serif", 18))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(err)
}

/// The legend box of a bitmap chart, upper left, with labels of `font_size` px.
pub fn draw_legend<'a, 'b: 'a>(
    chart: &mut BitmapChart<'a, 'b>,
    font_size: u32,
) -> anyhow::Result<()> {
    chart
        .configure_series_labels()
        .label_font(("sans-serif", font_size))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(err)
}

/// One run's curve on a bitmap chart, 2 px wide in its colour, with a legend entry.
pub fn draw_run_line(
    chart: &mut BitmapChart<'_, '_>,
    points: impl IntoIterator<Item = (f64, f64)>,
    color: RGBColor,
    label: String,
) -> anyhow::Result<()> {
    let style = ShapeStyle::from(&color).stroke_width(2);
    chart
        .draw_series(LineSeries::new(points, style))
        .map_err(err)?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
    Ok(())
}

/// Options of [`plot`].
#[derive(Clone, Debug)]
pub struct Options {
    /// Formats to write.
    pub formats: Vec<Format>,
    /// Figure width \[pt].
    pub width_pt: f64,
    /// PNG resolution.
    pub dpi: f64,
    /// Title of both figures (default: [`title`]).
    pub title: Option<String>,
}

/// Writes both figures of `runs` into `out` in every format; returns the paths.
pub fn plot(runs: &[RunData], out: &Path, opts: &Options) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let title = opts.title.clone().unwrap_or_else(|| title(runs));
    let f5 = Trajectory {
        runs,
        title: title.clone(),
    };
    let f6 = Rollover { runs, title };
    let mut written = Vec::new();
    for &format in &opts.formats {
        let p5 = out.join(format!("fig5_trajectory.{}", format.ext()));
        write_figure(&f5, &p5, format, opts.width_pt, opts.dpi)
            .with_context(|| format!("cannot write {}", p5.display()))?;
        let p6 = out.join(format!("fig6_rollover.{}", format.ext()));
        write_figure(&f6, &p6, format, opts.width_pt, opts.dpi)
            .with_context(|| format!("cannot write {}", p6.display()))?;
        written.extend([p5, p6]);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::figures::tick_label;
    use super::*;

    #[test]
    fn run_data_takes_the_columns_and_the_median_steering_ratio() {
        let row = |t: f64, d: f64, mode: SteeringMode| TelemetryRow {
            t,
            y: 1.0,
            rollover_coefficient: 0.5,
            delta_drv: d,
            delta_cmd: d / 2.0,
            steer_drv: 18.0 * d,
            mode,
            ..TelemetryRow::default()
        };
        let (dr, ov) = (SteeringMode::Driver, SteeringMode::Override);
        let d = run_data(&[
            row(0.0, 0.0, dr),
            row(0.001, 0.01, ov),
            row(0.002, 0.02, dr),
        ])
        .unwrap();
        assert_eq!(d.t, vec![0.0, 0.001, 0.002]);
        assert_eq!(d.y, vec![1.0; 3]);
        assert_eq!(d.rollover_coefficient, vec![0.5; 3]);
        assert_eq!(d.delta_cmd, vec![0.0, 0.005, 0.01]);
        assert!((d.steering_ratio - 18.0).abs() < 1e-12);
        assert_eq!(d.overrides, vec![(0.001, 0.002)]);
        assert!(run_data(&[]).is_err());
        let open = override_intervals(&[row(0.0, 0.0, dr), row(0.5, 0.0, ov), row(0.7, 0.0, ov)]);
        assert_eq!(open, vec![(0.5, 0.7)]);
    }

    #[test]
    fn tick_labels_have_no_negative_zero_and_a_real_minus() {
        assert_eq!(tick_label(-0.0, 2.2), "0");
        assert_eq!(tick_label(-1e-17, 2.2), "0");
        assert_eq!(tick_label(-1e-9, 2.2), "0");
        assert_eq!(tick_label(-0.04, 2.2), "−0.04");
        assert_eq!(tick_label(-0.5, 2.2), "−0.5");
        assert_eq!(tick_label(1.0, 2.2), "1.0");
        assert_eq!(tick_label(300.0, 600.0), "300");
        assert_eq!(tick_label(-2.0, 8.0), "−2");
        assert_eq!(tick_label(0.25, 0.5), "0.25");
    }

    #[test]
    fn titles_come_from_the_scenario() {
        let run = |desc: Option<&str>, name: &str| RunData {
            description: desc.map(str::to_owned),
            scenario: name.into(),
            ..RunData::default()
        };
        assert_eq!(
            title(&[run(
                Some("Paper's obstacle course: 3 pylon groups, 100 m apart"),
                "pylon_course"
            )]),
            "Paper's obstacle course"
        );
        assert_eq!(
            title(&[run(
                Some("Ramp steer at 6 deg/s (steering wheel), 80 km/h, until lift-off"),
                "ramp_steer"
            )]),
            "Ramp steer at 6 deg/s (steering wheel), 80 km/h"
        );
        assert_eq!(title(&[run(None, "ramp_steer")]), "ramp steer");
        assert_eq!(default_label("none", None), "no controller");
        assert_eq!(
            default_label("rac-discrete", Some(0.1)),
            "rac-discrete, ε = 0.1"
        );
    }
}
