//! Runs the paper's pylon course (scenarios/pylon_course.toml) with no
//! controller, the paper's discrete RAC and the predictive RAC, and prints
//! their summaries side by side.
//!
//! `cargo run --release --example rac_compare [-- OUT_DIR]`: with OUT_DIR,
//! each run also writes OUT_DIR/<controller>/telemetry.csv, summary.json and
//! scene.json (for `rollsim plot`).
use std::path::{Path, PathBuf};
use std::time::Instant;

use rollsim::core::control::{RacDiscreteParams, RacPredictiveParams};
use rollsim::core::scenario::{ControllerSpec, Scenario};
use rollsim::core::sim::write_csv;

fn main() -> anyhow::Result<()> {
    let out: Option<PathBuf> = std::env::args().nth(1).map(PathBuf::from);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pylon_course.toml");
    let base = Scenario::load(&path).map_err(|e| anyhow::anyhow!("{e}"))?;
    println!(
        "{:<16} {:>7} {:>6} {:>9} {:>9} {:>7} {:>10} {:>9} {:>10} {:>7} {:>9} {:>11}",
        "controller",
        "max|R|",
        "lifts",
        "rollover",
        "completed",
        "pylons",
        "left road",
        "override",
        "episodes",
        "RMS °",
        "steps/smp",
        "× real time"
    );
    for section in [
        ControllerSpec::None,
        ControllerSpec::RacDiscrete(RacDiscreteParams::default()),
        ControllerSpec::RacPredictive(RacPredictiveParams::default()),
    ] {
        let mut sc = base.clone();
        let name = section.name();
        sc = sc.edit(|f| f.controller = section)?;
        let mut sim = sc.build().map_err(|e| anyhow::anyhow!("{e}"))?;
        sim.set_recording(out.is_some());
        let t = Instant::now();
        sim.run_to_end();
        let mut s = sim.summary();
        s.wall_time_s = t.elapsed().as_secs_f64();
        println!(
            "{:<16} {:>7.3} {:>6} {:>9} {:>9} {:>7} {:>10} {:>8.1}% {:>10} {:>7.1} {:>9.0} {:>11.0}",
            name,
            s.max_abs_r,
            s.wheel_lift_count,
            s.rolled_over,
            s.completed,
            s.pylons_hit,
            s.left_road,
            100.0 * s.override_fraction,
            s.override_episodes,
            s.rms_override_deg,
            s.mean_prediction_steps,
            s.sim_time_s / s.wall_time_s.max(1e-9)
        );
        if let Some(dir) = &out {
            let dir = dir.join(name);
            std::fs::create_dir_all(&dir)?;
            write_csv(
                std::io::BufWriter::new(std::fs::File::create(dir.join("telemetry.csv"))?),
                sim.telemetry(),
            )?;
            std::fs::write(dir.join("summary.json"), serde_json::to_string_pretty(&s)?)?;
            std::fs::write(
                dir.join("scene.json"),
                serde_json::to_string_pretty(sim.course())?,
            )?;
        }
    }
    if let Some(dir) = &out {
        println!(
            "wrote {0}/none, {0}/rac-discrete, {0}/rac-predictive (plot them with `rollsim plot`)",
            dir.display()
        );
    }
    Ok(())
}
