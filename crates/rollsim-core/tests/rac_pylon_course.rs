//! The paper's experiment (§5.2, Fig. 5/6) on `scenarios/pylon_course.toml`:
//! the high-CG truck at 80 km/h weaving through three pylon groups, driven by
//! the path follower, with ε = 0.1.

mod common;

use rollsim_core::control::{EpsilonSpec, Handback, RacDiscreteParams};
use rollsim_core::scenario::{ControllerSection, Scenario};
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
        "{}: max|R| {:.3}, lifts {}, rolled over {}, completed {}, override {:.1} % in {} episodes, RMS override {:.1}°, pylons hit {}",
        s.controller,
        s.max_abs_r,
        s.wheel_lift_count,
        s.rolled_over,
        s.completed,
        100.0 * s.override_fraction,
        s.override_episodes,
        s.rms_override_deg,
        s.pylons_hit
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
    match &d.file.controller {
        ControllerSection::RacDiscrete(p) => {
            assert_eq!(p.epsilon, EpsilonSpec::Value(0.1));
            assert_eq!(p.sample_period, 0.01);
        }
        other => panic!("expected rac-discrete, got {other:?}"),
    }
    let p = scenario("pylon_course_rac_predictive.toml");
    assert!(matches!(
        p.file.controller,
        ControllerSection::RacPredictive(_)
    ));
    // Same course and driver as the uncontrolled scenario.
    let none = scenario("pylon_course.toml");
    for sc in [&d, &p] {
        assert_eq!(sc.file.vehicle, none.file.vehicle);
        assert_eq!(sc.file.road, none.file.road);
        assert_eq!(sc.file.pylons, none.file.pylons);
        assert_eq!(sc.file.initial, none.file.initial);
        assert_eq!(sc.file.driver, none.file.driver);
    }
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
/// and the run completes, where the same driver without a controller lifts
/// the wheels (here it even rolls the truck over).
///
/// This holds on the shipped course (80 km/h, a path follower with 1.2 s
/// preview and 35 m lane changes) but it is fragile, and Theorem 2 certifies
/// nothing (ε from eq. 12 is ≫ 1, see `rac_design`): with a sharper driver
/// (0.9 s preview, 40 m lane changes, 75 km/h) R rises at about 2 1/s when
/// the RAC takes over, the rate-limited actuator needs 0.1–0.2 s to reach
/// δ^inv, the wheels lift and the instantaneous inversion's counter-steer
/// swings the truck over. The adversarial suite measures that gap.
#[test]
fn rac_discrete_keeps_r_below_one_on_the_pylon_course() {
    let (s, _) = run(&scenario("pylon_course_rac_discrete.toml"));
    println!("{}", describe(&s));
    assert!(!s.wheel_lift, "{}", describe(&s));
    assert!(s.max_abs_r < 1.0);
    assert!(s.completed);
}

/// What the paper's RAC does on the course, measured (so a change shows).
#[test]
fn rac_discrete_on_the_pylon_course_is_measured() {
    let sc = scenario("pylon_course.toml");
    for eps in [0.1, 0.2, 0.3] {
        let mut sc = sc.clone();
        sc.file.controller = ControllerSection::RacDiscrete(RacDiscreteParams {
            epsilon: EpsilonSpec::Value(eps),
            ..RacDiscreteParams::default()
        });
        let (s, _) = run(&sc);
        println!("ε = {eps}: {}", describe(&s));
        assert!(s.override_episodes > 0);
    }
}

#[test]
fn rac_predictive_completes_the_pylon_course_without_lift() {
    let (s, rows) = run(&scenario("pylon_course_rac_predictive.toml"));
    println!("{}", describe(&s));
    assert!(s.completed, "{}", describe(&s));
    assert!(!s.wheel_lift && !s.rolled_over);
    assert!(s.max_abs_r < 0.9, "max |R| = {}", s.max_abs_r);
    assert!(s.override_episodes > 0, "the drive needs the RAC");
    assert!(rows.iter().all(|r| r.rollover_coefficient.abs() < 1.0));
    assert!(s.worst_prediction_steps <= 1200);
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
        sc.file.controller = ControllerSection::RacDiscrete(RacDiscreteParams {
            handback,
            ..RacDiscreteParams::default()
        });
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
