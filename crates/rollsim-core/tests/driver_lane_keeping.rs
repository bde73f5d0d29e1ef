//! The two-point driver keeps its lane (issue 11): on the pylon course and
//! both ISO 3888 courses, with every controller, at speeds where the truck
//! does not lift, no wheel leaves the road and the CG stays close to the
//! reference path; and the summary's road and deviation figures against a
//! hand-made case.

mod common;

use rollsim_core::driver::StraightDriver;
use rollsim_core::scenario::{ControllerSpec, Scenario};
use rollsim_core::sim::{SimConfig, Simulation, Summary};
use rollsim_core::vehicle::{Preset, VehicleModel, VehicleState};
use rollsim_core::world::{Course, PathPoint, Road};

/// Every controller a scenario can name; adding one is one line here.
const CONTROLLERS: &[&str] = &["none", "rac-discrete", "rac-predictive"];

/// `kind = NAME` with the controller's default parameters.
fn controller(name: &str) -> ControllerSpec {
    toml::from_str(&format!("kind = \"{name}\"")).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn load(file: &str) -> Scenario {
    Scenario::load(&common::scenarios_dir().join(file)).unwrap_or_else(|e| panic!("{e}"))
}

fn run(sc: &Scenario) -> Summary {
    let mut sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    sim.run_to_end();
    sim.summary()
}

fn describe(s: &Summary) -> String {
    format!(
        "{} / {}: lifts {}, pylons {}, off road {:.2} s, max deviation {:.3} m, max |R| {:.3}, completed {}",
        s.scenario,
        s.controller,
        s.wheel_lift_count,
        s.pylons_hit,
        s.off_road_time_s,
        s.max_lateral_deviation_m,
        s.max_abs_r,
        s.completed
    )
}

/// (scenario, speed [km/h] at which the truck does not lift, bound on the
/// lateral deviation from the reference path [m]). The pylon course's lane
/// changes are drivable (measured 0.26–0.32 m); both ISO courses' paths
/// switch lanes within 13.5–30 m, which the trucks cannot follow: the driver
/// cuts across (ISO 3888-1 0.50 m, ISO 3888-2 1.33 m, where it also clips
/// cones — pylons are not part of this check).
const COURSES: &[(&str, f64, f64)] = &[
    ("pylon_course.toml", 76.0, 0.4),
    ("iso3888_double_lane_change.toml", 45.0, 0.6),
    ("iso3888_obstacle_avoidance.toml", 40.0, 1.5),
];

#[test]
fn the_driver_stays_on_the_road_with_every_controller() {
    for &(file, kmh, bound) in COURSES {
        for &name in CONTROLLERS {
            let mut sc = load(file);
            sc = sc.edit(|f| f.initial.speed_kmh = kmh).unwrap();
            sc = sc.edit(|f| f.controller = controller(name)).unwrap();
            let s = run(&sc);
            println!("{kmh} km/h {}", describe(&s));
            assert!(!s.wheel_lift, "{}", describe(&s));
            assert!(!s.left_road && s.off_road_time_s == 0.0, "{}", describe(&s));
            assert!(s.max_lateral_deviation_m < bound, "{}", describe(&s));
            assert!(s.completed, "{}", describe(&s));
        }
    }
}

/// A straight run beside a straight reference path: the deviation is the
/// offset, and a truck whose left wheels stand beyond the edge is off the
/// road all the time and does not complete.
#[test]
fn summary_road_figures_on_a_hand_made_straight_run() {
    let params = Preset::TruckHighCg.params();
    let half_width = 0.5 * params.width;
    let road = Road {
        length: 200.0,
        lanes: 2,
        lane_width: 3.75,
    };
    let run_at = |y: f64| {
        let course = Course {
            road: road.clone(),
            pylons: Vec::new(),
            path: vec![PathPoint { x: 0.0, y: 0.0 }],
        };
        let mut sim = Simulation::new(
            "straight",
            VehicleModel::new(params.clone()).unwrap(),
            VehicleState::new(0.0, y, 15.0),
            course,
            Box::new(StraightDriver),
            None,
            SimConfig {
                t_max: 2.0,
                x_end: 100.0,
                ..SimConfig::default()
            },
        );
        sim.run_to_end();
        sim.summary()
    };
    // On the road: the wheels' outer faces 5 cm inside the left edge.
    let y_in = road.left_edge() - half_width - 0.05;
    let s = run_at(y_in);
    assert!(
        (s.max_lateral_deviation_m - y_in).abs() < 1e-9,
        "{}",
        describe(&s)
    );
    assert!(!s.left_road && s.off_road_time_s == 0.0);
    assert!(s.completed);
    // 5 cm beyond it: off the road for the whole run.
    let y_out = road.left_edge() - half_width + 0.05;
    let s = run_at(y_out);
    assert!((s.max_lateral_deviation_m - y_out).abs() < 1e-9);
    assert!(s.left_road);
    assert!(
        (s.off_road_time_s - s.sim_time_s).abs() < 1e-9,
        "{}",
        describe(&s)
    );
    assert!(s.off_road_time_s > 1.0);
    assert!(!s.completed, "a run beside the road does not complete");
}

/// Driver keys: the preset by name, single keys override it, bad values are
/// rejected with the field and what is allowed.
#[test]
fn driver_presets_and_overrides_in_a_scenario() {
    use rollsim_core::driver::DriverPreset;
    let sc = common::scenario(
        "[vehicle]\npreset = \"truck\"\n[driver]\nkind = \"path-follower\"\npreset = \"calm\"\nlag = 0.3\n",
    );
    let p = sc.file().driver.two_point_params().unwrap();
    assert_eq!(p.lag, 0.3);
    assert_eq!(p.preview_time, DriverPreset::Calm.params().preview_time);
    let err = |text: &str| {
        Scenario::from_str(text, std::path::Path::new("bad.toml"))
            .unwrap_err()
            .to_string()
    };
    let e = err("[vehicle]\n[driver]\npreset = \"reckless\"\n");
    assert!(
        e.contains("bad.toml:3:")
            && e.contains("driver.preset")
            && e.contains("calm, normal, aggressive"),
        "{e}"
    );
    let e = err("[vehicle]\n[driver]\nk_far = -0.5\n");
    assert!(
        e.contains("driver.k_far") && e.contains("must be in [0, 100]"),
        "{e}"
    );
    let e = err("[vehicle]\n[driver]\nlane_change_max_g = 1.5\n");
    assert!(
        e.contains("driver.lane_change_max_g") && e.contains("(0, 1]"),
        "{e}"
    );
    // The default lane change meets lane_change_max_g at the initial speed.
    let sc = common::scenario("[vehicle]\n[initial]\nspeed_kmh = 88.0\n");
    let (k, _) = rollsim_core::world::lane_change_limits(3.75, sc.lane_change_length());
    assert!(((88.0f64 / 3.6).powi(2) * k - 0.25 * 9.81).abs() < 0.01);
}
