//! The seeded adversarial suite (experiments::adversarial): drives built to lift
//! the wheels, random parameter errors on the plant (controllers keep the
//! nominal model), speeds 50–90 km/h, both presets, 5 s each at dt = 2 ms
//! (`suite_dt_2ms_agrees_with_1ms` shows that 2 ms gives the same outcomes).
//!
//! Numbers are printed (`cargo test -- --nocapture`) so the lift table can be read off.

use rollsim_core::control::{
    ControllerKind, ControllerSpec, EpsilonSpec, Handback, RacDiscreteParams,
};

use rayon::prelude::*;
use rollsim_core::experiments::adversarial::{
    generate_suite, run_case, AdversarialCase, SuiteConfig, SuiteStats,
};
use rollsim_core::sim::Summary;

/// Cases of the main suite (each run with three controllers: 1200 runs).
const MAIN_CASES: usize = 400;
/// Cases of the ±20 % and the delay suites.
const STRESS_CASES: usize = 200;

fn run_all(cases: &[AdversarialCase], choice: ControllerSpec, cfg: &SuiteConfig) -> SuiteStats {
    let runs: Vec<(usize, Summary)> = cases
        .par_iter()
        .map(|c| (c.index, run_case(c, &choice, cfg).unwrap()))
        .collect();
    let st = SuiteStats::from_runs(choice.label(), &runs);
    println!(
        "{:<34} runs {:4}  lifts {:4}  rollovers {:4}  override {:5.1} %  RMS override {:6.1}°  max|R| {:.3}  steps/sample {:.0} (worst {})",
        st.controller,
        st.runs,
        st.lifts,
        st.rollovers,
        100.0 * st.mean_override_fraction,
        st.mean_rms_override_deg,
        st.max_abs_r,
        st.mean_prediction_steps,
        st.worst_prediction_steps
    );
    st
}

#[test]
fn suite_generation_is_seeded_and_covers_all_drive_kinds() {
    let cfg = SuiteConfig::default();
    let a = generate_suite(&cfg, 40);
    let b = generate_suite(&cfg, 40);
    assert_eq!(a, b, "same seed, same suite");
    let other = generate_suite(
        &SuiteConfig {
            seed: 2,
            ..cfg.clone()
        },
        40,
    );
    assert_ne!(a, other, "another seed gives other drives");
    // Case i does not depend on how many cases are generated.
    assert_eq!(generate_suite(&cfg, 10)[..], a[..10]);
    for c in &a {
        assert!((50.0..=90.0).contains(&c.speed_kmh));
        assert!(c.errors.iter().all(|e| e.abs() <= 0.1));
        let max_sw = c.nominal_params().xi_max * c.nominal_params().steering_ratio;
        for &(_, angle) in c.profile.points() {
            assert!(
                angle.abs() <= max_sw + 1e-9,
                "drives stay within the actuator's range"
            );
        }
    }
    for kind in rollsim_core::experiments::adversarial::DriveKind::ALL {
        assert!(a.iter().filter(|c| c.kind == kind).count() >= 10);
    }
    assert!(a
        .iter()
        .any(|c| c.preset == rollsim_core::vehicle::Preset::Truck));
    assert!(a
        .iter()
        .any(|c| c.preset == rollsim_core::vehicle::Preset::TruckHighCg));
}

#[test]
fn suite_dt_2ms_agrees_with_1ms() {
    let c2 = SuiteConfig::default();
    let c1 = SuiteConfig {
        dt: 1e-3,
        ..c2.clone()
    };
    let cases = generate_suite(&c2, 24);
    for choice in [
        ControllerSpec::None,
        ControllerSpec::with_epsilon(ControllerKind::RacPredictive, 0.1),
    ] {
        let pairs: Vec<(Summary, Summary)> = cases
            .par_iter()
            .map(|c| {
                (
                    run_case(c, &choice, &c1).unwrap(),
                    run_case(c, &choice, &c2).unwrap(),
                )
            })
            .collect();
        let agree = pairs
            .iter()
            .filter(|(a, b)| a.wheel_lift == b.wheel_lift)
            .count();
        let d_r = pairs
            .iter()
            .filter(|(a, b)| !a.wheel_lift && !b.wheel_lift)
            .map(|(a, b)| (a.max_abs_r - b.max_abs_r).abs())
            .fold(0.0, f64::max);
        println!(
            "{}: lift outcome agrees in {agree}/{} runs; max |Δ max|R|| = {d_r:.4}",
            choice.label(),
            cases.len()
        );
        assert!(agree + 1 >= cases.len(), "1 ms and 2 ms disagree on lifts");
        assert!(d_r < 0.02, "max |R| differs by {d_r} between 1 ms and 2 ms");
    }
}

#[test]
fn adversarial_suite_lift_table() {
    let cfg = SuiteConfig::default();
    let cases = generate_suite(&cfg, MAIN_CASES);
    println!(
        "adversarial suite: {} cases, seed {}, ±{:.0} % plant errors, {} s at dt {} ms",
        cases.len(),
        cfg.seed,
        100.0 * cfg.error_box,
        cfg.duration,
        cfg.dt * 1e3
    );
    let none = run_all(&cases, ControllerSpec::None, &cfg);
    let discrete = run_all(
        &cases,
        ControllerSpec::RacDiscrete(RacDiscreteParams {
            epsilon: EpsilonSpec::Value(0.1),
            handback: Handback::State,
            ..Default::default()
        }),
        &cfg,
    );
    let predictive = run_all(
        &cases,
        ControllerSpec::with_epsilon(ControllerKind::RacPredictive, 0.1),
        &cfg,
    );
    // The suite has teeth.
    assert!(
        none.lifts * 10 >= none.runs * 3,
        "no controller lifts in only {}/{} runs (< 30 %)",
        none.lifts,
        none.runs
    );
    // The predictive RAC holds.
    assert_eq!(
        predictive.lifts, 0,
        "rac-predictive lifted in runs {:?}",
        predictive.lifted
    );
    assert!(predictive.max_abs_r < 1.0);
    // The paper's RAC is measured, and no worse than no controller.
    assert!(
        discrete.lifts <= none.lifts,
        "rac-discrete lifts in {} runs, no controller in {}",
        discrete.lifts,
        none.lifts
    );
    // Both controllers really act on these drives.
    assert!(predictive.mean_override_fraction > 0.1);
    assert!(discrete.mean_override_fraction > 0.01);
    // Bounded work.
    assert!(predictive.worst_prediction_steps <= 1200);
}

#[test]
fn predictive_rac_robust_to_20_percent_parameter_errors() {
    let cfg = SuiteConfig {
        error_box: 0.2,
        ..SuiteConfig::default()
    };
    let cases = generate_suite(&cfg, STRESS_CASES);
    assert!(cases
        .iter()
        .any(|c| c.errors.iter().any(|e| e.abs() > 0.15)));
    let none = run_all(&cases, ControllerSpec::None, &cfg);
    let predictive = run_all(
        &cases,
        ControllerSpec::with_epsilon(ControllerKind::RacPredictive, 0.1),
        &cfg,
    );
    assert!(none.lifts * 10 >= none.runs * 3);
    assert_eq!(
        predictive.lifts, 0,
        "rac-predictive lifted with ±20 % errors in runs {:?}",
        predictive.lifted
    );
}

#[test]
fn predictive_rac_robust_to_one_sample_of_delay() {
    let cfg = SuiteConfig {
        delay_samples: 1,
        seed: 3,
        ..SuiteConfig::default()
    };
    let cases = generate_suite(&cfg, STRESS_CASES);
    let none = run_all(&cases, ControllerSpec::None, &cfg);
    let predictive = run_all(
        &cases,
        ControllerSpec::with_epsilon(ControllerKind::RacPredictive, 0.1),
        &cfg,
    );
    assert!(none.lifts * 10 >= none.runs * 3);
    assert_eq!(
        predictive.lifts, 0,
        "rac-predictive lifted with one sample of delay in runs {:?}",
        predictive.lifted
    );
}
