//! Proposes a calibration from axis values recorded while the user turns the wheel
//! and presses the pedals (used by `rollsim calibrate`).
//!
//! Expected user actions during the recording: wheel to full **left** lock, then full
//! right lock, then back to centre; then throttle fully, then brake fully (then clutch,
//! if any). In a second phase, buttons for restart, RAC on/off, camera and pause, in
//! that order.

use std::collections::BTreeMap;

use super::Calibration;
use crate::controls::{Axis, Button};
use crate::device::DeviceId;
use crate::mapping::{default_pedal_deadzone, InputAction, PedalAxis};

/// Extent of one axis' travel during the recording.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Trace {
    first: f64,
    last: f64,
    min: f64,
    max: f64,
    /// First value more than 0.5 away from `first` (direction of the first big excursion).
    first_big: Option<f64>,
    /// Time \[s] at which the axis first moved more than 0.3 from `first`.
    moved_at: Option<f64>,
}

/// Collects axis extents and button presses; [`CalibrationRecorder::propose`] turns them
/// into a [`Proposal`].
#[derive(Clone, Debug, Default)]
pub struct CalibrationRecorder {
    axes: BTreeMap<(DeviceId, Axis), Trace>,
    buttons: Vec<(DeviceId, Button)>,
}

/// A proposed calibration and what was detected.
#[derive(Clone, Debug, PartialEq)]
pub struct Proposal {
    /// The base calibration with the detected mapping applied.
    pub calibration: Calibration,
    /// The device whose axes were chosen, if any moved.
    pub device: Option<DeviceId>,
    /// One line per decision or problem, for the user.
    pub notes: Vec<String>,
}

impl CalibrationRecorder {
    /// Nothing recorded.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records a raw axis value at time `t` \[s] since the start of the recording. The
    /// first value seen for an axis is taken as its rest position; call
    /// [`CalibrationRecorder::set_rest`] first when the true rest value is known.
    pub fn record_axis(&mut self, t: f64, device: DeviceId, axis: Axis, value: f64) {
        if !value.is_finite() {
            return;
        }
        let tr = self.axes.entry((device, axis)).or_insert(Trace {
            first: value,
            last: value,
            min: value,
            max: value,
            first_big: None,
            moved_at: None,
        });
        tr.last = value;
        tr.min = tr.min.min(value);
        tr.max = tr.max.max(value);
        if tr.first_big.is_none() && (value - tr.first).abs() > 0.5 {
            tr.first_big = Some(value);
        }
        if tr.moved_at.is_none() && (value - tr.first).abs() > 0.3 {
            tr.moved_at = Some(t);
        }
    }

    /// Declares the rest value of an axis before it moves (e.g. from the device state).
    pub fn set_rest(&mut self, device: DeviceId, axis: Axis, value: f64) {
        if value.is_finite() && !self.axes.contains_key(&(device, axis)) {
            self.record_axis(0.0, device, axis, value);
        }
    }

    /// Records a button press (the order of first presses assigns the actions).
    pub fn record_button(&mut self, device: DeviceId, button: Button) {
        if !self.buttons.contains(&(device, button)) {
            self.buttons.push((device, button));
        }
    }

    /// Number of distinct axes seen.
    pub fn axes_seen(&self) -> usize {
        self.axes.len()
    }

    /// Proposes a calibration: starts from `base` and replaces what the recording shows.
    pub fn propose(&self, base: &Calibration) -> Proposal {
        let mut cal = base.clone();
        let mut notes = Vec::new();

        // Steering: an axis that started near centre and went past ±0.5 both ways.
        let steering = self
            .axes
            .iter()
            .filter(|((_, a), t)| {
                !a.is_trigger() && t.first.abs() < 0.5 && t.min < -0.5 && t.max > 0.5
            })
            .max_by(|(ka, a), (kb, b)| {
                let ra = a.max - a.min + if ka.1 == Axis::LeftStickX { 0.05 } else { 0.0 };
                let rb = b.max - b.min + if kb.1 == Axis::LeftStickX { 0.05 } else { 0.0 };
                ra.total_cmp(&rb)
            })
            .map(|(k, t)| (*k, *t));
        let device = match steering {
            Some(((dev, axis), t)) => {
                cal.steering.axis = axis;
                let towards_left_negative = t.first_big.is_none_or(|v| v < t.first);
                cal.steering.invert = !towards_left_negative;
                cal.steering.centre = if t.last.abs() < 0.15 {
                    t.last
                } else if t.first.abs() < 0.15 {
                    t.first
                } else {
                    0.0
                };
                notes.push(format!(
                    "steering: {axis} (range {:.2} .. {:.2}, centre {:.3}{})",
                    t.min,
                    t.max,
                    cal.steering.centre,
                    if cal.steering.invert {
                        ", inverted"
                    } else {
                        ""
                    }
                ));
                Some(dev)
            }
            None => {
                notes.push(format!(
                    "steering: no axis went to both locks; keeping {}",
                    cal.steering.axis
                ));
                None
            }
        };

        // Pedals: axes (on the steering device, if known) that rest at an end and moved.
        let mut pedals: Vec<(f64, Axis, Trace)> = self
            .axes
            .iter()
            .filter(|((d, a), t)| {
                device.is_none_or(|dev| *d == dev)
                    && Some(*a) != steering.map(|((_, sa), _)| sa)
                    && t.max - t.min > 0.5
                    && (a.is_trigger() || t.first.abs() > 0.6)
            })
            .filter_map(|((_, a), t)| t.moved_at.map(|m| (m, *a, *t)))
            .collect();
        pedals.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut it = pedals
            .into_iter()
            .map(|(_, axis, t)| (axis, !axis.is_trigger() && t.first > 0.0));
        // (slot, name, whether a missing pedal gets a note)
        for (target, name, required) in [
            (&mut cal.throttle, "throttle", true),
            (&mut cal.brake, "brake", true),
            (&mut cal.clutch, "clutch", false),
        ] {
            match it.next() {
                Some((axis, invert)) => {
                    let deadzone = target
                        .as_ref()
                        .map_or_else(default_pedal_deadzone, |p| p.deadzone);
                    *target = Some(PedalAxis {
                        axis,
                        invert,
                        deadzone,
                    });
                    notes.push(format!(
                        "{name}: {axis}{}",
                        if invert {
                            " (released = +1, inverted)"
                        } else {
                            ""
                        }
                    ));
                }
                None if required => notes.push(format!(
                    "{name}: not detected; keeping {}",
                    target
                        .as_ref()
                        .map_or_else(|| "none".to_owned(), |p| p.axis.to_string())
                )),
                None => {}
            }
        }

        // Buttons, in the order restart, RAC, camera, pause.
        let presses: Vec<Button> = self
            .buttons
            .iter()
            .filter(|(d, _)| device.is_none_or(|dev| *d == dev))
            .map(|(_, b)| *b)
            .collect();
        let order = [
            InputAction::Restart,
            InputAction::ToggleRac,
            InputAction::CycleCamera,
            InputAction::Pause,
        ];
        if !presses.is_empty() {
            // Clear slots that would now collide with a newly assigned button.
            for b in &presses {
                for (old, action) in cal.buttons.bindings() {
                    if old == Some(*b) {
                        cal.buttons.set(action, None);
                    }
                }
            }
            for (action, b) in order.iter().zip(presses.iter()) {
                cal.buttons.set(*action, Some(*b));
                notes.push(format!("button {b}: {action:?}"));
            }
        }
        Proposal {
            calibration: cal,
            device,
            notes,
        }
    }
}
