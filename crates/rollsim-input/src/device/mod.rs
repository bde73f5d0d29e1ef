//! Device layer: the [`InputSource`] trait, its gilrs implementation, a scripted fake,
//! and the [`InputManager`] that combines devices and keyboard into one command.

mod fake;
mod gilrs_source;
mod manager;

pub use fake::{ScriptedSource, ScriptedSourceHandle};
pub use gilrs_source::GilrsSource;
pub use manager::{HudMessage, InputManager, MessageLevel, SteeringSource};

use crate::controls::{Axis, Button};

/// Errors starting a device backend.
#[derive(Debug, thiserror::Error)]
pub enum DeviceError {
    /// The backend could not start (no udev, unsupported platform, ...).
    #[error("{backend} could not start: {message}")]
    Init {
        /// Which backend.
        backend: &'static str,
        /// Why.
        message: String,
    },
}

/// Identifies a device within one [`InputSource`] (stable across a reconnect when the
/// backend can tell it is the same device, as gilrs does by UUID).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DeviceId(pub usize);

/// What a source knows about a device.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DeviceInfo {
    /// Human-readable name (e.g. "Logitech G29 Driving Force Racing Wheel").
    pub name: String,
    /// USB vendor id, if known.
    pub vendor_id: Option<u16>,
    /// USB product id, if known.
    pub product_id: Option<u16>,
    /// Whether the backend can rumble it (gamepad force feedback).
    pub rumble: bool,
    /// Device node (Linux: `/dev/input/eventN`), used to find the force-feedback node.
    pub path: Option<std::path::PathBuf>,
}

/// One thing that happened on a device since the last poll.
#[derive(Clone, Debug, PartialEq)]
pub enum InputEvent {
    /// A device appeared (at start-up or hot-plugged).
    Connected {
        /// Which.
        device: DeviceId,
        /// Its description.
        info: DeviceInfo,
    },
    /// A device went away; it sends nothing more until it reconnects.
    Disconnected {
        /// Which.
        device: DeviceId,
    },
    /// An analog value changed (raw: −1..1, or 0..1 for analog triggers).
    Axis {
        /// Which device.
        device: DeviceId,
        /// Which axis.
        axis: Axis,
        /// New raw value.
        value: f64,
    },
    /// A button went down or up.
    Button {
        /// Which device.
        device: DeviceId,
        /// Which button.
        button: Button,
        /// `true` = pressed.
        pressed: bool,
    },
}

/// A backend that reports devices and their values as events.
///
/// Sources never fail: a backend that cannot start is simply not created (see
/// [`GilrsSource::new`]), and a vanished device is reported as
/// [`InputEvent::Disconnected`].
pub trait InputSource: Send {
    /// A short name of the backend, for messages ("gilrs", "scripted").
    fn backend(&self) -> &str;

    /// Takes every event since the last call, oldest first.
    fn poll(&mut self) -> Vec<InputEvent>;

    /// The devices connected now.
    fn devices(&self) -> Vec<(DeviceId, DeviceInfo)>;

    /// Best-effort rumble, `strength` 0..1 (0 = off). The default does nothing.
    fn set_rumble(&mut self, _device: DeviceId, _strength: f64) {}
}
