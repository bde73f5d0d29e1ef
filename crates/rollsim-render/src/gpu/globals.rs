//! The per-frame uniform block (`Globals` in `shaders/scene.wgsl`).

use glam::Vec3;

use crate::camera::Camera;
use crate::palette::scene as col;

/// Distance scale of the fog \[m]: fog = 1 − exp(−(d / FOG_DISTANCE)²).
pub const FOG_DISTANCE: f32 = 1100.0;

/// The shader's fog coefficient k for fog = 1 − 2^(−k d²).
pub fn fog_coefficient() -> f32 {
    std::f32::consts::LOG2_E / (FOG_DISTANCE * FOG_DISTANCE)
}

/// Unit vector towards the sun: high, behind and to the left of a truck
/// driving along +x, so the chase view sees lit rear, left and top faces.
pub fn sun_direction() -> Vec3 {
    Vec3::new(-0.45, 0.5, 0.75).normalize()
}

/// Mirror of the WGSL `Globals` struct (std140-compatible: only vec4 and mat4).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Globals {
    /// World → clip.
    pub view_proj: [[f32; 4]; 4],
    /// Eye position (w = 1).
    pub camera_pos: [f32; 4],
    /// Towards the sun (w = 0).
    pub sun_dir: [f32; 4],
    /// Fog colour = sky at the horizon (gamma-encoded).
    pub sky_horizon: [f32; 4],
    /// x: fog coefficient ([`fog_coefficient`]); y, z, w unused.
    pub params: [f32; 4],
}

impl Globals {
    /// Uniforms for `camera` on a target of `aspect` = width / height.
    pub fn new(camera: &Camera, aspect: f32) -> Self {
        let vp = camera.view_proj(aspect);
        Globals {
            view_proj: vp.to_cols_array_2d(),
            camera_pos: camera.eye.extend(1.0).to_array(),
            sun_dir: sun_direction().extend(0.0).to_array(),
            sky_horizon: col::sky_horizon(),
            params: [fog_coefficient(), 0.0, 0.0, 0.0],
        }
    }
}
