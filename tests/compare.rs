//! The compare replay (`rollsim replay DIR --compare`): both of its runs are
//! the separate replays with the RAC on and off, bit for bit, and its
//! `compare.json` says what their `summary.json` files say.
use std::path::{Path, PathBuf};

use rollsim::app::compare::{demo_recording, CompareReplay};
use rollsim::app::{RacReplay, Recording};
use rollsim::core::sim::write_csv;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn demo_dir() -> PathBuf {
    root().join("examples/demo_drive")
}

fn csv(rows: &[rollsim::core::sim::TelemetryRow]) -> Vec<u8> {
    let mut v = Vec::new();
    write_csv(&mut v, rows).unwrap();
    v
}

/// Lockstep: the RAC-on and RAC-off runs of the compare replay give the
/// telemetry, summaries and final snapshots of two separate replays.
#[test]
fn compare_runs_are_bit_identical_to_separate_replays() {
    let rec = Recording::load(&demo_dir()).unwrap();
    let (history, on_sim, off_sim) = CompareReplay::new(&rec, None).unwrap().run_to_end();
    let on = rec.replay(RacReplay::On).unwrap();
    let off = rec.replay(RacReplay::Off).unwrap();
    assert!(
        csv(on_sim.telemetry()) == csv(on.telemetry()),
        "RAC-on telemetry differs from `rollsim replay --rac on`"
    );
    assert!(
        csv(off_sim.telemetry()) == csv(off.telemetry()),
        "RAC-off telemetry differs from `rollsim replay --rac off`"
    );
    assert_eq!(history.on, on.summary());
    assert_eq!(history.off, off.summary());
    // The history shows each run's state at the step where its replay stopped.
    let k_on = on.steps() as usize;
    let k_off = off.steps() as usize;
    assert_eq!(history.frames[k_on].0, on.snapshot());
    assert_eq!(history.frames[k_off].1, off.snapshot());
    // Both started from the same state and saw the same inputs.
    assert_eq!(history.frames[0].0.x, history.frames[0].1.x);
    assert_eq!(
        history.frames[100].0.steering_wheel_driver,
        history.frames[100].1.steering_wheel_driver
    );
    // The demo: the RAC saves the truck that rolls over without it (it keeps
    // all wheels down; holding |R| at 1 − ε it runs 0.6 m wide in the last
    // lane change, so it is not `completed` on the road: see the README).
    assert!(!history.on.wheel_lift && !history.on.rolled_over);
    assert_eq!(history.on.pylons_hit, 0);
    assert!(history.on.override_episodes > 0);
    assert!(history.off.rolled_over);
    let tl = &history.timeline;
    assert_eq!(tl.overrides.len() as u32, history.on.override_episodes);
    assert!(tl.ghost_lift.unwrap() < tl.ghost_rollover.unwrap());
    // After its rollover the ghost keeps falling on screen.
    let last = history.frames.last().unwrap().1;
    assert!(last.tip_angle.abs() > off.snapshot().tip_angle.abs());
}

/// The shipped demo recording is what `examples/make_demo_recording.rs` writes.
#[test]
fn the_shipped_demo_recording_is_reproducible() {
    let shipped = Recording::load(&demo_dir()).unwrap();
    let made = demo_recording(root()).unwrap();
    assert!(
        shipped == made,
        "examples/demo_drive/recording.json is stale: cargo run --release --example make_demo_recording"
    );
}

fn rollsim(args: &[&str]) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rollsim"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("cannot start rollsim");
    assert!(
        out.status.success(),
        "rollsim {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn first_event_t(summary: &serde_json::Value, kind: &str) -> serde_json::Value {
    summary["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["event"] == kind)
        .map(|e| e["t"].clone())
        .unwrap_or(serde_json::Value::Null)
}

/// `compare.json` agrees field by field with the `summary.json` of
/// `rollsim replay --rac on` and `--rac off`; the frames and figures exist.
#[test]
fn compare_json_agrees_with_separate_replays() {
    let tmp = std::env::temp_dir().join(format!("rollsim-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let demo = demo_dir();
    let demo = demo.to_str().unwrap();
    let dir = |n: &str| tmp.join(n).to_str().unwrap().to_owned();
    rollsim(&["replay", demo, "--rac", "on", "--out", &dir("on")]);
    rollsim(&["replay", demo, "--rac", "off", "--out", &dir("off")]);
    rollsim(&[
        "replay",
        demo,
        "--compare",
        "--out",
        &dir("cmp"),
        "--size",
        "320x180",
        "--at",
        "5,override",
    ]);
    let report = json(&tmp.join("cmp/compare.json"));
    let mut fields = 0;
    for (key, run) in [("rac_on", "on"), ("rac_off", "off")] {
        let summary = json(&tmp.join(run).join("summary.json"));
        let figures = report[key].as_object().unwrap();
        for (name, value) in figures {
            let expected = match name.as_str() {
                "wheel_lift_t" => first_event_t(&summary, "wheel-lift"),
                "rollover_t" => first_event_t(&summary, "rollover"),
                _ => summary[name].clone(),
            };
            assert!(!expected.is_null() || value.is_null(), "{key}.{name}");
            assert_eq!(value, &expected, "{key}.{name}");
            fields += 1;
        }
    }
    assert!(fields >= 2 * 12, "compare.json has {fields} run fields");
    assert_eq!(report["rac_off"]["rolled_over"], true);
    assert_eq!(report["rac_on"]["wheel_lift"], false);
    assert_eq!(report["rac_on"]["rolled_over"], false);
    // Override, wheel lift, rollover and the --at time.
    let frames = report["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4, "{frames:?}");
    for f in frames.iter().chain(report["figures"].as_array().unwrap()) {
        let name = f.get("file").unwrap_or(f).as_str().unwrap();
        let img = image::open(tmp.join("cmp").join(name)).unwrap();
        assert!(img.width() >= 320, "{name}");
    }
    assert!(frames.iter().any(|f| f["event"] == "rollover"));
    let _ = std::fs::remove_dir_all(&tmp);
}

/// The compare view's default camera keeps both trucks in the frame at every
/// event of the demo: the first override, the ghost's wheel lift, its
/// rollover and a second after it (1280×720 and 640×360).
#[test]
fn the_two_truck_camera_frames_both_trucks_at_every_event() {
    use rollsim::render::camera::pair_points;
    use rollsim::render::CompareCamera;
    let rec = Recording::load(&demo_dir()).unwrap();
    let (history, _, _) = CompareReplay::new(&rec, None).unwrap().run_to_end();
    let tl = &history.timeline;
    let rollover = tl.ghost_rollover.unwrap();
    let events = [
        ("first override", tl.overrides[0].0),
        ("ghost's wheel lift", tl.ghost_lift.unwrap()),
        ("ghost's rollover", rollover),
        ("a second after", rollover + 1.0),
    ];
    for (what, t) in events {
        let hud = history.hud(history.index_at(t), true);
        let (a, b) = (hud.controlled, hud.uncontrolled);
        for aspect in [16.0 / 9.0, 2.0] {
            let cam = CompareCamera::Both.camera(&history.scene, &a, &b, aspect);
            let vp = cam.view_proj(aspect);
            for p in pair_points(&history.scene, &a, &b) {
                let c = vp * p.extend(1.0);
                let (x, y) = (c.x / c.w, c.y / c.w);
                assert!(
                    c.w > 0.0 && x.abs() <= 1.0 && y.abs() <= 1.0,
                    "{what} (t = {t:.2} s): a corner at {p} is off the frame ({x:.2}, {y:.2})"
                );
            }
        }
    }
    // A second after the rollover the trucks are far apart: the view has
    // moved back from the chase distance to keep both.
    let hud = history.hud(history.index_at(rollover + 1.0), true);
    let apart =
        (hud.controlled.y - hud.uncontrolled.y).hypot(hud.controlled.x - hud.uncontrolled.x);
    assert!(apart > 5.0, "the ghost is {apart:.1} m away");
}
