//! Runs the paper's pylon course headless with the core API and prints what
//! happened, for both presets: the h = 1.8 m truck lifts its wheels, the
//! h = 1.15 m truck does not.
//!
//! `cargo run --release --example headless_run`
use std::path::Path;

use rollsim::core::scenario::Scenario;
use rollsim::core::vehicle::Preset;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pylon_course.toml");
    let mut scenario = Scenario::load(&path)?;
    for (preset, p) in [
        ("truck-high-cg", Preset::TruckHighCg),
        ("truck", Preset::Truck),
    ] {
        scenario = scenario.edit(|f| f.vehicle.preset = Some(p))?;
        let mut sim = scenario.build()?;
        sim.run_to_end();
        let s = sim.summary();
        println!(
            "{preset:>14}: max |R| = {:.3}, wheel lift: {}, rolled over: {}, pylons hit: {}, completed: {} ({} steps)",
            s.max_abs_r, s.wheel_lift, s.rolled_over, s.pylons_hit, s.completed, s.steps
        );
        for e in s.events.iter().take(6) {
            println!("                {e:?}");
        }
    }
    Ok(())
}
