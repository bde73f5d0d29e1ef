//! `rollsim calibrate`: find the wheel's axes and buttons and write the calibration file.
//!
//! Prints the calibration file's path, lists the connected devices (and the
//! force-feedback event nodes), records the live axes for `--seconds` while the user
//! turns the wheel lock to lock and presses the pedals, then records button presses,
//! proposes a mapping and writes it (unless `--dry-run`). With no device it prints the
//! path and the current (or default) calibration and exits successfully.

use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context;
use rollsim_input::calibration::CalibrationRecorder;
use rollsim_input::ffb::list_ff_devices;
use rollsim_input::{
    calibration_path, Axis, Calibration, DeviceId, GilrsSource, InputEvent, InputSource,
};

/// `println!` that returns the I/O error (a closed pipe ends the command, no panic).
macro_rules! outln {
    ($($t:tt)*) => { writeln!(std::io::stdout(), $($t)*)? };
}
/// `print!` that returns the I/O error.
macro_rules! out {
    ($($t:tt)*) => { write!(std::io::stdout(), $($t)*)? };
}

/// Arguments of `rollsim calibrate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Show the proposed calibration without writing the file.
    #[arg(long)]
    pub dry_run: bool,
    /// Seconds to record the wheel and pedals (the button phase takes half as long, at least 3 s).
    #[arg(long, value_name = "N", default_value_t = 8.0)]
    pub seconds: f64,
    /// Lock-to-lock range of the wheel in degrees (e.g. 900, 540); it cannot be measured
    /// from the axes. Default: keep the file's value.
    #[arg(long, value_name = "DEG")]
    pub lock_to_lock: Option<f64>,
    /// Read and write this file instead of the default location.
    #[arg(long, value_name = "PATH")]
    pub file: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 600.0) {
        anyhow::bail!("--seconds must be in (0, 600], got {}", args.seconds);
    }
    let path = match args.file.clone() {
        Some(p) => p,
        None => calibration_path()?,
    };
    outln!("Calibration file: {}", path.display());
    let mut base = match Calibration::load(&path) {
        Ok(c) => {
            if path.exists() {
                outln!("Current calibration loaded.");
            } else {
                outln!("No calibration file yet: starting from the defaults.");
            }
            c
        }
        Err(e) if args.dry_run => {
            outln!("warning: {e}");
            outln!("Dry run: starting from the defaults.");
            Calibration::default()
        }
        Err(e) => {
            return Err(anyhow::Error::new(e).context(
                "the calibration file is broken: fix it or delete it (or use --dry-run), then run again",
            ))
        }
    };
    if let Some(l) = args.lock_to_lock {
        base.lock_to_lock_deg = l;
        base.validate()
            .map_err(|f| anyhow::anyhow!("--lock-to-lock: {}", f.message))?;
    }

    let mut src = match GilrsSource::new() {
        Ok(s) => s,
        Err(e) => {
            outln!("Gamepad support unavailable: {e}");
            return no_devices(&base);
        }
    };
    let devices = src.devices();
    if devices.is_empty() {
        outln!("No wheel or gamepad found.");
        return no_devices(&base);
    }
    outln!("Devices:");
    for (id, info) in &devices {
        outln!(
            "  [{}] {}{}{}",
            id.0,
            info.name,
            match (info.vendor_id, info.product_id) {
                (Some(v), Some(p)) => format!(" ({v:04x}:{p:04x})"),
                _ => String::new(),
            },
            if info.rumble { ", rumble" } else { "" }
        );
    }
    let ff = list_ff_devices();
    if ff.is_empty() {
        outln!("Force feedback: no /dev/input/event* node with force feedback is accessible.");
    } else {
        outln!("Force-feedback nodes:");
        for d in &ff {
            outln!(
                "  {} {} ({:04x}:{:04x}){}{}",
                d.path.display(),
                d.name,
                d.vendor_id,
                d.product_id,
                if d.constant {
                    ", FF_CONSTANT (wheel torque)"
                } else {
                    ""
                },
                if d.rumble { ", rumble" } else { "" }
            );
        }
    }

    let mut rec = CalibrationRecorder::new();
    // Rest values gilrs already knows (only axes that have reported).
    for (id, _) in &devices {
        for axis in Axis::NAMED {
            if let Some(v) = src.axis_value(*id, axis) {
                rec.set_rest(*id, axis, v);
            }
        }
    }

    outln!();
    outln!(
        "Phase 1 ({:.0} s): turn the wheel to FULL LEFT lock, then FULL RIGHT lock, then back to centre;",
        args.seconds
    );
    outln!("then press the THROTTLE fully and release, then the BRAKE (then the clutch, if any).");
    let t0 = Instant::now();
    let mut live: Vec<(DeviceId, Axis, f64)> = Vec::new();
    let mut last_print = Instant::now();
    while t0.elapsed().as_secs_f64() < args.seconds {
        let t = t0.elapsed().as_secs_f64();
        for ev in src.poll() {
            match ev {
                InputEvent::Axis {
                    device,
                    axis,
                    value,
                } => {
                    rec.record_axis(t, device, axis, value);
                    match live.iter_mut().find(|(d, a, _)| *d == device && *a == axis) {
                        Some(e) => e.2 = value,
                        None => live.push((device, axis, value)),
                    }
                }
                other => note_connection(&other)?,
            }
        }
        if last_print.elapsed() > Duration::from_millis(100) {
            last_print = Instant::now();
            let line: Vec<String> = live
                .iter()
                .map(|(d, a, v)| format!("[{}]{a} {v:+.2}", d.0))
                .collect();
            out!(
                "\r  {:>4.1} s  {:<100}",
                args.seconds - t0.elapsed().as_secs_f64(),
                line.join("  ")
            );
            let _ = std::io::stdout().flush();
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    outln!();

    let button_secs = (args.seconds / 2.0).max(3.0);
    outln!(
        "Phase 2 ({button_secs:.0} s, optional): press the buttons for RESTART, RAC ON/OFF, CAMERA, PAUSE, in that order."
    );
    let t1 = Instant::now();
    while t1.elapsed().as_secs_f64() < button_secs {
        for ev in src.poll() {
            match ev {
                InputEvent::Button {
                    device,
                    button,
                    pressed: true,
                } => {
                    outln!("  [{}] {button}", device.0);
                    rec.record_button(device, button);
                }
                InputEvent::Axis { .. } | InputEvent::Button { .. } => {}
                other => note_connection(&other)?,
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }

    let proposal = rec.propose(&base);
    outln!();
    outln!("Proposal:");
    for n in &proposal.notes {
        outln!("  {n}");
    }
    let text = proposal.calibration.to_toml_string()?;
    outln!();
    outln!("{text}");
    if args.dry_run {
        outln!("Dry run: {} not written.", path.display());
    } else {
        proposal
            .calibration
            .save(&path)
            .with_context(|| format!("writing {}", path.display()))?;
        outln!("Written to {}.", path.display());
    }
    Ok(())
}

fn note_connection(ev: &InputEvent) -> std::io::Result<()> {
    match ev {
        InputEvent::Connected { device, info } => {
            outln!("\n  connected: [{}] {}", device.0, info.name)
        }
        InputEvent::Disconnected { device } => outln!("\n  disconnected: [{}]", device.0),
        _ => {}
    }
    Ok(())
}

fn no_devices(cal: &Calibration) -> anyhow::Result<()> {
    outln!("Nothing to calibrate; rollsim drives with the keyboard. Current calibration:");
    outln!();
    outln!("{}", cal.to_toml_string()?);
    Ok(())
}
