//! Keyboard fallback: rate-limited ramp, return to centre, clamp at the lock, actions.

use rollsim_input::{InputAction, Key, KeyboardConfig, KeyboardDriver};

fn kb() -> KeyboardDriver {
    // 360°/s out, 540°/s back, 900° lock to lock; on/off pedals.
    KeyboardDriver::new(
        KeyboardConfig {
            pedal_ramp_s: 0.0,
            ..KeyboardConfig::default()
        },
        900.0,
    )
}

fn run(k: &mut KeyboardDriver, seconds: f64, dt: f64) -> f64 {
    let n = (seconds / dt).round() as usize;
    let mut a = 0.0;
    for _ in 0..n {
        a = k.update(dt).steering_wheel_angle;
    }
    a
}

#[test]
fn ramp_is_rate_limited() {
    let mut k = kb();
    k.key_event(Key::Left, true);
    let a = run(&mut k, 0.5, 0.01);
    assert!(
        (a - 180f64.to_radians()).abs() < 1e-9,
        "0.5 s at 360°/s = 180° left, got {a}"
    );
    // Each step moves by at most 360°/s · dt.
    let before = k.angle();
    let after = k.update(0.01).steering_wheel_angle;
    assert!((after - before - 3.6f64.to_radians()).abs() < 1e-9);

    let mut k = kb();
    k.key_event(Key::Right, true);
    let a = run(&mut k, 0.25, 0.005);
    assert!(
        (a + 90f64.to_radians()).abs() < 1e-9,
        "right is negative, got {a}"
    );
}

#[test]
fn returns_to_centre_faster_without_overshoot() {
    let mut k = kb();
    k.key_event(Key::Left, true);
    run(&mut k, 0.5, 0.01); // 180°
    k.key_event(Key::Left, false);
    let a = run(&mut k, 0.2, 0.01); // 540°/s · 0.2 s = 108° back
    assert!(
        (a - 72f64.to_radians()).abs() < 1e-9,
        "got {}",
        a.to_degrees()
    );
    let a = run(&mut k, 1.0, 0.01);
    assert_eq!(a, 0.0, "settles exactly at centre");
}

#[test]
fn clamps_at_lock() {
    let mut k = kb();
    k.key_event(Key::Right, true);
    let a = run(&mut k, 5.0, 0.01);
    assert!(
        (a + 450f64.to_radians()).abs() < 1e-12,
        "−450° at full right lock"
    );
    let mut k = KeyboardDriver::new(KeyboardConfig::default(), 540.0);
    k.key_event(Key::Left, true);
    assert!((run(&mut k, 5.0, 0.02) - 270f64.to_radians()).abs() < 1e-12);
}

#[test]
fn pedals_and_actions() {
    let mut k = kb();
    let c = k.update(0.01);
    assert!(!c.pedals && c.throttle == 0.0);
    k.key_event(Key::Up, true);
    let c = k.update(0.01);
    assert_eq!((c.throttle, c.brake, c.pedals), (1.0, 0.0, true));
    k.key_event(Key::Up, false);
    k.key_event(Key::Down, true);
    let c = k.update(0.01);
    assert_eq!((c.throttle, c.brake, c.pedals), (0.0, 1.0, true));
    k.key_event(Key::Down, false);
    assert!(!k.update(0.01).pedals, "released: cruise control");

    for key in [Key::R, Key::Space, Key::C, Key::P, Key::Escape, Key::F3] {
        k.key_event(key, true);
        k.key_event(key, true); // auto-repeat while held: ignored
        k.key_event(key, false);
    }
    let actions = k.drain_actions();
    assert_eq!(
        actions,
        vec![
            InputAction::Restart,
            InputAction::ToggleRac,
            InputAction::CycleCamera,
            InputAction::Pause,
            InputAction::Quit,
            InputAction::ToggleDebugOverlay
        ]
    );
    assert!(k.drain_actions().is_empty());
    k.key_event(Key::R, true);
    assert_eq!(
        k.drain_actions(),
        vec![InputAction::Restart],
        "a new press fires again"
    );
}

#[test]
fn ramped_pedals() {
    let mut k = KeyboardDriver::new(KeyboardConfig::default(), 900.0); // 0.2 s ramp
    k.key_event(Key::Up, true);
    let c = k.update(0.1);
    assert!((c.throttle - 0.5).abs() < 1e-12);
    let c = k.update(0.2);
    assert_eq!(c.throttle, 1.0);
}
