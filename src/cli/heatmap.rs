//! Heatmaps of a sweep over two keys (PNG and SVG, plotters): one coloured
//! cell per grid point with its value written in it.

use std::path::{Path, PathBuf};

use anyhow::bail;
use rollsim_core::experiments::sweep::{Outcome, Row, SweepSpec, FIGURE_COLUMNS};

use plotters::coord::Shift;
use plotters::prelude::*;

/// What a heatmap's colours mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// A continuous value from 0 to `max` (larger is worse: light to dark red).
    Continuous {
        /// The value drawn darkest.
        max: f64,
    },
    /// Outcomes 0 = upright, 1 = wheel lift, 2 = rollover, 3 = diverged.
    Outcome,
}

/// Name of the [`Scale::Outcome`] value `v` ([`Outcome`]'s order).
fn outcome_name(v: f64) -> &'static str {
    Outcome::ALL.get(v as usize).map_or("?", |o| o.name())
}

/// One heatmap: values on an nx × ny grid (`None`: no run there).
#[derive(Clone, Debug)]
pub struct Heatmap {
    /// Title.
    pub title: String,
    /// The x key (e.g. `initial.speed_kmh`).
    pub x_label: String,
    /// The y key.
    pub y_label: String,
    /// Labels of the x values, left to right.
    pub xs: Vec<String>,
    /// Labels of the y values, bottom to top.
    pub ys: Vec<String>,
    /// `values[i][j]` at x `i`, y `j`.
    pub values: Vec<Vec<Option<f64>>>,
    /// Colours.
    pub scale: Scale,
}

fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("cannot draw the heatmap: {e}")
}

impl Heatmap {
    /// Image size \[px] for the grid (cells at least ~70 × 40 px).
    fn size(&self) -> (u32, u32) {
        let w = (160 + 70 * self.xs.len() as u32).max(640);
        let h = (140 + 40 * self.ys.len() as u32).max(420);
        (w, h)
    }

    /// Writes `<stem>.png` and `<stem>.svg`.
    pub fn write(&self, stem: &Path) -> anyhow::Result<()> {
        let size = self.size();
        let png = stem.with_extension("png");
        self.draw(BitMapBackend::new(&png, size).into_drawing_area())
            .map_err(|e| e.context(format!("cannot write {}", png.display())))?;
        let svg = stem.with_extension("svg");
        self.draw(SVGBackend::new(&svg, size).into_drawing_area())
            .map_err(|e| e.context(format!("cannot write {}", svg.display())))?;
        Ok(())
    }

    fn colour(&self, v: f64) -> RGBColor {
        match self.scale {
            Scale::Continuous { max } => {
                let s = if max > 0.0 {
                    (v / max).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                // White → orange → dark red.
                let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
                if s < 0.5 {
                    let t = s / 0.5;
                    RGBColor(255, lerp(255.0, 170.0, t), lerp(255.0, 60.0, t))
                } else {
                    let t = (s - 0.5) / 0.5;
                    RGBColor(
                        lerp(255.0, 140.0, t),
                        lerp(170.0, 0.0, t),
                        lerp(60.0, 20.0, t),
                    )
                }
            }
            Scale::Outcome => match v as i64 {
                0 => RGBColor(200, 235, 200),
                1 => RGBColor(255, 190, 90),
                2 => RGBColor(200, 40, 40),
                _ => RGBColor(150, 150, 150),
            },
        }
    }

    fn label(&self, v: f64) -> String {
        match self.scale {
            Scale::Continuous { .. } => format!("{v:.3}"),
            Scale::Outcome => outcome_name(v).to_string(),
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(err)?;
        // Integer ranges are inclusive here: `0..n - 1` has n segments.
        let (nx, ny) = (self.xs.len() as i32, self.ys.len() as i32);
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(56)
            .y_label_area_size(80)
            .build_cartesian_2d((0..nx - 1).into_segmented(), (0..ny - 1).into_segmented())
            .map_err(err)?;
        let pick = |v: &SegmentValue<i32>, labels: &[String]| match v {
            SegmentValue::CenterOf(i) => labels.get(*i as usize).cloned().unwrap_or_default(),
            _ => String::new(),
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(self.xs.len() + 1)
            .y_labels(self.ys.len() + 1)
            .x_label_formatter(&|v| pick(v, &self.xs))
            .y_label_formatter(&|v| pick(v, &self.ys))
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(err)?;
        let cells: Vec<(i32, i32, f64)> = self
            .values
            .iter()
            .enumerate()
            .flat_map(|(i, col)| {
                col.iter()
                    .enumerate()
                    .filter_map(move |(j, v)| v.map(|v| (i as i32, j as i32, v)))
            })
            .collect();
        chart
            .draw_series(cells.iter().map(|&(i, j, v)| {
                Rectangle::new(
                    [
                        (SegmentValue::Exact(i), SegmentValue::Exact(j)),
                        (SegmentValue::Exact(i + 1), SegmentValue::Exact(j + 1)),
                    ],
                    self.colour(v).filled(),
                )
            }))
            .map_err(err)?;
        let centre = plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        );
        chart
            .draw_series(cells.iter().map(|&(i, j, v)| {
                // Light text on the dark cells.
                let c = self.colour(v);
                let ink = if (c.0 as u32 + c.1 as u32 + c.2 as u32) < 300 {
                    WHITE
                } else {
                    BLACK
                };
                Text::new(
                    self.label(v),
                    (SegmentValue::CenterOf(i), SegmentValue::CenterOf(j)),
                    ("sans-serif", 14).into_font().color(&ink).pos(centre),
                )
            }))
            .map_err(err)?;
        root.present().map_err(err)?;
        Ok(())
    }
}

/// The heatmaps of a complete sweep with at least two swept keys (the first
/// two with more than one value; the worst over the other keys):
/// `heatmap_<metric>_<controller>.png` and `.svg` of `max_abs_r`,
/// `outcome` and, with a controller, `override_fraction`.
pub fn write_heatmaps(dir: &Path, spec: &SweepSpec, rows: &[Row]) -> anyhow::Result<Vec<PathBuf>> {
    let swept: Vec<usize> = (0..spec.axes.len())
        .filter(|&i| spec.axes[i].values.len() > 1)
        .collect();
    let [ax, ay] = match swept[..] {
        [a, b, ..] => [a, b],
        _ => return Ok(Vec::new()),
    };
    if FIGURE_COLUMNS.iter().any(|c| spec.column(c).is_none()) {
        bail!("sweep.csv lacks a summary column the heatmaps need");
    }
    let others: Vec<&str> = swept[2..]
        .iter()
        .map(|&i| spec.axes[i].key.as_str())
        .collect();
    let (nx, ny) = (spec.axes[ax].values.len(), spec.axes[ay].values.len());
    let mut written = Vec::new();
    for &controller in &spec.controllers {
        let mut grids = vec![vec![vec![None::<f64>; ny]; nx]; 3];
        for r in rows.iter().filter(|r| r.controller == controller) {
            let o = &r.outcome;
            let (i, j) = (spec.axis_index(r.cell, ax), spec.axis_index(r.cell, ay));
            let outcome = Outcome::ALL
                .iter()
                .position(|&x| x == o.outcome)
                .map(|k| k as f64);
            for (g, v) in grids
                .iter_mut()
                .zip([o.max_abs_r, outcome, o.override_fraction])
            {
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
        let controller = controller.name();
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
