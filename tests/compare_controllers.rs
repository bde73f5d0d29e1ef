//! `rollsim compare-controllers` from the outside: the table, the CSV and
//! the figure for a short J-turn, and a bad controller name.
use std::path::PathBuf;
#[path = "common/cli.rs"]
mod cli;
use cli::rollsim;

fn tmp(name: &str) -> PathBuf {
    cli::tmp("compare-controllers", name)
}

#[test]
fn table_csv_and_figure_for_a_short_j_turn() {
    let out = tmp("j-turn");
    let o = rollsim(&[
        "compare-controllers",
        "scenarios/j_turn.toml",
        "--set",
        "end.t_max=4",
        "--controllers",
        "none,rac-discrete,rac-continuous",
        "--no-ceiling",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    for c in ["none", "rac-discrete", "rac-continuous"] {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("{c} "))),
            "a row for {c}: {text}"
        );
    }
    let csv = std::fs::read_to_string(out.join("compare_controllers.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    assert_eq!(rows[0][0], "controller");
    assert_eq!(rows[0][6], "max_lateral_deviation_m");
    assert!(rows.iter().all(|r| r.len() == rows[0].len()));
    let col = |name: &str| rows[0].iter().position(|h| *h == name).unwrap();
    // The uncontrolled run is its own reference path and is never timed.
    assert_eq!(rows[1][0], "none");
    assert_eq!(rows[1][col("max_lateral_deviation_m")], "0.0000");
    assert_eq!(rows[1][col("cpu_us_per_eval_mean")], "");
    // The J-turn lifts the wheels without a controller; the controllers
    // override and are timed.
    let lifts = |i: usize| rows[i][col("lifts")].parse::<u32>().unwrap();
    assert!(lifts(1) >= 1);
    for i in [2, 3] {
        let ovr: f64 = rows[i][col("override_percent")].parse().unwrap();
        let cpu: f64 = rows[i][col("cpu_us_per_eval_mean")].parse().unwrap();
        assert!(ovr > 0.0 && cpu > 0.0, "{:?}", rows[i]);
        let dev: f64 = rows[i][col("max_lateral_deviation_m")].parse().unwrap();
        assert!(dev > 0.0, "overriding changes the path: {:?}", rows[i]);
    }
    let png = image::open(out.join("compare_controllers.png")).expect("a PNG");
    // Fig. 6's layout: 1400 px wide, the height from the figure's own
    // aspect (two panels, legend).
    assert_eq!(png.width(), 1400);
    assert!((700..=1600).contains(&png.height()), "{}", png.height());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_unknown_controller_fails_before_any_run() {
    let out = tmp("bad");
    let o = rollsim(&[
        "compare-controllers",
        "scenarios/j_turn.toml",
        "--controllers",
        "none,magic",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("'magic' for '--controllers") && err.contains("rac-continuous"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
}
