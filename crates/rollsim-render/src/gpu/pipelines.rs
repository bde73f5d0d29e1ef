//! The three scene pipelines (sky, ground layers, solid meshes) and the
//! uniform buffer and bind group they share. Built once per renderer.

use std::mem::size_of;

use super::globals::Globals;
use super::DEPTH_FORMAT;
use crate::hud::plates::PlateInstance;
use crate::mesh::Vertex;
use crate::scene::Instance;

/// Pipelines and the uniform binding of the scene pass, in draw order:
/// ground, decal, solid, sky, plates.
#[derive(Debug)]
pub struct ScenePipelines {
    /// Flat, opaque ground layers in painter's order: depth always passes and
    /// is written (they lie under everything else).
    pub ground: wgpu::RenderPipeline,
    /// Ground decals (shadows): unlit, multiply the colour below, no depth write.
    pub decal: wgpu::RenderPipeline,
    /// Opaque meshes with depth test and back-face culling.
    pub solid: wgpu::RenderPipeline,
    /// Translucent meshes (the compare view's ghost truck): alpha-blended,
    /// depth-tested against the scene, no depth write; drawn after the sky.
    pub ghost: wgpu::RenderPipeline,
    /// Vertex-coloured sky dome near the far plane, drawn after the scene so
    /// only pixels nothing else covers are shaded.
    pub sky: wgpu::RenderPipeline,
    /// Opaque screen-space HUD plates, drawn over everything.
    pub plates: wgpu::RenderPipeline,
    /// Uniform buffer holding [`Globals`].
    pub globals: wgpu::Buffer,
    /// Bind group 0.
    pub bind_group: wgpu::BindGroup,
}

const VERTEX_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
const PLATE_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];
const INSTANCE_ATTRS: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![
    3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4, 7 => Float32x4, 8 => Float32x4
];

fn mesh_buffers() -> [Option<wgpu::VertexBufferLayout<'static>>; 2] {
    [
        Some(wgpu::VertexBufferLayout {
            array_stride: size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &VERTEX_ATTRS,
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: size_of::<Instance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &INSTANCE_ATTRS,
        }),
    ]
}

/// Multiplies the target by the fragment colour. Darkening by a factor k in
/// gamma space is (nearly) darkening by k^2.2 in linear space, so a decal looks
/// the same on Unorm and `*Srgb` targets (alpha blending would not).
const MULTIPLY: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::Src,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

struct PipelineSpec<'a> {
    label: &'a str,
    vs: &'a str,
    fs: &'a str,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    cull: Option<wgpu::Face>,
    depth_write: bool,
    depth_compare: wgpu::CompareFunction,
    blend: Option<wgpu::BlendState>,
}

impl ScenePipelines {
    /// Creates the pipelines for colour `format` and `samples` MSAA samples.
    /// For an `*Srgb` format the shaders hand linear values to the hardware
    /// encoder; otherwise they write gamma-encoded values directly (cheapest on
    /// CPU rasterisers).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, samples: u32) -> Self {
        let constants = [("SRGB_TARGET", if format.is_srgb() { 1.0 } else { 0.0 })];
        let options = || wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("rollsim scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(crate::shaders::SCENE_WGSL.into()),
        });
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("rollsim globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<Globals>() as u64),
                },
                count: None,
            }],
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("rollsim globals"),
            size: size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("rollsim globals"),
            layout: &bgl,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("rollsim scene"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let make = |spec: PipelineSpec<'_>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(spec.label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(spec.vs),
                    compilation_options: options(),
                    buffers: spec.buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: spec.cull,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(spec.depth_write),
                    depth_compare: Some(spec.depth_compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(spec.fs),
                    compilation_options: options(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: spec.blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let buffers = mesh_buffers();
        let ground = make(PipelineSpec {
            label: "rollsim ground",
            vs: "vs_mesh",
            fs: "fs_flat",
            buffers: &buffers,
            cull: None,
            depth_write: true,
            depth_compare: wgpu::CompareFunction::Always,
            blend: None,
        });
        let decal = make(PipelineSpec {
            label: "rollsim decal",
            vs: "vs_unlit",
            fs: "fs_flat",
            buffers: &buffers,
            cull: None,
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Always,
            blend: Some(MULTIPLY),
        });
        let solid = make(PipelineSpec {
            label: "rollsim solid",
            vs: "vs_mesh",
            fs: "fs_flat",
            buffers: &buffers,
            cull: Some(wgpu::Face::Back),
            depth_write: true,
            depth_compare: wgpu::CompareFunction::Less,
            blend: None,
        });
        let ghost = make(PipelineSpec {
            label: "rollsim ghost",
            vs: "vs_mesh",
            fs: "fs_flat",
            buffers: &buffers,
            cull: Some(wgpu::Face::Back),
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Less,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
        });
        let sky = make(PipelineSpec {
            label: "rollsim sky",
            vs: "vs_unlit",
            fs: "fs_flat",
            buffers: &buffers,
            cull: None,
            depth_write: false,
            depth_compare: wgpu::CompareFunction::LessEqual,
            blend: None,
        });
        let plate_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: size_of::<PlateInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &PLATE_ATTRS,
        })];
        let plates = make(PipelineSpec {
            label: "rollsim hud plates",
            vs: "vs_plate",
            fs: "fs_flat",
            buffers: &plate_buffers,
            cull: None,
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Always,
            blend: None,
        });
        ScenePipelines {
            ground,
            decal,
            solid,
            ghost,
            sky,
            plates,
            globals,
            bind_group,
        }
    }
}
