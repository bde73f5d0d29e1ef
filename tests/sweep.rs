//! `rollsim sweep` from the outside: the 40-cell speed × h grid on the
//! paper's pylon course, its rows against `rollsim run`, resume, and errors.
use std::path::{Path, PathBuf};
#[path = "common/cli.rs"]
mod cli;
use cli::ok;
use cli::rollsim;

fn tmp(name: &str) -> PathBuf {
    cli::tmp("sweep", name)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The 40-cell grid: 10 speeds × 4 CG heights.
const GRID: [&str; 4] = [
    "--set",
    "initial.speed_kmh=60:96:4",
    "--set",
    "vehicle.h=1.2:1.8:0.2",
];

fn sweep(out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["sweep", "scenarios/pylon_course.toml"];
    args.extend(GRID);
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend(extra);
    ok(&rollsim(&args))
}

/// Rows of a sweep.csv as column name → value maps.
fn rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn a_40_cell_sweep_lifts_at_high_speed_and_high_cg_and_writes_every_cell() {
    let out = tmp("grid");
    let said = sweep(&out, &["--controller", "none,rac-discrete"]);
    assert!(said.contains("40 cell(s) × 2 controller(s)"), "{said}");
    let text = read(&out.join("sweep.csv"));
    let rows = rows(&text);
    assert_eq!(rows.len(), 80, "every cell with both controllers");
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["cell"], (i / 2).to_string(), "cell-major order");
        assert_eq!(r["controller"], ["none", "rac-discrete"][i % 2]);
    }
    let at = |v: &str, h: &str, c: &str| {
        rows.iter()
            .find(|r| r["initial.speed_kmh"] == v && r["vehicle.h"] == h && r["controller"] == c)
            .unwrap_or_else(|| panic!("no row {v} {h} {c}"))
    };
    // Without a controller: upright at 60 km/h, lifts (and rolls) at 96 km/h × 1.8 m.
    assert_eq!(at("60", "1.2", "none")["wheel_lift"], "false");
    assert_eq!(at("60", "1.8", "none")["wheel_lift"], "false");
    assert_eq!(at("96", "1.8", "none")["wheel_lift"], "true");
    assert_eq!(at("96", "1.8", "none")["rolled_over"], "true");
    let lifts = |c: &str| {
        rows.iter()
            .filter(|r| r["controller"] == c && r["wheel_lift"] == "true")
            .count()
    };
    assert!(lifts("none") >= 6, "{} lifts", lifts("none"));
    // The RAC keeps the slow, low cells untouched and lifts less.
    assert_eq!(at("60", "1.2", "rac-discrete")["override_fraction"], "0.0");
    assert!(lifts("rac-discrete") < lifts("none"));
    for f in [
        "heatmap_max_abs_r_none",
        "heatmap_outcome_none",
        "heatmap_max_abs_r_rac-discrete",
        "heatmap_outcome_rac-discrete",
        "heatmap_override_fraction_rac-discrete",
    ] {
        for ext in ["png", "svg"] {
            let p = out.join(format!("{f}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(len > 2000, "{}: {len} bytes", p.display());
        }
    }
    assert!(!out.join("heatmap_override_fraction_none.png").exists());
    let png = image::open(out.join("heatmap_outcome_none.png")).unwrap();
    assert!(png.width() >= 640 && png.height() >= 420);
    let spec: serde_json::Value = serde_json::from_str(&read(&out.join("sweep.json"))).unwrap();
    assert_eq!(spec["cells"], 40);
    assert_eq!(spec["runs"], 80);
    assert_eq!(spec["dt"], 0.001);
    assert_eq!(spec["axes"][1]["values"][3], "1.8");
    std::fs::remove_dir_all(&out).ok();
}

/// A cell's row holds exactly what `rollsim run` with its `--set`s writes.
#[test]
fn a_row_is_the_run_with_its_overrides() {
    let out = tmp("row");
    let o = rollsim(&[
        "sweep",
        "scenarios/pylon_course.toml",
        "--set",
        "initial.speed_kmh=88,92",
        "--set",
        "vehicle.h=1.6",
        "--controller",
        "rac-discrete",
        "--epsilon",
        "0.2",
        "--out",
        out.to_str().unwrap(),
    ]);
    ok(&o);
    let text = read(&out.join("sweep.csv"));
    let rows = rows(&text);
    assert_eq!(rows.len(), 2);
    let run_dir = out.join("run");
    let json = ok(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        "initial.speed_kmh=92",
        "--set",
        "vehicle.h=1.6",
        "--controller",
        "rac-discrete",
        "--epsilon",
        "0.2",
        "--quiet",
        "--out",
        run_dir.to_str().unwrap(),
    ]));
    let s: serde_json::Value = serde_json::from_str(&json).unwrap();
    let r = &rows[1];
    assert_eq!(r["initial.speed_kmh"], "92");
    for key in [
        "max_abs_r",
        "min_margin",
        "override_fraction",
        "rms_override_deg",
        "max_abs_phi",
        "sim_time_s",
        "steps",
        "wheel_lift",
        "epsilon",
    ] {
        assert_eq!(r[key], s[key].to_string(), "{key}");
    }
    assert_eq!(
        r["controller_stats.samples"],
        s["controller_stats"]["samples"].to_string()
    );
    assert!(s["override_fraction"].as_f64().unwrap() > 0.0);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn an_interrupted_sweep_resumes_and_skips_the_cells_it_has() {
    let full = tmp("resume-full");
    sweep(&full, &[]);
    let want = read(&full.join("sweep.csv"));
    // Interrupted: 15 rows in a shuffled order and half of the 16th.
    let part = tmp("resume-part");
    std::fs::create_dir_all(&part).unwrap();
    std::fs::copy(full.join("sweep.json"), part.join("sweep.json")).unwrap();
    let lines: Vec<&str> = want.lines().collect();
    let mut kept: Vec<&str> = lines[1..16].to_vec();
    kept.reverse();
    let mut text = format!("{}\n{}\n", lines[0], kept.join("\n"));
    text.push_str(&lines[16][..lines[16].len() / 2]);
    std::fs::write(part.join("sweep.csv"), text).unwrap();
    let said = sweep(&part, &["--jobs", "1"]);
    assert!(
        said.contains("ran 25 run(s)") && said.contains("(15 already in sweep.csv, skipped)"),
        "{said}"
    );
    assert_eq!(
        read(&part.join("sweep.csv")),
        want,
        "the same file as one run"
    );
    for f in ["heatmap_max_abs_r_none.png", "heatmap_outcome_none.svg"] {
        assert_eq!(
            std::fs::read(part.join(f)).unwrap(),
            std::fs::read(full.join(f)).unwrap(),
            "{f}"
        );
    }
    // Complete: nothing to run.
    let said = sweep(&part, &[]);
    assert!(said.contains("ran 0 run(s)"), "{said}");
    assert_eq!(read(&part.join("sweep.csv")), want);
    for d in [full, part] {
        std::fs::remove_dir_all(&d).ok();
    }
}

#[test]
fn sweep_errors_name_the_key() {
    let out = tmp("errors");
    let o = out.to_str().unwrap();
    for (args, want) in [
        (
            vec!["--set", "vehicle.h=1:2:0"],
            "`vehicle.h`: `1:2:0`: STEP must be non-zero",
        ),
        (
            vec!["--set", "vehicle.h=1.5,-1"],
            "`vehicle.h`: -1 is not allowed: must be > 0 (from --set vehicle.h=-1)",
        ),
        (vec!["--set", "vehicle.hh=1,2"], "vehicle.hh"),
        (
            vec!["--set", "vehicle.h=1,2", "--set", "vehicle.h=3"],
            "--set vehicle.h: the key is swept twice",
        ),
        (
            vec!["--set", "vehicle.h=1.5", "--controller", "rac-magic"],
            "invalid value 'rac-magic' for '--controller",
        ),
        (vec!["--set", "vehicle.h=1.5", "--jobs", "0"], "--jobs 0"),
        (
            vec!["--set", "controller.kind=none,rac-discrete"],
            "sweep controllers with --controller a,b,c",
        ),
        (vec!["--set", "vehicle.h=1.5"], ""), // succeeds, and then:
        (
            vec!["--set", "vehicle.h=1.6"],
            "sweep.json: another sweep was run here",
        ),
        (
            vec!["--set", "vehicle.h=1.5", "--shard", "1/2"],
            "holds the whole sweep, not shard 1/2: use another --out",
        ),
        (
            vec!["--set", "vehicle.h=1.5", "--shard", "3/2"],
            "K/N with 1 ≤ K ≤ N",
        ),
    ] {
        let mut a = vec!["sweep", "scenarios/pylon_course.toml", "--out", o];
        a.extend(args.iter().copied());
        let r = rollsim(&a);
        let e = String::from_utf8_lossy(&r.stderr);
        if want.is_empty() {
            ok(&r);
            continue;
        }
        assert!(!r.status.success(), "{args:?} succeeded");
        assert!(e.contains(want), "{args:?}: {e}");
    }
    std::fs::remove_dir_all(&out).ok();
}

/// Without `--controller` each cell runs the scenario's controller after its
/// `--set`s, so the controller's own keys can be swept.
#[test]
fn the_scenarios_controller_keys_can_be_swept() {
    let out = tmp("epsilon");
    let said = ok(&rollsim(&[
        "sweep",
        "scenarios/pylon_course_rac_discrete.toml",
        "--set",
        "controller.epsilon=0.05,0.3",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(said.contains("2 cell(s) × 1 controller(s)"), "{said}");
    let rows = rows(&read(&out.join("sweep.csv")));
    assert_eq!(rows[0]["controller"], "rac-discrete");
    assert_eq!(rows[0]["epsilon"], "0.05");
    assert_eq!(rows[1]["epsilon"], "0.3");
    assert_ne!(rows[0]["override_fraction"], rows[1]["override_fraction"]);
    std::fs::remove_dir_all(&out).ok();
}
