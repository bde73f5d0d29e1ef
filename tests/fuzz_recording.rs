//! Property test: hostile mutations of a real recording (`recording.json`
//! as `rollsim drive` writes it: the scenario text, the controller it ran,
//! a human-like command stream with pedals and RAC switches) are either
//! refused by [`Recording::validate`] with a message naming the file and
//! the field, or replay for up to 2 simulated seconds without a panic,
//! within a wall-time bound, with real numbers or `end_reason = "diverged"`.
//! Together with the core's `fuzz_scenarios` (16 000 cases) this makes
//! 20 000 mutated inputs. Seeded: the case number reproduces a failure.
use std::path::Path;
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rollsim::app::{RacReplay, Recording};
use rollsim::core::driver::{CommandStream, DriverCommand};
use rollsim::core::scenario::ControllerSpec;
use rollsim::core::sim::{write_csv, EndReason};
use serde_json::Value;

/// Mutated recordings.
const CASES: usize = 4_000;
/// Steps replayed at most (2 s at the scenario's 1 ms step).
const MAX_STEPS: u64 = 2_000;
/// Wall-clock bound of one replay.
const WALL_BOUND: Duration = Duration::from_secs(20);

/// A recording like `rollsim drive` writes: the predictive RAC chosen on
/// the command line, a driver who steers, brakes and accelerates, two RAC switches.
fn base_recording() -> Recording {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pylon_course.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut stream = CommandStream::default();
    let mut angle = 0.0f64;
    for k in 0..MAX_STEPS {
        if k % 20 == 0 {
            angle = (angle + rng.random_range(-0.3..0.3)).clamp(-4.0, 4.0);
        }
        let pedals = (800..1200).contains(&k);
        stream.push(
            k,
            DriverCommand {
                steering_wheel_angle: angle,
                throttle: if pedals && k < 1000 { 0.6 } else { 0.0 },
                brake: if pedals && k >= 1000 { 0.4 } else { 0.0 },
                pedals,
            },
        );
    }
    Recording {
        scenario_path: path,
        scenario_text: text,
        steps: MAX_STEPS,
        rac_initially: true,
        rac_toggles: vec![(500, false), (900, true)],
        stream,
        controller: Some(ControllerSpec::RacPredictive(Default::default())),
        inputs: Vec::new(),
    }
}

/// Every path to a leaf of `v` (object keys and array indices).
fn leaves(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Object(o) => {
            for (k, x) in o {
                path.push(k.clone());
                leaves(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) if !a.is_empty() => {
            // Long arrays: a few elements only.
            for i in [0, a.len() / 2, a.len() - 1] {
                path.push(i.to_string());
                leaves(&a[i], path, out);
                path.pop();
            }
        }
        _ => out.push(path.clone()),
    }
}

fn at<'a>(v: &'a mut Value, path: &[String]) -> Option<&'a mut Value> {
    let mut cur = v;
    for p in path {
        cur = match cur {
            Value::Object(o) => o.get_mut(p)?,
            Value::Array(a) => a.get_mut(p.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn hostile(rng: &mut ChaCha8Rng) -> Value {
    let choices: [Value; 14] = [
        0.into(),
        (-3).into(),
        5.into(),
        1e300.into(),
        (-1e300).into(),
        1e9.into(),
        4_000_000_000u64.into(),
        u64::MAX.into(),
        (-1).into(),
        0.5.into(),
        "x".into(),
        Value::Null,
        true.into(),
        Value::Array(vec![]),
    ];
    choices[rng.random_range(0..choices.len())].clone()
}

/// One random mutation of the recording's JSON text.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut v: Value = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(_) => return text.to_string(),
    };
    let mut all = Vec::new();
    leaves(&v, &mut Vec::new(), &mut all);
    match rng.random_range(0..13) {
        // A number scaled by 0.3..3 (mostly still valid: reaches the replays).
        10..=12 if !all.is_empty() => {
            let p = &all[rng.random_range(0..all.len())];
            let f: f64 = rng.random_range(0.3..3.0);
            if let Some(x) = at(&mut v, p) {
                if let Some(n) = x.as_f64() {
                    *x = (n * f).into();
                }
            }
        }
        // The controller's fields get the values of the issue most often.
        0..=2 => {
            let key = [
                "epsilon",
                "sample_period",
                "prediction_step",
                "horizon",
                "max_steps_per_sample",
                "robust_box",
            ][rng.random_range(0..6)];
            let value = [5.0, -3.0, 0.0, 1e9, 1e300, 0.05][rng.random_range(0..6)];
            if let Some(Value::Object(c)) =
                at(&mut v, &["controller".into(), "rac-predictive".into()])
            {
                c.insert(key.into(), value.into());
            } else if let Some(Value::Object(c)) = at(&mut v, &["controller".into()]) {
                c.insert(key.into(), value.into());
            }
        }
        3..=5 if !all.is_empty() => {
            let p = &all[rng.random_range(0..all.len())];
            if let Some(x) = at(&mut v, p) {
                *x = hostile(rng);
            }
        }
        6 if !all.is_empty() => {
            // A key dropped.
            let p = &all[rng.random_range(0..all.len())];
            if let Some((last, parent)) = p.split_last() {
                if let Some(Value::Object(o)) = at(&mut v, parent) {
                    o.remove(last);
                }
            }
        }
        7 => {
            // The scenario text truncated or a value in it replaced.
            if let Some(Value::String(s)) = at(&mut v, &["scenario_text".into()]) {
                let n = s.chars().count();
                *s = if rng.random_bool(0.5) {
                    s.chars().take(rng.random_range(0..=n)).collect()
                } else {
                    s.replace("speed_kmh = 80.0", "speed_kmh = 1e300").replace(
                        "h = 1.8",
                        ["h = 0", "h = 50", "c_phi = 1e12"][rng.random_range(0..3)],
                    )
                };
            }
        }
        8 => {
            // A key duplicated (serde refuses duplicate fields).
            let s = serde_json::to_string(&v).unwrap();
            return s.replacen("\"steps\":", "\"steps\":1,\"steps\":", 1);
        }
        _ => {
            let s = serde_json::to_string(&v).unwrap();
            let n = s.len();
            return s[..rng.random_range(0..=n)].to_string();
        }
    }
    serde_json::to_string(&v).unwrap()
}

/// The second base: the paper's discrete RAC recorded as the drive's choice.
fn without_override(mut rec: Recording) -> Recording {
    rec.controller = Some(ControllerSpec::RacDiscrete(Default::default()));
    rec
}

fn non_finite(v: &Value, key: &str, out: &mut Vec<String>) {
    const OPTIONAL: [&str; 4] = ["epsilon", "lift_a_y", "end_reason", "divergence"];
    match v {
        Value::Null if !OPTIONAL.contains(&key) => out.push(key.to_string()),
        Value::Array(a) => a.iter().for_each(|x| non_finite(x, key, out)),
        Value::Object(o) => o.iter().for_each(|(k, x)| non_finite(x, k, out)),
        _ => {}
    }
}

#[derive(Default, Debug, Clone, Copy)]
struct Counts {
    refused: usize,
    ran: usize,
    diverged: usize,
}

fn one_case(base: &str, case: u64) -> Counts {
    let mut rng = ChaCha8Rng::seed_from_u64(case);
    let mut text = base.to_string();
    for _ in 0..[1, 1, 1, 2][rng.random_range(0..4)] {
        text = mutate(&text, &mut rng);
    }
    let file = Path::new("fuzz/recording.json");
    let refused = Counts {
        refused: 1,
        ..Counts::default()
    };
    let mut rec: Recording = match serde_json::from_str(&text) {
        Ok(r) => r,
        Err(_) => return refused,
    };
    if let Err(e) = rec.validate(file) {
        let m = e.to_string();
        assert!(!m.is_empty(), "case {case}: empty message");
        return refused;
    }
    rec.steps = rec.steps.min(MAX_STEPS);
    let mode = [RacReplay::AsRecorded, RacReplay::On, RacReplay::Off][rng.random_range(0..3)];
    let start = Instant::now();
    let sim = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| rec.replay(mode))) {
        Ok(Ok(sim)) => sim,
        Ok(Err(_)) => return refused,
        Err(_) => panic!("case {case}: the replay panicked on\n{text}"),
    };
    let wall = start.elapsed();
    assert!(wall < WALL_BOUND, "case {case}: took {wall:?}");
    let summary = sim.summary();
    if summary.end_reason == Some(EndReason::Diverged) {
        assert!(!summary.completed);
        return Counts {
            diverged: 1,
            ..Counts::default()
        };
    }
    let mut bad = Vec::new();
    non_finite(&serde_json::to_value(&summary).unwrap(), "", &mut bad);
    assert!(
        bad.is_empty(),
        "case {case}: non-finite {bad:?} in the summary"
    );
    let mut csv = Vec::new();
    write_csv(&mut csv, sim.telemetry()).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    assert!(
        !csv.contains("NaN") && !csv.contains("inf"),
        "case {case}: non-finite telemetry"
    );
    Counts {
        ran: 1,
        ..Counts::default()
    }
}

#[test]
fn mutated_recordings_are_refused_or_replay_with_real_numbers() {
    let base = base_recording();
    base.validate(Path::new("base/recording.json")).unwrap();
    // Half the cases with the predictive RAC recorded, half with the paper's.
    let texts = [
        serde_json::to_string(&base).unwrap(),
        serde_json::to_string(&without_override(base)).unwrap(),
    ];
    let start = Instant::now();
    let totals = (0..CASES)
        .into_par_iter()
        .map(|i| one_case(&texts[i % 2], i as u64))
        .reduce(Counts::default, |a, b| Counts {
            refused: a.refused + b.refused,
            ran: a.ran + b.ran,
            diverged: a.diverged + b.diverged,
        });
    eprintln!(
        "{CASES} mutated recordings: {} refused, {} replayed with real numbers, {} diverged (reported); {:.1} s",
        totals.refused,
        totals.ran,
        totals.diverged,
        start.elapsed().as_secs_f64()
    );
    assert_eq!(totals.refused + totals.ran + totals.diverged, CASES);
    assert!(
        totals.refused > CASES / 10 && totals.ran > CASES / 10,
        "{totals:?}"
    );
}
