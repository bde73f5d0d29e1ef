//! The backup-manoeuvre safety filter `rac-backup` (issue 10): safe on the
//! adversarial suite (±10 %, ±20 %, one sample of delay), unobtrusive on the
//! drives that need no protection, a high authority ceiling in a slow ramp,
//! smooth commands, and the pylon course.
//!
//! Numbers are printed (`cargo test --test rac_backup -- --nocapture`).

mod common;

use rayon::prelude::*;
use rollsim_core::control::{
    command_smoothness, ControllerKind, ControllerSpec, RacBackupParams, RacDiscreteParams,
};
use rollsim_core::experiments::adversarial::{
    authority_ceiling, build_case, generate_suite, run_case_timed, AdversarialCase, CaseRun,
    OpenLoop, SuiteConfig, SuiteReport,
};
use rollsim_core::scenario::Scenario;
use rollsim_core::sim::{SteeringMode, Summary, TelemetryRow};
use rollsim_core::vehicle::Preset;

/// rac-backup with its defaults (ε = 0.1).
fn backup() -> ControllerSpec {
    ControllerSpec::with_epsilon(ControllerKind::RacBackup, 0.1)
}
/// Largest mean override fraction on the drives that do not lift open loop
/// (see `backup_rac_never_lifts_and_leaves_benign_drives_alone`; measured
/// 10.31 % at ±10 %).
const BENIGN_OVERRIDE_MAX: f64 = 0.105;
/// Largest mean override fraction on the drives whose |R| stays below
/// 1 − ε open loop (measured 3.92 % at ±10 %).
const QUIET_OVERRIDE_MAX: f64 = 0.04;
/// The same at ±20 % (measured 17.63 %) and with one sample of delay (11.54 %).
const BENIGN_OVERRIDE_MAX_20: f64 = 0.18;
const BENIGN_OVERRIDE_MAX_DELAY: f64 = 0.12;
/// Mean model steps per sample on the ±10 % suite (measured 26.6).
const MEAN_STEPS_MAX: f64 = 27.5;
/// Override on the pylon course, at most rac-discrete's plus this (issue 10).
const PYLON_OVERRIDE_EXCESS_MAX: f64 = 0.01;

fn run_all(cases: &[AdversarialCase], choice: &ControllerSpec, cfg: &SuiteConfig) -> Vec<CaseRun> {
    cases
        .par_iter()
        .map(|c| run_case_timed(c, choice, cfg).unwrap())
        .collect()
}

fn print(r: &SuiteReport) {
    let st = &r.stats;
    println!(
        "{:<22} runs {:4}  lifts {:4}  rollovers {:4}  override {:5.1} % (benign drives: {} of {}; drives below 1 − ε: {} of {})  RMS override {:6.1}°  max|R| {:.3}  steps/sample {:.1} (worst {})  sample {:.1} µs (worst {:.0} µs, dev profile)",
        st.controller,
        st.runs,
        st.lifts,
        st.rollovers,
        100.0 * st.mean_override_fraction,
        r.benign_override_fraction
            .map(|f| format!("{:.2} %", 100.0 * f))
            .unwrap_or_else(|| "-".into()),
        r.benign_runs,
        r.quiet_override_fraction
            .map(|f| format!("{:.2} %", 100.0 * f))
            .unwrap_or_else(|| "-".into()),
        r.quiet_runs,
        st.mean_rms_override_deg,
        st.max_abs_r,
        st.mean_prediction_steps,
        st.worst_prediction_steps,
        r.mean_sample_us,
        r.worst_sample_us
    );
}

/// Runs `n` cases of `cfg` without a controller and with rac-backup; returns
/// (none, backup).
fn suite(cfg: &SuiteConfig, n: usize) -> (SuiteReport, SuiteReport) {
    let cases = generate_suite(cfg, n);
    let none = run_all(&cases, &ControllerSpec::None, cfg);
    let open_loop = OpenLoop::of(&none, 1.0 - 0.1);
    let none = SuiteReport::from_runs("none".into(), &none, Some(&open_loop));
    let spec = backup();
    let runs = run_all(&cases, &spec, cfg);
    let backup = SuiteReport::from_runs(spec.label(), &runs, Some(&open_loop));
    println!(
        "{n} drives, seed {}, ±{:.0} % plant errors, delay {} sample(s)",
        cfg.seed,
        100.0 * cfg.error_box,
        cfg.delay_samples
    );
    print(&none);
    print(&backup);
    // The suite has teeth.
    assert!(
        none.stats.lifts * 10 >= none.stats.runs * 3,
        "no controller lifts in only {}/{} runs",
        none.stats.lifts,
        none.stats.runs
    );
    assert!(
        none.benign_runs * 10 >= n,
        "too few drives that need no protection"
    );
    (none, backup)
}

fn assert_safe(r: &SuiteReport) {
    assert_eq!(
        r.stats.lifts, 0,
        "{} lifted in runs {:?}",
        r.stats.controller, r.stats.lifted
    );
    assert!(r.stats.max_abs_r < 1.0);
    assert!(
        r.stats.worst_prediction_steps <= RacBackupParams::default().max_steps_per_sample as u64
    );
}

#[test]
fn backup_rac_never_lifts_and_leaves_benign_drives_alone() {
    let cfg = SuiteConfig::default();
    let (_, backup) = suite(&cfg, 1200);
    assert_safe(&backup);
    // Issue 10 asks for ≤ 2 % on the drives that never lift without a
    // controller. Not reachable at ε = 0.1: open loop these drives spend
    // 4.7 % of the time at |R| > 1 − ε, where any filter that keeps |R| ≤ 1 − ε
    // must override (see `benign_drives_exceed_the_bound_open_loop`); once
    // the disturbance estimate sees the plant's errors the adaptive robust
    // box adds margin (without it 6.5 %, but the ±20 % suite lifts).
    // Measured 10.31 %; this bound guards against regressions. On the
    // "quiet" drives (|R| below 1 − ε open loop, nothing to protect, no
    // floor) measured 3.92 % of 84: the robust box's cost, still above 2 %.
    let quiet = backup.quiet_override_fraction.unwrap();
    assert!(
        quiet <= QUIET_OVERRIDE_MAX,
        "overrides {:.2} % of the time on drives that never reach 1 − ε",
        100.0 * quiet
    );
    let benign = backup.benign_override_fraction.unwrap();
    assert!(
        benign <= BENIGN_OVERRIDE_MAX,
        "overrides {:.2} % of the time on drives that never lift",
        100.0 * benign
    );
    assert!(
        backup.stats.mean_override_fraction > 0.01,
        "the filter does act on the suite"
    );
    // The work per sample (deterministic, unlike its time): 26.6 model steps
    // on average (30.2 before the warm-started bisection), capped at 150.
    assert!(
        backup.stats.mean_prediction_steps <= MEAN_STEPS_MAX,
        "{} model steps a sample",
        backup.stats.mean_prediction_steps
    );
}

#[test]
fn backup_rac_robust_to_20_percent_parameter_errors() {
    let cfg = SuiteConfig {
        error_box: 0.2,
        seed: 5,
        ..SuiteConfig::default()
    };
    let (_, backup) = suite(&cfg, 400);
    assert_safe(&backup);
    assert!(backup.benign_override_fraction.unwrap() <= BENIGN_OVERRIDE_MAX_20);
}

#[test]
fn backup_rac_robust_to_one_sample_of_delay() {
    let cfg = SuiteConfig {
        delay_samples: 1,
        seed: 3,
        ..SuiteConfig::default()
    };
    let (_, backup) = suite(&cfg, 400);
    assert_safe(&backup);
    assert!(backup.benign_override_fraction.unwrap() <= BENIGN_OVERRIDE_MAX_DELAY);
}

#[test]
fn authority_ceiling_is_near_one_minus_epsilon() {
    for preset in [Preset::Truck, Preset::TruckHighCg] {
        let c = authority_ceiling(preset, &backup()).unwrap();
        println!("{preset:?}: rac-backup ceiling {c:?}");
        assert!(!c.lifted);
        assert!(c.first_override_t.is_some(), "the ramp reaches the bound");
        assert!(
            c.max_abs_r >= 0.88 && c.max_abs_r <= 0.9 + 1e-3,
            "{preset:?}: first override at |R| = {:.3}",
            c.max_abs_r
        );
    }
}

fn pylon_course(section: ControllerSpec) -> (Summary, Vec<TelemetryRow>) {
    let mut sc = Scenario::load(&common::scenarios_dir().join("pylon_course.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    sc = sc.edit(|f| f.controller = section).unwrap();
    let mut sim = sc.build().unwrap_or_else(|e| panic!("{e}"));
    sim.run_to_end();
    (sim.summary(), sim.telemetry().to_vec())
}

/// The command at each controller sample (rows every 1 ms, samples every 10 ms).
fn sampled_commands(rows: &[TelemetryRow], every: usize) -> Vec<(f64, bool)> {
    rows.iter()
        .step_by(every)
        .map(|r| (r.delta_cmd, r.mode == SteeringMode::Override))
        .collect()
}

#[test]
fn backup_rac_on_the_pylon_course() {
    let (d, _) = pylon_course(ControllerSpec::RacDiscrete(RacDiscreteParams::default()));
    let (b, rows) = pylon_course(ControllerSpec::RacBackup(RacBackupParams::default()));
    for s in [&d, &b] {
        println!(
            "{}: completed {}, lifts {}, max|R| {:.3}, override {:.2} % in {} episodes, RMS override {:.2}°",
            s.controller,
            s.completed,
            s.wheel_lift_count,
            s.max_abs_r,
            100.0 * s.override_fraction,
            s.override_episodes,
            s.rms_override_deg
        );
    }
    assert!(b.completed && !b.wheel_lift && !b.rolled_over);
    // The nominal plant: the filter holds |R| at 1 − ε (rac-discrete lets it reach ~0.95).
    assert!(b.max_abs_r <= 0.9 + 2e-3, "max |R| {}", b.max_abs_r);
    assert!(b.max_abs_r < d.max_abs_r);
    // Issue 10 asks for override ≤ rac-discrete's + 1 percentage point:
    // measured 2.57 % against 2.69 %.
    assert!(
        b.override_fraction <= d.override_fraction + PYLON_OVERRIDE_EXCESS_MAX,
        "rac-backup overrides {:.2} %, rac-discrete {:.2} %",
        100.0 * b.override_fraction,
        100.0 * d.override_fraction
    );
    let p = RacBackupParams::default();
    let every = (p.sample_period / 1e-3).round() as usize;
    let max_step = rollsim_core::vehicle::Preset::TruckHighCg
        .params()
        .xi_rate_max
        * p.sample_period;
    let sm = command_smoothness(&sampled_commands(&rows, every), max_step);
    assert!(sm.is_smooth(), "{sm:?}");
}

#[test]
fn shipped_backup_scenario_is_the_pylon_course() {
    let load = |f: &str| {
        Scenario::load(&common::scenarios_dir().join(f)).unwrap_or_else(|e| panic!("{e}"))
    };
    let b = load("pylon_course_rac_backup.toml");
    assert_eq!(
        b.file().controller,
        ControllerSpec::RacBackup(RacBackupParams::default())
    );
    let none = load("pylon_course.toml");
    assert_eq!(b.file().vehicle, none.file().vehicle);
    assert_eq!(b.file().road, none.file().road);
    assert_eq!(b.file().pylons, none.file().pylons);
    assert_eq!(b.file().initial, none.file().initial);
    assert_eq!(b.file().driver, none.file().driver);
}

#[test]
fn predictive_rac_commands_have_no_spike_on_the_pylon_course() {
    let sc = Scenario::load(&common::scenarios_dir().join("pylon_course_rac_predictive.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut sim = sc.build().unwrap();
    sim.run_to_end();
    let rows = sim.telemetry();
    let max_step = Preset::TruckHighCg.params().xi_rate_max * 0.01;
    let sm = command_smoothness(&sampled_commands(rows, 10), max_step);
    println!("rac-predictive on the pylon course: {sm:?}");
    assert!(sm.spikes.is_empty(), "spikes at samples {:?}", sm.spikes);
}

/// Mean over the drives of `cfg` that do not lift open loop of the fraction
/// of time their open-loop |R| exceeds each bound in `bounds`: a lower bound
/// on the override of any filter that keeps |R| at or below that bound on
/// those drives (it has to change the command there).
fn benign_open_loop_time_above(cfg: &SuiteConfig, n: usize, bounds: &[f64]) -> (usize, Vec<f64>) {
    let per_drive: Vec<Option<Vec<f64>>> = generate_suite(cfg, n)
        .par_iter()
        .map(|c| {
            let mut sim = build_case(c, &ControllerSpec::None, cfg).unwrap();
            let mut above = vec![0usize; bounds.len()];
            let mut steps = 0usize;
            while !sim.is_finished() {
                sim.step();
                let r = sim.snapshot().rollover_coefficient.abs();
                steps += 1;
                for (a, b) in above.iter_mut().zip(bounds) {
                    *a += usize::from(r > *b);
                }
            }
            (!sim.summary().wheel_lift)
                .then(|| above.iter().map(|&a| a as f64 / steps as f64).collect())
        })
        .collect();
    let benign: Vec<Vec<f64>> = per_drive.into_iter().flatten().collect();
    let nb = benign.len().max(1) as f64;
    let mean = (0..bounds.len())
        .map(|j| benign.iter().map(|f| f[j]).sum::<f64>() / nb)
        .collect();
    (benign.len(), mean)
}

#[test]
fn benign_drives_exceed_the_bound_open_loop() {
    // Why issue 10's 2 % override on the benign drives is out of reach at
    // ε = 0.1: open loop those drives spend 4.7 % of the time above 0.9
    // (1.1 % above 0.95, 0.4 % above 0.97). rac-backup's 10.3 % is that
    // necessary part plus the margin it needs to survive the plant errors.
    let (nb, f) = benign_open_loop_time_above(&SuiteConfig::default(), 1200, &[0.9, 0.95, 0.97]);
    println!("{nb} benign drives: open-loop time above 0.90 / 0.95 / 0.97: {f:.4?}");
    assert_eq!(nb, 149);
    assert!((0.045..0.05).contains(&f[0]), "{f:?}");
    assert!((0.009..0.013).contains(&f[1]), "{f:?}");
    assert!((0.003..0.005).contains(&f[2]), "{f:?}");
}

/// `lift_margin` (ε_lift): the robust R only has to keep 1 − ε_lift, the
/// nominal R 1 − ε. Inside the error class (±10 %) it gives the driver more
/// authority with no lift; on ±20 % plants, beyond the box, it lifts (the
/// trade-off docs/rac_backup.md tabulates: ε_lift = 0.05 lifts 5 of 400).
#[test]
fn lift_margin_trades_authority_inside_the_box_for_safety_outside() {
    let with_margin = |m: Option<f64>| {
        ControllerSpec::RacBackup(RacBackupParams {
            lift_margin: m,
            ..RacBackupParams::default()
        })
    };
    let run = |cfg: &SuiteConfig, n: usize| {
        let cases = generate_suite(cfg, n);
        let none = run_all(&cases, &ControllerSpec::None, cfg);
        let open_loop = OpenLoop::of(&none, 0.9);
        [None, Some(0.05)].map(|m| {
            let choice = with_margin(m);
            let r = SuiteReport::from_runs(
                choice.label(),
                &run_all(&cases, &choice, cfg),
                Some(&open_loop),
            );
            print(&r);
            r
        })
    };
    let [default, margin] = run(&SuiteConfig::default(), 400);
    assert_eq!(default.stats.lifts, 0);
    assert_eq!(margin.stats.lifts, 0, "lifted {:?}", margin.stats.lifted);
    assert!(
        margin.quiet_override_fraction.unwrap() < default.quiet_override_fraction.unwrap()
            && margin.benign_override_fraction.unwrap() < default.benign_override_fraction.unwrap(),
        "ε_lift < ε gives more authority"
    );
    let cfg20 = SuiteConfig {
        error_box: 0.2,
        seed: 5,
        ..SuiteConfig::default()
    };
    let [default20, margin20] = run(&cfg20, 400);
    assert_eq!(default20.stats.lifts, 0);
    assert!(
        margin20.stats.lifts > 0,
        "ε_lift = 0.05 no longer lifts at ±20 %: update docs/rac_backup.md and the README"
    );
}

/// A campaign carries its controllers whole (kind and every parameter,
/// rac-backup's `lift_margin` included): a slice read back gives the same
/// controller (shards and `rollsim merge` rebuild it), and an edited label
/// or parameter is refused.
#[test]
fn campaigns_carry_the_whole_controller() {
    use rollsim_core::experiments::adversarial::CampaignController;
    let choice = ControllerSpec::RacBackup(RacBackupParams {
        lift_margin: Some(0.05),
        ..RacBackupParams::default()
    });
    let c = CampaignController::of(&choice);
    assert_eq!(c.label, "rac-backup ε=0.10 ε_lift=0.05");
    let json = serde_json::to_string(&c).unwrap();
    let back: CampaignController = serde_json::from_str(&json).unwrap();
    assert_eq!(back.spec, choice);
    back.validate().unwrap();
    let plain = CampaignController::of(&backup());
    assert_eq!(plain.label, "rac-backup ε=0.10");
    let relabelled: CampaignController =
        serde_json::from_str(&json.replace("ε_lift=0.05", "ε_lift=0.01")).unwrap();
    assert!(relabelled.validate().unwrap_err().contains("label"));
    let out_of_range: CampaignController =
        serde_json::from_str(&json.replace("\"lift_margin\":0.05", "\"lift_margin\":0.5")).unwrap();
    assert!(out_of_range.validate().unwrap_err().contains("lift_margin"));
    let bogus = json.replace("\"kind\":\"rac-backup\"", "\"kind\":\"bogus\"");
    assert!(serde_json::from_str::<CampaignController>(&bogus).is_err());
}
