//! Off-screen frame time of the full scene with HUD, including read-back.
//!
//! `cargo bench --bench render`: one 1280×720 frame of the full scene (road,
//! 9 pylons, truck, trees, sky) with the HUD, read back into an `RgbaImage`.
//! Target on Mesa lavapipe (2 cores): median ≤ 10 ms with the default options.
//! The bench panics with the package list when no adapter is present.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rollsim_core::sim::{SceneInfo, Snapshot, SteeringMode};
use rollsim_render::{
    Camera, CameraKind, CompareHud, Frame, HudOptions, OffscreenRenderer, RendererOptions, Timeline,
};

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

/// The compare view (`rollsim replay --compare`): the same frame with a
/// translucent second truck, two R bars and the timeline strip.
fn compare_frame(c: &mut Criterion) {
    let scene = scene();
    let snap = snapshot();
    let ghost = Snapshot {
        tip_angle: -0.4,
        mode: SteeringMode::Driver,
        controller_active: false,
        epsilon: None,
        ..snapshot()
    };
    let hud = CompareHud {
        controlled: snap,
        uncontrolled: ghost,
        solid_is_controlled: true,
        controlled_label: "RAC ON, rac-discrete".into(),
        uncontrolled_label: "RAC OFF (ghost)".into(),
        timeline: Timeline {
            end: 29.7,
            overrides: vec![(18.9, 19.1), (19.5, 19.9)],
            ghost_lift: Some(19.2),
            ghost_rollover: Some(20.5),
        },
    };
    let mut r = OffscreenRenderer::new(1280, 720)
        .unwrap_or_else(|e| panic!("render bench needs a wgpu adapter: {e}"));
    c.bench_function("frame_1280x720_hud_readback_chase_compare", |b| {
        b.iter(|| {
            let frame = Frame {
                camera: Some(Camera::for_kind(CameraKind::Chase, &scene, &snap)),
                hud: HudOptions {
                    compare: Some(&hud),
                    ..Default::default()
                },
                egui_input: None,
            };
            black_box(r.render_frame(&scene, &snap, frame).expect("render"))
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(40);
    targets = frame, compare_frame
}
criterion_main!(benches);
