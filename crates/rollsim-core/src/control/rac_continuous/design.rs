//! Design step 2 of the continuous RAC (eq. 8): the constant conservative
//! bound U on the virtual input, `u ≥ −U`, that the invariance function Υ
//! (step 3) counts on when it brakes. docs/rac_continuous.md, "Step 2".
//!
//! The bound of eq. (8) with δ ∈ D alone ignores the actuator's rate limit
//! and the tyres' saturation, which dominate; so U is measured on the
//! nominal model with its limits, over an *operating set* of states at
//! which the RAC relies on braking: open-loop states of steps, ramps and
//! reversals ([`design_u_bound`]'s first pass), then the states at which
//! the RAC itself, with the current U, takes the wheel from adversarial
//! driver patterns ([`CLOSED_LOOP_PATTERNS`]); that set depends on U, so U
//! is iterated to its fixed point.

use std::sync::{Mutex, OnceLock};

use serde::Serialize;

use super::{invariance_function, normal_form, smooth_state, RacContinuous, RacContinuousParams};
use crate::control::{Decision, SampleInput, SteeringController};
use crate::vehicle::integrate::rk4_vehicle;
use crate::vehicle::{ActuatorOrder, AxleForceDemand, Preset, VehicleModel, VehicleState};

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
    /// The rise of R by which the braking chain may underpredict a
    /// full-braking peak, [`MODEL_ERROR_ALLOWANCE`] · ε.
    pub allowance: f64,
    /// U over the open-loop states alone (the first pass) \[1/s^r].
    pub open_loop_u: f64,
    /// The closed-loop passes, in order.
    pub iterations: Vec<DesignIteration>,
    /// The last pass lowered U by less than [`DESIGN_TOLERANCE`] and no
    /// design drive lifted a wheel with the U it drove with.
    pub converged: bool,
    /// States of the operating set.
    pub states: usize,
    /// States at which no constant U > 0 predicts the full-braking peak (even
    /// U → 0 predicts a lower one): the conservative constant bound of step 2
    /// does not exist there; U is the minimum over the other states.
    pub infeasible: usize,
    /// The state that set U.
    pub worst: Option<UBoundPoint>,
    /// Smallest instantaneous bound `−(b − a ξ1,max)` over the open-loop
    /// states (the eq. (8) bound without the rate limit) \[1/s^r].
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
    allowance: f64,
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
        let (pt, ev) = braking_point(model, &st, s, (v_kmh, amp), allowance);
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
    allowance: f64,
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
    let rise = peak - s * r - allowance;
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

/// The part of the boundary layer ε by which the braking chain may
/// underpredict a full-braking peak, as a fraction of ε. The chain
/// `ż = A z − U e_r` has no dead time, but the real braking has one: the
/// rate-limited actuator must first reverse, and a saturated front tyre
/// gives no force back until its slip falls below saturation; near ∂Ĝ with
/// a small z2 that lag alone raises R by a few thousandths, which no
/// constant U > 0 predicts. So a state of the operating set asks only that
/// the true peak stays within `allowance = MODEL_ERROR_ALLOWANCE · ε` of
/// Υ's prediction: braking from ∂Ĝ (predicted peak 1 − ε) then peaks below
/// 1 − ε/2, and the other half of the layer is left to the sampling and the
/// plant's errors.
pub const MODEL_ERROR_ALLOWANCE: f64 = 0.5;
/// Most closed-loop passes of the design.
pub const MAX_DESIGN_ITERATIONS: usize = 16;
/// The design stops when no state of a closed-loop pass lowers U by more
/// than this fraction.
pub const DESIGN_TOLERANCE: f64 = 0.01;

/// A driver pattern of the closed-loop operating set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ClosedLoopPattern {
    /// Full-rate switching between ±A, each side held for the parameter \[s].
    BangBang,
    /// A sine of amplitude A at the parameter \[Hz] (the command limited to
    /// the actuator's rate).
    Sine,
}

/// Driver patterns of the closed-loop operating set (pattern, parameter),
/// each driven at every speed of [`DESIGN_SPEEDS_KMH`] and every amplitude
/// of [`DESIGN_AMPLITUDES_DEG`] and the angle limit: the adversarial
/// driver class (bang-bang, reversals, sines through the roll resonance
/// up to 2 Hz), as a deterministic grid of its own, not the suite's seeds.
pub const CLOSED_LOOP_PATTERNS: [(ClosedLoopPattern, f64); 10] = [
    (ClosedLoopPattern::BangBang, 0.5),
    (ClosedLoopPattern::BangBang, 1.0),
    (ClosedLoopPattern::BangBang, 2.0),
    (ClosedLoopPattern::Sine, 0.3),
    (ClosedLoopPattern::Sine, 0.5),
    (ClosedLoopPattern::Sine, 0.7),
    (ClosedLoopPattern::Sine, 1.0),
    (ClosedLoopPattern::Sine, 1.3),
    (ClosedLoopPattern::Sine, 1.6),
    (ClosedLoopPattern::Sine, 2.0),
];
/// Length of a closed-loop design drive \[s].
pub const CLOSED_LOOP_DURATION_S: f64 = 5.0;
/// While the RAC holds the wheel in a closed-loop design drive, every this
/// many samples the state is added to the operating set (besides each state
/// at which it takes over).
pub const CLOSED_LOOP_STRIDE: usize = 20;

/// One closed-loop pass of the design.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DesignIteration {
    /// The U the RAC drove with \[1/s^r].
    pub u_bound: f64,
    /// Design drives in which the nominal truck lifted a wheel with it.
    pub lifts: usize,
    /// States the pass added to the operating set.
    pub states: usize,
    /// The smallest U(x) over them \[1/s^r] (∞: none needed braking).
    pub u_min: f64,
}

/// One drive of the closed-loop operating set: speed \[km/h], amplitude at
/// the road wheel \[rad], pattern, its parameter.
type ClosedLoopDrive = (f64, f64, ClosedLoopPattern, f64);

/// The driver's command of a closed-loop design drive at `t` (before the
/// actuator's rate limit).
fn pattern_target((_, amp, pattern, param): ClosedLoopDrive, rate: f64, t: f64) -> f64 {
    const T0: f64 = 0.2;
    if t < T0 {
        return 0.0;
    }
    match pattern {
        ClosedLoopPattern::BangBang => {
            let period = param + 2.0 * amp / rate;
            if (((t - T0) / period) as u64) % 2 == 0 {
                amp
            } else {
                -amp
            }
        }
        ClosedLoopPattern::Sine => amp * (2.0 * std::f64::consts::PI * param * (t - T0)).sin(),
    }
}

/// Runs one closed-loop design drive: the RAC with braking bound `u`
/// against the pattern of `drive` on the nominal model; each state at
/// which the RAC takes the wheel, and every [`CLOSED_LOOP_STRIDE`]-th while
/// it holds it, is added to `points`. Returns the chassis evaluations
/// spent and whether a wheel lifted.
fn closed_loop_points(
    model: &VehicleModel,
    epsilon: f64,
    u: f64,
    drive: ClosedLoopDrive,
    points: &mut Vec<UBoundPoint>,
) -> (u64, bool) {
    let dt = 1e-3;
    let rate = model.actuator().rate_max;
    let demand = AxleForceDemand::default();
    let allowance = MODEL_ERROR_ALLOWANCE * epsilon;
    let mut rac = RacContinuous::new(
        RacContinuousParams {
            epsilon,
            sample_period: dt,
            u_bound: Some(u),
        },
        model.clone(),
    );
    let mut st = VehicleState::new(0.0, 0.0, drive.0 / 3.6);
    let mut evaluations = 0u64;
    let mut cmd = 0.0f64;
    let mut held = 0usize;
    for k in 0..(CLOSED_LOOP_DURATION_S / dt) as usize {
        let t = k as f64 * dt;
        let target = pattern_target(drive, rate, t);
        cmd += (target - cmd).clamp(-rate * dt, rate * dt);
        let input = SampleInput {
            t,
            state: &st,
            delta_drv: cmd,
            demand,
            load: None,
        };
        let delta = match rac.sample(&input) {
            Decision::Driver => {
                held = 0;
                cmd
            }
            Decision::Override(x) => {
                if held % CLOSED_LOOP_STRIDE == 0 {
                    if let Some(last) = rac.last_sample() {
                        let (pt, ev) =
                            braking_point(model, &st, last.side, (drive.0, drive.1), allowance);
                        evaluations += ev;
                        points.extend(pt);
                    }
                }
                held += 1;
                x
            }
        };
        rk4_vehicle(model, &mut st, dt, demand, |_| delta);
        evaluations += 5;
        if r_of(model, &st).abs() >= 1.0 {
            return (evaluations + rac.evaluations(), true);
        }
    }
    (evaluations + rac.evaluations(), false)
}

/// Runs `drives` on the available cores (deterministic: each drive is
/// independent, the results are joined in order).
fn closed_loop_pass(
    model: &VehicleModel,
    epsilon: f64,
    u: f64,
    drives: &[ClosedLoopDrive],
) -> (Vec<UBoundPoint>, u64, usize) {
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, drives.len().max(1));
    let chunk = drives.len().div_ceil(workers).max(1);
    std::thread::scope(|sc| {
        let handles: Vec<_> = drives
            .chunks(chunk)
            .map(|part| {
                sc.spawn(move || {
                    let mut pts = Vec::new();
                    let (mut ev, mut lifts) = (0u64, 0usize);
                    for &drive in part {
                        let (e, l) = closed_loop_points(model, epsilon, u, drive, &mut pts);
                        ev += e;
                        lifts += usize::from(l);
                    }
                    (pts, ev, lifts)
                })
            })
            .collect();
        handles
            .into_iter()
            .fold((Vec::new(), 0, 0), |(mut pts, ev, lifts), h| {
                let (p, e, l) = h.join().expect("a design worker panicked");
                pts.extend(p);
                (pts, ev + e, lifts + l)
            })
    })
}

/// The point with the smallest U(x).
fn worst_of(points: &[UBoundPoint]) -> Option<UBoundPoint> {
    points
        .iter()
        .filter(|p| p.u_equivalent.is_some())
        .copied()
        .min_by(|a, b| a.u_equivalent.unwrap().total_cmp(&b.u_equivalent.unwrap()))
}

/// Design step 2: a constant braking bound U (`u ≥ −U`) that holds over
/// the operating set. The bound of eq. (8) with δ ∈ D alone ignores the
/// actuator's rate limit (0.6 rad/s), which dominates: ∂R/∂ξ1 · Γ δ is huge
/// for one millisecond and then the rate limit holds. So U is measured on the
/// nominal model *with* its limits: from each state of the operating set,
/// full braking (δ = −s ξ1,max held) is simulated to the peak of s R, and
/// U(x) is the constant bound whose Υ predicts that peak less the
/// allowance [`MODEL_ERROR_ALLOWANCE`] · ε. U = min over the set, leaving
/// out and counting the states where no constant U > 0 does
/// ([`UBoundDesign::infeasible`]).
///
/// The operating set is built in two passes:
/// 1. **open loop**: steps and ramps of [`DESIGN_AMPLITUDES_DEG`] and the
///    angle limit at [`DESIGN_SPEEDS_KMH`], plain and with reversals,
///    through the rate-limited actuator, taken as s R first crosses
///    [`DESIGN_LEVELS`] × (1 − ε); this gives U₀;
/// 2. **closed loop**: the RAC with the current U drives every
///    [`CLOSED_LOOP_PATTERNS`] pattern at those speeds and amplitudes; the
///    states at which it takes and holds the wheel (where the bound is
///    relied on, after hand-backs too) join the set and give the next U;
///    repeated until no state lowers U by more than [`DESIGN_TOLERANCE`]
///    ([`UBoundDesign::converged`]) or [`MAX_DESIGN_ITERATIONS`] passes.
pub fn design_u_bound(model: &VehicleModel, epsilon: f64) -> UBoundDesign {
    let order = model.actuator_order().number();
    let p = model.params();
    let amax = model.actuator().angle_max;
    let allowance = MODEL_ERROR_ALLOWANCE * epsilon;
    let amplitudes: Vec<f64> = DESIGN_AMPLITUDES_DEG
        .iter()
        .map(|a| (a.to_radians() / p.steering_ratio).min(amax))
        .chain([amax])
        .collect();
    let mut evaluations = 0u64;
    let mut points: Vec<UBoundPoint> = Vec::new();
    for &v_kmh in &DESIGN_SPEEDS_KMH {
        for &amp in &amplitudes {
            for &t_rev in &DESIGN_REVERSALS_S {
                for &rate in &DESIGN_RAMP_RATES {
                    evaluations += operating_points(
                        model,
                        epsilon,
                        (v_kmh, amp, t_rev, rate),
                        allowance,
                        &mut points,
                    );
                }
            }
        }
    }
    let instantaneous_min = points
        .iter()
        .map(|p| p.u_instantaneous)
        .fold(f64::INFINITY, f64::min);
    let mut worst = worst_of(&points);
    // The set itself is not kept: only its size and its infeasible states.
    let infeasible_of =
        |pts: &[UBoundPoint]| pts.iter().filter(|p| p.u_equivalent.is_none()).count();
    let (mut states, mut infeasible) = (points.len(), infeasible_of(&points));
    let open_loop_u = worst.and_then(|w| w.u_equivalent).unwrap_or(f64::INFINITY);
    let mut u_bound = open_loop_u;
    let drives: Vec<ClosedLoopDrive> = DESIGN_SPEEDS_KMH
        .iter()
        .flat_map(|&v| amplitudes.iter().map(move |&a| (v, a)))
        .flat_map(|(v, a)| {
            CLOSED_LOOP_PATTERNS
                .iter()
                .map(move |&(pt, par)| (v, a, pt, par))
        })
        .collect();
    let mut iterations = Vec::new();
    let mut converged = false;
    while u_bound.is_finite() && iterations.len() < MAX_DESIGN_ITERATIONS {
        let (pts, ev, lifts) = closed_loop_pass(model, epsilon, u_bound, &drives);
        evaluations += ev;
        let w = worst_of(&pts);
        let u_min = w.and_then(|w| w.u_equivalent).unwrap_or(f64::INFINITY);
        iterations.push(DesignIteration {
            u_bound,
            lifts,
            states: pts.len(),
            u_min,
        });
        states += pts.len();
        infeasible += infeasible_of(&pts);
        if u_min >= (1.0 - DESIGN_TOLERANCE) * u_bound {
            converged = lifts == 0;
            break;
        }
        u_bound = u_min;
        worst = w;
    }
    UBoundDesign {
        order,
        epsilon,
        u_bound,
        allowance,
        open_loop_u,
        iterations,
        converged,
        states,
        infeasible,
        worst,
        instantaneous_min,
        evaluations,
    }
}

/// U of [`design_u_bound`] for the presets at the default ε = 0.1, so that
/// building their controller costs nothing (the design takes seconds);
/// `designed_table_is_the_design` (tests/rac_continuous.rs) recomputes every
/// entry. Regenerate with `rollsim design --controller rac-continuous`.
pub const DESIGNED_U: [(Preset, ActuatorOrder, f64, f64); 4] = [
    (Preset::Truck, ActuatorOrder::Second, 0.1, 6.20916320694012),
    (Preset::Truck, ActuatorOrder::Third, 0.1, 5.687062390492167),
    (
        Preset::TruckHighCg,
        ActuatorOrder::Second,
        0.1,
        2.198756977831121,
    ),
    (
        Preset::TruckHighCg,
        ActuatorOrder::Third,
        0.1,
        19.9396942868027,
    ),
];

/// Whether [`cached_u_bound`] has U for this vehicle and ε without running
/// the design (a preset in [`DESIGNED_U`], or designed before in this process).
pub fn u_bound_is_ready(model: &VehicleModel, epsilon: f64) -> bool {
    tabled_u(model, epsilon).is_some()
        || cache()
            .lock()
            .map(|c| c.iter().any(|(k, _)| *k == cache_key(model, epsilon)))
            .unwrap_or(false)
}

fn tabled_u(model: &VehicleModel, epsilon: f64) -> Option<f64> {
    DESIGNED_U
        .iter()
        .find(|(preset, order, eps, _)| {
            *order == model.actuator_order()
                && eps.to_bits() == epsilon.to_bits()
                && preset.params() == *model.params()
        })
        .map(|e| e.3)
}

fn cache() -> &'static Mutex<Vec<(String, f64)>> {
    static CACHE: OnceLock<Mutex<Vec<(String, f64)>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(Vec::new()))
}

fn cache_key(model: &VehicleModel, epsilon: f64) -> String {
    format!(
        "{:?}|{:?}|{}",
        model.params(),
        model.actuator_order(),
        epsilon.to_bits()
    )
}

/// [`design_u_bound`]'s U: from [`DESIGNED_U`] for a preset, else designed
/// once per (parameters, order, ε) in this process (the design is
/// deterministic; suites build many controllers, and the lock makes
/// concurrent builders wait for one design instead of each running it).
pub fn cached_u_bound(model: &VehicleModel, epsilon: f64) -> f64 {
    if let Some(u) = tabled_u(model, epsilon) {
        return u;
    }
    let key = cache_key(model, epsilon);
    let mut cache = cache()
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, u)) = cache.iter().find(|(k, _)| *k == key) {
        return *u;
    }
    let u = design_u_bound(model, epsilon).u_bound;
    cache.push((key, u));
    u
}
