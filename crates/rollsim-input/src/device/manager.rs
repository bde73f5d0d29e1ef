//! Combines every device and the keyboard into one [`DriverCommand`].

use std::collections::BTreeMap;

use rollsim_core::driver::DriverCommand;

use super::{DeviceId, DeviceInfo, GilrsSource, InputEvent, InputSource};
use crate::calibration::Calibration;
use crate::ffb::{rumble_strength, FfbConfig};
use crate::keyboard::{Key, KeyboardDriver};
use crate::mapping::{pedal_command, AxisValues, DeviceMapping, InputAction, MappedAxes};

/// How important a HUD message is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MessageLevel {
    /// Informational (device connected, keyboard in use).
    Info,
    /// Something the driver should notice (device lost, steering held).
    Warning,
}

/// A line for the HUD.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HudMessage {
    /// Importance.
    pub level: MessageLevel,
    /// Text.
    pub text: String,
}

impl HudMessage {
    fn info(text: impl Into<String>) -> Self {
        Self {
            level: MessageLevel::Info,
            text: text.into(),
        }
    }
    fn warning(text: impl Into<String>) -> Self {
        Self {
            level: MessageLevel::Warning,
            text: text.into(),
        }
    }
}

/// Who currently provides the steering angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SteeringSource {
    /// A connected device that has been moved.
    Device,
    /// The last value of a device that disconnected, until a device or the arrows take over.
    Held,
    /// The keyboard ramp.
    Keyboard,
}

type DevKey = (usize, DeviceId);

#[derive(Debug)]
struct Dev {
    info: DeviceInfo,
    connected: bool,
    axes: AxisValues,
    mapped: MappedAxes,
}

/// Devices + keyboard → one [`DriverCommand`], discrete [`InputAction`]s and HUD messages.
///
/// Arbitration:
/// - steering comes from the most recently moved connected device (steering outside its
///   deadzone or a pedal pressed); otherwise from the keyboard;
/// - when that device disconnects, the steering **holds its last value** ("Wheel
///   disconnected: steering held") and the pedals release (cruise control holds the speed),
///   until the same or another device reports its steering axis / moves, or an arrow key
///   is pressed (the keyboard ramp then continues from the held angle);
/// - throttle and brake are the larger of the active device's and the keyboard's, and
///   `pedals` is `true` only while one of them is pressed beyond its deadzone.
pub struct InputManager {
    sources: Vec<Box<dyn InputSource>>,
    mapping: DeviceMapping,
    ffb: FfbConfig,
    keyboard: KeyboardDriver,
    devices: BTreeMap<DevKey, Dev>,
    active: Option<DevKey>,
    held: Option<(f64, DevKey)>,
    messages: Vec<HudMessage>,
    actions: Vec<InputAction>,
    last_rumble: f64,
}

impl std::fmt::Debug for InputManager {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InputManager")
            .field("sources", &self.sources.len())
            .field("devices", &self.devices)
            .field("active", &self.active)
            .field("held", &self.held)
            .finish_non_exhaustive()
    }
}

impl InputManager {
    /// Keyboard only (add devices with [`InputManager::add_source`]).
    pub fn new(calibration: &Calibration) -> Self {
        Self {
            sources: Vec::new(),
            mapping: calibration.device_mapping(),
            ffb: calibration.ffb.clone(),
            keyboard: KeyboardDriver::new(
                calibration.keyboard.clone(),
                calibration.lock_to_lock_deg,
            ),
            devices: BTreeMap::new(),
            active: None,
            held: None,
            messages: Vec::new(),
            actions: Vec::new(),
            last_rumble: 0.0,
        }
    }

    /// Keyboard plus gilrs devices. Never fails: if gilrs cannot start (e.g. no udev) a
    /// warning is queued and the keyboard drives; with zero devices an info line says so.
    pub fn with_gilrs(calibration: &Calibration) -> Self {
        let mut m = Self::new(calibration);
        match GilrsSource::new() {
            Ok(src) => {
                if src.devices().is_empty() {
                    m.messages.push(HudMessage::info(
                        "No wheel or gamepad: keyboard driving (arrows steer, Up throttle, Down brake)",
                    ));
                }
                m.add_source(Box::new(src));
            }
            Err(e) => m.messages.push(HudMessage::warning(format!(
                "Gamepad support unavailable ({e}): keyboard only"
            ))),
        }
        m
    }

    /// Adds a device backend.
    pub fn add_source(&mut self, source: Box<dyn InputSource>) {
        self.sources.push(source);
    }

    /// Applies a new calibration (mapping, keyboard rates, rumble gains) from now on.
    pub fn set_calibration(&mut self, calibration: &Calibration) {
        let angle = self.keyboard.angle();
        self.mapping = calibration.device_mapping();
        self.ffb = calibration.ffb.clone();
        self.keyboard =
            KeyboardDriver::new(calibration.keyboard.clone(), calibration.lock_to_lock_deg);
        self.keyboard.set_angle(angle);
        for d in self.devices.values_mut() {
            d.mapped = self.mapping.map(&d.axes);
        }
    }

    /// A keyboard key went down or up (see [`KeyboardDriver::key_event`]).
    pub fn key_event(&mut self, key: Key, pressed: bool) {
        if pressed && matches!(key, Key::Left | Key::Right) && self.active.is_none() {
            if let Some((angle, _)) = self.held.take() {
                self.keyboard.set_angle(angle);
                self.messages
                    .push(HudMessage::info("Keyboard steering from the held angle"));
            }
        }
        self.keyboard.key_event(key, pressed);
        self.actions.extend(self.keyboard.drain_actions());
    }

    /// Releases every key and centres the keyboard wheel (e.g. on focus loss).
    pub fn reset_keyboard(&mut self) {
        self.keyboard.reset();
    }

    /// Polls every source, advances the keyboard ramp by `dt` \[s] and returns the command.
    pub fn update(&mut self, dt: f64) -> DriverCommand {
        for i in 0..self.sources.len() {
            let events = self.sources[i].poll();
            for ev in events {
                self.handle(i, ev);
            }
        }
        let kb = self.keyboard.update(dt);
        self.actions.extend(self.keyboard.drain_actions());
        let dev = self.active_mapped();
        let steering_wheel_angle = match (dev, self.held) {
            (Some(d), _) => d.steering_wheel_angle,
            (None, Some((h, _))) => h,
            (None, None) => kb.steering_wheel_angle,
        };
        let d = dev.unwrap_or_default();
        pedal_command(
            steering_wheel_angle,
            d.throttle.max(kb.throttle),
            d.brake.max(kb.brake),
        )
    }

    /// The active device, while it is connected.
    fn active_dev(&self) -> Option<&Dev> {
        self.active
            .and_then(|k| self.devices.get(&k))
            .filter(|d| d.connected)
    }

    fn active_mapped(&self) -> Option<MappedAxes> {
        self.active_dev().map(|d| d.mapped)
    }

    fn handle(&mut self, source: usize, ev: InputEvent) {
        match ev {
            InputEvent::Connected { device, info } => {
                let key = (source, device);
                let dev = self.devices.entry(key).or_insert_with(|| Dev {
                    info: info.clone(),
                    connected: false,
                    axes: AxisValues::new(),
                    mapped: MappedAxes::default(),
                });
                let was_connected = dev.connected;
                dev.info = info;
                if !was_connected {
                    dev.connected = true;
                    dev.axes.clear();
                    dev.mapped = MappedAxes::default();
                    let name = dev.info.name.clone();
                    self.messages
                        .push(HudMessage::info(format!("Device connected: {name}")));
                }
            }
            InputEvent::Disconnected { device } => {
                let key = (source, device);
                let Some(dev) = self.devices.get_mut(&key) else {
                    return;
                };
                if !dev.connected {
                    return;
                }
                dev.connected = false;
                let last = dev.mapped;
                dev.axes.clear();
                dev.mapped = MappedAxes::default();
                let name = dev.info.name.clone();
                if self.active == Some(key) {
                    self.active = None;
                    self.held = Some((last.steering_wheel_angle, key));
                    self.messages.push(HudMessage::warning(format!(
                        "Wheel disconnected: steering held ({name})"
                    )));
                } else {
                    self.messages
                        .push(HudMessage::info(format!("Device disconnected: {name}")));
                }
            }
            InputEvent::Axis {
                device,
                axis,
                value,
            } => {
                let key = (source, device);
                let dev = self.devices.entry(key).or_insert_with(|| Dev {
                    info: DeviceInfo {
                        name: format!("device {}", device.0),
                        ..DeviceInfo::default()
                    },
                    connected: true,
                    axes: AxisValues::new(),
                    mapped: MappedAxes::default(),
                });
                if !dev.connected {
                    return;
                }
                dev.axes.set(axis, value);
                dev.mapped = self.mapping.map(&dev.axes);
                let mapped = dev.mapped;
                if self.active != Some(key) && self.mapping.uses_axis(axis) {
                    // The device that was holding the steering takes it back on any
                    // steering report, even at centre; others must move.
                    let was_holder = self.held.is_some_and(|(_, k)| k == key)
                        && axis == self.mapping.steering.axis;
                    if was_holder || mapped.steering_moved || mapped.pedals_pressed() {
                        self.active = Some(key);
                        self.held = None;
                        self.messages
                            .push(HudMessage::info(format!("Steering: {}", dev.info.name)));
                    }
                }
            }
            InputEvent::Button {
                device,
                button,
                pressed,
            } => {
                let connected = self
                    .devices
                    .get(&(source, device))
                    .is_none_or(|d| d.connected);
                if pressed && connected {
                    if let Some(a) = self.mapping.buttons.action_for(button) {
                        self.actions.push(a);
                    }
                }
            }
        }
    }

    /// Takes the actions (keys and device buttons) since the last call, oldest first.
    pub fn drain_actions(&mut self) -> Vec<InputAction> {
        std::mem::take(&mut self.actions)
    }

    /// Takes the HUD messages since the last call, oldest first.
    pub fn drain_messages(&mut self) -> Vec<HudMessage> {
        std::mem::take(&mut self.messages)
    }

    /// Who provides the steering now.
    pub fn steering_source(&self) -> SteeringSource {
        if self.active_mapped().is_some() {
            SteeringSource::Device
        } else if self.held.is_some() {
            SteeringSource::Held
        } else {
            SteeringSource::Keyboard
        }
    }

    /// The device that steers now, if any.
    pub fn active_device(&self) -> Option<&DeviceInfo> {
        self.active_dev().map(|d| &d.info)
    }

    /// Every connected device (as seen by the last [`InputManager::update`]).
    pub fn connected_devices(&self) -> Vec<DeviceInfo> {
        self.devices
            .values()
            .filter(|d| d.connected)
            .map(|d| d.info.clone())
            .collect()
    }

    /// Gamepad rumble cue from the rollover coefficient R (−1..1): rumbles the active
    /// device as |R| nears the boundary (see [`rumble_strength`]). Best effort; call it
    /// with each new snapshot.
    pub fn set_rollover_feedback(&mut self, rollover_coefficient: f64) {
        let s = rumble_strength(rollover_coefficient, &self.ffb);
        if (s - self.last_rumble).abs() < 0.02 && !(s == 0.0 && self.last_rumble != 0.0) {
            return;
        }
        self.last_rumble = s;
        let Some((source, device)) = self.active else {
            return;
        };
        if self.active_dev().is_some_and(|d| d.info.rumble) {
            if let Some(src) = self.sources.get_mut(source) {
                src.set_rumble(device, s);
            }
        }
    }
}
