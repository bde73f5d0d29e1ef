//! Scenario overrides (`--set KEY=VALUE`, `--controller`, `--epsilon`):
//! the same run as the edited file, the same validation, errors that name the key.
mod common;

use rollsim_core::control::ControllerKind;

use rollsim_core::scenario::{Scenario, Setting};
use rollsim_core::sim::write_csv;

const BASE: &str = r#"
[vehicle]
preset = "truck-high-cg"
[road]
lanes = 20
[initial]
speed_kmh = 60.0
y = 0.0
[driver]
kind = "sine-with-dwell"
start = 0.3
amplitude_deg = 40.0
[end]
t_max = 3.0
"#;

fn csv(sc: &Scenario) -> Vec<u8> {
    let mut sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    sim.run_to_end();
    let mut out = Vec::new();
    write_csv(&mut out, sim.telemetry()).unwrap();
    out
}

fn set(sc: &Scenario, sets: &[&str]) -> Result<Scenario, String> {
    let o: Vec<Setting> = sets.iter().map(|s| s.parse().unwrap()).collect();
    sc.with_settings(&o).map_err(|e| e.to_string())
}

#[test]
fn an_override_gives_the_same_telemetry_as_the_edited_file() {
    let base = common::scenario(BASE);
    let over = set(&base, &["vehicle.h=1.5", "initial.speed_kmh=72.5"]).unwrap();
    let edited = BASE
        .replace(
            "preset = \"truck-high-cg\"",
            "preset = \"truck-high-cg\"\nh = 1.5",
        )
        .replace("speed_kmh = 60.0", "speed_kmh = 72.5");
    assert_eq!(csv(&over), csv(&common::scenario(&edited)));
    assert_ne!(csv(&over), csv(&base), "the override changed the run");
    assert_eq!(over.file().vehicle.h, Some(1.5));
}

#[test]
fn a_bad_override_names_the_key_and_what_is_allowed() {
    let base = common::scenario(BASE);
    let e = set(&base, &["vehicle.m2=-5"]).unwrap_err();
    assert_eq!(
        e,
        "test.toml: `vehicle.m2`: -5 is not allowed: must be > 0 (from --set vehicle.m2=-5)"
    );
    let e = set(&base, &["vehicle.hh=2"]).unwrap_err();
    assert!(
        e.starts_with("test.toml: `vehicle.hh`: unknown field `hh`")
            && e.ends_with("(from --set vehicle.hh=2)"),
        "{e}"
    );
    let e = set(&base, &["initial.speed_kmh=fast"]).unwrap_err();
    assert!(
        e.contains("`initial.speed_kmh`") && e.contains("fast"),
        "{e}"
    );
    let e = "vehicle".parse::<Setting>().unwrap_err();
    assert!(e.why.contains("KEY=VALUE") && e.key == "vehicle", "{e}");
    let e = "vehicle.h.x=1".parse::<Setting>().unwrap_err();
    assert!(
        e.why.contains("section.key") && e.key == "vehicle.h.x",
        "{e}"
    );
    let e = set(&base, &["vehicle=1"]).unwrap_err();
    assert!(e.contains("is a section"), "{e}");
}

#[test]
fn strings_need_no_quotes_and_the_controller_can_be_replaced() {
    let base = common::scenario(BASE);
    let sc = set(
        &base,
        &["controller.kind=rac-discrete", "controller.epsilon=0.2"],
    )
    .unwrap();
    assert_eq!(sc.file().controller.name(), "rac-discrete");
    let sc = base
        .with_controller(Some(ControllerKind::RacPredictive), Some(0.15))
        .unwrap();
    assert_eq!(sc.file().controller.name(), "rac-predictive");
    let e = base
        .with_controller(None, Some(0.15))
        .unwrap_err()
        .to_string();
    assert!(e.contains("runs no controller"), "{e}");
    let e = base
        .with_controller(Some(ControllerKind::RacDiscrete), Some(-1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`controller.epsilon`"), "{e}");
    let e = set(&base, &["controller.kind=pid"]).unwrap_err();
    assert!(e.contains("`controller.kind`") && e.contains("pid"), "{e}");
    // A shipped scenario with its own controller keeps its parameters.
    let file = common::scenarios_dir().join("pylon_course_rac_discrete.toml");
    let own = Scenario::load(&file).unwrap();
    let same = own
        .with_controller(Some(ControllerKind::RacDiscrete), None)
        .unwrap();
    assert_eq!(same.file(), own.file());
}

/// Each class of refused edit has its kind (issue 20), so callers and tests
/// need not parse messages.
#[test]
fn refused_edits_have_their_kind() {
    use rollsim_core::scenario::{Edits, ScenarioErrorKind as K};
    let base = common::scenario(BASE);
    let settings = |s: &[&str]| -> Vec<Setting> { s.iter().map(|s| s.parse().unwrap()).collect() };
    let kind = |e: Edits| base.edited(&e).unwrap_err().kind;
    assert_eq!(
        kind(Edits::settings(&settings(&["vehicle.h=2", "vehicle.h=3"]))),
        K::Conflict
    );
    assert_eq!(
        kind(Edits::settings(&settings(&["controller.epsilon=0.2"]))),
        K::NotApplicable
    );
    assert_eq!(
        kind(Edits {
            epsilon: Some(0.2),
            ..Edits::default()
        }),
        K::NotApplicable
    );
    assert_eq!(
        kind(Edits::settings(&settings(&["controller.kind=pid"]))),
        K::Value
    );
    assert_eq!(
        kind(Edits::settings(&settings(&["vehicle.m2=-5"]))),
        K::Value
    );
    assert_eq!(
        kind(Edits::settings(&settings(&["vehicle.hh=2"]))),
        K::Parse
    );
    assert_eq!(
        kind(Edits {
            controller: Some(ControllerKind::RacDiscrete),
            set: settings(&["controller.epsilon=0.2"]),
            epsilon: Some(0.3),
            ..Edits::default()
        }),
        K::Conflict
    );
    // A controller chosen first takes its keys, whatever the order given.
    let sc = base
        .edited(&Edits {
            controller: Some(ControllerKind::RacBackup),
            set: settings(&["controller.horizon=1.0"]),
            ..Edits::default()
        })
        .unwrap();
    assert_eq!(
        sc.file().controller,
        rollsim_core::control::ControllerSpec::RacBackup(rollsim_core::control::RacBackupParams {
            horizon: 1.0,
            ..Default::default()
        })
    );
    // Files: too large, missing a section.
    let e = Scenario::load(std::path::Path::new("/dev/zero")).unwrap_err();
    assert_eq!(e.kind, K::TooLarge);
    let e = Scenario::from_str("[road]\n", std::path::Path::new("t.toml")).unwrap_err();
    assert_eq!(e.kind, K::Missing);
}

/// The start is `lane` or `y`: an edit of one replaces the file's other, both
/// edited at once are a conflict, and the course starts in `y`'s lane.
#[test]
fn a_start_edit_replaces_the_other_form_of_the_start() {
    use rollsim_core::scenario::ScenarioErrorKind as K;
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/pylon_course.toml");
    let base = Scenario::load(&path).unwrap();
    assert!(
        base.text().contains("lane = 0"),
        "the shipped file writes its lane"
    );
    let by_y = set(&base, &["initial.y=1.875"]).unwrap();
    assert_eq!(by_y.file().initial.y, Some(1.875));
    assert_eq!(
        by_y.file().initial.lane,
        None,
        "the file's lane gave way to y"
    );
    let by_lane = set(&base, &["initial.lane=1"]).unwrap();
    assert_eq!(by_lane.start_position(), by_y.start_position());
    assert_eq!(by_y.course().unwrap(), by_lane.course().unwrap());
    let o: Vec<Setting> = ["initial.lane=1", "initial.y=1.875"]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(base.with_settings(&o).unwrap_err().kind, K::Conflict);
}
