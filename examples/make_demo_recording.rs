//! Writes the demo recording `examples/demo_drive/recording.json`: the
//! paper's pylon course (`scenarios/pylon_course_rac_discrete.toml`, h = 1.8 m,
//! 80 km/h) driven by its scripted path follower with the paper's RAC, every
//! step's driver command recorded. Replayed with the RAC on the truck
//! completes the course; with the same inputs and the RAC off it rolls over.
//!
//! `cargo run --release --example make_demo_recording [-- OUT_DIR]`, then
//! `rollsim replay examples/demo_drive --compare` (window) or
//! `rollsim replay examples/demo_drive --compare --out out/demo` (headless).
//! The test `tests/compare.rs` checks that the shipped file is what this writes.
use std::path::{Path, PathBuf};

use rollsim::app::compare::demo_recording;

fn main() -> anyhow::Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out: PathBuf = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("examples/demo_drive"));
    let rec = demo_recording(root)?;
    let path = rec.save(&out)?;
    println!(
        "wrote {} ({} steps, {} commands)",
        path.display(),
        rec.steps,
        rec.stream.entries.len()
    );
    Ok(())
}
