//! Animated GIF: each frame quantised to 256 colours (NeuQuant), looping.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};

use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};

use crate::VideoError;

/// NeuQuant's speed, 1 (best colours, slowest) ..= 30 (fastest).
const QUANTISER_SPEED: i32 = 20;

/// The file, shared with the encoder so that `finish` can flush it and see
/// the error (the encoder writes its trailer when dropped).
#[derive(Clone)]
struct Shared(Arc<Mutex<BufWriter<File>>>);

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .flush()
    }
}

/// A GIF file being written, frame by frame.
pub(crate) struct GifSink {
    path: PathBuf,
    delay: Delay,
    file: Shared,
    encoder: GifEncoder<Shared>,
}

fn container(path: &Path, e: impl std::fmt::Display) -> VideoError {
    VideoError::Container {
        path: path.to_path_buf(),
        format: "GIF",
        message: e.to_string(),
    }
}

impl GifSink {
    pub(crate) fn create(path: &Path, fps: u32) -> Result<Self, VideoError> {
        let file = File::create(path).map_err(|source| VideoError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let file = Shared(Arc::new(Mutex::new(BufWriter::new(file))));
        let mut encoder = GifEncoder::new_with_speed(file.clone(), QUANTISER_SPEED);
        encoder
            .set_repeat(Repeat::Infinite)
            .map_err(|e| container(path, e))?;
        Ok(GifSink {
            path: path.to_path_buf(),
            delay: Delay::from_numer_denom_ms(1000, fps),
            file,
            encoder,
        })
    }

    pub(crate) fn push(
        &mut self,
        rgba: &[u8],
        width: u32,
        height: u32,
        _index: u64,
    ) -> Result<(), VideoError> {
        let mut img = RgbaImage::from_raw(width, height, rgba.to_vec())
            .ok_or_else(|| container(&self.path, "frame buffer of the wrong size"))?;
        // GIF transparency would show the page through the scene: opaque.
        img.pixels_mut().for_each(|p| p.0[3] = 255);
        self.encoder
            .encode_frame(Frame::from_parts(img, 0, 0, self.delay))
            .map_err(|e| container(&self.path, e))
    }

    pub(crate) fn finish(self) -> Result<(), VideoError> {
        let GifSink {
            path,
            mut file,
            encoder,
            ..
        } = self;
        drop(encoder); // writes the trailer
        file.flush()
            .map_err(|source| VideoError::Io { path, source })
    }
}
