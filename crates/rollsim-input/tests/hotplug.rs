//! Hot-plug through the scripted source: disconnect holds the steering, reconnect is
//! picked up; arbitration between devices and keyboard; zero devices.

use rollsim_input::{
    Axis, Calibration, InputManager, Key, MessageLevel, ScriptedSource, ScriptedSourceHandle,
    SteeringSource,
};

const HALF_900: f64 = 7.853_981_633_974_483;

fn setup() -> (InputManager, ScriptedSourceHandle) {
    let (src, h) = ScriptedSource::new();
    let mut m = InputManager::new(&Calibration::default());
    m.add_source(Box::new(src));
    (m, h)
}

fn texts(m: &mut InputManager) -> Vec<String> {
    m.drain_messages().into_iter().map(|m| m.text).collect()
}

#[test]
fn disconnect_holds_steering_and_reconnect_is_picked_up() {
    let (mut m, h) = setup();
    h.connect(3, "Test Wheel");
    m.update(0.01);
    assert!(texts(&mut m)
        .iter()
        .any(|t| t.contains("connected: Test Wheel")));

    h.axis(3, Axis::LeftStickX, -0.51); // half left
    h.axis(3, Axis::RightTrigger2, 0.8); // throttle
    let c = m.update(0.01);
    let held = 0.5 * HALF_900;
    assert!((c.steering_wheel_angle - held).abs() < 1e-9);
    assert!(c.pedals);
    assert_eq!(m.steering_source(), SteeringSource::Device);
    m.drain_messages();

    h.disconnect(3);
    let c = m.update(0.01);
    let msgs = m.drain_messages();
    assert!(
        msgs.iter().any(|msg| msg.level == MessageLevel::Warning
            && msg.text.starts_with("Wheel disconnected: steering held")),
        "{msgs:?}"
    );
    assert_eq!(m.steering_source(), SteeringSource::Held);
    for _ in 0..100 {
        let c2 = m.update(0.01);
        assert_eq!(
            c2.steering_wheel_angle, held,
            "steering holds its last value"
        );
        assert!(
            !c2.pedals && c2.throttle == 0.0,
            "pedals released: cruise control"
        );
    }
    assert_eq!(c.steering_wheel_angle, held);
    // Events from a disconnected device are ignored.
    h.axis(3, Axis::LeftStickX, 1.0);
    assert_eq!(m.update(0.01).steering_wheel_angle, held);

    h.connect(3, "Test Wheel");
    m.update(0.01);
    assert!(texts(&mut m)
        .iter()
        .any(|t| t == "Device connected: Test Wheel"));
    // The wheel was recentred while unplugged: its first report takes over, even at centre.
    h.axis(3, Axis::LeftStickX, 0.0);
    assert_eq!(m.update(0.01).steering_wheel_angle, 0.0);
    assert_eq!(m.steering_source(), SteeringSource::Device);
    h.axis(3, Axis::LeftStickX, 1.0);
    assert!((m.update(0.01).steering_wheel_angle + HALF_900).abs() < 1e-9);
    assert_eq!(
        m.active_device().map(|d| d.name.as_str()),
        Some("Test Wheel")
    );
}

#[test]
fn arrows_take_over_from_a_held_value() {
    let (mut m, h) = setup();
    h.connect(0, "Pad");
    h.axis(0, Axis::LeftStickX, -1.0);
    m.update(0.01);
    h.disconnect(0);
    m.update(0.01);
    m.key_event(Key::Left, true);
    let a = m.update(0.01).steering_wheel_angle;
    // Continues from +450° (already at the lock: stays clamped there).
    assert!((a - HALF_900).abs() < 1e-9, "{a}");
    m.key_event(Key::Left, false);
    m.key_event(Key::Right, true);
    let b = m.update(0.1).steering_wheel_angle;
    assert!(b < a, "keyboard steers from the held angle");
    assert_eq!(m.steering_source(), SteeringSource::Keyboard);
}

#[test]
fn keyboard_until_a_device_moves_then_device_wins() {
    let (mut m, h) = setup();
    h.connect(0, "Wheel");
    m.key_event(Key::Left, true);
    let a = m.update(0.1).steering_wheel_angle;
    assert!(
        (a - 36f64.to_radians()).abs() < 1e-9,
        "keyboard steers while the wheel rests"
    );
    h.axis(0, Axis::LeftStickX, 0.01); // inside the deadzone: not "moved"
    assert!(m.update(0.1).steering_wheel_angle > a);
    assert_eq!(m.steering_source(), SteeringSource::Keyboard);
    h.axis(0, Axis::LeftStickX, 0.5);
    let d = m.update(0.1).steering_wheel_angle;
    assert!(d < 0.0, "device steering wins once moved: {d}");
    assert_eq!(m.steering_source(), SteeringSource::Device);
    // Keyboard pedals still work next to a wheel with no pedals mapped.
    m.key_event(Key::Up, true);
    assert!(m.update(0.5).pedals);
}

#[test]
fn unknown_device_disconnect_is_harmless() {
    let (mut m, h) = setup();
    h.disconnect(9);
    h.connect(1, "Other");
    h.disconnect(1); // not steering: plain notice
    let c = m.update(0.01);
    assert_eq!(c.steering_wheel_angle, 0.0);
    let t = texts(&mut m);
    assert!(t.iter().any(|t| t == "Device disconnected: Other"), "{t:?}");
    assert_eq!(m.steering_source(), SteeringSource::Keyboard);
}

#[test]
fn zero_devices_keyboard_only_starts_cleanly() {
    // gilrs may fail here (no udev) or find nothing; either way the keyboard drives.
    let mut m = InputManager::with_gilrs(&Calibration::default());
    let msgs = m.drain_messages();
    assert!(!msgs.is_empty(), "says why it is keyboard only");
    m.key_event(Key::Right, true);
    let c = m.update(0.25);
    assert!((c.steering_wheel_angle + 90f64.to_radians()).abs() < 1e-9);
    assert!(m.connected_devices().is_empty());
}

#[test]
fn rumble_goes_to_the_active_device() {
    let (mut m, h) = setup();
    h.connect(0, "Pad");
    h.axis(0, Axis::LeftStickX, 0.5);
    m.update(0.01);
    m.set_rollover_feedback(0.3);
    m.set_rollover_feedback(0.85);
    m.set_rollover_feedback(0.2);
    let r = h.rumble_requests();
    assert_eq!(r.len(), 2, "{r:?}");
    assert!((r[0].1 - 0.5).abs() < 1e-12);
    assert_eq!(r[1].1, 0.0, "off again below the threshold");
}
