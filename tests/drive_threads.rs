//! The interactive drive's threading: the physics does not depend on the
//! renderer, and a windowed run under Xvfb shows a picture and exits cleanly.
mod common;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::parse_xwd;

use rand::{Rng, SeedableRng};
use rollsim::app::{spawn_physics, CommandCell, PhysicsConfig, RacReplay, Recording, SnapshotCell};
use rollsim::core::driver::{DriverCommand, ReplayDriver};
use rollsim::core::scenario::Scenario;
use rollsim::core::sim::write_csv;

fn scenario(name: &str) -> Scenario {
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(name),
    )
    .unwrap()
}

fn csv(rows: &[rollsim::core::sim::TelemetryRow]) -> Vec<u8> {
    let mut v = Vec::new();
    write_csv(&mut v, rows).unwrap();
    v
}

/// A run whose render thread sleeps random amounts gives telemetry
/// byte-identical to the headless run of the same command stream.
#[test]
fn physics_is_independent_of_the_renderer() {
    let sc = scenario("pylon_course.toml");
    let commands = Arc::new(CommandCell::default());
    let snapshots = Arc::new(SnapshotCell::default());
    let (tx, rx) = std::sync::mpsc::channel();
    let steps = 4000;
    let physics = spawn_physics(
        sc.clone(),
        commands.clone(),
        snapshots.clone(),
        None,
        PhysicsConfig {
            speed: 4.0,
            max_steps: Some(steps),
            realtime: false,
            scenario_driver: false,
        },
        rx,
        tx.clone(),
    )
    .unwrap();
    let done = Arc::new(AtomicBool::new(false));
    // Input: a command that changes with wall time (like a human).
    let d = done.clone();
    let c = commands.clone();
    let input = std::thread::spawn(move || {
        let t0 = Instant::now();
        while !d.load(Ordering::Relaxed) {
            let t = t0.elapsed().as_secs_f64();
            // (0.8 rad rolls the truck over at the course's 88 km/h by t = 3.9 s.)
            c.set(DriverCommand::steer(0.4 * (2.0 * t).sin()), Instant::now());
            std::thread::sleep(Duration::from_millis(3));
        }
    });
    // "Renderer": reads snapshots with random sleeps.
    let d = done.clone();
    let s = snapshots.clone();
    let render = std::thread::spawn(move || {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut frames = 0u32;
        while !d.load(Ordering::Relaxed) {
            let _ = s.latest();
            frames += 1;
            std::thread::sleep(Duration::from_micros(rng.random_range(0..40_000)));
        }
        frames
    });
    let result = physics.join.join().unwrap().unwrap();
    done.store(true, Ordering::Relaxed);
    input.join().unwrap();
    let frames = render.join().unwrap();
    assert!(frames > 5, "the render thread ran {frames} frames");
    assert_eq!(result.telemetry.len() as u64, steps);
    assert_eq!(result.steps, steps);
    assert!(
        result.stream.entries.len() > 10,
        "the command stream must vary"
    );

    let mut replay = sc.build().unwrap();
    replay.set_driver(Box::new(ReplayDriver {
        stream: result.stream.clone(),
    }));
    for _ in 0..steps {
        replay.step();
    }
    let live = csv(&result.telemetry);
    assert!(
        csv(replay.telemetry()) == live,
        "replayed telemetry differs from the threaded run"
    );

    // The same through a saved recording (JSON round trip of every command).
    let rec = Recording {
        scenario_path: sc.path().to_path_buf(),
        scenario_text: sc.text().to_string(),
        steps,
        rac_initially: result.rac_initially,
        rac_toggles: result.rac_toggles.clone(),
        stream: result.stream,
        controller: None,
        inputs: Vec::new(),
    };
    let dir = std::env::temp_dir().join(format!("rollsim-rec-{}", std::process::id()));
    rec.save(&dir).unwrap();
    let loaded = Recording::load(&dir).unwrap();
    assert_eq!(loaded, rec);
    let sim = loaded.replay(RacReplay::AsRecorded).unwrap();
    assert!(
        csv(sim.telemetry()) == live,
        "replay from the saved recording differs"
    );
}

/// `drive --scripted-input`: the scenario's own (two-point) driver steers in
/// the physics thread, its commands are recorded, and their replay is
/// bit-exact, with the RAC in the loop.
#[test]
fn the_scripted_course_driver_replays_bit_exactly() {
    let mut sc = scenario("pylon_course_rac_discrete.toml");
    sc = sc.edit(|f| f.driver.preset = "aggressive".into()).unwrap();
    let commands = Arc::new(CommandCell::default());
    // A device command that must be ignored.
    commands.set(DriverCommand::steer(1.0), Instant::now());
    let (tx, rx) = std::sync::mpsc::channel();
    let steps = 14_000;
    let physics = spawn_physics(
        sc.clone(),
        commands,
        Arc::new(SnapshotCell::default()),
        None,
        PhysicsConfig {
            speed: f64::INFINITY,
            max_steps: Some(steps),
            realtime: false,
            scenario_driver: true,
        },
        rx,
        tx,
    )
    .unwrap();
    let result = physics.join.join().unwrap().unwrap();
    assert_eq!(result.steps, steps);
    assert!(result.stream.entries.len() > 100, "the driver steers");
    assert!(result
        .stream
        .entries
        .iter()
        .all(|e| e.1.steering_wheel_angle.abs() < 1.0));
    // The headless run of the scenario's driver is the same run.
    let mut headless = sc.build().unwrap();
    for _ in 0..steps {
        headless.step();
    }
    assert!(csv(headless.telemetry()) == csv(&result.telemetry));
    let last = result.telemetry.last().unwrap();
    assert!(
        last.y > 0.0,
        "past x = 227 m the driver changes to the left lane (y = {})",
        last.y
    );
    // And the replay of the recorded stream.
    let mut replay = sc.build().unwrap();
    replay.set_driver(Box::new(ReplayDriver {
        stream: result.stream,
    }));
    for _ in 0..steps {
        replay.step();
    }
    assert!(csv(replay.telemetry()) == csv(&result.telemetry));
}

/// Opens `rollsim drive` with scripted input under Xvfb (started by the
/// README's test command) on the present path `present`, takes a screenshot,
/// checks that it is not blank, that its colours are the scene's (blue sky,
/// green grass: a swapped red/blue channel fails) and that the process exits 0.
fn windowed_smoke_test(present: &str) {
    // One window at a time: both would sit at the same place on the screen.
    static SCREEN: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _screen = SCREEN.lock().unwrap_or_else(|e| e.into_inner());
    let display = std::env::var("DISPLAY").unwrap_or_default();
    assert!(
        !display.is_empty(),
        "no DISPLAY: run the tests with scripts/test.sh, which starts Xvfb (package xvfb)"
    );
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_rollsim"))
        .args([
            "drive",
            "--scripted-input",
            "--exit-after",
            "6",
            "--no-ffb",
            "--no-record",
            "--size",
            "640x360",
            "--present",
            present,
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .spawn()
        .expect("cannot start rollsim drive");
    std::thread::sleep(Duration::from_secs(4));
    let shot = std::process::Command::new("xwd")
        .args(["-root", "-silent", "-display", &display])
        .output()
        .expect("cannot run xwd (package x11-apps)");
    let status = child.wait().unwrap();
    assert!(
        status.success(),
        "rollsim drive --present {present} exited with {status}"
    );
    assert!(shot.status.success(), "xwd failed");
    let (w, h, px) = parse_xwd(&shot.stdout);
    assert!(w >= 640 && h >= 360);
    // The window sits at the root's top-left corner (Xvfb has no window manager).
    let window: Vec<[u8; 3]> = (0..360)
        .flat_map(|y| (0..640).map(move |x| (y, x)))
        .map(|(y, x)| px[y * w as usize + x])
        .collect();
    let mut colours = std::collections::HashSet::new();
    let (mut bright, mut sky, mut grass) = (0usize, 0usize, 0usize);
    for p in &window {
        let [r, g, b] = p.map(|c| c as i32);
        colours.insert([p[0] >> 3, p[1] >> 3, p[2] >> 3]);
        if r + g + b > 150 {
            bright += 1;
        }
        if b > r + 40 && b > g {
            sky += 1;
        }
        if g > r + 20 && g > b + 20 {
            grass += 1;
        }
    }
    let n = window.len();
    assert!(
        colours.len() > 50,
        "--present {present}: the window looks blank: {} colours",
        colours.len()
    );
    assert!(
        bright > n / 20,
        "--present {present}: the window is mostly black: {bright} bright pixels of {n}"
    );
    assert!(
        sky > n / 20 && grass > n / 20,
        "--present {present}: the colours are not the scene's ({sky} sky-blue and {grass} grass-green pixels of {n}; red and blue swapped?)"
    );
}

#[test]
fn windowed_smoke_test_under_xvfb_shared_memory_present() {
    windowed_smoke_test("shm");
}

#[test]
fn windowed_smoke_test_under_xvfb_swapchain_present() {
    windowed_smoke_test("swapchain");
}
