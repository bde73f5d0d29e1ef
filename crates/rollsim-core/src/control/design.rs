//! Design tool of the discrete-time RAC (Theorem 2, eqs. 11–12): measures
//! the actuator's settling time T^d (Assumption 2), estimates the largest rate
//! of growth Ṙ^max of the rollover coefficient over the operating set B and
//! the parameter error box ℛ (eq. 11), and gives ε = Ṙ^max (T^d + 2Δt) (eq. 12).
//!
//! Pure, deterministic library functions (seeded sampling); the `rollsim
//! design` command prints their results.
//!
//! **T^d** is measured on the actuator model (RK4, 1 ms) as the time after
//! which ξ1 stays within `td_tolerance` of a commanded angle, for a step from
//! rest: the worst case over all angle changes in D = \[−ξ1,max, ξ1,max]
//! (what δ^inv may ask for; the rate limit dominates) and, for reference, a
//! typical 0.1 rad step.
//!
//! **Ṙ^max** is the largest |dR/dt| of the *perturbed plant* along its own
//! dynamics, `Ṙ = ∂R/∂q_x · q̇_x + ∂R/∂ξ1 · ξ̇1` (central difference along the
//! flow), over
//! - chassis states in B ∩ (G \ ∂G): speed in `speed_kmh`, |β| ≤ `beta_max`,
//!   |r| ≤ `yaw_rate_max`, |v r| ≤ `ay_kinematic_max`, |φ| ≤ `phi_max`,
//!   |φ̇| ≤ `phi_dot_max`, slip angles |α_f|, |α_r| ≤ `slip_max` (drivable
//!   states, not a skid), |R| < 1;
//! - wheel angles ξ1 ∈ D and wheel rates |ξ̇1| ≤ ξ̇1,max (the steering moves
//!   while R grows; `include_steering_rate = false` leaves that term out, as
//!   the paper's neglected-steering-dynamics view does);
//! - relative parameter errors in ℛ (`error_box`, default ±10 % on m2, h, J_x,
//!   c_φ, d_φ, C_α,f, C_α,r, μ0),
//!
//! by seeded random sampling, then a pattern-search local maximisation from
//! the best samples. Sampling can only under-estimate a maximum, so the ε it
//! gives is a lower bound of the one eq. (12) asks for.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::vehicle::chassis::LOW_SPEED_GUARD;
use crate::vehicle::ERROR_PARAMS;
use crate::vehicle::{Actuator, AxleForceDemand, ChassisState, VehicleModel, VehicleParams};

/// Settings of the design tool.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignConfig {
    /// Sample period Δt \[s].
    pub sample_period: f64,
    /// Speed range of B \[km/h].
    pub speed_kmh: (f64, f64),
    /// Largest |β| in B \[rad].
    pub beta_max: f64,
    /// Largest |r| in B \[rad/s].
    pub yaw_rate_max: f64,
    /// Largest |φ| in B \[rad].
    pub phi_max: f64,
    /// Largest |φ̇| in B \[rad/s].
    pub phi_dot_max: f64,
    /// Largest front / rear slip angle in B \[rad].
    pub slip_max: f64,
    /// Largest kinematic lateral acceleration |v r| in B \[m/s²] (about μ0 g).
    pub ay_kinematic_max: f64,
    /// Include the steering rate term ∂R/∂ξ1 · ξ̇1 (|ξ̇1| ≤ rate limit).
    pub include_steering_rate: bool,
    /// The box ℛ: (parameter name, largest relative error).
    pub error_box: Vec<(String, f64)>,
    /// Random samples.
    pub samples: usize,
    /// Local maximisations, started from the best samples.
    pub local_starts: usize,
    /// Seed of the sampling.
    pub seed: u64,
    /// Tolerance of the settling time T^d \[rad].
    pub td_tolerance: f64,
}

impl Default for DesignConfig {
    fn default() -> Self {
        Self {
            sample_period: 0.01,
            speed_kmh: (50.0, 90.0),
            beta_max: 0.08,
            yaw_rate_max: 0.5,
            phi_max: 0.12,
            phi_dot_max: 0.4,
            slip_max: 0.15,
            ay_kinematic_max: 8.0,
            include_steering_rate: true,
            error_box: ERROR_PARAMS.iter().map(|n| (n.to_string(), 0.1)).collect(),
            samples: 20_000,
            local_starts: 8,
            seed: 1,
            td_tolerance: 1e-3,
        }
    }
}

/// Settling times of the actuator (Assumption 2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ActuatorTiming {
    /// Tolerance the angle must stay within \[rad].
    pub tolerance: f64,
    /// T^d of a 0.1 rad step from 0 \[s].
    pub step_0_1: f64,
    /// Worst T^d over steps between angles of D (grid of 0.05 rad) \[s].
    pub worst: f64,
    /// Start angle of the worst step \[rad].
    pub worst_from: f64,
    /// Commanded angle of the worst step \[rad].
    pub worst_to: f64,
    /// How long the rate limit alone needs for the worst step \[s].
    pub worst_rate_limited: f64,
}

/// Measures T^d on `actuator` (RK4 at 1 ms, 5 s window).
pub fn measure_td(actuator: &Actuator, tolerance: f64) -> ActuatorTiming {
    let dt = 1e-3;
    let t_max = 6.0;
    let st = |from: f64, to: f64| {
        actuator
            .settling_time(from, to, tolerance, dt, t_max)
            .unwrap_or(f64::INFINITY)
    };
    let step_0_1 = st(0.0, 0.1);
    let amax = actuator.angle_max;
    let n = (2.0 * amax / 0.05).round() as usize;
    let grid: Vec<f64> = (0..=n)
        .map(|i| -amax + 2.0 * amax * i as f64 / n as f64)
        .collect();
    let (mut worst, mut wf, mut wt) = (0.0, 0.0, 0.0);
    for &a in &grid {
        for &b in &grid {
            if a == b {
                continue;
            }
            let t = st(a, b);
            if t > worst {
                (worst, wf, wt) = (t, a, b);
            }
        }
    }
    ActuatorTiming {
        tolerance,
        step_0_1,
        worst,
        worst_from: wf,
        worst_to: wt,
        worst_rate_limited: (wt - wf).abs() / actuator.rate_max,
    }
}

/// A point of the Ṙ search: chassis state, wheel angle and rate, parameter errors.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RdotPoint {
    /// Speed \[m/s].
    pub v: f64,
    /// Side slip \[rad].
    pub beta: f64,
    /// Yaw rate \[rad/s].
    pub r: f64,
    /// Roll angle \[rad].
    pub phi: f64,
    /// Roll rate \[rad/s].
    pub phi_dot: f64,
    /// Wheel angle ξ1 \[rad].
    pub xi1: f64,
    /// Wheel rate ξ̇1 \[rad/s].
    pub xi1_rate: f64,
    /// Relative parameter errors, in [`DesignConfig::error_box`] order.
    pub errors: Vec<f64>,
    /// R there.
    pub rollover_coefficient: f64,
    /// Ṙ there \[1/s] (signed; the search maximises |Ṙ|).
    pub r_dot: f64,
}

/// Result of the Ṙ^max estimate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RdotEstimate {
    /// Ṙ^max \[1/s].
    pub max: f64,
    /// Where it was found.
    pub point: RdotPoint,
    /// The largest |Ṙ| of the random samples alone (before local maximisation).
    pub best_sample: f64,
    /// Points evaluated.
    pub evaluations: usize,
}

/// R and Ṙ of `model` at chassis state `q`, wheel angle `xi1` moving at
/// `xi1_rate`, along the model's own chassis dynamics (central difference).
pub fn r_and_rate(
    model: &VehicleModel,
    q: &ChassisState,
    xi1: f64,
    xi1_rate: f64,
    demand: AxleForceDemand,
) -> (f64, f64) {
    let ch = model.chassis();
    let e = ch.evaluate(q, xi1, demand, None);
    let h = 1e-5;
    let at = |s: f64| {
        let qq = ChassisState {
            v: q.v + s * h * e.v_dot,
            beta: q.beta + s * h * e.beta_dot,
            r: q.r + s * h * e.r_dot,
            phi: q.phi + s * h * q.phi_dot,
            phi_dot: q.phi_dot + s * h * e.phi_ddot,
        };
        ch.evaluate(&qq, xi1 + s * h * xi1_rate, demand, None)
            .rollover_coefficient
    };
    (e.rollover_coefficient, (at(1.0) - at(-1.0)) / (2.0 * h))
}

/// Dimension of the search space: v, β, r, φ, φ̇, ξ1, ξ̇1, then the errors.
const STATE_DIMS: usize = 7;

struct Search<'a> {
    nominal: &'a VehicleParams,
    cfg: &'a DesignConfig,
    lo: Vec<f64>,
    hi: Vec<f64>,
    evaluations: usize,
}

impl Search<'_> {
    fn new<'a>(nominal: &'a VehicleParams, cfg: &'a DesignConfig) -> Search<'a> {
        let rate = if cfg.include_steering_rate {
            nominal.xi_rate_max
        } else {
            0.0
        };
        let mut lo = vec![
            cfg.speed_kmh.0 / 3.6,
            -cfg.beta_max,
            -cfg.yaw_rate_max,
            -cfg.phi_max,
            -cfg.phi_dot_max,
            -nominal.xi_max,
            -rate,
        ];
        let mut hi = vec![
            cfg.speed_kmh.1 / 3.6,
            cfg.beta_max,
            cfg.yaw_rate_max,
            cfg.phi_max,
            cfg.phi_dot_max,
            nominal.xi_max,
            rate,
        ];
        for (_, e) in &cfg.error_box {
            lo.push(-e.abs());
            hi.push(e.abs());
        }
        Search {
            nominal,
            cfg,
            lo,
            hi,
            evaluations: 0,
        }
    }

    /// |Ṙ| at point `x`, or `None` outside B ∩ (G \ ∂G) or for an invalid plant.
    fn value(&mut self, x: &[f64]) -> Option<(f64, f64, f64)> {
        self.evaluations += 1;
        let q = ChassisState::from_slice(x);
        let (xi1, rate) = (x[5], x[6]);
        let (vx, vy) = (q.v * q.beta.cos(), q.v * q.beta.sin());
        let p = self.nominal;
        let vxg = vx.max(LOW_SPEED_GUARD);
        let alpha_f = xi1 - (vy + p.l_f * q.r).atan2(vxg);
        let alpha_r = -(vy - p.l_r * q.r).atan2(vxg);
        if alpha_f.abs() > self.cfg.slip_max
            || alpha_r.abs() > self.cfg.slip_max
            || (q.v * q.r).abs() > self.cfg.ay_kinematic_max
        {
            return None;
        }
        let mut params = p.clone();
        params.apply_relative_errors(
            self.cfg
                .error_box
                .iter()
                .map(|(name, _)| name)
                .zip(x[STATE_DIMS..].iter().copied()),
        );
        let model = VehicleModel::new(params).ok()?;
        let (r, r_dot) = r_and_rate(&model, &q, xi1, rate, AxleForceDemand::default());
        if r.is_nan() || r.abs() >= 1.0 || !r_dot.is_finite() {
            return None;
        }
        Some((r_dot.abs(), r, r_dot))
    }

    fn point(&self, x: &[f64], r: f64, r_dot: f64) -> RdotPoint {
        RdotPoint {
            v: x[0],
            beta: x[1],
            r: x[2],
            phi: x[3],
            phi_dot: x[4],
            xi1: x[5],
            xi1_rate: x[6],
            errors: x[STATE_DIMS..].to_vec(),
            rollover_coefficient: r,
            r_dot,
        }
    }

    /// Pattern search (compass steps, halving) from `x`, staying in the box.
    fn local_max(&mut self, mut x: Vec<f64>, mut fx: f64) -> (Vec<f64>, f64) {
        let dims = x.len();
        let mut step: Vec<f64> = (0..dims).map(|i| 0.1 * (self.hi[i] - self.lo[i])).collect();
        let min_step: Vec<f64> = (0..dims)
            .map(|i| 1e-4 * (self.hi[i] - self.lo[i]))
            .collect();
        for _ in 0..60 {
            let mut improved = false;
            for i in 0..dims {
                if step[i] <= min_step[i] {
                    continue;
                }
                for sgn in [1.0, -1.0] {
                    let mut y = x.clone();
                    y[i] = (y[i] + sgn * step[i]).clamp(self.lo[i], self.hi[i]);
                    if y[i] == x[i] {
                        continue;
                    }
                    if let Some((fy, _, _)) = self.value(&y) {
                        if fy > fx {
                            x = y;
                            fx = fy;
                            improved = true;
                            break;
                        }
                    }
                }
            }
            if !improved {
                let mut any = false;
                for i in 0..dims {
                    if step[i] > min_step[i] {
                        step[i] *= 0.5;
                        any = true;
                    }
                }
                if !any {
                    break;
                }
            }
        }
        (x, fx)
    }
}

/// Estimates Ṙ^max (eq. 11) for the `nominal` parameters and the settings `cfg`.
pub fn estimate_rdot_max(nominal: &VehicleParams, cfg: &DesignConfig) -> RdotEstimate {
    let mut s = Search::new(nominal, cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let dims = s.lo.len();
    let mut best: Vec<(f64, Vec<f64>)> = Vec::new();
    let keep = cfg.local_starts.max(1);
    for _ in 0..cfg.samples.max(1) {
        let x: Vec<f64> = (0..dims)
            .map(|i| {
                if s.hi[i] > s.lo[i] {
                    rng.random_range(s.lo[i]..=s.hi[i])
                } else {
                    s.lo[i]
                }
            })
            .collect();
        if let Some((f, _, _)) = s.value(&x) {
            if best.len() < keep || f > best[best.len() - 1].0 {
                best.push((f, x));
                best.sort_by(|a, b| b.0.total_cmp(&a.0));
                best.truncate(keep);
            }
        }
    }
    let best_sample = best.first().map(|b| b.0).unwrap_or(0.0);
    let mut top: Option<(f64, Vec<f64>)> = None;
    for (f, x) in best {
        let (x, f) = s.local_max(x, f);
        if top.as_ref().is_none_or(|t| f > t.0) {
            top = Some((f, x));
        }
    }
    let (max, x) = top.unwrap_or((0.0, vec![0.0; dims]));
    let (_, r, r_dot) = s.value(&x).unwrap_or((0.0, 0.0, 0.0));
    RdotEstimate {
        max,
        point: s.point(&x, r, r_dot),
        best_sample,
        evaluations: s.evaluations,
    }
}

/// Everything the design tool finds, with eq. (12).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignReport {
    /// The settings.
    pub config: DesignConfig,
    /// Actuator settling times.
    pub actuator: ActuatorTiming,
    /// Ṙ^max and where.
    pub rdot: RdotEstimate,
    /// ε of eq. (12) with the worst-case T^d (what Theorem 2 needs).
    pub epsilon: f64,
    /// ε of eq. (12) with the T^d of a 0.1 rad step.
    pub epsilon_step_0_1: f64,
    /// The T^d that would make ε = 1 for this Ṙ^max and Δt, 1/Ṙ^max − 2Δt
    /// (negative: even an instantaneous actuator is not enough at this Δt) \[s].
    pub td_for_epsilon_1: f64,
    /// The T^d that would give the paper's ε = 0.1 \[s].
    pub td_for_epsilon_0_1: f64,
    /// Theorem 2 certifies a boundary layer ε < 1 for this actuator and Δt.
    pub certifies: bool,
}

/// Runs the design tool for the nominal parameters `nominal`.
pub fn design(nominal: &VehicleParams, cfg: &DesignConfig) -> DesignReport {
    let actuator = Actuator::new(nominal);
    let timing = measure_td(&actuator, cfg.td_tolerance);
    let rdot = estimate_rdot_max(nominal, cfg);
    let dt2 = 2.0 * cfg.sample_period;
    let epsilon = rdot.max * (timing.worst + dt2);
    let epsilon_step_0_1 = rdot.max * (timing.step_0_1 + dt2);
    let inv = if rdot.max > 0.0 {
        1.0 / rdot.max
    } else {
        f64::INFINITY
    };
    DesignReport {
        config: cfg.clone(),
        actuator: timing,
        td_for_epsilon_1: inv - dt2,
        td_for_epsilon_0_1: 0.1 * inv - dt2,
        certifies: epsilon < 1.0,
        epsilon,
        epsilon_step_0_1,
        rdot,
    }
}

impl DesignReport {
    /// A plain-text explanation of the result.
    pub fn explanation(&self) -> String {
        let a = &self.actuator;
        let mut s = format!(
            "Ṙ^max = {:.2} 1/s; T^d = {:.3} s worst case ({:+.2} → {:+.2} rad; the rate limit alone needs {:.3} s), {:.3} s for a 0.1 rad step; Δt = {:.3} s: eq. (12) ε = Ṙ^max (T^d + 2Δt) = {:.2} (worst-case T^d), {:.2} (0.1 rad step).",
            self.rdot.max,
            a.worst,
            a.worst_from,
            a.worst_to,
            a.worst_rate_limited,
            a.step_0_1,
            self.config.sample_period,
            self.epsilon,
            self.epsilon_step_0_1,
        );
        if self.certifies {
            s += &format!(
                " Theorem 2 certifies the boundary layer 1 − ε = {:.3} < |R| ≤ 1.",
                1.0 - self.epsilon
            );
        } else {
            s += " ε ≥ 1: Theorem 2 certifies nothing for this actuator and Δt (the boundary layer would be the whole region |R| ≤ 1).";
            let inv = 1.0 / self.rdot.max;
            if self.td_for_epsilon_1 > 0.0 {
                s += &format!(
                    " ε < 1 would need T^d < {:.3} s at this Δt (T^d + 2Δt < 1/Ṙ^max = {:.4} s), {:.0}× faster than the worst case measured;",
                    self.td_for_epsilon_1,
                    inv,
                    self.actuator.worst / self.td_for_epsilon_1
                );
            } else {
                s += &format!(
                    " Even an instantaneous actuator (T^d = 0) would not do: ε < 1 needs Δt < {:.4} s;",
                    0.5 * inv
                );
            }
            if self.td_for_epsilon_0_1 > 0.0 {
                s += &format!(
                    " the paper's ε = 0.1 would need T^d ≤ {:.4} s.",
                    self.td_for_epsilon_0_1
                );
            } else {
                s += &format!(
                    " the paper's ε = 0.1 would need T^d + 2Δt ≤ {:.4} s, impossible with Δt = {:.3} s.",
                    0.1 * inv,
                    self.config.sample_period
                );
            }
        }
        s
    }
}

/// Settings `theorem2_epsilon` uses: the defaults with fewer samples (fast, deterministic).
pub fn theorem2_config(sample_period: f64) -> DesignConfig {
    DesignConfig {
        sample_period,
        samples: 4000,
        local_starts: 4,
        ..DesignConfig::default()
    }
}
