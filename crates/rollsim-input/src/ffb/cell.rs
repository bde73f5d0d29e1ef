//! The latest-value cell between the physics thread (writer) and the force-feedback
//! thread (reader).

use std::sync::{Arc, Mutex};

use rollsim_core::sim::Snapshot;

use super::FfbInput;
use crate::util::lock;

#[derive(Debug, Default)]
struct State {
    seq: u64,
    value: Option<FfbInput>,
}

/// Latest [`FfbInput`], shared by cloning. Writers overwrite, readers copy; the mutex is
/// held only for a copy of a few words, so neither side blocks the other noticeably.
#[derive(Clone, Debug, Default)]
pub struct FfbCell {
    inner: Arc<Mutex<State>>,
}

impl FfbCell {
    /// An empty cell (the force-feedback thread sends zero until something is published).
    pub fn new() -> Self {
        Self::default()
    }

    /// Publishes a new value.
    pub fn publish(&self, input: FfbInput) {
        let mut s = lock(&self.inner);
        s.seq = s.seq.wrapping_add(1);
        s.value = Some(input);
    }

    /// Publishes the relevant fields of a snapshot.
    pub fn publish_snapshot(&self, snapshot: &Snapshot) {
        self.publish(FfbInput::from_snapshot(snapshot));
    }

    /// Empties the cell (the force fades to zero).
    pub fn clear(&self) {
        let mut s = lock(&self.inner);
        s.seq = s.seq.wrapping_add(1);
        s.value = None;
    }

    /// The latest value.
    pub fn latest(&self) -> Option<FfbInput> {
        lock(&self.inner).value
    }

    /// The latest value with its sequence number (incremented by every write).
    pub fn latest_with_seq(&self) -> (u64, Option<FfbInput>) {
        let s = lock(&self.inner);
        (s.seq, s.value)
    }
}
