//! Pure mapping from raw device values to a [`DriverCommand`] and discrete [`InputAction`]s.
//!
//! Sign conventions: gilrs reports a wheel on `LeftStickX` with −1 = full left lock and
//! +1 = full right lock. rollsim's steering-wheel angle is positive to the **left**
//! (ISO 8855), so an uninverted steering axis maps raw −1 to +½·lock-to-lock.

use std::collections::HashMap;

use rollsim_core::driver::DriverCommand;
use serde::{Deserialize, Serialize};

use crate::controls::{Axis, Button};

/// A discrete request from the driver, delivered once per button or key press.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InputAction {
    /// Restart the current run.
    Restart,
    /// Switch the rollover avoidance controller (RAC) on or off.
    ToggleRac,
    /// Switch to the next camera.
    CycleCamera,
    /// Pause or resume.
    Pause,
    /// Leave the simulator.
    Quit,
    /// Show or hide the debug overlay.
    ToggleDebugOverlay,
}

/// How the steering axis maps to the steering-wheel angle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SteeringAxis {
    /// Which axis carries the wheel rotation (gilrs: `LeftStickX`).
    pub axis: Axis,
    /// `true` when the device reports +1 at full **left** lock (opposite to gilrs' usual sign).
    pub invert: bool,
    /// Raw axis value with the wheel centred, −0.5..0.5 (before inversion).
    pub centre: f64,
    /// Deadzone around the centre as a fraction of the half range, 0..0.5; the output
    /// is rescaled so that it starts at 0 at the deadzone edge and still reaches full lock.
    pub deadzone: f64,
}

impl Default for SteeringAxis {
    fn default() -> Self {
        Self {
            axis: Axis::LeftStickX,
            invert: false,
            centre: 0.0,
            deadzone: 0.02,
        }
    }
}

impl SteeringAxis {
    /// Raw axis value → normalised steering −1..1, **+1 = full left lock**.
    /// Non-finite input gives 0.
    pub fn normalised(&self, raw: f64) -> f64 {
        if !raw.is_finite() {
            return 0.0;
        }
        let c = self.centre.clamp(-0.9, 0.9);
        let x = raw - c;
        let mut x = if x >= 0.0 {
            x / (1.0 - c)
        } else {
            x / (1.0 + c)
        }
        .clamp(-1.0, 1.0);
        if self.invert {
            x = -x;
        }
        // gilrs: +1 = right; rollsim: + = left.
        -apply_deadzone_symmetric(x, self.deadzone)
    }

    /// Raw axis value → steering-wheel angle \[rad], positive = left, for a wheel whose
    /// lock-to-lock range is `lock_to_lock_deg` degrees (±half of it at full lock).
    pub fn angle(&self, raw: f64, lock_to_lock_deg: f64) -> f64 {
        self.normalised(raw) * half_lock_rad(lock_to_lock_deg)
    }
}

/// Half the lock-to-lock range in radians: the steering-wheel angle at full lock \[rad].
pub fn half_lock_rad(lock_to_lock_deg: f64) -> f64 {
    (0.5 * lock_to_lock_deg).to_radians()
}

/// Deadzone on a magnitude `m` ≥ 0: 0 up to the deadzone (clamped to 0..0.95), then
/// rescaled so that it reaches 1 at `m` = 1.
fn apply_deadzone(m: f64, deadzone: f64) -> f64 {
    let dz = deadzone.clamp(0.0, 0.95);
    if m <= dz {
        0.0
    } else {
        ((m - dz) / (1.0 - dz)).min(1.0)
    }
}

/// [`apply_deadzone`] on |x|, with the sign of `x` outside the deadzone (+0 inside it).
fn apply_deadzone_symmetric(x: f64, deadzone: f64) -> f64 {
    // Outside the deadzone the ramp is never 0 (m > dz ⇒ m − dz > 0), so the test only
    // picks the deadzone, where the result stays +0 rather than `signum` · 0.
    let r = apply_deadzone(x.abs(), deadzone);
    if r == 0.0 {
        0.0
    } else {
        x.signum() * r
    }
}

/// How one pedal axis maps to a 0..1 pedal position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PedalAxis {
    /// Which axis carries this pedal.
    pub axis: Axis,
    /// `true` when the axis reads its maximum (+1) with the pedal released, as on many wheels.
    #[serde(default)]
    pub invert: bool,
    /// Travel ignored at the released end, as a fraction 0..0.5; the rest is rescaled to 0..1.
    #[serde(default = "default_pedal_deadzone")]
    pub deadzone: f64,
}

pub(crate) fn default_pedal_deadzone() -> f64 {
    0.05
}

impl PedalAxis {
    /// A pedal on `axis` with the default deadzone.
    pub fn new(axis: Axis, invert: bool) -> Self {
        Self {
            axis,
            invert,
            deadzone: default_pedal_deadzone(),
        }
    }

    /// Raw axis value → pedal position 0..1 (0 = released). The raw value is first
    /// normalised over the axis' natural range (−1..1, or 0..1 for analog triggers).
    /// Non-finite input gives 0.
    pub fn value(&self, raw: f64) -> f64 {
        if !raw.is_finite() {
            return 0.0;
        }
        let (lo, hi) = self.axis.natural_range();
        let mut p = ((raw - lo) / (hi - lo)).clamp(0.0, 1.0);
        if self.invert {
            p = 1.0 - p;
        }
        apply_deadzone(p, self.deadzone)
    }
}

/// Which device button triggers which [`InputAction`] (`None` = no button, written
/// `"none"` in the file; a missing key keeps its default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ButtonMap {
    /// Button for [`InputAction::Restart`].
    #[serde(with = "opt_button")]
    pub restart: Option<Button>,
    /// Button for [`InputAction::ToggleRac`].
    #[serde(with = "opt_button")]
    pub toggle_rac: Option<Button>,
    /// Button for [`InputAction::CycleCamera`].
    #[serde(with = "opt_button")]
    pub cycle_camera: Option<Button>,
    /// Button for [`InputAction::Pause`].
    #[serde(with = "opt_button")]
    pub pause: Option<Button>,
    /// Button for [`InputAction::Quit`].
    #[serde(with = "opt_button")]
    pub quit: Option<Button>,
    /// Button for [`InputAction::ToggleDebugOverlay`].
    #[serde(with = "opt_button")]
    pub toggle_debug_overlay: Option<Button>,
}

/// `Option<Button>` as a string, `"none"` for `None` (TOML has no null).
mod opt_button {
    use super::Button;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(b: &Option<Button>, s: S) -> Result<S::Ok, S::Error> {
        match b {
            Some(b) => s.collect_str(b),
            None => s.serialize_str("none"),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Button>, D::Error> {
        let s = String::deserialize(d)?;
        let t = s.trim();
        if t.is_empty() || t.eq_ignore_ascii_case("none") {
            Ok(None)
        } else {
            t.parse().map(Some).map_err(serde::de::Error::custom)
        }
    }
}

impl Default for ButtonMap {
    fn default() -> Self {
        Self {
            restart: Some(Button::Select),
            toggle_rac: Some(Button::South),
            cycle_camera: Some(Button::North),
            pause: Some(Button::Start),
            quit: None,
            toggle_debug_overlay: None,
        }
    }
}

impl ButtonMap {
    /// The action bound to `button`, if any (the first in the order of the fields).
    pub fn action_for(&self, button: Button) -> Option<InputAction> {
        self.bindings()
            .into_iter()
            .find_map(|(b, a)| (b == Some(button)).then_some(a))
    }

    /// Every slot with its action, in field order.
    pub fn bindings(&self) -> [(Option<Button>, InputAction); 6] {
        [
            (self.restart, InputAction::Restart),
            (self.toggle_rac, InputAction::ToggleRac),
            (self.cycle_camera, InputAction::CycleCamera),
            (self.pause, InputAction::Pause),
            (self.quit, InputAction::Quit),
            (self.toggle_debug_overlay, InputAction::ToggleDebugOverlay),
        ]
    }

    /// Sets the button of `action`.
    pub fn set(&mut self, action: InputAction, button: Option<Button>) {
        let slot = match action {
            InputAction::Restart => &mut self.restart,
            InputAction::ToggleRac => &mut self.toggle_rac,
            InputAction::CycleCamera => &mut self.cycle_camera,
            InputAction::Pause => &mut self.pause,
            InputAction::Quit => &mut self.quit,
            InputAction::ToggleDebugOverlay => &mut self.toggle_debug_overlay,
        };
        *slot = button;
    }
}

/// The latest raw value of each axis of one device that has reported it.
///
/// An axis that has not reported since the device connected is absent and maps
/// to "centred" (steering) or "released" (pedals): a pedal resting at +1 on a wheel
/// that gilrs has not heard from yet must not read as half pressed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AxisValues(HashMap<Axis, f64>);

impl AxisValues {
    /// No values.
    pub fn new() -> Self {
        Self::default()
    }
    /// Records the latest raw value of `axis`.
    pub fn set(&mut self, axis: Axis, raw: f64) {
        self.0.insert(axis, raw);
    }
    /// The latest raw value of `axis`, if it has reported.
    pub fn get(&self, axis: Axis) -> Option<f64> {
        self.0.get(&axis).copied()
    }
    /// Forgets every value.
    pub fn clear(&mut self) {
        self.0.clear();
    }
}

/// Everything needed to turn one device's raw values into a [`DriverCommand`].
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceMapping {
    /// Lock-to-lock range of the wheel \[deg] (900 = ±450°).
    pub lock_to_lock_deg: f64,
    /// Steering axis.
    pub steering: SteeringAxis,
    /// Throttle pedal, if mapped.
    pub throttle: Option<PedalAxis>,
    /// Brake pedal, if mapped.
    pub brake: Option<PedalAxis>,
    /// Buttons.
    pub buttons: ButtonMap,
}

/// Result of mapping one device's axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MappedAxes {
    /// Steering-wheel angle \[rad], positive = left; 0 while the axis has not reported.
    pub steering_wheel_angle: f64,
    /// `true` when the steering axis is outside its deadzone.
    pub steering_moved: bool,
    /// Throttle 0..1.
    pub throttle: f64,
    /// Brake 0..1.
    pub brake: f64,
}

/// The [`DriverCommand`] for these values: `pedals` (the driver, not cruise control,
/// sets the speed) only while the throttle or the brake is above 0. The one place of
/// that rule, for the keyboard, each device and their combination.
pub(crate) fn pedal_command(steering_wheel_angle: f64, throttle: f64, brake: f64) -> DriverCommand {
    DriverCommand {
        steering_wheel_angle,
        throttle,
        brake,
        pedals: throttle > 0.0 || brake > 0.0,
    }
}

impl MappedAxes {
    /// `true` while either pedal is pressed beyond its deadzone.
    pub fn pedals_pressed(&self) -> bool {
        self.command().pedals
    }

    /// The [`DriverCommand`] these values ask for (`pedals` only while a pedal is pressed).
    pub fn command(&self) -> DriverCommand {
        pedal_command(self.steering_wheel_angle, self.throttle, self.brake)
    }
}

impl DeviceMapping {
    /// Maps the latest raw values of one device.
    pub fn map(&self, axes: &AxisValues) -> MappedAxes {
        let steer = axes
            .get(self.steering.axis)
            .map(|raw| self.steering.normalised(raw))
            .unwrap_or(0.0);
        let pedal = |p: &Option<PedalAxis>| {
            p.as_ref()
                .and_then(|p| axes.get(p.axis).map(|raw| p.value(raw)))
                .unwrap_or(0.0)
        };
        MappedAxes {
            steering_wheel_angle: steer * half_lock_rad(self.lock_to_lock_deg),
            steering_moved: steer != 0.0,
            throttle: pedal(&self.throttle),
            brake: pedal(&self.brake),
        }
    }

    /// Whether `axis` is one this mapping reads (steering or a pedal).
    pub fn uses_axis(&self, axis: Axis) -> bool {
        self.steering.axis == axis
            || self.throttle.as_ref().is_some_and(|p| p.axis == axis)
            || self.brake.as_ref().is_some_and(|p| p.axis == axis)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pedal_trigger_range() {
        let p = PedalAxis::new(Axis::RightTrigger2, false);
        assert_eq!(p.value(0.0), 0.0);
        assert!((p.value(1.0) - 1.0).abs() < 1e-12);
        assert_eq!(p.value(f64::NAN), 0.0);
    }

    #[test]
    fn steering_centre_offset_keeps_full_lock() {
        let s = SteeringAxis {
            centre: 0.1,
            deadzone: 0.0,
            ..SteeringAxis::default()
        };
        assert!(s.normalised(0.1).abs() < 1e-12);
        assert!((s.normalised(1.0) + 1.0).abs() < 1e-12);
        assert!((s.normalised(-1.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn buttons_lookup() {
        let b = ButtonMap::default();
        assert_eq!(b.action_for(Button::South), Some(InputAction::ToggleRac));
        assert_eq!(b.action_for(Button::Code(1)), None);
    }
}
