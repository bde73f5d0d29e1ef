//! Force feedback: the torque law, the latest-value cell the physics thread writes,
//! output sinks (evdev on Linux, null, recording fake) and the fixed-rate thread.
//!
//! # Sign convention
//! The normalised torque is in −1..1 and **positive turns the steering wheel to the
//! left**, like the steering-wheel angle. The rollover term is
//! `τ_R = −F_max · R · |R|` (docs/model.md §4.4, exponent 2): R > 0 means the right wheels
//! carry more load, as in a left turn, so the wheel is pushed to the right, i.e. to
//! steer **out of the turn**; its magnitude is `F_max · R²`. A centring spring
//! `−k · θ` and a damper `−c · θ̇` (θ steering-wheel angle \[rad], θ̇ \[rad/s]) are added
//! in rollsim rather than in the wheel, so any wheel with FF_CONSTANT works, and a
//! short jolt plus a ripple mark the RAC overriding the driver.

mod cell;
#[cfg(target_os = "linux")]
mod evdev_sink;
mod law;
mod sink;
mod thread;

pub use cell::FfbCell;
#[cfg(target_os = "linux")]
pub use evdev_sink::EvdevSink;
pub use law::{rollover_torque, rumble_strength, FfbConfig, FfbInput, FfbLaw};
pub use sink::{FfbError, ForceFeedbackSink, ForceSample, NullSink, RecordingSink, SinkRecording};
pub use thread::ForceFeedbackThread;

use crate::device::DeviceInfo;

/// A force-feedback capable event node (for listings).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FfDeviceInfo {
    /// Device node, e.g. `/dev/input/event5`.
    pub path: std::path::PathBuf,
    /// Device name.
    pub name: String,
    /// USB vendor id.
    pub vendor_id: u16,
    /// USB product id.
    pub product_id: u16,
    /// Supports FF_CONSTANT (needed for wheel torque).
    pub constant: bool,
    /// Supports FF_RUMBLE.
    pub rumble: bool,
}

/// Every evdev node with force feedback (empty off Linux or without /dev/input).
pub fn list_ff_devices() -> Vec<FfDeviceInfo> {
    #[cfg(target_os = "linux")]
    {
        evdev_sink::list()
    }
    #[cfg(not(target_os = "linux"))]
    {
        Vec::new()
    }
}

/// Opens the torque output for `wheel` (or the first FF_CONSTANT device when `None`).
/// Never fails: without a usable wheel it returns a [`NullSink`] and the reason.
pub fn open_wheel_sink(wheel: Option<&DeviceInfo>) -> (Box<dyn ForceFeedbackSink>, Option<String>) {
    #[cfg(target_os = "linux")]
    {
        match EvdevSink::find(wheel) {
            Ok(s) => {
                let msg = format!("Force feedback: {}", s.name());
                (Box::new(s), Some(msg))
            }
            Err(e) => (Box::new(NullSink), Some(format!("No force feedback: {e}"))),
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = wheel;
        (
            Box::new(NullSink),
            Some("No force feedback: wheel torque needs Linux evdev".to_owned()),
        )
    }
}
