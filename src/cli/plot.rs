//! `rollsim plot DIR... [--out DIR] [--format png,svg,pdf] [--label NAME]...`:
//! figures like the paper's Fig. 5 and Fig. 6 from the output folders of
//! `rollsim run`, as PNG, SVG and PDF, sized for a two-column paper.
//!
//! Each DIR must hold `telemetry.csv` (read through the core's typed reader)
//! and may hold `summary.json` (the typed [`Summary`]: scenario, controller,
//! ε; its provenance: the scenario's description and the vehicle's width)
//! and `scene.json` (the course: road, pylons and reference path). Several
//! folders overlay, e.g. the same course with no controller, rac-discrete and
//! rac-predictive.
//!
//! - `fig5_trajectory.*`: the path y over x with the vehicle's width
//!   envelope, the reference path, the road edges and lane lines (where they
//!   are near the manoeuvre) and the pylons; the y axis is scaled to the
//!   manoeuvre, not to the road.
//! - `fig6_rollover.*`: above, R over time with the ±(1 − ε) lines; below,
//!   the road-wheel angles δ_drv (driver, solid) and δ_cmd (to the actuator,
//!   dashed); intervals where the RAC overrides the driver shaded in both.
//!
//! Titles come from the first run's scenario description, legends from the
//! runs (controller and ε, or `--label`). Figures are laid out in points
//! (`--width-pt`, default one column of a two-column paper, 252 pt) with
//! 7–8.5 pt text; PNG is rendered at `--dpi`. Text is drawn by plotters
//! (PNG: the system's "sans-serif" font through fontconfig, DejaVu Sans on
//! Debian; SVG: `font-family="sans-serif"`; PDF: the standard Helvetica and
//! Symbol fonts, see [`pdf`]), subscripts by [`rich`].

pub mod pdf;
pub mod rich;

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use rollsim_core::sim::{read_csv, SteeringMode, Summary, TelemetryRow};
use rollsim_core::world::Course;

use self::pdf::PdfBackend;
use self::rich::Rich;
use super::provenance::Provenance;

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

/// Arguments of `rollsim plot`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output folders of `rollsim run` (telemetry.csv, summary.json, scene.json).
    #[arg(required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the figures (default: the first DIR).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Formats to write, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "png,svg,pdf")]
    pub format: Vec<Format>,
    /// Legend label of each run, in the order of the DIRs (default: the
    /// controller and ε from summary.json).
    #[arg(long)]
    pub label: Vec<String>,
    /// Title of both figures (default: from the first run's scenario).
    #[arg(long)]
    pub title: Option<String>,
    /// Figure width in points (252 = one column of a two-column paper, 516 = both).
    #[arg(long, default_value_t = COLUMN_PT, value_parser = parse_width)]
    pub width_pt: f64,
    /// Resolution of the PNGs in dots per inch.
    #[arg(long, default_value_t = 300.0, value_parser = parse_dpi)]
    pub dpi: f64,
}

/// One column of a two-column paper \[pt].
pub const COLUMN_PT: f64 = 252.0;

fn parse_bounded(s: &str, lo: f64, hi: f64, unit: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "{s} is not allowed: must be in [{lo}, {hi}] {unit}"
        ))
    }
}

fn parse_width(s: &str) -> Result<f64, String> {
    parse_bounded(s, 100.0, 1500.0, "pt")
}

fn parse_dpi(s: &str) -> Result<f64, String> {
    parse_bounded(s, 36.0, 1200.0, "dpi")
}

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
    pub r: Vec<f64>,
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
    /// Intervals \[s] in which the RAC overrode the driver (telemetry `mode`).
    pub overrides: Vec<(f64, f64)>,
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
        overrides: override_intervals(rows),
        controller: "none".into(),
        ..RunData::default()
    })
}

/// The intervals \[s] in which `mode` is `override`, from the first such row
/// to the first row after it.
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

/// Colours of further runs (after none / rac-discrete / rac-predictive / rac-backup).
const PALETTE: [RGBColor; 5] = [
    RGBColor(0, 150, 80),
    RGBColor(150, 60, 180),
    RGBColor(230, 150, 0),
    RGBColor(0, 160, 170),
    RGBColor(120, 80, 40),
];

fn color_for(controller: &str, i: usize) -> RGBColor {
    match controller {
        "none" => RGBColor(40, 40, 40),
        "rac-discrete" => RGBColor(200, 40, 40),
        "rac-predictive" => RGBColor(30, 90, 200),
        "rac-backup" => RGBColor(0, 140, 70),
        _ => PALETTE[i % PALETTE.len()],
    }
}

/// The colour of each run: by controller, a palette colour for repeats.
fn colors(runs: &[RunData]) -> Vec<RGBColor> {
    let mut out: Vec<RGBColor> = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let c = color_for(&r.controller, i);
        out.push(if out.contains(&c) {
            PALETTE[i % PALETTE.len()]
        } else {
            c
        });
    }
    out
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

/// A tick label: as many decimals as the tick spacing of an axis spanning
/// `span` needs, a typographic minus, and never `-0` or `-0.0`.
pub fn tick_label(v: f64, span: f64) -> String {
    let step = (span.abs() / 5.0).max(1e-12);
    let mut decimals = (-step.log10().floor()).clamp(0.0, 6.0) as usize;
    // A tick between the expected ones (0.25 on a 0.1 grid) gets the digits it needs.
    while decimals < 8
        && (format!("{v:.decimals$}").parse::<f64>().unwrap_or(v) - v).abs() > 1e-6 * span.abs()
    {
        decimals += 1;
    }
    let s = format!("{v:.decimals$}");
    if s.parse::<f64>().map_or(true, |x| x == 0.0) {
        return "0".into();
    }
    s.replace('-', "−")
}

/// Sizes of the figures' parts in points, and the units per point of the
/// target (PNG: dpi / 72; SVG and PDF: 2).
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// Backend units per point.
    pub k: f64,
    /// Figure width \[pt].
    pub width_pt: f64,
}

/// Text sizes \[pt]: legible in a two-column paper at one column's width.
const TITLE_PT: f64 = 8.5;
const LABEL_PT: f64 = 8.0;
const TICK_PT: f64 = 7.0;
const LEGEND_PT: f64 = 7.0;
/// Line widths \[pt].
const DATA_PT: f64 = 1.0;
const THIN_PT: f64 = 0.5;

impl Style {
    fn u(&self, pt: f64) -> f64 {
        pt * self.k
    }
    fn ui(&self, pt: f64) -> u32 {
        (pt * self.k).round().max(1.0) as u32
    }
    fn font(&self, pt: f64) -> TextStyle<'static> {
        TextStyle::from(("sans-serif", self.u(pt)).into_font())
    }
    fn line(&self, c: RGBColor, pt: f64) -> ShapeStyle {
        ShapeStyle::from(&c).stroke_width(self.ui(pt))
    }
    fn size(&self, height_pt: f64) -> (u32, u32) {
        (
            self.u(self.width_pt).round() as u32,
            self.u(height_pt).round() as u32,
        )
    }
}

/// A legend entry's key.
#[derive(Clone, Copy, Debug)]
enum Key {
    /// A line; dashed or not.
    Line(RGBColor, bool),
    /// A filled band.
    Band(RGBAColor),
    /// A pylon marker.
    Marker(RGBColor),
}

type Area<DB> = DrawingArea<DB, Shift>;
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Lays `entries` out in rows across `width` units: (row, x) of each entry
/// and the number of rows.
fn legend_layout<DB: DrawingBackend>(
    area: &Area<DB>,
    entries: &[(String, Key)],
    st: &Style,
) -> anyhow::Result<(Vec<(usize, f64)>, usize)> {
    let font = st.font(LEGEND_PT);
    let width = area.dim_in_pixel().0 as f64 - st.u(8.0);
    let (mut row, mut x) = (0usize, 0.0f64);
    let mut out = Vec::new();
    for (label, _) in entries {
        let w = st.u(16.0) + area.estimate_text_size(label, &font).map_err(err)?.0 as f64;
        if x > 0.0 && x + w > width {
            row += 1;
            x = 0.0;
        }
        out.push((row, x));
        x += w + st.u(9.0);
    }
    Ok((out, if entries.is_empty() { 0 } else { row + 1 }))
}

const LEGEND_ROW_PT: f64 = 10.0;

/// Draws the legend strip below a figure.
fn draw_legend_strip<DB: DrawingBackend>(
    area: &Area<DB>,
    entries: &[(String, Key)],
    st: &Style,
) -> anyhow::Result<()> {
    let (pos, _) = legend_layout(area, entries, st)?;
    let font = st.font(LEGEND_PT).pos(Pos::new(HPos::Left, VPos::Center));
    for ((label, key), (row, x)) in entries.iter().zip(pos) {
        let x0 = (st.u(6.0) + x) as i32;
        let y = (st.u(LEGEND_ROW_PT) * (row as f64 + 0.5) + st.u(2.0)) as i32;
        let len = st.u(13.0) as i32;
        match *key {
            Key::Line(c, false) => area
                .draw(&PathElement::new(
                    vec![(x0, y), (x0 + len, y)],
                    st.line(c, DATA_PT),
                ))
                .map_err(err)?,
            Key::Line(c, true) => {
                let seg = len / 5;
                for i in [0, 2, 4] {
                    area.draw(&PathElement::new(
                        vec![(x0 + i * seg, y), (x0 + (i + 1) * seg, y)],
                        st.line(c, DATA_PT),
                    ))
                    .map_err(err)?;
                }
            }
            Key::Band(c) => {
                let h = st.u(3.0) as i32;
                area.draw(&Rectangle::new(
                    [(x0, y - h), (x0 + len, y + h)],
                    c.filled(),
                ))
                .map_err(err)?
            }
            Key::Marker(c) => area
                .draw(&TriangleMarker::new(
                    (x0 + len / 2, y),
                    st.u(3.0) as i32,
                    c.filled(),
                ))
                .map_err(err)?,
        }
        area.draw_text(label, &font, (x0 + len + st.u(3.0) as i32, y))
            .map_err(err)?;
    }
    Ok(())
}

/// Splits `root` into the chart part and a legend strip that fits `entries`.
fn with_legend<DB: DrawingBackend>(
    root: &Area<DB>,
    entries: &[(String, Key)],
    st: &Style,
) -> anyhow::Result<(Area<DB>, Area<DB>)> {
    let (_, rows) = legend_layout(root, entries, st)?;
    let h = st.u(LEGEND_ROW_PT) * rows as f64 + st.u(4.0);
    let total = root.dim_in_pixel().1 as f64;
    Ok(root.split_vertically((total - h).max(1.0) as u32))
}

/// A chart with the figures' margins, axes, grid and tick labels.
fn chart<'a, DB: DrawingBackend>(
    area: &'a Area<DB>,
    caption: Option<&str>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (x_desc, y_desc): (&str, &str),
    st: &Style,
) -> anyhow::Result<Chart<'a, DB>> {
    let mut b = ChartBuilder::on(area);
    if let Some(c) = caption {
        b.caption(c, st.font(TITLE_PT));
    }
    let mut chart = b
        .margin_top(st.u(3.0) as u32)
        .margin_right(st.u(6.0) as u32)
        .margin_left(st.u(2.0) as u32)
        .x_label_area_size(st.u(TICK_PT
            + if x_desc.is_empty() {
                4.0
            } else {
                LABEL_PT + 5.0
            }) as u32)
        .y_label_area_size(st.u(TICK_PT * 2.4 + LABEL_PT + 5.0) as u32)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let (xs, ys) = (x1 - x0, y1 - y0);
    let fx = move |v: &f64| tick_label(*v, xs);
    let fy = move |v: &f64| tick_label(*v, ys);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .axis_desc_style(st.font(LABEL_PT))
        .label_style(st.font(TICK_PT))
        .x_labels(6)
        .y_labels(5)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .bold_line_style(st.line(RGBColor(225, 225, 225), THIN_PT))
        .light_line_style(TRANSPARENT)
        .axis_style(st.line(BLACK, THIN_PT))
        .set_all_tick_mark_size(st.u(2.0) as u32)
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// `points` with those less than half a unit from the last one kept left out
/// (the figure cannot show them; keeps SVG and PDF small).
fn decimate<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    points: impl IntoIterator<Item = (f64, f64)>,
) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut last: Option<(i32, i32)> = None;
    let mut pending = None;
    for p in points {
        if !(p.0.is_finite() && p.1.is_finite()) {
            continue;
        }
        let c = chart.backend_coord(&p);
        match last {
            Some(l) if (c.0 - l.0).abs() < 1 && (c.1 - l.1).abs() < 1 => pending = Some(p),
            _ => {
                out.push(p);
                last = Some(c);
                pending = None;
            }
        }
    }
    out.extend(pending);
    out
}

fn line<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: impl IntoIterator<Item = (f64, f64)>,
    style: ShapeStyle,
    dashed: Option<&Style>,
) -> anyhow::Result<()> {
    let pts = decimate(chart, points);
    match dashed {
        None => chart
            .draw_series(LineSeries::new(pts, style))
            .map_err(err)?,
        Some(st) => chart
            .draw_series(DashedLineSeries::new(
                pts,
                st.u(3.0) as u32,
                st.u(2.0) as u32,
                style,
            ))
            .map_err(err)?,
    };
    Ok(())
}

/// Shades the override intervals of every run over the chart's height.
fn shade_overrides<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    runs: &[RunData],
    colors: &[RGBColor],
    (y0, y1): (f64, f64),
) -> anyhow::Result<()> {
    for (run, c) in runs.iter().zip(colors) {
        let shade = c.mix(0.22).filled();
        chart
            .draw_series(
                run.overrides
                    .iter()
                    .map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], shade)),
            )
            .map_err(err)?;
    }
    Ok(())
}

/// A figure that can be drawn on any backend.
pub trait Figure {
    /// Height \[pt] at the style's width.
    fn height_pt(&self, st: &Style) -> f64;
    /// Draws the figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, st: &Style) -> anyhow::Result<()>;
}

/// The paper's Fig. 5: trajectories on the road.
pub struct Trajectory<'a> {
    /// The runs.
    pub runs: &'a [RunData],
    /// The title.
    pub title: String,
}

/// Fig. 6: R and the road-wheel angles over time.
pub struct Rollover<'a> {
    /// The runs.
    pub runs: &'a [RunData],
    /// The title.
    pub title: String,
}

impl Trajectory<'_> {
    /// The y range: the trajectories with their width envelopes, the
    /// pylons and the reference path in the x range, padded; a road edge
    /// joins it where it is within half a lane of the manoeuvre.
    fn y_range(&self, (x0, x1): (f64, f64)) -> (f64, f64) {
        let mut ys = Vec::new();
        for r in self.runs {
            let half = r.vehicle_width.unwrap_or(0.0) / 2.0;
            for &y in &r.y {
                ys.push(y - half);
                ys.push(y + half);
            }
        }
        if let Some(c) = self.course() {
            ys.extend(
                c.pylons
                    .iter()
                    .filter(|p| p.x >= x0 && p.x <= x1)
                    .map(|p| p.y),
            );
            if c.path.len() >= 2 {
                ys.extend((0..=100).map(|i| c.reference_y(x0 + (x1 - x0) * i as f64 / 100.0)));
            }
        }
        let (mut lo, mut hi) = range(ys.iter().copied(), 0.0);
        if let Some(c) = self.course() {
            let near = 0.5 * c.road.lane_width;
            for e in [c.road.left_edge(), c.road.right_edge()] {
                if e > hi && e - hi <= near {
                    hi = e;
                }
                if e < lo && lo - e <= near {
                    lo = e;
                }
            }
        }
        let pad = 0.08 * (hi - lo).max(2.0);
        (lo - pad, hi + pad)
    }

    fn course(&self) -> Option<&Course> {
        self.runs.iter().find_map(|r| r.course.as_ref())
    }

    fn legend(&self, colors: &[RGBColor]) -> Vec<(String, Key)> {
        let mut e: Vec<(String, Key)> = self
            .runs
            .iter()
            .zip(colors)
            .map(|(r, c)| (r.label.clone(), Key::Line(*c, false)))
            .collect();
        if let Some(w) = self.runs.iter().find_map(|r| r.vehicle_width) {
            e.push((
                format!("vehicle width ({w} m)"),
                Key::Band(RGBColor(60, 60, 60).mix(0.2)),
            ));
        }
        if let Some(c) = self.course() {
            if c.path.len() >= 2 {
                e.push((
                    "reference path".into(),
                    Key::Line(RGBColor(120, 120, 120), true),
                ));
            }
            if !c.pylons.is_empty() {
                e.push(("pylon".into(), Key::Marker(RGBColor(240, 120, 0))));
            }
        }
        e
    }
}

impl Figure for Trajectory<'_> {
    fn height_pt(&self, st: &Style) -> f64 {
        st.width_pt * 0.62
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, st: &Style) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(err)?;
        let colors = colors(self.runs);
        let entries = self.legend(&colors);
        let (main, strip) = with_legend(root, &entries, st)?;
        let xr = range(self.runs.iter().flat_map(|r| r.x.iter().copied()), 0.0);
        let yr = self.y_range(xr);
        let (x0, x1) = xr;
        let mut ch = chart(
            &main,
            Some(&self.title),
            xr,
            yr,
            ("longitudinal position x [m]", "lateral position y [m]"),
            st,
        )?;
        if let Some(c) = self.course() {
            for y in [c.road.left_edge(), c.road.right_edge()] {
                if y >= yr.0 && y <= yr.1 {
                    line(&mut ch, [(x0, y), (x1, y)], st.line(BLACK, 0.8), None)?;
                }
            }
            // Lane lines where a few are in view (not the 200 of a skid pad).
            let lanes: Vec<f64> = (1..c.road.lanes)
                .map(|lane| c.road.right_edge() + lane as f64 * c.road.lane_width)
                .filter(|y| *y >= yr.0 && *y <= yr.1)
                .collect();
            if lanes.len() <= 6 {
                for &y in &lanes {
                    let gray = st.line(RGBColor(185, 185, 185), THIN_PT);
                    line(&mut ch, [(x0, y), (x1, y)], gray, None)?;
                }
            }
        }
        // Overlapping envelopes of several runs add up to about one run's shade.
        let alpha = 0.22 / self.runs.len().max(1) as f64;
        for (r, c) in self.runs.iter().zip(&colors) {
            if let Some(w) = r.vehicle_width {
                let upper = r.x.iter().zip(&r.y).map(|(&x, &y)| (x, y + w / 2.0));
                let lower = r.x.iter().zip(&r.y).map(|(&x, &y)| (x, y - w / 2.0));
                let mut band = decimate(&ch, upper);
                let mut low = decimate(&ch, lower);
                low.reverse();
                band.extend(low);
                ch.draw_series(std::iter::once(Polygon::new(band, c.mix(alpha).filled())))
                    .map_err(err)?;
            }
        }
        if let Some(c) = self.course() {
            if c.path.len() >= 2 {
                let n = 600;
                let pts = (0..=n).map(|i| {
                    let x = x0 + (x1 - x0) * i as f64 / n as f64;
                    (x, c.reference_y(x))
                });
                line(
                    &mut ch,
                    pts,
                    st.line(RGBColor(120, 120, 120), 0.8),
                    Some(st),
                )?;
            }
        }
        for (r, c) in self.runs.iter().zip(&colors) {
            let pts = r.x.iter().copied().zip(r.y.iter().copied());
            line(&mut ch, pts, st.line(*c, DATA_PT), None)?;
        }
        if let Some(c) = self.course() {
            let orange = RGBColor(240, 120, 0);
            ch.draw_series(
                c.pylons
                    .iter()
                    .filter(|p| p.x >= x0 && p.x <= x1)
                    .map(|p| TriangleMarker::new((p.x, p.y), st.u(2.6) as i32, orange.filled())),
            )
            .map_err(err)?;
        }
        draw_legend_strip(&strip, &entries, st)?;
        Ok(())
    }
}

impl Rollover<'_> {
    fn epsilons(&self) -> Vec<f64> {
        let mut eps: Vec<f64> = self.runs.iter().filter_map(|r| r.epsilon).collect();
        eps.sort_by(f64::total_cmp);
        eps.dedup();
        eps
    }

    fn legend(&self, colors: &[RGBColor]) -> Vec<(String, Key)> {
        let mut e: Vec<(String, Key)> = self
            .runs
            .iter()
            .zip(colors)
            .map(|(r, c)| (r.label.clone(), Key::Line(*c, false)))
            .collect();
        let eps = self.epsilons();
        if !eps.is_empty() {
            let list: Vec<String> = eps.iter().map(|e| e.to_string()).collect();
            e.push((
                format!("±(1 − ε), ε = {}", list.join(", ")),
                Key::Line(BLACK, true),
            ));
        }
        if self.runs.iter().any(|r| !r.overrides.is_empty()) {
            e.push((
                "RAC override".into(),
                Key::Band(RGBColor(90, 90, 90).mix(0.2)),
            ));
        }
        e.push((
            "δ_{drv} driver".into(),
            Key::Line(RGBColor(90, 90, 90), false),
        ));
        if self.runs.iter().any(|r| r.controller != "none") {
            e.push((
                "δ_{cmd} to the actuator".into(),
                Key::Line(RGBColor(90, 90, 90), true),
            ));
        }
        e
    }
}

impl Figure for Rollover<'_> {
    fn height_pt(&self, st: &Style) -> f64 {
        st.width_pt * 0.9
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, st: &Style) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(err)?;
        let colors = colors(self.runs);
        let entries = self.legend(&colors);
        let (main, strip) = with_legend(root, &entries, st)?;
        let h = main.dim_in_pixel().1;
        let (upper, lower) = main.split_vertically((h as f64 * 0.52) as u32);
        let tr = range(self.runs.iter().flat_map(|r| r.t.iter().copied()), 0.0);
        let (t0, t1) = tr;
        let rr = (-1.1, 1.1);
        let mut top = chart(
            &upper,
            Some(&self.title),
            tr,
            rr,
            ("", "rollover coefficient R"),
            st,
        )?;
        shade_overrides(&mut top, self.runs, &colors, rr)?;
        for s in [1.0, -1.0] {
            line(
                &mut top,
                [(t0, s), (t1, s)],
                st.line(RGBColor(160, 160, 160), THIN_PT),
                None,
            )?;
            for e in self.epsilons() {
                let y = s * (1.0 - e);
                line(
                    &mut top,
                    [(t0, y), (t1, y)],
                    st.line(BLACK, THIN_PT),
                    Some(st),
                )?;
            }
        }
        for (r, c) in self.runs.iter().zip(&colors) {
            let pts = r.t.iter().copied().zip(r.r.iter().copied());
            line(&mut top, pts, st.line(*c, DATA_PT), None)?;
        }
        let deg = |v: f64| v.to_degrees();
        let ar = range(
            self.runs
                .iter()
                .flat_map(|r| r.delta_drv.iter().chain(&r.delta_cmd).map(|&v| deg(v))),
            0.08,
        );
        let mut bottom = chart(
            &lower,
            None,
            tr,
            ar,
            ("time t [s]", "road-wheel angle δ [°]"),
            st,
        )?;
        shade_overrides(&mut bottom, self.runs, &colors, ar)?;
        for (r, c) in self.runs.iter().zip(&colors) {
            let drv = r.t.iter().copied().zip(r.delta_drv.iter().map(|&v| deg(v)));
            line(&mut bottom, drv, st.line(*c, DATA_PT), None)?;
            if r.controller != "none" {
                let cmd = r.t.iter().copied().zip(r.delta_cmd.iter().map(|&v| deg(v)));
                line(&mut bottom, cmd, st.line(*c, DATA_PT), Some(st))?;
            }
        }
        draw_legend_strip(&strip, &entries, st)?;
        Ok(())
    }
}

/// Writes `fig` to `path` in `format` (`dpi` for PNG).
pub fn write_figure<F: Figure>(
    fig: &F,
    path: &Path,
    format: Format,
    width_pt: f64,
    dpi: f64,
) -> anyhow::Result<()> {
    let k = match format {
        Format::Png => dpi / 72.0,
        Format::Svg | Format::Pdf => 2.0,
    };
    let st = Style { k, width_pt };
    let size = st.size(fig.height_pt(&st));
    match format {
        Format::Png => {
            let root = Rich(BitMapBackend::new(path, size)).into_drawing_area();
            fig.draw(&root, &st)?;
            root.present().map_err(err)?;
        }
        Format::Svg => {
            let root = Rich(SVGBackend::new(path, size)).into_drawing_area();
            fig.draw(&root, &st)?;
            root.present().map_err(err)?;
        }
        Format::Pdf => {
            let root = Rich(PdfBackend::new(path, size, k)).into_drawing_area();
            fig.draw(&root, &st)?;
            root.present().map_err(err)?;
        }
    }
    Ok(())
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

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.label.len() > args.dirs.len() {
        bail!(
            "{} --label for {} run folder(s): give at most one label per DIR, in their order",
            args.label.len(),
            args.dirs.len()
        );
    }
    let mut runs = args
        .dirs
        .iter()
        .map(|d| load_run(d))
        .collect::<anyhow::Result<Vec<_>>>()?;
    for (run, label) in runs.iter_mut().zip(&args.label) {
        run.label = label.clone();
    }
    let mut formats = args.format.clone();
    formats.dedup();
    let out = args.out.clone().unwrap_or_else(|| args.dirs[0].clone());
    let opts = Options {
        formats,
        width_pt: args.width_pt,
        dpi: args.dpi,
        title: args.title,
    };
    let written = plot(&runs, &out, &opts)?;
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    println!("wrote {}", names.join(", "));
    Ok(())
}

#[cfg(test)]
mod tests {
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
        assert_eq!(d.r, vec![0.5; 3]);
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
