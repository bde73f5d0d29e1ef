//! PNG files of rendered frames (`render`, `replay --out`).

use std::path::Path;

use anyhow::Context;

/// Writes `img` as PNG with fast compression.
pub fn write_png(path: &Path, img: &image::RgbaImage) -> anyhow::Result<()> {
    use image::ImageEncoder;
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let encoder = image::codecs::png::PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Adaptive,
    );
    encoder
        .write_image(
            img.as_raw(),
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgba8,
        )
        .with_context(|| format!("cannot write {}", path.display()))
}
