//! H.264 in MP4: OpenH264 encodes each frame into NAL units (Annex B, start
//! codes); the sequence and picture parameter sets go into the track's
//! `avcC` box, every other NAL unit into the frame's sample with a 4-byte
//! length prefix (ISO/IEC 14496-15). A key frame every two seconds, so a
//! player can seek.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use openh264::encoder::{Encoder, EncoderConfig, FrameRate, IntraFramePeriod, RateControlMode};
use openh264::formats::{RgbaSliceU8, YUVBuffer};
use openh264::{OpenH264API, Timestamp};

use crate::VideoError;

/// Track time units per frame (the track's timescale is fps × this).
const TICKS_PER_FRAME: u32 = 512;

/// NAL unit types (H.264 Table 7-1) the muxer tells apart.
const NAL_IDR: u8 = 5;
const NAL_SPS: u8 = 7;
const NAL_PPS: u8 = 8;

/// An MP4 file being written, frame by frame.
pub(crate) struct Mp4Sink {
    path: PathBuf,
    width: u32,
    height: u32,
    fps: u32,
    encoder: Encoder,
    yuv: YUVBuffer,
    mp4: mp4::Mp4Writer<BufWriter<File>>,
    track_added: bool,
}

fn container(path: &Path, e: impl std::fmt::Display) -> VideoError {
    VideoError::Container {
        path: path.to_path_buf(),
        format: "MP4",
        message: e.to_string(),
    }
}

/// The NAL unit without its Annex B start code.
fn strip_start_code(nal: &[u8]) -> &[u8] {
    if nal.starts_with(&[0, 0, 0, 1]) {
        &nal[4..]
    } else if nal.starts_with(&[0, 0, 1]) {
        &nal[3..]
    } else {
        nal
    }
}

impl Mp4Sink {
    pub(crate) fn create(
        path: &Path,
        width: u32,
        height: u32,
        fps: u32,
    ) -> Result<Self, VideoError> {
        if width.max(height) > 3840 || width.min(height) > 2160 {
            return Err(VideoError::TooLarge {
                path: path.to_path_buf(),
                width,
                height,
            });
        }
        if (width | height) & 1 != 0 {
            return Err(VideoError::OddSize {
                path: path.to_path_buf(),
                width,
                height,
            });
        }
        // Constant quality (no rate control: OpenH264's fixed quantiser), and
        // every frame kept: the video's clock is the frame count.
        let config = EncoderConfig::new()
            .max_frame_rate(FrameRate::from_hz(fps as f32))
            .rate_control_mode(RateControlMode::Off)
            .skip_frames(false)
            .intra_frame_period(IntraFramePeriod::from_num_frames(2 * fps));
        let encoder =
            Encoder::with_api_config(OpenH264API::from_source(), config).map_err(|e| {
                VideoError::Encode {
                    path: path.to_path_buf(),
                    index: 0,
                    message: e.to_string(),
                }
            })?;
        let file = File::create(path).map_err(|source| VideoError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let config = mp4::Mp4Config {
            major_brand: "isom".parse().map_err(|e| container(path, e))?,
            minor_version: 512,
            compatible_brands: ["isom", "iso2", "avc1", "mp41"]
                .iter()
                .map(|b| b.parse())
                .collect::<Result<_, _>>()
                .map_err(|e| container(path, e))?,
            timescale: 1000,
        };
        let mp4 = mp4::Mp4Writer::write_start(BufWriter::new(file), &config)
            .map_err(|e| container(path, e))?;
        Ok(Mp4Sink {
            path: path.to_path_buf(),
            width,
            height,
            fps,
            encoder,
            yuv: YUVBuffer::new(width as usize, height as usize),
            mp4,
            track_added: false,
        })
    }

    pub(crate) fn push(&mut self, rgba: &[u8], index: u64) -> Result<(), VideoError> {
        let dims = (self.width as usize, self.height as usize);
        self.yuv.read_rgba8(RgbaSliceU8::new(rgba, dims));
        let millis = index * 1000 / u64::from(self.fps);
        let path = &self.path;
        let stream = self
            .encoder
            .encode_at(&self.yuv, Timestamp::from_millis(millis))
            .map_err(|e| VideoError::Encode {
                path: path.clone(),
                index,
                message: e.to_string(),
            })?;
        let (mut sps, mut pps) = (None, None);
        let mut sample = Vec::new();
        let mut is_sync = false;
        for l in 0..stream.num_layers() {
            let Some(layer) = stream.layer(l) else {
                continue;
            };
            for n in 0..layer.nal_count() {
                let Some(nal) = layer.nal_unit(n).map(strip_start_code) else {
                    continue;
                };
                let Some(&header) = nal.first() else { continue };
                match header & 0x1f {
                    NAL_SPS => sps = Some(nal.to_vec()),
                    NAL_PPS => pps = Some(nal.to_vec()),
                    kind => {
                        is_sync |= kind == NAL_IDR;
                        sample.extend_from_slice(&(nal.len() as u32).to_be_bytes());
                        sample.extend_from_slice(nal);
                    }
                }
            }
        }
        if !self.track_added {
            let (Some(seq_param_set), Some(pic_param_set)) = (sps, pps) else {
                return Err(VideoError::Encode {
                    path: self.path.clone(),
                    index,
                    message: "the first frame carries no sequence/picture parameter sets".into(),
                });
            };
            let track = mp4::TrackConfig {
                track_type: mp4::TrackType::Video,
                timescale: self.fps * TICKS_PER_FRAME,
                language: "und".into(),
                media_conf: mp4::MediaConfig::AvcConfig(mp4::AvcConfig {
                    width: self.width as u16,
                    height: self.height as u16,
                    seq_param_set,
                    pic_param_set,
                }),
            };
            self.mp4
                .add_track(&track)
                .map_err(|e| container(&self.path, e))?;
            self.track_added = true;
        }
        if sample.is_empty() {
            return Err(VideoError::Encode {
                path: self.path.clone(),
                index,
                message: "the encoder returned no picture for this frame".into(),
            });
        }
        let sample = mp4::Mp4Sample {
            start_time: index * u64::from(TICKS_PER_FRAME),
            duration: TICKS_PER_FRAME,
            rendering_offset: 0,
            is_sync,
            bytes: sample.into(),
        };
        self.mp4
            .write_sample(1, &sample)
            .map_err(|e| container(&self.path, e))
    }

    pub(crate) fn finish(mut self) -> Result<(), VideoError> {
        self.mp4.write_end().map_err(|e| container(&self.path, e))?;
        use std::io::Write as _;
        let path = self.path;
        self.mp4
            .into_writer()
            .flush()
            .map_err(|source| VideoError::Io { path, source })
    }
}
