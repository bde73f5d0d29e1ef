//! Driver autonomy: on a gentle drive that never nears the boundary, all
//! controllers pass δ^drv unchanged at every sample.

use std::path::Path;

use rollsim_core::scenario::Scenario;
use rollsim_core::sim::SteeringMode;

fn gentle(controller: &str) -> Scenario {
    let text = format!(
        r#"
name = "gentle_lane_changes"
[vehicle]
preset = "truck"
[road]
length = 700.0
lanes = 2
[pylons]
layout = "alternating"
first_x = 200.0
spacing = 150.0
groups = 3
[initial]
speed_kmh = 60.0
lane = 0
[driver]
kind = "path-follower"
lane_change_length = 90.0
lane_change_lead = 10.0
[controller]
kind = "{controller}"
[sim]
dt = 0.001
[end]
t_max = 40.0
"#
    );
    Scenario::from_str(&text, Path::new("gentle.toml")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn gentle_drive_never_nears_the_boundary() {
    let mut sim = gentle("none").build().unwrap();
    sim.run_to_end();
    let s = sim.summary();
    assert!(s.completed);
    assert!(
        s.max_abs_r > 0.1,
        "the drive does steer (max |R| = {})",
        s.max_abs_r
    );
    assert!(
        s.max_abs_r < 0.5,
        "max |R| = {}: not a gentle drive",
        s.max_abs_r
    );
}

#[test]
fn every_controller_passes_the_driver_unchanged_on_a_gentle_drive() {
    for kind in [
        "rac-discrete",
        "rac-predictive",
        "rac-backup",
        "rac-continuous",
    ] {
        let mut sim = gentle(kind).build().unwrap();
        sim.run_to_end();
        let s = sim.summary();
        println!(
            "{kind}: max |R| {:.3}, override {}, samples {}",
            s.max_abs_r, s.override_fraction, s.controller_stats.samples
        );
        assert!(s.completed);
        assert!(s.controller_stats.samples > 1000, "{kind} was sampled");
        assert_eq!(s.override_fraction, 0.0, "{kind} overrode the driver");
        assert_eq!(s.override_episodes, 0);
        assert_eq!(s.rms_override_deg, 0.0);
        let rows = sim.telemetry();
        assert!(rows.len() > 10_000);
        for r in rows {
            assert_eq!(r.mode, SteeringMode::Driver, "{kind} at t = {}", r.t);
            assert_eq!(r.delta_cmd, r.delta_drv, "{kind} changed δ at t = {}", r.t);
        }
    }
}
