//! The interactive drive: a winit window on the render (main) thread, a
//! physics thread paced to wall time, an input thread polling devices and a
//! force-feedback thread. Data flows one way: input → [`CommandCell`] →
//! physics → [`SnapshotCell`] → render and force feedback.
pub mod cells;
pub mod compare;
pub mod compare_window;
pub mod controller_choice;
pub mod gpu;
pub mod input_thread;
pub mod physics;
pub mod present;
pub mod realtime;
pub mod recording;
pub mod stats;
pub mod window;

pub use cells::{CommandCell, Published, SnapshotCell};
pub use compare::{CompareHistory, CompareReplay};
pub use controller_choice::{choose_controller, ControllerChoice};
pub use gpu::check_display;
pub use physics::{spawn_physics, PhysicsConfig, PhysicsHandle, PhysicsMsg, PhysicsResult};
pub use present::{FrameLimit, PresentPath};
pub use recording::{RacReplay, Recording, ReplayRun};
pub use stats::{LatencyStats, PhysicsStats};
pub use window::{drive, DriveOptions};
