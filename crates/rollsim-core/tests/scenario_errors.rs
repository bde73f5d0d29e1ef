//! Bad scenario files give one clear message: file, line:column, field, what is allowed.
use std::path::Path;

use rollsim_core::scenario::Scenario;

fn err(text: &str) -> String {
    match Scenario::from_str(text, Path::new("bad.toml")) {
        Ok(_) => panic!("scenario should have been rejected:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn contains_all(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message `{msg}` lacks `{p}`");
    }
}

#[test]
fn syntax_error_names_line_and_column() {
    let m = err("[vehicle]\npreset = \"truck\"\n[road\nlength = 5\n");
    contains_all(&m, &["bad.toml:3:"]);
}

#[test]
fn unknown_key_is_rejected_with_allowed_keys() {
    let m = err("[vehicle]\npreset = \"truck\"\nmass = 1000.0\n");
    contains_all(&m, &["bad.toml:3:", "unknown field `mass`", "m2"]);
}

#[test]
fn wrong_type_is_rejected() {
    let m = err("[initial]\nspeed_kmh = \"fast\"\n");
    contains_all(&m, &["bad.toml:2:", "invalid type", "f64"]);
}

#[test]
fn negative_mass_is_rejected() {
    let m = err("[vehicle]\npreset = \"truck\"\nm2 = -5.0\n");
    contains_all(&m, &["bad.toml:3:", "vehicle.m2", "-5", "must be > 0"]);
}

#[test]
fn unstable_roll_stiffness_is_rejected() {
    let m = err("[vehicle]\npreset = \"truck-high-cg\"\nc_phi = 2.0e5\n");
    contains_all(&m, &["bad.toml:3:", "vehicle.c_phi", "c_phi > m2 g h"]);
}

#[test]
fn missing_profile_file_is_rejected() {
    let m = err("[driver]\nkind = \"profile\"\nfile = \"nowhere.csv\"\n");
    contains_all(
        &m,
        &["bad.toml:3:", "driver.file", "nowhere.csv", "cannot read"],
    );
}

#[test]
fn nan_is_rejected() {
    let m = err("[vehicle]\npreset = \"truck\"\nh = nan\n");
    contains_all(&m, &["bad.toml:3:", "vehicle.h", "finite"]);
}

#[test]
fn unknown_preset_driver_and_controller_are_rejected() {
    contains_all(
        &err("[vehicle]\npreset = \"bus\"\n"),
        &["vehicle.preset", "truck-high-cg"],
    );
    contains_all(
        &err("[driver]\nkind = \"robot\"\n"),
        &["driver.kind", "path-follower"],
    );
    contains_all(
        &err("[controller]\nkind = \"magic\"\n"),
        &["unknown variant `magic`", "rac-discrete"],
    );
}

#[test]
fn out_of_range_values_are_rejected() {
    contains_all(
        &err("[sim]\ndt = 0.5\n"),
        &["bad.toml:2:", "sim.dt", "(0, 0.01]"],
    );
    contains_all(&err("[initial]\nlane = 5\n"), &["initial.lane", "0..1"]);
    contains_all(
        &err("[controller]\nkind = \"rac-discrete\"\nepsilon = 1.5\n"),
        &["controller.epsilon", "(0, 1)"],
    );
    contains_all(
        &err("[controller]\nkind = \"rac-predictive\"\nrobust_box = 0.7\n"),
        &["bad.toml:3:", "controller.robust_box", "[0, 0.5)"],
    );
}

#[test]
fn profile_csv_errors_name_the_line() {
    let dir = std::env::temp_dir().join(format!("rollsim-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("p.csv"), "t_s,steer_deg\n0,0\n1,abc\n").unwrap();
    let text = "[driver]\nkind = \"profile\"\nfile = \"p.csv\"\n";
    let e = Scenario::from_str(text, &dir.join("s.toml"))
        .unwrap_err()
        .to_string();
    contains_all(&e, &["line 3", "t_s,steer_deg"]);
    std::fs::write(dir.join("p.csv"), "t_s,steer_deg\n0,0\n1,10\n").unwrap();
    Scenario::from_str(text, &dir.join("s.toml")).unwrap();
}
