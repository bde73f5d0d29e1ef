//! Steer-by-wire actuator (docs/model.md §3, paper eq. 1–2).
//!
//! Input δ (commanded road-wheel angle), output ξ1 = δ^w.
//!
//! **Third order** ([`ActuatorOrder::Third`], the default): normal form
//! `ξ̇1 = ξ2, ξ̇2 = ξ3, ξ̇3 = L(ξ) + Γ δ` with
//! `G(s) = ω_n² ω_a / ((s² + 2ζω_n s + ω_n²)(s + ω_a))`, i.e.
//! `L(ξ) = −a0 ξ1 − a1 ξ2 − a2 ξ3`, `Γ = a0`.
//!
//! **Second order** ([`ActuatorOrder::Second`], `vehicle.actuator_order = 2`):
//! critically damped, `G(s) = ω_2² / (s + ω_2)²`, normal form
//! `ξ̇1 = ξ2, ξ̇2 = −ω_2² ξ1 − 2 ω_2 ξ2 + ω_2² δ` (a0 = ω_2², a1 = 2 ω_2,
//! a2 = 0, Γ = a0; ξ3 stays 0). ω_2 is chosen so that both actuators have the
//! same −3 dB bandwidth ω_b (the "same bandwidth" idea):
//! `|G_2(iω_b)|² = 1/2` gives `ω_2 = ω_b / sqrt(√2 − 1)`, with ω_b of the
//! third-order actuator found by bisection ([`bandwidth_third_order`]).
//! Same angle and rate limits.
//!
//! Limits (the motor saturates): the command is clamped to ±ξ1,max (the
//! admissible set D of eq. 2); the **rate limit** holds ξ2 = ξ̇1 at ±ξ̇1,max and,
//! while it holds, the acceleration state ξ3 is held at zero (it may only turn
//! back towards the inside); the **angle limit** stops ξ1 at ±ξ1,max with ξ2 and
//! ξ3 held at zero while the command pushes outwards. These rules act both in
//! the derivative (so RK4 stages see a saturated motor) and as a projection
//! after each step (so round-off never carries a state past its bound).

use super::params::VehicleParams;

/// Order of the steering actuator (its relative degree from δ to ξ1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ActuatorOrder {
    /// Critically damped second order with the third-order one's bandwidth.
    Second,
    /// The paper's third order (default).
    #[default]
    Third,
}

impl ActuatorOrder {
    /// From the scenario key `vehicle.actuator_order` (2 or 3); `None` otherwise.
    pub fn from_number(n: u8) -> Option<Self> {
        match n {
            2 => Some(Self::Second),
            3 => Some(Self::Third),
            _ => None,
        }
    }
    /// The order as a number (2 or 3), the relative degree r of R − 1.
    pub fn number(self) -> usize {
        match self {
            Self::Second => 2,
            Self::Third => 3,
        }
    }
}

/// −3 dB bandwidth ω_b \[rad/s] of the third-order actuator
/// `G(s) = a0 / (s³ + a2 s² + a1 s + a0)`: the ω with `|G(iω)|² = 1/2`,
/// by bisection on \[0, 100 ω_n] (|G| falls monotonically for these
/// coefficients once past any resonance; the first crossing is taken).
pub fn bandwidth_third_order(a0: f64, a1: f64, a2: f64) -> f64 {
    let gain2 = |w: f64| {
        let re = a0 - a2 * w * w;
        let im = a1 * w - w * w * w;
        a0 * a0 / (re * re + im * im)
    };
    // First crossing: scan up, then bisect.
    let w_hi = 100.0 * a0.cbrt();
    let n = 2000;
    let mut lo = 0.0;
    let mut hi = w_hi;
    for k in 1..=n {
        let w = w_hi * k as f64 / n as f64;
        if gain2(w) < 0.5 {
            hi = w;
            break;
        }
        lo = w;
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if gain2(mid) < 0.5 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Coefficients and limits of the steering actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// Order (2 or 3).
    pub order: ActuatorOrder,
    /// a0 = ω_n² ω_a \[1/s³] (also the input gain Γ); second order: ω_2² \[1/s²].
    pub a0: f64,
    /// a1 = ω_n² + 2 ζ ω_n ω_a \[1/s²]; second order: 2 ω_2 \[1/s].
    pub a1: f64,
    /// a2 = 2 ζ ω_n + ω_a \[1/s]; second order: 0.
    pub a2: f64,
    /// Angle limit ξ1,max \[rad].
    pub angle_max: f64,
    /// Rate limit ξ̇1,max \[rad/s].
    pub rate_max: f64,
}

impl Actuator {
    /// Builds the third-order actuator from the vehicle parameters.
    pub fn new(p: &VehicleParams) -> Self {
        let wn = 2.0 * std::f64::consts::PI * p.actuator_fn_hz;
        let wa = 2.0 * std::f64::consts::PI * p.actuator_fa_hz;
        let z = p.actuator_zeta;
        Self {
            order: ActuatorOrder::Third,
            a0: wn * wn * wa,
            a1: wn * wn + 2.0 * z * wn * wa,
            a2: 2.0 * z * wn + wa,
            angle_max: p.xi_max,
            rate_max: p.xi_rate_max,
        }
    }

    /// Builds the actuator of the given order from the vehicle parameters
    /// (second order: the critically damped one with the third-order
    /// actuator's −3 dB bandwidth, see the module docs).
    pub fn with_order(p: &VehicleParams, order: ActuatorOrder) -> Self {
        let third = Self::new(p);
        match order {
            ActuatorOrder::Third => third,
            ActuatorOrder::Second => {
                let wb = bandwidth_third_order(third.a0, third.a1, third.a2);
                let w2 = wb / (std::f64::consts::SQRT_2 - 1.0).sqrt();
                Self {
                    order,
                    a0: w2 * w2,
                    a1: 2.0 * w2,
                    a2: 0.0,
                    ..third
                }
            }
        }
    }

    /// The input gain Γ of the last normal-form row (ξ̇_r = L(ξ) + Γ δ).
    #[inline]
    pub fn input_gain(&self) -> f64 {
        self.a0
    }

    /// Clamps a command to the admissible set D = \[−ξ1,max, ξ1,max] (eq. 2).
    #[inline]
    pub fn clamp_command(&self, delta: f64) -> f64 {
        delta.clamp(-self.angle_max, self.angle_max)
    }

    /// Time derivative of the actuator state `xi = [ξ1, ξ2, ξ3]` for command `delta`.
    #[inline]
    pub fn derivative(&self, xi: [f64; 3], delta: f64) -> [f64; 3] {
        let delta = self.clamp_command(delta);
        let [x1, x2, x3] = xi;
        let (mut d1, mut d2, mut d3) = match self.order {
            ActuatorOrder::Third => (
                x2,
                x3,
                -self.a0 * x1 - self.a1 * x2 - self.a2 * x3 + self.a0 * delta,
            ),
            ActuatorOrder::Second => (x2, -self.a0 * x1 - self.a1 * x2 + self.a0 * delta, 0.0),
        };
        // Rate limit: ξ2 may not grow beyond its bound.
        if (x2 >= self.rate_max && d2 > 0.0) || (x2 <= -self.rate_max && d2 < 0.0) {
            d2 = 0.0;
            if x2 * d3 > 0.0 {
                d3 = 0.0;
            }
        }
        // Angle limit: ξ1 stops at its bound.
        if (x1 >= self.angle_max && d1 > 0.0) || (x1 <= -self.angle_max && d1 < 0.0) {
            d1 = 0.0;
            if x1 * d2 > 0.0 {
                d2 = 0.0;
            }
            if x1 * d3 > 0.0 {
                d3 = 0.0;
            }
        }
        [d1, d2, d3]
    }

    /// Projects a state back onto the admissible set after an integration step.
    #[inline]
    pub fn project(&self, xi: &mut [f64; 3]) {
        if self.order == ActuatorOrder::Second {
            xi[2] = 0.0;
        }
        if xi[1] > self.rate_max {
            xi[1] = self.rate_max;
            xi[2] = xi[2].min(0.0);
        } else if xi[1] < -self.rate_max {
            xi[1] = -self.rate_max;
            xi[2] = xi[2].max(0.0);
        }
        if xi[0] > self.angle_max {
            xi[0] = self.angle_max;
            xi[1] = xi[1].min(0.0);
            xi[2] = xi[2].min(0.0);
        } else if xi[0] < -self.angle_max {
            xi[0] = -self.angle_max;
            xi[1] = xi[1].max(0.0);
            xi[2] = xi[2].max(0.0);
        }
    }

    /// Settling time T^d of a step from ξ1 = `from` (at rest) to the command `to`
    /// (Assumption 2: ξ1 stays within `tolerance` of the command from then on),
    /// simulated with RK4 at step `dt` for at most `t_max` seconds.
    /// Returns `None` when the actuator does not settle within `t_max`.
    pub fn settling_time(
        &self,
        from: f64,
        to: f64,
        tolerance: f64,
        dt: f64,
        t_max: f64,
    ) -> Option<f64> {
        let mut xi = [from, 0.0, 0.0];
        let target = self.clamp_command(to);
        let n = (t_max / dt).ceil() as usize;
        let mut last_outside = 0.0;
        for k in 0..n {
            xi = crate::numerics::rk4_array(xi, dt, |x| self.derivative(x, target));
            self.project(&mut xi);
            let t = (k + 1) as f64 * dt;
            if (xi[0] - target).abs() > tolerance {
                last_outside = t;
            }
        }
        // Settled only if the last part of the window stayed inside.
        if t_max - last_outside < 0.25 * t_max {
            None
        } else {
            Some(last_outside)
        }
    }
}
