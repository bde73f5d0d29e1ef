//! The design tool (Theorem 2, eqs. 11–12) and `theorem2_epsilon`.

use rollsim_core::control::design::{design, measure_td, r_and_rate, DesignConfig};
use rollsim_core::control::theorem2_epsilon;
use rollsim_core::vehicle::{Actuator, AxleForceDemand, ChassisState, Preset, VehicleModel};

fn quick() -> DesignConfig {
    DesignConfig {
        samples: 3000,
        local_starts: 3,
        ..DesignConfig::default()
    }
}

#[test]
fn actuator_settling_time_is_measured() {
    let p = Preset::Truck.params();
    let act = Actuator::new(&p);
    let t = measure_td(&act, 1e-3);
    println!("{t:?}");
    // A 0.1 rad step: the 3 Hz / 10 Hz actuator, rate-limited at 0.6 rad/s.
    assert!(
        t.step_0_1 > 0.1 / p.xi_rate_max,
        "T^d {} below the rate-limit time",
        t.step_0_1
    );
    assert!(t.step_0_1 < 0.6, "T^d {} for 0.1 rad", t.step_0_1);
    // The worst case is a swing across the range, dominated by the rate limit.
    assert!((t.worst_to - t.worst_from).abs() >= 1.0);
    assert!(t.worst >= t.worst_rate_limited && t.worst < t.worst_rate_limited + 0.5);
    // A faster actuator settles sooner.
    let mut fast = p.clone();
    fast.actuator_fn_hz = 6.0;
    fast.actuator_fa_hz = 20.0;
    fast.xi_rate_max = 2.0;
    assert!(measure_td(&Actuator::new(&fast), 1e-3).step_0_1 < t.step_0_1);
}

#[test]
fn r_rate_matches_a_simulated_step() {
    // Ṙ from the design tool against a finite difference of the simulated chassis.
    let model = VehicleModel::new(Preset::TruckHighCg.params()).unwrap();
    let q = ChassisState {
        v: 20.0,
        beta: 0.0,
        r: 0.1,
        phi: 0.03,
        phi_dot: 0.1,
    };
    let (r0, rate) = r_and_rate(&model, &q, 0.03, 0.0, AxleForceDemand::default());
    let e = model
        .chassis()
        .evaluate(&q, 0.03, AxleForceDemand::default(), None);
    let h = 1e-4;
    let q1 = ChassisState {
        v: q.v + h * e.v_dot,
        beta: q.beta + h * e.beta_dot,
        r: q.r + h * e.r_dot,
        phi: q.phi + h * q.phi_dot,
        phi_dot: q.phi_dot + h * e.phi_ddot,
    };
    let r1 = model.rollover_coefficient(&q1, 0.03);
    assert!(((r1 - r0) / h - rate).abs() < 1e-2 * rate.abs().max(1.0));
    // Steering adds ∂R/∂ξ1 · ξ̇1 with ∂R/∂ξ1 > 0.
    let (_, rate_steer) = r_and_rate(&model, &q, 0.03, 0.6, AxleForceDemand::default());
    assert!(rate_steer > rate + 0.5);
}

#[test]
fn eq_12_gives_epsilon_above_one_for_both_presets() {
    for preset in [Preset::Truck, Preset::TruckHighCg] {
        let cfg = quick();
        let rep = design(&preset.params(), &cfg);
        println!("{preset:?}: {}", rep.explanation());
        assert!(rep.rdot.max > 2.0, "Ṙ^max = {}", rep.rdot.max);
        assert!(rep.rdot.max >= rep.rdot.best_sample);
        assert!(rep.rdot.point.rollover_coefficient.abs() < 1.0);
        let expect = rep.rdot.max * (rep.actuator.worst + 2.0 * cfg.sample_period);
        assert!((rep.epsilon - expect).abs() < 1e-12);
        assert!(rep.epsilon >= 1.0 && !rep.certifies);
        assert!(rep.explanation().contains("certifies nothing"));
        // Deterministic.
        assert_eq!(design(&preset.params(), &cfg), rep);
        // The perturbed parameters of the worst point stay in ℛ.
        assert!(rep.rdot.point.errors.iter().all(|e| e.abs() <= 0.1 + 1e-12));
    }
}

#[test]
fn theorem2_epsilon_explains_why_it_certifies_nothing() {
    let model = VehicleModel::new(Preset::TruckHighCg.params()).unwrap();
    let err = theorem2_epsilon(&model, 0.01).unwrap_err().to_string();
    println!("{err}");
    assert!(err.contains("certifies nothing"));
    assert!(err.contains("T^d"));
}

#[test]
fn scenario_with_theorem2_epsilon_is_refused_with_the_reason() {
    let text = r#"
[vehicle]
preset = "truck-high-cg"
[controller]
kind = "rac-discrete"
epsilon = "theorem2"
"#;
    let sc =
        rollsim_core::scenario::Scenario::from_str(text, std::path::Path::new("t2.toml")).unwrap();
    let err = match sc.build() {
        Ok(_) => panic!("ε from eq. (12) is ≥ 1 for this truck: the build must fail"),
        Err(e) => e.to_string(),
    };
    println!("{err}");
    assert!(err.contains("epsilon"), "{err}");
    assert!(err.contains("certifies nothing"), "{err}");
}
