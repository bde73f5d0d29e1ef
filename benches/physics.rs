//! Physics benchmarks: one 1 ms step of the full model, and the whole pylon
//! course headless with telemetry.
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use rollsim::core::scenario::Scenario;
use rollsim::core::sim::write_csv;
use rollsim::core::vehicle::{rk4_step_bench, AxleForceDemand};

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn physics_step(c: &mut Criterion) {
    let sc = scenario("pylon_course.toml");
    let mut sim = sc.build().unwrap();
    // Advance into the first lane change so the tyres work in their nonlinear range.
    while sim.time() < 14.0 {
        sim.step();
    }
    let model = sim.model().clone();
    let state = *sim.state();
    let delta = sim.snapshot().delta_cmd;
    c.bench_function("physics_step_1ms_full_model", |b| {
        b.iter(|| {
            let mut s = state;
            rk4_step_bench(
                &model,
                &mut s,
                1e-3,
                AxleForceDemand {
                    front: 0.0,
                    rear: 2000.0,
                },
                delta,
            );
            std::hint::black_box(s)
        })
    });
    c.bench_function("simulation_step_1ms_with_driver_and_telemetry", |b| {
        b.iter_batched_ref(
            || {
                let mut s = sc.build().unwrap();
                while s.time() < 14.0 {
                    s.step();
                }
                s
            },
            |s| {
                for _ in 0..100 {
                    s.step();
                }
            },
            criterion::BatchSize::LargeInput,
        )
    });
}

/// The whole pylon course with the paper's RAC (it completes: 27.2 s of
/// driving; without a controller the truck rolls over at 20.7 s).
fn pylon_course(c: &mut Criterion) {
    let sc = scenario("pylon_course_rac_discrete.toml");
    let mut g = c.benchmark_group("pylon_course");
    g.sample_size(10);
    g.bench_function("whole_course_with_telemetry_csv", |b| {
        b.iter(|| {
            let mut sim = sc.build().unwrap();
            sim.run_to_end();
            let mut buf = Vec::with_capacity(8 << 20);
            write_csv(&mut buf, sim.telemetry()).unwrap();
            std::hint::black_box((sim.time(), buf.len()))
        })
    });
    g.finish();
}

criterion_group!(benches, physics_step, pylon_course);
criterion_main!(benches);
