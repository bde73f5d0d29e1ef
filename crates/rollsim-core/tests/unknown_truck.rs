//! The unknown-truck campaign of issue 21 (docs/estimation.md "The unknown
//! truck"): every drive's plant carries a payload drawn over empty…top-heavy
//! while the controllers believe `[vehicle]` half laden, and learn of the
//! load what the setting says: nothing (true state only), the true load, or
//! the EKF's estimate on the IMU, cold or warm. The headlines are those of
//! the 400-drive campaigns of docs/estimation.md (seed 1, 5 s drives at
//! 2 ms, ±10 % on the other parameters): each test reruns the drives that
//! make a headline (the 18 quiet drives, the drives that lift) rather than
//! all 400, and gets the campaign's figures exactly.

use rollsim_core::control::{ControllerKind, ControllerSpec, LoadBox, RacBackupParams};
use rollsim_core::estimate::{Ekf, EkfConfig};
use rollsim_core::experiments::adversarial::{
    generate_case, read_campaign, run_campaign, run_case, CampaignConfig, CampaignController,
    CampaignRequest, SuiteConfig, TruckEstimator, UnknownTruck,
};
use rollsim_core::experiments::progress::Silent;
use rollsim_core::sense::{SensorConfig, SensorKind};
use rollsim_core::sim::Summary;
use rollsim_core::vehicle::{Preset, VehicleModel};

/// Drives of the measured campaigns (docs/estimation.md).
const DRIVES: usize = 400;
/// Its drives whose open-loop |R| stays below 1 − ε = 0.9 ("quiet").
const QUIET: [usize; 18] = [
    47, 83, 91, 97, 100, 110, 112, 140, 187, 215, 244, 260, 263, 284, 291, 311, 316, 352,
];
/// Every drive a rac-backup row of the campaigns lets lift (any box, any
/// setting); every other drive stays on its wheels with it.
const LIFTS: [usize; 18] = [
    53, 88, 96, 161, 162, 176, 184, 212, 220, 230, 233, 252, 274, 336, 355, 363, 366, 381,
];
/// The drives rac-backup with the fixed box lets lift, cold.
const FIXED_BOX_LIFTS: [usize; 8] = [161, 176, 184, 212, 230, 274, 336, 381];
/// The one drive rac-backup with the estimator's box lets lift cold (a
/// fishhook on `truck-high-cg` at m2 +27 %, h +22 %); warm none does.
const BACKUP_LIFT: usize = 230;

fn truck(estimator: TruckEstimator, warm: bool, noise_scale: f64) -> UnknownTruck {
    UnknownTruck {
        sensors: if estimator == TruckEstimator::Ekf {
            SensorKind::Imu
        } else {
            SensorKind::Ideal
        },
        noise_scale,
        estimator,
        warm,
        fade_rate: 0.0,
    }
}

fn suite(t: UnknownTruck, delay_samples: u32) -> SuiteConfig {
    SuiteConfig {
        delay_samples,
        truck: Some(t),
        ..SuiteConfig::default()
    }
}

fn backup(load_box: LoadBox) -> ControllerSpec {
    ControllerSpec::RacBackup(RacBackupParams {
        load_box,
        ..Default::default()
    })
}

fn runs(cfg: &SuiteConfig, spec: &ControllerSpec, drives: &[usize]) -> Vec<Summary> {
    use rayon::prelude::*;
    drives
        .par_iter()
        .map(|&i| run_case(&generate_case(cfg, i), spec, cfg).expect("the controller builds"))
        .collect()
}

/// Mean override fraction of `spec` on the quiet drives.
fn quiet_override(cfg: &SuiteConfig, spec: &ControllerSpec) -> f64 {
    let s = runs(cfg, spec, &QUIET);
    s.iter().map(|s| s.override_fraction).sum::<f64>() / s.len() as f64
}

fn lifts(cfg: &SuiteConfig, spec: &ControllerSpec, drives: &[usize]) -> Vec<usize> {
    drives
        .iter()
        .zip(runs(cfg, spec, drives))
        .filter(|(_, s)| s.wheel_lift)
        .map(|(i, _)| *i)
        .collect()
}

#[test]
fn the_quiet_drives_are_those_of_the_campaign() {
    // Open loop the plant is the same whatever the controllers are told.
    let cfg = suite(truck(TruckEstimator::OracleState, false, 1.0), 0);
    let all: Vec<usize> = (0..DRIVES).collect();
    let quiet: Vec<usize> = all
        .iter()
        .zip(runs(&cfg, &ControllerSpec::None, &all))
        .filter(|(_, s)| s.max_abs_r < 0.9)
        .map(|(i, _)| *i)
        .collect();
    assert_eq!(quiet, QUIET);
}

/// Issue 21's headline: rac-backup on the EKF's estimate with the
/// estimator's box, cold and warm. Targets 0 lifts, ≤ 3 % / ≤ 2 % override
/// on the quiet drives: lifts met warm (0), not cold (1); override not met
/// (8.6 % / 8.1 % on these 18 drives); asserted as measured.
#[test]
fn rac_backup_on_the_estimate_cold_and_warm() {
    let spec = backup(LoadBox::Estimator);
    let cold: &[usize] = &[BACKUP_LIFT];
    for (warm, want_lifts, want_override) in [(false, cold, 0.0864), (true, &[][..], 0.0814)] {
        let cfg = suite(truck(TruckEstimator::Ekf, warm, 1.0), 0);
        assert_eq!(lifts(&cfg, &spec, &LIFTS), want_lifts, "warm {warm}");
        let o = quiet_override(&cfg, &spec);
        assert!((o - want_override).abs() < 0.002, "warm {warm}: {o}");
    }
}

/// The estimator's box is worth 7 of the 8 lifts the fixed box lets
/// through cold (all 5 warm), at the cost of override on the quiet drives.
#[test]
fn the_fixed_box_lets_the_unknown_truck_lift() {
    let fixed = backup(LoadBox::Fixed);
    let warm = suite(truck(TruckEstimator::Ekf, true, 1.0), 0);
    assert_eq!(lifts(&warm, &fixed, &LIFTS), [88, 96, 161, 162, 381]);
    let cfg = suite(truck(TruckEstimator::Ekf, false, 1.0), 0);
    assert_eq!(lifts(&cfg, &fixed, &LIFTS), FIXED_BOX_LIFTS);
    let (o_fixed, o_est) = (
        quiet_override(&cfg, &fixed),
        quiet_override(&cfg, &backup(LoadBox::Estimator)),
    );
    assert!((o_fixed - 0.0352).abs() < 0.002, "{o_fixed}");
    assert!(o_est > 2.0 * o_fixed, "{o_est} {o_fixed}");
}

/// What knowing the load is worth: with the true load rac-backup overrides
/// the quiet drives less than not told (4.5 % against 6.5 %) and less than
/// on the cold estimate (8.6 %); with the true load one drive lifts (355,
/// not 230: the true load is not the estimate), not told none.
#[test]
fn knowing_the_load() {
    let spec = backup(LoadBox::Estimator);
    let told = suite(truck(TruckEstimator::Oracle, false, 1.0), 0);
    let untold = suite(truck(TruckEstimator::OracleState, false, 1.0), 0);
    let (o_told, o_untold) = (quiet_override(&told, &spec), quiet_override(&untold, &spec));
    assert!((o_told - 0.0446).abs() < 0.002, "{o_told}");
    assert!((o_untold - 0.0647).abs() < 0.002, "{o_untold}");
    assert_eq!(lifts(&told, &spec, &LIFTS), [355]);
    // With the true load there is no σ: the fixed box is the same controller.
    assert_eq!(lifts(&told, &backup(LoadBox::Fixed), &LIFTS), [355]);
    assert!(lifts(&untold, &spec, &LIFTS).is_empty());
    // Drive 230, which lifts on the estimate cold and warm, keeps a margin
    // with the true state and load: its lift is the estimate's.
    let m = runs(&told, &spec, &[BACKUP_LIFT])[0].min_margin;
    assert!((m - 0.257).abs() < 0.005, "{m}");
}

/// Twice the sensor errors (the EKF not told) and one more sample of delay:
/// 2 lifts cold, 1 warm, override 14.2 % / 10.5 % on the quiet drives.
#[test]
fn twice_the_noise_and_one_more_sample_of_delay() {
    let spec = backup(LoadBox::Estimator);
    let cold: &[usize] = &[230, 233];
    for (warm, want_lifts, want_override) in [(false, cold, 0.1423), (true, &[220][..], 0.1053)] {
        let cfg = suite(truck(TruckEstimator::Ekf, warm, 2.0), 1);
        assert_eq!(lifts(&cfg, &spec, &LIFTS), want_lifts, "warm {warm}");
        let o = quiet_override(&cfg, &spec);
        assert!((o - want_override).abs() < 0.002, "warm {warm}: {o}");
    }
}

#[test]
fn the_truck_is_drawn_after_the_drive_and_from_its_stream() {
    let plain = SuiteConfig::default();
    let cfg = suite(truck(TruckEstimator::Ekf, false, 1.0), 0);
    let mut shares = Vec::new();
    for i in 0..40 {
        let (a, b) = (generate_case(&plain, i), generate_case(&cfg, i));
        assert_eq!(
            (a.profile, a.errors, a.speed_kmh),
            (b.profile.clone(), b.errors, b.speed_kmh)
        );
        assert!(a.truck.is_none());
        let t = b.truck.expect("drawn");
        assert_eq!(generate_case(&cfg, i).truck, Some(t), "deterministic");
        shares.push((t.mass_share, t.height_share));
        // The plant carries it; the nominal model does not.
        assert_ne!(b.plant_params().m2, b.nominal_params().m2);
    }
    let (lo, hi) = shares
        .iter()
        .fold((f64::MAX, 0.0f64), |(l, h), s| (l.min(s.0), h.max(s.0)));
    assert!(
        lo < 0.15 && hi > 0.75,
        "the draw spans empty…laden: {lo} {hi}"
    );
}

#[test]
fn a_warm_filter_starts_from_the_load_carried_in() {
    let nominal = VehicleModel::new(Preset::TruckHighCg.params()).unwrap();
    let cold = Ekf::new(&nominal, &SensorConfig::default(), EkfConfig::default()).unwrap();
    let warm = cold.clone().with_load(17_000.0, 1.9, 170.0, 0.0095);
    let l = warm.load();
    assert_eq!(
        (l.m2, l.h, l.sigma_m2, l.sigma_h),
        (17_000.0, 1.9, 170.0, 0.0095)
    );
    assert!(cold.load().relative_sigma() > 10.0 * l.relative_sigma());
    // The offsets learnt on an earlier drive, with their σ.
    let o = warm.with_offsets([0.01, -0.02, 0.3], [2e-4, 2e-4, 3e-3]);
    let (x, p) = (o.state(), o.covariance());
    assert_eq!((x[5], x[6], x[7]), (0.01, -0.02, 0.3));
    assert_eq!((p[(5, 5)], p[(6, 6)], p[(7, 7)]), (4e-8, 4e-8, 9e-6));
    // A load beyond the prior's ±3σ is not admissible: it is projected
    // onto it (m2 0.9 ± 3·0.25 and h 1.05 ± 3·0.175 of `[vehicle]`).
    let v = nominal.params();
    let far = cold.with_load(10.0 * v.m2, 0.01, 1.0, 0.01).load();
    assert!((far.m2 / v.m2 - 1.65).abs() < 1e-12, "{}", far.m2 / v.m2);
    assert!((far.h / v.h - 0.525).abs() < 1e-12, "{}", far.h / v.h);
}

/// The fading memory (`fade_rate`, off by default): at 2 /s it keeps drive
/// 230 on its wheels cold (docs/estimation.md, "Fading memory").
#[test]
fn the_fading_memory_keeps_the_cold_lift_down() {
    let spec = backup(LoadBox::Estimator);
    let faded = suite(
        UnknownTruck {
            fade_rate: 2.0,
            ..truck(TruckEstimator::Ekf, false, 1.0)
        },
        0,
    );
    assert!(!runs(&faded, &spec, &[BACKUP_LIFT])[0].wheel_lift);
    let plain = suite(truck(TruckEstimator::Ekf, false, 1.0), 0);
    assert!(runs(&plain, &spec, &[BACKUP_LIFT])[0].wheel_lift);
}

#[test]
fn an_unknown_truck_campaign_reads_back_and_its_draw_is_checked() {
    let dir = std::env::temp_dir().join(format!("rollsim-unknown-truck-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let s = SuiteConfig::default();
    let config = CampaignConfig {
        rollsim: "test".into(),
        seed: s.seed,
        drives: 3,
        error_box: s.error_box,
        duration: 0.5,
        dt: s.dt,
        delay_samples: 0,
        speed_kmh: s.speed_kmh,
        controllers: [
            ControllerSpec::None,
            ControllerSpec::with_epsilon(ControllerKind::RacBackup, 0.1),
            backup(LoadBox::Fixed),
        ]
        .iter()
        .map(CampaignController::of)
        .collect(),
        truck: Some(truck(TruckEstimator::Ekf, true, 2.0)),
        brakes: Default::default(),
    };
    let req = CampaignRequest {
        config: config.clone(),
        shard: None,
        out: Some(dir.clone()),
        jobs: Some(1),
    };
    run_campaign(&req, &Silent).unwrap();
    let back = read_campaign(&dir).unwrap();
    assert_eq!(back.config, config);
    assert!(back.drives.iter().all(|d| d.truck.is_some()));
    // A drive whose drawn payload was edited is refused, naming it.
    let path = dir.join("campaign.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["drives"][1]["truck"]["mass_share"] = serde_json::json!(0.5);
    std::fs::write(&path, v.to_string()).unwrap();
    let e = read_campaign(&dir).unwrap_err().to_string();
    assert!(e.contains("drive 1") && e.contains("drawn truck"), "{e}");
    // A setting that cannot run is refused with its field.
    v["drives"][1]["truck"]["mass_share"] =
        text.parse::<serde_json::Value>().unwrap()["drives"][1]["truck"]["mass_share"].clone();
    v["config"]["truck"]["warm"] = serde_json::json!(true);
    v["config"]["truck"]["estimator"] = serde_json::json!("oracle");
    std::fs::write(&path, v.to_string()).unwrap();
    let e = read_campaign(&dir).unwrap_err().to_string();
    assert!(e.contains("config.truck") && e.contains("`warm`"), "{e}");
    // Without the setting the file has no `truck` at all (as before it).
    let plain = CampaignConfig {
        truck: None,
        ..config
    };
    assert!(!serde_json::to_string(&plain).unwrap().contains("truck"));
    let _ = std::fs::remove_dir_all(&dir);
}
