//! Size-dependent attachments of the scene pass: depth and, with MSAA, the
//! multisampled colour buffer that resolves into the caller's target.

use super::DEPTH_FORMAT;

/// Depth (and MSAA colour) textures for one size.
#[derive(Debug)]
pub struct Targets {
    /// Size in pixels.
    pub size: [u32; 2],
    /// Depth buffer view.
    pub depth: wgpu::TextureView,
    /// Multisampled colour view when `samples > 1`.
    pub msaa_color: Option<wgpu::TextureView>,
}

impl Targets {
    /// Creates the attachments.
    pub fn new(
        device: &wgpu::Device,
        size: [u32; 2],
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> Self {
        let extent = wgpu::Extent3d {
            width: size[0].max(1),
            height: size[1].max(1),
            depth_or_array_layers: 1,
        };
        let make = |label, format, samples| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        Targets {
            size,
            depth: make("rollsim depth", DEPTH_FORMAT, samples),
            msaa_color: (samples > 1).then(|| make("rollsim msaa colour", format, samples)),
        }
    }
}
