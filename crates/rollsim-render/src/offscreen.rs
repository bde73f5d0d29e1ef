//! Headless rendering: its own wgpu instance, adapter and device (no surface),
//! an sRGB target texture and a reused read-back buffer.

use rollsim_core::sim::{SceneInfo, Snapshot};

use crate::camera::{Camera, CameraKind};
use crate::error::RenderError;
use crate::readback::{unpad_rows, ReadbackTexture};
use crate::renderer::{Frame, Renderer, RendererOptions};

/// Colour format of the off-screen target. Not `*Srgb`: the shaders write
/// gamma-encoded values, so the bytes read back are the PNG's sRGB bytes and
/// the CPU rasteriser does no per-pixel conversion or sRGB blending.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// A [`Renderer`] drawing into its own texture and reading frames back as images.
#[derive(Debug)]
pub struct OffscreenRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter_info: wgpu::AdapterInfo,
    renderer: Renderer,
    target: ReadbackTexture,
}

/// Creates an instance (backends from `WGPU_BACKEND`, default all), and asks
/// for an adapter (the high-performance one unless `WGPU_POWER_PREF` says
/// otherwise: a real GPU before a CPU rasteriser) and a device. Any failure to find an adapter becomes
/// [`RenderError::NoAdapter`] with the installation help.
pub fn create_device() -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue), RenderError> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference:
            wgpu::PowerPreference::from_env().unwrap_or(wgpu::PowerPreference::HighPerformance),
        force_fallback_adapter: false,
        compatible_surface: None,
        ..Default::default()
    }))
    .map_err(|e| RenderError::no_adapter(e.to_string()))?;
    let (device, queue) = request_device(&adapter, "rollsim offscreen")?;
    Ok((adapter, device, queue))
}

/// Asks `adapter` for a device labelled `label` with the downlevel default
/// limits raised to the adapter's texture sizes
/// (`Limits::downlevel_defaults().using_resolution(adapter.limits())`).
pub fn request_device(
    adapter: &wgpu::Adapter,
    label: &str,
) -> Result<(wgpu::Device, wgpu::Queue), RenderError> {
    let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some(label),
        required_limits: limits,
        ..Default::default()
    }))
    .map_err(|source| {
        let info = adapter.get_info();
        RenderError::RequestDevice {
            adapter: format!("{} ({:?})", info.name, info.backend),
            source,
        }
    })
}

impl OffscreenRenderer {
    /// An off-screen renderer of `width` × `height` pixels with default options.
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        Self::with_options(width, height, RendererOptions::default())
    }

    /// An off-screen renderer with explicit options.
    pub fn with_options(
        width: u32,
        height: u32,
        options: RendererOptions,
    ) -> Result<Self, RenderError> {
        Self::with_target_format(width, height, options, OFFSCREEN_FORMAT)
    }

    /// An off-screen renderer drawing into `format`: [`OFFSCREEN_FORMAT`]
    /// (fastest on CPU rasterisers) or `Rgba8UnormSrgb`, the kind of format a
    /// window surface usually has (to test that path headless). Either way the
    /// image read back holds sRGB-encoded bytes.
    pub fn with_target_format(
        width: u32,
        height: u32,
        options: RendererOptions,
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        if !matches!(
            format,
            wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb
        ) {
            return Err(RenderError::UnsupportedFormat(format));
        }
        let (adapter, device, queue) = create_device()?;
        let max = device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::InvalidSize { width, height, max });
        }
        let size = [width, height];
        let renderer = Renderer::with_options(&device, &queue, format, size, options);
        let target = ReadbackTexture::new(&device, "rollsim offscreen", size, format);
        Ok(OffscreenRenderer {
            device,
            queue,
            adapter_info: adapter.get_info(),
            renderer,
            target,
        })
    }

    /// The adapter in use (name, backend, driver).
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.adapter_info
    }

    /// Image size \[width, height].
    pub fn size(&self) -> [u32; 2] {
        self.target.size()
    }

    /// The inner renderer.
    pub fn renderer_mut(&mut self) -> &mut Renderer {
        &mut self.renderer
    }

    /// Renders `snapshot` from the built-in camera `camera` with the default
    /// HUD and reads it back.
    pub fn render_png(
        &mut self,
        scene: &SceneInfo,
        snapshot: &Snapshot,
        camera: CameraKind,
    ) -> Result<image::RgbaImage, RenderError> {
        let frame = Frame {
            camera: Some(Camera::for_kind(camera, scene, snapshot)),
            ..Default::default()
        };
        self.render_frame(scene, snapshot, frame)
    }

    /// Renders with full control over camera and HUD and reads the frame back.
    pub fn render_frame(
        &mut self,
        scene: &SceneInfo,
        snapshot: &Snapshot,
        frame: Frame<'_>,
    ) -> Result<image::RgbaImage, RenderError> {
        self.renderer
            .render(scene, snapshot, frame, self.target.view());
        self.read_back()
    }

    fn read_back(&self) -> Result<image::RgbaImage, RenderError> {
        let [width, height] = self.target.size();
        let stride = self.target.stride() as usize;
        let mut pixels = Vec::new();
        self.target.read(&self.device, &self.queue, |data| {
            unpad_rows(
                data,
                width as usize * 4,
                stride,
                height as usize,
                &mut pixels,
            )
        })?;
        image::RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| RenderError::Readback("image buffer has the wrong size".to_owned()))
    }
}
