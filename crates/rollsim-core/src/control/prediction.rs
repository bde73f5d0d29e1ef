//! The prediction kernel shared by the predicting RACs (rac-predictive and
//! rac-backup): the nominal model stepped ahead with RK4 under a held
//! command ([`Predictor`], [`rk4_held`]), the robust rollover coefficient
//! over a parameter box ([`robust_rollover`], [`RForm`]), the disturbance
//! estimate that makes the prediction follow the plant
//! ([`DisturbanceEstimator`]) and the peak interpolation between prediction
//! steps ([`interpolated_peak`]). docs/model.md §4.3 and §4.5.

use super::SampleInput;
use crate::vehicle::chassis::{load_accelerations, rollover_balance};
use crate::vehicle::ContactPhase;
use crate::vehicle::{idx, AxleForceDemand, StageSeed, StateVector, VehicleModel, VehicleState};

/// Bisection tolerance on the command \[rad] (0.57° at the steering wheel for i_s = 20).
pub const COMMAND_TOL: f64 = 5e-4;
/// How far above 1 − ε the last override's predicted peak may be for it to
/// be held one more sample instead of searching anew.
pub const HOLD_HYSTERESIS: f64 = 0.01;
/// Look-ahead of the terminal condition \[s].
pub const TERMINAL_LOOKAHEAD: f64 = 0.3;
/// A prediction may end early as settled only after this time \[s].
pub const SETTLE_MIN_TIME: f64 = 0.4;
/// Margin below 1 − ε required to end a settled prediction early.
pub const SETTLE_MARGIN: f64 = 0.02;

/// Outcome of one prediction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// Largest |R| predicted (with interpolation between steps) over the part
    /// that was predicted.
    pub peak: f64,
    /// The whole horizon was predicted (or the state settled) with peak ≤ bound
    /// and the terminal condition held.
    pub safe: bool,
    /// The prediction ran to the end of the horizon or settled (no early
    /// exit, no budget stop): `peak` is then the full peak.
    pub complete: bool,
    /// Model steps (RK4 steps) it took.
    pub steps: u64,
    /// Mean |R| over the predicted samples.
    pub mean_abs_r: f64,
}

impl Prediction {
    /// Objective of the fallback when no command is safe: the peak, with
    /// ties broken towards the command that brings |R| down sooner.
    pub fn cost(&self) -> f64 {
        if self.complete {
            self.peak + MINIMISER_MEAN_WEIGHT * self.mean_abs_r
        } else {
            f64::INFINITY
        }
    }
}

/// Weight of the mean |R| in the fallback objective [`Prediction::cost`].
pub const MINIMISER_MEAN_WEIGHT: f64 = 0.25;

/// Runs the nominal model forward with a held command (see the module docs).
#[derive(Clone, Copy, Debug)]
pub struct Predictor<'a> {
    /// The nominal model.
    pub model: &'a VehicleModel,
    /// Held axle force demand.
    pub demand: AxleForceDemand,
    /// Prediction step h_p \[s].
    pub step: f64,
    /// Number of steps (horizon / h_p, rounded up).
    pub n_steps: usize,
    /// The safety bound 1 − ε on |R|.
    pub bound: f64,
    /// Estimated model-error accelerations (β̈-, ṙ-, φ̈-channel: \[rad/s², rad/s², rad/s²]
    /// added to β̇, ṙ, φ̈), decaying with [`Predictor::disturbance_tau`] over the prediction.
    pub disturbance: [f64; 3],
    /// Decay time of the disturbance over the prediction \[s] (∞: held).
    pub disturbance_tau: f64,
    /// Relative uncertainty ρ of m2, c_φ and d_φ in R's moment balance: the
    /// predicted R is the one of largest magnitude over that box (0: nominal R).
    pub robust_box: f64,
}

/// The rollover coefficient of docs/model.md §1.1 from the accelerations, with the
/// largest magnitude over relative errors of ±`rho` on m2, c_φ and d_φ (the
/// parameters that R's moment balance depends on directly, besides the
/// geometry): R is linear in c_φ and d_φ and linear-fractional in m2, so the
/// extreme lies on a vertex of the box. Returns (nominal R, robust R).
pub fn robust_rollover(
    p: &crate::vehicle::VehicleParams,
    rho: f64,
    phi: f64,
    phi_dot: f64,
    a_y: f64,
    phi_ddot: f64,
) -> (f64, f64) {
    let (a_y2, a_z2) = load_accelerations(p, phi, phi_dot, a_y, phi_ddot);
    let spring = p.c_phi * phi;
    let damper = p.d_phi * phi_dot;
    let r_of = |m2: f64, spring: f64, damper: f64| {
        rollover_balance(p, m2, spring, damper, a_y, a_y2, a_z2)
    };
    let nominal = r_of(p.m2, spring, damper);
    if rho <= 0.0 {
        return (nominal, nominal);
    }
    let sg = if nominal >= 0.0 { 1.0 } else { -1.0 };
    // Spring and damper moments pushed in the direction of R.
    let spring_w = spring + rho * sg * spring.abs();
    let damper_w = damper + rho * sg * damper.abs();
    let lo = r_of(p.m2 * (1.0 - rho), spring_w, damper_w);
    let hi = r_of(p.m2 * (1.0 + rho), spring_w, damper_w);
    (nominal, if lo.abs() >= hi.abs() { lo } else { hi })
}

/// The peak of |R| between prediction steps: where the middle one of three
/// consecutive values `r2, r1, r` (oldest first) is a local maximum of
/// sgn(r1)·R, the vertex of the parabola through them; otherwise 0 (also
/// while `r2` or `r1` is still NaN, i.e. not yet predicted).
#[inline]
pub fn interpolated_peak(r2: f64, r1: f64, r: f64) -> f64 {
    if r1.is_finite() && r2.is_finite() {
        let sg = r1.signum();
        let (y0, y1, y2) = (sg * r2, sg * r1, sg * r);
        if y1 >= y0 && y1 >= y2 {
            let den = y0 - 2.0 * y1 + y2;
            if den < 0.0 {
                let p = 0.5 * (y0 - y2) / den;
                return y1 - 0.25 * (y0 - y2) * p;
            }
        }
    }
    0.0
}

/// How the predictions take R: the robust box and whether the load form is
/// considered too (see `derivative_disturbed`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RForm {
    /// Relative box ρ on m2, c_φ, d_φ ([`robust_rollover`]).
    pub robust_box: f64,
    /// Also take R with the suspension moment implied by the measured roll acceleration.
    pub load_form: bool,
}

impl RForm {
    /// The spring form with box ρ (the predictive RAC).
    pub fn spring(robust_box: f64) -> Self {
        Self {
            robust_box,
            load_form: false,
        }
    }
}

/// The state channels that get a disturbance estimate: β̇, ṙ, φ̈.
pub const DISTURBED: [usize; 3] = [idx::BETA, idx::R, idx::PHI_DOT];

/// The nominal derivative plus the disturbance `dist` (β̇, ṙ, φ̈ channels),
/// and R corrected for it: the β̇ disturbance is a lateral acceleration v·d_β,
/// the φ̈ disturbance a roll acceleration, both entering R's moment balance.
///
/// With `load_form` (the backup filter) R is also taken with the suspension
/// moment that the load's own roll equation implies, c_φ φ + d_φ φ̇ − (J_x +
/// m2 h²) d_φ̈ (what the measured roll acceleration says the suspension
/// carries), and the larger |R| of the two forms is returned: the spring form
/// is off by the errors of c_φ and d_φ, the load form by those of m2, h and
/// J_x; on the nominal plant (no disturbance) both agree.
///
/// Returns (derivative, R of the nominal parameters with the disturbance,
/// the robust R of `form`): the backup filter compares both with their own
/// bounds, the predictive RAC uses the robust one.
///
/// `seed` carries the chassis solve's starting point and the angles' sines
/// and cosines along a trajectory ([`VehicleModel::derivative_seeded`]); a
/// fresh one gives [`VehicleModel::derivative`]'s numbers bit for bit.
#[inline]
pub(crate) fn derivative_disturbed(
    model: &VehicleModel,
    s: &VehicleState,
    c: f64,
    demand: AxleForceDemand,
    dist: [f64; 3],
    form: RForm,
    seed: &mut StageSeed,
) -> (StateVector, f64, f64) {
    let RForm {
        robust_box: rho,
        load_form,
    } = form;
    let (mut d, e) = model.derivative_seeded(s, c, demand, seed);
    if s.phase != ContactPhase::FourWheel || (dist == [0.0; 3] && rho <= 0.0) {
        return (d, e.rollover_coefficient, e.rollover_coefficient);
    }
    for (i, v) in DISTURBED.iter().zip(dist) {
        d[*i] += v;
    }
    let x = &s.x;
    let p = model.params();
    let (phi, phi_dot) = (x[idx::PHI], x[idx::PHI_DOT]);
    let a_y = e.a_y + x[idx::V] * dist[0];
    let phi_ddot = e.phi_ddot + dist[2];
    let (nominal, r) = robust_rollover(p, rho, phi, phi_dot, a_y, phi_ddot);
    if !load_form || dist[2] == 0.0 {
        return (d, nominal, r);
    }
    let (a_y2, a_z2) = load_accelerations(p, phi, phi_dot, a_y, phi_ddot);
    let spring = p.c_phi * phi - (p.j_x + p.m2 * p.h * p.h) * dist[2];
    let r_load = rollover_balance(p, p.m2, spring, p.d_phi * phi_dot, a_y, a_y2, a_z2);
    (d, nominal, if r_load.abs() > r.abs() { r_load } else { r })
}

/// One RK4 step like [`crate::vehicle::rk4_vehicle`] with a constant command and
/// the disturbance `dist(t)` (t from the start of the step), returning the two
/// forms of R at the start of the step ([`derivative_disturbed`]: nominal,
/// robust) and the derivative there. R (with its robust box and load form,
/// the costly part of a derivative) is taken only at the start, where it is
/// used; the three inner stages take the disturbed derivative alone.
///
/// `seed` carries the chassis solve's starting point and the angles' sines
/// and cosines from evaluation to evaluation along one trajectory
/// ([`StageSeed`]: fresh for a trajectory's first step, then passed on).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn rk4_held(
    model: &VehicleModel,
    state: &mut VehicleState,
    h: f64,
    demand: AxleForceDemand,
    c: f64,
    dist: impl Fn(f64) -> [f64; 3],
    form: RForm,
    seed: &mut StageSeed,
) -> (f64, f64, StateVector) {
    let base = *state;
    let (k1, nominal, robust) =
        derivative_disturbed(model, &base, c, demand, dist(0.0), form, seed);
    let four_wheel = base.phase == ContactPhase::FourWheel;
    // The stages sit at the step fractions ½, ½, 1: two disturbance values.
    let (dist_half, dist_end) = (dist(0.5 * h), dist(h));
    state.x = crate::numerics::rk4_from_k1(base.x, k1, h, |x, frac| {
        let (mut d, _) = model.derivative_seeded(&VehicleState { x: *x, ..base }, c, demand, seed);
        let dt = if frac == 1.0 { dist_end } else { dist_half };
        // As derivative_disturbed: no disturbance off four wheels, or when
        // there is none and no box (bit for bit the same derivative).
        if four_wheel && !(dt == [0.0; 3] && form.robust_box <= 0.0) {
            for (i, v) in DISTURBED.iter().zip(dt) {
                d[*i] += v;
            }
        }
        d
    });
    model.project(state);
    (nominal, robust, k1)
}

impl Predictor<'_> {
    /// The disturbance estimate `t` seconds into the prediction.
    #[inline]
    pub fn disturbance_at(&self, t: f64) -> [f64; 3] {
        if self.disturbance == [0.0; 3] {
            return self.disturbance;
        }
        let k = if self.disturbance_tau.is_finite() {
            (-t / self.disturbance_tau).exp()
        } else {
            1.0
        };
        self.disturbance.map(|d| d * k)
    }

    /// Predicts the peak |R| when `c` is held from `start` on. With
    /// `exit_above = Some(x)` the prediction stops as soon as the peak exceeds
    /// x. `budget` counts down model steps; at 0 the prediction stops incomplete.
    pub fn run(
        &self,
        start: &VehicleState,
        c: f64,
        exit_above: Option<f64>,
        budget: &mut u64,
    ) -> Prediction {
        let model = self.model;
        let amax = model.actuator().angle_max;
        let c = c.clamp(-amax, amax);
        let h = self.step;
        let mut s = *start;
        let mut peak = 0.0f64;
        let mut steps = 0u64;
        let (mut r1, mut r2) = (f64::NAN, f64::NAN); // R one and two steps back
        let mut sum_abs = 0.0;
        let mut seed = StageSeed::default();
        let exit = exit_above.unwrap_or(f64::INFINITY);
        let stop = |peak: f64, steps: u64, complete: bool, safe: bool, sum: f64| Prediction {
            peak,
            safe,
            complete,
            steps,
            mean_abs_r: sum / steps.max(1) as f64,
        };
        for n in 0..=self.n_steps {
            if *budget == 0 {
                return stop(peak, steps, false, false, sum_abs);
            }
            let t0 = n as f64 * h;
            let (r, k1) = if n < self.n_steps {
                let (_, r, k1) = rk4_held(
                    model,
                    &mut s,
                    h,
                    self.demand,
                    c,
                    |t| self.disturbance_at(t0 + t),
                    RForm::spring(self.robust_box),
                    &mut seed,
                );
                (r, k1)
            } else {
                // The last state: one evaluation for R (counted as a step).
                let (d, _, r) = derivative_disturbed(
                    model,
                    &s,
                    c,
                    self.demand,
                    self.disturbance_at(t0),
                    RForm::spring(self.robust_box),
                    &mut seed,
                );
                (r, d)
            };
            sum_abs += r.abs();
            *budget -= 1;
            steps += 1;
            peak = peak.max(r.abs());
            peak = peak.max(interpolated_peak(r2, r1, r));
            if peak > exit || peak >= 1.0 {
                return stop(peak, steps, false, false, sum_abs);
            }
            let t = n as f64 * h;
            if n < self.n_steps && t >= SETTLE_MIN_TIME && r.abs() <= self.bound - SETTLE_MARGIN {
                let x = &s.x;
                let settled = (x[idx::XI1] - c).abs() < 1e-3
                    && x[idx::XI2].abs() < 2e-3
                    && x[idx::PHI_DOT].abs() < 2e-3
                    && k1[idx::PHI_DOT].abs() < 5e-3
                    && k1[idx::R].abs() < 2e-3
                    && k1[idx::BETA].abs() < 2e-3
                    && r1.is_finite()
                    && (r - r1).abs() < 2e-3 * h / 0.02;
                if settled {
                    return stop(peak, steps, true, peak <= self.bound, sum_abs);
                }
            }
            if n == self.n_steps && r1.is_finite() {
                let r_dot = (r - r1) / h;
                let heading = r.abs() + (r.signum() * r_dot).max(0.0) * TERMINAL_LOOKAHEAD;
                let safe = peak <= self.bound && heading <= self.bound;
                return stop(peak, steps, true, safe, sum_abs);
            }
            r2 = r1;
            r1 = r;
        }
        stop(peak, steps, true, peak <= self.bound, sum_abs)
    }
}

/// The model-error (disturbance) estimate of the predictive controllers: the
/// difference between the measured change of β, r, φ̇ over the last sample
/// and what the nominal model says (trapezoidal average of its derivative at
/// both ends), low-pass filtered with [`DISTURBANCE_FILTER_TAU`]
/// (β̇, ṙ, φ̈ channels, \[rad/s², rad/s², rad/s²]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisturbanceEstimator {
    dist: [f64; 3],
    prev_meas: Option<(f64, StateVector, StateVector)>,
}

impl DisturbanceEstimator {
    /// The current estimate (β̇, ṙ, φ̈ channels).
    pub fn get(&self) -> [f64; 3] {
        self.dist
    }

    /// Updates the estimate from the measured state of a sample, `dt` \[s]
    /// after the last one (reset when the samples are not `dt` apart or the
    /// plant is not on four wheels).
    pub fn update(&mut self, model: &VehicleModel, input: &SampleInput<'_>, dt: f64) {
        let st = input.state;
        if st.phase != ContactPhase::FourWheel {
            self.dist = [0.0; 3];
            self.prev_meas = None;
            return;
        }
        let (f_now, _) = model.derivative(st, input.delta_drv, input.demand);
        if let Some((t_prev, x_prev, f_prev)) = self.prev_meas {
            if (input.t - t_prev - dt).abs() < 1e-6 {
                let alpha = dt / (dt + DISTURBANCE_FILTER_TAU);
                for (d, &i) in self.dist.iter_mut().zip(DISTURBED.iter()) {
                    let raw = (st.x[i] - x_prev[i]) / dt - 0.5 * (f_now[i] + f_prev[i]);
                    *d += alpha * (raw - *d);
                }
            } else {
                self.dist = [0.0; 3];
            }
        }
        self.prev_meas = Some((input.t, st.x, f_now));
    }
}

/// Time constant of the disturbance estimate's low-pass filter \[s].
pub const DISTURBANCE_FILTER_TAU: f64 = 0.03;
/// Decay time of the disturbance over a prediction \[s].
pub const DISTURBANCE_DECAY_TAU: f64 = 1.0;
