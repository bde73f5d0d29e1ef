//! Property test of every file rollsim reads back from an output folder
//! (issue 20): `sweep.json` + `sweep.csv` (a resumed or merged sweep),
//! `campaign.json` (a merged campaign), `shard.json` and `summary.json`
//! (`rollsim run --from-summary`). Real files are written by the core, then
//! edited the way a hostile user or a broken disk would (numbers replaced
//! by NaN, ∞, negative, huge or impossible values and words, lines
//! deleted, duplicated or cut, bytes flipped). Each edited file is either
//! refused with an error naming the file, or read back into figures a run
//! can give: every number finite, every figure of `sim::FIGURE_RANGES` in
//! range, every cell and drive one of the sweep's or campaign's, no row
//! twice. No panic. Seeded (ChaCha8); the case number is in every failure.
use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rollsim_core::control::{ControllerKind, ControllerSpec};
use rollsim_core::experiments::adversarial::{
    read_campaign, run_campaign, CampaignConfig, CampaignController, CampaignRequest, SuiteConfig,
};
use rollsim_core::experiments::progress::Silent;
use rollsim_core::experiments::run_folder::{self, Provenance, SummaryFile};
use rollsim_core::experiments::shard::{read_shard, Shard};
use rollsim_core::experiments::sweep::{csv_split, read_rows, run_sweep, SweepRequest, SweepSpec};
use rollsim_core::scenario::Scenario;
use rollsim_core::sim::check_figure;

/// Edited files per kind (5 kinds: 20 000 cases).
const CASES_PER_FILE: usize = 4_000;

/// What replaces a number.
const HOSTILE: [&str; 18] = [
    "NaN", "nan", "inf", "-inf", "1e309", "-1", "-0.5", "7.5", "99", "1e300", "0", "banana",
    "\"x\"", "", "null", "true", "[]", "{}",
];

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollsim-fuzz-back-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A scenario of a few tenths of a second (the sweep's cells are cheap).
fn short_scenario(dir: &Path) -> PathBuf {
    let path = dir.join("short.toml");
    std::fs::write(
        &path,
        "name = \"short\"\n[vehicle]\npreset = \"truck-high-cg\"\n[initial]\nspeed_kmh = 80.0\n\
         [driver]\nkind = \"j-turn\"\namplitude_deg = 200.0\nstart = 0.0\n[end]\nt_max = 0.4\n",
    )
    .unwrap();
    path
}

/// One hostile edit of `text`.
fn edit(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    if lines.is_empty() {
        return String::new();
    }
    let i = rng.random_range(0..lines.len());
    match rng.random_range(0..10) {
        // Replace one number (a run of digits, '.', '-', 'e') with a hostile value.
        0..=4 => {
            let line = &lines[i];
            let starts: Vec<usize> = line
                .char_indices()
                .filter(|&(k, c)| {
                    c.is_ascii_digit()
                        && (k == 0 || !line.as_bytes()[k - 1].is_ascii_alphanumeric())
                })
                .map(|(k, _)| k)
                .collect();
            if let Some(&s) = starts.get(rng.random_range(0..starts.len().max(1))) {
                let e = line[s..]
                    .find(|c: char| !(c.is_ascii_digit() || ".eE-+".contains(c)))
                    .map_or(line.len(), |n| s + n);
                let v = HOSTILE[rng.random_range(0..HOSTILE.len())];
                lines[i] = format!("{}{v}{}", &line[..s], &line[e..]);
            }
        }
        5 => {
            lines.remove(i);
        }
        6 => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        7 => {
            let l = &lines[i];
            let cut = rng.random_range(0..=l.len());
            let cut = (0..=cut)
                .rev()
                .find(|&k| l.is_char_boundary(k))
                .unwrap_or(0);
            lines[i] = l[..cut].to_string();
        }
        8 => {
            // Swap two lines.
            let j = rng.random_range(0..lines.len());
            lines.swap(i, j);
        }
        _ => {
            // Flip one ASCII byte to another printable one.
            let mut b = lines[i].clone().into_bytes();
            if !b.is_empty() {
                let k = rng.random_range(0..b.len());
                if b[k].is_ascii() {
                    b[k] = rng.random_range(b' '..=b'~');
                }
            }
            lines[i] = String::from_utf8(b).unwrap_or_default();
        }
    }
    let mut out = lines.join("\n");
    if text.ends_with('\n') {
        out.push('\n');
    }
    out
}

/// Every number of a row read back is finite and its figures possible.
fn check_rows_read(spec: &SweepSpec, rows: &[rollsim_core::experiments::sweep::Row], case: usize) {
    let mut seen = std::collections::HashSet::new();
    for r in rows {
        assert!(r.cell < spec.cells, "case {case}: cell {}", r.cell);
        assert!(spec.controller_index(r.controller).is_some(), "case {case}");
        assert!(
            seen.insert((r.cell, r.controller)),
            "case {case}: a row twice"
        );
        let fields = csv_split(&r.line).expect("a row read back splits");
        for (name, v) in spec.columns.iter().zip(&fields) {
            if let Ok(x) = v.parse::<f64>() {
                assert!(x.is_finite(), "case {case}: {name} = {v}");
                if name != "cell" && !spec.axes.iter().any(|a| &a.key == name) {
                    check_figure(name, x).unwrap_or_else(|e| panic!("case {case}: {e}"));
                }
            }
        }
        for (i, want) in spec.cell_values(r.cell).iter().enumerate() {
            assert_eq!(
                &fields[2 + i],
                want,
                "case {case}: a swept value relabelled"
            );
        }
        if let Some(m) = r.outcome.max_abs_r {
            assert!((0.0..=1.0).contains(&m), "case {case}: max |R| {m}");
        }
    }
}

#[test]
fn every_file_read_back_is_refused_or_real() {
    let dir = temp("src");
    let scenario = short_scenario(&dir);
    // A sweep: 2 × 2 cells, two controllers.
    let sweep_dir = dir.join("sweep");
    let req = SweepRequest {
        scenario: scenario.clone(),
        axes: vec![
            "initial.speed_kmh=60,90".parse().unwrap(),
            "vehicle.h=1.2,1.6".parse().unwrap(),
        ],
        controllers: vec![ControllerKind::None, ControllerKind::RacDiscrete],
        jobs: Some(1),
        shard: Some(Shard { k: 1, n: 2 }),
        ..SweepRequest::default()
    };
    run_sweep(&req, &sweep_dir, &Silent).unwrap();
    let sweep_json = std::fs::read_to_string(sweep_dir.join("sweep.json")).unwrap();
    let sweep_csv = std::fs::read_to_string(sweep_dir.join("sweep.csv")).unwrap();
    let shard_json = std::fs::read_to_string(sweep_dir.join("shard.json")).unwrap();
    // A campaign of 3 short drives.
    let camp_dir = dir.join("campaign");
    let suite = SuiteConfig {
        duration: 0.5,
        ..SuiteConfig::default()
    };
    let config = CampaignConfig {
        rollsim: "fuzz".into(),
        seed: suite.seed,
        drives: 3,
        error_box: suite.error_box,
        duration: suite.duration,
        dt: suite.dt,
        delay_samples: suite.delay_samples,
        speed_kmh: suite.speed_kmh,
        controllers: [
            ControllerSpec::None,
            ControllerSpec::with_epsilon(ControllerKind::RacDiscrete, 0.1),
        ]
        .iter()
        .map(CampaignController::of)
        .collect(),
        truck: None,
        brakes: Default::default(),
    };
    run_campaign(
        &CampaignRequest {
            config,
            shard: None,
            out: Some(camp_dir.clone()),
            jobs: Some(1),
        },
        &Silent,
    )
    .unwrap();
    let campaign_json = std::fs::read_to_string(camp_dir.join("campaign.json")).unwrap();
    // A run folder.
    let run_dir = dir.join("run");
    let sc = Scenario::load(&scenario).unwrap();
    let mut sim = sc.build().unwrap();
    sim.run_to_end();
    let file = SummaryFile::new(&sim.summary(), Provenance::of(&sc, Vec::new()).unwrap()).unwrap();
    run_folder::write(&run_dir, sim.telemetry(), sim.course(), &file).unwrap();
    let summary_json = std::fs::read_to_string(run_dir.join("summary.json")).unwrap();

    // The real files read back.
    let spec = SweepSpec::read(&sweep_dir).unwrap();
    let rows = read_rows(&sweep_dir.join("sweep.csv"), &spec).unwrap();
    assert_eq!(rows.len(), 4, "shard 1/2 of 4 cells × 2 controllers");
    check_rows_read(&spec, &rows, usize::MAX);
    assert!(read_campaign(&camp_dir).is_ok());

    let kinds = [
        "sweep.json",
        "sweep.csv",
        "campaign.json",
        "shard.json",
        "summary.json",
    ];
    let originals = [
        &sweep_json,
        &sweep_csv,
        &campaign_json,
        &shard_json,
        &summary_json,
    ];
    let outcomes: Vec<(usize, bool)> = (0..kinds.len() * CASES_PER_FILE)
        .into_par_iter()
        .map(|case| {
            let which = case % kinds.len();
            let mut rng = ChaCha8Rng::seed_from_u64(case as u64);
            let mut text = originals[which].to_string();
            for _ in 0..rng.random_range(1..=3) {
                text = edit(&text, &mut rng);
            }
            let work = temp(&format!("c{case}"));
            let write = |name: &str, t: &str| std::fs::write(work.join(name), t).unwrap();
            let read_ok = match kinds[which] {
                "sweep.json" | "sweep.csv" => {
                    let (j, c) = if which == 0 {
                        (text.as_str(), sweep_csv.as_str())
                    } else {
                        (sweep_json.as_str(), text.as_str())
                    };
                    write("sweep.json", j);
                    write("sweep.csv", c);
                    match SweepSpec::read(&work) {
                        Err(e) => {
                            assert!(e.to_string().contains("sweep.json"), "case {case}: {e}");
                            false
                        }
                        Ok(s) => match read_rows(&work.join("sweep.csv"), &s) {
                            Ok(rows) if s == spec => {
                                check_rows_read(&s, &rows, case);
                                true
                            }
                            // An edited definition that is still consistent (the
                            // runner refuses it as another sweep: `SweepSpec`
                            // compared); its rows read against it still check.
                            Ok(rows) => {
                                let product: usize =
                                    s.axes.iter().map(|a| a.values.len()).product();
                                assert_eq!(s.cells, product, "case {case}");
                                assert_eq!(s.runs, s.cells * s.controllers.len(), "case {case}");
                                check_rows_read(&s, &rows, case);
                                true
                            }
                            Err(e) => {
                                assert!(e.to_string().contains("sweep"), "case {case}: {e}");
                                false
                            }
                        },
                    }
                }
                "campaign.json" => {
                    write("campaign.json", &text);
                    match read_campaign(&work) {
                        Ok(c) => {
                            for d in &c.drives {
                                assert!(d.index < c.config.drives, "case {case}");
                                for r in &d.runs {
                                    for (name, v) in [
                                        ("max_abs_r", r.max_abs_r),
                                        ("override_fraction", r.override_fraction),
                                        ("min_margin", r.min_margin),
                                        ("rms_override_deg", r.rms_override_deg),
                                    ] {
                                        check_figure(name, v)
                                            .unwrap_or_else(|e| panic!("case {case}: {e}"));
                                    }
                                }
                            }
                            true
                        }
                        Err(e) => {
                            assert!(e.to_string().contains("campaign.json"), "case {case}: {e}");
                            false
                        }
                    }
                }
                "shard.json" => {
                    write("shard.json", &text);
                    match read_shard(&work) {
                        Ok(Some(s)) => {
                            assert!(s.k >= 1 && s.k <= s.n, "case {case}: shard {s}");
                            true
                        }
                        Ok(None) => panic!("case {case}: the file is there"),
                        Err(e) => {
                            assert!(e.to_string().contains("shard.json"), "case {case}: {e}");
                            false
                        }
                    }
                }
                _ => {
                    write("summary.json", &text);
                    let path = work.join("summary.json");
                    match SummaryFile::read(&path) {
                        Ok(f) => {
                            // A rerun needs its scenario: either it loads
                            // (validated like a file) or it is refused.
                            f.provenance.scenario(&path).is_ok()
                        }
                        Err(e) => {
                            assert!(e.to_string().contains("summary.json"), "case {case}: {e}");
                            false
                        }
                    }
                }
            };
            let _ = std::fs::remove_dir_all(&work);
            (which, read_ok)
        })
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    for (k, name) in kinds.iter().enumerate() {
        let ok = outcomes.iter().filter(|o| o.0 == k && o.1).count();
        eprintln!("{name}: {CASES_PER_FILE} edited, {ok} read back, the rest refused");
        // Both outcomes happen: the edits are neither all harmless nor all fatal.
        assert!(ok > 0 && ok < CASES_PER_FILE, "{name}: {ok} read back");
    }
}
