//! The window and its GPU, shared by the drive (`window.rs`) and the
//! compare view (`compare_window.rs`): the display check, the adapter and
//! present path, the device, presenter and renderer, frame pacing, and the
//! render thread's priority.

use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use rollsim_core::sim::{SceneInfo, Snapshot};
use rollsim_render::{Camera, Frame, HudOptions, Renderer};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::Window;

use super::present::{FrameLimit, PresentPath, Presenter, ShmPresenter, SwapchainPresenter};

/// Errors a user can act on before any window opens.
pub fn check_display() -> anyhow::Result<()> {
    let has = ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|x| !x.is_empty()));
    if !has {
        anyhow::bail!(
            "rollsim drive needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set).\n\
             Without one, run the course headless with `rollsim run SCENARIO` (telemetry and summary) \
             or render frames with `rollsim render SCENARIO --at 10,15 --out DIR`; \
             for a virtual display, start `Xvfb :99 &` and set DISPLAY=:99."
        );
    }
    Ok(())
}

/// A window with its GPU device, presenter and renderer.
pub(crate) struct Gpu {
    pub(crate) window: Arc<Window>,
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    pub(crate) presenter: Presenter,
    pub(crate) renderer: Renderer,
    /// Adapter and present path, in words (two lines).
    pub(crate) adapter: String,
    /// Frames are paced to this period (see [`FrameLimit`]).
    pub(crate) frame_period: Option<Duration>,
    pub(crate) next_frame: Instant,
}

impl Gpu {
    /// Renders `scene` at `snap` through `camera` with the HUD `hud` into the
    /// next target and presents it. `Ok(false)`: no target was available
    /// (nothing drawn this time).
    pub(crate) fn draw(
        &mut self,
        scene: &SceneInfo,
        snap: &Snapshot,
        camera: Camera,
        hud: HudOptions<'_>,
    ) -> anyhow::Result<bool> {
        let Some(target) = self.presenter.acquire(&self.device) else {
            return Ok(false);
        };
        self.renderer.render(
            scene,
            snap,
            Frame {
                camera: Some(camera),
                hud,
                egui_input: None,
            },
            &target.view,
        );
        self.presenter
            .present(&self.window, &self.device, &self.queue, target)?;
        Ok(true)
    }

    /// Width / height of the frames drawn.
    pub(crate) fn aspect(&self) -> f32 {
        let [w, h] = self.presenter.size();
        w as f32 / h.max(1) as f32
    }

    /// Follows a window resize: the presenter's targets and the renderer's
    /// size (at least 1×1 pixels).
    pub(crate) fn resize(&mut self, size: winit::dpi::PhysicalSize<u32>) -> anyhow::Result<()> {
        self.presenter
            .resize(&self.device, [size.width.max(1), size.height.max(1)])?;
        self.renderer.resize(self.presenter.size());
        Ok(())
    }

    /// Asks for the next redraw when the frame pacing allows it (call from
    /// `about_to_wait`): frame k at t0 + k·period, so the mean rate is the
    /// target whenever the renderer keeps up; more than a period behind, it
    /// starts afresh instead of bursting.
    pub(crate) fn pace(&mut self, event_loop: &ActiveEventLoop) {
        let Some(period) = self.frame_period else {
            self.window.request_redraw();
            return;
        };
        let now = Instant::now();
        if now >= self.next_frame {
            self.next_frame += period;
            if self.next_frame + period < now {
                self.next_frame = now + period;
            }
            self.window.request_redraw();
        }
        event_loop.set_control_flow(ControlFlow::WaitUntil(self.next_frame));
    }
}

/// Opens a window of `size` titled `title` and the GPU device, presenter and
/// renderer that draw into it (the present path from `present`, frames paced
/// by `max_fps`).
pub(crate) fn open_gpu(
    event_loop: &ActiveEventLoop,
    title: &str,
    size: [u32; 2],
    present: PresentPath,
    max_fps: FrameLimit,
) -> anyhow::Result<Gpu> {
    let attrs = Window::default_attributes()
        .with_title(title)
        .with_inner_size(winit::dpi::PhysicalSize::new(size[0], size[1]));
    let window = Arc::new(
        event_loop
            .create_window(attrs)
            .context("cannot open a window")?,
    );
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let power_preference =
        wgpu::PowerPreference::from_env().unwrap_or(wgpu::PowerPreference::HighPerformance);
    // Which adapter would serve us? Its kind decides the present path
    // (see `present`): a CPU rasteriser presents through shared memory.
    let probe = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|e| anyhow::anyhow!("{}: {e}", rollsim_render::NO_ADAPTER_HELP))?;
    let path = present.resolve(probe.get_info().device_type);
    let size = window.inner_size();
    let size = [size.width.max(1), size.height.max(1)];
    let (adapter, surface) = match path {
        PresentPath::Shm => (probe, None),
        _ => {
            drop(probe);
            let surface = instance
                .create_surface(window.clone())
                .context("cannot create a wgpu surface for the window")?;
            let adapter =
                pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference,
                    force_fallback_adapter: false,
                    compatible_surface: Some(&surface),
                    apply_limit_buckets: false,
                }))
                .map_err(|e| anyhow::anyhow!("{}: {e}", rollsim_render::NO_ADAPTER_HELP))?;
            (adapter, Some(surface))
        }
    };
    let info = adapter.get_info();
    let (device, queue) = rollsim_render::offscreen::request_device(&adapter, "rollsim window")
        .context("cannot open the GPU device")?;
    let presenter = match surface {
        Some(surface) => {
            Presenter::Swapchain(SwapchainPresenter::new(surface, &adapter, &device, size)?)
        }
        None => Presenter::Shm(ShmPresenter::new(window.clone(), &device, size)?),
    };
    let renderer = Renderer::new(&device, &queue, presenter.format(), presenter.size());
    let refresh = window
        .current_monitor()
        .and_then(|m| m.refresh_rate_millihertz())
        .unwrap_or(0);
    let frame_period = max_fps.period(presenter.path(), refresh);
    let adapter = format!(
        "{} ({:?}, {:?})\npresent: {}, {}",
        info.name,
        info.device_type,
        info.backend,
        presenter.path().name(),
        match frame_period {
            Some(p) => format!("paced to {:.1} Hz", 1.0 / p.as_secs_f64()),
            None if presenter.path() == PresentPath::Swapchain => "vsync".to_owned(),
            None => "unpaced".to_owned(),
        }
    );
    Ok(Gpu {
        window,
        device,
        queue,
        presenter,
        renderer,
        adapter,
        frame_period,
        next_frame: Instant::now(),
    })
}

/// Raises the nice value of the calling thread (Linux: per thread) by 5.
pub(crate) fn lower_render_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority on the calling thread (who = 0) has no memory effects.
    unsafe {
        let current = libc::getpriority(libc::PRIO_PROCESS, 0);
        libc::setpriority(libc::PRIO_PROCESS, 0, (current + 5).min(19));
    }
}
