//! `rollsim sweep` scaling: the 40-cell speed × h grid on the paper's pylon
//! course (10 speeds × 4 CG heights, no controller) with 1 and with 2
//! workers (`--jobs`), the binary run as a user runs it, into a fresh folder
//! each time (a folder with rows would resume and skip them).
use std::path::PathBuf;
use std::process::Command;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};

fn sweep(out: &PathBuf, jobs: usize) {
    let o = Command::new(env!("CARGO_BIN_EXE_rollsim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "sweep",
            "scenarios/pylon_course.toml",
            "--set",
            "initial.speed_kmh=60:96:4",
            "--set",
            "vehicle.h=1.2:1.8:0.2",
            "--jobs",
            &jobs.to_string(),
            "--out",
        ])
        .arg(out)
        .output()
        .expect("rollsim runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn scaling(c: &mut Criterion) {
    let out = std::env::temp_dir().join(format!("rollsim-bench-sweep-{}", std::process::id()));
    let mut g = c.benchmark_group("sweep_40_cells_pylon_course");
    g.sample_size(10);
    for jobs in [1, 2] {
        g.bench_function(format!("jobs_{jobs}"), |b| {
            b.iter_batched(
                || {
                    let _ = std::fs::remove_dir_all(&out);
                },
                |_| sweep(&out, jobs),
                BatchSize::PerIteration,
            )
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(benches, scaling);
criterion_main!(benches);
