//! Where the torque goes: the [`ForceFeedbackSink`] trait, a null sink and a recording fake.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::util::lock;

/// Errors of a force-feedback output.
#[derive(Debug, thiserror::Error)]
pub enum FfbError {
    /// No device with the needed capability.
    #[error("no force-feedback wheel found (need FF_CONSTANT on a /dev/input/event* node)")]
    NoDevice,
    /// The device lacks FF_CONSTANT.
    #[error("{path}: {name} does not support FF_CONSTANT")]
    NotSupported {
        /// Device node.
        path: std::path::PathBuf,
        /// Device name.
        name: String,
    },
    /// An I/O error talking to the device.
    #[error("{path}: {what}: {source}")]
    Io {
        /// Device node.
        path: std::path::PathBuf,
        /// What was being done.
        what: &'static str,
        /// The error.
        source: std::io::Error,
    },
    /// The force-feedback thread could not be started.
    #[error("cannot start the force-feedback thread: {0}")]
    Spawn(std::io::Error),
}

/// A torque output.
pub trait ForceFeedbackSink: Send {
    /// Sets the torque, normalised −1..1, **positive turns the wheel to the left**.
    /// Called at the thread's rate (≥ 200 Hz); implementations must be quick.
    fn set_force(&mut self, f: f64) -> Result<(), FfbError>;

    /// Zeroes and stops the output (on exit).
    fn stop(&mut self) -> Result<(), FfbError>;

    /// Name for messages.
    fn name(&self) -> &str;
}

/// Discards everything: used when there is no wheel.
#[derive(Clone, Copy, Debug, Default)]
pub struct NullSink;

impl ForceFeedbackSink for NullSink {
    fn set_force(&mut self, _f: f64) -> Result<(), FfbError> {
        Ok(())
    }
    fn stop(&mut self) -> Result<(), FfbError> {
        Ok(())
    }
    fn name(&self) -> &str {
        "none"
    }
}

/// One recorded `set_force` call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceSample {
    /// When it was sent.
    pub at: Instant,
    /// The normalised torque.
    pub force: f64,
}

#[derive(Debug, Default)]
struct Rec {
    samples: Vec<ForceSample>,
    stops: usize,
}

/// A fake sink that records every call; read it through its [`SinkRecording`].
#[derive(Debug)]
pub struct RecordingSink {
    rec: Arc<Mutex<Rec>>,
}

/// The test's view of a [`RecordingSink`] (clonable, usable while the sink runs in a thread).
#[derive(Clone, Debug)]
pub struct SinkRecording {
    rec: Arc<Mutex<Rec>>,
}

impl RecordingSink {
    /// A sink and its recording.
    pub fn new() -> (Self, SinkRecording) {
        let rec = Arc::new(Mutex::new(Rec::default()));
        (Self { rec: rec.clone() }, SinkRecording { rec })
    }
}

impl ForceFeedbackSink for RecordingSink {
    fn set_force(&mut self, f: f64) -> Result<(), FfbError> {
        lock(&self.rec).samples.push(ForceSample {
            at: Instant::now(),
            force: f,
        });
        Ok(())
    }
    fn stop(&mut self) -> Result<(), FfbError> {
        lock(&self.rec).stops += 1;
        Ok(())
    }
    fn name(&self) -> &str {
        "recording"
    }
}

impl SinkRecording {
    /// Every sample so far.
    pub fn samples(&self) -> Vec<ForceSample> {
        lock(&self.rec).samples.clone()
    }
    /// Number of `set_force` calls so far.
    pub fn count(&self) -> usize {
        lock(&self.rec).samples.len()
    }
    /// The last force sent.
    pub fn last(&self) -> Option<f64> {
        lock(&self.rec).samples.last().map(|s| s.force)
    }
    /// Number of `stop` calls.
    pub fn stops(&self) -> usize {
        lock(&self.rec).stops
    }
}
