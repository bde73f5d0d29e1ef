//! The force-feedback law (pure, stateful only for slew limit, rate estimate and jolt).

use rollsim_core::sim::{Snapshot, SteeringMode};
use serde::{Deserialize, Serialize};

use crate::calibration::{check_range, InvalidField};
use crate::util::toward;

/// Force-feedback and rumble gains: the `[ffb]` section of the calibration file.
/// Torques are normalised (1 = the wheel's full force).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FfbConfig {
    /// Master switch; `false` sends zero.
    pub enabled: bool,
    /// Master gain applied to the sum, 0..1.
    pub gain: f64,
    /// F_max: torque at |R| = 1 of the law `F_max · R · |R|`, 0..1.
    pub f_max: f64,
    /// Centring spring k \[1/rad of steering-wheel angle], 0..10.
    pub spring: f64,
    /// Damping c \[1/(rad/s) of steering-wheel rate], 0..10.
    pub damping: f64,
    /// Jolt amplitude when the RAC starts overriding, 0..1 (pushes out of the turn).
    pub jolt: f64,
    /// Jolt duration \[ms], 0..1000.
    pub jolt_ms: f64,
    /// Ripple (texture) amplitude while the RAC overrides, 0..1.
    pub ripple: f64,
    /// Ripple frequency \[Hz], 0..100.
    pub ripple_hz: f64,
    /// Slew-rate limit of the output \[full scale per s], 1..1000.
    pub slew_rate: f64,
    /// Update rate of the force-feedback thread \[Hz], 100..1000 (nominal 1000:
    /// wheels and sims update at 360 Hz–1 kHz).
    pub rate_hz: f64,
    /// Time constant of the steering-rate low-pass \[ms], 0..1000.
    pub rate_filter_ms: f64,
    /// Input older than this (wall time) fades the force to zero \[ms], 10..10000.
    pub stale_ms: f64,
    /// Flip the output sign, for wheels whose FF_CONSTANT direction is reversed.
    pub invert: bool,
    /// |R| above which gamepads rumble, 0..0.99.
    pub rumble_threshold: f64,
    /// Rumble strength at |R| = 1, 0..1.
    pub rumble_gain: f64,
}

impl Default for FfbConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            gain: 1.0,
            f_max: 0.6,
            spring: 0.04,
            damping: 0.02,
            jolt: 0.25,
            jolt_ms: 80.0,
            ripple: 0.06,
            ripple_hz: 12.0,
            slew_rate: 30.0,
            rate_hz: 1000.0,
            rate_filter_ms: 15.0,
            stale_ms: 500.0,
            invert: false,
            rumble_threshold: 0.7,
            rumble_gain: 1.0,
        }
    }
}

impl FfbConfig {
    /// Checks every value against its range (field names prefixed `ffb.`).
    pub fn validate(&self) -> Result<(), InvalidField> {
        check_range("ffb.gain", self.gain, 0.0, 1.0)?;
        check_range("ffb.f_max", self.f_max, 0.0, 1.0)?;
        check_range("ffb.spring", self.spring, 0.0, 10.0)?;
        check_range("ffb.damping", self.damping, 0.0, 10.0)?;
        check_range("ffb.jolt", self.jolt, 0.0, 1.0)?;
        check_range("ffb.jolt_ms", self.jolt_ms, 0.0, 1000.0)?;
        check_range("ffb.ripple", self.ripple, 0.0, 1.0)?;
        check_range("ffb.ripple_hz", self.ripple_hz, 0.0, 100.0)?;
        check_range("ffb.slew_rate", self.slew_rate, 1.0, 1000.0)?;
        check_range("ffb.rate_hz", self.rate_hz, 100.0, 1000.0)?;
        check_range("ffb.rate_filter_ms", self.rate_filter_ms, 0.0, 1000.0)?;
        check_range("ffb.stale_ms", self.stale_ms, 10.0, 10_000.0)?;
        check_range("ffb.rumble_threshold", self.rumble_threshold, 0.0, 0.99)?;
        check_range("ffb.rumble_gain", self.rumble_gain, 0.0, 1.0)
    }
}

/// What the force-feedback law needs from one simulation instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FfbInput {
    /// Simulation time \[s] (used to estimate the steering rate).
    pub t: f64,
    /// Rollover coefficient R, −1..1 (R > 0: right wheels loaded, left turn).
    pub rollover_coefficient: f64,
    /// Driver's steering-wheel angle \[rad], positive = left.
    pub steering_wheel_angle: f64,
    /// Steering-wheel rate \[rad/s] if known; `None` = estimate from successive angles.
    pub steering_wheel_rate: Option<f64>,
    /// The RAC overrides the driver.
    pub override_active: bool,
}

impl FfbInput {
    /// The fields of a [`Snapshot`] the law uses.
    pub fn from_snapshot(s: &Snapshot) -> Self {
        Self {
            t: s.t,
            rollover_coefficient: s.rollover_coefficient,
            steering_wheel_angle: s.steering_wheel_driver,
            steering_wheel_rate: None,
            override_active: s.mode == SteeringMode::Override,
        }
    }
}

/// The rollover torque `−F_max · R · |R|` (normalised, positive = turns the wheel left):
/// it pushes the wheel to steer out of the turn. `R` is clamped to −1..1; NaN gives 0.
pub fn rollover_torque(rollover_coefficient: f64, f_max: f64) -> f64 {
    let r = finite_or_zero(rollover_coefficient).clamp(-1.0, 1.0);
    -f_max * r * r.abs()
}

/// Gamepad rumble 0..1 from R: zero up to `rumble_threshold`, then rising linearly to
/// `rumble_gain` at |R| = 1.
pub fn rumble_strength(rollover_coefficient: f64, cfg: &FfbConfig) -> f64 {
    let a = finite_or_zero(rollover_coefficient).abs().min(1.0);
    let th = cfg.rumble_threshold.clamp(0.0, 0.99);
    if !cfg.enabled || a <= th {
        0.0
    } else {
        ((a - th) / (1.0 - th)).min(1.0) * cfg.rumble_gain.clamp(0.0, 1.0)
    }
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

/// The force-feedback law with its state: output slew limit, steering-rate estimate,
/// jolt timer and ripple phase.
///
/// `τ = gain · (−F_max·R·|R| − k·θ − c·θ̇ + jolt + ripple)`, clamped to −1..1, then
/// slew-limited, then negated if `invert`.
#[derive(Clone, Debug)]
pub struct FfbLaw {
    cfg: FfbConfig,
    output: f64,
    prev: Option<(f64, f64)>,
    rate: f64,
    override_prev: bool,
    jolt_left: f64,
    jolt_sign: f64,
    phase: f64,
}

impl FfbLaw {
    /// A law at rest (output 0).
    pub fn new(cfg: FfbConfig) -> Self {
        Self {
            cfg,
            output: 0.0,
            prev: None,
            rate: 0.0,
            override_prev: false,
            jolt_left: 0.0,
            jolt_sign: 0.0,
            phase: 0.0,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &FfbConfig {
        &self.cfg
    }

    /// Forgets all state and sets the output to zero at once (no slew), e.g. on pause.
    pub fn reset(&mut self) {
        *self = Self::new(self.cfg.clone());
    }

    /// The last output (after `invert`).
    pub fn output(&self) -> f64 {
        if self.cfg.invert {
            -self.output
        } else {
            self.output
        }
    }

    /// The current steering-rate estimate \[rad/s].
    pub fn steering_rate(&self) -> f64 {
        self.rate
    }

    /// Advances by `dt` \[s] of wall time and returns the torque to send, −1..1.
    /// `None` (no input, or stale input) fades to zero at the slew rate.
    pub fn step(&mut self, input: Option<&FfbInput>, dt: f64) -> f64 {
        let dt = if dt.is_finite() {
            dt.clamp(0.0, 0.1)
        } else {
            0.0
        };
        let target = match input {
            Some(i) if self.cfg.enabled => self.target(i, dt),
            _ => {
                self.override_prev = false;
                self.jolt_left = 0.0;
                self.phase = 0.0;
                self.prev = None;
                self.rate = 0.0;
                0.0
            }
        };
        let target = finite_or_zero(target).clamp(-1.0, 1.0);
        let max_step = self.cfg.slew_rate.max(0.0) * dt;
        self.output = toward(self.output, target, max_step);
        self.output()
    }

    fn target(&mut self, i: &FfbInput, dt: f64) -> f64 {
        let c = &self.cfg;
        let r = finite_or_zero(i.rollover_coefficient).clamp(-1.0, 1.0);
        let angle = finite_or_zero(i.steering_wheel_angle);
        // Steering rate: given, or a low-passed finite difference over simulation time.
        match (self.prev, i.t.is_finite()) {
            (Some((t0, a0)), true) if i.t > t0 => {
                let h = i.t - t0;
                let raw = (angle - a0) / h;
                let tau = c.rate_filter_ms.max(0.0) / 1000.0;
                let alpha = h / (tau + h);
                self.rate += alpha * (raw - self.rate);
                self.prev = Some((i.t, angle));
            }
            (Some((t0, _)), true) if i.t < t0 => {
                // Time went back (restart): start over.
                self.prev = Some((i.t, angle));
                self.rate = 0.0;
            }
            (None, true) => self.prev = Some((i.t, angle)),
            _ => {}
        }
        let rate = i.steering_wheel_rate.map_or(self.rate, finite_or_zero);

        if i.override_active && !self.override_prev {
            self.jolt_left = c.jolt_ms.max(0.0) / 1000.0;
            self.jolt_sign = if r != 0.0 { -r.signum() } else { 0.0 };
        }
        self.override_prev = i.override_active;
        let jolt = if self.jolt_left > 0.0 {
            self.jolt_left -= dt;
            self.jolt_sign * c.jolt
        } else {
            0.0
        };
        let ripple = if i.override_active && c.ripple > 0.0 && c.ripple_hz > 0.0 {
            self.phase =
                (self.phase + std::f64::consts::TAU * c.ripple_hz * dt) % std::f64::consts::TAU;
            c.ripple * self.phase.sin()
        } else {
            self.phase = 0.0;
            0.0
        };
        c.gain * (rollover_torque(r, c.f_max) - c.spring * angle - c.damping * rate + jolt + ripple)
    }
}
