//! Progress of long work on stderr: a bar with ETA on a terminal, else a
//! plain line every [`PROGRESS_EVERY_S`] seconds and at the end (so a job in
//! a batch system or a pipe says how far it is).

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Seconds between the plain progress lines when stderr is not a terminal.
pub const PROGRESS_EVERY_S: u64 = 10;

/// Counts done items of `total`, shared between worker threads.
pub struct Progress {
    what: &'static str,
    unit: &'static str,
    bar: Option<ProgressBar>,
    total: usize,
    done: AtomicUsize,
    start: Instant,
    last: Mutex<Instant>,
}

impl Progress {
    /// Progress of `total` `unit`s of `what` (`sweep`, `runs`).
    pub fn new(what: &'static str, unit: &'static str, total: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let pb = ProgressBar::new(total as u64);
            let template = format!(
                "{what}: {{bar:40}} {{pos}}/{{len}} {unit}  {{elapsed_precise}} (eta {{eta}})"
            );
            pb.set_style(ProgressStyle::with_template(&template).expect("valid template"));
            pb
        });
        Self {
            what,
            unit,
            bar,
            total,
            done: AtomicUsize::new(0),
            start: Instant::now(),
            last: Mutex::new(Instant::now()),
        }
    }

    /// One more item done.
    pub fn inc(&self) {
        let done = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        if let Some(pb) = &self.bar {
            pb.inc(1);
            return;
        }
        let Ok(mut last) = self.last.lock() else {
            return;
        };
        if done < self.total && last.elapsed() < Duration::from_secs(PROGRESS_EVERY_S) {
            return;
        }
        *last = Instant::now();
        let el = self.start.elapsed().as_secs_f64();
        let eta = el / done as f64 * self.total.saturating_sub(done) as f64;
        eprintln!(
            "{}: {done}/{} {} ({:.0} %), {el:.1} s elapsed, eta {eta:.1} s",
            self.what,
            self.total,
            self.unit,
            100.0 * done as f64 / self.total.max(1) as f64
        );
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(pb) = &self.bar {
            pb.finish_and_clear();
        }
    }
}

/// The core's [`rollsim_core::experiments::progress::Progress`] observer,
/// drawn as [`Progress`] (one bar or line series per phase).
#[derive(Default)]
pub struct Reporter {
    phase: Mutex<Option<Progress>>,
}

impl rollsim_core::experiments::progress::Progress for Reporter {
    fn begin(&self, what: &'static str, unit: &'static str, total: usize) {
        if let Ok(mut p) = self.phase.lock() {
            *p = Some(Progress::new(what, unit, total));
        }
    }
    fn tick(&self) {
        if let Ok(p) = self.phase.lock() {
            if let Some(p) = p.as_ref() {
                p.inc();
            }
        }
    }
    fn end(&self) {
        if let Ok(mut p) = self.phase.lock() {
            if let Some(p) = p.take() {
                p.finish();
            }
        }
    }
}
