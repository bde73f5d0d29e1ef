//! Small helpers shared inside the crate.

use std::sync::{Mutex, MutexGuard};

/// Locks `m`, carrying on with the data if a panicking holder poisoned it: every
/// mutex in this crate guards plain values that stay consistent between statements.
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Moves `x` towards `target` by at most `step` (≥ 0), without overshoot.
pub(crate) fn toward(x: f64, target: f64, step: f64) -> f64 {
    if (target - x).abs() <= step {
        target
    } else {
        x + step.copysign(target - x)
    }
}
