//! `rollsim plot DIR [DIR2 ...] [--out DIR]`: figures like the paper's Fig. 5
//! and Fig. 6 from the output folders of `rollsim run`.
//!
//! Each DIR must hold `telemetry.csv` (with its header row) and may hold
//! `summary.json` (controller name and ε) and `scene.json` (the course: road
//! and pylons, as `rollsim_core::world::Course`). Several folders overlay,
//! e.g. the same course with no controller, rac-discrete and rac-predictive.
//!
//! - `fig5_trajectory.png`: the path y over x with road edges, lane line and pylons.
//! - `fig6_rollover.png`: above, R over time with the ±(1 − ε) lines; below,
//!   the steering-wheel angles in degrees, δ^drv solid and δ^cmd dashed.
//!
//! Text is drawn by plotters' default `ttf` feature with the system's
//! "sans-serif" font (fontconfig; DejaVu Sans on Debian).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use rollsim_core::sim::{read_csv, TelemetryRow};
use rollsim_core::world::Course;

/// Arguments of `rollsim plot`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output folders of `rollsim run` (telemetry.csv, summary.json, scene.json).
    #[arg(required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the figures (default: the first DIR).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Image size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1400x700", value_parser = super::render::parse_size)]
    pub size: (u32, u32),
}

/// One run's data for the figures.
#[derive(Clone, Debug, Default)]
pub struct RunData {
    /// Legend label (controller and ε).
    pub label: String,
    /// Controller name from summary.json (`none` if unknown).
    pub controller: String,
    /// ε from summary.json.
    pub epsilon: Option<f64>,
    /// Steering ratio (steering-wheel / road-wheel angle), from the telemetry.
    pub steering_ratio: f64,
    /// Columns: t, x, y, R, δ^drv, δ^cmd.
    pub t: Vec<f64>,
    /// x \[m].
    pub x: Vec<f64>,
    /// y \[m].
    pub y: Vec<f64>,
    /// Rollover coefficient.
    pub r: Vec<f64>,
    /// Driver's road-wheel angle \[rad].
    pub delta_drv: Vec<f64>,
    /// Commanded road-wheel angle \[rad].
    pub delta_cmd: Vec<f64>,
    /// The course, if scene.json was there.
    pub course: Option<Course>,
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
        r: rows.iter().map(|r| r.rollover_coefficient).collect(),
        delta_drv: rows.iter().map(|r| r.delta_drv).collect(),
        delta_cmd: rows.iter().map(|r| r.delta_cmd).collect(),
        ..RunData::default()
    })
}

/// Loads one output folder.
pub fn load_run(dir: &Path) -> anyhow::Result<RunData> {
    let csv = dir.join("telemetry.csv");
    let rows = read_csv(&csv)?;
    let mut d = run_data(&rows).with_context(|| format!("{}", csv.display()))?;
    d.controller = "none".into();
    let summary = dir.join("summary.json");
    if let Ok(s) = std::fs::read_to_string(&summary) {
        let v: serde_json::Value = serde_json::from_str(&s)
            .with_context(|| format!("{} is not JSON", summary.display()))?;
        if let Some(c) = v.get("controller").and_then(|c| c.as_str()) {
            d.controller = c.to_string();
        }
        d.epsilon = v.get("epsilon").and_then(|e| e.as_f64());
    }
    let scene = dir.join("scene.json");
    if let Ok(s) = std::fs::read_to_string(&scene) {
        d.course = Some(
            serde_json::from_str(&s)
                .with_context(|| format!("{} is not a course", scene.display()))?,
        );
    }
    d.label = match d.epsilon {
        Some(e) => format!("{} (ε = {e})", d.controller),
        None => d.controller.clone(),
    };
    Ok(d)
}

/// Colours of further runs (after none / rac-discrete / rac-predictive).
const PALETTE: [RGBColor; 5] = [
    RGBColor(0, 150, 80),
    RGBColor(150, 60, 180),
    RGBColor(230, 150, 0),
    RGBColor(0, 160, 170),
    RGBColor(120, 80, 40),
];

fn color_for(controller: &str, i: usize) -> RGBColor {
    match controller {
        "none" => RGBColor(60, 60, 60),
        "rac-discrete" => RGBColor(200, 40, 40),
        "rac-predictive" => RGBColor(30, 90, 200),
        _ => PALETTE[i % PALETTE.len()],
    }
}

/// The range of `values` (finite ones) widened by `pad` of its span on each side.
pub fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        return (lo - 1.0, hi + 1.0);
    }
    let p = pad * (hi - lo);
    (lo - p, hi + p)
}

/// A plotters error as an `anyhow` error.
pub fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("plotting failed: {e}")
}

/// A chart with f64 axes on a PNG bitmap.
pub type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The grid, tick labels and axis descriptions, in the figures' style.
pub fn draw_axes(chart: &mut Chart<'_, '_>, x_desc: &str, y_desc: &str) -> anyhow::Result<()> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .axis_desc_style(("sans-serif", 18))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(err)
}

/// The legend box, upper left, with labels of `font_size` px.
pub fn draw_legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, font_size: u32) -> anyhow::Result<()> {
    chart
        .configure_series_labels()
        .label_font(("sans-serif", font_size))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(err)
}

/// One run's curve, 2 px wide in its colour, with a legend entry.
pub fn draw_run_line(
    chart: &mut Chart<'_, '_>,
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

/// Draws Fig. 5 (trajectories with road and pylons) into `path`.
pub fn draw_trajectory(runs: &[RunData], path: &Path, size: (u32, u32)) -> anyhow::Result<()> {
    let course = runs.iter().find_map(|r| r.course.as_ref());
    let (x0, x1) = range(runs.iter().flat_map(|r| r.x.iter().copied()), 0.0);
    let mut ys: Vec<f64> = runs.iter().flat_map(|r| r.y.iter().copied()).collect();
    if let Some(c) = course {
        ys.push(c.road.left_edge());
        ys.push(c.road.right_edge());
    }
    let (y0, y1) = range(ys.into_iter(), 0.08);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Driven trajectory through the pylon course",
            ("sans-serif", 26),
        )
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    draw_axes(&mut chart, "x position [m]", "y position [m]")?;
    if let Some(c) = course {
        let edge = ShapeStyle::from(&BLACK).stroke_width(2);
        for y in [c.road.left_edge(), c.road.right_edge()] {
            chart
                .draw_series(LineSeries::new([(x0, y), (x1, y)], edge))
                .map_err(err)?;
        }
        for lane in 1..c.road.lanes {
            let y = c.road.right_edge() + lane as f64 * c.road.lane_width;
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, y), (x1, y)],
                    12,
                    10,
                    ShapeStyle::from(&RGBColor(150, 150, 150)).stroke_width(1),
                ))
                .map_err(err)?;
        }
        let orange = RGBColor(240, 120, 0);
        chart
            .draw_series(
                c.pylons
                    .iter()
                    .filter(|p| p.x >= x0 && p.x <= x1)
                    .map(|p| TriangleMarker::new((p.x, p.y), 7, orange.filled())),
            )
            .map_err(err)?
            .label("pylon")
            .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, orange.filled()));
    }
    for (i, run) in runs.iter().enumerate() {
        draw_run_line(
            &mut chart,
            run.x.iter().copied().zip(run.y.iter().copied()),
            color_for(&run.controller, i),
            run.label.clone(),
        )?;
    }
    draw_legend(&mut chart, 16)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Draws Fig. 6 (R over time with the ±(1 − ε) lines; steering-wheel angles) into `path`.
pub fn draw_rollover(runs: &[RunData], path: &Path, size: (u32, u32)) -> anyhow::Result<()> {
    let (t0, t1) = range(runs.iter().flat_map(|r| r.t.iter().copied()), 0.0);
    let root = BitMapBackend::new(path, (size.0, size.1.max(400) * 5 / 4)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let areas = root.split_evenly((2, 1));
    // Upper: R.
    let mut top = ChartBuilder::on(&areas[0])
        .caption(
            "Rollover coefficient and steering angles",
            ("sans-serif", 26),
        )
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, -1.1f64..1.1f64)
        .map_err(err)?;
    draw_axes(&mut top, "time t [s]", "rollover coefficient R [-]")?;
    let mut eps: Vec<f64> = runs.iter().filter_map(|r| r.epsilon).collect();
    eps.sort_by(f64::total_cmp);
    eps.dedup();
    for e in &eps {
        for s in [1.0, -1.0] {
            let y = s * (1.0 - e);
            top.draw_series(DashedLineSeries::new(
                [(t0, y), (t1, y)],
                6,
                6,
                ShapeStyle::from(&BLACK).stroke_width(1),
            ))
            .map_err(err)?;
        }
    }
    if let Some(e) = eps.first() {
        let style = ShapeStyle::from(&BLACK).stroke_width(1);
        top.draw_series(std::iter::once(PathElement::new(
            vec![(t0, 1.0 - e), (t0, 1.0 - e)],
            style,
        )))
        .map_err(err)?
        .label(format!("±(1 − ε), ε = {e}"))
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 8, y), (x + 14, y), (x + 22, y)], style)
        });
    }
    for s in [1.0, -1.0] {
        top.draw_series(LineSeries::new(
            [(t0, s), (t1, s)],
            ShapeStyle::from(&RGBColor(200, 200, 200)).stroke_width(1),
        ))
        .map_err(err)?;
    }
    for (i, run) in runs.iter().enumerate() {
        draw_run_line(
            &mut top,
            run.t.iter().copied().zip(run.r.iter().copied()),
            color_for(&run.controller, i),
            run.label.clone(),
        )?;
    }
    draw_legend(&mut top, 15)?;
    // Lower: steering-wheel angles in degrees.
    let deg = |run: &RunData, v: f64| (v * run.steering_ratio).to_degrees();
    let (a0, a1) = range(
        runs.iter().flat_map(|r| {
            r.delta_drv
                .iter()
                .chain(r.delta_cmd.iter())
                .map(move |&v| deg(r, v))
        }),
        0.08,
    );
    let mut bottom = ChartBuilder::on(&areas[1])
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, a0..a1)
        .map_err(err)?;
    draw_axes(&mut bottom, "time t [s]", "steering-wheel angle [deg]")?;
    for (i, run) in runs.iter().enumerate() {
        let color = color_for(&run.controller, i);
        draw_run_line(
            &mut bottom,
            run.t
                .iter()
                .copied()
                .zip(run.delta_drv.iter().map(|&v| deg(run, v))),
            color,
            format!("δ^drv, {}", run.label),
        )?;
        if run.controller != "none" {
            let dashed = ShapeStyle::from(&color.mix(0.9)).stroke_width(2);
            bottom
                .draw_series(DashedLineSeries::new(
                    run.t
                        .iter()
                        .copied()
                        .zip(run.delta_cmd.iter().map(|&v| deg(run, v))),
                    8,
                    6,
                    dashed,
                ))
                .map_err(err)?
                .label(format!("δ^cmd, {}", run.label))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 8, y)], dashed));
        }
    }
    draw_legend(&mut bottom, 15)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Loads the folders and writes both figures into `out`; returns their paths.
pub fn plot(dirs: &[PathBuf], out: &Path, size: (u32, u32)) -> anyhow::Result<[PathBuf; 2]> {
    let runs = dirs
        .iter()
        .map(|d| load_run(d))
        .collect::<anyhow::Result<Vec<_>>>()?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let f5 = out.join("fig5_trajectory.png");
    let f6 = out.join("fig6_rollover.png");
    draw_trajectory(&runs, &f5, size)?;
    draw_rollover(&runs, &f6, size)?;
    Ok([f5, f6])
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let out = args.out.clone().unwrap_or_else(|| args.dirs[0].clone());
    let [f5, f6] = plot(&args.dirs, &out, args.size)?;
    println!("wrote {} and {}", f5.display(), f6.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_data_takes_the_columns_and_the_median_steering_ratio() {
        let row = |t: f64, d: f64| TelemetryRow {
            t,
            y: 1.0,
            rollover_coefficient: 0.5,
            delta_drv: d,
            delta_cmd: d / 2.0,
            steer_drv: 18.0 * d,
            ..TelemetryRow::default()
        };
        let d = run_data(&[row(0.0, 0.0), row(0.001, 0.01), row(0.002, 0.02)]).unwrap();
        assert_eq!(d.t, vec![0.0, 0.001, 0.002]);
        assert_eq!(d.y, vec![1.0; 3]);
        assert_eq!(d.r, vec![0.5; 3]);
        assert_eq!(d.delta_cmd, vec![0.0, 0.005, 0.01]);
        assert!((d.steering_ratio - 18.0).abs() < 1e-12);
        assert!(run_data(&[]).is_err());
    }
}
