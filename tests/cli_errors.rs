//! The binary's side of "no silent wrong result": every refused input exits
//! non-zero with its exact message on the first line of stderr.
use std::path::{Path, PathBuf};
use std::process::Command;

use rollsim::app::Recording;
use rollsim::core::driver::{CommandStream, DriverCommand};
use rollsim::core::scenario::ControllerSpec;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollsim-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `rollsim ARGS` in the repository root; returns (exit code, first line of stderr).
fn rollsim(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rollsim"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    (
        out.status.code().unwrap_or(-1),
        err.lines().next().unwrap_or("").to_string(),
    )
}

fn refused(args: &[&str], message: &str) {
    let (code, line) = rollsim(args);
    assert_eq!(code, 1, "rollsim {args:?} should fail: {line}");
    assert_eq!(line, message, "rollsim {args:?}");
}

#[test]
fn run_refuses_unbounded_or_certainly_diverging_input() {
    let d = tmp("run");
    let out = d.join("out");
    let out = out.to_str().unwrap();
    refused(
        &["run", "scenarios/pylon_course.toml", "--dt", "1e-9", "--out", out],
        "Error: scenarios/pylon_course.toml: `sim.dt`: 1e-9 is not allowed: must be in [1e-5, 0.01] s (from --dt 1e-9)",
    );
    let empty = d.join("empty.toml");
    std::fs::write(&empty, "").unwrap();
    refused(
        &["run", empty.to_str().unwrap(), "--out", out],
        &format!("Error: {}: `vehicle`: a scenario needs a `[vehicle]` section (e.g. `[vehicle]` with `preset = \"truck\"`); every other section is optional", empty.display()),
    );
    let stiff = d.join("stiff.toml");
    std::fs::write(&stiff, "[vehicle]\nc_phi = 1e12\n").unwrap();
    refused(
        &["run", stiff.to_str().unwrap(), "--out", out],
        &format!("Error: {}:2:9: `vehicle.c_phi`: the roll mode (λ = -1.917 + 6192i 1/s) makes RK4 unstable at dt = 0.001 s: it needs dt ≤ 4.569e-4 s (|R(λ·dt)| ≤ 1; on the real axis |λ·dt| ≤ 2.785)", stiff.display()),
    );
    // ... and runs it at a step below that bound.
    std::fs::write(
        &stiff,
        "[vehicle]\nc_phi = 1e12\n[sim]\ndt = 2e-4\n[end]\nt_max = 0.2\n",
    )
    .unwrap();
    let (code, line) = rollsim(&["run", stiff.to_str().unwrap(), "--out", out, "--quiet"]);
    assert_eq!(code, 0, "{line}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn design_refuses_empty_certificates_and_unbounded_suites() {
    refused(
        &["design", "--samples", "0"],
        "Error: --samples 0: must be in 1..=10000000 (Theorem 2's Ṙ^max needs samples to estimate from)",
    );
    refused(
        &["design", "--predictive-epsilon=-1", "--adversarial", "1"],
        "Error: --predictive-epsilon -1: must be in (0, 1)",
    );
    refused(
        &["design", "--adversarial", "4000000000"],
        "Error: --adversarial 4000000000: must be in 1..=100000 drives",
    );
}

#[test]
fn render_is_bounded_by_the_scenario_and_a_frame_count() {
    let out = tmp("render");
    let o = out.to_str().unwrap();
    refused(
        &["render", "scenarios/pylon_course.toml", "--at", "1e9", "--out", o],
        "Error: --at: time 1e9 s is after the end of the scenario: must be ≤ 62 s (end.t_max + 2 s)",
    );
    refused(
        &[
            "render",
            "scenarios/pylon_course.toml",
            "--every",
            "0.5",
            "--until",
            "1e9",
            "--out",
            o,
        ],
        "Error: --until 1e9 s is after the end of the scenario: must be ≤ 62 s (end.t_max + 2 s)",
    );
    refused(
        &["render", "scenarios/pylon_course.toml", "--every", "0.001", "--out", o],
        "Error: this would render up to 62001 frames: at most 20000 a call (use a larger --every, a smaller --until, or fewer --at times)",
    );
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn plot_puts_the_reason_on_the_first_line() {
    let d = tmp("plot");
    refused(
        &["plot", d.to_str().unwrap()],
        &format!(
            "Error: {}/telemetry.csv: cannot read: No such file or directory (os error 2)",
            d.display()
        ),
    );
    std::fs::write(d.join("telemetry.csv"), "t,x\n").unwrap();
    refused(
        &["plot", d.to_str().unwrap()],
        &format!(
            "Error: {}/telemetry.csv:1: the header has no column `y` (expected `{}`)",
            d.display(),
            rollsim::core::sim::TELEMETRY_HEADER
        ),
    );
    std::fs::remove_dir_all(&d).ok();
}

/// A short real recording with the predictive RAC as the drive's choice.
fn recording() -> Recording {
    let path = root().join("scenarios/pylon_course.toml");
    let mut stream = CommandStream::default();
    for k in 0..200 {
        stream.push(k, DriverCommand::steer(0.002 * k as f64));
    }
    Recording {
        scenario_path: path.clone(),
        scenario_text: std::fs::read_to_string(&path).unwrap(),
        steps: 200,
        rac_initially: true,
        rac_toggles: vec![],
        stream,
        controller: Some(ControllerSpec::RacPredictive(Default::default())),
        inputs: Vec::new(),
    }
}

#[test]
fn replay_validates_everything_it_loads() {
    let d = tmp("replay");
    let file = d.join("recording.json");
    let dir = d.to_str().unwrap();
    let json = serde_json::to_string(&recording()).unwrap();
    let cases = [
        (
            "\"epsilon\":0.1",
            "\"epsilon\":5",
            "`controller.epsilon`: 5 is not allowed: must be in (0, 1)",
        ),
        (
            "\"epsilon\":0.1",
            "\"epsilon\":-3",
            "`controller.epsilon`: -3 is not allowed: must be in (0, 1)",
        ),
        (
            "\"sample_period\":0.01",
            "\"sample_period\":0",
            "`controller.sample_period`: 0 is not allowed: must be in (0, 0.1] s",
        ),
        (
            "\"prediction_step\":0.02",
            "\"prediction_step\":0",
            "`controller.prediction_step`: 0 is not allowed: must be ≥ 1e-4 s and ≤ horizon",
        ),
        (
            "\"horizon\":1.5",
            "\"horizon\":1e9",
            "`controller.horizon`: 1e9 is not allowed: must be in (0, 5] s",
        ),
    ];
    for (from, to, message) in cases {
        assert!(json.contains(from), "{from}");
        std::fs::write(&file, json.replace(from, to)).unwrap();
        refused(
            &["replay", dir, "--out", d.join("out").to_str().unwrap()],
            &format!("Error: {}: {message}", file.display()),
        );
    }
    // A discrete RAC recorded with ε = 5.
    let mut rec = recording();
    rec.controller = Some(ControllerSpec::RacDiscrete(Default::default()));
    let json = serde_json::to_string(&rec)
        .unwrap()
        .replace("\"epsilon\":0.1", "\"epsilon\":5");
    std::fs::write(&file, json).unwrap();
    refused(
        &["replay", dir, "--out", d.join("out").to_str().unwrap()],
        &format!(
            "Error: {}: `controller.epsilon`: 5 is not allowed: must be in (0, 1) or \"theorem2\"",
            file.display()
        ),
    );
    // The stream too.
    let mut rec = recording();
    rec.stream.entries[3].1.steering_wheel_angle = 1e300;
    std::fs::write(&file, serde_json::to_string(&rec).unwrap()).unwrap();
    refused(
        &["replay", dir, "--out", d.join("out").to_str().unwrap()],
        &format!(
            "Error: {}: `stream.entries[3]`: steering-wheel angle 1e300 rad is not allowed: must be within ±62.83 rad (±3600°)",
            file.display()
        ),
    );
    // The valid one replays.
    std::fs::write(&file, serde_json::to_string(&recording()).unwrap()).unwrap();
    let (code, line) = rollsim(&["replay", dir, "--out", d.join("out").to_str().unwrap()]);
    assert_eq!(code, 0, "{line}");
    std::fs::remove_dir_all(&d).ok();
}
