//! Mesh buffers: the library of unit meshes (uploaded once) and the static
//! world mesh of the current course (uploaded when the course changes).

use std::ops::Range;

use wgpu::util::DeviceExt;

use crate::mesh::{self, Band, Mesh};
use crate::palette::scene as col;
use crate::scene::{self, DrawList, MeshKind};
use rollsim_core::world::Course;

/// Segments around a wheel.
pub const WHEEL_SEGMENTS: u32 = 18;
/// Segments around a traffic cone.
pub const PYLON_SEGMENTS: u32 = 16;
/// Segments around a tree crown.
pub const TREE_SEGMENTS: u32 = 8;

/// Where one mesh lies in the shared buffers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshRange {
    /// Index range.
    pub indices: Range<u32>,
    /// Added to every index.
    pub base_vertex: i32,
}

/// The unit meshes instances refer to, in one vertex and one index buffer.
#[derive(Debug)]
pub struct GeometryLibrary {
    /// Vertices of all meshes.
    pub vertices: wgpu::Buffer,
    /// Indices of all meshes (u32).
    pub indices: wgpu::Buffer,
    ranges: Vec<(MeshKind, MeshRange)>,
}

/// The banded traffic cone: orange, a white band, orange.
pub fn pylon_mesh() -> Mesh {
    let bands = [
        Band {
            z0: 0.0,
            z1: 0.38,
            color: col::cone(),
        },
        Band {
            z0: 0.38,
            z1: 0.62,
            color: col::cone_band(),
        },
        Band {
            z0: 0.62,
            z1: 1.0,
            color: col::cone(),
        },
    ];
    mesh::cone(PYLON_SEGMENTS, &bands, col::cone())
}

/// Elevations of the sky dome's rings \[rad]: dense near the horizon where the
/// gradient changes fastest, down to −20° below it (beyond the ground's edge).
const SKY_RINGS: [f32; 11] = [
    -0.35,
    0.0,
    0.02,
    0.05,
    0.1,
    0.18,
    0.3,
    0.5,
    0.8,
    1.2,
    std::f32::consts::FRAC_PI_2,
];

/// The sky: horizon colour at and below the horizon, blending to the zenith
/// colour with √(sin elevation). Colours are gamma-encoded (drawn unlit).
pub fn sky_dome() -> Mesh {
    let (h, z) = (col::sky_horizon(), col::sky_zenith());
    mesh::sky_dome(24, &SKY_RINGS, |e| {
        let t = e.max(0.0).sin().sqrt();
        let mix = |i: usize| h[i] + (z[i] - h[i]) * t;
        [mix(0), mix(1), mix(2), 1.0]
    })
}

fn library_meshes() -> Vec<(MeshKind, Mesh)> {
    let tree = [Band {
        z0: 0.0,
        z1: 1.0,
        color: col::white(),
    }];
    vec![
        (MeshKind::Box, mesh::unit_box()),
        (
            MeshKind::Wheel,
            mesh::wheel(WHEEL_SEGMENTS, 0.55, col::tyre(), col::rim()),
        ),
        (MeshKind::Pylon, pylon_mesh()),
        (
            MeshKind::Cone,
            mesh::cone(TREE_SEGMENTS, &tree, col::white()),
        ),
        (MeshKind::Shadow, mesh::unit_quad()),
        (MeshKind::Sky, sky_dome()),
    ]
}

impl GeometryLibrary {
    /// Builds and uploads the unit meshes.
    pub fn new(device: &wgpu::Device) -> Self {
        let mut all = Mesh::new();
        let mut ranges = Vec::new();
        for (kind, m) in library_meshes() {
            let base_vertex = all.vertices.len() as i32;
            let start = all.indices.len() as u32;
            all.vertices.extend_from_slice(&m.vertices);
            all.indices.extend_from_slice(&m.indices);
            ranges.push((
                kind,
                MeshRange {
                    indices: start..all.indices.len() as u32,
                    base_vertex,
                },
            ));
        }
        let (vertices, indices) = upload(device, "rollsim library", &all);
        GeometryLibrary {
            vertices,
            indices,
            ranges,
        }
    }

    /// Where `kind` lies in the buffers.
    pub fn range(&self, kind: MeshKind) -> MeshRange {
        self.ranges
            .iter()
            .find(|(k, _)| *k == kind)
            .map(|(_, r)| r.clone())
            .unwrap_or(MeshRange {
                indices: 0..0,
                base_vertex: 0,
            })
    }
}

fn upload(device: &wgpu::Device, label: &str, m: &Mesh) -> (wgpu::Buffer, wgpu::Buffer) {
    let v = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(&m.vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let i = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(&m.indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    (v, i)
}

/// The static world of one course on the GPU.
#[derive(Debug)]
pub struct WorldGeometry {
    /// The course it was built from (to detect changes).
    pub course: Course,
    /// Ground layers' vertices.
    pub vertices: wgpu::Buffer,
    /// Ground layers' indices.
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub index_count: u32,
    /// Posts and trees.
    pub statics: DrawList,
}

impl WorldGeometry {
    /// Builds and uploads the world of `course`.
    pub fn new(device: &wgpu::Device, course: &Course) -> Self {
        let m = scene::world_mesh(course);
        let (vertices, indices) = upload(device, "rollsim world", &m);
        WorldGeometry {
            course: course.clone(),
            vertices,
            indices,
            index_count: m.indices.len() as u32,
            statics: scene::static_instances(course),
        }
    }
}
