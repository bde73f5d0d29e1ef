//! GPU resources of the scene pass: uniforms, pipelines, mesh buffers,
//! instance buffer and render targets. Created once and reused every frame.

pub mod geometry;
pub mod globals;
pub mod instances;
pub mod pipelines;
pub mod targets;

/// Format of the depth buffer.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
