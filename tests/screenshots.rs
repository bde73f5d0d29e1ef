//! Screenshot regression tests of the renderer and HUD.
//!
//! Each case renders a hand-built [`Snapshot`] of a fixed [`SceneInfo`] off-screen
//! at 640×360 and compares it with `tests/golden/<name>.png` (made on Mesa
//! lavapipe). Snapshots are built by hand, so physics changes never change pixels.
//!
//! **Tolerance** (NVIDIA FLIP via `nv-flip`, as in the wgpu repository): a frame
//! passes when its mean FLIP error is ≤ [`MAX_MEAN_FLIP`] (0.01) *and* at most
//! [`MAX_BAD_FRACTION`] (0.05 %, ≈ 115 of 230 400 pixels) have a FLIP error
//! above [`BAD_PIXEL_FLIP`] (0.2). The second test catches small but clear
//! changes that barely move the mean: one HUD digit (80 → 81 km/h) or ε
//! (0.10 → 0.12) flips ≈ 0.27 % of the pixels, while lavapipe (Vulkan) vs
//! llvmpipe (GL) differ in ≤ 0.006 % and a mean FLIP ≤ 0.0004.
//!
//! On failure `<name>.actual.png` and `<name>.diff.png` (FLIP error map) are
//! written next to the golden. To accept new output:
//! `UPDATE_SNAPSHOTS=1 cargo test --test screenshots`.
//! A missing golden fails unless `UPDATE_SNAPSHOTS` is set. A missing GPU
//! adapter fails with the list of packages to install; it never passes silently.
//! Every case is rendered twice and must be bit-identical (determinism).
//! One more test compares a frame rendered into an `Rgba8UnormSrgb` target
//! (the window-surface path) with the same frame through the goldens' Unorm
//! target, with its own, looser tolerance ([`SRGB_MAX_MEAN_FLIP`]).

use std::path::PathBuf;

use rollsim_core::sim::{ContactPhase, SceneInfo, Snapshot, SteeringMode};
use rollsim_render::{
    egui, wgpu, Camera, CameraKind, CompareHud, Frame, HudOptions, OffscreenRenderer,
    RendererOptions, Timeline,
};

/// Largest accepted mean FLIP error.
const MAX_MEAN_FLIP: f32 = 0.01;
/// FLIP error above which a pixel counts as clearly different.
const BAD_PIXEL_FLIP: f32 = 0.2;
/// Largest accepted fraction of clearly different pixels.
const MAX_BAD_FRACTION: f32 = 0.0005;
/// Frame size of the goldens.
const SIZE: [u32; 2] = [640, 360];

fn scene() -> SceneInfo {
    rollsim_render::fixtures::paper_scene()
}

fn deg(d: f64) -> f64 {
    d.to_radians()
}

/// Steering fields for a steering-wheel angle `sw` \[rad] (ratio 20).
fn steer(mut s: Snapshot, sw_driver: f64, sw_command: f64) -> Snapshot {
    s.steering_wheel_driver = sw_driver;
    s.steering_wheel_command = sw_command;
    s.delta_drv = sw_driver / 20.0;
    s.delta_cmd = sw_command / 20.0;
    s.delta_wheel = sw_command / 20.0;
    s
}

fn base(t: f64, x: f64, y: f64) -> Snapshot {
    Snapshot {
        t,
        x,
        y,
        v: 80.0 / 3.6,
        throttle: 0.3,
        controller_active: true,
        epsilon: Some(0.1),
        ..Default::default()
    }
}

/// At rest in the right lane at the start, driver's view.
fn straight_at_rest() -> Snapshot {
    Snapshot {
        v: 0.0,
        throttle: 0.0,
        ..base(0.0, 0.0, -1.875)
    }
}

/// Half-way through the left lane change before the first cones, rolled 4.6°
/// to the right: the horizon tilts.
fn mid_lane_change() -> Snapshot {
    let s = Snapshot {
        psi: deg(4.0),
        r: 0.18,
        phi: deg(4.6),
        phi_dot: 0.05,
        a_y: 3.4,
        rollover_coefficient: 0.62,
        ..base(11.6, 258.0, -0.4)
    };
    steer(s, deg(95.0), deg(95.0))
}

/// Swerving right around the cones at 360 m; the RAC overrides the driver,
/// |R| is past the threshold 1 − ε = 0.9.
fn rac_override() -> Snapshot {
    let s = Snapshot {
        psi: deg(-6.0),
        r: -0.25,
        phi: deg(-7.5),
        a_y: -4.6,
        rollover_coefficient: -0.93,
        mode: SteeringMode::Override,
        pylons_hit: 1,
        pylon_hit_mask: 1 << 2,
        ..base(15.2, 338.0, 0.6)
    };
    steer(s, deg(-160.0), deg(-70.0))
}

/// Two wheels up, tipping to the right about the right wheels.
fn tipping() -> Snapshot {
    let s = Snapshot {
        psi: deg(5.0),
        phi: deg(8.0),
        tip_angle: deg(12.0),
        rollover_coefficient: 1.0,
        phase: ContactPhase::Tipping,
        wheel_lift: true,
        controller_active: false,
        epsilon: None,
        ..base(12.4, 276.0, 0.2)
    };
    steer(s, deg(180.0), deg(180.0))
}

/// On its side after a rollover, two cones knocked over.
fn rolled_over() -> Snapshot {
    let s = Snapshot {
        v: 4.0,
        psi: deg(12.0),
        phi: deg(10.0),
        tip_angle: deg(88.0),
        rollover_coefficient: 1.0,
        phase: ContactPhase::RolledOver,
        wheel_lift: true,
        rolled_over: true,
        pylons_hit: 2,
        pylon_hit_mask: (1 << 3) | (1 << 4),
        controller_active: false,
        epsilon: None,
        ..base(17.9, 364.0, 1.4)
    };
    steer(s, deg(200.0), deg(200.0))
}

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("golden")
}

fn renderer() -> OffscreenRenderer {
    match OffscreenRenderer::new(SIZE[0], SIZE[1]) {
        Ok(r) => {
            let info = r.adapter_info();
            eprintln!(
                "adapter: {} ({:?}, {})",
                info.name, info.backend, info.driver_info
            );
            r
        }
        Err(e) => panic!("screenshot tests need a wgpu adapter: {e}"),
    }
}

/// FLIP comparison of two RGBA images: (mean error, fraction of bad pixels, error map as RGB).
fn flip(golden: &image::RgbaImage, actual: &image::RgbaImage) -> (f32, f32, image::RgbImage) {
    let (w, h) = golden.dimensions();
    let rgb = |img: &image::RgbaImage| image::DynamicImage::ImageRgba8(img.clone()).into_rgb8();
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(golden));
    let test = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(actual));
    let error = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let values = error.to_vec();
    let bad = values.iter().filter(|v| **v > BAD_PIXEL_FLIP).count() as f32 / values.len() as f32;
    let mean = nv_flip::FlipPool::from_image(&error).mean();
    let vis = error.apply_color_lut(&nv_flip::magma_lut());
    let map =
        image::RgbImage::from_raw(vis.width(), vis.height(), vis.to_vec()).expect("FLIP map size");
    (mean, bad, map)
}

fn check(name: &str, camera: CameraKind, snapshot: Snapshot) {
    check_with(name, camera, snapshot, HudOptions::default());
}

/// Renders `snapshot` twice with `hud` (must be bit-identical) and compares
/// the frame with the golden `name`.
fn check_with(name: &str, camera: CameraKind, snapshot: Snapshot, hud: HudOptions<'_>) {
    let scene = scene();
    let mut r = renderer();
    let mut render = || {
        let frame = Frame {
            camera: Some(Camera::for_kind(camera, &scene, &snapshot)),
            hud,
            egui_input: None,
        };
        r.render_frame(&scene, &snapshot, frame).expect("render")
    };
    let first = render();
    let second = render();
    assert!(
        first.as_raw() == second.as_raw(),
        "{name}: two renders of the same snapshot differ (non-deterministic rendering)"
    );
    let dir = golden_dir();
    let golden_path = dir.join(format!("{name}.png"));
    let actual_path = dir.join(format!("{name}.actual.png"));
    let diff_path = dir.join(format!("{name}.diff.png"));
    let update = std::env::var_os("UPDATE_SNAPSHOTS").is_some_and(|v| !v.is_empty() && v != "0");
    let regenerate = "regenerate with `UPDATE_SNAPSHOTS=1 cargo test --test screenshots`";
    if update {
        std::fs::create_dir_all(&dir).expect("create tests/golden");
        first.save(&golden_path).expect("write golden");
        let _ = std::fs::remove_file(&actual_path);
        let _ = std::fs::remove_file(&diff_path);
        eprintln!("{name}: wrote {}", golden_path.display());
        return;
    }
    let golden = match image::open(&golden_path) {
        Ok(g) => g.into_rgba8(),
        Err(e) => {
            let _ = first.save(&actual_path);
            panic!(
                "{name}: golden {} missing or unreadable ({e}); wrote {}; {regenerate}",
                golden_path.display(),
                actual_path.display()
            );
        }
    };
    if golden.dimensions() != first.dimensions() {
        let _ = first.save(&actual_path);
        panic!(
            "{name}: golden is {:?}, render is {:?}; {regenerate}",
            golden.dimensions(),
            first.dimensions()
        );
    }
    let (mean, bad, map) = flip(&golden, &first);
    eprintln!(
        "{name}: mean FLIP {mean:.5}, {:.3} % pixels > {BAD_PIXEL_FLIP}",
        100.0 * bad
    );
    if mean > MAX_MEAN_FLIP || bad > MAX_BAD_FRACTION {
        first.save(&actual_path).expect("write actual");
        map.save(&diff_path).expect("write diff");
        panic!(
            "{name}: differs from {}: mean FLIP {mean:.5} (max {MAX_MEAN_FLIP}), {:.3} % of pixels \
             above {BAD_PIXEL_FLIP} (max {:.3} %). Wrote {} and {}. If the change is intended, {regenerate}",
            golden_path.display(),
            100.0 * bad,
            100.0 * MAX_BAD_FRACTION,
            actual_path.display(),
            diff_path.display()
        );
    }
    let _ = std::fs::remove_file(&actual_path);
    let _ = std::fs::remove_file(&diff_path);
}

/// Tolerance of [`srgb_target_matches_golden`]: mean FLIP ≤ 0.02 and ≤ 0.5 %
/// of pixels above [`BAD_PIXEL_FLIP`]. Looser than the goldens' because on an
/// `*Srgb` target egui blends text edges in linear light and colours round
/// through the hardware encoder (±1 level); a broken path (double or missing
/// gamma) gives a mean FLIP above 0.1.
const SRGB_MAX_MEAN_FLIP: f32 = 0.02;
/// See [`SRGB_MAX_MEAN_FLIP`].
const SRGB_MAX_BAD_FRACTION: f32 = 0.005;

/// The on-screen path: window surfaces usually have an `*Srgb` format, where
/// the shaders hand linear colour to the hardware encoder. It must look like
/// the same frame rendered through the (faster) plain Unorm target that made
/// the goldens.
#[test]
fn srgb_target_matches_golden() {
    let mut r = match OffscreenRenderer::with_target_format(
        SIZE[0],
        SIZE[1],
        RendererOptions::default(),
        wgpu::TextureFormat::Rgba8UnormSrgb,
    ) {
        Ok(r) => r,
        Err(e) => panic!("screenshot tests need a wgpu adapter: {e}"),
    };
    let actual = r
        .render_png(&scene(), &rac_override(), CameraKind::Chase)
        .expect("render");
    let reference = renderer()
        .render_png(&scene(), &rac_override(), CameraKind::Chase)
        .expect("render");
    let (mean, bad, _) = flip(&reference, &actual);
    eprintln!(
        "srgb target: mean FLIP {mean:.5}, {:.3} % pixels > {BAD_PIXEL_FLIP}",
        100.0 * bad
    );
    assert!(
        mean <= SRGB_MAX_MEAN_FLIP && bad <= SRGB_MAX_BAD_FRACTION,
        "an Rgba8UnormSrgb target differs from an Rgba8Unorm one: mean FLIP {mean:.5} (max \
         {SRGB_MAX_MEAN_FLIP}), {:.3} % bad pixels (max {:.1} %)",
        100.0 * bad,
        100.0 * SRGB_MAX_BAD_FRACTION
    );
}

#[test]
fn straight_road_at_rest_driver() {
    check(
        "straight_rest_driver",
        CameraKind::Driver,
        straight_at_rest(),
    );
}

#[test]
fn mid_lane_change_driver() {
    check("lane_change_driver", CameraKind::Driver, mid_lane_change());
}

#[test]
fn rac_override_chase() {
    // Also exercises the caller's HUD content: a message and an extra overlay.
    let messages = ["REPLAY  run 3 of 8".to_owned()];
    let extra = |ctx: &egui::Context| {
        let p = ctx.layer_painter(egui::LayerId::new(
            egui::Order::Foreground,
            egui::Id::unique("screenshot-extra"),
        ));
        let at = ctx.content_rect().left_bottom() + egui::vec2(240.0, -20.0);
        p.text(
            at,
            egui::Align2::LEFT_BOTTOM,
            "debug: extra overlay",
            egui::FontId::proportional(18.0),
            egui::Color32::YELLOW,
        );
    };
    let hud = HudOptions {
        messages: &messages,
        extra: Some(&extra),
        ..Default::default()
    };
    check_with("rac_override_chase", CameraKind::Chase, rac_override(), hud);
}

#[test]
fn wheel_lift_chase() {
    check("wheel_lift_chase", CameraKind::Chase, tipping());
}

#[test]
fn rolled_over_chase() {
    check("rolled_over_chase", CameraKind::Chase, rolled_over());
}

/// The compare view: the controlled truck (RAC overriding, |R| held at the
/// threshold) solid, the same inputs without the RAC as a translucent ghost
/// tipping over beside it, both R bars labelled, and the timeline strip with
/// three override intervals, the ghost's wheel lift and its rollover.
fn compare_view() -> (Snapshot, CompareHud) {
    let controlled = Snapshot {
        psi: deg(-3.0),
        phi: deg(-6.5),
        a_y: -4.2,
        rollover_coefficient: -0.9,
        mode: SteeringMode::Override,
        ..base(19.6, 424.0, 0.9)
    };
    let controlled = steer(controlled, deg(-58.0), deg(-12.0));
    let ghost = Snapshot {
        psi: deg(-9.0),
        phi: deg(-9.0),
        tip_angle: deg(-24.0),
        rollover_coefficient: -1.0,
        phase: ContactPhase::Tipping,
        wheel_lift: true,
        controller_active: false,
        epsilon: None,
        ..base(19.6, 423.0, 0.2)
    };
    let ghost = steer(ghost, deg(-58.0), deg(-58.0));
    let hud = CompareHud {
        controlled,
        uncontrolled: ghost,
        solid_is_controlled: true,
        controlled_label: "RAC ON, rac-discrete".into(),
        uncontrolled_label: "RAC OFF (ghost)".into(),
        timeline: Timeline {
            end: 29.7,
            overrides: vec![(18.93, 19.12), (19.46, 19.85), (20.0, 20.03)],
            ghost_lift: Some(19.15),
            ghost_rollover: Some(20.47),
        },
    };
    (controlled, hud)
}

#[test]
fn compare_view_chase() {
    let (solid, hud) = compare_view();
    let options = HudOptions {
        compare: Some(&hud),
        ..Default::default()
    };
    check_with("compare_view_chase", CameraKind::Chase, solid, options);
}
