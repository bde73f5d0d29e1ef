//! Videos read back: the MP4 is parsed with an independent demuxer (the
//! `mp4` crate's reader) and decoded with OpenH264's decoder; the GIF with
//! the `image` crate's decoder. Each decoded frame is compared with the
//! frame that went in.

use std::path::PathBuf;

use rollsim_video::{VideoError, VideoFormat, VideoWriter};

const W: u32 = 320;
const H: u32 = 240;
const FPS: u32 = 30;
const FRAMES: u32 = 75;

/// A frame like a rendered scene: a sky/road split, a box moving right, a
/// bar whose length follows the frame index.
fn frame(k: u32) -> Vec<u8> {
    let mut px = vec![0u8; (W * H * 4) as usize];
    for y in 0..H {
        for x in 0..W {
            let mut c = if y < H / 2 {
                [110, 160, 220]
            } else {
                [70, 70, 75]
            };
            let bx = (k * 3) % (W - 40);
            if (bx..bx + 40).contains(&x) && (100..160).contains(&y) {
                c = [230, 80, 30];
            }
            if y < 12 && x < (k * W) / FRAMES {
                c = [250, 250, 250];
            }
            let i = ((y * W + x) * 4) as usize;
            px[i..i + 3].copy_from_slice(&c);
            px[i + 3] = 255;
        }
    }
    px
}

/// Peak signal-to-noise ratio of `b` against `a` over RGB \[dB].
fn psnr(a: &[u8], b: &[u8], stride_a: usize, stride_b: usize) -> f64 {
    let n = a.len() / stride_a;
    let mut se = 0.0;
    for i in 0..n {
        for c in 0..3 {
            let d = f64::from(a[i * stride_a + c]) - f64::from(b[i * stride_b + c]);
            se += d * d;
        }
    }
    let mse = se / (3 * n) as f64;
    10.0 * (255.0f64 * 255.0 / mse.max(1e-12)).log10()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rollsim-video-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn an_mp4_decodes_back_to_its_frames_at_their_times() {
    let path = temp("round_trip.mp4");
    let mut video = VideoWriter::create(&path, W, H, FPS).unwrap();
    let frames: Vec<Vec<u8>> = (0..FRAMES).map(frame).collect();
    for f in &frames {
        video.push(f).unwrap();
    }
    let written = video.finish().unwrap();
    assert_eq!(written.format, VideoFormat::Mp4);
    assert_eq!(written.frames, u64::from(FRAMES));
    assert!((written.duration_s - 2.5).abs() < 1e-12);
    assert_eq!(written.bytes, std::fs::metadata(&path).unwrap().len());

    // Demux with an independent reader.
    let file = std::fs::File::open(&path).unwrap();
    let size = file.metadata().unwrap().len();
    let mut mp4 = mp4::Mp4Reader::read_header(std::io::BufReader::new(file), size).unwrap();
    assert_eq!(mp4.tracks().len(), 1);
    let (&id, track) = mp4.tracks().iter().next().unwrap();
    assert_eq!(track.media_type().unwrap(), mp4::MediaType::H264);
    assert_eq!(
        (u32::from(track.width()), u32::from(track.height())),
        (W, H)
    );
    assert!(
        (track.frame_rate() - f64::from(FPS)).abs() < 1e-9,
        "{}",
        track.frame_rate()
    );
    assert_eq!(track.duration(), std::time::Duration::from_millis(2500));
    let mut annex_b = Vec::new();
    for ps in [
        track.sequence_parameter_set().unwrap(),
        track.picture_parameter_set().unwrap(),
    ] {
        annex_b.push([&[0u8, 0, 0, 1][..], ps].concat());
    }
    let count = mp4.sample_count(id).unwrap();
    assert_eq!(count, FRAMES);

    // Decode each sample and compare it with the frame that went in.
    let mut decoder = openh264::decoder::Decoder::new().unwrap();
    for ps in &annex_b {
        decoder.decode(ps).unwrap();
    }
    let mut worst = f64::INFINITY;
    for k in 1..=count {
        let sample = mp4.read_sample(id, k).unwrap().unwrap();
        assert_eq!(sample.start_time, u64::from(k - 1) * 512, "frame {k}");
        if k == 1 {
            assert!(sample.is_sync, "the first frame is a key frame");
        }
        let mut bytes = &sample.bytes[..];
        let mut packet = Vec::new();
        while bytes.len() >= 4 {
            let n = u32::from_be_bytes(bytes[..4].try_into().unwrap()) as usize;
            packet.extend_from_slice(&[0, 0, 0, 1]);
            packet.extend_from_slice(&bytes[4..4 + n]);
            bytes = &bytes[4 + n..];
        }
        assert!(bytes.is_empty(), "frame {k}: lengths add up to the sample");
        let yuv = decoder
            .decode(&packet)
            .unwrap()
            .expect("a picture per sample");
        let mut rgb = vec![0u8; (W * H * 3) as usize];
        yuv.write_rgb8(&mut rgb);
        let p = psnr(&frames[(k - 1) as usize], &rgb, 4, 3);
        worst = worst.min(p);
    }
    eprintln!("worst frame PSNR {worst:.1} dB, {} bytes", written.bytes);
    assert!(worst > 30.0, "worst frame PSNR {worst:.1} dB");
}

#[test]
fn a_gif_decodes_back_to_its_frames() {
    use image::AnimationDecoder as _;
    let path = temp("round_trip.gif");
    let mut video = VideoWriter::create(&path, W, H, 25).unwrap();
    let frames: Vec<Vec<u8>> = (0..10).map(frame).collect();
    for f in &frames {
        video.push(f).unwrap();
    }
    let written = video.finish().unwrap();
    assert_eq!((written.format, written.frames), (VideoFormat::Gif, 10));
    let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
    let decoded = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(decoded.len(), 10);
    for (f, d) in frames.iter().zip(&decoded) {
        assert_eq!(d.delay().numer_denom_ms(), (40, 1));
        let p = psnr(f, d.buffer().as_raw(), 4, 4);
        assert!(p > 30.0, "PSNR {p:.1} dB");
    }
}

#[test]
fn a_writer_can_encode_on_another_thread() {
    fn send<T: Send>(_: &T) {}
    let path = temp("send.gif");
    let v = VideoWriter::create(&path, 16, 16, 10).unwrap();
    send(&v);
}

#[test]
fn bad_requests_are_refused_before_the_first_frame() {
    let msg = |r: Result<VideoWriter, VideoError>| r.err().expect("refused").to_string();
    let dir = temp("x").parent().unwrap().to_path_buf();
    assert_eq!(
        msg(VideoWriter::create(&dir.join("a.avi"), W, H, 30)),
        format!(
            "{}: unknown video format: the file name must end in .mp4 (H.264) or .gif",
            dir.join("a.avi").display()
        )
    );
    assert_eq!(
        msg(VideoWriter::create(&dir.join("a.mp4"), 321, 240, 30)),
        format!(
            "{}: H.264 needs an even width and height, got 321x240 (use e.g. --size 322x240)",
            dir.join("a.mp4").display()
        )
    );
    assert!(msg(VideoWriter::create(&dir.join("a.mp4"), W, H, 0))
        .contains("frame rate 0 fps: must be a whole number in 1..=120"));
    assert!(msg(VideoWriter::create(
        &dir.join("no/such/dir/a.mp4"),
        W,
        H,
        30
    ))
    .contains("cannot write"));
    let mut v = VideoWriter::create(&dir.join("b.mp4"), W, H, 30).unwrap();
    let e = v.push(&[0u8; 16]).unwrap_err().to_string();
    assert!(
        e.ends_with("frame 0 has 16 bytes, expected 307200 (320x240 RGBA)"),
        "{e}"
    );
    let e = v.finish().unwrap_err().to_string();
    assert!(
        e.ends_with("no frames were written: a video needs at least one"),
        "{e}"
    );
}
