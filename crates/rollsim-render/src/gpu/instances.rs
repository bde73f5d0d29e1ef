//! One growable instance buffer, rewritten every frame.

use crate::scene::{DrawList, Instance, MeshKind};
use std::ops::Range;

/// Draw order of the instanced meshes.
pub const KINDS: [MeshKind; 6] = [
    MeshKind::Shadow,
    MeshKind::Box,
    MeshKind::Wheel,
    MeshKind::Pylon,
    MeshKind::Cone,
    MeshKind::Sky,
];

/// The GPU instance buffer and where each mesh kind's instances lie in it.
/// Instance 0 is the identity (for the world mesh).
#[derive(Debug)]
pub struct InstanceBuffer {
    buffer: GrowableBuffer<Instance>,
    staging: Vec<Instance>,
    ranges: [Range<u32>; 6],
    ghost: [Range<u32>; 6],
}

fn identity() -> Instance {
    Instance::new(glam::Affine3A::IDENTITY, glam::Vec3::ONE, [1.0; 4])
}

impl InstanceBuffer {
    /// A buffer with room for `capacity` instances (grows on demand).
    pub fn new(device: &wgpu::Device, capacity: usize) -> Self {
        let capacity = capacity.max(64);
        InstanceBuffer {
            buffer: GrowableBuffer::new(device, "rollsim instances", capacity),
            staging: Vec::with_capacity(capacity),
            ranges: Default::default(),
            ghost: Default::default(),
        }
    }

    /// Uploads the identity instance followed by `lists` (concatenated per
    /// mesh kind in [`KINDS`] order), then the translucent `ghost` list.
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        lists: &[&DrawList],
        ghost: &DrawList,
    ) {
        self.staging.clear();
        self.staging.push(identity());
        for (k, kind) in KINDS.iter().enumerate() {
            let start = self.staging.len() as u32;
            for l in lists {
                self.staging.extend_from_slice(l.of(*kind));
            }
            self.ranges[k] = start..self.staging.len() as u32;
        }
        for (k, kind) in KINDS.iter().enumerate() {
            let start = self.staging.len() as u32;
            self.staging.extend_from_slice(ghost.of(*kind));
            self.ghost[k] = start..self.staging.len() as u32;
        }
        self.buffer.upload(device, queue, &self.staging);
    }

    /// Instance range of the translucent `kind` from the last upload.
    pub fn ghost_range(&self, kind: MeshKind) -> Range<u32> {
        let k = KINDS.iter().position(|k| *k == kind).unwrap_or(0);
        self.ghost[k].clone()
    }

    /// The buffer to bind at vertex slot 1.
    pub fn buffer(&self) -> &wgpu::Buffer {
        self.buffer.buffer()
    }

    /// Instance range of `kind` from the last upload.
    pub fn range(&self, kind: MeshKind) -> Range<u32> {
        let k = KINDS.iter().position(|k| *k == kind).unwrap_or(0);
        self.ranges[k].clone()
    }
}

/// A growable vertex buffer of plain instances, rewritten every frame.
#[derive(Debug)]
pub struct GrowableBuffer<T: bytemuck::Pod> {
    buffer: wgpu::Buffer,
    capacity: usize,
    len: usize,
    label: &'static str,
    _t: std::marker::PhantomData<T>,
}

impl<T: bytemuck::Pod> GrowableBuffer<T> {
    /// A buffer with room for `capacity` items.
    pub fn new(device: &wgpu::Device, label: &'static str, capacity: usize) -> Self {
        let capacity = capacity.max(16);
        GrowableBuffer {
            buffer: Self::create(device, label, capacity),
            capacity,
            len: 0,
            label,
            _t: std::marker::PhantomData,
        }
    }

    fn create(device: &wgpu::Device, label: &'static str, capacity: usize) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (capacity * std::mem::size_of::<T>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Replaces the contents with `items` (grows the buffer if needed).
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, items: &[T]) {
        if items.len() > self.capacity {
            self.capacity = items.len().next_power_of_two();
            self.buffer = Self::create(device, self.label, self.capacity);
        }
        self.len = items.len();
        if !items.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(items));
        }
    }

    /// Number of items of the last upload.
    pub fn len(&self) -> u32 {
        self.len as u32
    }

    /// Whether the last upload was empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The buffer.
    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }
}
