//! Off-screen frame time of the full scene with HUD, including read-back.
//!
//! `cargo bench --bench render`: one 1280×720 frame of the full scene (road,
//! 9 pylons, truck, trees, sky) with the HUD, read back into an `RgbaImage`.
//! Target on Mesa lavapipe (2 cores): median ≤ 10 ms with the default options.
//! The bench panics with the package list when no adapter is present.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rollsim_core::sim::{SceneInfo, Snapshot, SteeringMode};
use rollsim_render::{CameraKind, OffscreenRenderer, RendererOptions};

fn scene() -> SceneInfo {
    rollsim_render::fixtures::paper_scene()
}

fn snapshot() -> Snapshot {
    Snapshot {
        t: 15.2,
        x: 338.0,
        y: 0.6,
        psi: -0.1,
        v: 22.0,
        phi: -0.12,
        rollover_coefficient: -0.93,
        mode: SteeringMode::Override,
        controller_active: true,
        epsilon: Some(0.1),
        steering_wheel_driver: -2.8,
        steering_wheel_command: -1.2,
        delta_wheel: -0.06,
        pylons_hit: 1,
        pylon_hit_mask: 1 << 2,
        ..Default::default()
    }
}

fn frame(c: &mut Criterion) {
    let scene = scene();
    let snap = snapshot();
    // Default options (no MSAA) for both cameras, then 4x MSAA for reference.
    let cases = [
        ("chase", CameraKind::Chase, 1),
        ("driver", CameraKind::Driver, 1),
        ("chase_msaa4", CameraKind::Chase, 4),
    ];
    for (name, kind, msaa) in cases {
        let options = RendererOptions { msaa_samples: msaa };
        let mut r = OffscreenRenderer::with_options(1280, 720, options)
            .unwrap_or_else(|e| panic!("render bench needs a wgpu adapter: {e}"));
        c.bench_function(&format!("frame_1280x720_hud_readback_{name}"), |b| {
            b.iter(|| black_box(r.render_png(&scene, &snap, kind).expect("render")))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(40);
    targets = frame
}
criterion_main!(benches);
