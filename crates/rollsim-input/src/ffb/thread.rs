//! The force-feedback thread: runs [`FfbLaw`] at a fixed rate on its own thread.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::{FfbCell, FfbConfig, FfbError, FfbLaw, ForceFeedbackSink, NullSink};
use crate::util::lock;

/// After this many consecutive sink errors the device is considered lost.
const MAX_CONSECUTIVE_ERRORS: u32 = 50;

#[derive(Debug, Default)]
struct Shared {
    stop: AtomicBool,
    paused: AtomicBool,
    updates: AtomicU64,
    messages: Mutex<Vec<String>>,
}

impl Shared {
    fn message(&self, m: String) {
        lock(&self.messages).push(m);
    }
}

/// Runs the force-feedback law at `FfbConfig::rate_hz` (nominal 1 kHz) from its own
/// thread, reading the latest [`FfbCell`] value and writing to a [`ForceFeedbackSink`].
///
/// - Pause ([`ForceFeedbackThread::set_paused`]) sends zero at once (no slew) every tick.
/// - Input older than `stale_ms`, or an empty cell, fades to zero.
/// - Stop (or drop) joins the thread, then sends zero and calls `stop` on the sink.
/// - A sink failing 50 times in a row is replaced by a [`NullSink`] with a message.
#[derive(Debug)]
pub struct ForceFeedbackThread {
    shared: Arc<Shared>,
    handle: Option<JoinHandle<()>>,
    rate_hz: f64,
}

impl ForceFeedbackThread {
    /// Starts the thread.
    pub fn spawn(
        cell: FfbCell,
        sink: Box<dyn ForceFeedbackSink>,
        config: FfbConfig,
    ) -> Result<Self, FfbError> {
        let rate_hz = if config.rate_hz.is_finite() {
            config.rate_hz.clamp(100.0, 1000.0)
        } else {
            1000.0
        };
        let shared = Arc::new(Shared::default());
        let s = shared.clone();
        let handle = std::thread::Builder::new()
            .name("rollsim-ffb".into())
            .spawn(move || run(cell, sink, config, rate_hz, &s))
            .map_err(FfbError::Spawn)?;
        Ok(Self {
            shared,
            handle: Some(handle),
            rate_hz,
        })
    }

    /// Pauses (zero force) or resumes.
    pub fn set_paused(&self, paused: bool) {
        self.shared.paused.store(paused, Ordering::SeqCst);
        if let Some(h) = &self.handle {
            h.thread().unpark();
        }
    }

    /// Whether paused.
    pub fn is_paused(&self) -> bool {
        self.shared.paused.load(Ordering::SeqCst)
    }

    /// The update rate actually used \[Hz].
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Number of ticks (sink updates) so far.
    pub fn updates(&self) -> u64 {
        self.shared.updates.load(Ordering::SeqCst)
    }

    /// Takes the messages (e.g. "Force feedback lost") since the last call.
    pub fn drain_messages(&self) -> Vec<String> {
        std::mem::take(&mut *lock(&self.shared.messages))
    }

    /// Stops the thread: joins it; the thread zeroes the force and stops the sink last.
    pub fn stop(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        if let Some(h) = self.handle.take() {
            h.thread().unpark();
            let _ = h.join();
        }
    }
}

impl Drop for ForceFeedbackThread {
    fn drop(&mut self) {
        self.shutdown();
    }
}

fn run(
    cell: FfbCell,
    mut sink: Box<dyn ForceFeedbackSink>,
    config: FfbConfig,
    rate_hz: f64,
    shared: &Shared,
) {
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let stale = Duration::from_secs_f64(config.stale_ms.clamp(10.0, 10_000.0) / 1000.0);
    let mut law = FfbLaw::new(config);
    let mut last_seq = None;
    let mut last_change = Instant::now();
    let mut prev = Instant::now();
    let mut next = prev;
    let mut errors = 0u32;
    while !shared.stop.load(Ordering::SeqCst) {
        let now = Instant::now();
        let dt = now.duration_since(prev).as_secs_f64();
        prev = now;
        let (seq, input) = cell.latest_with_seq();
        if last_seq != Some(seq) {
            last_seq = Some(seq);
            last_change = now;
        }
        let force = if shared.paused.load(Ordering::SeqCst) {
            law.reset();
            0.0
        } else {
            let fresh = now.duration_since(last_change) <= stale;
            law.step(input.as_ref().filter(|_| fresh), dt)
        };
        match sink.set_force(force) {
            Ok(()) => errors = 0,
            Err(e) => {
                errors += 1;
                if errors >= MAX_CONSECUTIVE_ERRORS {
                    shared.message(format!("Force feedback lost ({}): {e}", sink.name()));
                    let _ = sink.stop();
                    sink = Box::new(NullSink);
                    errors = 0;
                }
            }
        }
        shared.updates.fetch_add(1, Ordering::SeqCst);

        next += period;
        let now = Instant::now();
        if next <= now {
            // Fell behind (machine busy): do not try to catch up with a burst.
            next = now + period;
        }
        // park_timeout may wake early (unpark, spurious): loop until the deadline.
        while !shared.stop.load(Ordering::SeqCst) {
            let now = Instant::now();
            if now >= next {
                break;
            }
            std::thread::park_timeout(next - now);
            if shared.paused.load(Ordering::SeqCst) && law.output() != 0.0 {
                break;
            }
        }
    }
    let _ = sink.set_force(0.0);
    let _ = sink.stop();
}
