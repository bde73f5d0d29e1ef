//! Keyboard fallback: a pure state machine fed with key events and time steps.
//!
//! The app maps its window-system key events to [`Key`] and calls
//! [`KeyboardDriver::key_event`]; [`KeyboardDriver::update`] then advances the
//! steering ramp by `dt` and returns the [`DriverCommand`].
//!
//! Bindings: ←/→ steer (rate-limited ramp, back to centre when released), ↑ throttle,
//! ↓ brake, R restart, Space RAC on/off, C camera, P pause, Esc quit, F3 debug overlay.

use rollsim_core::driver::DriverCommand;
use serde::{Deserialize, Serialize};

use crate::mapping::{half_lock_rad, pedal_command, InputAction};
use crate::util::toward;

/// The keys rollsim listens to, independent of the window system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Key {
    /// Arrow left: steer left.
    Left,
    /// Arrow right: steer right.
    Right,
    /// Arrow up: throttle.
    Up,
    /// Arrow down: brake.
    Down,
    /// R: restart.
    R,
    /// Space: RAC on/off.
    Space,
    /// C: next camera.
    C,
    /// P: pause.
    P,
    /// Escape: quit.
    Escape,
    /// F3: debug overlay.
    F3,
}

impl Key {
    /// The action this key triggers on press, if it is not a driving key.
    pub fn action(self) -> Option<InputAction> {
        match self {
            Key::R => Some(InputAction::Restart),
            Key::Space => Some(InputAction::ToggleRac),
            Key::C => Some(InputAction::CycleCamera),
            Key::P => Some(InputAction::Pause),
            Key::Escape => Some(InputAction::Quit),
            Key::F3 => Some(InputAction::ToggleDebugOverlay),
            Key::Left | Key::Right | Key::Up | Key::Down => None,
        }
    }
}

/// Keyboard driving rates (the `[keyboard]` section of the calibration file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KeyboardConfig {
    /// Steering rate while an arrow is held \[deg/s at the steering wheel].
    pub steer_rate_deg_s: f64,
    /// Rate back to centre when no arrow is held, also used when steering back
    /// towards the centre \[deg/s at the steering wheel].
    pub return_rate_deg_s: f64,
    /// Time for a pedal to go from 0 to 1 (and back) \[s]; 0 = on/off.
    pub pedal_ramp_s: f64,
}

impl Default for KeyboardConfig {
    fn default() -> Self {
        Self {
            steer_rate_deg_s: 360.0,
            return_rate_deg_s: 540.0,
            pedal_ramp_s: 0.2,
        }
    }
}

/// Keyboard driving state.
#[derive(Clone, Debug)]
pub struct KeyboardDriver {
    config: KeyboardConfig,
    half_lock: f64,
    left: bool,
    right: bool,
    up: bool,
    down: bool,
    angle: f64,
    throttle: f64,
    brake: f64,
    /// Action keys currently down (to ignore auto-repeat).
    held_keys: Vec<Key>,
    actions: Vec<InputAction>,
}

impl KeyboardDriver {
    /// A keyboard driver with the wheel centred, for a wheel of `lock_to_lock_deg`
    /// degrees lock to lock (the steering angle is clamped to ±half of it).
    pub fn new(config: KeyboardConfig, lock_to_lock_deg: f64) -> Self {
        Self {
            config,
            half_lock: half_lock_rad(lock_to_lock_deg).abs(),
            left: false,
            right: false,
            up: false,
            down: false,
            angle: 0.0,
            throttle: 0.0,
            brake: 0.0,
            held_keys: Vec::new(),
            actions: Vec::new(),
        }
    }

    /// A key went down (`pressed = true`) or up. Auto-repeated presses of a key
    /// already down are ignored, so each action fires once per press.
    pub fn key_event(&mut self, key: Key, pressed: bool) {
        let held = match key {
            Key::Left => &mut self.left,
            Key::Right => &mut self.right,
            Key::Up => &mut self.up,
            Key::Down => &mut self.down,
            _ => {
                let was_down = self.held_keys.contains(&key);
                if pressed && !was_down {
                    self.held_keys.push(key);
                    if let Some(a) = key.action() {
                        self.actions.push(a);
                    }
                } else if !pressed {
                    self.held_keys.retain(|k| *k != key);
                }
                return;
            }
        };
        *held = pressed;
    }

    /// Whether an arrow key for steering is held.
    pub fn steering_active(&self) -> bool {
        self.left || self.right
    }

    /// Whether the throttle or brake key is held.
    pub fn pedal_keys_held(&self) -> bool {
        self.up || self.down
    }

    /// Current steering-wheel angle \[rad], positive = left.
    pub fn angle(&self) -> f64 {
        self.angle
    }

    /// Sets the steering-wheel angle \[rad] (clamped to the lock), e.g. to continue
    /// from a held device value without a jump.
    pub fn set_angle(&mut self, angle: f64) {
        if angle.is_finite() {
            self.angle = angle.clamp(-self.half_lock, self.half_lock);
        }
    }

    /// Releases every key and centres the wheel (e.g. when the window loses focus).
    pub fn reset(&mut self) {
        self.left = false;
        self.right = false;
        self.up = false;
        self.down = false;
        self.angle = 0.0;
        self.throttle = 0.0;
        self.brake = 0.0;
        self.held_keys.clear();
    }

    /// Advances the ramps by `dt` seconds (ignored when not finite or ≤ 0) and returns
    /// the command. Both arrows held = neither: the wheel returns to centre.
    pub fn update(&mut self, dt: f64) -> DriverCommand {
        if dt.is_finite() && dt > 0.0 {
            let steer = self.config.steer_rate_deg_s.abs().to_radians() * dt;
            let ret = self.config.return_rate_deg_s.abs().to_radians() * dt;
            let dir = f64::from(u8::from(self.left)) - f64::from(u8::from(self.right));
            if dir == 0.0 {
                self.angle = toward(self.angle, 0.0, ret);
            } else {
                // Steering back through the centre uses the faster of the two rates.
                let step = if self.angle * dir < 0.0 {
                    steer.max(ret)
                } else {
                    steer
                };
                self.angle += dir * step;
            }
            self.angle = self.angle.clamp(-self.half_lock, self.half_lock);
            let pedal_step = if self.config.pedal_ramp_s > 0.0 {
                dt / self.config.pedal_ramp_s
            } else {
                f64::INFINITY
            };
            self.throttle = toward(self.throttle, f64::from(u8::from(self.up)), pedal_step);
            self.brake = toward(self.brake, f64::from(u8::from(self.down)), pedal_step);
        }
        self.command()
    }

    /// The command for the current state without advancing time.
    pub fn command(&self) -> DriverCommand {
        pedal_command(self.angle, self.throttle, self.brake)
    }

    /// Takes the actions triggered since the last call, oldest first.
    pub fn drain_actions(&mut self) -> Vec<InputAction> {
        std::mem::take(&mut self.actions)
    }
}
