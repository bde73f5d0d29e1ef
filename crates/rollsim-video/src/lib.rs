//! Video files of rendered frames: H.264 in MP4 (Cisco's OpenH264, built
//! from source, no system library) or an animated GIF.
//!
//! The renderer hands RGBA frames of one size to a [`VideoWriter`]; the file
//! name's extension picks the format ([`VideoFormat::from_path`]). Frames
//! are shown at a constant rate, `fps` per second, so a video of `n` frames
//! lasts `n / fps` seconds.
//!
//! ```
//! use rollsim_video::VideoWriter;
//! let path = std::env::temp_dir().join("rollsim_video_doc.mp4");
//! let mut video = VideoWriter::create(&path, 64, 48, 30)?;
//! for k in 0..30u8 {
//!     video.push(&vec![k * 8; 64 * 48 * 4])?;
//! }
//! let written = video.finish()?;
//! assert_eq!(written.frames, 30);
//! assert!((written.duration_s - 1.0).abs() < 1e-9);
//! # std::fs::remove_file(&path).ok();
//! # Ok::<(), rollsim_video::VideoError>(())
//! ```

mod error;
mod gif;
mod h264;

use std::path::{Path, PathBuf};

pub use error::VideoError;

/// Frame rates a video may have \[1/s].
pub const FPS_RANGE: std::ops::RangeInclusive<u32> = 1..=120;

/// The frame rate of `--video` unless `--fps` says otherwise \[1/s].
pub const DEFAULT_FPS: u32 = 30;

/// The container and codec of a video file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VideoFormat {
    /// H.264 (constrained baseline profile) in an MP4 container: plays in
    /// every browser, presentation program and video player.
    Mp4,
    /// An animated GIF (256 colours a frame, looping): for pages where MP4
    /// will not play. Much larger than the MP4; GIF delays are whole
    /// hundredths of a second, so 30 fps plays at 1/0.03 s ≈ 33 fps.
    Gif,
}

impl VideoFormat {
    /// The format a file name asks for: `.mp4` or `.gif` (any case).
    pub fn from_path(path: &Path) -> Result<Self, VideoError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("mp4") => Ok(VideoFormat::Mp4),
            Some("gif") => Ok(VideoFormat::Gif),
            _ => Err(VideoError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }

    /// The format's name as the docs write it.
    pub fn name(self) -> &'static str {
        match self {
            VideoFormat::Mp4 => "MP4 (H.264)",
            VideoFormat::Gif => "GIF",
        }
    }
}

/// What [`VideoWriter::finish`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct VideoSummary {
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: VideoFormat,
    /// Frame width \[px].
    pub width: u32,
    /// Frame height \[px].
    pub height: u32,
    /// Frames in the file.
    pub frames: u64,
    /// Frames per second \[1/s].
    pub fps: u32,
    /// How long it plays: frames / fps \[s].
    pub duration_s: f64,
    /// Size of the file \[bytes].
    pub bytes: u64,
}

/// The encoder behind a [`VideoWriter`].
enum Sink {
    Mp4(Box<h264::Mp4Sink>),
    Gif(gif::GifSink),
}

/// Writes RGBA frames of one size into a video file at a constant frame rate.
/// `Send`: it may encode on a thread of its own.
pub struct VideoWriter {
    sink: Sink,
    path: PathBuf,
    format: VideoFormat,
    width: u32,
    height: u32,
    fps: u32,
    frames: u64,
}

impl VideoWriter {
    /// Creates `path` (its extension picks the format) for frames of
    /// `width`×`height` pixels shown at `fps` frames per second. Checks
    /// everything it can before the first frame: the format, the frame rate
    /// ([`FPS_RANGE`]), even sides for H.264, and that the file can be created.
    pub fn create(path: &Path, width: u32, height: u32, fps: u32) -> Result<Self, VideoError> {
        let format = VideoFormat::from_path(path)?;
        if !FPS_RANGE.contains(&fps) {
            return Err(VideoError::FrameRate {
                path: path.to_path_buf(),
                fps,
            });
        }
        let sink = match format {
            VideoFormat::Mp4 => {
                Sink::Mp4(Box::new(h264::Mp4Sink::create(path, width, height, fps)?))
            }
            VideoFormat::Gif => Sink::Gif(gif::GifSink::create(path, fps)?),
        };
        Ok(VideoWriter {
            sink,
            path: path.to_path_buf(),
            format,
            width,
            height,
            fps,
            frames: 0,
        })
    }

    /// Appends one frame: `rgba` holds width × height pixels, 4 bytes each
    /// (R, G, B, A; alpha ignored), rows top to bottom.
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), VideoError> {
        let expected = self.width as usize * self.height as usize * 4;
        if rgba.len() != expected {
            return Err(VideoError::FrameSize {
                path: self.path.clone(),
                index: self.frames,
                got: rgba.len(),
                expected,
                width: self.width,
                height: self.height,
            });
        }
        match &mut self.sink {
            Sink::Mp4(s) => s.push(rgba, self.frames)?,
            Sink::Gif(s) => s.push(rgba, self.width, self.height, self.frames)?,
        }
        self.frames += 1;
        Ok(())
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Finishes the file (the MP4's index, the GIF's trailer) and says what
    /// was written. A video without frames is an error.
    pub fn finish(self) -> Result<VideoSummary, VideoError> {
        if self.frames == 0 {
            return Err(VideoError::Empty { path: self.path });
        }
        match self.sink {
            Sink::Mp4(s) => s.finish()?,
            Sink::Gif(s) => s.finish()?,
        }
        let bytes = std::fs::metadata(&self.path)
            .map_err(|source| VideoError::Io {
                path: self.path.clone(),
                source,
            })?
            .len();
        Ok(VideoSummary {
            width: self.width,
            height: self.height,
            path: self.path,
            format: self.format,
            frames: self.frames,
            fps: self.fps,
            duration_s: self.frames as f64 / f64::from(self.fps),
            bytes,
        })
    }
}
