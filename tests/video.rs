//! `--video`: the files `replay --compare` and `render` write are read back
//! with an independent demuxer (the `mp4` crate's reader) and decoder
//! (OpenH264's), and checked against what they must show: every frame of the
//! replay at the rate asked for, the compare view itself (a decoded frame
//! against the PNG of the same instant), and clear refusals of bad requests.
use std::path::{Path, PathBuf};
use std::process::Output;

use rollsim::app::compare::FALL_TAIL;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn rollsim(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_rollsim"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("cannot start rollsim")
}

fn ok(args: &[&str]) -> String {
    let out = rollsim(args);
    assert!(
        out.status.success(),
        "rollsim {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn refused(args: &[&str]) -> String {
    let out = rollsim(args);
    assert!(!out.status.success(), "rollsim {args:?} succeeded");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rollsim-video-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// An MP4 read back: its H.264 track's size, rate, duration and every
/// frame decoded to RGB.
struct Decoded {
    width: u32,
    height: u32,
    fps: f64,
    duration_s: f64,
    frames: Vec<Vec<u8>>,
}

fn decode(path: &Path) -> Decoded {
    let file = std::fs::File::open(path).unwrap();
    let size = file.metadata().unwrap().len();
    let mut mp4 = mp4::Mp4Reader::read_header(std::io::BufReader::new(file), size).unwrap();
    assert_eq!(mp4.tracks().len(), 1, "one video track");
    let (&id, track) = mp4.tracks().iter().next().unwrap();
    assert_eq!(track.media_type().unwrap(), mp4::MediaType::H264);
    let (width, height) = (u32::from(track.width()), u32::from(track.height()));
    let fps = track.frame_rate();
    let duration_s = track.duration().as_secs_f64();
    let mut decoder = openh264::decoder::Decoder::new().unwrap();
    for ps in [
        track.sequence_parameter_set().unwrap().to_vec(),
        track.picture_parameter_set().unwrap().to_vec(),
    ] {
        decoder
            .decode(&[&[0u8, 0, 0, 1][..], &ps].concat())
            .unwrap();
    }
    let mut frames = Vec::new();
    for k in 1..=mp4.sample_count(id).unwrap() {
        let sample = mp4.read_sample(id, k).unwrap().unwrap();
        let mut bytes = &sample.bytes[..];
        let mut packet = Vec::new();
        while bytes.len() >= 4 {
            let n = u32::from_be_bytes(bytes[..4].try_into().unwrap()) as usize;
            packet.extend_from_slice(&[0, 0, 0, 1]);
            packet.extend_from_slice(&bytes[4..4 + n]);
            bytes = &bytes[4 + n..];
        }
        let yuv = decoder
            .decode(&packet)
            .unwrap()
            .expect("a picture per sample");
        let mut rgb = vec![0u8; (width * height * 3) as usize];
        yuv.write_rgb8(&mut rgb);
        frames.push(rgb);
    }
    Decoded {
        width,
        height,
        fps,
        duration_s,
        frames,
    }
}

/// PSNR of an RGB frame against an RGBA image \[dB].
fn psnr(rgb: &[u8], rgba: &[u8]) -> f64 {
    let n = rgb.len() / 3;
    let mut se = 0.0;
    for i in 0..n {
        for c in 0..3 {
            let d = f64::from(rgb[3 * i + c]) - f64::from(rgba[4 * i + c]);
            se += d * d;
        }
    }
    10.0 * (255.0f64.powi(2) / (se / (3 * n) as f64).max(1e-12)).log10()
}

/// The compare video of the demo drive: one frame every 1/30 s from the
/// start to the end of the ghost's fall, each the compare view with its
/// HUD (frame 150, t = 5 s, decodes to the PNG `--at 5` wrote).
#[test]
fn the_compare_video_is_the_whole_replay_at_its_rate() {
    let dir = tmp("compare");
    let out = dir.join("cmp");
    let video = dir.join("compare.mp4");
    let stdout = ok(&[
        "replay",
        "examples/demo_drive",
        "--compare",
        "--out",
        out.to_str().unwrap(),
        "--video",
        video.to_str().unwrap(),
        "--size",
        "320x180",
        "--at",
        "5",
    ]);
    assert!(stdout.contains("frames at 30 fps"), "{stdout}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    let v = decode(&video);
    assert_eq!((v.width, v.height), (320, 180));
    assert!((v.fps - 30.0).abs() < 1e-9, "{} fps", v.fps);
    // The replay lasts until both runs stopped, then the fall's tail.
    let sim_time = |k: &str| report[k]["sim_time_s"].as_f64().unwrap();
    let expected = sim_time("rac_on").max(sim_time("rac_off")) + FALL_TAIL;
    assert!(
        (v.duration_s - expected).abs() <= 1.5 / 30.0,
        "video {:.3} s, replay {expected:.3} s",
        v.duration_s
    );
    assert_eq!(
        v.frames.len() as u64,
        report["video"]["frames"].as_u64().unwrap()
    );
    assert!((v.frames.len() as f64 / 30.0 - v.duration_s).abs() < 1e-6);
    // The frame at t = 5 s is the compare view the PNG shows.
    let png = report["frames"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["event"].is_null())
        .unwrap();
    assert_eq!(png["t"].as_f64().unwrap(), 5.0);
    let img = image::open(out.join(png["file"].as_str().unwrap()))
        .unwrap()
        .to_rgba8();
    let p = psnr(&v.frames[150], img.as_raw());
    assert!(
        p > 30.0,
        "video frame 150 against the PNG at 5 s: {p:.1} dB"
    );
    // ... and not any frame: a second later the view has changed.
    let later = psnr(&v.frames[180], img.as_raw());
    assert!(
        later < p - 3.0,
        "frames 150 and 180 alike: {p:.1} vs {later:.1} dB"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `rollsim render --video` films one run: `--until 1` at 30 fps is 31
/// frames; a GIF holds the same frames.
#[test]
fn render_writes_a_run_as_mp4_or_gif() {
    let dir = tmp("render");
    let mp4 = dir.join("run.mp4");
    let stdout = ok(&[
        "render",
        "scenarios/pylon_course.toml",
        "--video",
        mp4.to_str().unwrap(),
        "--size",
        "160x90",
        "--until",
        "1",
        "--camera",
        "chase",
    ]);
    assert!(
        stdout.contains("31 frames at 30 fps (1.03 s), 160x90 MP4 (H.264)"),
        "{stdout}"
    );
    let v = decode(&mp4);
    assert_eq!((v.width, v.height, v.frames.len()), (160, 90, 31));
    let gif = dir.join("run.gif");
    ok(&[
        "render",
        "scenarios/pylon_course.toml",
        "--video",
        gif.to_str().unwrap(),
        "--size",
        "160x90",
        "--until",
        "0.5",
        "--fps",
        "10",
    ]);
    use image::AnimationDecoder as _;
    let frames = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap()
    .into_frames()
    .collect_frames()
    .unwrap();
    assert_eq!(frames.len(), 6);
    assert_eq!(frames[0].delay().numer_denom_ms(), (100, 1));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad video requests are refused with one line naming the file or option,
/// before anything is rendered.
#[test]
fn bad_video_requests_are_refused() {
    let dir = tmp("refused");
    let file = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let sc = "scenarios/pylon_course.toml";
    let e = refused(&["render", sc, "--video", &file("a.avi")]);
    assert!(
        e.contains("a.avi: unknown video format: the file name must end in .mp4 (H.264) or .gif"),
        "{e}"
    );
    let e = refused(&["render", sc, "--video", &file("a.mp4"), "--size", "321x180"]);
    assert!(
        e.contains("H.264 needs an even width and height, got 321x180"),
        "{e}"
    );
    let e = refused(&["render", sc, "--video", &file("a.mp4"), "--fps", "0"]);
    assert!(e.contains("--fps"), "{e}");
    let e = refused(&["render", sc, "--out", &file("f"), "--fps", "30"]);
    assert!(e.contains("--fps needs --video FILE"), "{e}");
    let e = refused(&["replay", "examples/demo_drive", "--video", &file("c.mp4")]);
    assert!(e.contains("--video needs --compare"), "{e}");
    let e = refused(&["render", sc, "--video", &file("a.mp4"), "--every", "0.1"]);
    assert!(e.contains("cannot be used with"), "{e}");
    let e = refused(&["render", sc]);
    assert!(
        e.contains("give --out DIR") && e.contains("or --video FILE"),
        "{e}"
    );
    let e = refused(&[
        "replay",
        "examples/demo_drive",
        "--compare",
        "--video",
        &file("b.mp4"),
        "--at",
        "5",
    ]);
    assert!(e.contains("--at needs --out"), "{e}");
    assert!(!dir.join("a.mp4").exists() && !dir.join("a.avi").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
