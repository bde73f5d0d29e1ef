//! How a rendered frame reaches the window.
//!
//! * [`PresentPath::Swapchain`]: the wgpu surface (Vulkan/GL swapchain), the
//!   right path on a real GPU.
//! * [`PresentPath::Shm`]: the frame is drawn into an off-screen texture, read
//!   back and handed to the display server through shared memory
//!   (`softbuffer`: MIT-SHM on X11, `wl_shm` on Wayland).
//!
//! Why the second path exists: Mesa's software Vulkan driver (lavapipe, up to
//! at least 22.3) presents to X11 with a plain `PutImage`, i.e. 3.7 MB per
//! 1280×720 frame through the X socket. The X server reads each request in
//! one long kernel section that cannot be preempted (measured with ftrace
//! under Xvfb: up to 2.3 ms during which even a SCHED_FIFO physics thread on
//! that CPU waits), which made 1–8 % of the 1 kHz physics steps late. With
//! shared memory the server copies the pixels in user space, where the
//! physics thread preempts it at once. [`PresentPath::Auto`] picks the shared
//! memory path for CPU adapters and the swapchain for GPUs.

use std::num::NonZeroU32;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context as _;
use rollsim_render::readback::ReadbackTexture;
use winit::window::Window;

/// Which presentation path `rollsim drive` uses (`--present`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum PresentPath {
    /// Shared memory for CPU adapters (lavapipe, llvmpipe), swapchain otherwise.
    #[default]
    Auto,
    /// The wgpu surface swapchain.
    Swapchain,
    /// Off-screen render, read back, shared-memory blit.
    Shm,
}

impl std::str::FromStr for PresentPath {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Self::Auto),
            "swapchain" => Ok(Self::Swapchain),
            "shm" => Ok(Self::Shm),
            other => Err(format!(
                "unknown present path '{other}': allowed are auto, swapchain, shm"
            )),
        }
    }
}

impl PresentPath {
    /// The path to use on an adapter of `device_type`.
    pub fn resolve(self, device_type: wgpu::DeviceType) -> PresentPath {
        match self {
            PresentPath::Auto if device_type == wgpu::DeviceType::Cpu => PresentPath::Shm,
            PresentPath::Auto => PresentPath::Swapchain,
            p => p,
        }
    }

    /// Its name, as `--present` spells it.
    pub fn name(self) -> &'static str {
        match self {
            PresentPath::Auto => "auto",
            PresentPath::Swapchain => "swapchain",
            PresentPath::Shm => "shm",
        }
    }
}

/// The frame-rate limit of `rollsim drive` (`--max-fps`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum FrameLimit {
    /// The display's refresh rate: the swapchain's vsync, or on the
    /// shared-memory path (no vsync) frames paced to the monitor's refresh
    /// rate (60 Hz where the display reports none, as Xvfb).
    #[default]
    Display,
    /// As fast as the renderer goes (shared-memory path; the swapchain keeps vsync).
    Unlimited,
    /// At most this many frames per second, on either path.
    Hz(f64),
}

impl std::str::FromStr for FrameLimit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "display" => Ok(Self::Display),
            "unlimited" => Ok(Self::Unlimited),
            n => match n.parse::<f64>() {
                Ok(hz) if hz.is_finite() && (1.0..=1000.0).contains(&hz) => Ok(Self::Hz(hz)),
                _ => Err(format!(
                    "'{n}': allowed are display, unlimited or a rate in frames per second from 1 to 1000"
                )),
            },
        }
    }
}

impl FrameLimit {
    /// The pacing period for `path` on a display refreshing at
    /// `refresh_millihertz` (0: unknown); `None`: no pacing by us.
    pub fn period(self, path: PresentPath, refresh_millihertz: u32) -> Option<Duration> {
        match (self, path) {
            (FrameLimit::Hz(hz), _) => Some(Duration::from_secs_f64(1.0 / hz)),
            (FrameLimit::Display, PresentPath::Shm) => {
                let hz = if refresh_millihertz > 0 {
                    refresh_millihertz as f64 / 1000.0
                } else {
                    60.0
                };
                Some(Duration::from_secs_f64(1.0 / hz))
            }
            _ => None,
        }
    }
}

/// The texture format the shared-memory path renders into: its bytes are
/// B, G, R, A, i.e. little-endian `0xAARRGGBB`, one mask away from the
/// `0x00RRGGBB` words the display server takes.
pub const SHM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Bgra8Unorm;

/// Copies `height` rows of `width` BGRA pixels from `src` (rows `stride`
/// bytes apart, as a texture → buffer copy pads them) into `dst` as
/// `0x00RRGGBB` words (alpha cleared), tightly packed.
///
/// # Panics
/// If `src` or `dst` is too short for the given size (a programming error).
pub fn bgra_rows_to_xrgb(src: &[u8], stride: usize, width: usize, height: usize, dst: &mut [u32]) {
    assert!(stride >= width * 4, "stride shorter than a row");
    assert!(dst.len() >= width * height, "destination too small");
    if height > 0 {
        assert!(
            src.len() >= stride * (height - 1) + width * 4,
            "source too small"
        );
    }
    for (row, out) in dst.chunks_exact_mut(width).take(height).enumerate() {
        let line = &src[row * stride..row * stride + width * 4];
        for (px, o) in line.chunks_exact(4).zip(out.iter_mut()) {
            *o = u32::from_le_bytes([px[0], px[1], px[2], 0]);
        }
    }
}

/// A frame target handed to the renderer.
pub struct Target {
    /// The view to render into.
    pub view: wgpu::TextureView,
    surface_texture: Option<wgpu::SurfaceTexture>,
}

/// The wgpu surface swapchain.
pub struct SwapchainPresenter {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
}

/// Off-screen texture + read-back + shared-memory blit.
pub struct ShmPresenter {
    context_surface: softbuffer::Surface<Arc<Window>, Arc<Window>>,
    target: ReadbackTexture,
}

/// One of the two presentation paths, ready to use.
pub enum Presenter {
    /// See [`SwapchainPresenter`].
    Swapchain(SwapchainPresenter),
    /// See [`ShmPresenter`].
    Shm(ShmPresenter),
}

impl SwapchainPresenter {
    /// Configures `surface` for `adapter` at `size` (vsync, one frame queued).
    pub fn new(
        surface: wgpu::Surface<'static>,
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        size: [u32; 2],
    ) -> anyhow::Result<Self> {
        let mut config = surface
            .get_default_config(adapter, size[0].max(1), size[1].max(1))
            .context("the window surface is not supported by the adapter")?;
        let caps = surface.get_capabilities(adapter);
        if let Some(f) = caps.formats.iter().copied().find(|f| f.is_srgb()) {
            config.format = f;
        }
        config.present_mode = wgpu::PresentMode::AutoVsync;
        config.desired_maximum_frame_latency = 1;
        surface.configure(device, &config);
        Ok(SwapchainPresenter { surface, config })
    }
}

fn shm_target(device: &wgpu::Device, size: [u32; 2]) -> ReadbackTexture {
    ReadbackTexture::new(device, "rollsim shm", size, SHM_FORMAT)
}

impl ShmPresenter {
    /// A shared-memory presenter for `window` at `size`.
    pub fn new(window: Arc<Window>, device: &wgpu::Device, size: [u32; 2]) -> anyhow::Result<Self> {
        let context = softbuffer::Context::new(window.clone()).map_err(|e| {
            anyhow::anyhow!("cannot open the display for shared-memory presentation: {e}")
        })?;
        let context_surface = softbuffer::Surface::new(&context, window).map_err(|e| {
            anyhow::anyhow!("cannot create a shared-memory surface for the window: {e}")
        })?;
        let size = [size[0].max(1), size[1].max(1)];
        let mut p = ShmPresenter {
            context_surface,
            target: shm_target(device, size),
        };
        p.resize_buffer()?;
        Ok(p)
    }

    fn resize_buffer(&mut self) -> anyhow::Result<()> {
        let [width, height] = self.target.size();
        let (Some(w), Some(h)) = (NonZeroU32::new(width), NonZeroU32::new(height)) else {
            anyhow::bail!("window size {width}x{height} is empty");
        };
        self.context_surface
            .resize(w, h)
            .map_err(|e| anyhow::anyhow!("cannot resize the shared-memory surface: {e}"))
    }

    /// Copies the rendered texture to the display server.
    fn present(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> anyhow::Result<()> {
        let [width, height] = self.target.size();
        let stride = self.target.stride() as usize;
        let surface = &mut self.context_surface;
        self.target
            .read(device, queue, |data| -> anyhow::Result<()> {
                let mut buffer = surface
                    .buffer_mut()
                    .map_err(|e| anyhow::anyhow!("cannot get the shared-memory buffer: {e}"))?;
                bgra_rows_to_xrgb(
                    data,
                    stride,
                    width as usize,
                    height as usize,
                    &mut buffer[..],
                );
                buffer
                    .present()
                    .map_err(|e| anyhow::anyhow!("cannot present the frame: {e}"))
            })
            .map_err(|e| anyhow::anyhow!("cannot read the frame back: {e}"))?
    }
}

impl Presenter {
    /// Which path this is.
    pub fn path(&self) -> PresentPath {
        match self {
            Presenter::Swapchain(_) => PresentPath::Swapchain,
            Presenter::Shm(_) => PresentPath::Shm,
        }
    }

    /// The format frames are rendered in.
    pub fn format(&self) -> wgpu::TextureFormat {
        match self {
            Presenter::Swapchain(s) => s.config.format,
            Presenter::Shm(_) => SHM_FORMAT,
        }
    }

    /// The frame size \[px].
    pub fn size(&self) -> [u32; 2] {
        match self {
            Presenter::Swapchain(s) => [s.config.width, s.config.height],
            Presenter::Shm(s) => s.target.size(),
        }
    }

    /// Follows a window resize.
    pub fn resize(&mut self, device: &wgpu::Device, size: [u32; 2]) -> anyhow::Result<()> {
        let size = [size[0].max(1), size[1].max(1)];
        match self {
            Presenter::Swapchain(s) => {
                s.config.width = size[0];
                s.config.height = size[1];
                s.surface.configure(device, &s.config);
            }
            Presenter::Shm(s) => {
                s.target = shm_target(device, size);
                s.resize_buffer()?;
            }
        }
        Ok(())
    }

    /// The target of the next frame, or `None` when the swapchain has none
    /// to give now (it was reconfigured; try again next frame).
    pub fn acquire(&mut self, device: &wgpu::Device) -> Option<Target> {
        match self {
            Presenter::Swapchain(s) => {
                let frame = match s.surface.get_current_texture() {
                    wgpu::CurrentSurfaceTexture::Success(t)
                    | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
                    wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                        s.surface.configure(device, &s.config);
                        return None;
                    }
                    _ => return None,
                };
                let view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
                    format: Some(s.config.format),
                    ..Default::default()
                });
                Some(Target {
                    view,
                    surface_texture: Some(frame),
                })
            }
            Presenter::Shm(s) => Some(Target {
                view: s.target.view().clone(),
                surface_texture: None,
            }),
        }
    }

    /// Shows the frame rendered into `target`.
    pub fn present(
        &mut self,
        window: &Window,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: Target,
    ) -> anyhow::Result<()> {
        window.pre_present_notify();
        match self {
            Presenter::Swapchain(_) => {
                if let Some(t) = target.surface_texture {
                    queue.present(t);
                }
                Ok(())
            }
            Presenter::Shm(s) => s.present(device, queue),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_parse_and_resolve() {
        assert_eq!("auto".parse::<PresentPath>(), Ok(PresentPath::Auto));
        assert_eq!("shm".parse::<PresentPath>(), Ok(PresentPath::Shm));
        assert_eq!(
            "swapchain".parse::<PresentPath>(),
            Ok(PresentPath::Swapchain)
        );
        let e = "vsync".parse::<PresentPath>().unwrap_err();
        assert!(
            e.contains("'vsync'") && e.contains("auto, swapchain, shm"),
            "{e}"
        );
        assert_eq!(
            PresentPath::Auto.resolve(wgpu::DeviceType::Cpu),
            PresentPath::Shm
        );
        assert_eq!(
            PresentPath::Auto.resolve(wgpu::DeviceType::DiscreteGpu),
            PresentPath::Swapchain
        );
        assert_eq!(
            PresentPath::Swapchain.resolve(wgpu::DeviceType::Cpu),
            PresentPath::Swapchain
        );
        assert_eq!(
            PresentPath::Shm.resolve(wgpu::DeviceType::IntegratedGpu),
            PresentPath::Shm
        );
    }

    #[test]
    fn frame_limits_parse_and_pace() {
        assert_eq!("display".parse::<FrameLimit>(), Ok(FrameLimit::Display));
        assert_eq!("unlimited".parse::<FrameLimit>(), Ok(FrameLimit::Unlimited));
        assert_eq!("75".parse::<FrameLimit>(), Ok(FrameLimit::Hz(75.0)));
        for bad in ["0", "-5", "NaN", "inf", "2000", "fast"] {
            let e = bad.parse::<FrameLimit>().unwrap_err();
            assert!(e.contains(bad) && e.contains("allowed"), "{e}");
        }
        let ms = |d: Option<Duration>| d.map(|d| d.as_secs_f64() * 1e3);
        // The swapchain paces itself (vsync) unless a rate is asked for.
        assert_eq!(
            FrameLimit::Display.period(PresentPath::Swapchain, 60_000),
            None
        );
        assert_eq!(FrameLimit::Unlimited.period(PresentPath::Shm, 60_000), None);
        let p = ms(FrameLimit::Display.period(PresentPath::Shm, 144_000)).unwrap();
        assert!((p - 1000.0 / 144.0).abs() < 1e-6);
        // Unknown refresh rate (Xvfb): 60 Hz.
        let p = ms(FrameLimit::Display.period(PresentPath::Shm, 0)).unwrap();
        assert!((p - 1000.0 / 60.0).abs() < 1e-6);
        let p = ms(FrameLimit::Hz(30.0).period(PresentPath::Swapchain, 60_000)).unwrap();
        assert!((p - 1000.0 / 30.0).abs() < 1e-6);
    }

    #[test]
    fn bgra_becomes_xrgb_and_padding_is_dropped() {
        // 2×2 pixels, rows padded to 12 bytes; the padding bytes are 0xEE.
        let src = [
            0x01, 0x02, 0x03, 0xFF, 0x11, 0x12, 0x13, 0x80, 0xEE, 0xEE, 0xEE, 0xEE, //
            0x21, 0x22, 0x23, 0x00, 0x31, 0x32, 0x33, 0xFF, 0xEE, 0xEE, 0xEE, 0xEE,
        ];
        let mut dst = [0xDEAD_BEEFu32; 4];
        bgra_rows_to_xrgb(&src, 12, 2, 2, &mut dst);
        assert_eq!(dst, [0x0003_0201, 0x0013_1211, 0x0023_2221, 0x0033_3231]);
    }

    #[test]
    fn a_full_size_frame_keeps_every_pixel() {
        let (w, h) = (1280usize, 720usize);
        let stride = rollsim_render::readback::padded_bytes_per_row(w as u32, 4) as usize;
        let mut src = vec![0u8; stride * h];
        for y in 0..h {
            for x in 0..w {
                let i = y * stride + x * 4;
                src[i] = (x % 251) as u8; // B
                src[i + 1] = (y % 241) as u8; // G
                src[i + 2] = ((x + y) % 239) as u8; // R
                src[i + 3] = 0xFF;
            }
        }
        let mut dst = vec![0u32; w * h];
        bgra_rows_to_xrgb(&src, stride, w, h, &mut dst);
        for (y, x) in [(0, 0), (0, w - 1), (h - 1, 0), (h - 1, w - 1), (357, 911)] {
            let p = dst[y * w + x];
            assert_eq!(p >> 24, 0, "alpha byte must be cleared");
            assert_eq!((p >> 16) & 0xFF, ((x + y) % 239) as u32);
            assert_eq!((p >> 8) & 0xFF, (y % 241) as u32);
            assert_eq!(p & 0xFF, (x % 251) as u32);
        }
    }
}
