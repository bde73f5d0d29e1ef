//! `rollsim drive [SCENARIO]`: the interactive simulator.

use std::path::PathBuf;

use rollsim::app::input_thread::{ScriptedInput, ScriptedSteering};
use rollsim::app::{drive, DriveOptions};
use rollsim::core::scenario::Scenario;
use rollsim::render::CameraKind;

/// Arguments of `rollsim drive`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario file (default: the paper's pylon course).
    #[arg(default_value = "scenarios/pylon_course.toml")]
    pub scenario: PathBuf,
    /// Override a scenario key, validated like the file (repeatable):
    /// `--set initial.speed_kmh=80`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<rollsim_core::scenario::Override>,
    /// Window size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Initial camera: driver or chase.
    #[arg(long, default_value = "driver")]
    pub camera: String,
    /// Measure frame rate, missed physics deadlines and input-to-photon
    /// latency for SECONDS (after 1 s warm-up), print them and exit.
    #[arg(long, value_name = "SECONDS")]
    pub bench: Option<f64>,
    /// Exit after SECONDS.
    #[arg(long, value_name = "SECONDS")]
    pub exit_after: Option<f64>,
    /// Scripted input instead of the devices: `--scripted-input` (or
    /// `=course`) lets the two-point driver with the aggressive preset
    /// drive the scenario's course; `--scripted-input=slalom` steers a 60°
    /// slalom with a 4 s period.
    #[arg(
        long,
        value_name = "course|slalom",
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = "course"
    )]
    pub scripted_input: Option<String>,
    /// Show the debug overlay (F3) from the start.
    #[arg(long)]
    pub debug: bool,
    /// Do not send force feedback to a wheel.
    #[arg(long)]
    pub no_ffb: bool,
    /// Where to save the recording of the last run (default out/drive/<scenario>-<unix time>/).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Do not save a recording.
    #[arg(long)]
    pub no_record: bool,
    /// How frames reach the window: auto (shared memory on a CPU rasteriser
    /// such as lavapipe, the swapchain on a GPU), swapchain or shm.
    #[arg(long, default_value = "auto")]
    pub present: String,
    /// Frame-rate limit: display (the refresh rate: vsync, or paced on the
    /// shared-memory path), unlimited, or frames per second.
    #[arg(long, default_value = "display")]
    pub max_fps: String,
    /// The rollover avoidance controller: auto (the scenario's, or
    /// rollsim's backup-manoeuvre safety filter rac-backup with ε = 0.1,
    /// T = 10 ms where the scenario has none), rac-backup, rac-discrete (the
    /// paper's), rac-predictive (default parameters) or none.
    #[arg(long, default_value = "auto")]
    pub controller: String,
    /// Do not ask for real-time scheduling (SCHED_FIFO) of the physics
    /// thread nor for a 0 µs CPU wake-up latency (/dev/cpu_dma_latency).
    #[arg(long)]
    pub no_realtime: bool,
}

/// Why a `WIDTHxHEIGHT` size did not parse ([`parse_dimensions`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SizeError {
    /// No `x` between the two numbers.
    NotWidthByHeight,
    /// The width is not a whole number.
    Width,
    /// The height is not a whole number.
    Height,
    /// A side is outside [`SIZE_RANGE`].
    OutOfRange,
}

/// Window and image sides `drive --size` and `render --size` accept \[px].
pub const SIZE_RANGE: std::ops::RangeInclusive<u32> = 16..=8192;

/// Parses `WIDTHxHEIGHT` (`x` or `X`, sides in [`SIZE_RANGE`]); each
/// subcommand words the error its own way.
pub fn parse_dimensions(s: &str) -> Result<[u32; 2], SizeError> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or(SizeError::NotWidthByHeight)?;
    let w: u32 = w.trim().parse().map_err(|_| SizeError::Width)?;
    let h: u32 = h.trim().parse().map_err(|_| SizeError::Height)?;
    if !SIZE_RANGE.contains(&w) || !SIZE_RANGE.contains(&h) {
        return Err(SizeError::OutOfRange);
    }
    Ok([w, h])
}

/// Parses `--size WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> anyhow::Result<[u32; 2]> {
    parse_dimensions(s).map_err(|e| match e {
        SizeError::NotWidthByHeight => {
            anyhow::anyhow!("--size {s}: expected WIDTHxHEIGHT, e.g. 1280x720")
        }
        SizeError::Width => anyhow::anyhow!("--size {s}: width must be a whole number"),
        SizeError::Height => anyhow::anyhow!("--size {s}: height must be a whole number"),
        SizeError::OutOfRange => {
            anyhow::anyhow!("--size {s}: width and height must be between 16 and 8192")
        }
    })
}

/// The `--scripted-input` choice. `course` makes the scenario's driver the
/// two-point path follower with the aggressive preset (keys the scenario
/// sets itself still override the preset).
pub fn scripted_input(choice: &str, scenario: &mut Scenario) -> anyhow::Result<ScriptedInput> {
    match choice {
        "course" => {
            let d = &mut scenario.file.driver;
            d.kind = rollsim_core::scenario::DriverKind::PathFollower;
            d.preset = "aggressive".into();
            Ok(ScriptedInput::Course)
        }
        "slalom" => Ok(ScriptedInput::Slalom(ScriptedSteering {
            amplitude: 60f64.to_radians(),
            period: 4.0,
        })),
        other => anyhow::bail!("--scripted-input={other}: expected course or slalom"),
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut scenario =
        super::run::load_scenario(&args.scenario, None)?.with_overrides(&args.set)?;
    let scripted = args
        .scripted_input
        .as_deref()
        .map(|s| scripted_input(s, &mut scenario))
        .transpose()?;
    let controller = rollsim::app::choose_controller(&mut scenario, &args.controller)?;
    let name = scenario.name();
    let camera: CameraKind = args
        .camera
        .parse()
        .map_err(|e: String| anyhow::anyhow!("--camera: {e}"))?;
    if let Some(b) = args.bench {
        if !(b > 0.0 && b.is_finite()) {
            anyhow::bail!("--bench {b}: must be a positive number of seconds");
        }
    }
    let present = args
        .present
        .parse()
        .map_err(|e: String| anyhow::anyhow!("--present: {e}"))?;
    let max_fps = args
        .max_fps
        .parse()
        .map_err(|e: String| anyhow::anyhow!("--max-fps {e}"))?;
    drive(DriveOptions {
        controller_note: controller.note,
        controller_override: controller.overridden,
        realtime: !args.no_realtime,
        max_fps,
        present,
        scenario,
        size: parse_size(&args.size)?,
        camera,
        bench_seconds: args.bench,
        exit_after: args.exit_after,
        scripted,
        debug_overlay: args.debug,
        force_feedback: !args.no_ffb,
        record_dir: if args.no_record {
            None
        } else {
            Some(args.record.unwrap_or_else(|| {
                let secs = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map(|d| d.as_secs())
                    .unwrap_or(0);
                PathBuf::from("out/drive").join(format!("{}-{secs}", name))
            }))
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripted_input_choices() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/fishhook.toml");
        let base = Scenario::load(&path).unwrap();
        let mut sc = base.clone();
        assert_eq!(
            scripted_input("course", &mut sc).unwrap(),
            ScriptedInput::Course
        );
        assert_eq!(
            sc.file.driver.kind,
            rollsim_core::scenario::DriverKind::PathFollower
        );
        assert_eq!(sc.file.driver.preset, "aggressive");
        let mut sc = base.clone();
        assert!(matches!(
            scripted_input("slalom", &mut sc).unwrap(),
            ScriptedInput::Slalom(_)
        ));
        assert_eq!(sc, base, "the slalom leaves the scenario alone");
        assert_eq!(
            scripted_input("weave", &mut sc).unwrap_err().to_string(),
            "--scripted-input=weave: expected course or slalom"
        );
    }

    #[test]
    fn sizes_parse_with_drive_wording() {
        assert_eq!(parse_size("1280x720").unwrap(), [1280, 720]);
        assert_eq!(parse_size(" 640 X 360 ").unwrap(), [640, 360]);
        let e = |s: &str| parse_size(s).unwrap_err().to_string();
        assert_eq!(
            e("1280"),
            "--size 1280: expected WIDTHxHEIGHT, e.g. 1280x720"
        );
        assert_eq!(e("ax720"), "--size ax720: width must be a whole number");
        assert_eq!(e("0xb"), "--size 0xb: height must be a whole number");
        assert_eq!(
            e("8x720"),
            "--size 8x720: width and height must be between 16 and 8192"
        );
    }
}
