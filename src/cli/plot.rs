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
//! Symbol fonts), subscripts by `rich` (see [`super::charts`]).

use std::path::PathBuf;

use anyhow::bail;

use super::charts::{load_run, pdf, plot, title, Format, Options, COLUMN_PT};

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
    if formats.contains(&Format::Pdf) {
        let shown = args.title.clone().unwrap_or_else(|| title(&runs));
        let texts = std::iter::once(("the title (--title)", shown.as_str())).chain(
            runs.iter()
                .map(|r| ("the label (--label)", r.label.as_str())),
        );
        for (option, text) in texts {
            if let Some(c) = pdf::undrawable(text) {
                anyhow::bail!(
                    "{option} `{text}`: `{c}` cannot be written in the PDF (its fonts, Helvetica and Symbol, hold Latin-1, Greek and math signs): use other characters or --format png,svg"
                );
            }
        }
    }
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
