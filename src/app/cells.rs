//! Latest-value cells between the threads (short mutexes, never held across work).

use std::sync::Mutex;
use std::time::Instant;

use rollsim_core::driver::DriverCommand;
use rollsim_core::sim::Snapshot;

/// The latest driver command, stamped with the instant its input was sampled.
#[derive(Debug, Default)]
pub struct CommandCell {
    inner: Mutex<(DriverCommand, Option<Instant>)>,
}

impl CommandCell {
    /// Publishes a command sampled at `sampled`.
    pub fn set(&self, cmd: DriverCommand, sampled: Instant) {
        let mut g = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        *g = (cmd, Some(sampled));
    }
    /// The latest command and its sample instant, without waiting: `None`
    /// while another thread holds the cell (the physics thread then keeps its
    /// previous command rather than block behind a lower-priority thread).
    pub fn try_get(&self) -> Option<(DriverCommand, Option<Instant>)> {
        match self.inner.try_lock() {
            Ok(g) => Some(*g),
            Err(std::sync::TryLockError::Poisoned(e)) => Some(*e.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => None,
        }
    }
}

/// What the physics thread publishes after each batch of steps.
#[derive(Clone, Copy, Debug)]
pub struct Published {
    /// The newest snapshot.
    pub current: Snapshot,
    /// The one before it (for interpolation).
    pub previous: Snapshot,
    /// Wall instant at which `current` was published.
    pub at: Instant,
    /// Wall instant at which `previous` was published.
    pub previous_at: Instant,
    /// Sample instant of the newest input that `current` includes.
    pub input_sampled: Option<Instant>,
    /// Run number (increments on restart).
    pub run: u64,
    /// Simulation paused.
    pub paused: bool,
}

/// The latest published snapshot.
#[derive(Debug, Default)]
pub struct SnapshotCell {
    inner: Mutex<Option<Published>>,
}

impl SnapshotCell {
    /// Publishes `snap`, keeping the previous one for interpolation.
    pub fn publish(&self, snap: Snapshot, input_sampled: Option<Instant>, run: u64, paused: bool) {
        let g = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        Self::store(g, snap, input_sampled, run, paused);
    }

    /// Like [`Self::publish`] but never waits; returns `false` (nothing
    /// published) while a reader holds the cell.
    pub fn try_publish(
        &self,
        snap: Snapshot,
        input_sampled: Option<Instant>,
        run: u64,
        paused: bool,
    ) -> bool {
        let g = match self.inner.try_lock() {
            Ok(g) => g,
            Err(std::sync::TryLockError::Poisoned(e)) => e.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) => return false,
        };
        Self::store(g, snap, input_sampled, run, paused);
        true
    }

    fn store(
        mut g: std::sync::MutexGuard<'_, Option<Published>>,
        snap: Snapshot,
        input_sampled: Option<Instant>,
        run: u64,
        paused: bool,
    ) {
        let now = Instant::now();
        let (previous, previous_at) = match g.as_ref() {
            Some(p) if p.run == run => (p.current, p.at),
            _ => (snap, now),
        };
        *g = Some(Published {
            current: snap,
            previous,
            at: now,
            previous_at,
            input_sampled,
            run,
            paused,
        });
    }
    /// The latest publication.
    pub fn latest(&self) -> Option<Published> {
        *self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }
}
