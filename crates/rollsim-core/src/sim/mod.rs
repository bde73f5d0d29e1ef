//! Fixed-step simulation loop, integrator, telemetry and the snapshot types.
mod snapshot;
pub use snapshot::*;
