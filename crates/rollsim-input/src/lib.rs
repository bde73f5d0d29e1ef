//! # rollsim-input
//!
//! The input layer of rollsim: wheels and gamepads (gilrs), keyboard fallback,
//! calibration file and force feedback (evdev on Linux). No window-system, GPU or GUI
//! dependency: the app maps its own keyboard events to [`Key`] and calls in.
//!
//! Units and signs: steering-wheel angles in radians, **positive to the left**
//! (ISO 8855); pedals 0..1; force-feedback torque normalised −1..1, positive turning
//! the wheel to the left (see [`ffb`] for the law and its sign).
//!
//! Typical wiring (app side):
//! ```no_run
//! use rollsim_input::{Calibration, InputManager, Key};
//! use rollsim_input::ffb::{open_wheel_sink, FfbCell, ForceFeedbackThread};
//!
//! let (cal, _path) = Calibration::load_default_location().unwrap_or_default();
//! let mut input = InputManager::with_gilrs(&cal);
//! let cell = FfbCell::new(); // the physics thread calls cell.publish_snapshot(&snap)
//! let (sink, note) = open_wheel_sink(input.active_device());
//! let ffb = ForceFeedbackThread::spawn(cell.clone(), sink, cal.ffb.clone());
//! input.key_event(Key::Left, true);
//! let cmd = input.update(1.0 / 60.0); // → physics thread
//! for action in input.drain_actions() { /* restart, toggle RAC, ... */ }
//! for msg in input.drain_messages() { /* HUD */ }
//! # let _ = (cmd, note, ffb);
//! ```

#![warn(missing_docs)]

pub mod calibration;
pub mod controls;
pub mod device;
pub mod ffb;
pub mod keyboard;
pub mod mapping;
mod util;

pub use calibration::{calibration_path, Calibration, CalibrationError};
pub use controls::{Axis, Button};
pub use device::{
    DeviceError, DeviceId, DeviceInfo, GilrsSource, HudMessage, InputEvent, InputManager,
    InputSource, MessageLevel, ScriptedSource, ScriptedSourceHandle, SteeringSource,
};
pub use keyboard::{Key, KeyboardConfig, KeyboardDriver};
pub use mapping::{InputAction, PedalAxis, SteeringAxis};
