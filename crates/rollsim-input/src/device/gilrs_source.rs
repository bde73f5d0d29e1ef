//! [`InputSource`] over gilrs: wheels and gamepads, hot-plug, best-effort rumble.

use std::collections::HashMap;

use gilrs::ff::{BaseEffect, BaseEffectType, Effect, EffectBuilder, Replay, Ticks};
use gilrs::{EventType, GamepadId, Gilrs};

use super::{DeviceError, DeviceId, DeviceInfo, InputEvent, InputSource};
use crate::controls::{Axis, Button};

/// Wheels and gamepads through gilrs.
///
/// gilrs reads wheels as generic gamepads: the wheel rotation on `LeftStickX` (−1 = full
/// left), pedals on Y/Z/RZ axes in a model-specific order. Devices present at start-up
/// are reported as [`InputEvent::Connected`] on the first poll.
pub struct GilrsSource {
    gilrs: Gilrs,
    pending: Vec<InputEvent>,
    ids: HashMap<usize, GamepadId>,
    rumble: HashMap<usize, (Effect, f64)>,
}

impl std::fmt::Debug for GilrsSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GilrsSource")
            .field("devices", &self.ids.len())
            .finish_non_exhaustive()
    }
}

impl GilrsSource {
    /// Starts gilrs. Fails (as a value) where gilrs cannot run, e.g. without udev or on an
    /// unsupported platform; callers fall back to the keyboard.
    pub fn new() -> Result<Self, DeviceError> {
        let gilrs = match Gilrs::new() {
            Ok(g) => g,
            Err(gilrs::Error::NotImplemented(_)) => {
                return Err(DeviceError::Init {
                    backend: "gilrs",
                    message: "gamepads are not supported on this platform".into(),
                })
            }
            Err(e) => {
                return Err(DeviceError::Init {
                    backend: "gilrs",
                    message: e.to_string(),
                })
            }
        };
        let mut s = Self {
            gilrs,
            pending: Vec::new(),
            ids: HashMap::new(),
            rumble: HashMap::new(),
        };
        let present: Vec<GamepadId> = s.gilrs.gamepads().map(|(id, _)| id).collect();
        for id in present {
            let info = s.info(id);
            s.ids.insert(usize::from(id), id);
            s.pending.push(InputEvent::Connected {
                device: DeviceId(usize::from(id)),
                info,
            });
        }
        Ok(s)
    }

    fn info(&self, id: GamepadId) -> DeviceInfo {
        let g = self.gilrs.gamepad(id);
        DeviceInfo {
            name: g.name().to_owned(),
            vendor_id: g.vendor_id(),
            product_id: g.product_id(),
            rumble: g.is_ff_supported(),
            path: devpath(&g),
        }
    }

    /// The raw value gilrs currently holds for `axis` of `device` (its state is only
    /// meaningful after the axis has reported at least once).
    pub fn axis_value(&self, device: DeviceId, axis: Axis) -> Option<f64> {
        let id = *self.ids.get(&device.0)?;
        let g = self.gilrs.connected_gamepad(id)?;
        let v = match to_gilrs_axis(axis) {
            Some(AxisOrTrigger::Axis(a)) => g.axis_data(a).map(|d| d.value()),
            Some(AxisOrTrigger::Trigger(b)) => g.button_data(b).map(|d| d.value()),
            None => None,
        }?;
        Some(f64::from(v))
    }
}

#[cfg(target_os = "linux")]
fn devpath(g: &gilrs::Gamepad<'_>) -> Option<std::path::PathBuf> {
    use gilrs::LinuxGamepadExt;
    let p = g.devpath();
    (!p.as_os_str().is_empty()).then(|| p.to_path_buf())
}

#[cfg(not(target_os = "linux"))]
fn devpath(_g: &gilrs::Gamepad<'_>) -> Option<std::path::PathBuf> {
    None
}

enum AxisOrTrigger {
    Axis(gilrs::Axis),
    Trigger(gilrs::Button),
}

fn to_gilrs_axis(a: Axis) -> Option<AxisOrTrigger> {
    use gilrs::Axis as G;
    Some(AxisOrTrigger::Axis(match a {
        Axis::LeftStickX => G::LeftStickX,
        Axis::LeftStickY => G::LeftStickY,
        Axis::LeftZ => G::LeftZ,
        Axis::RightStickX => G::RightStickX,
        Axis::RightStickY => G::RightStickY,
        Axis::RightZ => G::RightZ,
        Axis::DPadX => G::DPadX,
        Axis::DPadY => G::DPadY,
        Axis::LeftTrigger2 => return Some(AxisOrTrigger::Trigger(gilrs::Button::LeftTrigger2)),
        Axis::RightTrigger2 => return Some(AxisOrTrigger::Trigger(gilrs::Button::RightTrigger2)),
        Axis::Code(_) => return None,
    }))
}

fn from_gilrs_axis(a: gilrs::Axis, code: gilrs::ev::Code) -> Axis {
    use gilrs::Axis as G;
    match a {
        G::LeftStickX => Axis::LeftStickX,
        G::LeftStickY => Axis::LeftStickY,
        G::LeftZ => Axis::LeftZ,
        G::RightStickX => Axis::RightStickX,
        G::RightStickY => Axis::RightStickY,
        G::RightZ => Axis::RightZ,
        G::DPadX => Axis::DPadX,
        G::DPadY => Axis::DPadY,
        _ => Axis::Code(code.into_u32()),
    }
}

fn from_gilrs_button(b: gilrs::Button, code: gilrs::ev::Code) -> Button {
    use gilrs::Button as G;
    match b {
        G::South => Button::South,
        G::East => Button::East,
        G::North => Button::North,
        G::West => Button::West,
        G::C => Button::C,
        G::Z => Button::Z,
        G::LeftTrigger => Button::LeftTrigger,
        G::LeftTrigger2 => Button::LeftTrigger2,
        G::RightTrigger => Button::RightTrigger,
        G::RightTrigger2 => Button::RightTrigger2,
        G::Select => Button::Select,
        G::Start => Button::Start,
        G::Mode => Button::Mode,
        G::LeftThumb => Button::LeftThumb,
        G::RightThumb => Button::RightThumb,
        G::DPadUp => Button::DPadUp,
        G::DPadDown => Button::DPadDown,
        G::DPadLeft => Button::DPadLeft,
        G::DPadRight => Button::DPadRight,
        _ => Button::Code(code.into_u32()),
    }
}

impl InputSource for GilrsSource {
    fn backend(&self) -> &str {
        "gilrs"
    }

    fn poll(&mut self) -> Vec<InputEvent> {
        let mut out = std::mem::take(&mut self.pending);
        while let Some(ev) = self.gilrs.next_event() {
            let key = usize::from(ev.id);
            let device = DeviceId(key);
            match ev.event {
                EventType::Connected => {
                    self.ids.insert(key, ev.id);
                    out.push(InputEvent::Connected {
                        device,
                        info: self.info(ev.id),
                    });
                }
                EventType::Disconnected => {
                    self.rumble.remove(&key);
                    out.push(InputEvent::Disconnected { device });
                }
                EventType::AxisChanged(a, v, code) => out.push(InputEvent::Axis {
                    device,
                    axis: from_gilrs_axis(a, code),
                    value: f64::from(v),
                }),
                EventType::ButtonChanged(b, v, _) => {
                    let axis = match b {
                        gilrs::Button::LeftTrigger2 => Some(Axis::LeftTrigger2),
                        gilrs::Button::RightTrigger2 => Some(Axis::RightTrigger2),
                        _ => None,
                    };
                    if let Some(axis) = axis {
                        out.push(InputEvent::Axis {
                            device,
                            axis,
                            value: f64::from(v),
                        });
                    }
                }
                EventType::ButtonPressed(b, code) => out.push(InputEvent::Button {
                    device,
                    button: from_gilrs_button(b, code),
                    pressed: true,
                }),
                EventType::ButtonReleased(b, code) => out.push(InputEvent::Button {
                    device,
                    button: from_gilrs_button(b, code),
                    pressed: false,
                }),
                _ => {}
            }
        }
        out
    }

    fn devices(&self) -> Vec<(DeviceId, DeviceInfo)> {
        self.gilrs
            .gamepads()
            .map(|(id, _)| (DeviceId(usize::from(id)), self.info(id)))
            .collect()
    }

    /// Rumbles a gamepad: one infinite strong+weak effect per device whose gain follows
    /// `strength` (0..1). Errors are ignored (rumble is a cue, not a control).
    fn set_rumble(&mut self, device: DeviceId, strength: f64) {
        let strength = if strength.is_finite() {
            strength.clamp(0.0, 1.0)
        } else {
            0.0
        };
        if let Some((effect, last)) = self.rumble.get_mut(&device.0) {
            if (strength - *last).abs() > 0.02 || (strength == 0.0 && *last != 0.0) {
                // f64 → f32 for gilrs; strength is in 0..1.
                let _ = effect.set_gain(strength as f32);
                *last = strength;
            }
            return;
        }
        if strength <= 0.0 {
            return;
        }
        let Some(&id) = self.ids.get(&device.0) else {
            return;
        };
        let supported = self
            .gilrs
            .connected_gamepad(id)
            .is_some_and(|g| g.is_ff_supported());
        if !supported {
            return;
        }
        let scheduling = Replay {
            after: Ticks::from_ms(0),
            play_for: Ticks::from_ms(200),
            with_delay: Ticks::from_ms(0),
        };
        let built = EffectBuilder::new()
            .add_effect(BaseEffect {
                kind: BaseEffectType::Strong {
                    magnitude: u16::MAX,
                },
                scheduling,
                envelope: Default::default(),
            })
            .add_effect(BaseEffect {
                kind: BaseEffectType::Weak {
                    magnitude: u16::MAX / 2,
                },
                scheduling,
                envelope: Default::default(),
            })
            .gamepads(&[id])
            .gain(strength as f32)
            .finish(&mut self.gilrs);
        if let Ok(effect) = built {
            if effect.play().is_ok() {
                self.rumble.insert(device.0, (effect, strength));
            }
        }
    }
}
