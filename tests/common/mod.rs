//! Helpers shared by the windowed tests (`drive_threads.rs`, `compare_window.rs`).

/// Reads an XWD screenshot (ZPixmap, 24/32 bits per pixel) into RGB pixels.
pub fn parse_xwd(data: &[u8]) -> (u32, u32, Vec<[u8; 3]>) {
    let be = |i: usize| u32::from_be_bytes(data[4 * i..4 * i + 4].try_into().unwrap());
    let header = be(0) as usize;
    let (w, h) = (be(4), be(5));
    let byte_order = be(7);
    let bpp = be(11) as usize;
    let bpl = be(12) as usize;
    let ncolors = be(19) as usize;
    assert!(bpp == 32 || bpp == 24, "unexpected XWD depth {bpp}");
    let start = header + 12 * ncolors;
    let mut px = Vec::with_capacity((w * h) as usize);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let o = start + y * bpl + x * bpp / 8;
            let b = &data[o..o + 3];
            px.push(if byte_order == 0 {
                [b[2], b[1], b[0]]
            } else {
                [b[0], b[1], b[2]]
            });
        }
    }
    (w, h, px)
}
