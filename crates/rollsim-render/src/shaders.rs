//! WGSL sources from the top-level `shaders/` folder.

/// Scene shader: vertex entry points `vs_mesh` (lit: ground, solid meshes),
/// `vs_unlit` (sky, decals) and `vs_plate` (HUD plates); one fragment entry
/// point `fs_flat`.
pub const SCENE_WGSL: &str = include_str!("../../../shaders/scene.wgsl");
