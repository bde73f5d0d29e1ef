//! One growable instance buffer, rewritten every frame.

use crate::scene::{DrawList, Instance, MeshKind};
use std::ops::Range;

/// Draw order of the instanced meshes.
pub const KINDS: [MeshKind; 5] = [
    MeshKind::Shadow,
    MeshKind::Box,
    MeshKind::Wheel,
    MeshKind::Pylon,
    MeshKind::Cone,
];

/// The GPU instance buffer and where each mesh kind's instances lie in it.
/// Instance 0 is the identity (for the world mesh).
#[derive(Debug)]
pub struct InstanceBuffer {
    buffer: wgpu::Buffer,
    capacity: usize,
    staging: Vec<Instance>,
    ranges: [Range<u32>; 5],
}

fn identity() -> Instance {
    Instance::new(glam::Affine3A::IDENTITY, glam::Vec3::ONE, [1.0; 4])
}

fn create(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("rollsim instances"),
        size: (capacity * std::mem::size_of::<Instance>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

impl InstanceBuffer {
    /// A buffer with room for `capacity` instances (grows on demand).
    pub fn new(device: &wgpu::Device, capacity: usize) -> Self {
        let capacity = capacity.max(64);
        InstanceBuffer {
            buffer: create(device, capacity),
            capacity,
            staging: Vec::with_capacity(capacity),
            ranges: Default::default(),
        }
    }

    /// Uploads the identity instance followed by `lists` (concatenated per
    /// mesh kind in [`KINDS`] order).
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, lists: &[&DrawList]) {
        self.staging.clear();
        self.staging.push(identity());
        for (k, kind) in KINDS.iter().enumerate() {
            let start = self.staging.len() as u32;
            for l in lists {
                self.staging.extend_from_slice(l.of(*kind));
            }
            self.ranges[k] = start..self.staging.len() as u32;
        }
        if self.staging.len() > self.capacity {
            self.capacity = self.staging.len().next_power_of_two();
            self.buffer = create(device, self.capacity);
        }
        queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(&self.staging));
    }

    /// The buffer to bind at vertex slot 1.
    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }

    /// Instance range of `kind` from the last upload.
    pub fn range(&self, kind: MeshKind) -> Range<u32> {
        let k = KINDS.iter().position(|k| *k == kind).unwrap_or(0);
        self.ranges[k].clone()
    }
}
