//! Fixed-step simulation loop (RK4), events, telemetry, summary and the
//! snapshot types the outside world reads.
mod events;
mod simulation;
mod snapshot;
mod telemetry;

pub use events::*;
pub use simulation::*;
pub use snapshot::*;
pub use telemetry::*;
