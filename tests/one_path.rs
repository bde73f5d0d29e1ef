//! One path from a request to a result (issue 20): every option is applied
//! or refused, never dropped; what is recorded is what ran; a diverged run
//! fails every command that simulates; output names and folders are safe;
//! files read back are checked. Each class is tested through the binary.
#[path = "common/cli.rs"]
mod cli;

use cli::{err, ok, rollsim, tmp};

fn summary(dir: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn scenario_toml(s: &serde_json::Value) -> toml::Table {
    toml::from_str(s["provenance"]["scenario_toml"].as_str().unwrap()).unwrap()
}

const SHORT: &str = "end.t_max=0.5";

#[test]
fn a_controller_setting_applies_to_the_controller_that_runs() {
    // `--set controller.epsilon` with `--controller`: the chosen controller gets it,
    // whatever the order on the command line.
    let out = tmp("one-path", "eps");
    let o = rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        "controller.epsilon=0.3",
        "--controller",
        "rac-discrete",
        "--set",
        SHORT,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    ok(&o);
    let s = summary(&out);
    assert_eq!(s["epsilon"].as_f64(), Some(0.3), "{s}");
    let t = scenario_toml(&s);
    assert_eq!(t["controller"]["kind"].as_str(), Some("rac-discrete"));
    assert_eq!(t["controller"]["epsilon"].as_float(), Some(0.3));
    let applied: Vec<&str> = s["provenance"]["overrides"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(
        applied,
        [
            "controller.kind=rac-discrete",
            "controller.epsilon=0.3",
            "end.t_max=0.5"
        ]
    );
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn an_option_that_would_change_nothing_is_refused() {
    let out = tmp("one-path", "noop");
    let out = out.to_str().unwrap();
    // No controller in the scenario: a controller key changes nothing.
    let e = err(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        "controller.epsilon=0.3",
        "--out",
        out,
    ]));
    assert!(
        e.contains("`controller.epsilon`") && e.contains("runs no controller"),
        "{e}"
    );
    // A key set twice.
    let e = err(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        "vehicle.h=2",
        "--set",
        "vehicle.h=1.5",
        "--out",
        out,
    ]));
    assert!(e.contains("`vehicle.h`") && e.contains("set twice"), "{e}");
    let e = err(&rollsim(&[
        "run",
        "scenarios/pylon_course_rac_discrete.toml",
        "--set",
        "controller.epsilon=0.2",
        "--epsilon",
        "0.3",
        "--out",
        out,
    ]));
    assert!(e.contains("set twice"), "{e}");
    // A bad value of the chosen controller is refused, not dropped.
    for bad in ["-5", "0", "1e300"] {
        let e = err(&rollsim(&[
            "run",
            "scenarios/pylon_course.toml",
            "--controller",
            "rac-continuous",
            "--set",
            &format!("controller.u_bound={bad}"),
            "--out",
            out,
        ]));
        assert!(e.contains("`controller.u_bound`"), "{bad}: {e}");
    }
    // The rac-continuous design's option where the command designs rac-discrete.
    let e = err(&rollsim(&[
        "design",
        "--preset",
        "truck",
        "--actuator-order",
        "2",
    ]));
    assert!(e.contains("--actuator-order"), "{e}");
    let e = err(&rollsim(&[
        "sweep",
        "scenarios/pylon_course.toml",
        "--set",
        "vehicle.h=1.5,2",
        "--epsilon",
        "0.2",
        "--out",
        out,
    ]));
    assert!(
        e.contains("--epsilon") && e.contains("no controller"),
        "{e}"
    );
}

#[test]
fn design_applies_its_settings_to_a_preset_too() {
    let o = ok(&rollsim(&[
        "design",
        "--preset",
        "truck",
        "--set",
        "vehicle.h=2",
        "--samples",
        "200",
    ]));
    assert!(o.contains("(h = 2 m)"), "{o}");
}

#[test]
fn negative_numbers_get_their_range_message() {
    let out = tmp("one-path", "neg");
    let e = err(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--dt",
        "-0.001",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(
        e.contains("`sim.dt`") && e.contains("-0.001 is not allowed"),
        "{e}"
    );
}

#[test]
fn unknown_controllers_are_refused_with_the_list() {
    for args in [
        &[
            "run",
            "scenarios/pylon_course.toml",
            "--controller",
            "bogus",
        ][..],
        &[
            "compare-controllers",
            "scenarios/pylon_course.toml",
            "--controllers",
            "none,bogus",
        ],
        &[
            "sweep",
            "scenarios/pylon_course.toml",
            "--set",
            "vehicle.h=2",
            "--controller",
            "bogus",
            "--out",
            "x",
        ],
        &["drive", "--controller", "bogus"],
    ] {
        let e = err(&rollsim(args));
        assert!(
            e.contains("bogus") && e.contains("rac-backup") && e.contains("rac-continuous"),
            "{args:?}: {e}"
        );
    }
}

#[test]
fn scenario_names_are_one_safe_folder_name() {
    let d = tmp("one-path", "names");
    std::fs::create_dir_all(&d).unwrap();
    for name in ["../../x", "/tmp/x", "", ".", "..", "a/b", "a\\\\b"] {
        let f = d.join("s.toml");
        std::fs::write(&f, format!("name = \"{name}\"\n[vehicle]\n")).unwrap();
        let e = err(&rollsim(&["run", f.to_str().unwrap()]));
        assert!(
            e.contains("`name`") && e.contains("one folder name"),
            "{name}: {e}"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_start_is_a_lane_or_a_y_never_both() {
    let d = tmp("one-path", "lane-y");
    std::fs::create_dir_all(&d).unwrap();
    let f = d.join("both.toml");
    std::fs::write(&f, "[vehicle]\n[initial]\nlane = 0\ny = 1.0\n").unwrap();
    let e = err(&rollsim(&["run", f.to_str().unwrap()]));
    assert!(e.contains("`initial.y`") && e.contains("not both"), "{e}");
    // An edit of one replaces the file's other: the shipped course from lane 1.
    let out = d.join("out");
    ok(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        "initial.y=1.875",
        "--set",
        "end.t_max=0.2",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    let toml = scenario_toml(&summary(&out));
    let initial = toml["initial"].as_table().unwrap();
    assert!(initial.get("lane").is_none() && initial["y"].as_float() == Some(1.875));
    let e = err(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        "initial.lane=1",
        "--set",
        "initial.y=1.875",
    ]));
    assert!(e.contains("not both"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn oversized_and_endless_scenario_files_are_refused() {
    let e = err(&rollsim(&["run", "/dev/zero"]));
    assert!(e.contains("larger than 16 MiB"), "{e}");
}

#[test]
fn every_command_that_simulates_fails_on_a_diverged_run() {
    let out = tmp("one-path", "diverged");
    let e = err(&rollsim(&[
        "compare-controllers",
        "scenarios/pylon_course.toml",
        "--set",
        "vehicle.j_z=1e-9",
        "--controllers",
        "none",
        "--no-ceiling",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(e.contains("diverged"), "{e}");
}

#[test]
fn a_rerun_from_a_summary_records_its_own_provenance() {
    let out = tmp("one-path", "rerun");
    ok(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        SHORT,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    let mut s = summary(&out);
    s["provenance"]["rollsim_version"] = "0.0.0-edited".into();
    s["provenance"]["git_commit"] = "edited".into();
    s["provenance"]["dt"] = 0.5.into();
    let edited = out.join("edited.json");
    std::fs::write(&edited, serde_json::to_string(&s).unwrap()).unwrap();
    let again = out.join("again");
    ok(&rollsim(&[
        "run",
        "--from-summary",
        edited.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--quiet",
    ]));
    let a = summary(&again);
    assert_eq!(
        a["provenance"]["rollsim_version"],
        env!("CARGO_PKG_VERSION")
    );
    assert_ne!(a["provenance"]["git_commit"], "edited");
    assert_eq!(a["provenance"]["dt"].as_f64(), Some(0.001));
    assert_eq!(a["provenance"]["overrides"], s["provenance"]["overrides"]);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn sweep_workers_are_bounded_by_the_machine() {
    let e = err(&rollsim(&[
        "sweep",
        "scenarios/pylon_course.toml",
        "--set",
        "vehicle.h=2",
        "--jobs",
        "100000",
        "--out",
        "x",
    ]));
    assert!(e.contains("--jobs 100000") && e.contains("core"), "{e}");
}

#[test]
fn an_unwritable_out_fails_before_the_work() {
    let f = tmp("one-path", "file");
    std::fs::write(&f, b"not a folder").unwrap();
    let o = f.join("out");
    let e = err(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--out",
        o.to_str().unwrap(),
    ]));
    assert!(e.contains("cannot write there"), "{e}");
    std::fs::remove_file(&f).ok();
}

/// A campaign slice edited by hand is refused by `merge`, naming the drive and field.
#[test]
fn merge_refuses_edited_campaign_slices() {
    let dir = tmp("one-path", "campaign");
    let slice = dir.join("s1");
    ok(&rollsim(&[
        "design",
        "--adversarial",
        "2",
        "--epsilons",
        "0.1",
        "--no-predictive",
        "--no-continuous",
        "--duration",
        "1",
        "--out",
        slice.to_str().unwrap(),
        "--shard",
        "1/1",
    ]));
    let text = std::fs::read_to_string(slice.join("campaign.json")).unwrap();
    let good: serde_json::Value = serde_json::from_str(&text).unwrap();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let edits: [(&str, Edit); 5] = [
        ("index", Box::new(|c| c["drives"][0]["index"] = 99.into())),
        (
            "max_abs_r",
            Box::new(|c| c["drives"][0]["runs"][1]["max_abs_r"] = 7.5.into()),
        ),
        (
            "kind",
            Box::new(|c| c["config"]["controllers"][1]["spec"]["kind"] = "bogus".into()),
        ),
        (
            "label",
            Box::new(|c| c["config"]["controllers"][1]["label"] = "renamed".into()),
        ),
        (
            "speed",
            Box::new(|c| c["drives"][1]["speed_kmh"] = 12.0.into()),
        ),
    ];
    for (what, edit) in edits {
        let mut c = good.clone();
        edit(&mut c);
        let bad = dir.join(format!("bad-{what}"));
        std::fs::create_dir_all(&bad).unwrap();
        std::fs::write(
            bad.join("campaign.json"),
            serde_json::to_string(&c).unwrap(),
        )
        .unwrap();
        std::fs::copy(slice.join("shard.json"), bad.join("shard.json")).unwrap();
        let merged = dir.join(format!("merged-{what}"));
        let e = err(&rollsim(&[
            "merge",
            bad.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ]));
        assert!(e.contains("campaign.json"), "{what}: {e}");
        assert!(
            !merged.join("campaign.json").exists(),
            "{what}: nothing is written"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `rollsim campaign N` is its own command; `design --adversarial N` stays
/// as its alias and writes the same file.
#[test]
fn the_campaign_command_and_its_alias_agree() {
    let dir = tmp("one-path", "campaign-alias");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let opts = [
        "--epsilons",
        "0.1",
        "--no-predictive",
        "--no-continuous",
        "--duration",
        "0.5",
    ];
    let mut args = vec!["campaign", "2", "--out", a.to_str().unwrap()];
    args.extend(opts);
    ok(&rollsim(&args));
    let mut args = vec!["design", "--adversarial", "2", "--out", b.to_str().unwrap()];
    args.extend(opts);
    ok(&rollsim(&args));
    assert_eq!(
        std::fs::read(a.join("campaign.json")).unwrap(),
        std::fs::read(b.join("campaign.json")).unwrap()
    );
    // The campaign's options are refused where nothing would use them.
    let e = err(&rollsim(&[
        "design",
        "--preset",
        "truck",
        "--backup-epsilon",
        "0.2",
    ]));
    assert!(
        e.contains("--backup-epsilon") && e.contains("only the campaign"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn keys_that_would_change_nothing_or_be_rounded_are_refused() {
    let out = tmp("one-path", "rounded");
    let out = out.to_str().unwrap();
    let e = err(&rollsim(&[
        "run",
        "scenarios/pylon_course_rac_discrete.toml",
        "--set",
        "controller.sample_period=0.0015",
        "--out",
        out,
    ]));
    assert!(e.contains("not a whole multiple of sim.dt"), "{e}");
    let e = err(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        "driver.file=profile.csv",
        "--out",
        out,
    ]));
    assert!(
        e.contains("`driver.file`") && e.contains("takes no profile"),
        "{e}"
    );
    let e = err(&rollsim(&[
        "compare-controllers",
        "scenarios/pylon_course.toml",
        "--controllers",
        "none,none",
    ]));
    assert!(e.contains("listed twice"), "{e}");
    let e = err(&rollsim(&[
        "sweep",
        "scenarios/pylon_course.toml",
        "--set",
        "vehicle.h=1.5,1.5",
        "--out",
        out,
    ]));
    assert!(e.contains("listed twice"), "{e}");
}

/// A resumed sweep checks the rows it keeps; merge does not write into a slice.
#[test]
fn edited_sweep_rows_are_refused_on_resume_and_merge_keeps_its_inputs() {
    let dir = tmp("one-path", "sweep-rows");
    let d = dir.to_str().unwrap();
    let sweep = |extra: &[&str]| {
        let mut a = vec![
            "sweep",
            "scenarios/pylon_course.toml",
            "--set",
            "end.t_max=0.2,0.3",
            "--out",
            d,
        ];
        a.extend(extra);
        rollsim(&a)
    };
    ok(&sweep(&[]));
    let csv = dir.join("sweep.csv");
    let good = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    for (what, text) in [
        ("twice", format!("{good}{}\n", lines[1])),
        ("relabelled", good.replacen(",0.2,", ",0.25,", 1)),
        ("nan", good.replacen(",1.0,", ",NaN,", 1)),
    ] {
        std::fs::write(&csv, &text).unwrap();
        let e = err(&sweep(&[]));
        assert!(
            e.contains("sweep.csv") && e.contains("edited"),
            "{what}: {e}"
        );
    }
    std::fs::write(&csv, &good).unwrap();
    let slices = dir.join("slices");
    let s1 = slices.join("1");
    ok(&rollsim(&[
        "sweep",
        "scenarios/pylon_course.toml",
        "--set",
        "end.t_max=0.2,0.3",
        "--shard",
        "1/1",
        "--out",
        s1.to_str().unwrap(),
    ]));
    let e = err(&rollsim(&[
        "merge",
        s1.to_str().unwrap(),
        "--out",
        s1.to_str().unwrap(),
    ]));
    assert!(e.contains("is one of the slices"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn messages_say_what_is_wrong() {
    let out = tmp("one-path", "messages");
    let e = err(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        "vehicle.h=1e400",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(e.contains("`vehicle.h`: 1e400 overflows"), "{e}");
    // A PDF title its fonts cannot draw is refused, not written as "???".
    ok(&rollsim(&[
        "run",
        "scenarios/pylon_course.toml",
        "--set",
        SHORT,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    let e = err(&rollsim(&[
        "plot",
        out.to_str().unwrap(),
        "--title",
        "横転 test",
        "--out",
        out.join("fig").to_str().unwrap(),
    ]));
    assert!(e.contains("cannot be written in the PDF"), "{e}");
    std::fs::remove_dir_all(&out).ok();
}

/// A rerun from a summary refuses a profile that changed since the run.
#[test]
fn a_rerun_refuses_an_edited_input_file() {
    let dir = tmp("one-path", "inputs");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("profile.csv"), "t_s,steer_deg\n0,0\n1,30\n2,0\n").unwrap();
    let sc = dir.join("s.toml");
    std::fs::write(
        &sc,
        "[vehicle]\n[driver]\nkind = \"profile\"\nfile = \"profile.csv\"\n[end]\nt_max = 1.0\n",
    )
    .unwrap();
    let out = dir.join("out");
    ok(&rollsim(&[
        "run",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    let s = summary(&out);
    assert_eq!(
        s["provenance"]["inputs"].as_array().map(|a| a.len()),
        Some(1),
        "{s}"
    );
    let again = dir.join("again");
    let rerun = |to: &std::path::Path| {
        rollsim(&[
            "run",
            "--from-summary",
            out.join("summary.json").to_str().unwrap(),
            "--out",
            to.to_str().unwrap(),
            "--quiet",
        ])
    };
    ok(&rerun(&again));
    std::fs::write(dir.join("profile.csv"), "t_s,steer_deg\n0,0\n1,90\n2,0\n").unwrap();
    let e = err(&rerun(&dir.join("again2")));
    assert!(
        e.contains("profile.csv") && e.contains("changed since the run"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
