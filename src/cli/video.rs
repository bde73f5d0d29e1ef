//! `--video FILE` (and `--fps`) of `render` and `replay --compare`: the
//! rendered frames go into one video file ([`rollsim_video`]: `.mp4` is
//! H.264, `.gif` an animated GIF), encoded on a second thread while the
//! next frame renders, with a progress bar.

use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use rollsim_video::{VideoSummary, VideoWriter, DEFAULT_FPS};

/// The video options.
#[derive(clap::Args, Debug, Clone)]
pub struct VideoArgs {
    /// Write the frames into one video file, headless: FILE.mp4 (H.264,
    /// plays anywhere) or FILE.gif (for pages where MP4 will not play).
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// --video: frames per second of simulation time, 1..=120 [default: 30].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=120))]
    pub fps: Option<u32>,
}

impl VideoArgs {
    /// The frame rate: `--fps`, or [`DEFAULT_FPS`]; `--fps` without
    /// `--video` is refused.
    pub fn fps(&self) -> anyhow::Result<u32> {
        match (self.fps, &self.video) {
            (Some(_), None) => {
                anyhow::bail!("--fps needs --video FILE (it is the video's frame rate)")
            }
            (fps, _) => Ok(fps.unwrap_or(DEFAULT_FPS)),
        }
    }
}

/// Frames waiting for the encoder at most (each 3.7 MB at 1280×720).
const QUEUE: usize = 4;

/// A video file being encoded on a thread of its own.
pub struct VideoThread {
    worker: super::worker::Worker<image::RgbaImage, VideoSummary>,
    progress: ProgressBar,
    started: Instant,
}

impl VideoThread {
    /// Creates `path` for `frames` frames (the progress bar's length) of
    /// `size` pixels at `fps`; refuses a bad format, size or rate before
    /// anything is rendered.
    pub fn start(
        path: &std::path::Path,
        size: [u32; 2],
        fps: u32,
        frames: u64,
    ) -> anyhow::Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
        }
        let mut writer = VideoWriter::create(path, size[0], size[1], fps)?;
        let worker = super::worker::Worker::spawn(
            "the video encoder",
            "rollsim-video",
            QUEUE,
            move |rx: std::sync::mpsc::Receiver<image::RgbaImage>| {
                for img in rx {
                    writer.push(img.as_raw())?;
                }
                Ok(writer.finish()?)
            },
        )?;
        let progress = ProgressBar::new(frames);
        progress.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} video frames  {elapsed_precise} (eta {eta})",
            )
            .expect("valid template"),
        );
        Ok(VideoThread {
            worker,
            progress,
            started: Instant::now(),
        })
    }

    /// Queues one frame (blocks while [`QUEUE`] frames wait).
    pub fn send(&mut self, img: image::RgbaImage) -> anyhow::Result<()> {
        self.worker.send(img)?;
        self.progress.inc(1);
        Ok(())
    }

    /// Finishes the file; returns what was written and one line saying so
    /// (frames, rate, duration, size, and the wall time from `start`).
    pub fn finish(mut self) -> anyhow::Result<(VideoSummary, String)> {
        let summary = self.worker.finish()?;
        self.progress.finish_and_clear();
        let secs = self.started.elapsed().as_secs_f64();
        let line = format!(
            "wrote {}: {} frames at {} fps ({:.2} s), {}x{} {}, {:.1} MB, in {secs:.1} s ({:.0} ms/frame)",
            summary.path.display(),
            summary.frames,
            summary.fps,
            summary.duration_s,
            summary.width,
            summary.height,
            summary.format.name(),
            summary.bytes as f64 / 1e6,
            1e3 * secs / summary.frames.max(1) as f64
        );
        Ok((summary, line))
    }
}

/// The number of frames of a video at `fps` that covers `0 ..= duration`
/// seconds: frame `i` shows time `i / fps`.
pub fn frame_count(duration: f64, fps: u32) -> u64 {
    (duration.max(0.0) * f64::from(fps) + 1e-9).floor() as u64 + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_cover_the_duration_at_the_rate() {
        assert_eq!(frame_count(0.0, 30), 1);
        assert_eq!(frame_count(1.0, 30), 31);
        assert_eq!(frame_count(41.999, 30), 1260);
        assert_eq!(frame_count(-1.0, 30), 1);
    }
}
