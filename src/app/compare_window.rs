//! The windowed compare view (`rollsim replay DIR --compare`): the recorded
//! drive with the RAC (solid) and without it (translucent ghost), in lockstep.
//!
//! The physics thread steps both replays at the fixed step to their ends
//! (a [`CompareReplay`]), keeps every step's pair of snapshots and then runs
//! the playback clock: pause, scrub, speed and restart are messages to it, and
//! it publishes the step to show. The render thread only reads that step's
//! snapshots; it never changes a simulation.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use rollsim_render::{CompareCamera, HudOptions};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::WindowId;

use super::compare::{CompareHistory, CompareReplay};
use super::gpu::{check_display, lower_render_priority, open_gpu, Gpu};
use super::present::{FrameLimit, PresentPath};
use super::stats::LatencyStats;

/// Playback speeds the `[` `]` (or `−` `+`) keys step through.
pub const SPEEDS: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];
/// How far ← and → jump \[s of simulation time].
pub const SCRUB_STEP: f64 = 1.0;

/// Options of the windowed compare view.
pub struct CompareOptions {
    /// Both replays, ready to step (the physics thread runs them).
    pub replay: CompareReplay,
    /// Window size \[px].
    pub size: [u32; 2],
    /// Initial camera (both trucks by default).
    pub camera: CompareCamera,
    /// How frames reach the window.
    pub present: PresentPath,
    /// Frame-rate limit.
    pub max_fps: FrameLimit,
    /// Measure the frame rate for this many seconds (after 1 s), print it and exit.
    pub bench_seconds: Option<f64>,
    /// Exit after this many seconds (smoke tests).
    pub exit_after: Option<f64>,
    /// Where playback starts.
    pub start: StartAt,
    /// Start paused.
    pub paused: bool,
}

/// Where the compare view's playback starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StartAt {
    /// At this time \[s].
    Time(f64),
    /// At the first RAC override of the controlled truck.
    Override,
    /// At the ghost's first wheel lift.
    GhostLift,
    /// At the ghost's rollover.
    GhostRollover,
}

impl StartAt {
    /// The start time in `h` (0 where the event does not happen).
    pub fn time(self, h: &CompareHistory) -> f64 {
        match self {
            StartAt::Time(t) => Some(t),
            StartAt::Override => h.timeline.overrides.first().map(|o| o.0),
            StartAt::GhostLift => h.timeline.ghost_lift,
            StartAt::GhostRollover => h.timeline.ghost_rollover,
        }
        .unwrap_or(0.0)
    }
}

/// Messages to the playback (physics) thread.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlaybackMsg {
    /// Pause or resume.
    TogglePause,
    /// Jump by this many seconds (negative: back).
    Scrub(f64),
    /// One speed step faster (+1) or slower (−1).
    Speed(i32),
    /// Back to t = 0, playing.
    Restart,
    /// End the thread.
    Stop,
}

/// The playback clock's state, as the render thread reads it.
#[derive(Debug, Default)]
pub struct PlaybackState {
    /// The step to show.
    pub step: AtomicUsize,
    /// Playback speed (f64 bits).
    pub speed_bits: AtomicU64,
    /// Paused.
    pub paused: AtomicBool,
}

impl PlaybackState {
    /// The playback speed.
    pub fn speed(&self) -> f64 {
        f64::from_bits(self.speed_bits.load(Ordering::Relaxed))
    }
}

/// The playback clock: simulated time advanced by wall time × speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Position \[s].
    pub t: f64,
    /// Index into [`SPEEDS`].
    pub speed: usize,
    /// Paused.
    pub paused: bool,
    /// End of the history \[s].
    pub end: f64,
}

impl Clock {
    /// A clock at 0, playing at 1×, for a history of `end` seconds.
    pub fn new(end: f64) -> Self {
        Clock {
            t: 0.0,
            speed: 2,
            paused: false,
            end,
        }
    }

    /// Applies a message.
    pub fn apply(&mut self, msg: PlaybackMsg) {
        match msg {
            PlaybackMsg::TogglePause => self.paused = !self.paused,
            PlaybackMsg::Scrub(dt) => self.t = (self.t + dt).clamp(0.0, self.end),
            PlaybackMsg::Speed(d) => {
                self.speed =
                    (self.speed as i64 + d as i64).clamp(0, SPEEDS.len() as i64 - 1) as usize
            }
            PlaybackMsg::Restart => {
                self.t = 0.0;
                self.paused = false;
            }
            PlaybackMsg::Stop => {}
        }
    }

    /// Advances by `wall` seconds of wall time (nothing while paused; holds at the end).
    pub fn advance(&mut self, wall: f64) {
        if !self.paused {
            self.t = (self.t + wall * SPEEDS[self.speed]).min(self.end);
        }
    }
}

/// Starts the physics thread: runs `replay` to its end, sends the history
/// back, then plays it back, publishing the step to show into `state`.
fn spawn_playback(
    replay: CompareReplay,
    start: StartAt,
    paused: bool,
    state: Arc<PlaybackState>,
    rx: Receiver<PlaybackMsg>,
    history_tx: Sender<Arc<CompareHistory>>,
) -> anyhow::Result<JoinHandle<()>> {
    let join = std::thread::Builder::new()
        .name("rollsim-compare-physics".into())
        .spawn(move || {
            let history = Arc::new(replay.run_to_end().0);
            let mut clock = Clock::new(history.duration());
            clock.t = start.time(&history).clamp(0.0, clock.end);
            clock.paused = paused;
            let publish = |c: &Clock| {
                state.step.store(history.index_at(c.t), Ordering::Relaxed);
                state
                    .speed_bits
                    .store(SPEEDS[c.speed].to_bits(), Ordering::Relaxed);
                state.paused.store(c.paused, Ordering::Relaxed);
            };
            publish(&clock);
            if history_tx.send(history.clone()).is_err() {
                return;
            }
            let mut last = Instant::now();
            loop {
                while let Ok(msg) = rx.try_recv() {
                    if msg == PlaybackMsg::Stop {
                        return;
                    }
                    clock.apply(msg);
                }
                let now = Instant::now();
                clock.advance(now.duration_since(last).as_secs_f64());
                last = now;
                publish(&clock);
                std::thread::sleep(Duration::from_millis(1));
            }
        })?;
    Ok(join)
}

struct App {
    opts_size: [u32; 2],
    present: PresentPath,
    max_fps: FrameLimit,
    bench_seconds: Option<f64>,
    exit_after: Option<f64>,
    history: Arc<CompareHistory>,
    state: Arc<PlaybackState>,
    tx: Sender<PlaybackMsg>,
    gpu: Option<Gpu>,
    error: Option<anyhow::Error>,
    camera: CompareCamera,
    solid_is_controlled: bool,
    started: Instant,
    last_frame: Option<Instant>,
    frame_times: LatencyStats,
    frames: u64,
    bench_start: Option<(Instant, u64)>,
    report: Option<String>,
}

/// What a key does in the compare view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CompareKey {
    /// To the playback thread.
    Playback(PlaybackMsg),
    /// Swap which truck is solid.
    Swap,
    /// The next camera: both trucks, driver, chase.
    Camera,
    /// Close the window.
    Quit,
}

/// The compare view's keys: P pause, ← → scrub, `[` `]` or `−` `+` speed,
/// R restart, S or Tab swap the solid truck, C camera, Esc quit.
pub fn map_compare_key(code: KeyCode) -> Option<CompareKey> {
    use CompareKey::*;
    Some(match code {
        KeyCode::KeyP | KeyCode::Space => Playback(PlaybackMsg::TogglePause),
        KeyCode::ArrowLeft => Playback(PlaybackMsg::Scrub(-SCRUB_STEP)),
        KeyCode::ArrowRight => Playback(PlaybackMsg::Scrub(SCRUB_STEP)),
        KeyCode::BracketLeft | KeyCode::Minus | KeyCode::NumpadSubtract => {
            Playback(PlaybackMsg::Speed(-1))
        }
        KeyCode::BracketRight | KeyCode::Equal | KeyCode::NumpadAdd => {
            Playback(PlaybackMsg::Speed(1))
        }
        KeyCode::KeyR => Playback(PlaybackMsg::Restart),
        KeyCode::KeyS | KeyCode::Tab => Swap,
        KeyCode::KeyC => Camera,
        KeyCode::Escape | KeyCode::KeyQ => Quit,
        _ => return None,
    })
}

impl App {
    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        let h = &self.history;
        let k = self.state.step.load(Ordering::Relaxed);
        let hud = h.hud(k, self.solid_is_controlled);
        let (solid, ghost) = if self.solid_is_controlled {
            (hud.controlled, hud.uncontrolled)
        } else {
            (hud.uncontrolled, hud.controlled)
        };
        let mut messages = vec![format!(
            "REPLAY {}\u{d7}  {} solid",
            format_speed(self.state.speed()),
            if self.solid_is_controlled {
                "RAC ON"
            } else {
                "RAC OFF"
            }
        )];
        if self.state.paused.load(Ordering::Relaxed) {
            messages.push("PAUSED (P to resume)".into());
        }
        messages.push(
            "P pause, \u{2190}/\u{2192} scrub, [ ] speed, R restart, S swap, C camera, Esc quit"
                .into(),
        );
        let Some(gpu) = self.gpu.as_mut() else { return };
        let options = HudOptions {
            messages: &messages,
            compare: Some(&hud),
            ..HudOptions::default()
        };
        let camera = self.camera.camera(&h.scene, &solid, &ghost, gpu.aspect());
        match gpu.draw(&h.scene, &solid, camera, options) {
            Ok(true) => {}
            Ok(false) => return,
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
                return;
            }
        }
        let now = Instant::now();
        if let Some(last) = self.last_frame {
            self.frame_times
                .push(now.duration_since(last).as_secs_f64());
        }
        self.last_frame = Some(now);
        self.frames += 1;
        self.check_bench(event_loop, now);
    }

    fn check_bench(&mut self, event_loop: &ActiveEventLoop, now: Instant) {
        let elapsed = now.duration_since(self.started).as_secs_f64();
        if let Some(secs) = self.bench_seconds {
            if self.bench_start.is_none() && elapsed >= 1.0 {
                self.bench_start = Some((now, self.frames));
                self.frame_times = LatencyStats::default();
            }
            if let Some((t0, f0)) = self.bench_start {
                let span = now.duration_since(t0).as_secs_f64();
                if span >= secs {
                    let size = self
                        .gpu
                        .as_ref()
                        .map(|g| g.presenter.size())
                        .unwrap_or_default();
                    let frames = self.frames - f0;
                    self.report = Some(format!(
                        "rollsim replay --compare --bench {secs} ({}): {}x{} window, {frames} frames in {span:.2} s = {:.1} fps (frame time mean {:.2} ms, p95 {:.2} ms)",
                        self.gpu
                            .as_ref()
                            .map(|g| g.adapter.replace('\n', ", "))
                            .unwrap_or_default(),
                        size[0],
                        size[1],
                        frames as f64 / span,
                        self.frame_times.mean() * 1e3,
                        self.frame_times.quantile(0.95) * 1e3,
                    ));
                    event_loop.exit();
                }
            }
        }
        if self.exit_after.is_some_and(|t| elapsed >= t) {
            event_loop.exit();
        }
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, code: KeyCode) {
        match map_compare_key(code) {
            Some(CompareKey::Playback(m)) => {
                let _ = self.tx.send(m);
            }
            Some(CompareKey::Swap) => self.solid_is_controlled = !self.solid_is_controlled,
            Some(CompareKey::Camera) => self.camera = self.camera.next(),
            Some(CompareKey::Quit) => event_loop.exit(),
            None => {}
        }
    }
}

/// `0.25`, `0.5`, `1`, `2`, `4`.
fn format_speed(s: f64) -> String {
    if s.fract() == 0.0 {
        format!("{s:.0}")
    } else {
        format!("{s}")
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_none() {
            let title = format!("rollsim — {}: RAC on and off", self.history.scene.name);
            match open_gpu(
                event_loop,
                &title,
                self.opts_size,
                self.present,
                self.max_fps,
            ) {
                Ok(g) => {
                    println!(
                        "rollsim replay --compare: adapter {}",
                        g.adapter.replace('\n', "; ")
                    );
                    self.gpu = Some(g);
                }
                Err(e) => {
                    self.error = Some(e);
                    event_loop.exit();
                }
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(Err(e)) = self.gpu.as_mut().map(|gpu| gpu.resize(size)) {
                    self.error = Some(e);
                    event_loop.exit();
                }
            }
            WindowEvent::KeyboardInput { event, .. } => {
                if event.state != ElementState::Pressed {
                    return;
                }
                if let PhysicalKey::Code(code) = event.physical_key {
                    // Only scrubbing repeats while a key is held.
                    let scrub = matches!(code, KeyCode::ArrowLeft | KeyCode::ArrowRight);
                    if !event.repeat || scrub {
                        self.key(event_loop, code);
                    }
                }
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(g) = self.gpu.as_mut() {
            g.pace(event_loop);
        }
    }
}

/// Opens the compare view and runs it until the window closes (Esc), the
/// bench ends or `exit_after` passes.
pub fn run(opts: CompareOptions) -> anyhow::Result<()> {
    check_display()?;
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow::anyhow!("cannot connect to the display: {e}. Use `rollsim replay DIR --compare --out OUT` without a display.")
    })?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let state = Arc::new(PlaybackState::default());
    let (tx, rx) = std::sync::mpsc::channel();
    let (htx, hrx) = std::sync::mpsc::channel();
    let physics = spawn_playback(opts.replay, opts.start, opts.paused, state.clone(), rx, htx)?;
    let history = hrx
        .recv()
        .context("the compare physics thread ended before the replay was done")?;
    println!(
        "rollsim replay --compare: RAC on {}, RAC off {}; keys: P pause, \u{2190}/\u{2192} scrub, [ ] speed, R restart, S swap solid truck, C camera, Esc quit",
        outcome(&history.on),
        outcome(&history.off)
    );
    lower_render_priority();
    let mut app = App {
        opts_size: opts.size,
        present: opts.present,
        max_fps: opts.max_fps,
        bench_seconds: opts.bench_seconds,
        exit_after: opts.exit_after,
        history,
        state,
        tx: tx.clone(),
        gpu: None,
        error: None,
        camera: opts.camera,
        solid_is_controlled: true,
        started: Instant::now(),
        last_frame: None,
        frame_times: LatencyStats::default(),
        frames: 0,
        bench_start: None,
        report: None,
    };
    let run = event_loop.run_app(&mut app);
    let _ = tx.send(PlaybackMsg::Stop);
    let _ = physics.join();
    run.context("the window's event loop failed")?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    if let Some(r) = app.report.take() {
        println!("{r}");
    }
    Ok(())
}

fn outcome(s: &rollsim_core::sim::Summary) -> &'static str {
    if s.rolled_over {
        "rolls over"
    } else if s.wheel_lift {
        "lifts its wheels"
    } else if s.completed {
        "completes"
    } else {
        "stays upright"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_plays_pauses_scrubs_and_changes_speed() {
        let mut c = Clock::new(10.0);
        c.advance(1.0);
        assert_eq!(c.t, 1.0);
        c.apply(PlaybackMsg::Speed(1));
        c.advance(1.0);
        assert_eq!(c.t, 3.0);
        for _ in 0..5 {
            c.apply(PlaybackMsg::Speed(1));
        }
        assert_eq!(SPEEDS[c.speed], 4.0);
        for _ in 0..9 {
            c.apply(PlaybackMsg::Speed(-1));
        }
        assert_eq!(SPEEDS[c.speed], 0.25);
        c.apply(PlaybackMsg::TogglePause);
        c.advance(5.0);
        assert_eq!(c.t, 3.0, "paused");
        c.apply(PlaybackMsg::Scrub(-5.0));
        assert_eq!(c.t, 0.0);
        c.apply(PlaybackMsg::Scrub(20.0));
        assert_eq!(c.t, 10.0);
        c.apply(PlaybackMsg::Restart);
        assert_eq!((c.t, c.paused), (0.0, false));
        c.advance(100.0);
        assert_eq!(c.t, 10.0, "holds at the end");
    }

    #[test]
    fn keys_map_to_the_documented_actions() {
        assert_eq!(map_compare_key(KeyCode::Escape), Some(CompareKey::Quit));
        assert_eq!(map_compare_key(KeyCode::KeyS), Some(CompareKey::Swap));
        assert_eq!(
            map_compare_key(KeyCode::BracketRight),
            Some(CompareKey::Playback(PlaybackMsg::Speed(1)))
        );
        assert_eq!(
            map_compare_key(KeyCode::ArrowLeft),
            Some(CompareKey::Playback(PlaybackMsg::Scrub(-SCRUB_STEP)))
        );
        assert_eq!(
            map_compare_key(KeyCode::KeyR),
            Some(CompareKey::Playback(PlaybackMsg::Restart))
        );
        assert_eq!(map_compare_key(KeyCode::KeyX), None);
    }
}
