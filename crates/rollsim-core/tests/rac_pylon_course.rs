//! The paper's experiment (§5.2, Fig. 5/6) on `scenarios/pylon_course.toml`:
//! the high-CG truck at 88 km/h weaving through three pylon groups 100 m
//! apart, driven by the two-point driver (normal preset) along 65 m cycloid
//! lane changes, with ε = 0.1.

mod common;

use rollsim_core::control::{EpsilonSpec, Handback, RacDiscreteParams};
use rollsim_core::scenario::{ControllerSpec, Scenario};
use rollsim_core::sim::{SteeringMode, Summary, TelemetryRow};
use rollsim_core::vehicle::longitudinal::pedal_demand;
use rollsim_core::vehicle::{ChassisState, VehicleModel};

fn scenario(file: &str) -> Scenario {
    Scenario::load(&common::scenarios_dir().join(file)).unwrap_or_else(|e| panic!("{e}"))
}

fn run(sc: &Scenario) -> (Summary, Vec<TelemetryRow>) {
    let mut sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    sim.run_to_end();
    (sim.summary(), sim.telemetry().to_vec())
}

fn describe(s: &Summary) -> String {
    format!(
        "{}: max|R| {:.3}, lifts {}, rolled over {}, completed {}, override {:.1} % in {} episodes, RMS override {:.1}°, pylons hit {}, off road {:.2} s, max deviation {:.2} m",
        s.controller,
        s.max_abs_r,
        s.wheel_lift_count,
        s.rolled_over,
        s.completed,
        100.0 * s.override_fraction,
        s.override_episodes,
        s.rms_override_deg,
        s.pylons_hit,
        s.off_road_time_s,
        s.max_lateral_deviation_m
    )
}

/// Rows where the mode switches from the driver to the RAC.
fn takeovers(rows: &[TelemetryRow]) -> Vec<&TelemetryRow> {
    rows.windows(2)
        .filter(|w| w[0].mode == SteeringMode::Driver && w[1].mode == SteeringMode::Override)
        .map(|w| &w[1])
        .collect()
}

#[test]
fn without_a_controller_the_driver_lifts_the_wheels() {
    let (s, _) = run(&scenario("pylon_course.toml"));
    println!("{}", describe(&s));
    assert!(s.wheel_lift, "the uncontrolled drive must lift the wheels");
    assert_eq!(s.override_fraction, 0.0);
}

#[test]
fn shipped_rac_scenarios_use_the_paper_settings() {
    let d = scenario("pylon_course_rac_discrete.toml");
    match &d.file().controller {
        ControllerSpec::RacDiscrete(p) => {
            assert_eq!(p.epsilon, EpsilonSpec::Value(0.1));
            assert_eq!(p.sample_period, 0.01);
        }
        other => panic!("expected rac-discrete, got {other:?}"),
    }
    let p = scenario("pylon_course_rac_predictive.toml");
    assert!(matches!(
        p.file().controller,
        ControllerSpec::RacPredictive(_)
    ));
    // Same course and driver as the uncontrolled scenario. (The
    // predictive scenario is another helper's file: it still runs the old
    // 80 km/h course with 60 m spacing and 35 m lane changes.)
    let none = scenario("pylon_course.toml");
    assert_eq!(d.file().vehicle, none.file().vehicle);
    assert_eq!(d.file().road, none.file().road);
    assert_eq!(d.file().pylons, none.file().pylons);
    assert_eq!(d.file().initial, none.file().initial);
    assert_eq!(d.file().driver, none.file().driver);
}

/// The decision unit of eq. (16): the RAC takes over only in the boundary
/// layer, i.e. every sample where the mode switches Driver → Override has
/// |R| ≥ 1 − ε = 0.9 (the plant is the nominal model here, so the recorded R
/// is the one the controller saw).
#[test]
fn rac_discrete_takes_over_only_in_the_boundary_layer() {
    let (s, rows) = run(&scenario("pylon_course_rac_discrete.toml"));
    println!("{}", describe(&s));
    let t = takeovers(&rows);
    assert!(
        !t.is_empty(),
        "the paper's RAC must take over on this course"
    );
    for row in &t {
        assert!(
            row.rollover_coefficient.abs() >= 0.9 - 1e-12,
            "took over at t = {} s with |R| = {}",
            row.t,
            row.rollover_coefficient.abs()
        );
    }
    // Inside Ĝ the driver's command is passed unchanged.
    for row in rows.iter().filter(|r| r.mode == SteeringMode::Driver) {
        assert_eq!(row.delta_cmd, row.delta_drv);
    }
}

/// The paper's claim for its experiment: with ε = 0.1 the RAC keeps |R| < 1
/// and the run completes on the road without touching a pylon, where the
/// same driver without a controller lifts the wheels (and rolls over).
///
/// Theorem 2 certifies nothing here (ε from eq. 12 is ≫ 1, see
/// `rac_design`), and the margin is the driver's: with the aggressive preset
/// (0.9 s preview, 0.1 s lag) R rises faster when the RAC takes over and the
/// truck lifts at 86 and 90 km/h (it happens to hold at 88).
#[test]
fn rac_discrete_keeps_r_below_one_on_the_pylon_course() {
    let (s, _) = run(&scenario("pylon_course_rac_discrete.toml"));
    println!("{}", describe(&s));
    assert!(!s.wheel_lift, "{}", describe(&s));
    assert!(s.max_abs_r < 1.0);
    assert!(!s.left_road && s.off_road_time_s == 0.0, "{}", describe(&s));
    assert_eq!(s.pylons_hit, 0);
    assert!(s.completed);
}

/// The margin of the paper's point, 4 km/h either side of the course speed:
/// without a controller the truck lifts already at 84 km/h; the paper's RAC
/// completes cleanly (on the road, no pylon, no lift) at 84 and 92 km/h.
#[test]
fn the_paper_point_holds_with_margin_in_speed() {
    let base = scenario("pylon_course_rac_discrete.toml");
    let none = scenario("pylon_course.toml");
    for kmh in [84.0, 88.0] {
        let mut sc = none.clone();
        sc = sc.edit(|f| f.initial.speed_kmh = kmh).unwrap();
        let (s, _) = run(&sc);
        println!("{kmh} km/h {}", describe(&s));
        assert!(s.wheel_lift, "{kmh} km/h: {}", describe(&s));
    }
    for kmh in [84.0, 92.0] {
        let mut sc = base.clone();
        sc = sc.edit(|f| f.initial.speed_kmh = kmh).unwrap();
        let (s, _) = run(&sc);
        println!("{kmh} km/h {}", describe(&s));
        assert!(
            !s.wheel_lift && s.completed && s.pylons_hit == 0,
            "{kmh} km/h: {}",
            describe(&s)
        );
    }
}

/// What the paper's RAC does on the course, measured (so a change shows).
#[test]
fn rac_discrete_on_the_pylon_course_is_measured() {
    let sc = scenario("pylon_course.toml");
    for eps in [0.1, 0.2, 0.3] {
        let mut sc = sc.clone();
        sc = sc
            .edit(|f| {
                f.controller = ControllerSpec::RacDiscrete(RacDiscreteParams {
                    epsilon: EpsilonSpec::Value(eps),
                    ..RacDiscreteParams::default()
                })
            })
            .unwrap();
        let (s, _) = run(&sc);
        println!("ε = {eps}: {}", describe(&s));
        assert!(s.override_episodes > 0);
    }
}

/// rollsim's predictive RAC on the same course: it never lets R near the
/// boundary, but its robust margin caps a_y near 0.31 g, below the 0.34 g the
/// course's lane changes ask for at 88 km/h: the truck runs wide and leaves
/// the road. At 80 km/h it completes on the road.
#[test]
fn rac_predictive_on_the_pylon_course() {
    let mut sc = scenario("pylon_course.toml");
    sc = sc
        .edit(|f| f.controller = ControllerSpec::RacPredictive(Default::default()))
        .unwrap();
    let (s, rows) = run(&sc);
    println!("88 km/h {}", describe(&s));
    assert!(!s.wheel_lift && !s.rolled_over);
    assert!(s.max_abs_r < 0.9, "max |R| = {}", s.max_abs_r);
    assert!(s.override_episodes > 0, "the drive needs the RAC");
    assert!(rows.iter().all(|r| r.rollover_coefficient.abs() < 1.0));
    assert!(s.worst_prediction_steps <= 1200);
    assert!(
        s.left_road,
        "measured: the capped truck runs wide at 88 km/h"
    );
    sc = sc.edit(|f| f.initial.speed_kmh = 80.0).unwrap();
    let (s, _) = run(&sc);
    println!("80 km/h {}", describe(&s));
    assert!(
        s.completed && !s.wheel_lift && s.pylons_hit == 0,
        "{}",
        describe(&s)
    );
}

/// R(q_x, δ) of the nominal model (= the plant here) at a telemetry row, with
/// the axle force demand rebuilt from the row's pedals.
fn r_at(model: &VehicleModel, row: &TelemetryRow, delta: f64) -> f64 {
    let q = ChassisState {
        v: row.v,
        beta: row.beta,
        r: row.r,
        phi: row.phi,
        phi_dot: row.phi_dot,
    };
    let demand = pedal_demand(model.params(), row.v, row.throttle, row.brake);
    model.rollover_coefficient_with(&q, delta, demand)
}

/// The hand-back rules at every switch of the mode.
#[test]
fn rac_discrete_hand_back_rules() {
    let base = scenario("pylon_course.toml");
    let model = VehicleModel::new(base.vehicle_params().unwrap()).unwrap();
    for handback in [Handback::State, Handback::DriverAngle] {
        let mut sc = base.clone();
        sc = sc
            .edit(|f| {
                f.controller = ControllerSpec::RacDiscrete(RacDiscreteParams {
                    handback,
                    ..RacDiscreteParams::default()
                })
            })
            .unwrap();
        let (s, rows) = run(&sc);
        println!("{handback:?}: {}", describe(&s));
        let (mut on, mut off) = (0, 0);
        for w in rows.windows(2) {
            let (prev, row) = (&w[0], &w[1]);
            if row.tip_angle != 0.0 || prev.mode == row.mode {
                continue;
            }
            let r_wheel = r_at(&model, row, row.delta_wheel);
            let r_drv = r_at(&model, row, row.delta_drv);
            if row.mode == SteeringMode::Override {
                on += 1;
                assert!(
                    r_wheel.abs() >= 0.9 - 1e-9,
                    "{handback:?} took over at t = {} with |R| = {}",
                    row.t,
                    r_wheel.abs()
                );
                if handback == Handback::DriverAngle {
                    assert!(
                        r_drv.abs() > 0.9,
                        "took over although the driver's angle was safe"
                    );
                }
            } else {
                off += 1;
                match handback {
                    Handback::State => assert!(
                        r_wheel.abs() < 0.9,
                        "handed back at t = {} with |R| = {}",
                        row.t,
                        r_wheel.abs()
                    ),
                    Handback::DriverAngle => assert!(
                        r_drv.abs() <= 0.9 + 1e-9,
                        "handed back at t = {} with |R(δ^drv)| = {}",
                        row.t,
                        r_drv.abs()
                    ),
                }
            }
        }
        assert!(
            on > 0 && off > 0,
            "{handback:?}: {on} take-overs, {off} hand-backs"
        );
    }
}
