//! Force feedback: the law's sign and magnitude, the thread's rate, pause and exit.
//!
//! Sign convention under test: positive torque turns the wheel to the left; R > 0
//! (right wheels loaded, left turn) must push the wheel to the right (negative), with
//! magnitude F_max · R².

use std::time::{Duration, Instant};

use rollsim_input::ffb::{
    open_wheel_sink, rollover_torque, rumble_strength, FfbCell, FfbConfig, FfbInput, FfbLaw,
    ForceFeedbackThread, NullSink, RecordingSink, SinkRecording,
};

/// Only the rollover term: no spring, damping, jolt or ripple; fast slew.
fn pure_law_config() -> FfbConfig {
    FfbConfig {
        f_max: 0.6,
        spring: 0.0,
        damping: 0.0,
        jolt: 0.0,
        ripple: 0.0,
        slew_rate: 1000.0,
        ..FfbConfig::default()
    }
}

fn input(r: f64) -> FfbInput {
    FfbInput {
        rollover_coefficient: r,
        ..FfbInput::default()
    }
}

fn wait_until(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    f()
}

#[test]
fn law_sign_and_magnitude() {
    let mut law = FfbLaw::new(pure_law_config());
    for r in [-1.0, -0.8, -0.3, 0.0, 0.3, 0.5, 0.9, 1.0] {
        let mut f = 0.0;
        for _ in 0..10 {
            f = law.step(Some(&input(r)), 0.004);
        }
        let expected = -0.6 * r * f64::abs(r);
        assert!((f - expected).abs() < 1e-12, "R = {r}: {f} vs {expected}");
        assert!(r <= 0.0 || f < 0.0, "R > 0 (left turn) pushes right");
        assert!(r >= 0.0 || f > 0.0, "R < 0 (right turn) pushes left");
    }
    assert_eq!(rollover_torque(2.0, 0.6), -0.6, "R clamped to 1");
    assert_eq!(rollover_torque(f64::NAN, 0.6), 0.0);
}

#[test]
fn output_is_clamped_and_slew_limited() {
    let cfg = FfbConfig {
        slew_rate: 10.0,
        ..pure_law_config()
    };
    let mut law = FfbLaw::new(FfbConfig {
        f_max: 1.0,
        spring: 5.0, // with θ = −1 rad: +5 before the clamp
        ..cfg
    });
    let i = FfbInput {
        steering_wheel_angle: -1.0,
        ..input(0.0)
    };
    let mut prev = 0.0;
    for _ in 0..100 {
        let f = law.step(Some(&i), 0.004);
        assert!(f - prev <= 10.0 * 0.004 + 1e-12, "slew limited");
        assert!(f <= 1.0);
        prev = f;
    }
    assert_eq!(prev, 1.0, "reaches the clamp");
}

#[test]
fn spring_and_damping_oppose_angle_and_rate() {
    let mut law = FfbLaw::new(FfbConfig {
        spring: 0.1,
        damping: 0.0,
        ..pure_law_config()
    });
    let f = law.step(
        Some(&FfbInput {
            steering_wheel_angle: 2.0,
            ..input(0.0)
        }),
        0.004,
    );
    assert!((f + 0.2).abs() < 1e-12, "spring −k·θ: {f}");

    // Damping from the estimated rate: θ = 3 t rad.
    let mut law = FfbLaw::new(FfbConfig {
        spring: 0.0,
        damping: 0.05,
        rate_filter_ms: 0.0,
        ..pure_law_config()
    });
    let mut f = 0.0;
    for k in 0..50 {
        let t = f64::from(k) * 0.004;
        f = law.step(
            Some(&FfbInput {
                t,
                steering_wheel_angle: 3.0 * t,
                ..input(0.0)
            }),
            0.004,
        );
    }
    assert!((law.steering_rate() - 3.0).abs() < 1e-9);
    assert!((f + 0.15).abs() < 1e-9, "damping −c·θ̇: {f}");
}

#[test]
fn jolt_when_rac_overrides() {
    let cfg = FfbConfig {
        jolt: 0.3,
        jolt_ms: 40.0,
        ..pure_law_config()
    };
    let mut law = FfbLaw::new(cfg);
    let base = -0.6 * 0.81;
    let driver = input(0.9);
    let over = FfbInput {
        override_active: true,
        ..driver
    };
    assert!((law.step(Some(&driver), 0.004) - base).abs() < 1e-12);
    let f = law.step(Some(&over), 0.004);
    assert!(
        (f - (base - 0.3)).abs() < 1e-12,
        "jolt out of the turn: {f}"
    );
    for _ in 0..20 {
        law.step(Some(&over), 0.004);
    }
    assert!(
        (law.step(Some(&over), 0.004) - base).abs() < 1e-12,
        "jolt over"
    );
}

fn spawn(cfg: FfbConfig) -> (ForceFeedbackThread, FfbCell, SinkRecording) {
    let (sink, rec) = RecordingSink::new();
    let cell = FfbCell::new();
    let t = ForceFeedbackThread::spawn(cell.clone(), Box::new(sink), cfg).expect("spawn");
    (t, cell, rec)
}

#[test]
fn thread_applies_law_to_sink() {
    let (t, cell, rec) = spawn(pure_law_config());
    cell.publish(input(0.5));
    assert!(
        wait_until(Duration::from_secs(2), || rec
            .last()
            .is_some_and(|f| (f + 0.15).abs() < 1e-12)),
        "R = 0.5 → −0.6·0.25, last {:?}",
        rec.last()
    );
    cell.publish(input(-0.8));
    assert!(
        wait_until(Duration::from_secs(2), || rec
            .last()
            .is_some_and(|f| (f - 0.384).abs() < 1e-12)),
        "R = −0.8 → +0.384, last {:?}",
        rec.last()
    );
    t.stop();
}

#[test]
fn thread_rate_at_least_500_hz_nominal_1000() {
    let cfg = pure_law_config();
    assert_eq!(cfg.rate_hz, 1000.0, "nominal rate");
    let (t, cell, rec) = spawn(cfg);
    cell.publish(input(0.3));
    std::thread::sleep(Duration::from_millis(100)); // settle
    let t0 = Instant::now();
    std::thread::sleep(Duration::from_millis(750));
    let t1 = Instant::now();
    let n = rec
        .samples()
        .iter()
        .filter(|s| s.at >= t0 && s.at < t1)
        .count();
    t.stop();
    // 1 kHz nominal → ~750 in 0.75 s; ≥ 375 (= 500 Hz) leaves margin for a loaded machine.
    assert!(n >= 375, "{n} updates in 0.75 s");
    assert!(n <= 790, "{n} updates in 0.75 s: no bursts");
}

#[test]
fn zero_on_pause_and_resume() {
    let (t, cell, rec) = spawn(pure_law_config());
    cell.publish(input(0.9));
    assert!(wait_until(Duration::from_secs(2), || rec
        .last()
        .is_some_and(|f| f < -0.4)));
    let paused_at = Instant::now();
    t.set_paused(true);
    std::thread::sleep(Duration::from_millis(100));
    let after: Vec<f64> = rec
        .samples()
        .iter()
        .filter(|s| s.at > paused_at + Duration::from_millis(20))
        .map(|s| s.force)
        .collect();
    assert!(after.len() >= 5, "still ticking while paused");
    assert!(
        after.iter().all(|f| *f == 0.0),
        "zero while paused: {after:?}"
    );
    cell.publish(input(0.9));
    t.set_paused(false);
    assert!(wait_until(Duration::from_secs(2), || rec
        .last()
        .is_some_and(|f| f < -0.4)));
    t.stop();
}

#[test]
fn zero_on_exit() {
    let (t, cell, rec) = spawn(pure_law_config());
    cell.publish(input(-1.0));
    assert!(wait_until(Duration::from_secs(2), || rec
        .last()
        .is_some_and(|f| f > 0.5)));
    t.stop();
    assert_eq!(rec.last(), Some(0.0), "last value sent is zero");
    assert_eq!(rec.stops(), 1, "sink stopped once");
    let n = rec.count();
    std::thread::sleep(Duration::from_millis(30));
    assert_eq!(rec.count(), n, "nothing after exit");

    // Drop does the same as stop.
    let (t, cell, rec) = spawn(pure_law_config());
    cell.publish(input(-1.0));
    assert!(wait_until(Duration::from_secs(2), || rec
        .last()
        .is_some_and(|f| f > 0.5)));
    drop(t);
    assert_eq!((rec.last(), rec.stops()), (Some(0.0), 1));
}

#[test]
fn stale_or_missing_input_fades_to_zero() {
    let (t, cell, rec) = spawn(FfbConfig {
        stale_ms: 50.0,
        ..pure_law_config()
    });
    std::thread::sleep(Duration::from_millis(30));
    assert!(
        rec.samples().iter().all(|s| s.force == 0.0),
        "empty cell → zero"
    );
    cell.publish(input(1.0));
    assert!(wait_until(Duration::from_secs(2), || rec.last() == Some(-0.6)));
    // No new snapshot for > 50 ms (physics stalled): fades out.
    assert!(wait_until(Duration::from_secs(2), || rec.last() == Some(0.0)));
    t.stop();
}

#[test]
fn no_wheel_nothing_fails() {
    // This machine has no /dev/input: a null sink and a reason, and the thread runs.
    let (sink, _msg) = open_wheel_sink(None);
    let cell = FfbCell::new();
    let t = ForceFeedbackThread::spawn(cell.clone(), sink, FfbConfig::default()).expect("spawn");
    cell.publish(input(0.5));
    std::thread::sleep(Duration::from_millis(20));
    assert!(t.updates() > 0);
    assert!(t.drain_messages().is_empty());
    t.stop();
    let t = ForceFeedbackThread::spawn(FfbCell::new(), Box::new(NullSink), FfbConfig::default());
    assert!(t.is_ok());
}

#[test]
fn rumble_rises_near_the_boundary() {
    let cfg = FfbConfig::default(); // threshold 0.7, gain 1
    assert_eq!(rumble_strength(0.5, &cfg), 0.0);
    assert_eq!(rumble_strength(-0.7, &cfg), 0.0);
    assert!((rumble_strength(0.85, &cfg) - 0.5).abs() < 1e-12);
    assert!((rumble_strength(-1.0, &cfg) - 1.0).abs() < 1e-12);
}

#[test]
fn cell_carries_the_snapshot_fields() {
    use rollsim_core::sim::{Snapshot, SteeringMode};
    let cell = FfbCell::new();
    assert_eq!(cell.latest(), None);
    let snap = Snapshot {
        t: 1.5,
        rollover_coefficient: 0.7,
        steering_wheel_driver: 0.4,
        steering_wheel_command: -0.2,
        mode: SteeringMode::Override,
        ..Snapshot::default()
    };
    cell.publish_snapshot(&snap);
    let (seq, v) = cell.latest_with_seq();
    let v = v.expect("published");
    assert_eq!(
        (v.t, v.rollover_coefficient, v.steering_wheel_angle),
        (1.5, 0.7, 0.4)
    );
    assert!(v.override_active);
    cell.clear();
    let (seq2, v2) = cell.latest_with_seq();
    assert!(seq2 != seq && v2.is_none());
}

#[test]
fn thread_types_are_send() {
    fn send<T: Send>() {}
    fn sync<T: Sync>() {}
    send::<ForceFeedbackThread>();
    send::<rollsim_input::InputManager>();
    send::<FfbCell>();
    sync::<FfbCell>();
}
