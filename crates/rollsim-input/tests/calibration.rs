//! Calibration file: round trip, defaults on a missing file, errors naming file and field,
//! and the proposal from recorded axes.

use std::path::PathBuf;

use rollsim_input::calibration::{CalibrationRecorder, CALIBRATION_ENV};
use rollsim_input::{
    calibration_path, Axis, Button, Calibration, CalibrationError, DeviceId, PedalAxis,
};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rollsim-input-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn custom() -> Calibration {
    let mut c = Calibration {
        lock_to_lock_deg: 540.0,
        throttle: Some(PedalAxis::new(Axis::RightZ, true)),
        brake: Some(PedalAxis {
            axis: Axis::Code(5),
            invert: true,
            deadzone: 0.08,
        }),
        clutch: Some(PedalAxis::new(Axis::LeftStickY, true)),
        ..Calibration::default()
    };
    c.steering.invert = true;
    c.steering.centre = -0.03;
    c.steering.deadzone = 0.0;
    c.buttons.quit = Some(Button::Code(297));
    c.buttons.toggle_rac = None;
    c.ffb.f_max = 0.8;
    c.ffb.spring = 0.0;
    c.ffb.invert = true;
    c.keyboard.steer_rate_deg_s = 200.0;
    c
}

#[test]
fn round_trip() {
    let dir = temp("roundtrip");
    let path = dir.join("sub/calibration.toml");
    let c = custom();
    c.save(&path).expect("save");
    let back = Calibration::load(&path).expect("load");
    assert_eq!(back, c);
    let text = std::fs::read_to_string(&path).expect("read");
    assert!(text.contains("lock_to_lock_deg = 540.0"), "{text}");
    assert!(text.contains("axis = \"code:5\""), "{text}");
    assert!(
        text.contains("toggle_rac = \"none\""),
        "None is written as none: {text}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn missing_file_gives_defaults() {
    let path = temp("missing").join("calibration.toml");
    let c = Calibration::load(&path).expect("missing is fine");
    assert_eq!(c, Calibration::default());
    assert_eq!(c.lock_to_lock_deg, 900.0);
    assert_eq!(c.ffb.rate_hz, 1000.0);
    // And a partial file fills the rest with defaults.
    let c = Calibration::from_toml_str("[ffb]\nf_max = 0.3\n", &path).expect("partial");
    assert_eq!(c.ffb.f_max, 0.3);
    assert_eq!(c.steering, Calibration::default().steering);
}

fn parse_err(text: &str) -> (String, CalibrationError) {
    // One folder per call: the tests run in parallel and `temp` clears its folder.
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = temp(&format!("bad-{n}"));
    std::fs::create_dir_all(&dir).expect("mkdir");
    let path = dir.join("my-calibration.toml");
    std::fs::write(&path, text).expect("write");
    let e = Calibration::load(&path).expect_err("must fail");
    (e.to_string(), e)
}

#[test]
fn malformed_value_names_file_line_and_field() {
    let (msg, e) = parse_err("lock_to_lock_deg = 900.0\n\n[steering]\ndeadzone = \"small\"\n");
    assert!(msg.contains("my-calibration.toml"), "{msg}");
    assert!(msg.contains("steering.deadzone"), "{msg}");
    match e {
        CalibrationError::Parse { line, field, .. } => {
            assert_eq!(line, 4);
            assert_eq!(field, "steering.deadzone");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn unknown_field_and_bad_axis_are_named() {
    let (msg, _) = parse_err("[steering]\naxiss = \"LeftStickX\"\n");
    assert!(
        msg.contains("my-calibration.toml") && msg.contains("steering.axiss"),
        "{msg}"
    );
    assert!(msg.contains("unknown field"), "{msg}");

    let (msg, _) = parse_err("[throttle]\naxis = \"Sideways\"\n");
    assert!(
        msg.contains("throttle.axis") && msg.contains("Sideways"),
        "{msg}"
    );

    let (msg, _) = parse_err("lock_to_lock_deg 900\n");
    assert!(
        msg.contains("my-calibration.toml:1:"),
        "syntax error with line: {msg}"
    );
}

#[test]
fn out_of_range_is_named_with_allowed_range() {
    let (msg, e) = parse_err("[steering]\ndeadzone = 0.9\n");
    assert!(matches!(e, CalibrationError::Invalid { .. }), "{e:?}");
    assert!(
        msg.contains("my-calibration.toml") && msg.contains("steering.deadzone"),
        "{msg}"
    );
    assert!(msg.contains("0.5"), "allowed range: {msg}");
    let (msg, _) = parse_err("[throttle]\naxis = \"LeftStickX\"\n");
    assert!(msg.contains("throttle.axis"), "{msg}");
    let (msg, _) = parse_err("[ffb]\nrate_hz = 20.0\n");
    assert!(msg.contains("ffb.rate_hz"), "{msg}");
}

#[test]
fn path_in_config_dir_or_env_override() {
    let p = calibration_path().expect("path");
    assert!(p.ends_with("calibration.toml"), "{}", p.display());
    if std::env::var_os(CALIBRATION_ENV).is_none() {
        assert!(p.to_string_lossy().contains("rollsim"), "{}", p.display());
    }
}

#[test]
fn proposal_from_recorded_axes() {
    let mut r = CalibrationRecorder::new();
    let d = DeviceId(2);
    // Wheel rests at 0.02, goes left (−1), right (+1), back to centre.
    for (t, v) in [
        (0.0, 0.02),
        (0.5, -0.6),
        (1.0, -1.0),
        (2.0, 1.0),
        (3.0, 0.02),
    ] {
        r.record_axis(t, d, Axis::LeftStickX, v);
    }
    // Throttle on RightZ (released +1) pressed at 4 s, brake on LeftStickY at 5 s.
    for (t, v) in [(3.5, 1.0), (4.0, 0.2), (4.2, -1.0), (4.5, 1.0)] {
        r.record_axis(t, d, Axis::RightZ, v);
    }
    for (t, v) in [(3.5, 1.0), (5.0, 0.0), (5.2, -1.0), (5.5, 1.0)] {
        r.record_axis(t, d, Axis::LeftStickY, v);
    }
    // Jitter on another axis and another device is ignored.
    r.record_axis(0.1, d, Axis::RightStickX, 0.01);
    r.record_axis(4.1, DeviceId(7), Axis::LeftZ, -1.0);
    r.record_axis(4.3, DeviceId(7), Axis::LeftZ, 1.0);
    r.record_button(d, Button::Code(300));
    r.record_button(d, Button::South);
    let p = r.propose(&Calibration::default());
    let c = &p.calibration;
    assert_eq!(p.device, Some(d));
    assert_eq!(c.steering.axis, Axis::LeftStickX);
    assert!(!c.steering.invert, "left was negative");
    assert!((c.steering.centre - 0.02).abs() < 1e-12);
    assert_eq!(
        c.throttle.as_ref().map(|p| (p.axis, p.invert)),
        Some((Axis::RightZ, true))
    );
    assert_eq!(
        c.brake.as_ref().map(|p| (p.axis, p.invert)),
        Some((Axis::LeftStickY, true))
    );
    assert_eq!(c.buttons.restart, Some(Button::Code(300)));
    assert_eq!(c.buttons.toggle_rac, Some(Button::South));
    assert!(c.validate().is_ok());

    // Wheel that reports +1 for left: inverted.
    let mut r = CalibrationRecorder::new();
    for (t, v) in [(0.0, 0.0), (1.0, 1.0), (2.0, -1.0), (3.0, 0.0)] {
        r.record_axis(t, d, Axis::LeftStickX, v);
    }
    assert!(
        r.propose(&Calibration::default())
            .calibration
            .steering
            .invert
    );

    // Nothing moved: the base is kept.
    let p = CalibrationRecorder::new().propose(&Calibration::default());
    assert_eq!(p.calibration, Calibration::default());
    assert_eq!(p.device, None);
}
