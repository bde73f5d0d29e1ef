//! The one error type of this crate: each variant names the file and what went wrong.

use std::path::PathBuf;

/// What can go wrong writing a video file.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// The file name does not end in an extension this crate writes.
    #[error("{}: unknown video format: the file name must end in .mp4 (H.264) or .gif", path.display())]
    UnknownFormat {
        /// The file asked for.
        path: PathBuf,
    },
    /// H.264 with 4:2:0 chroma needs even sides.
    #[error("{}: H.264 needs an even width and height, got {width}x{height} (use e.g. --size {}x{})", path.display(), width + width % 2, height + height % 2)]
    OddSize {
        /// The file asked for.
        path: PathBuf,
        /// Width asked for \[px].
        width: u32,
        /// Height asked for \[px].
        height: u32,
    },
    /// OpenH264 encodes at most 3840×2160 (or 2160×3840).
    #[error("{}: H.264 here encodes at most 3840x2160, got {width}x{height}", path.display())]
    TooLarge {
        /// The file asked for.
        path: PathBuf,
        /// Width asked for \[px].
        width: u32,
        /// Height asked for \[px].
        height: u32,
    },
    /// A frame rate outside [`FPS_RANGE`](crate::FPS_RANGE).
    #[error("{}: frame rate {fps} fps: must be a whole number in {}..={}", path.display(), crate::FPS_RANGE.start(), crate::FPS_RANGE.end())]
    FrameRate {
        /// The file asked for.
        path: PathBuf,
        /// The rate asked for \[1/s].
        fps: u32,
    },
    /// A frame whose pixel buffer does not match the video's size.
    #[error("{}: frame {index} has {got} bytes, expected {expected} ({width}x{height} RGBA)", path.display())]
    FrameSize {
        /// The file being written.
        path: PathBuf,
        /// Index of the frame (0 = first).
        index: u64,
        /// Bytes given.
        got: usize,
        /// Bytes expected (width × height × 4).
        expected: usize,
        /// Video width \[px].
        width: u32,
        /// Video height \[px].
        height: u32,
    },
    /// Creating or writing the file failed.
    #[error("{}: cannot write: {source}", path.display())]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The H.264 encoder refused a frame.
    #[error("{}: H.264 encoder failed at frame {index}: {message}", path.display())]
    Encode {
        /// The file being written.
        path: PathBuf,
        /// Index of the frame (0 = first).
        index: u64,
        /// The encoder's words.
        message: String,
    },
    /// The container (MP4 or GIF) could not be written.
    #[error("{}: cannot write the {format} container: {message}", path.display())]
    Container {
        /// The file being written.
        path: PathBuf,
        /// "MP4" or "GIF".
        format: &'static str,
        /// The muxer's words.
        message: String,
    },
    /// `finish` on a video without frames.
    #[error("{}: no frames were written: a video needs at least one", path.display())]
    Empty {
        /// The file asked for.
        path: PathBuf,
    },
}
