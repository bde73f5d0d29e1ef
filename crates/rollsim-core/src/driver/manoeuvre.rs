//! Standard steering manoeuvres (docs/model.md §7). Angles are steering-wheel
//! angles \[rad]; positive = left. Amplitudes are usually given as a multiple
//! of the angle that gives 0.3 g in a slow ramp (calibrated by the scenario).

use super::{Driver, DriverCommand, Observation};

/// Slowly increasing steer at constant speed (until lift-off).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RampSteer {
    /// Start of the ramp \[s].
    pub start: f64,
    /// Steering-wheel rate \[rad/s] (sign gives the direction).
    pub rate: f64,
    /// Largest steering-wheel angle \[rad] (held after reaching it).
    pub max_angle: f64,
}

impl RampSteer {
    /// Steering-wheel angle at `t`.
    pub fn at(&self, t: f64) -> f64 {
        let a = self.rate * (t - self.start).max(0.0);
        a.clamp(-self.max_angle, self.max_angle)
    }
}

/// Step steer at a high rate to an amplitude, then held (J-turn).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JTurn {
    /// Start of the steer \[s].
    pub start: f64,
    /// Steering-wheel rate \[rad/s] (positive).
    pub rate: f64,
    /// Amplitude \[rad] (sign gives the direction).
    pub amplitude: f64,
}

impl JTurn {
    /// Steering-wheel angle at `t`.
    pub fn at(&self, t: f64) -> f64 {
        let a = self.rate * (t - self.start).max(0.0);
        a.min(self.amplitude.abs()) * self.amplitude.signum()
    }
}

/// Sine with dwell (FMVSS 126 style): one period of a sine at `frequency`,
/// with a dwell at the second peak.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SineWithDwell {
    /// Start \[s].
    pub start: f64,
    /// Frequency \[Hz] (0.7 Hz in the standard).
    pub frequency: f64,
    /// Amplitude \[rad] (sign of the first half wave).
    pub amplitude: f64,
    /// Dwell at the second peak \[s] (0.5 s in the standard).
    pub dwell: f64,
}

impl SineWithDwell {
    /// Steering-wheel angle at `t`.
    pub fn at(&self, t: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        let tau = t - self.start;
        let t_peak2 = 0.75 / self.frequency;
        let t_end = 1.0 / self.frequency + self.dwell;
        if tau <= 0.0 || tau >= t_end {
            0.0
        } else if tau <= t_peak2 {
            self.amplitude * (w * tau).sin()
        } else if tau <= t_peak2 + self.dwell {
            -self.amplitude
        } else {
            self.amplitude * (w * (tau - self.dwell)).sin()
        }
    }
}

/// Open-loop manoeuvres as a driver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OpenLoopManoeuvre {
    /// Ramp steer.
    Ramp(RampSteer),
    /// J-turn.
    JTurn(JTurn),
    /// Sine with dwell.
    SineWithDwell(SineWithDwell),
}

impl OpenLoopManoeuvre {
    /// Steering-wheel angle at `t`.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Self::Ramp(m) => m.at(t),
            Self::JTurn(m) => m.at(t),
            Self::SineWithDwell(m) => m.at(t),
        }
    }
}

impl Driver for OpenLoopManoeuvre {
    fn command(&mut self, obs: &Observation, _dt: f64) -> DriverCommand {
        DriverCommand::steer(self.at(obs.t))
    }
    fn steering_at(&self, t: f64) -> Option<f64> {
        Some(self.at(t))
    }
}

/// NHTSA fishhook with roll-rate feedback: steer to `amplitude` at `rate`,
/// hold until the roll angle peaks (|φ̇| has fallen to `reversal_roll_rate`
/// after its peak), reverse to −`amplitude` at `rate`, dwell, then back to
/// zero at `rate`.
#[derive(Clone, Debug, PartialEq)]
pub struct Fishhook {
    /// Start \[s].
    pub start: f64,
    /// Steering-wheel rate \[rad/s] (720 °/s in the test).
    pub rate: f64,
    /// Amplitude \[rad] (sign of the first steer).
    pub amplitude: f64,
    /// Roll rate at which the reversal starts \[rad/s] (1.5 °/s in the test).
    pub reversal_roll_rate: f64,
    /// Dwell at the reversed angle \[s] (3 s in the test).
    pub dwell: f64,
    /// Fixed reversal time after the start \[s], instead of roll-rate feedback.
    pub reversal_after: Option<f64>,
    state: FishhookPhase,
    angle: f64,
    peak_roll_rate: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum FishhookPhase {
    Waiting,
    First,
    Reversing,
    Dwell(f64),
    Return,
    Done,
}

impl Fishhook {
    /// A fishhook; see the field docs.
    pub fn new(
        start: f64,
        rate: f64,
        amplitude: f64,
        reversal_roll_rate: f64,
        dwell: f64,
        reversal_after: Option<f64>,
    ) -> Self {
        Self {
            start,
            rate,
            amplitude,
            reversal_roll_rate,
            dwell,
            reversal_after,
            state: FishhookPhase::Waiting,
            angle: 0.0,
            peak_roll_rate: 0.0,
        }
    }
    fn toward(&mut self, target: f64, dt: f64) -> bool {
        let step = self.rate * dt;
        let d = target - self.angle;
        if d.abs() <= step {
            self.angle = target;
            true
        } else {
            self.angle += step * d.signum();
            false
        }
    }
}

impl Driver for Fishhook {
    fn command(&mut self, obs: &Observation, dt: f64) -> DriverCommand {
        let a = self.amplitude;
        let sgn = a.signum();
        match self.state {
            FishhookPhase::Waiting => {
                if obs.t >= self.start {
                    self.state = FishhookPhase::First;
                }
            }
            FishhookPhase::First => {
                self.toward(a, dt);
                // Roll rate in the direction the first steer rolls the body.
                let roll_rate = obs.phi_dot * sgn;
                self.peak_roll_rate = self.peak_roll_rate.max(roll_rate);
                let reverse = match self.reversal_after {
                    Some(tr) => obs.t >= self.start + tr,
                    None => {
                        self.angle == a
                            && self.peak_roll_rate > 2.0 * self.reversal_roll_rate
                            && roll_rate <= self.reversal_roll_rate
                    }
                };
                if reverse {
                    self.state = FishhookPhase::Reversing;
                }
            }
            FishhookPhase::Reversing => {
                if self.toward(-a, dt) {
                    self.state = FishhookPhase::Dwell(obs.t);
                }
            }
            FishhookPhase::Dwell(t0) => {
                if obs.t >= t0 + self.dwell {
                    self.state = FishhookPhase::Return;
                }
            }
            FishhookPhase::Return => {
                if self.toward(0.0, dt) {
                    self.state = FishhookPhase::Done;
                }
            }
            FishhookPhase::Done => {}
        }
        DriverCommand::steer(self.angle)
    }
}
