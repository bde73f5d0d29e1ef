//! WGSL sources from the top-level `shaders/` folder.

/// Sky and mesh shader (entry points `vs_sky`, `fs_sky`, `vs_mesh`, `fs_mesh`).
pub const SCENE_WGSL: &str = include_str!("../../../shaders/scene.wgsl");
