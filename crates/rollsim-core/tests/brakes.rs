//! The brake system, rsc-brake and FMVSS No. 136's J-turn (docs/model.md
//! §1.4.1, docs/controllers.md "rsc-brake", docs/fmvss136.md).
mod common;

use rollsim_core::scenario::Scenario;
use rollsim_core::sim::{read_csv_from, write_csv, SteeringMode, Summary};
use rollsim_core::vehicle::brakes::{FMVSS121_APPLY_TIME_S, FMVSS121_SHARE};
use rollsim_core::vehicle::longitudinal::pedal_demand;
use rollsim_core::vehicle::{
    idx, BrakeConfig, BrakeKind, BrakeSystem, Preset, VehicleModel, VehicleState,
};

const DT: f64 = 1e-3;

/// The shipped FMVSS 136 scenario with `edit` applied to its text.
fn fmvss136(edit: impl Fn(String) -> String) -> rollsim_core::sim::Simulation {
    let text = std::fs::read_to_string(common::scenarios_dir().join("fmvss136_j_turn.toml"))
        .expect("the shipped scenario");
    common::run(&edit(text))
}

fn at_speed(kmh: f64) -> impl Fn(String) -> String {
    move |t: String| t.replace("speed_kmh = 46.0", &format!("speed_kmh = {kmh}"))
}

/// A step demand of 1 at t = 0: the value held over step k is the closed
/// form p((k+1)Δt) = 1 − exp(−((k+1)Δt − T_d)/τ) (0 before the delay), and
/// the air defaults reach FMVSS No. 121's 60 psi (60 % of the 100 psi
/// reservoir) within its 0.45 s; EBS is faster.
#[test]
fn air_brake_timing_is_the_closed_form_and_meets_fmvss121() {
    let mut t60 = Vec::new();
    for kind in [BrakeKind::Air, BrakeKind::Ebs] {
        let c = BrakeConfig::of_kind(kind);
        let mut b = BrakeSystem::new(c, DT).unwrap();
        let mut first = None;
        for k in 0..2000 {
            let held = b.step(1.0);
            let t_end = (k + 1) as f64 * DT;
            let closed = if t_end <= c.delay + 1e-12 {
                0.0
            } else {
                1.0 - (-(t_end - c.delay) / c.time_constant).exp()
            };
            assert!(
                (held - closed).abs() < 1e-12,
                "{kind:?} k={k}: {held} vs {closed}"
            );
            if first.is_none() && held >= FMVSS121_SHARE {
                first = Some(t_end);
            }
        }
        let measured = first.expect("reaches 60 %");
        let formula = c.time_to_share(FMVSS121_SHARE);
        assert!((measured - formula).abs() <= DT, "{measured} vs {formula}");
        t60.push(measured);
    }
    // Air: 0.10 + 0.35 ln 2.5 = 0.4207 s ≤ 0.45 s; EBS: 0.02 + 0.12 ln 2.5 = 0.130 s.
    assert!((t60[0] - 0.4207).abs() < 2e-3, "air {}", t60[0]);
    assert!(t60[0] <= FMVSS121_APPLY_TIME_S);
    assert!(
        (t60[1] - 0.130).abs() < 2e-3 && t60[1] < t60[0] / 3.0,
        "ebs {}",
        t60[1]
    );
    // Release follows the same law.
    let mut b = BrakeSystem::new(BrakeConfig::of_kind(BrakeKind::Air), DT).unwrap();
    for _ in 0..3000 {
        b.step(1.0);
    }
    assert!(b.applied() > 0.999);
    for _ in 0..100 {
        assert!(b.step(0.0) > 0.999, "the delay holds the pressure");
    }
}

/// HSRI combined slip: with both axles sliding sideways, the tyres' total
/// lateral force is the truck's lateral grip; braking uses part of it, so a
/// braked truck's lateral capacity falls, the more the harder it brakes.
#[test]
fn braking_uses_up_lateral_grip() {
    let model = VehicleModel::new(Preset::Truck.params()).unwrap();
    let p = model.params();
    // Both axles slide sideways at 0.15 rad (β = −0.15, no yaw, no steer):
    // far past the peak of the lateral force (longitudinal load transfer
    // only moves load between the axles).
    let mut st = VehicleState::new(0.0, 0.0, 15.0);
    st.x[idx::BETA] = -0.15;
    let fy = |brake: f64| {
        let demand = pedal_demand(p, 15.0, 0.0, brake);
        let e = model
            .chassis()
            .evaluate(&st.chassis(), st.x[idx::XI1], demand, None);
        e.fy_front + e.fy_rear
    };
    let weight = p.mass() * 9.81;
    let (free, half, full) = (fy(0.0), fy(0.5), fy(1.0));
    println!(
        "lateral grip / weight: free {:.3}, half brake {:.3}, full brake {:.3}",
        free / weight,
        half / weight,
        full / weight
    );
    // Sliding at 2.2 m/s sideways the HSRI friction has fallen from μ0 = 0.9
    // (measured: 0.718 m g free, 0.694 at half brake, 0.629 at full brake).
    assert!(free > 0.7 * p.mu0 * weight, "sliding grip ({free})");
    assert!(free > half && half > full, "{free} {half} {full}");
    // Full braking asks 6 m/s² = 0.68 μ0 g of the tyres.
    assert!(full < 0.9 * free, "free {free}, braked {full}");
}

/// rsc-brake brakes and derates but never steers: the command is the
/// driver's at every step.
#[test]
fn rsc_brake_never_steers() {
    let sim = fmvss136(|t| t);
    let rows = sim.telemetry();
    assert!(rows.iter().all(|r| r.delta_cmd == r.delta_drv));
    assert!(rows.iter().all(|r| r.mode == SteeringMode::Driver));
    let braked = rows.iter().filter(|r| r.brake_rac > 0.0).count();
    assert!(braked > 100, "it braked ({braked} rows)");
    assert!(rows.iter().any(|r| r.derate == 1.0 && r.throttle == 0.0));
    assert!(rows.iter().any(|r| r.brake_force_front > 1e4));
    assert_eq!(sim.summary().override_episodes, 0);
    // It has no boundary layer: no ε in the summary or on the HUD.
    assert_eq!(sim.summary().epsilon, None);
    assert_eq!(sim.snapshot().epsilon, None);
}

fn verdict(s: &Summary) -> rollsim_core::sim::Fmvss136Verdict {
    s.fmvss136
        .clone()
        .expect("an FMVSS 136 scenario has a verdict")
}

/// The shipped test: without a controller the high-CG truck rolls over and
/// fails; with rsc-brake (air brakes) it passes, in the lane, on its wheels.
#[test]
fn without_a_controller_the_high_cg_truck_fails_fmvss136_with_rsc_brake_it_passes() {
    let none = fmvss136(|t| t.replace("kind = \"rsc-brake\"", "kind = \"none\"")).summary();
    let v = verdict(&none);
    assert!(!v.pass && v.rolled_over && none.rolled_over, "{}", v.line());
    assert_eq!(v.activation_t, None);
    assert!(v.speed_4s_mph.is_none(), "rolled before +4 s: {}", v.line());

    let rsc = fmvss136(|t| t).summary();
    let v = verdict(&rsc);
    assert!(v.pass, "{}", v.line());
    assert!(!rsc.rolled_over && !rsc.wheel_lift, "{}", v.line());
    assert!(v.in_lane && v.lane_excursion_m < -0.1, "{}", v.line());
    let t_a = v.activation_t.unwrap();
    assert!(t_a > 4.0 && t_a < 5.0, "acts at the turn-in: {t_a}");
    assert!(v.speed_4s_mph.unwrap() < v.entry_speed_mph.unwrap() - 5.0);
    assert!(
        v.line().starts_with("FMVSS 136 J-turn: PASS"),
        "{}",
        v.line()
    );
}

/// Where braking alone cannot save a J-turn: over entry speeds 40..=62
/// km/h, how often rsc-brake's truck still lifts a wheel / rolls over, with
/// air, EBS and ideal brakes. In the runs that roll, the brakes are still
/// filling at the first wheel lift (applied < demanded).
#[test]
fn how_often_braking_alone_cannot_save_a_fast_j_turn() {
    let speeds: Vec<f64> = (0..12).map(|i| 40.0 + 2.0 * i as f64).collect();
    let mut rolls = Vec::new();
    for kind in ["air", "ebs", "ideal"] {
        let mut rolled = Vec::new();
        for &kmh in &speeds {
            let sim = fmvss136(|t| {
                at_speed(kmh)(t).replace("kind = \"air\"", &format!("kind = \"{kind}\""))
            });
            let s = sim.summary();
            if s.rolled_over {
                rolled.push(kmh);
                if kind != "ideal" {
                    let lift = s.lift_a_y.map(|_| ()).and_then(|_| {
                        s.events.iter().find_map(|e| match e {
                            rollsim_core::sim::Event::WheelLift { t, .. } => Some(*t),
                            _ => None,
                        })
                    });
                    let t = lift.expect("a rollover starts with a wheel lift");
                    let row = sim
                        .telemetry()
                        .iter()
                        .find(|r| r.t >= t - 1e-9)
                        .expect("row at the lift");
                    assert!(
                        row.brake < row.brake_rac,
                        "{kind} {kmh} km/h: brakes still filling at the lift \
                         (applied {} < demanded {})",
                        row.brake,
                        row.brake_rac
                    );
                }
            }
        }
        println!(
            "{kind}: rolls over at {} of {} entry speeds 40..62 km/h: {rolled:?}",
            rolled.len(),
            speeds.len()
        );
        rolls.push(rolled);
    }
    let n: Vec<usize> = rolls.iter().map(Vec::len).collect();
    // Measured (docs/fmvss136.md): air 7 of 12 (50..62 km/h), EBS 7, ideal 6.
    assert!(n[0] >= n[1] && n[1] >= n[2], "{n:?}");
    assert!(n[0] >= 4 && n[0] < speeds.len(), "{n:?}");
    assert!(!rolls[0].contains(&40.0) && rolls[0].contains(&62.0));
}

/// Without `[brakes]` and without a braking controller the telemetry of a
/// shipped scenario has zero controller brake and derate, and the brake
/// force columns are the brake share's.
#[test]
fn default_runs_record_no_controller_braking() {
    let sc = Scenario::load(&common::scenarios_dir().join("j_turn.toml")).unwrap();
    let mut sim = sc.build().unwrap();
    sim.run_to_end();
    assert!(sim.brakes().is_ideal());
    for r in sim.telemetry() {
        assert_eq!((r.brake_rac, r.derate), (0.0, 0.0));
        assert_eq!(r.brake == 0.0, r.brake_force_front == 0.0);
    }
}

/// A recording written before the brake columns reads, with them as 0.
#[test]
fn older_recordings_without_the_brake_columns_still_read() {
    let sim = fmvss136(|t| t);
    let mut csv = Vec::new();
    write_csv(&mut csv, &sim.telemetry()[..50]).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let old: String = text
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            [&f[..19], &f[23..]].concat().join(",") + "\n"
        })
        .collect();
    assert!(old.starts_with("t,x,y,psi,v,beta,r,phi,phi_dot,a_y,a_x,"));
    assert!(old
        .lines()
        .next()
        .unwrap()
        .ends_with(",throttle,brake,mode"));
    let rows = read_csv_from(old.as_bytes(), "old.csv".as_ref()).unwrap();
    assert_eq!(rows.len(), 50);
    for (a, b) in rows.iter().zip(sim.telemetry()) {
        assert_eq!((a.x, a.v, a.brake, a.mode), (b.x, b.v, b.brake, b.mode));
        assert_eq!(
            (a.brake_rac, a.brake_force_front, a.derate),
            (0.0, 0.0, 0.0)
        );
    }
    // A missing old column is still an error.
    let no_v = old.replace("t,x,y,psi,v,", "t,x,y,psi,w,");
    let e = read_csv_from(no_v.as_bytes(), "old.csv".as_ref()).unwrap_err();
    assert!(e.to_string().contains("no column `v`"), "{e}");
}

fn load_err(text: &str) -> String {
    Scenario::from_str(text, "bad.toml".as_ref())
        .expect_err("refused")
        .to_string()
}

/// Bad `[brakes]`, `rsc-brake` and `[fmvss136]` input is one clear message.
#[test]
fn bad_brake_input_is_refused_with_the_key() {
    let base = "[vehicle]\npreset = \"truck\"\n";
    let e = load_err(&format!(
        "{base}[brakes]\nkind = \"air\"\ndelay_s = 0.0105\n"
    ));
    assert!(
        e.contains("brakes.delay_s") && e.contains("whole number"),
        "{e}"
    );
    let e = load_err(&format!(
        "{base}[brakes]\nkind = \"air\"\ntime_constant_s = -1.0\n"
    ));
    assert!(
        e.contains("brakes.time_constant_s") && e.contains("[0, 5]"),
        "{e}"
    );
    let e = load_err(&format!("{base}[brakes]\nkind = \"drum\"\n"));
    assert!(e.contains("drum"), "{e}");
    let e = load_err(&format!(
        "{base}[controller]\nkind = \"rsc-brake\"\nbrake_max = 1.5\n"
    ));
    assert!(e.contains("brake_max") && e.contains("[0, 1]"), "{e}");
    let e = load_err(&format!("{base}[fmvss136]\nradius_ft = 5.0\n"));
    assert!(e.contains("fmvss136.radius_ft"), "{e}");
    let e = load_err(&format!("{base}[driver]\nkind = \"j-turn\"\n[fmvss136]\n"));
    assert!(e.contains("driver.kind") && e.contains("fmvss136"), "{e}");
}

/// rsc-brake's law on its own: activation at a_on = k_on · a_y* (here
/// reached through the steering's steady a_y, v² δ / (l + K v²), on a truck
/// driving straight), the brake demand u_0 + k_u · excess capped at u_max,
/// the hysteresis band (k_off · a_on) and the shortest intervention hold_s.
#[test]
fn rsc_brake_activates_at_its_threshold_and_releases_with_hysteresis() {
    use rollsim_core::control::{
        Decision, RscBrake, RscBrakeParams, SampleInput, SteeringController,
    };
    use rollsim_core::vehicle::AxleForceDemand;
    let model = VehicleModel::new(Preset::TruckHighCg.params()).unwrap();
    let p = model.params().clone();
    let params = RscBrakeParams::default();
    let mut c = RscBrake::new(params.clone(), model);
    let a_on = c.activation_threshold();
    assert!((a_on - 0.75 * p.steady_lift_threshold_g() * 9.81).abs() < 1e-9);
    let v = 14.0;
    let st = VehicleState::new(0.0, 0.0, v);
    // The driver's road-wheel angle whose steady a_y is `share` · a_on.
    let delta = |share: f64| share * a_on * (p.wheelbase() + p.understeer_k() * v * v) / (v * v);
    let mut sample = |t: f64, share: f64| {
        let d = c.sample(&SampleInput {
            t,
            state: &st,
            delta_drv: delta(share),
            demand: AxleForceDemand::default(),
            load: None,
        });
        assert_eq!(d, Decision::Driver, "never steers");
        c.brake_request()
    };
    assert_eq!(sample(0.00, 0.99).brake, 0.0, "below the threshold");
    let r = sample(0.01, 1.10);
    assert!((r.brake - (0.3 + 1.0 * 0.10)).abs() < 1e-9, "{r:?}");
    assert_eq!(r.derate, 1.0);
    assert_eq!(sample(0.02, 2.0).brake, params.brake_max, "capped");
    // In the band (0.8 a_on ≤ â < a_on) it keeps braking at u_0.
    assert!((sample(0.10, 0.9).brake - 0.3).abs() < 1e-9);
    // Below the band but within hold_s of the last sample above a_on: holds.
    assert!(sample(0.30, 0.5).brake > 0.0);
    // Below the band and hold_s after: released.
    let r = sample(0.02 + params.hold_s + 0.01, 0.5);
    assert_eq!((r.brake, r.derate), (0.0, 0.0));
    assert_eq!(sample(1.0, 0.95).brake, 0.0, "re-arms only at a_on");
}

/// The driver's pedal goes through the brake system in the simulation: a
/// full pedal from t = 0 reaches 60 % of the brake force at the closed-form
/// time with air brakes, the axle forces are that share of m a_brake,max
/// split by brake_front_share, and with ideal brakes it is all there at once.
#[test]
fn the_drivers_pedal_goes_through_the_brake_system() {
    use rollsim_core::driver::DriverCommand;
    let pedal = DriverCommand {
        brake: 1.0,
        pedals: true,
        ..DriverCommand::default()
    };
    for kind in ["air", "ideal"] {
        let sc = common::scenario(&format!(
            "[vehicle]\npreset = \"truck\"\n[initial]\nspeed_kmh = 60.0\n[brakes]\nkind = \"{kind}\"\n"
        ));
        let mut sim = sc.build().unwrap();
        for _ in 0..1000 {
            sim.step_with(pedal);
        }
        let rows = sim.telemetry();
        let p = sim.model().params();
        let t60 = rows.iter().find(|r| r.brake >= FMVSS121_SHARE).unwrap().t;
        let want = if kind == "air" { 0.4207 - DT } else { 0.0 };
        assert!((t60 - want).abs() <= 1.5 * DT, "{kind}: 60 % at {t60} s");
        for r in rows {
            let total = r.brake * p.mass() * p.max_brake_decel * (r.v / 0.3).tanh();
            assert!((r.brake_force_front - p.brake_front_share * total).abs() < 1e-6);
            assert!((r.brake_force_rear - (1.0 - p.brake_front_share) * total).abs() < 1e-6);
            assert_eq!((r.brake_rac, r.derate), (0.0, 0.0));
        }
        // Decelerating at close to a_brake,max once the pressure is up.
        let last = rows.last().unwrap();
        assert!(
            last.brake > 0.9 && last.a_x < -0.8 * p.max_brake_decel,
            "{kind}: {last:?}"
        );
    }
}

/// rsc-brake is load dependent where the estimator's load is available: a
/// top-heavy estimate (h above the believed truck's) lowers its activation
/// threshold to the steady lift threshold of that truck, an empty one raises
/// it; without a load estimate it keeps the believed truck's.
#[test]
fn rsc_brake_takes_its_threshold_from_the_estimated_load() {
    use rollsim_core::control::{RscBrake, RscBrakeParams, SampleInput, SteeringController};
    use rollsim_core::estimate::LoadEstimate;
    use rollsim_core::vehicle::payload::{loaded, LoadPreset};
    use rollsim_core::vehicle::AxleForceDemand;
    let model = VehicleModel::new(Preset::TruckHighCg.params()).unwrap();
    let believed = model.params().clone();
    let st = VehicleState::new(0.0, 0.0, 14.0);
    let threshold = |load: Option<LoadEstimate>| {
        let mut c = RscBrake::new(RscBrakeParams::default(), model.clone());
        c.sample(&SampleInput {
            t: 0.0,
            state: &st,
            delta_drv: 0.0,
            demand: AxleForceDemand::default(),
            load,
        });
        c.activation_threshold()
    };
    let of = |preset: LoadPreset| {
        let p = loaded(&believed, preset.payload(&believed)).unwrap();
        (
            LoadEstimate {
                m2: p.m2,
                h: p.h,
                sigma_m2: 0.0,
                sigma_h: 0.0,
                consistent: true,
            },
            0.75 * p.steady_lift_threshold_g() * 9.81,
        )
    };
    let none = threshold(None);
    assert!((none - 0.75 * believed.steady_lift_threshold_g() * 9.81).abs() < 1e-12);
    let (top, a_top) = of(LoadPreset::TopHeavy);
    let (empty, a_empty) = of(LoadPreset::Empty);
    let (t_top, t_empty) = (threshold(Some(top)), threshold(Some(empty)));
    assert!(t_top < none && none < t_empty, "{t_top} {none} {t_empty}");
    // The payload rule of the estimator's load model (J_x from the body) gives
    // the lift threshold of the loaded truck to within 1 %.
    assert!((t_top / a_top - 1.0).abs() < 0.01, "{t_top} vs {a_top}");
    assert!(
        (t_empty / a_empty - 1.0).abs() < 0.01,
        "{t_empty} vs {a_empty}"
    );
}

/// rac-backup's inputs on the adversarial campaign with air brakes (issue
/// 22): with `"steer+brake"` no drive lifts and the steering is overridden
/// less on the quiet drives (open loop |R| < 1 − ε) than with `"steer"`;
/// with `"brake"` the steering is never touched, and braking alone lets
/// most drives lift (their steering is built to lift the wheels faster
/// than the brakes fill). Measured on 400 drives (seed 1, ±10 %, air):
/// quiet override 5.26 % → 4.10 %, brake 45.7 % of the time, 0 lifts;
/// brake alone 349 lifts of 400 (none: 354), 17 spins (`diverged`).
#[test]
fn rac_backup_that_may_brake_takes_less_steering_and_keeps_the_wheels_down() {
    use rayon::prelude::*;
    use rollsim_core::control::{BackupInputs, ControllerSpec, RacBackupParams};
    use rollsim_core::experiments::adversarial::{
        generate_suite, run_case_timed, OpenLoop, SuiteConfig, SuiteReport,
    };
    let cfg = SuiteConfig {
        brakes: BrakeKind::Air,
        ..SuiteConfig::default()
    };
    let cases = generate_suite(&cfg, 400);
    let run = |spec: &ControllerSpec| {
        cases
            .par_iter()
            .map(|c| run_case_timed(c, spec, &cfg).unwrap())
            .collect::<Vec<_>>()
    };
    let none = run(&ControllerSpec::None);
    let open_loop = OpenLoop::of(&none, 0.9);
    let report = |inputs| {
        let spec = ControllerSpec::RacBackup(RacBackupParams {
            inputs,
            ..Default::default()
        });
        let r = SuiteReport::from_runs(spec.label(), &run(&spec), Some(&open_loop));
        println!(
            "{:<40} lifts {:3} spins {:2} override {:5.2} % quiet {:5.2} % brake {:5.2} % Δv {:5.2} km/h mean steps {:.1} (worst {})",
            r.stats.controller,
            r.stats.lifts,
            r.stats.diverged,
            100.0 * r.stats.mean_override_fraction,
            100.0 * r.quiet_override_fraction.unwrap(),
            100.0 * r.stats.mean_brake_fraction,
            r.stats.mean_speed_lost_kmh,
            r.stats.mean_prediction_steps,
            r.stats.worst_prediction_steps
        );
        r
    };
    let steer = report(BackupInputs::Steer);
    let both = report(BackupInputs::SteerBrake);
    let brake = report(BackupInputs::Brake);
    assert!(
        open_loop.quiet.len() >= 25,
        "{} quiet drives",
        open_loop.quiet.len()
    );
    assert_eq!(steer.stats.lifts, 0);
    assert_eq!(steer.stats.mean_brake_fraction, 0.0);
    assert_eq!(both.stats.lifts, 0, "lifted in {:?}", both.stats.lifted);
    assert_eq!(both.stats.diverged, 0);
    let (q_steer, q_both) = (
        steer.quiet_override_fraction.unwrap(),
        both.quiet_override_fraction.unwrap(),
    );
    assert!(
        q_both < 0.9 * q_steer,
        "steer+brake overrides {:.2} % of the quiet drives' time, steer {:.2} %",
        100.0 * q_both,
        100.0 * q_steer
    );
    assert!(both.stats.mean_brake_fraction > 0.1);
    assert!(both.stats.mean_speed_lost_kmh > 5.0 + steer.stats.mean_speed_lost_kmh);
    // Work: at most twice the steering-only filter's model steps a sample.
    assert!(both.stats.mean_prediction_steps <= 2.0 * steer.stats.mean_prediction_steps);
    // Brakes alone: the steering is never overridden, and they cannot save
    // most of these drives.
    assert_eq!(brake.stats.mean_override_fraction, 0.0);
    assert!(brake.stats.lifts * 2 > cases.len());
    // The industry's rsc-brake neither.
    let rsc = rollsim_core::control::ControllerKind::RscBrake.default_spec();
    let rsc = SuiteReport::from_runs(rsc.label(), &run(&rsc), Some(&open_loop));
    println!(
        "rsc-brake lifts {} spins {} brake {:.2} %",
        rsc.stats.lifts,
        rsc.stats.diverged,
        100.0 * rsc.stats.mean_brake_fraction
    );
    assert_eq!(rsc.stats.mean_override_fraction, 0.0);
    assert!(rsc.stats.lifts * 2 > cases.len());
}

/// The ECU's model of the air brake applies the filter's requests with the
/// system's delay: on the pylon course with `inputs = "steer+brake"` the
/// applied brake force follows the RAC's demand no sooner than T_d, and
/// `"steer"` (the default) records no controller braking.
#[test]
fn rac_backup_brakes_through_the_brake_system_on_the_pylon_course() {
    let text =
        std::fs::read_to_string(common::scenarios_dir().join("pylon_course_rac_backup.toml"))
            .expect("the shipped scenario");
    let text = format!("{text}\n[brakes]\nkind = \"air\"\n");
    let both =
        common::run(&text.replace("[controller]\n", "[controller]\ninputs = \"steer+brake\"\n"));
    let steer = common::run(&text);
    let (sb, ss) = (both.summary(), steer.summary());
    println!(
        "pylon course, air: steer override {:.2} % RMS {:.2}°; steer+brake override {:.2} % RMS {:.2}°, brake {:.2} %, Δv {:.2} km/h, max |R| {:.3}",
        100.0 * ss.override_fraction,
        ss.rms_override_deg,
        100.0 * sb.override_fraction,
        sb.rms_override_deg,
        100.0 * sb.brake_fraction,
        sb.speed_lost_kmh,
        sb.max_abs_r
    );
    assert!(!sb.wheel_lift && sb.max_abs_r <= 0.9 + 1e-3);
    assert_eq!(ss.brake_fraction, 0.0);
    assert!(sb.brake_fraction > 0.0);
    let rows = both.telemetry();
    let first_ask = rows
        .iter()
        .position(|r| r.brake_rac > 0.0)
        .expect("it brakes");
    let first_force = rows
        .iter()
        .position(|r| r.brake_force_front > 0.0)
        .expect("the brakes apply");
    let delay = rows[first_force].t - rows[first_ask].t;
    assert!(
        delay >= BrakeConfig::of_kind(BrakeKind::Air).delay - 1e-9,
        "force {delay} s after the demand"
    );
}

/// FMVSS No. 136's J-turn (46 km/h, air brakes) with rac-backup and each
/// `inputs`: steering alone keeps the wheels down by opening the curve and
/// leaves the lane (FAIL, 51.8 % override); with `"steer+brake"` it brakes
/// too and passes, in the lane, with 14.4 % override; braking alone passes
/// the standard's criteria but lifts a wheel once (the verdict judges
/// rollover, not lift).
#[test]
fn rac_backup_with_brakes_passes_fmvss136_where_steering_alone_leaves_the_lane() {
    let with = |inputs: &str| {
        fmvss136(move |t| {
            t.replace(
                "kind = \"rsc-brake\"",
                &format!("kind = \"rac-backup\"\ninputs = \"{inputs}\""),
            )
        })
        .summary()
    };
    let (steer, both, brake) = (with("steer"), with("steer+brake"), with("brake"));
    for (name, s) in [("steer", &steer), ("steer+brake", &both), ("brake", &brake)] {
        println!(
            "{name:<12} override {:5.1} % brake {:5.1} % Δv {:5.2} km/h lift {} — {}",
            100.0 * s.override_fraction,
            100.0 * s.brake_fraction,
            s.speed_lost_kmh,
            s.wheel_lift,
            verdict(s).line()
        );
    }
    let (vs, vb) = (verdict(&steer), verdict(&both));
    assert!(
        !vs.pass && !vs.in_lane && !steer.wheel_lift,
        "{}",
        vs.line()
    );
    assert!(vb.pass && vb.in_lane && !both.wheel_lift, "{}", vb.line());
    assert!(both.override_fraction < 0.5 * steer.override_fraction);
    assert!(both.brake_fraction > 0.0 && steer.brake_fraction == 0.0);
    assert_eq!(brake.override_fraction, 0.0);
    assert!(!brake.rolled_over);
}
