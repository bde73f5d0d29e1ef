//! The on-screen/off-screen agnostic renderer: draws the scene and the HUD of
//! one [`Snapshot`] into any texture view the caller provides (a winit surface
//! texture, or the off-screen target of [`crate::OffscreenRenderer`]).

use rollsim_core::sim::{SceneInfo, Snapshot};

use crate::camera::Camera;
use crate::gpu::geometry::{GeometryLibrary, WorldGeometry};
use crate::gpu::globals::Globals;
use crate::gpu::instances::GrowableBuffer;
use crate::gpu::instances::InstanceBuffer;
use crate::gpu::pipelines::ScenePipelines;
use crate::gpu::targets::Targets;
use crate::hud::layout::{auto_pixels_per_point, HudLayout};
use crate::hud::plates::{self, Plate, PlateInstance};
use crate::hud::HudOptions;
use crate::overlay::{HudFrame, Overlay};
use crate::scene::{self, DrawList, MeshKind};

/// Construction options of a [`Renderer`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RendererOptions {
    /// MSAA samples of the scene pass: 1 = off, anything above = 4×. The HUD
    /// is not multisampled (egui anti-aliases by feathering).
    pub msaa_samples: u32,
}

impl Default for RendererOptions {
    /// No MSAA: on lavapipe 4× MSAA more than doubles the frame time (see the
    /// bench); a windowed app on a real GPU may ask for 4.
    fn default() -> Self {
        RendererOptions { msaa_samples: 1 }
    }
}

/// What to draw in one frame besides the scene and the snapshot.
#[derive(Debug, Default)]
pub struct Frame<'a> {
    /// The camera (see [`Camera::for_kind`], or blend your own).
    pub camera: Option<Camera>,
    /// HUD options, messages and extra egui content.
    pub hud: HudOptions<'a>,
    /// egui input events for interactive extra content (menus); `None` for a
    /// passive HUD. Its `screen_rect` and `time` are overwritten.
    pub egui_input: Option<egui::RawInput>,
}

/// Draws scene + HUD into a caller-provided target; owns every GPU resource
/// it needs and reuses them from frame to frame.
#[derive(Debug)]
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    format: wgpu::TextureFormat,
    samples: u32,
    pipelines: ScenePipelines,
    library: GeometryLibrary,
    world: Option<WorldGeometry>,
    instances: InstanceBuffer,
    draw_list: DrawList,
    ghost_list: DrawList,
    targets: Targets,
    overlay: Overlay,
    plates: Vec<Plate>,
    plate_instances: Vec<PlateInstance>,
    plate_buffer: GrowableBuffer<PlateInstance>,
}

impl Renderer {
    /// A renderer for targets of `target_format` and `size` = \[width, height]
    /// pixels, with [`RendererOptions::default`].
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target_format: wgpu::TextureFormat,
        size: [u32; 2],
    ) -> Self {
        Self::with_options(
            device,
            queue,
            target_format,
            size,
            RendererOptions::default(),
        )
    }

    /// A renderer with explicit options.
    pub fn with_options(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target_format: wgpu::TextureFormat,
        size: [u32; 2],
        options: RendererOptions,
    ) -> Self {
        let samples = supported_samples(options.msaa_samples);
        Renderer {
            device: device.clone(),
            queue: queue.clone(),
            format: target_format,
            samples,
            pipelines: ScenePipelines::new(device, target_format, samples),
            library: GeometryLibrary::new(device),
            world: None,
            instances: InstanceBuffer::new(device, 512),
            draw_list: DrawList::default(),
            ghost_list: DrawList::default(),
            targets: Targets::new(device, size, target_format, samples),
            overlay: Overlay::new(device, target_format),
            plates: Vec::new(),
            plate_instances: Vec::new(),
            plate_buffer: GrowableBuffer::new(device, "rollsim hud plates", 64),
        }
    }

    /// Current target size \[width, height].
    pub fn size(&self) -> [u32; 2] {
        self.targets.size
    }

    /// The colour format targets must have.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// MSAA samples actually used (the request, if the device supports it, else 1).
    pub fn msaa_samples(&self) -> u32 {
        self.samples
    }

    /// The egui context of the HUD (for callers that keep egui state).
    pub fn egui_context(&self) -> &egui::Context {
        self.overlay.context()
    }

    /// Adapts to a new target size (recreates depth/MSAA buffers if it changed).
    pub fn resize(&mut self, size: [u32; 2]) {
        if size != self.targets.size {
            self.targets = Targets::new(&self.device, size, self.format, self.samples);
        }
    }

    /// Draws `snapshot` of `scene` with the HUD into `target` (a view of a
    /// texture of [`Self::format`] and [`Self::size`]) and submits the work.
    /// The camera defaults to the driver's view. Returns egui's platform
    /// output (cursor, clipboard) for interactive callers.
    pub fn render(
        &mut self,
        scene: &SceneInfo,
        snapshot: &Snapshot,
        frame: Frame<'_>,
        target: &wgpu::TextureView,
    ) -> egui::PlatformOutput {
        let camera = frame
            .camera
            .unwrap_or_else(|| Camera::driver(scene, snapshot));
        // Taken out for the frame (so `self` stays borrowable) and put back below.
        let world = match self.world.take() {
            Some(w) if w.course == scene.course => w,
            _ => WorldGeometry::new(&self.device, &scene.course),
        };
        self.draw_list.clear();
        scene::frame_instances(&mut self.draw_list, scene, snapshot, camera.show_vehicle);
        self.draw_list.sky.push(scene::sky_instance(&camera));
        self.ghost_list.clear();
        if let (Some(c), true) = (frame.hud.compare, camera.show_vehicle) {
            scene::push_ghost(
                &mut self.ghost_list,
                &mut self.draw_list,
                scene,
                c.translucent(),
            );
        }
        self.instances.upload(
            &self.device,
            &self.queue,
            &[&world.statics, &self.draw_list],
            &self.ghost_list,
        );
        let size = self.targets.size;
        let aspect = size[0].max(1) as f32 / size[1].max(1) as f32;
        let globals = Globals::new(&camera, aspect);
        self.queue
            .write_buffer(&self.pipelines.globals, 0, bytemuck::bytes_of(&globals));

        let ppp = frame
            .hud
            .pixels_per_point
            .unwrap_or_else(|| auto_pixels_per_point(size))
            .max(0.1);
        let points = [size[0] as f32 / ppp, size[1] as f32 / ppp];
        // The HUD shows the controlled truck in the compare view, whichever is solid.
        let hud_snapshot = frame.hud.compare.map_or(*snapshot, |c| c.controlled);
        let layout = match frame.hud.compare {
            Some(_) => HudLayout::compare(points),
            None => HudLayout::new(points),
        };
        self.plates.clear();
        if frame.hud.enabled {
            plates::plates(&layout, &hud_snapshot, &mut self.plates);
            if let Some(c) = frame.hud.compare {
                plates::compare_plates(&layout, c, &mut self.plates);
            }
        }
        self.plate_instances.clear();
        self.plate_instances
            .extend(self.plates.iter().map(|p| PlateInstance::new(p, size, ppp)));
        self.plate_buffer
            .upload(&self.device, &self.queue, &self.plate_instances);

        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("rollsim frame"),
            });
        self.encode_scene(&mut encoder, target, &world);
        self.world = Some(world);
        let hud = HudFrame {
            layout: &layout,
            pixels_per_point: ppp,
            options: &frame.hud,
        };
        let (callbacks, platform) = self.overlay.encode(
            &self.device,
            &self.queue,
            &mut encoder,
            target,
            size,
            scene,
            &hud_snapshot,
            &hud,
            frame.egui_input,
        );
        self.queue.submit(
            callbacks
                .into_iter()
                .chain(std::iter::once(encoder.finish())),
        );
        platform
    }

    fn encode_scene(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        world: &WorldGeometry,
    ) {
        let (view, resolve) = match &self.targets.msaa_color {
            Some(msaa) => (msaa, Some(target)),
            None => (target, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("rollsim scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    // The sky fills what the scene leaves; clearing is cheap and
                    // keeps uninitialised memory out of the picture.
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: if resolve.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let p = &self.pipelines;
        pass.set_bind_group(0, &p.bind_group, &[]);
        // Ground layers in painter's order, then decals.
        pass.set_pipeline(&p.ground);
        pass.set_vertex_buffer(1, self.instances.buffer().slice(..));
        pass.set_vertex_buffer(0, world.vertices.slice(..));
        pass.set_index_buffer(world.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..world.index_count, 0, 0..1);
        pass.set_vertex_buffer(0, self.library.vertices.slice(..));
        pass.set_index_buffer(self.library.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.set_pipeline(&p.decal);
        self.draw_kind(&mut pass, MeshKind::Shadow);
        // Solid meshes.
        pass.set_pipeline(&p.solid);
        for kind in [
            MeshKind::Box,
            MeshKind::Wheel,
            MeshKind::Pylon,
            MeshKind::Cone,
        ] {
            self.draw_kind(&mut pass, kind);
        }
        // Sky, only where nothing was drawn (depth still at the far plane).
        pass.set_pipeline(&p.sky);
        self.draw_kind(&mut pass, MeshKind::Sky);
        // The translucent truck over the finished scene.
        pass.set_pipeline(&p.ghost);
        for kind in [MeshKind::Box, MeshKind::Wheel] {
            let instances = self.instances.ghost_range(kind);
            if !instances.is_empty() {
                let mesh = self.library.range(kind);
                pass.draw_indexed(mesh.indices, mesh.base_vertex, instances);
            }
        }
        // HUD plates over everything; egui adds text and lines in its own pass.
        if !self.plate_buffer.is_empty() {
            pass.set_pipeline(&p.plates);
            pass.set_vertex_buffer(0, self.plate_buffer.buffer().slice(..));
            pass.draw(0..6, 0..self.plate_buffer.len());
        }
    }

    fn draw_kind(&self, pass: &mut wgpu::RenderPass<'_>, kind: MeshKind) {
        let instances = self.instances.range(kind);
        if instances.is_empty() {
            return;
        }
        let mesh = self.library.range(kind);
        pass.draw_indexed(mesh.indices, mesh.base_vertex, instances);
    }
}

/// 1 for `requested` ≤ 1, else 4: WebGPU guarantees 4× MSAA for every
/// renderable colour format and for the depth format; other counts are not portable.
fn supported_samples(requested: u32) -> u32 {
    if requested <= 1 {
        1
    } else {
        4
    }
}
