//! Property test: hostile mutations of every shipped scenario (values to 0,
//! negative, ±1e300, NaN, ∞, huge counts; keys dropped, duplicated or added;
//! truncation) are either refused with a message or run for up to 2
//! simulated seconds without a panic, within a wall-time bound, and end
//! either with real (finite) numbers in the summary and the telemetry or
//! with `end_reason = "diverged"`. Seeded (ChaCha8), so every failure
//! reproduces; the case number is in the panic message.
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rollsim_core::scenario::Scenario;
use rollsim_core::sim::{write_csv, EndReason};

mod common;

/// Mutated inputs in this test (the recording test in the binary adds its own).
const CASES: usize = 16_000;
/// Simulated seconds of each accepted input.
const SIM_SECONDS: f64 = 2.0;
/// Wall-clock bound of one accepted input (build + run) in the dev profile.
const WALL_BOUND: Duration = Duration::from_secs(20);

/// Values a mutation writes in place of a value.
const VALUES: [&str; 22] = [
    "0",
    "0.0",
    "-1",
    "-5.0",
    "-3",
    "5",
    "1e300",
    "-1e300",
    "nan",
    "inf",
    "-inf",
    "4294967295",
    "1000000",
    "1e9",
    "1e-9",
    "1e12",
    "\"\"",
    "\"bogus\"",
    "true",
    "[]",
    "[[0.0, 1e6]]",
    "2.0",
];

/// Keys a mutation adds (section, key), to reach fields the files leave out.
const KEYS: [(&str, &str); 42] = [
    ("vehicle", "c_phi"),
    ("vehicle", "d_phi"),
    ("vehicle", "h"),
    ("vehicle", "m2"),
    ("vehicle", "j_x"),
    ("vehicle", "c_alpha_f"),
    ("vehicle", "steering_ratio"),
    ("vehicle", "actuator_fa_hz"),
    ("vehicle", "max_drive_force"),
    ("vehicle", "mu0"),
    ("vehicle", "preset"),
    ("road", "length"),
    ("road", "lanes"),
    ("road", "lane_width"),
    ("pylons", "layout"),
    ("pylons", "groups"),
    ("pylons", "cones_per_group"),
    ("initial", "x"),
    ("initial", "y"),
    ("initial", "speed_kmh"),
    ("driver", "kind"),
    ("driver", "max_angle_deg"),
    ("driver", "amplitude_deg"),
    ("driver", "scalar"),
    ("driver", "points"),
    ("controller", "epsilon"),
    ("controller", "horizon"),
    ("controller", "prediction_step"),
    ("controller", "sample_period"),
    ("sim", "dt"),
    ("sim", "telemetry_every"),
    ("sim", "controller_delay_samples"),
    ("end", "x_end"),
    ("end", "t_max"),
    ("load", "preset"),
    ("load", "payload_kg"),
    ("load", "payload_h"),
    ("sensors", "kind"),
    ("sensors", "seed"),
    ("sensors", "rate_hz"),
    ("sensors", "delay_s"),
    ("sensors", "accel_noise_mg"),
];

/// One random mutation of `text`.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let value_lines: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].contains('=') && !lines[i].trim_start().starts_with('#'))
        .collect();
    let pick = |rng: &mut ChaCha8Rng| VALUES[rng.random_range(0..VALUES.len())].to_string();
    match rng.random_range(0..12) {
        // A value replaced (most mutations).
        0..=3 if !value_lines.is_empty() => {
            let i = value_lines[rng.random_range(0..value_lines.len())];
            let key = lines[i].split('=').next().unwrap_or("").trim();
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            out[i] = format!("{key} = {}", pick(rng));
            out.join("\n")
        }
        // A number scaled by 0.3..3 (mostly still valid: reaches the runs).
        4..=5 if !value_lines.is_empty() => {
            let i = value_lines[rng.random_range(0..value_lines.len())];
            let (key, value) = lines[i].split_once('=').unwrap_or(("", ""));
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            if let Ok(x) = value.trim().parse::<f64>() {
                let f: f64 = rng.random_range(0.3..3.0);
                out[i] = format!("{} = {:?}", key.trim(), x * f);
            }
            out.join("\n")
        }
        // A key added to its section (appended as a new section header if missing).
        6..=8 => {
            let (section, key) = KEYS[rng.random_range(0..KEYS.len())];
            let value = match key {
                "kind" if section == "sensors" => {
                    ["\"imu\"", "\"ideal\"", "\"gps\""][rng.random_range(0..3)].to_string()
                }
                "kind" => [
                    "\"profile\"",
                    "\"robot\"",
                    "\"rac-predictive\"",
                    "\"fishhook\"",
                ][rng.random_range(0..4)]
                .to_string(),
                "layout" => ["\"alternating\"", "\"points\"", "\"iso3888-2\"", "\"x\""]
                    [rng.random_range(0..4)]
                .to_string(),
                "preset" if section == "load" => {
                    ["\"laden\"", "\"top-heavy\"", "\"empty\"", "\"full\""][rng.random_range(0..4)]
                        .to_string()
                }
                _ if rng.random_bool(0.5) => pick(rng),
                _ => ["0.5", "2.0", "10.0", "1.0", "0.002", "100.0", "3"][rng.random_range(0..7)]
                    .to_string(),
            };
            let header = format!("[{section}]");
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            match out.iter().position(|l| l.trim() == header) {
                Some(h) => out.insert(h + 1, format!("{key} = {value}")),
                None => {
                    out.push(header);
                    out.push(format!("{key} = {value}"));
                }
            }
            out.join("\n")
        }
        // A line dropped.
        9 if !lines.is_empty() => {
            let i = rng.random_range(0..lines.len());
            let mut out = lines.clone();
            out.remove(i);
            out.join("\n")
        }
        // A line duplicated.
        10 if !lines.is_empty() => {
            let i = rng.random_range(0..lines.len());
            let mut out = lines.clone();
            out.insert(i, lines[i]);
            out.join("\n")
        }
        // Truncated at a random character.
        _ => {
            let n = text.chars().count();
            text.chars().take(rng.random_range(0..=n)).collect()
        }
    }
}

/// Fields of `summary.json` that may be `null` (optional); any other
/// `null` is a NaN or ∞ that serde_json wrote as null.
const OPTIONAL: [&str; 4] = ["epsilon", "lift_a_y", "end_reason", "divergence"];

fn nulls(v: &serde_json::Value, key: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Null if !OPTIONAL.contains(&key) => out.push(key.to_string()),
        serde_json::Value::Number(n) if !n.as_f64().is_some_and(f64::is_finite) => {
            out.push(key.to_string())
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| nulls(x, key, out)),
        serde_json::Value::Object(o) => o.iter().for_each(|(k, x)| nulls(x, k, out)),
        _ => {}
    }
}

#[derive(Default, Debug, Clone, Copy)]
struct Counts {
    refused: usize,
    ran: usize,
    diverged: usize,
}

/// Mutates `base` (anchored at `path`) once with case seed `case` and checks the outcome.
fn one_case(base: &str, path: &Path, case: u64) -> Counts {
    let mut rng = ChaCha8Rng::seed_from_u64(case);
    let mut text = base.to_string();
    let n = [1, 1, 1, 2, 2, 3][rng.random_range(0..6)];
    for _ in 0..n {
        text = mutate(&text, &mut rng);
    }
    let mut counts = Counts::default();
    let sc = std::panic::catch_unwind(|| Scenario::from_str(&text, path));
    let mut sc = match sc {
        Ok(Ok(sc)) => sc,
        Ok(Err(e)) => {
            let m = e.to_string();
            assert!(
                m.starts_with(&path.display().to_string()) && m.len() > path.as_os_str().len() + 4,
                "case {case}: message `{m}` does not name the file"
            );
            counts.refused = 1;
            return counts;
        }
        Err(_) => panic!("case {case}: loading panicked on\n{text}"),
    };
    sc = sc
        .edit(|f| f.end.t_max = sc.file().end.t_max.min(SIM_SECONDS))
        .unwrap();
    let start = Instant::now();
    let run = std::panic::catch_unwind(|| {
        let mut sim = match sc.build() {
            Ok(s) => s,
            Err(_) => return None,
        };
        sim.run_to_end();
        Some(sim)
    });
    if std::env::var("ROLLSIM_FUZZ_TIMES").is_ok() {
        let w = start.elapsed().as_secs_f64();
        eprintln!("case {case}: {w:.3} s");
        if w > 0.5 {
            eprintln!("slow case {case}:\n{text}");
        }
    }
    let sim = match run {
        Ok(Some(sim)) => sim,
        Ok(None) => {
            counts.refused = 1;
            return counts;
        }
        Err(_) => panic!("case {case}: the run panicked on\n{text}"),
    };
    let wall = start.elapsed();
    assert!(
        wall < WALL_BOUND,
        "case {case}: took {wall:?} (bound {WALL_BOUND:?}) on\n{text}"
    );
    let summary = sim.summary();
    if summary.end_reason == Some(EndReason::Diverged) {
        assert!(!summary.completed, "case {case}: diverged but completed");
        let d = summary.divergence.as_ref().expect("a divergence message");
        assert!(
            d.message.contains("diverged at step"),
            "case {case}: {}",
            d.message
        );
        counts.diverged = 1;
        return counts;
    }
    let mut bad = Vec::new();
    nulls(&serde_json::to_value(&summary).unwrap(), "", &mut bad);
    assert!(
        bad.is_empty(),
        "case {case}: non-finite {bad:?} in the summary of\n{text}"
    );
    let mut csv = Vec::new();
    write_csv(&mut csv, sim.telemetry()).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    assert!(
        !csv.contains("NaN") && !csv.contains("inf"),
        "case {case}: non-finite telemetry of\n{text}"
    );
    counts.ran = 1;
    counts
}

#[test]
fn mutated_scenarios_are_refused_or_give_real_numbers() {
    let dir = common::scenarios_dir();
    let mut bases: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| (std::fs::read_to_string(&p).unwrap(), p))
        .collect();
    bases.sort_by(|a, b| a.1.cmp(&b.1));
    assert!(bases.len() >= 8, "the shipped scenarios");
    // A profile driver, which no shipped scenario uses.
    bases.push((
        "[vehicle]\npreset = \"truck\"\n[driver]\nkind = \"profile\"\npoints = [[0.0, 0.0], [0.5, 90.0], [1.0, -90.0]]\n[end]\nt_max = 2.0\n".into(),
        dir.join("profile_inline.toml"),
    ));
    // ROLLSIM_FUZZ_CASES=N runs fewer (or more) cases, e.g. to time them.
    let cases: usize = std::env::var("ROLLSIM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES);
    let start = Instant::now();
    let totals = (0..cases)
        .into_par_iter()
        .map(|i| {
            let (text, path) = &bases[i % bases.len()];
            one_case(text, path, i as u64)
        })
        .reduce(Counts::default, |a, b| Counts {
            refused: a.refused + b.refused,
            ran: a.ran + b.ran,
            diverged: a.diverged + b.diverged,
        });
    eprintln!(
        "{cases} mutated scenarios: {} refused, {} ran with real numbers, {} diverged (reported); {:.1} s",
        totals.refused,
        totals.ran,
        totals.diverged,
        start.elapsed().as_secs_f64()
    );
    assert_eq!(totals.refused + totals.ran + totals.diverged, cases);
    // The mutations must exercise both sides.
    assert!(
        totals.refused > cases / 10 && totals.ran > cases / 10,
        "{totals:?}"
    );
}
