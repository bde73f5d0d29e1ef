//! Reading a rendered texture back to the CPU, and the row padding of
//! texture → buffer copies (`COPY_BYTES_PER_ROW_ALIGNMENT`).

use crate::RenderError;

/// A 2-D colour texture (4 bytes per pixel) and a `MAP_READ | COPY_DST`
/// buffer of `stride × height` bytes to read it back through.
pub struct ReadbackTarget<'a> {
    /// The texture (usage `COPY_SRC`).
    pub texture: &'a wgpu::Texture,
    /// The buffer the pixels are copied into.
    pub buffer: &'a wgpu::Buffer,
    /// Bytes per row in `buffer` ([`padded_bytes_per_row`]).
    pub stride: u32,
    /// \[width, height] in pixels.
    pub size: [u32; 2],
}

/// Copies the texture into the buffer, waits for the GPU, and calls `read`
/// with the mapped bytes (rows `stride` apart); unmaps before returning.
pub fn read_texture<R>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    target: ReadbackTarget<'_>,
    read: impl FnOnce(&[u8]) -> R,
) -> Result<R, RenderError> {
    let [width, height] = target.size;
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("rollsim readback"),
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: target.texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: target.buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(target.stride),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    queue.submit(std::iter::once(encoder.finish()));
    let slice = target.buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    let err = |e: &dyn std::fmt::Display| RenderError::Readback(e.to_string());
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| err(&e))?;
    rx.recv().map_err(|e| err(&e))?.map_err(|e| err(&e))?;
    let result = slice.get_mapped_range().map(|data| read(&data));
    target.buffer.unmap();
    result.map_err(|e| err(&e))
}

/// An owned render target to read back: a 2-D colour texture of 4 bytes per
/// pixel (usage `RENDER_ATTACHMENT | COPY_SRC`), a view of it, and a
/// `MAP_READ | COPY_DST` buffer of `stride × height` bytes.
#[derive(Debug)]
pub struct ReadbackTexture {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    buffer: wgpu::Buffer,
    stride: u32,
    size: [u32; 2],
}

impl ReadbackTexture {
    /// A target of `size` \[width, height] pixels in `format` (4 bytes per
    /// pixel); the texture is labelled `"{label} target"`, the buffer
    /// `"{label} readback"`.
    pub fn new(
        device: &wgpu::Device,
        label: &str,
        size: [u32; 2],
        format: wgpu::TextureFormat,
    ) -> Self {
        debug_assert_eq!(format.block_copy_size(None), Some(4));
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(&format!("{label} target")),
            size: wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let stride = padded_bytes_per_row(size[0], 4);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(&format!("{label} readback")),
            size: stride as u64 * size[1] as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ReadbackTexture {
            texture,
            view,
            buffer,
            stride,
            size,
        }
    }

    /// The texture.
    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }

    /// The view to render into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Bytes per row of the data [`Self::read`] hands over.
    pub fn stride(&self) -> u32 {
        self.stride
    }

    /// \[width, height] in pixels.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// Reads the texture back ([`read_texture`]): `read` gets the mapped
    /// bytes, rows [`Self::stride`] apart.
    pub fn read<R>(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        read: impl FnOnce(&[u8]) -> R,
    ) -> Result<R, RenderError> {
        read_texture(
            device,
            queue,
            ReadbackTarget {
                texture: &self.texture,
                buffer: &self.buffer,
                stride: self.stride,
                size: self.size,
            },
            read,
        )
    }
}

/// Bytes per row of a copy of `width` pixels of `bytes_per_pixel`, rounded up
/// to [`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`] (256).
pub fn padded_bytes_per_row(width: u32, bytes_per_pixel: u32) -> u32 {
    let unpadded = width * bytes_per_pixel;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    unpadded.div_ceil(align) * align
}

/// Copies `height` rows of `row_bytes` from `padded` (rows `stride` apart)
/// into `out` (tightly packed), reusing its allocation.
pub fn unpad_rows(
    padded: &[u8],
    row_bytes: usize,
    stride: usize,
    height: usize,
    out: &mut Vec<u8>,
) {
    out.clear();
    out.reserve(row_bytes * height);
    for row in padded.chunks(stride).take(height) {
        out.extend_from_slice(&row[..row_bytes]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_rounds_up_to_256() {
        assert_eq!(padded_bytes_per_row(64, 4), 256);
        assert_eq!(padded_bytes_per_row(65, 4), 512);
        assert_eq!(padded_bytes_per_row(1280, 4), 5120);
        assert_eq!(padded_bytes_per_row(1, 4), 256);
        assert_eq!(padded_bytes_per_row(100, 4), 512);
    }

    #[test]
    fn unpadding_drops_the_row_tails() {
        // 2 rows of 3 bytes, stride 5.
        let padded = [1, 2, 3, 0, 0, 4, 5, 6, 0, 0];
        let mut out = vec![9; 20];
        unpad_rows(&padded, 3, 5, 2, &mut out);
        assert_eq!(out, vec![1, 2, 3, 4, 5, 6]);
    }
}
