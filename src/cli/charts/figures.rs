//! The figures of `rollsim plot`, drawn through plotters on any backend
//! (PNG, SVG, PDF): Fig. 5 ([`Trajectory`]) and Fig. 6 ([`Rollover`]), their
//! axes, tick labels, legend strip and sizes in points.

use std::path::Path;

use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use rollsim_core::world::Course;

use super::pdf::PdfBackend;
use super::rich::Rich;
use super::{Format, RunData, COLUMN_PT as COLUMN};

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
        // 0.62 of one column; wider figures grow less in height.
        0.62 * COLUMN + 0.2 * (st.width_pt - COLUMN)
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
        0.9 * COLUMN + 0.25 * (st.width_pt - COLUMN)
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
            let pts =
                r.t.iter()
                    .copied()
                    .zip(r.rollover_coefficient.iter().copied());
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
