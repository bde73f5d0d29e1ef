//! The paper's continuous-time RAC (§3, eqs. 4–10; docs/model.md §4.2,
//! docs/rac_continuous.md), following the paper's four-step design:
//!
//! 1. **Output linearisation (eqs. 4–6).** Output `h = R(q_x, ξ1) − 1`
//!    (with the boundary layer: `h = s R − (1 − ε)` for both sides s = ±1;
//!    the side with the larger Υ constrains).
//!    R depends on ξ1 algebraically, so the relative degree from δ is the
//!    actuator's order r ∈ {2, 3}. Normal-form coordinates
//!    `z_j = L_f^{j−1} h` (j = 1..r) and the linearising coefficients
//!    `b = L_f^r h`, `a = L_g L_f^{r−1} h = ∂R/∂ξ1 · Γ` give
//!    `ż_r = b + a δ`, i.e. `δ = (u − b)/a` (eq. 6) for the virtual input u
//!    of the chain `ż = A z + e_r u` (eq. 7, Brunovsky form).
//!    The Lie derivatives are computed from the model itself, by nested
//!    central differences along the drift field f (the smooth model: the
//!    chassis equations with the *unsaturated* actuator, δ's term left out),
//!    `L_f φ(x) ≈ (φ(x + h f(x)) − φ(x − h f(x))) / 2h` with h = [`LIE_STEP`],
//!    and `∂R/∂ξ1` by a central difference of [`XI_STEP`].
//! 2. **Constant conservative bound on u (eq. 8)**, computed by
//!    [`design_u_bound`]: the braking the RAC may count on, `u ≥ −U`.
//! 3. **Invariance region** from the time-optimal switching surface of the
//!    chain with `u = −U` (Fig. 2): `Υ(z)` = the peak of z1 while braking
//!    with −U from z, closed form for r = 2 and r = 3 ([`invariance_function`]);
//!    Ĝ = {Υ < 0}.
//! 4. **Switching law (eq. 10)**: the driver's δ^drv inside Ĝ, and on ∂Ĝ
//!    while `Υ̇(z, δ^drv) ≤ 0`; otherwise δ^inv = (u^inv − b)/a with u^inv
//!    from the invariance condition (eq. 9), `Υ̇ = 0`. Sampled at
//!    `sample_period` (default: the physics rate, 1 ms), a state found just
//!    outside (Υ > 0, by the sampling or a model error) is steered back
//!    with `Υ̇ = −Υ/Δt` (back on ∂Ĝ within one sample); on ∂Ĝ that is the
//!    paper's `Υ̇ = 0`.

use std::sync::{Mutex, OnceLock};

use serde::{Deserialize, Serialize};

use super::{
    off_four_wheel_decision, ControlParamError, ControllerStats, Decision, SampleInput,
    SteeringController, MAX_SAMPLE_PERIOD,
};
use crate::vehicle::integrate::rk4_vehicle;
use crate::vehicle::{
    ActuatorOrder, AxleForceDemand, ChassisState, ContactPhase, VehicleModel, VehicleState,
};

/// Step of the central differences along the drift field \[s]: the state is
/// moved by ±h·f(x). Truncation error O((h ω)²) with ω ≈ 63 rad/s (the
/// actuator's fastest pole) is ≈ 7·10⁻⁴ relative; the round-off of R (the
/// chassis fixed point stops at 10⁻¹²) adds ≈ 10⁻¹²/(2h)^j to z_{j+1}.
pub const LIE_STEP: f64 = 1e-3;
/// Step of the central difference of ∂R/∂ξ1 \[rad].
pub const XI_STEP: f64 = 1e-5;
/// Scenario name.
pub const NAME: &str = "rac-continuous";

/// Parameters of the continuous-time RAC (`controller.kind = "rac-continuous"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RacContinuousParams {
    /// Boundary-layer width ε: the output is `h = |R| − (1 − ε)` (default 0.1,
    /// as the discrete RAC's; ε = 0 is the paper's `h = R − 1`).
    pub epsilon: f64,
    /// Sample period Δt \[s] (default 0.001, the physics rate).
    pub sample_period: f64,
    /// The braking bound U of eq. (8) \[1/s^r] (`u ≥ −U`); default: computed
    /// by [`design_u_bound`] from the nominal model.
    pub u_bound: Option<f64>,
}

impl Default for RacContinuousParams {
    fn default() -> Self {
        Self {
            epsilon: 0.1,
            sample_period: 1e-3,
            u_bound: None,
        }
    }
}

impl RacContinuousParams {
    /// Checks the parameters: ε ∈ \[0, 1), Δt ∈ (0, 0.1] s, U > 0 and finite.
    pub fn validate(&self) -> Result<(), ControlParamError> {
        let err = |field: &'static str, value: f64, allowed: &str| ControlParamError {
            field,
            value,
            allowed: allowed.into(),
        };
        if !(self.epsilon >= 0.0 && self.epsilon < 1.0) {
            return Err(err("epsilon", self.epsilon, "must be in [0, 1)"));
        }
        if !(self.sample_period > 0.0 && self.sample_period <= MAX_SAMPLE_PERIOD) {
            return Err(err(
                "sample_period",
                self.sample_period,
                "must be in (0, 0.1] s",
            ));
        }
        if let Some(u) = self.u_bound {
            if !(u > 0.0 && u.is_finite()) {
                return Err(err("u_bound", u, "must be a positive number"));
            }
        }
        Ok(())
    }
}

/// The state of the smooth model the normal form is computed on:
/// (v, β, r, φ, φ̇, ξ1, ξ2, ξ3) in SI units (ξ3 = 0 for the second order).
pub type SmoothState = [f64; 8];

/// The smooth-model part of a vehicle state.
pub fn smooth_state(st: &VehicleState) -> SmoothState {
    let q = st.chassis();
    let xi = st.actuator();
    [q.v, q.beta, q.r, q.phi, q.phi_dot, xi[0], xi[1], xi[2]]
}

/// The drift field f(x) (the command's term `Γ δ` left out, the actuator
/// unsaturated) and R(x), from one four-wheel chassis evaluation.
pub fn drift(model: &VehicleModel, x: &SmoothState, demand: AxleForceDemand) -> (SmoothState, f64) {
    let q = ChassisState {
        v: x[0],
        beta: x[1],
        r: x[2],
        phi: x[3],
        phi_dot: x[4],
    };
    let e = model.chassis().evaluate(&q, x[5], demand, None);
    let act = model.actuator();
    let (d2, d3) = match act.order {
        ActuatorOrder::Third => (x[7], -act.a0 * x[5] - act.a1 * x[6] - act.a2 * x[7]),
        ActuatorOrder::Second => (-act.a0 * x[5] - act.a1 * x[6], 0.0),
    };
    (
        [e.v_dot, e.beta_dot, e.r_dot, x[4], e.phi_ddot, x[6], d2, d3],
        e.rollover_coefficient,
    )
}

/// The normal form at one state (in terms of R; `h = s R − (1 − ε)` is
/// formed from it by the controller).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalForm {
    /// Relative degree r (the actuator's order).
    pub order: usize,
    /// `[R, L_f R, L_f² R]` = z1 + 1, z2, z3 (z3 = 0 where r = 2) \[1, 1/s, 1/s²].
    pub z: [f64; 3],
    /// `b = L_f^r R` \[1/s^r] (`None` until asked for).
    pub b: Option<f64>,
    /// `a = L_g L_f^{r−1} R = ∂R/∂ξ1 · Γ` \[1/(rad s^r)] (`None` until asked for).
    pub a: Option<f64>,
    /// Chassis evaluations it took.
    pub evaluations: u32,
}

/// Nested central differences along the drift field.
struct Lie<'a> {
    model: &'a VehicleModel,
    demand: AxleForceDemand,
    evals: u32,
}

fn moved(x: &SmoothState, f: &SmoothState, h: f64) -> SmoothState {
    let mut y = *x;
    for (yi, fi) in y.iter_mut().zip(f) {
        *yi += h * fi;
    }
    y
}

impl Lie<'_> {
    fn field(&mut self, x: &SmoothState) -> (SmoothState, f64) {
        self.evals += 1;
        drift(self.model, x, self.demand)
    }
    fn r(&mut self, x: &SmoothState) -> f64 {
        self.field(x).1
    }
    /// L_f^k R at x, given f = f(x).
    fn d(&mut self, k: u32, x: &SmoothState, f: &SmoothState) -> f64 {
        let h = LIE_STEP;
        let (xp, xm) = (moved(x, f, h), moved(x, f, -h));
        if k == 1 {
            (self.r(&xp) - self.r(&xm)) / (2.0 * h)
        } else {
            let (fp, _) = self.field(&xp);
            let (fm, _) = self.field(&xm);
            (self.d(k - 1, &xp, &fp) - self.d(k - 1, &xm, &fm)) / (2.0 * h)
        }
    }
    /// (b, a) = (L_f^r R, ∂R/∂ξ1 Γ) at x, given f = f(x).
    fn coefficients(&mut self, order: usize, x: &SmoothState, f: &SmoothState) -> (f64, f64) {
        let b = self.d(order as u32, x, f);
        let a = self.dr_dxi1(x) * self.model.actuator().input_gain();
        (b, a)
    }
    fn dr_dxi1(&mut self, x: &SmoothState) -> f64 {
        let (mut xp, mut xm) = (*x, *x);
        xp[5] += XI_STEP;
        xm[5] -= XI_STEP;
        (self.r(&xp) - self.r(&xm)) / (2.0 * XI_STEP)
    }
}

/// The linearising coefficients `(b, a)` of eq. (6) at `x` (in terms of R)
/// and the chassis evaluations they took.
pub fn linearising_coefficients(
    model: &VehicleModel,
    x: &SmoothState,
    demand: AxleForceDemand,
) -> (f64, f64, u32) {
    let mut lie = Lie {
        model,
        demand,
        evals: 0,
    };
    let (f, _) = lie.field(x);
    let (b, a) = lie.coefficients(model.actuator_order().number(), x, &f);
    (b, a, lie.evals)
}

/// The normal-form coordinates of `x` (`with_coefficients`: also a and b).
pub fn normal_form(
    model: &VehicleModel,
    x: &SmoothState,
    demand: AxleForceDemand,
    with_coefficients: bool,
) -> NormalForm {
    let order = model.actuator_order().number();
    let mut lie = Lie {
        model,
        demand,
        evals: 0,
    };
    let (f, r) = lie.field(x);
    let mut z = [r, lie.d(1, x, &f), 0.0];
    if order == 3 {
        z[2] = lie.d(2, x, &f);
    }
    let (b, a) = if with_coefficients {
        let (b, a) = lie.coefficients(order, x, &f);
        (Some(b), Some(a))
    } else {
        (None, None)
    };
    NormalForm {
        order,
        z,
        b,
        a,
        evaluations: lie.evals,
    }
}

/// The invariance function Υ(z) of the chain of order `order` with braking
/// bound `u_brake` = U > 0 (step 3): the peak of z1 when u = −U is applied
/// from z (the time-optimal braking, whose switching surface bounds Ĝ, Fig. 2),
/// and the time t* at which that peak is reached (0 when the peak is now).
///
/// - r = 2: `t* = max(z2, 0)/U`, `Υ = z1 + max(z2, 0)²/(2U)` (the paper's Fig. 2).
/// - r = 3: z2(t) = z2 + z3 t − U t²/2 falls to 0 at
///   `t* = (z3 + sqrt(z3² + 2U z2))/U` (the later root); `Υ = max(z1, z1(t*))`
///   with `z1(t) = z1 + z2 t + z3 t²/2 − U t³/6`; t* = 0 where z2 never turns
///   positive or z1(t*) ≤ z1.
///
/// Its gradient is `(1, t*, t*²/2)` (envelope: ∂z1(t)/∂t = z2(t*) = 0), so
/// `Υ̇ = z2 + t* z3 + (t*²/2) u` (r = 3), `Υ̇ = z2 + t* u` (r = 2), eq. (9).
pub fn invariance_function(order: usize, z: [f64; 3], u_brake: f64) -> (f64, f64) {
    let [z1, z2, z3] = z;
    let u = u_brake;
    if order == 2 {
        if z2 > 0.0 {
            (z1 + z2 * z2 / (2.0 * u), z2 / u)
        } else {
            (z1, 0.0)
        }
    } else {
        let disc = z3 * z3 + 2.0 * u * z2;
        if disc < 0.0 {
            return (z1, 0.0);
        }
        let t = (z3 + disc.sqrt()) / u;
        if t <= 0.0 {
            return (z1, 0.0);
        }
        let peak = z1 + z2 * t + 0.5 * z3 * t * t - u * t * t * t / 6.0;
        if peak > z1 {
            (peak, t)
        } else {
            (z1, 0.0)
        }
    }
}

/// `Υ̇ = free + gain · u` along the chain (eq. 9): `(free, gain)` for the
/// gradient `(1, t*, t*²/2)` of [`invariance_function`].
pub fn invariance_rate_terms(order: usize, z: [f64; 3], t_star: f64) -> (f64, f64) {
    if order == 2 {
        (z[1], t_star)
    } else {
        (z[1] + t_star * z[2], 0.5 * t_star * t_star)
    }
}

/// One point of the operating set of the u-bound design.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UBoundPoint {
    /// Speed \[km/h].
    pub speed_kmh: f64,
    /// Step amplitude at the road wheel \[rad].
    pub amplitude: f64,
    /// R at the state.
    pub r: f64,
    /// `s [R, Ṙ, R̈]` of the normal form, s the side R is driven to.
    pub z: [f64; 3],
    /// Peak of R (signed) under full braking (δ = −ξ1,max through the rate-limited actuator).
    pub r_peak: f64,
    /// The constant U that predicts exactly that peak \[1/s^r] (`None`: no
    /// constant bound does, see [`UBoundDesign::infeasible`]).
    pub u_equivalent: Option<f64>,
    /// Instantaneous braking of eq. (8) with δ ∈ D alone: `−(b − a ξ1,max)` \[1/s^r].
    pub u_instantaneous: f64,
}

/// The result of design step 2.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UBoundDesign {
    /// Relative degree r.
    pub order: usize,
    /// ε it was designed for.
    pub epsilon: f64,
    /// The conservative constant braking bound U \[1/s^r] (∞: no state of
    /// the operating set needed braking).
    pub u_bound: f64,
    /// States of the operating set.
    pub states: usize,
    /// States at which no constant U > 0 predicts the full-braking peak (even
    /// U → 0 predicts a lower one): the conservative constant bound of step 2
    /// does not exist there; U is the minimum over the other states.
    pub infeasible: usize,
    /// The state that set U.
    pub worst: Option<UBoundPoint>,
    /// Smallest instantaneous bound `−(b − a ξ1,max)` over the set (the
    /// eq. (8) bound without the rate limit) \[1/s^r].
    pub instantaneous_min: f64,
    /// Chassis evaluations spent (work of the design).
    pub evaluations: u64,
}

/// Speeds of the operating set \[km/h] (the adversarial suite's range).
pub const DESIGN_SPEEDS_KMH: [f64; 5] = [50.0, 60.0, 70.0, 80.0, 90.0];
/// Step amplitudes of the operating set at the steering wheel \[deg] (up to
/// the adversarial suite's largest manoeuvre, 270°; its random drives go on
/// to the angle limit, which [`design_u_bound`] adds).
pub const DESIGN_AMPLITUDES_DEG: [f64; 3] = [90.0, 180.0, 270.0];
/// Levels of R (× (1 − ε)) at which states of the operating set are taken.
pub const DESIGN_LEVELS: [f64; 5] = [0.5, 0.6, 0.7, 0.8, 0.9];

/// Times of the steering reversal of the operating set's drives \[s]
/// (∞: a plain step): the roll momentum of a reversal is what the braking
/// must overcome in the bang-bang and fishhook drives.
pub const DESIGN_REVERSALS_S: [f64; 3] = [f64::INFINITY, 0.6, 1.2];
/// Command rates of the operating set's drives, × the actuator's rate
/// limit (∞: steps; slower ramps reach the levels with the wheel far out and
/// R rising slowly, where the rate-limited counter-steer takes longest).
pub const DESIGN_RAMP_RATES: [f64; 2] = [f64::INFINITY, 0.25];

/// Simulates one drive of the operating set (speed \[km/h], amplitude
/// \[rad], reversal time \[s], command rate × the rate limit), adds its states and their full-braking peaks to `points`, and
/// returns the chassis evaluations spent.
fn operating_points(
    model: &VehicleModel,
    epsilon: f64,
    (v_kmh, amp, t_rev, rate): (f64, f64, f64, f64),
    points: &mut Vec<UBoundPoint>,
) -> u64 {
    let step_rate = rate * model.actuator().rate_max;
    let mut cmd = 0.0f64;
    let dt = 1e-3;
    let demand = AxleForceDemand::default();
    let mut evaluations = 0u64;
    let mut st = VehicleState::new(0.0, 0.0, v_kmh / 3.6);
    let mut level = 0;
    let t_end = if t_rev.is_finite() { t_rev + 3.0 } else { 4.0 } + amp / step_rate;
    let n = (t_end / dt) as usize;
    for k in 0..n {
        let t = k as f64 * dt;
        let target = if t < t_rev { amp } else { -amp };
        cmd += (target - cmd).clamp(-step_rate * dt, step_rate * dt);
        rk4_vehicle(model, &mut st, dt, demand, |_| cmd);
        evaluations += 4;
        let r = r_of(model, &st);
        evaluations += 1;
        if r.abs() >= 1.0 || level >= DESIGN_LEVELS.len() {
            break;
        }
        // The side the command drives R to; a reversal drive is recorded
        // after its reversal only (before it, it is the plain step).
        let s = target.signum();
        if (t_rev.is_finite() && t < t_rev) || s * r < DESIGN_LEVELS[level] * (1.0 - epsilon) {
            continue;
        }
        level += 1;
        let (pt, ev) = braking_point(model, &st, s, (v_kmh, amp));
        evaluations += ev;
        points.extend(pt);
    }
    evaluations
}

/// The operating-set point of state `st` on side `s`: its normal form, the
/// peak of s R under full braking (δ = −s ξ1,max held, through the nominal
/// rate-limited actuator, four-wheel model throughout) and the U that
/// predicts that peak (`None` with z2 ≤ 0: nothing to brake). Returns the
/// chassis evaluations spent too.
fn braking_point(
    model: &VehicleModel,
    st: &VehicleState,
    s: f64,
    (v_kmh, amp): (f64, f64),
) -> (Option<UBoundPoint>, u64) {
    let order = model.actuator_order().number();
    let amax = model.actuator().angle_max;
    let dt = 1e-3;
    let demand = AxleForceDemand::default();
    let x = smooth_state(st);
    let nf = normal_form(model, &x, demand, true);
    let mut evaluations = nf.evaluations as u64;
    let z = [s * nf.z[0], s * nf.z[1], s * nf.z[2]];
    if z[1] <= 0.0 {
        return (None, evaluations);
    }
    let r = nf.z[0];
    let mut b = *st;
    let mut peak = s * r;
    for _ in 0..(3.0 / dt) as usize {
        rk4_vehicle(model, &mut b, dt, demand, |_| -s * amax);
        let rb = s * r_of(model, &b);
        evaluations += 5;
        if rb < peak {
            break;
        }
        peak = rb;
    }
    let rise = peak - s * r;
    let u_equivalent = if rise > 0.0 {
        equivalent_u(order, z, rise)
    } else {
        Some(f64::INFINITY)
    };
    let pt = UBoundPoint {
        speed_kmh: v_kmh,
        amplitude: amp,
        r,
        z,
        r_peak: s * peak,
        u_equivalent,
        u_instantaneous: -s * (nf.b.unwrap_or(0.0) - s * nf.a.unwrap_or(0.0) * amax),
    };
    (Some(pt), evaluations)
}

fn r_of(model: &VehicleModel, st: &VehicleState) -> f64 {
    model
        .chassis()
        .evaluate(
            &st.chassis(),
            st.actuator()[0],
            AxleForceDemand::default(),
            None,
        )
        .rollover_coefficient
}

/// Smallest U the bisection of [`equivalent_u`] looks at \[1/s^r].
const U_SEARCH_MIN: f64 = 1e-6;

/// The U of eq. (8) for the chain of `order` that makes
/// [`invariance_function`] predict an increase `rise` of z1 from z; `None`
/// where even U → 0 predicts less (the braking chain cannot explain that
/// peak with any constant bound: the chassis' internal dynamics push R on
/// while the rate-limited steering cannot stop it).
fn equivalent_u(order: usize, z: [f64; 3], rise: f64) -> Option<f64> {
    let zz = [0.0, z[1], z[2]];
    if order == 2 {
        return Some(z[1] * z[1] / (2.0 * rise));
    }
    // Υ(0, z2, z3; U) falls with U: bisection in log U.
    let (mut lo, mut hi) = (U_SEARCH_MIN.ln(), 1e9f64.ln());
    if invariance_function(3, zz, U_SEARCH_MIN).0 < rise {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if invariance_function(3, zz, mid.exp()).0 > rise {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((0.5 * (lo + hi)).exp())
}

/// Design step 2: a constant braking bound U (`u ≥ −U`) that holds over
/// the operating set. The bound of eq. (8) with δ ∈ D alone ignores the
/// actuator's rate limit (0.6 rad/s), which dominates: ∂R/∂ξ1 · Γ δ is huge
/// for one millisecond and then the rate limit holds. So U is measured on the
/// nominal model *with* its limits: from each state of the operating set
/// (left step steers of [`DESIGN_AMPLITUDES_DEG`] at [`DESIGN_SPEEDS_KMH`],
/// through the rate-limited actuator, taken as R first crosses
/// [`DESIGN_LEVELS`] × (1 − ε)), full braking (δ = −ξ1,max held) is
/// simulated to the peak of R, and U(x) is the constant bound whose Υ
/// predicts exactly that peak. U = min over the set (conservative: every
/// braking from the set peaks no higher than Υ predicts), leaving out and
/// counting the states where no constant U > 0 does
/// ([`UBoundDesign::infeasible`]). Both sides (left steps, and reversals
/// to the right).
pub fn design_u_bound(model: &VehicleModel, epsilon: f64) -> UBoundDesign {
    let order = model.actuator_order().number();
    let p = model.params();
    let amax = model.actuator().angle_max;
    let mut evaluations = 0u64;
    let mut points: Vec<UBoundPoint> = Vec::new();
    for &v_kmh in &DESIGN_SPEEDS_KMH {
        let amps = DESIGN_AMPLITUDES_DEG
            .iter()
            .map(|a| (a.to_radians() / p.steering_ratio).min(amax))
            .chain([amax]);
        for amp in amps {
            for &t_rev in &DESIGN_REVERSALS_S {
                for &rate in &DESIGN_RAMP_RATES {
                    evaluations +=
                        operating_points(model, epsilon, (v_kmh, amp, t_rev, rate), &mut points);
                }
            }
        }
    }
    let worst_of = |points: &[UBoundPoint]| {
        points
            .iter()
            .filter(|p| p.u_equivalent.is_some())
            .copied()
            .min_by(|a, b| a.u_equivalent.unwrap().total_cmp(&b.u_equivalent.unwrap()))
    };
    let worst = worst_of(&points);
    let u_bound = worst.and_then(|w| w.u_equivalent).unwrap_or(f64::INFINITY);
    UBoundDesign {
        order,
        epsilon,
        u_bound,
        states: points.len(),
        infeasible: points.iter().filter(|p| p.u_equivalent.is_none()).count(),
        worst,
        instantaneous_min: points
            .iter()
            .map(|p| p.u_instantaneous)
            .fold(f64::INFINITY, f64::min),
        evaluations,
    }
}

/// [`design_u_bound`]'s U, computed once per (parameters, order, ε) in this
/// process (the design is deterministic; suites build many controllers).
pub fn cached_u_bound(model: &VehicleModel, epsilon: f64) -> f64 {
    static CACHE: OnceLock<Mutex<Vec<(String, f64)>>> = OnceLock::new();
    let key = format!(
        "{:?}|{:?}|{}",
        model.params(),
        model.actuator_order(),
        epsilon.to_bits()
    );
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    if let Ok(c) = cache.lock() {
        if let Some((_, u)) = c.iter().find(|(k, _)| *k == key) {
            return *u;
        }
    }
    let u = design_u_bound(model, epsilon).u_bound;
    if let Ok(mut c) = cache.lock() {
        c.push((key, u));
    }
    u
}

/// What the last sample saw (for tests and telemetry-free diagnostics).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuousSample {
    /// The normal form (in terms of R).
    pub normal_form: NormalForm,
    /// Side s = ±1 of the output `h = s R − (1 − ε)` with the larger Υ.
    pub side: f64,
    /// z of the chain: `[s R − (1 − ε), s Ṙ, s R̈]`.
    pub z: [f64; 3],
    /// Υ(z).
    pub upsilon: f64,
    /// Υ̇ with the driver's command (`None` inside Ĝ, where it is not needed).
    pub upsilon_dot_driver: Option<f64>,
}

/// The continuous-time rollover avoidance controller.
pub struct RacContinuous {
    params: RacContinuousParams,
    model: VehicleModel,
    u_bound: f64,
    stats: ControllerStats,
    last: Option<ContinuousSample>,
    evaluations: u64,
}

impl RacContinuous {
    /// Builds the controller with the nominal `model`; U from the parameters
    /// or, by default, from [`design_u_bound`] (cached).
    pub fn new(params: RacContinuousParams, model: VehicleModel) -> Self {
        let u_bound = params
            .u_bound
            .unwrap_or_else(|| cached_u_bound(&model, params.epsilon));
        Self {
            params,
            model,
            u_bound,
            stats: ControllerStats::default(),
            last: None,
            evaluations: 0,
        }
    }
    /// The braking bound U in use \[1/s^r].
    pub fn u_bound(&self) -> f64 {
        self.u_bound
    }
    /// The nominal model.
    pub fn model(&self) -> &VehicleModel {
        &self.model
    }
    /// What the last four-wheel sample computed.
    pub fn last_sample(&self) -> Option<ContinuousSample> {
        self.last
    }
    /// Chassis evaluations so far (the work of the Lie derivatives).
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    fn decide(&mut self, input: &SampleInput<'_>) -> Decision {
        let amax = self.model.actuator().angle_max;
        let x = smooth_state(input.state);
        let mut nf = normal_form(&self.model, &x, input.demand, false);
        let order = nf.order;
        let bound = 1.0 - self.params.epsilon;
        // Both outputs, h = ±R − (1 − ε): the side whose Υ is larger is the
        // one that constrains (R rising fast from −0.9 is a threat to +1
        // long before R turns positive).
        let side = |s: f64| {
            let z = [s * nf.z[0] - bound, s * nf.z[1], s * nf.z[2]];
            let (y, t) = invariance_function(order, z, self.u_bound);
            (s, z, y, t)
        };
        let (plus, minus) = (side(1.0), side(-1.0));
        let (s, z, upsilon, t_star) = if minus.2 > plus.2 { minus } else { plus };
        let mut sample = ContinuousSample {
            normal_form: nf,
            side: s,
            z,
            upsilon,
            upsilon_dot_driver: None,
        };
        if upsilon < 0.0 {
            // Inside Ĝ: the driver steers (eq. 10, first case).
            self.evaluations += nf.evaluations as u64;
            self.last = Some(sample);
            return Decision::Driver;
        }
        // On (or, sampled, just beyond) ∂Ĝ: the linearising coefficients.
        let (b, a, evals) = linearising_coefficients(&self.model, &x, input.demand);
        self.evaluations += (nf.evaluations + evals) as u64;
        nf.b = Some(b);
        nf.a = Some(a);
        nf.evaluations += evals;
        sample.normal_form = nf;
        let drv = input.delta_drv.clamp(-amax, amax);
        let u_drv = s * (b + a * drv);
        let (free, gain) = invariance_rate_terms(order, z, t_star);
        let ydot_drv = free + gain * u_drv;
        sample.upsilon_dot_driver = Some(ydot_drv);
        self.last = Some(sample);
        let target = -upsilon.max(0.0) / self.params.sample_period;
        if ydot_drv <= target {
            // On ∂Ĝ with Υ̇(z, δ^drv) ≤ 0: the driver keeps the wheel.
            return Decision::Driver;
        }
        // u^inv from the invariance condition; where Υ̇ does not depend on u
        // (t* = 0, the peak is now), the bound −U.
        let u_inv = if gain > 0.0 {
            (target - free) / gain
        } else {
            -self.u_bound
        };
        let delta = if a.abs() > f64::EPSILON {
            (s * u_inv - b) / a
        } else {
            -s * amax
        };
        Decision::Override(if delta.is_finite() {
            delta.clamp(-amax, amax)
        } else {
            -s * amax
        })
    }
}

impl SteeringController for RacContinuous {
    fn name(&self) -> &'static str {
        NAME
    }
    fn sample_period(&self) -> f64 {
        self.params.sample_period
    }
    fn epsilon(&self) -> f64 {
        self.params.epsilon
    }
    fn sample(&mut self, input: &SampleInput<'_>) -> Decision {
        self.stats.record_sample(0);
        let bound = 1.0 - self.params.epsilon;
        if let Some(d) = off_four_wheel_decision(&self.model, input, bound, input.delta_drv) {
            return d;
        }
        debug_assert!(input.state.phase == ContactPhase::FourWheel);
        self.decide(input)
    }
    fn stats(&self) -> ControllerStats {
        self.stats
    }
}
