//! Row padding of texture → buffer copies (`COPY_BYTES_PER_ROW_ALIGNMENT`).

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
