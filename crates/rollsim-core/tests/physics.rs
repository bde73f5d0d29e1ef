//! Physics against closed-form results (docs/model.md §6).
mod common;

use rollsim_core::numerics::rk4_array;
use rollsim_core::vehicle::{
    AxleForceDemand, Chassis, ChassisSeed, ChassisState, HsriTyre, Preset, VehicleModel,
    VehicleParams, G,
};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn derived_checks_match_model_md() {
    let t = Preset::Truck.params();
    let hc = Preset::TruckHighCg.params();
    assert!((t.h_cg() - 1.59).abs() < 0.005, "{}", t.h_cg());
    assert!((hc.h_cg() - 2.16).abs() < 0.005, "{}", hc.h_cg());
    assert!((t.static_stability_factor() - 0.63).abs() < 0.005);
    assert!((hc.static_stability_factor() - 0.46).abs() < 0.005);
    assert!(
        (t.steady_lift_threshold_g() - 0.58).abs() < 0.005,
        "{}",
        t.steady_lift_threshold_g()
    );
    assert!(
        (hc.steady_lift_threshold_g() - 0.40).abs() < 0.005,
        "{}",
        hc.steady_lift_threshold_g()
    );
}

/// Linear regime: constant small steer at constant speed; steady yaw rate
/// r = v ξ1/(l + K v²) and roll φ = m2 h a_y/(c_φ − m2 g h) within 2 %.
#[test]
fn linear_regime_steady_state_matches_closed_form() {
    for preset in ["truck", "truck-high-cg"] {
        for kmh in [40.0, 72.0] {
            let sim = common::run(&format!(
                r#"
                [vehicle]
                preset = "{preset}"
                [road]
                lanes = 40
                [initial]
                speed_kmh = {kmh}
                lane = 20
                [driver]
                kind = "profile"
                points = [[0.0, 0.0], [0.5, 0.0], [1.0, 12.0]]
                [end]
                t_max = 12.0
                "#
            ));
            let p = sim.model().params().clone();
            let s = sim.snapshot();
            let v = s.v;
            let r_closed = v * s.delta_wheel / (p.wheelbase() + p.understeer_k() * v * v);
            assert!(
                rel(s.r, r_closed) < 0.02,
                "{preset} {kmh}: r = {} vs closed form {}",
                s.r,
                r_closed
            );
            let a_y = v * s.r;
            let phi_closed = p.roll_gain() * a_y;
            assert!(
                rel(s.phi, phi_closed) < 0.02,
                "{preset} {kmh}: φ = {} vs closed form {}",
                s.phi,
                phi_closed
            );
            // And the state really is steady and small.
            assert!(s.phi_dot.abs() < 1e-5 && s.rollover_coefficient.abs() < 0.3);
        }
    }
}

/// The scenario of the held-speed closed-form checks: `preset` at `kmh`,
/// a steering-wheel angle ramped to `steer_deg` over 0.5–1.0 s and held.
fn held_steady_state(preset: &str, kmh: f64, steer_deg: f64) -> rollsim_core::sim::Simulation {
    common::run(&format!(
        r#"
        [vehicle]
        preset = "{preset}"
        longitudinal = "held"
        [road]
        lanes = 80
        [initial]
        speed_kmh = {kmh}
        lane = 40
        [driver]
        kind = "profile"
        points = [[0.0, 0.0], [0.5, 0.0], [1.0, {steer_deg}]]
        [end]
        t_max = 15.0
        "#
    ))
}

/// With `longitudinal = "held"` (no drive force in the tyres, no
/// longitudinal load transfer) steady cornering matches the closed forms
/// tightly, across both presets and three speeds: yaw rate
/// r = v ξ1/(l + K v²) within 1e-4 (the tyres' small-angle remainder),
/// roll φ = m2 h a_y/(c_φ − m2 g h) within 1e-3 (sin φ ≠ φ), the exact steady
/// roll balance c_φ φ − m2 g h sin φ = m2 h cos φ · a_y within 1e-7, and the
/// kinematics a_y = v r cos β within 1e-7.
#[test]
fn held_speed_steady_state_matches_closed_form() {
    for preset in ["truck", "truck-high-cg"] {
        for kmh in [40.0, 72.0, 90.0] {
            let sim = held_steady_state(preset, kmh, 12.0);
            let p = sim.model().params().clone();
            let s = sim.snapshot();
            let v = s.v;
            let r_closed = v * s.delta_wheel / (p.wheelbase() + p.understeer_k() * v * v);
            assert!(
                rel(s.r, r_closed) < 1e-4,
                "{preset} {kmh}: r = {} vs closed form {r_closed}",
                s.r
            );
            let phi_closed = p.roll_gain() * v * s.r;
            assert!(
                rel(s.phi, phi_closed) < 1e-3,
                "{preset} {kmh}: φ = {} vs closed form {phi_closed}",
                s.phi
            );
            let spring = p.c_phi * s.phi - p.m2 * G * p.h * s.phi.sin();
            let inertial = p.m2 * p.h * s.phi.cos() * s.a_y;
            assert!(
                rel(spring, inertial) < 1e-7,
                "{preset} {kmh}: roll balance {spring} vs {inertial}"
            );
            let a_y_kin = v * s.r * s.beta.cos();
            assert!(
                rel(s.a_y, a_y_kin) < 1e-7,
                "{preset} {kmh}: a_y = {} vs v r cos β = {a_y_kin}",
                s.a_y
            );
            assert!(s.phi_dot.abs() < 1e-6, "{preset} {kmh}: not steady");
        }
    }
}

/// With the speed held, |v| is exactly the initial speed at every recorded
/// instant, through a lane-change-like steer that with `cruise` slows the
/// truck; and no drive or brake is recorded.
#[test]
fn held_speed_stays_exactly_constant() {
    let text = |mode: &str| {
        format!(
            r#"
            [vehicle]
            preset = "truck-high-cg"
            longitudinal = "{mode}"
            [road]
            lanes = 80
            [initial]
            speed_kmh = 72.0
            lane = 40
            [driver]
            kind = "sine-with-dwell"
            amplitude_deg = 40.0
            [end]
            t_max = 6.0
            "#
        )
    };
    let held = common::run(&text("held"));
    let v0 = 72.0 / 3.6;
    assert!(held.telemetry().len() > 5000);
    for row in held.telemetry() {
        assert_eq!(row.v, v0, "t = {}", row.t);
        assert_eq!((row.throttle, row.brake), (0.0, 0.0));
    }
    assert_eq!(held.snapshot().v, v0);
    // The same manoeuvre with the cruise controller does change the speed.
    let cruise = common::run(&text("cruise"));
    let dv = cruise
        .telemetry()
        .iter()
        .map(|r| (r.v - v0).abs())
        .fold(0.0, f64::max);
    assert!(dv > 1e-3, "cruise speed error {dv}");
}

/// Ramp steer: lift-off lateral acceleration within 3 % of the roll-compliant
/// steady threshold a_y*/g, for both presets.
///
/// With the preset μ0 = 0.9 the `truck` (h = 1.15 m) is friction-limited at
/// about 0.579 g, just below its 0.58 g roll threshold: it slides before it
/// tips (max |R| ≈ 0.998). The roll threshold is therefore checked for it on a
/// grippier surface (μ0 = 1.0); the high-CG truck lifts on the preset surface.
#[test]
fn ramp_steer_lift_off_matches_roll_compliant_threshold() {
    for (preset, mu0) in [("truck", 1.0), ("truck-high-cg", 0.9)] {
        let sim = common::run(&format!(
            r#"
            [vehicle]
            preset = "{preset}"
            mu0 = {mu0}
            [road]
            lanes = 200
            [initial]
            speed_kmh = 80.0
            lane = 100
            [driver]
            kind = "ramp-steer"
            start = 0.5
            rate_deg_s = 5.0
            max_deg = 500.0
            [end]
            t_max = 120.0
            stop_on_wheel_lift = true
            "#
        ));
        let summary = sim.summary();
        let a_y = summary.lift_a_y.expect("the ramp must lift the wheels");
        let threshold = sim.model().params().steady_lift_threshold_g();
        let measured = a_y.abs() / G;
        assert!(
            rel(measured, threshold) < 0.03,
            "{preset}: lift-off at {measured:.4} g, roll-compliant threshold {threshold:.4} g"
        );
    }
}

/// Roll free decay with the chassis held laterally (a_y = 0): the natural
/// frequency and damping ratio of eq. (3) within 5 % of the closed form, and
/// the closed form itself matches docs/model.md §6 (0.814 Hz / 0.241, 0.620 Hz / 0.199).
#[test]
fn roll_free_decay_matches_linearised_roll_equation() {
    for (preset, f_md, zeta_md) in [
        (Preset::Truck, 0.814, 0.241),
        (Preset::TruckHighCg, 0.620, 0.199),
    ] {
        let p = preset.params();
        let wn = p.roll_natural_frequency();
        let zeta = p.roll_damping_ratio();
        assert!((wn / (2.0 * std::f64::consts::PI) - f_md).abs() < 0.002);
        assert!((zeta - zeta_md).abs() < 0.002);
        let chassis = Chassis::new(&p);
        let dt = 1e-4;
        let mut x = [0.01, 0.0];
        let mut t = 0.0;
        let mut crossings = Vec::new();
        let mut peaks = Vec::new();
        let mut prev = x;
        while t < 8.0 {
            x = rk4_array(x, dt, |s| {
                [s[1], chassis.roll_acceleration(s[0], s[1], 0.0)]
            });
            t += dt;
            if prev[0] > 0.0 && x[0] <= 0.0 {
                crossings.push(t - dt * x[0] / (x[0] - prev[0]));
            }
            if prev[1] > 0.0 && x[1] <= 0.0 {
                peaks.push(x[0]);
            }
            prev = x;
        }
        assert!(crossings.len() >= 3 && peaks.len() >= 3);
        let period = crossings[2] - crossings[1];
        let wd = 2.0 * std::f64::consts::PI / period;
        let delta = (peaks[0] / peaks[1]).ln();
        let zeta_m =
            delta / (4.0 * std::f64::consts::PI * std::f64::consts::PI + delta * delta).sqrt();
        let wn_m = wd / (1.0 - zeta_m * zeta_m).sqrt();
        assert!(rel(wn_m, wn) < 0.05, "{preset:?}: ω_n {wn_m} vs {wn}");
        assert!(rel(zeta_m, zeta) < 0.05, "{preset:?}: ζ {zeta_m} vs {zeta}");
    }
}

/// The grid of chassis states and road-wheel angles of the fixed-point
/// tests: v 10…30 m/s, β ±0.03 rad, r ±0.15 rad/s, φ ±0.09 rad with roll
/// rate `phi_dot` in the direction of φ, ξ1 ±0.08 rad.
fn state_grid(phi_dot: f64) -> impl Iterator<Item = (ChassisState, f64)> {
    (0..6).flat_map(move |iv| {
        (-3..=3).flat_map(move |ib| {
            (-3..=3).flat_map(move |ir| {
                (-3..=3).flat_map(move |iphi| {
                    (-4..=4).map(move |ixi| {
                        let q = ChassisState {
                            v: 10.0 + 4.0 * iv as f64,
                            beta: 0.01 * ib as f64,
                            r: 0.05 * ir as f64,
                            phi: 0.03 * iphi as f64,
                            phi_dot: phi_dot * (iphi as f64).signum(),
                        };
                        (q, 0.02 * ixi as f64)
                    })
                })
            })
        })
    })
}

/// The load ↔ tyre-force fixed point converges over a wide range of states.
#[test]
fn load_fixed_point_converges() {
    let model = VehicleModel::new(Preset::TruckHighCg.params()).unwrap();
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for (q, xi1) in state_grid(0.0) {
        let e = model.chassis().evaluate(&q, xi1, Default::default(), None);
        if e.rollover_coefficient.abs() < 0.999 {
            worst = worst.max(e.fixed_point_residual);
            count += 1;
        }
    }
    assert!(count > 1000);
    assert!(worst < 1e-9, "worst fixed-point residual {worst}");
}

/// The seeded chassis solve (Newton started from the last evaluation's R
/// offset, sin/cos by angle addition, the last Newton step extrapolated)
/// finds the same fixed point as a fresh one: along short trajectories
/// through the grid of `load_fixed_point_converges` (with roll rate and a
/// braking demand too), R, a_y, φ̈ and the axle forces of a seeded
/// evaluation agree with a fresh evaluation of the same state to 1e-11
/// (relative to the force / acceleration scale); a fresh seed gives
/// `evaluate` bit for bit.
#[test]
fn seeded_evaluations_are_the_fixed_point() {
    let model = VehicleModel::new(Preset::TruckHighCg.params()).unwrap();
    let chassis = model.chassis();
    let (mut worst_r, mut worst_a, mut worst_f) = (0.0f64, 0.0f64, 0.0f64);
    let mut count = 0;
    for &(phi_dot, brake) in &[(0.0, 0.0), (0.2, -8e3)] {
        let demand = AxleForceDemand {
            front: brake,
            rear: brake,
        };
        for (q0, xi0) in state_grid(phi_dot) {
            let mut seed = ChassisSeed::default();
            for k in 0..6 {
                // The stage-to-stage moves of a 10 ms step.
                let t = k as f64 * 5e-3;
                let q = ChassisState {
                    beta: q0.beta + 0.02 * t,
                    r: q0.r + 0.3 * t,
                    phi: q0.phi + 0.2 * t,
                    phi_dot: q0.phi_dot + 2.0 * t,
                    ..q0
                };
                let xi1 = xi0 + 0.5 * t;
                let fresh = chassis.evaluate(&q, xi1, demand, None);
                if k == 0 {
                    let mut first = ChassisSeed::default();
                    assert_eq!(
                        chassis.evaluate_seeded(&q, xi1, demand, None, &mut first),
                        fresh
                    );
                }
                let e = chassis.evaluate_seeded(&q, xi1, demand, None, &mut seed);
                if fresh.rollover_coefficient.abs() >= 0.999 {
                    continue;
                }
                let a_scale = fresh.a_y.abs().max(1.0);
                let f_scale = fresh.fz_axles[0] + fresh.fz_axles[1];
                worst_r = worst_r.max((e.rollover_coefficient - fresh.rollover_coefficient).abs());
                worst_a = worst_a
                    .max((e.a_y - fresh.a_y).abs() / a_scale)
                    .max((e.phi_ddot - fresh.phi_ddot).abs() / a_scale);
                worst_f = worst_f
                    .max((e.fy_front - fresh.fy_front).abs() / f_scale)
                    .max((e.fy_rear - fresh.fy_rear).abs() / f_scale)
                    .max((e.fx_total - fresh.fx_total).abs() / f_scale);
                count += 1;
            }
        }
    }
    assert!(count > 20_000, "{count}");
    println!("seeded vs fresh over {count} states: R {worst_r:e}, accelerations {worst_a:e}, forces {worst_f:e}");
    assert!(worst_r <= 1e-11, "R: {worst_r:e}");
    assert!(worst_a <= 1e-11, "a_y, φ̈: {worst_a:e}");
    assert!(worst_f <= 1e-11, "forces: {worst_f:e}");
}

/// HSRI: linear below σ = 0.5, saturates at μ F_z, C¹ at σ = 0.5, odd in α.
#[test]
fn hsri_tyre_properties() {
    let t = HsriTyre {
        c_alpha: 300e3,
        c_s: 500e3,
        mu0: 0.9,
        a_s: 0.0,
    };
    let fz = 30e3;
    let (_, fy) = t.forces(0.0, 0.01, fz, 20.0);
    assert!((fy - 300e3 * 0.01).abs() < 1e-6);
    let (_, fy_big) = t.forces(0.0, 50.0, fz, 20.0);
    assert!(rel(fy_big, 0.9 * fz) < 0.01, "{fy_big}");
    let (_, fy_neg) = t.forces(0.0, -0.05, fz, 20.0);
    let (_, fy_pos) = t.forces(0.0, 0.05, fz, 20.0);
    assert_eq!(fy_neg, -fy_pos);
    // C¹ at σ = 0.5: tan α* = 0.5 μ F_z / C_α.
    let ta = 0.5 * 0.9 * fz / 300e3;
    let h = 1e-7;
    let d_left = (t.forces(0.0, ta, fz, 20.0).1 - t.forces(0.0, ta - h, fz, 20.0).1) / h;
    let d_right = (t.forces(0.0, ta + h, fz, 20.0).1 - t.forces(0.0, ta, fz, 20.0).1) / h;
    assert!(rel(d_left, d_right) < 1e-3, "{d_left} vs {d_right}");
    assert_eq!(t.forces(0.0, 0.1, 0.0, 20.0), (0.0, 0.0));
}

/// Actuator: unit DC gain, rate and angle limits respected.
#[test]
fn actuator_gain_and_limits() {
    let model = VehicleModel::new(VehicleParams::truck()).unwrap();
    let a = model.actuator();
    let mut xi = [0.0, 0.0, 0.0];
    let mut max_rate: f64 = 0.0;
    for _ in 0..5000 {
        xi = rk4_array(xi, 1e-3, |x| a.derivative(x, 0.05));
        a.project(&mut xi);
    }
    assert!((xi[0] - 0.05).abs() < 1e-6);
    let mut xi = [0.0, 0.0, 0.0];
    for _ in 0..5000 {
        xi = rk4_array(xi, 1e-3, |x| a.derivative(x, 2.0));
        a.project(&mut xi);
        max_rate = max_rate.max(xi[1].abs());
        assert!(xi[0] <= 0.6 + 1e-12);
    }
    assert!(max_rate <= 0.6 + 1e-12 && max_rate > 0.59);
    assert!((xi[0] - 0.6).abs() < 1e-9);
    // A 0.1 rad step settles (2 % band) within a fraction of a second.
    let td = a.settling_time(0.0, 0.1, 0.002, 1e-3, 3.0).unwrap();
    assert!(td > 0.1 && td < 1.0, "T^d = {td}");
}

/// Tip phase (docs/model.md §1.3): the critical tilt is atan(T / (2 h_cg)) for an
/// upright load; a J-turn lifts the wheels, then rolls the truck over, and the
/// fallen truck ends on its side.
#[test]
fn tip_phase_lift_then_rollover() {
    let p = Preset::Truck.params();
    let model = VehicleModel::new(p.clone()).unwrap();
    let crit = model.critical_tip_angle(0.0, 1.0);
    assert!((crit - (p.track / (2.0 * p.h_cg())).atan()).abs() < 1e-12);
    // Load leaning towards the pivot lowers the critical angle.
    assert!(model.critical_tip_angle(0.05, 1.0) < crit);

    let path = common::scenarios_dir().join("j_turn.toml");
    let sc = rollsim_core::scenario::Scenario::load(&path).unwrap();
    let mut sim = sc.build().unwrap();
    sim.run_to_end();
    let s = sim.summary();
    assert!(s.rolled_over, "the J-turn must roll the truck over");
    use rollsim_core::sim::Event;
    let lift = s
        .events
        .iter()
        .position(|e| matches!(e, Event::WheelLift { .. }))
        .unwrap();
    let roll = s
        .events
        .iter()
        .position(|e| matches!(e, Event::Rollover { .. }))
        .unwrap();
    assert!(lift < roll);
    // The fall keeps animating after the run ended, onto the side.
    for _ in 0..4000 {
        sim.step();
    }
    let snap = sim.snapshot();
    assert!(
        (snap.tip_angle.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "{}",
        snap.tip_angle
    );
    assert!(snap.rolled_over && snap.finished);
}
