//! Times off-screen frames (render + read-back) of a fixed scene and reports
//! wall-clock median/mean/min and the process's CPU time per frame (a figure
//! that stays meaningful on a loaded machine):
//! `cargo run --release -p rollsim-render --example frame_timing -- [frames=100] [msaa=4] [hud=1] [driver|chase]`.

use std::time::Instant;

use rollsim_core::sim::{SceneInfo, Snapshot, SteeringMode};
use rollsim_render::{Camera, CameraKind, Frame, HudOptions, OffscreenRenderer, RendererOptions};

fn scene() -> SceneInfo {
    rollsim_render::fixtures::paper_scene()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let frames: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100);
    let msaa: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(4);
    let hud = args.get(3).map(|s| s != "0").unwrap_or(true);
    let kind: CameraKind = args
        .get(4)
        .and_then(|s| s.parse().ok())
        .unwrap_or(CameraKind::Chase);
    let scene = scene();
    let mut r =
        match OffscreenRenderer::with_options(1280, 720, RendererOptions { msaa_samples: msaa }) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
    let mut times = Vec::with_capacity(frames);
    let cpu0 = cpu_seconds();
    for i in 0..frames {
        let s = Snapshot {
            t: i as f64 / 30.0,
            x: 300.0 + i as f64 * 0.7,
            y: 0.6,
            v: 22.0,
            phi: -0.1,
            rollover_coefficient: -0.9,
            mode: SteeringMode::Override,
            controller_active: true,
            epsilon: Some(0.1),
            ..Default::default()
        };
        let frame = Frame {
            camera: Some(Camera::for_kind(kind, &scene, &s)),
            hud: HudOptions {
                enabled: hud,
                ..Default::default()
            },
            egui_input: None,
        };
        let t0 = Instant::now();
        let img = r.render_frame(&scene, &s, frame).expect("render");
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(img);
    }
    let cpu = cpu_seconds() - cpu0;
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let mean: f64 = times.iter().sum::<f64>() / times.len() as f64;
    println!(
        "{frames} frames msaa {msaa} hud {hud} {kind:?}: median {median:.2} ms, mean {mean:.2} ms, min {:.2} ms, CPU {:.2} ms/frame",
        times[0],
        1e3 * cpu / frames as f64
    );
}

/// User + system CPU time of this process, all threads \[s] (Linux).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    // utime and stime are fields 14 and 15 (1-based), i.e. 11 and 12 after the ')'.
    (ticks(11) + ticks(12)) / 100.0
}
