//! The egui pass: runs the HUD (and the caller's extra content) through egui,
//! uploads texture and mesh changes, and paints over the scene.

use rollsim_core::sim::{SceneInfo, Snapshot};

use crate::hud::{self, layout::HudLayout, HudOptions};

/// What the egui pass needs to know about the frame's HUD.
#[derive(Clone, Copy, Debug)]
pub struct HudFrame<'a> {
    /// Layout in points, shared with the plates.
    pub layout: &'a HudLayout,
    /// Pixels per point.
    pub pixels_per_point: f32,
    /// The caller's options.
    pub options: &'a HudOptions<'a>,
}

/// egui context and its wgpu renderer.
pub struct Overlay {
    ctx: egui::Context,
    renderer: egui_wgpu::Renderer,
}

impl std::fmt::Debug for Overlay {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Overlay").finish_non_exhaustive()
    }
}

impl Overlay {
    /// An overlay drawing into targets of `format`, with the shipped fonts and
    /// predictable output (no dithering, software texture filtering).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let ctx = egui::Context::default();
        ctx.set_fonts(crate::fonts::font_definitions());
        ctx.set_visuals(egui::Visuals::dark());
        // No MSAA, no dithering, glyph filtering in the shader.
        let options = egui_wgpu::RendererOptions::PREDICTABLE;
        let renderer = egui_wgpu::Renderer::new(device, format, options);
        Overlay { ctx, renderer }
    }

    /// The egui context (for callers that keep egui state, e.g. menus).
    pub fn context(&self) -> &egui::Context {
        &self.ctx
    }

    /// Runs one egui pass and records its render pass into `encoder`, loading
    /// (not clearing) `target`. Returns the command buffers of egui paint
    /// callbacks (submit them before `encoder`) and egui's platform output.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: [u32; 2],
        scene: &SceneInfo,
        snapshot: &Snapshot,
        hud_frame: &HudFrame<'_>,
        input: Option<egui::RawInput>,
    ) -> (Vec<wgpu::CommandBuffer>, egui::PlatformOutput) {
        let ppp = hud_frame.pixels_per_point;
        let opts = hud_frame.options;
        let mut raw = input.unwrap_or_default();
        let points = egui::vec2(size[0] as f32 / ppp, size[1] as f32 / ppp);
        raw.screen_rect = Some(egui::Rect::from_min_size(egui::Pos2::ZERO, points));
        // Deterministic: the only clock egui sees is the simulation's.
        raw.time = Some(snapshot.t);
        raw.predicted_dt = 1.0 / 30.0;
        // A square-ish glyph atlas (egui makes it as wide as allowed): far better
        // texel locality on CPU rasterisers than a 16384-wide strip.
        raw.max_texture_side = Some((device.limits().max_texture_dimension_2d as usize).min(2048));
        raw.viewports
            .entry(egui::ViewportId::ROOT)
            .or_default()
            .native_pixels_per_point = Some(ppp);
        let egui::FullOutput {
            platform_output,
            mut textures_delta,
            shapes,
            pixels_per_point,
            ..
        } = self.ctx.run_pass(raw, |ctx| {
            if opts.enabled {
                hud::draw(ctx, hud_frame.layout, scene, snapshot, opts);
            }
            if let Some(extra) = opts.extra {
                extra(ctx);
            }
        });
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point,
        };
        let prims = self.ctx.tessellate(shapes, pixels_per_point);
        for (id, deltas) in &textures_delta.set {
            for delta in deltas {
                self.renderer.update_texture(device, queue, *id, delta);
            }
        }
        let callbacks = self
            .renderer
            .update_buffers(device, queue, encoder, &prims, &screen);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("rollsim hud"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: target,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Load,
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            self.renderer.render(&mut pass, &prims, &screen);
        }
        for id in &textures_delta.free {
            self.renderer.free_texture(id);
        }
        // Every delta has been applied or freed above.
        textures_delta.clear();
        (callbacks, platform_output)
    }
}
