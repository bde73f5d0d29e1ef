//! The windowed compare view under Xvfb (started by scripts/test.sh): it
//! opens, draws the frame the headless compare view draws (both trucks, both
//! bars, the timeline), and exits 0 when Esc is pressed.
mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::parse_xwd;

/// The moment shown: 1 s after the ghost's rollover in the demo recording
/// (the controlled truck drives on, the ghost has rolled off the road).
const AT: &str = "22.4";

/// Presses and releases Esc through XTEST in the window titled "rollsim…".
fn press_escape(display: &str) {
    press_key(display, x11_dl::keysym::XK_Escape);
}

/// Presses and releases the key `sym` through XTEST, with the pointer over
/// and the focus in the window titled "rollsim…" (Xvfb has no window manager).
fn press_key(display: &str, sym: u32) {
    use x11_dl::{xlib, xtest};
    let xl = xlib::Xlib::open().expect("libX11");
    let xt = xtest::Xf86vmode::open().expect("libXtst (package libxtst6)");
    let name = std::ffi::CString::new(display).unwrap();
    // SAFETY: plain Xlib calls on a display this function opens and closes.
    unsafe {
        let d = (xl.XOpenDisplay)(name.as_ptr());
        assert!(!d.is_null(), "cannot open display {display}");
        (xt.XTestFakeMotionEvent)(d, 0, 320, 180, 0);
        // Give the keyboard focus to the window titled "rollsim …".
        let root = (xl.XDefaultRootWindow)(d);
        let (mut r, mut parent) = (0, 0);
        let mut children: *mut xlib::Window = std::ptr::null_mut();
        let mut n = 0u32;
        (xl.XQueryTree)(d, root, &mut r, &mut parent, &mut children, &mut n);
        for i in 0..n as usize {
            let win = *children.add(i);
            let mut title: *mut std::os::raw::c_char = std::ptr::null_mut();
            if (xl.XFetchName)(d, win, &mut title) != 0 && !title.is_null() {
                if std::ffi::CStr::from_ptr(title)
                    .to_string_lossy()
                    .starts_with("rollsim")
                {
                    (xl.XSetInputFocus)(d, win, xlib::RevertToParent, xlib::CurrentTime);
                }
                (xl.XFree)(title.cast());
            }
        }
        if !children.is_null() {
            (xl.XFree)(children.cast());
        }
        (xl.XSync)(d, 0);
        std::thread::sleep(std::time::Duration::from_millis(300));
        let code = (xl.XKeysymToKeycode)(d, sym as u64) as u32;
        (xt.XTestFakeKeyEvent)(d, code, 1, 0);
        (xt.XTestFakeKeyEvent)(d, code, 0, 30);
        (xl.XFlush)(d);
        (xl.XCloseDisplay)(d);
    }
}

/// One window at a time: both tests' windows would sit at the same place.
static SCREEN: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn windowed_compare_view_under_xvfb() {
    let _screen = SCREEN.lock().unwrap_or_else(|e| e.into_inner());
    let display = std::env::var("DISPLAY").unwrap_or_default();
    assert!(
        !display.is_empty(),
        "no DISPLAY: run the tests with scripts/test.sh, which starts Xvfb (package xvfb)"
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bin = env!("CARGO_BIN_EXE_rollsim");
    // The same frame headless, for reference.
    let tmp = std::env::temp_dir().join(format!("rollsim-cmpwin-{}", std::process::id()));
    let out = std::process::Command::new(bin)
        .args([
            "replay",
            "examples/demo_drive",
            "--compare",
            "--size",
            "640x360",
            "--at",
            AT,
        ])
        .arg("--out")
        .arg(&tmp)
        .current_dir(root)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let reference = image::open(tmp.join(format!("compare_both_00{AT}00.png")))
        .expect("headless reference frame")
        .into_rgb8();
    let mut child = std::process::Command::new(bin)
        .args([
            "replay",
            "examples/demo_drive",
            "--compare",
            "--size",
            "640x360",
            "--present",
            "shm",
            "--start",
            AT,
            "--paused",
            "--exit-after",
            "60",
        ])
        .current_dir(root)
        .spawn()
        .expect("cannot start rollsim replay --compare");
    std::thread::sleep(Duration::from_secs(6));
    let shot = std::process::Command::new("xwd")
        .args(["-root", "-silent", "-display", &display])
        .output()
        .expect("cannot run xwd (package x11-apps)");
    press_escape(&display);
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("rollsim replay --compare did not exit on Esc");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(status.success(), "exited with {status}");
    assert!(
        t0.elapsed() < Duration::from_secs(10),
        "it exited on --exit-after, not on Esc"
    );
    assert!(shot.status.success(), "xwd failed");
    let (w, _, px) = parse_xwd(&shot.stdout);
    // The window sits at the root's top-left corner (no window manager).
    // Outside the caller-message corner (the window says REPLAY/PAUSED there)
    // it must show the headless frame: both trucks, both bars, the timeline.
    let (mut compared, mut close, mut sum) = (0usize, 0usize, 0u64);
    let (mut sky, mut grass) = (0usize, 0usize);
    for y in 0..360u32 {
        for x in 0..640u32 {
            let p = px[(y * w + x) as usize].map(|c| c as i32);
            if p[2] > p[0] + 40 && p[2] > p[1] {
                sky += 1;
            }
            if p[1] > p[0] + 20 && p[1] > p[2] + 20 {
                grass += 1;
            }
            if x >= 480 && (40..110).contains(&y) {
                continue;
            }
            let q = reference.get_pixel(x, y).0.map(|c| c as i32);
            let d = (0..3).map(|i| (p[i] - q[i]).abs()).max().unwrap();
            compared += 1;
            sum += d as u64;
            if d <= 8 {
                close += 1;
            }
        }
    }
    let n = 640 * 360;
    assert!(
        sky > n / 20 && grass > n / 20,
        "not the scene's colours: {sky} sky, {grass} grass"
    );
    let mean = sum as f64 / compared as f64;
    assert!(
        close as f64 > 0.99 * compared as f64 && mean < 2.0,
        "the window differs from the headless compare frame: {close} of {compared} pixels within 8 levels, mean difference {mean:.2}"
    );
    let _ = std::fs::remove_dir_all(&tmp);
}

/// The drive's offer: V ends the drive, saves its recording and opens the
/// compare view of it, which Esc closes; the whole command exits 0.
#[test]
fn drive_v_replays_the_drive_with_the_rac_off_beside_it() {
    let _screen = SCREEN.lock().unwrap_or_else(|e| e.into_inner());
    let display = std::env::var("DISPLAY").unwrap_or_default();
    assert!(
        !display.is_empty(),
        "no DISPLAY: run the tests with scripts/test.sh"
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rec = std::env::temp_dir().join(format!("rollsim-drive-v-{}", std::process::id()));
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_rollsim"))
        .args([
            "drive",
            "--scripted-input",
            "--no-ffb",
            "--size",
            "640x360",
            "--present",
            "shm",
        ])
        .arg("--record")
        .arg(&rec)
        .current_dir(root)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("cannot start rollsim drive");
    std::thread::sleep(Duration::from_secs(5));
    press_key(&display, x11_dl::keysym::XK_v);
    std::thread::sleep(Duration::from_secs(6));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the drive ended instead of opening the compare view"
    );
    press_escape(&display);
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("the compare view did not close on Esc");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let mut stdout = String::new();
    use std::io::Read as _;
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    assert!(status.success(), "exited with {status}: {stdout}");
    assert!(
        rec.join("recording.json").exists(),
        "no recording: {stdout}"
    );
    assert!(
        stdout.contains("rollsim replay --compare: adapter"),
        "the compare view did not open: {stdout}"
    );
    let _ = std::fs::remove_dir_all(&rec);
}
