//! Wheel torque through Linux evdev: one uploaded FF_CONSTANT effect whose level is
//! updated at the thread's rate.

use std::path::{Path, PathBuf};

use evdev::{
    Device, EventType, FFEffect, FFEffectCode, FFEffectData, FFEffectKind, FFEnvelope, FFReplay,
    FFTrigger, InputEvent,
};

use super::{FfDeviceInfo, FfbError, ForceFeedbackSink};
use crate::device::DeviceInfo;

/// Kernel direction "left" (0x4000, ff.h): with this direction a positive level is the
/// force towards the left, matching rollsim's positive-left torque. Wheels that
/// disagree are handled by `ffb.invert` in the calibration.
const DIRECTION_LEFT: u16 = 0x4000;

/// Torque output to a wheel's `/dev/input/event*` node (needs FF_CONSTANT and write access).
pub struct EvdevSink {
    path: PathBuf,
    name: String,
    // Kept open for the lifetime of the effect.
    _device: Device,
    effect: FFEffect,
}

impl std::fmt::Debug for EvdevSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EvdevSink")
            .field("path", &self.path)
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

fn constant(level: i16) -> FFEffectData {
    FFEffectData {
        direction: DIRECTION_LEFT,
        trigger: FFTrigger::default(),
        // length 0 = play until stopped.
        replay: FFReplay {
            length: 0,
            delay: 0,
        },
        kind: FFEffectKind::Constant {
            level,
            envelope: FFEnvelope {
                attack_length: 0,
                attack_level: 0,
                fade_length: 0,
                fade_level: 0,
            },
        },
    }
}

fn supports(d: &Device, code: FFEffectCode) -> bool {
    d.supported_ff().is_some_and(|s| s.contains(code))
}

impl EvdevSink {
    /// Opens `path`, checks FF_CONSTANT, switches the wheel's own autocentre off (rollsim
    /// computes its spring), sets full gain, uploads a zero constant effect and plays it.
    pub fn open(path: &Path) -> Result<Self, FfbError> {
        let io = |what| {
            let path = path.to_owned();
            move |source| FfbError::Io { path, what, source }
        };
        let mut device = Device::open(path).map_err(io("open"))?;
        let name = device.name().unwrap_or("unnamed device").to_owned();
        if !supports(&device, FFEffectCode::FF_CONSTANT) {
            return Err(FfbError::NotSupported {
                path: path.to_owned(),
                name,
            });
        }
        if supports(&device, FFEffectCode::FF_AUTOCENTER) {
            let ev = InputEvent::new(EventType::FORCEFEEDBACK.0, FFEffectCode::FF_AUTOCENTER.0, 0);
            let _ = device.send_events(&[ev]);
        }
        if supports(&device, FFEffectCode::FF_GAIN) {
            let _ = device.set_ff_gain(u16::MAX);
        }
        let mut effect = device
            .upload_ff_effect(constant(0))
            .map_err(io("upload FF_CONSTANT effect"))?;
        effect.play(1).map_err(io("play effect"))?;
        Ok(Self {
            path: path.to_owned(),
            name,
            _device: device,
            effect,
        })
    }

    /// Finds the event node of `wheel` (its gilrs device path, else a node with the same
    /// vendor/product or name) or, with `None`, the first FF_CONSTANT node, and opens it.
    pub fn find(wheel: Option<&DeviceInfo>) -> Result<Self, FfbError> {
        if let Some(p) = wheel.and_then(|w| w.path.as_deref()) {
            if let Ok(s) = Self::open(p) {
                return Ok(s);
            }
        }
        let candidates = list();
        let matches = |c: &FfDeviceInfo| match wheel {
            None => true,
            Some(w) => {
                (w.vendor_id == Some(c.vendor_id) && w.product_id == Some(c.product_id))
                    || w.name == c.name
            }
        };
        let mut last_err = FfbError::NoDevice;
        for c in candidates.iter().filter(|c| c.constant && matches(c)) {
            match Self::open(&c.path) {
                Ok(s) => return Ok(s),
                Err(e) => last_err = e,
            }
        }
        Err(last_err)
    }

    /// The device node.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn level(f: f64) -> i16 {
        let f = if f.is_finite() {
            f.clamp(-1.0, 1.0)
        } else {
            0.0
        };
        // |f| ≤ 1, so the product fits in i16.
        (f * f64::from(i16::MAX)).round() as i16
    }
}

impl ForceFeedbackSink for EvdevSink {
    fn set_force(&mut self, f: f64) -> Result<(), FfbError> {
        // Sent every tick even when unchanged: wheels drop an effect that is not refreshed.
        self.effect
            .update(constant(Self::level(f)))
            .map_err(|source| FfbError::Io {
                path: self.path.clone(),
                what: "update effect",
                source,
            })
    }

    fn stop(&mut self) -> Result<(), FfbError> {
        let zero = self.effect.update(constant(0));
        let stop = self.effect.stop();
        zero.and(stop).map_err(|source| FfbError::Io {
            path: self.path.clone(),
            what: "stop effect",
            source,
        })
    }

    fn name(&self) -> &str {
        &self.name
    }
}

impl Drop for EvdevSink {
    fn drop(&mut self) {
        // Zero on drop; the effect itself is erased by FFEffect's own Drop.
        let _ = self.effect.update(constant(0));
        let _ = self.effect.stop();
    }
}

/// Every evdev node with force-feedback support.
pub(super) fn list() -> Vec<FfDeviceInfo> {
    let mut v: Vec<FfDeviceInfo> = evdev::enumerate()
        .filter_map(|(path, d)| {
            let ff = d.supported_ff()?;
            let id = d.input_id();
            Some(FfDeviceInfo {
                name: d.name().unwrap_or("unnamed device").to_owned(),
                vendor_id: id.vendor(),
                product_id: id.product(),
                constant: ff.contains(FFEffectCode::FF_CONSTANT),
                rumble: ff.contains(FFEffectCode::FF_RUMBLE),
                path,
            })
        })
        .collect();
    v.sort_by(|a, b| a.path.cmp(&b.path));
    v
}
