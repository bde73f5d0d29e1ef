//! Axis mapping from raw values, through the scripted fake source and the manager.

use rollsim_input::{
    Axis, Button, Calibration, InputAction, InputManager, PedalAxis, ScriptedSource,
    ScriptedSourceHandle,
};

const HALF_900: f64 = 7.853_981_633_974_483; // 450° in rad

fn manager(cal: &Calibration) -> (InputManager, ScriptedSourceHandle) {
    let (src, h) = ScriptedSource::new();
    let mut m = InputManager::new(cal);
    m.add_source(Box::new(src));
    h.connect(0, "Test Wheel");
    (m, h)
}

fn wheel_calibration() -> Calibration {
    Calibration {
        throttle: Some(PedalAxis::new(Axis::RightZ, true)),
        brake: Some(PedalAxis::new(Axis::LeftZ, true)),
        ..Calibration::default()
    }
}

fn steer(m: &mut InputManager, h: &ScriptedSourceHandle, raw: f64) -> f64 {
    h.axis(0, Axis::LeftStickX, raw);
    m.update(0.01).steering_wheel_angle
}

#[test]
fn centre_and_full_lock_both_ways() {
    let (mut m, h) = manager(&wheel_calibration());
    // Moved first so the device takes over, then back to centre.
    assert!(
        (steer(&mut m, &h, -1.0) - HALF_900).abs() < 1e-9,
        "full left (raw −1) = +450°"
    );
    assert!(
        (steer(&mut m, &h, 1.0) + HALF_900).abs() < 1e-9,
        "full right (raw +1) = −450°"
    );
    assert_eq!(steer(&mut m, &h, 0.0), 0.0, "centre");
    // Half left: with the 0.02 deadzone rescaled, raw −0.51 → (0.51−0.02)/0.98 = 0.5.
    assert!((steer(&mut m, &h, -0.51) - 0.5 * HALF_900).abs() < 1e-9);
}

#[test]
fn deadzone_zeroes_small_values_and_rescales() {
    let mut cal = wheel_calibration();
    cal.steering.deadzone = 0.1;
    let (mut m, h) = manager(&cal);
    steer(&mut m, &h, -1.0); // engage the device
    assert_eq!(steer(&mut m, &h, 0.05), 0.0);
    assert_eq!(steer(&mut m, &h, -0.1), 0.0);
    let a = steer(&mut m, &h, -0.55); // (0.55 − 0.1)/0.9 = 0.5
    assert!((a - 0.5 * HALF_900).abs() < 1e-9, "got {a}");
    assert!(
        (steer(&mut m, &h, -1.0) - HALF_900).abs() < 1e-9,
        "still reaches full lock"
    );
}

#[test]
fn inverted_pedals_released_at_plus_one() {
    let (mut m, h) = manager(&wheel_calibration());
    // Released: +1 on an inverted axis.
    h.axis(0, Axis::RightZ, 1.0);
    h.axis(0, Axis::LeftZ, 1.0);
    let c = m.update(0.01);
    assert_eq!((c.throttle, c.brake, c.pedals), (0.0, 0.0, false));
    // Throttle fully down (−1), brake half (0 → 0.5 before the deadzone).
    h.axis(0, Axis::RightZ, -1.0);
    h.axis(0, Axis::LeftZ, 0.0);
    let c = m.update(0.01);
    assert!((c.throttle - 1.0).abs() < 1e-12, "throttle {}", c.throttle);
    let expect_brake = (0.5 - 0.05) / 0.95;
    assert!((c.brake - expect_brake).abs() < 1e-12, "brake {}", c.brake);
    assert!(c.pedals);
    // Slightly pressed, inside the 5 % deadzone: released, cruise control.
    h.axis(0, Axis::RightZ, 0.95);
    h.axis(0, Axis::LeftZ, 1.0);
    let c = m.update(0.01);
    assert_eq!((c.throttle, c.brake, c.pedals), (0.0, 0.0, false));
}

#[test]
fn pedal_axis_not_reported_reads_released() {
    // An inverted pedal that never reported must not read as half pressed.
    let (mut m, h) = manager(&wheel_calibration());
    let c = steer(&mut m, &h, -0.5);
    assert!(c > 0.0);
    let c = m.update(0.01);
    assert_eq!((c.throttle, c.brake, c.pedals), (0.0, 0.0, false));
}

#[test]
fn custom_lock_to_lock_range_540() {
    let cal = Calibration {
        lock_to_lock_deg: 540.0,
        ..wheel_calibration()
    };
    let (mut m, h) = manager(&cal);
    let half = 270f64.to_radians();
    assert!((steer(&mut m, &h, -1.0) - half).abs() < 1e-9);
    assert!((steer(&mut m, &h, 1.0) + half).abs() < 1e-9);
    assert!((half - 4.712_388_980_384_69).abs() < 1e-9);
}

#[test]
fn inverted_steering_and_centre_offset() {
    let mut cal = wheel_calibration();
    cal.steering.invert = true;
    cal.steering.centre = 0.1;
    cal.steering.deadzone = 0.0;
    let (mut m, h) = manager(&cal);
    assert!(
        (steer(&mut m, &h, 1.0) - HALF_900).abs() < 1e-9,
        "inverted: +1 = full left"
    );
    assert!(
        steer(&mut m, &h, 0.1).abs() < 1e-12,
        "raw centre 0.1 = straight"
    );
}

#[test]
fn buttons_map_to_actions_once_per_press() {
    let (mut m, h) = manager(&wheel_calibration());
    h.button(0, Button::South, true);
    h.button(0, Button::South, false);
    h.button(0, Button::Select, true);
    h.button(0, Button::East, true); // unmapped
    m.update(0.01);
    assert_eq!(
        m.drain_actions(),
        vec![InputAction::ToggleRac, InputAction::Restart]
    );
    assert!(m.drain_actions().is_empty());
}

#[test]
fn gamepad_triggers_as_pedals_by_default() {
    let (mut m, h) = manager(&Calibration::default());
    h.axis(0, Axis::RightTrigger2, 1.0);
    let c = m.update(0.01);
    assert!((c.throttle - 1.0).abs() < 1e-12 && c.brake == 0.0 && c.pedals);
}
