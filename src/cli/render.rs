//! `rollsim render`: step a scenario deterministically and write PNG frames
//! rendered off-screen (no window, no GPU needed with Mesa lavapipe).
//!
//! `--at` renders the given times or the first event of a kind (`override`,
//! `wheel-lift`, `rollover`), `--every` a frame sequence from t = 0 until
//! `--until` or until the run has ended (plus [`TAIL`] seconds, so a rollover's
//! fall is on film). Every time must lie within the scenario's `end.t_max`
//! plus [`TAIL`], and one call writes at most [`MAX_FRAMES`] frames. Files are
//! named `frame_<t>_<camera>.png` with t zero-padded to
//! millisecond precision, so a lexical sort is a time sort. PNG encoding runs
//! on a second thread, overlapped with rendering.
//!
//! `--video FILE.mp4` (or `.gif`) writes the run instead as one video at
//! `--fps` (default 30) from t = 0 until `--until` or the end of the run
//! plus [`TAIL`], encoded on a second thread.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rollsim_core::numfmt::Short;
use rollsim_core::scenario::Scenario;
use rollsim_core::sim::Simulation;
use rollsim_render::{Camera, CameraKind, Frame, OffscreenRenderer};

use super::choices::Camera as CameraArg;
use super::png::write_png;
pub use super::size::parse_size;

/// Seconds a `--every` sequence keeps going after the run has ended.
pub const TAIL: f64 = 2.0;
/// Most frames one `rollsim render` writes (`--at` times plus the `--every` sequence).
pub const MAX_FRAMES: u64 = 20_000;

/// Arguments of `rollsim render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    #[command(flatten)]
    pub edits: super::scenario_args::ScenarioEdits,
    /// Simulation times to render \[s] or events (override, wheel-lift,
    /// rollover: the first such event), comma separated (e.g. `--at 0,5.5,wheel-lift`).
    #[arg(long, value_delimiter = ',', num_args = 1.., value_parser = super::moments::parse_moment,
          conflicts_with = "video")]
    pub at: Vec<super::moments::Moment>,
    /// Also render a frame sequence every SECONDS of simulation time.
    #[arg(long, value_name = "SECONDS", conflicts_with = "video")]
    pub every: Option<f64>,
    /// End of the `--every` sequence or the video \[s] (default: end of the run + 2 s).
    #[arg(long, value_name = "SECONDS")]
    pub until: Option<f64>,
    /// Image size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Camera: driver (the driver's eye, rolls with the cab) or chase.
    #[arg(long, value_enum, ignore_case = true, default_value_t = CameraArg::Driver)]
    pub camera: CameraArg,
    /// Leave the HUD out.
    #[arg(long)]
    pub no_hud: bool,
    /// Output folder of the PNG frames (created if missing).
    #[arg(long, conflicts_with = "video")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub video: super::video::VideoArgs,
}

/// What the command line asked to write (`--out` or `--video`).
#[derive(Clone, Copy)]
enum Target<'a> {
    /// PNG frames into this folder.
    Png(&'a PathBuf),
    /// One video file.
    Video(&'a PathBuf),
}

/// Where the rendered frames go.
enum Output {
    /// PNG files in a folder.
    Png { writer: PngWriter, dir: PathBuf },
    /// One video file.
    Video(super::video::VideoThread),
}

/// File name of the frame at time `t` from `camera`, e.g. `frame_0012.500_chase.png`.
pub fn frame_name(t: f64, camera: CameraKind) -> String {
    let cam = match camera {
        CameraKind::Driver => "driver",
        CameraKind::Chase => "chase",
    };
    format!("frame_{:08.3}_{cam}.png", t.max(0.0))
}

/// The `--at` times: events resolved by a run of the scenario to its end
/// (deterministic: the rendered run is the same).
fn resolve_at(scenario: &Scenario, at: &[super::moments::Moment]) -> anyhow::Result<Vec<f64>> {
    use super::moments::Moment;
    if !at.iter().any(|m| matches!(m, Moment::Event(_))) {
        return Ok(at
            .iter()
            .filter_map(|m| match m {
                Moment::Time(t) => Some(*t),
                Moment::Event(_) => None,
            })
            .collect());
    }
    let mut sim = scenario.build().map_err(|e| anyhow::anyhow!("{e}"))?;
    sim.set_recording(false);
    sim.run_to_end();
    let summary = sim.summary();
    at.iter()
        .map(|m| match m {
            Moment::Time(t) => Ok(*t),
            Moment::Event(e) => e
                .time_in(&summary)
                .ok_or_else(|| anyhow::anyhow!("--at {}: no {} in this run", e.name(), e.name())),
        })
        .collect()
}

/// The render times: the sorted, de-duplicated `--at` times merged with a
/// `--every` stream whose end depends on when the run finishes.
#[derive(Debug)]
pub struct Schedule {
    at: Vec<f64>,
    every: Option<f64>,
    until: Option<f64>,
    limit: f64,
    k: u64,
}

impl Schedule {
    /// Validates the options and builds the schedule. `limit` is the latest
    /// time there is anything to render \[s] (the scenario's `end.t_max` +
    /// [`TAIL`]): later `--at`/`--until` times and more than [`MAX_FRAMES`]
    /// frames are refused.
    pub fn new(
        at: &[f64],
        every: Option<f64>,
        until: Option<f64>,
        limit: f64,
    ) -> anyhow::Result<Self> {
        if at.is_empty() && every.is_none() {
            anyhow::bail!("nothing to render: give --at T1,T2,... and/or --every SECONDS");
        }
        if let Some(t) = at.iter().find(|t| !t.is_finite() || **t < 0.0) {
            anyhow::bail!("--at: time {} must be finite and ≥ 0", Short(*t));
        }
        if let Some(t) = at.iter().find(|t| **t > limit + 1e-9) {
            anyhow::bail!(
                "--at: time {} s is after the end of the scenario: must be ≤ {} s (end.t_max + {TAIL} s)",
                Short(*t),
                Short(limit)
            );
        }
        if let Some(e) = every {
            if !(e.is_finite() && e >= 0.001) {
                anyhow::bail!("--every {}: must be at least 0.001 s", Short(e));
            }
        }
        if let Some(u) = until {
            if !(u.is_finite() && u >= 0.0) {
                anyhow::bail!("--until {}: must be finite and ≥ 0", Short(u));
            }
            if u > limit + 1e-9 {
                anyhow::bail!(
                    "--until {} s is after the end of the scenario: must be ≤ {} s (end.t_max + {TAIL} s)",
                    Short(u),
                    Short(limit)
                );
            }
        }
        let mut at: Vec<f64> = at.to_vec();
        at.sort_by(f64::total_cmp);
        at.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let schedule = Schedule {
            at,
            every,
            until,
            limit,
            k: 0,
        };
        let frames = schedule.max_frames(limit);
        if frames > MAX_FRAMES {
            anyhow::bail!(
                "this would render up to {frames} frames: at most {MAX_FRAMES} a call (use a larger --every, a smaller --until, or fewer --at times)"
            );
        }
        let mut schedule = schedule;
        schedule.at.reverse(); // pop from the back = earliest first
        Ok(schedule)
    }

    /// The most frames this schedule can render when the run lasts until `limit` \[s].
    pub fn max_frames(&self, limit: f64) -> u64 {
        let stream = self.every.map_or(0, |e| {
            let end = self.until.unwrap_or(limit).min(limit);
            (end / e + 1e-9).floor() as u64 + 1
        });
        self.at.len() as u64 + stream
    }

    /// The next time to render, given when the run finished (if it has).
    pub fn next(&mut self, finished_at: Option<f64>) -> Option<f64> {
        let stream = self.every.and_then(|e| {
            let t = self.k as f64 * e;
            let end = match (self.until, finished_at) {
                (Some(u), _) => u,
                (None, Some(f)) => f + TAIL,
                (None, None) => self.limit,
            };
            (t <= end + 1e-9).then_some(t)
        });
        let listed = self.at.last().copied();
        match (stream, listed) {
            (Some(s), Some(a)) if (s - a).abs() < 1e-9 => {
                self.k += 1;
                self.at.pop();
                Some(s)
            }
            (Some(s), Some(a)) if s < a => {
                self.k += 1;
                Some(s)
            }
            (_, Some(a)) => {
                self.at.pop();
                Some(a)
            }
            (Some(s), None) => {
                self.k += 1;
                Some(s)
            }
            (None, None) => None,
        }
    }
}

/// Steps `sim` until its time reaches `t` (to within half a step). Stops early
/// if time no longer advances; records when the run first finished.
fn advance_to(sim: &mut Simulation, t: f64, finished_at: &mut Option<f64>) {
    let half = 0.5 * sim.dt();
    while sim.time() + half < t {
        let before = sim.time();
        sim.step();
        if finished_at.is_none() && sim.is_finished() {
            *finished_at = Some(sim.time());
        }
        if sim.time() <= before {
            break;
        }
    }
    if finished_at.is_none() && sim.is_finished() {
        *finished_at = Some(sim.time());
    }
}

/// Encodes PNGs (fast zlib level) on a worker thread, overlapping with rendering.
type PngWriter = super::worker::Worker<(PathBuf, image::RgbaImage), ()>;

/// Starts the PNG writer.
fn spawn_png_writer() -> anyhow::Result<PngWriter> {
    PngWriter::spawn("the PNG writer", "rollsim-png", 3, |rx| {
        for (path, img) in rx {
            write_png(&path, &img)?;
        }
        Ok(())
    })
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let fps = args.video.fps()?;
    let target = match (&args.out, &args.video.video) {
        (_, Some(video)) => Target::Video(video),
        (Some(dir), None) => Target::Png(dir),
        (None, None) => anyhow::bail!(
            "nothing to write: give --out DIR (PNG frames at --at/--every) or --video FILE (.mp4, .gif)"
        ),
    };
    let scenario = args.edits.apply(Scenario::load(&args.scenario)?)?;
    let at = resolve_at(&scenario, &args.at)?;
    let limit = scenario.file().end.t_max + TAIL;
    let every = match target {
        Target::Video(_) => Some(1.0 / f64::from(fps)),
        Target::Png(_) => args.every,
    };
    let mut schedule = Schedule::new(&at, every, args.until, limit)?;
    let mut sim = scenario.build()?;
    let scene = sim.scene_info();
    let (width, height) = args.size;
    let mut output = match target {
        Target::Video(path) => Output::Video(super::video::VideoThread::start(
            path,
            [width, height],
            fps,
            schedule.max_frames(limit),
        )?),
        Target::Png(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            Output::Png {
                writer: spawn_png_writer()?,
                dir: dir.clone(),
            }
        }
    };
    // Fails with the package list when there is no adapter.
    let mut renderer = OffscreenRenderer::new(width, height)?;
    let info = renderer.adapter_info();
    eprintln!(
        "rendering `{}` at {width}x{height} ({:?} camera) on {} ({:?})",
        scene.name, args.camera, info.name, info.backend
    );
    let started = Instant::now();
    let mut finished_at = None;
    let mut count = 0usize;
    let mut last = None;
    let quiet = every.is_some();
    let progress = if quiet && matches!(output, Output::Png { .. }) {
        let pb = ProgressBar::new(schedule.max_frames(limit));
        pb.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} frames  {elapsed_precise} (eta {eta})",
            )
            .expect("valid template"),
        );
        pb
    } else {
        ProgressBar::hidden()
    };
    while let Some(t) = schedule.next(finished_at) {
        advance_to(&mut sim, t, &mut finished_at);
        // A diverged state is not drawn: its numbers are not real.
        if sim.end_reason() == Some(rollsim_core::sim::EndReason::Diverged) {
            sim.summary().real()?;
        }
        let snapshot = sim.snapshot();
        let frame = Frame {
            camera: Some(Camera::for_kind(args.camera.into(), &scene, &snapshot)),
            hud: rollsim_render::HudOptions {
                enabled: !args.no_hud,
                ..Default::default()
            },
            egui_input: None,
        };
        let img = renderer.render_frame(&scene, &snapshot, frame)?;
        match &mut output {
            Output::Png { writer, dir } => {
                let path = dir.join(frame_name(t, args.camera.into()));
                if !quiet {
                    println!("{} (t = {:.3} s)", path.display(), snapshot.t);
                }
                writer.send((path.clone(), img))?;
                last = Some(path);
            }
            Output::Video(video) => video.send(img)?,
        }
        count += 1;
        progress.inc(1);
    }
    progress.finish_and_clear();
    match output {
        Output::Png { mut writer, dir } => {
            writer.finish()?;
            let secs = started.elapsed().as_secs_f64();
            println!(
                "wrote {count} frame(s) to {} in {secs:.1} s ({:.1} ms/frame){}",
                dir.display(),
                1e3 * secs / count.max(1) as f64,
                last.map(|p| format!(", last {}", p.display()))
                    .unwrap_or_default()
            );
        }
        Output::Video(video) => println!("{}", video.finish()?.1),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drain(mut s: Schedule, finished_at: Option<f64>) -> Vec<f64> {
        std::iter::from_fn(|| s.next(finished_at)).collect()
    }

    #[test]
    fn frame_names_sort_by_time() {
        let c = CameraKind::Chase;
        assert_eq!(frame_name(12.5, c), "frame_0012.500_chase.png");
        assert_eq!(
            frame_name(1.0, CameraKind::Driver),
            "frame_0001.000_driver.png"
        );
        assert!(frame_name(9.999, c) < frame_name(10.0, c));
        assert!(frame_name(99.0, c) < frame_name(100.0, c));
    }

    #[test]
    fn at_times_are_sorted_and_deduplicated() {
        let s = Schedule::new(&[5.0, 1.0, 5.0, 0.0], None, None, 62.0).unwrap();
        assert_eq!(drain(s, None), vec![0.0, 1.0, 5.0]);
    }

    #[test]
    fn every_runs_until_the_end_plus_tail_and_merges_at() {
        let s = Schedule::new(&[0.25, 1.0], Some(0.5), None, 62.0).unwrap();
        assert_eq!(
            drain(s, Some(1.0)),
            vec![0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
        );
        let s = Schedule::new(&[], Some(1.0), Some(2.0), 62.0).unwrap();
        assert_eq!(drain(s, None), vec![0.0, 1.0, 2.0]);
    }

    #[test]
    fn bad_options_are_rejected() {
        assert!(Schedule::new(&[], None, None, 62.0).is_err());
        assert!(Schedule::new(&[-1.0], None, None, 62.0).is_err());
        assert!(Schedule::new(&[], Some(0.0), None, 62.0).is_err());
        assert!(Schedule::new(&[f64::NAN], None, None, 62.0).is_err());
    }

    #[test]
    fn work_is_bounded_by_the_scenario_and_the_frame_count() {
        let e = Schedule::new(&[1e9], None, None, 62.0)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "--at: time 1e9 s is after the end of the scenario: must be ≤ 62 s (end.t_max + 2 s)"
        );
        let e = Schedule::new(&[], Some(0.5), Some(1e9), 62.0)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "--until 1e9 s is after the end of the scenario: must be ≤ 62 s (end.t_max + 2 s)"
        );
        let e = Schedule::new(&[], Some(0.001), None, 62.0)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "this would render up to 62001 frames: at most 20000 a call (use a larger --every, a smaller --until, or fewer --at times)"
        );
        let s = Schedule::new(&[], Some(0.01), Some(62.0), 62.0).unwrap();
        assert_eq!(s.max_frames(62.0), 6201);
    }
}
