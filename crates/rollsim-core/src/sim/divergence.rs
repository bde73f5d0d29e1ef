//! No silent wrong result from the integrator: the state is checked after
//! every step against finite, physically possible bounds
//! ([`check_state`]), and a parameter set whose fastest modes make the
//! explicit RK4 step unstable is rejected before the run
//! ([`check_step_stability`]).
//!
//! RK4 multiplies a mode e^{λt} by R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 per
//! step, z = λ·dt; it is stable where |R(z)| ≤ 1: on the real axis for
//! −2.785 ≤ z ≤ 0, on the imaginary axis for |z| ≤ 2√2 ≈ 2.83. The modes
//! checked are the ones whose eigenvalues are known in closed form:
//!
//! - the roll mode of eq. (3) (docs/model.md §6) with the lateral acceleration
//!   free, as the run loop solves (1) and (3) together: inertia
//!   J = J_x + m2 h² m1/m, stiffness c_φ − m2 g h, damping d_φ,
//!   λ = (−d_φ ± sqrt(d_φ² − 4 J (c_φ − m2 g h))) / (2J). (With the chassis
//!   held, §6's J_x + m2 h², the mode is slower; the free form is the one
//!   that limits the step.)
//! - the steering actuator (§3): ω_n = 2π·actuator_fn_hz with ζ, and the
//!   first-order part −2π·actuator_fa_hz.

use serde::Serialize;

use crate::numfmt::{Short, Sig};
use crate::vehicle::{idx, VehicleParams, VehicleState, G};

/// Largest |v| a run may reach \[m/s] (540 km/h: far beyond any truck; the
/// initial speed is at most 200 km/h).
pub const MAX_SPEED: f64 = 150.0;
/// Largest |φ| \[rad]: the load lying on its side relative to the chassis.
pub const MAX_ROLL: f64 = std::f64::consts::FRAC_PI_2;
/// Largest |φ̇| \[rad/s].
pub const MAX_ROLL_RATE: f64 = 100.0;
/// Largest |r| \[rad/s] (8 turns a second).
pub const MAX_YAW_RATE: f64 = 50.0;
/// Largest |β| \[rad].
pub const MAX_SIDE_SLIP: f64 = std::f64::consts::PI;
/// Largest tip angle |θ| \[rad] (the run ends at rollover long before).
pub const MAX_TIP: f64 = std::f64::consts::PI;
/// Largest |θ̇| \[rad/s].
pub const MAX_TIP_RATE: f64 = 100.0;
/// RK4's stability limit on the negative real axis, |λ·dt| ≤ 2.785.
pub const RK4_REAL_LIMIT: f64 = 2.785;

/// The state at a divergence, in the units of the telemetry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct DivergedState {
    /// x \[m].
    pub x: f64,
    /// y \[m].
    pub y: f64,
    /// v \[m/s].
    pub v: f64,
    /// β \[rad].
    pub beta: f64,
    /// r \[rad/s].
    pub r: f64,
    /// φ \[rad].
    pub phi: f64,
    /// φ̇ \[rad/s].
    pub phi_dot: f64,
}

/// A run stopped because its state left the possible bounds.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Divergence {
    /// The step after which the state was out of bounds.
    pub step: u64,
    /// Time at the end of that step \[s].
    pub t: f64,
    /// The first quantity out of bounds (`v`, `phi`, ..., or `state` for NaN/∞).
    pub quantity: std::borrow::Cow<'static, str>,
    /// Its value.
    pub value: f64,
    /// Its bound (∞ for a non-finite value).
    pub bound: f64,
    /// The state then.
    pub state: DivergedState,
    /// The physics step \[s].
    pub dt: f64,
    /// The largest RK4-stable step of the modes checked at load time \[s].
    pub stable_dt: f64,
    /// The mode that sets `stable_dt`.
    pub stiffest_mode: std::borrow::Cow<'static, str>,
    /// The whole message (what is printed and stored in `summary.json`).
    pub message: String,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Checks the state after a step: every component finite and v, β, r, φ,
/// φ̇, θ, θ̇ within the `MAX_*` bounds of this module. `None` when it is fine.
pub fn check_state(
    state: &VehicleState,
    step: u64,
    t: f64,
    dt: f64,
    params: &VehicleParams,
) -> Option<Divergence> {
    let x = &state.x;
    let bounds = [
        ("v", idx::V, MAX_SPEED, "m/s"),
        ("beta", idx::BETA, MAX_SIDE_SLIP, "rad"),
        ("r", idx::R, MAX_YAW_RATE, "rad/s"),
        ("phi", idx::PHI, MAX_ROLL, "rad"),
        ("phi_dot", idx::PHI_DOT, MAX_ROLL_RATE, "rad/s"),
        ("theta", idx::THETA, MAX_TIP, "rad"),
        ("theta_dot", idx::THETA_DOT, MAX_TIP_RATE, "rad/s"),
    ];
    let all_finite = x.iter().all(|v| v.is_finite());
    let (quantity, value, bound, unit) = if !all_finite {
        let i = x.iter().position(|v| !v.is_finite()).unwrap_or(0);
        ("state", x[i], f64::INFINITY, "")
    } else {
        let hit = bounds.iter().find(|(_, i, b, _)| x[*i].abs() > *b)?;
        (hit.0, x[hit.1], hit.2, hit.3)
    };
    let (stable_dt, mode) = largest_stable_dt(params);
    let s = DivergedState {
        x: x[idx::X],
        y: x[idx::Y],
        v: x[idx::V],
        beta: x[idx::BETA],
        r: x[idx::R],
        phi: x[idx::PHI],
        phi_dot: x[idx::PHI_DOT],
    };
    let what = if quantity == "state" {
        "the state is no longer finite (NaN or ∞)".to_string()
    } else {
        format!(
            "|{quantity}| = {} {unit} is beyond the bound {} {unit}",
            Sig(value.abs()),
            Sig(bound)
        )
    };
    let cause = if stable_dt < dt {
        format!(
            "the step dt = {} s is larger than the {mode} allows for RK4 (dt ≤ {} s): use a smaller dt",
            Short(dt),
            Sig(stable_dt)
        )
    } else {
        format!(
            "a stiff mode for the RK4 step dt = {} s: the {mode} allows dt ≤ {} s, but tyre and coupled modes (large cornering or slip stiffness, low speed) can need less; try dt = {} s, or check the parameters",
            Short(dt),
            Sig(stable_dt),
            Sig(dt / 10.0)
        )
    };
    let message = format!(
        "the simulation diverged at step {step} (t = {} s): {what} (x = {} m, y = {} m, v = {} m/s, β = {} rad, r = {} rad/s, φ = {} rad, φ̇ = {} rad/s). Likely cause: {cause}",
        Sig(t),
        Sig(s.x),
        Sig(s.y),
        Sig(s.v),
        Sig(s.beta),
        Sig(s.r),
        Sig(s.phi),
        Sig(s.phi_dot),
    );
    Some(Divergence {
        step,
        t,
        quantity: quantity.into(),
        value,
        bound,
        state: s,
        dt,
        stable_dt,
        stiffest_mode: mode.into(),
        message,
    })
}

/// Checks the estimator's estimate handed to a controller sample: every
/// chassis state and the load (with its σ) finite. `None` when it is.
/// A filter that diverges (sensors far worse than it was told, a fading
/// memory that inflates its covariance without end) must end the run as
/// diverged, not reach the RAC as NaN.
pub fn check_estimate(
    e: &crate::estimate::StateEstimate,
    step: u64,
    t: f64,
    dt: f64,
    params: &VehicleParams,
) -> Option<Divergence> {
    let c = &e.chassis;
    let l = &e.load;
    let values = [
        ("v", c.v),
        ("beta", c.beta),
        ("r", c.r),
        ("phi", c.phi),
        ("phi_dot", c.phi_dot),
        ("m2", l.m2),
        ("h", l.h),
        ("sigma_m2", l.sigma_m2),
        ("sigma_h", l.sigma_h),
    ];
    let (name, value) = *values.iter().find(|(_, v)| !v.is_finite())?;
    let (stable_dt, mode) = largest_stable_dt(params);
    let message = format!(
        "the estimator diverged at step {step} (t = {} s): its estimate of {name} is no longer finite ({value}), so no controller can use it. Likely cause: sensors worse than the [estimator] settings assume (noise, offsets), or a fade_rate that keeps inflating the covariance; the plant itself was still within bounds",
        Sig(t)
    );
    Some(Divergence {
        step,
        t,
        quantity: format!("estimate.{name}").into(),
        value,
        bound: f64::INFINITY,
        state: DivergedState {
            x: f64::NAN,
            y: f64::NAN,
            v: c.v,
            beta: c.beta,
            r: c.r,
            phi: c.phi,
            phi_dot: c.phi_dot,
        },
        dt,
        stable_dt,
        stiffest_mode: mode.into(),
        message,
    })
}

/// A mode of the vehicle with a closed-form eigenvalue.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// Name for messages (`roll mode`, ...).
    pub name: &'static str,
    /// Eigenvalue λ = re + i·im \[1/s] (the one with im ≥ 0 of a pair).
    pub re: f64,
    /// Imaginary part \[1/s].
    pub im: f64,
    /// The parameters it depends on (a scenario names the one it set).
    pub involves: &'static [&'static str],
}

/// The eigenvalues of the modes listed in the module docs (roll mode, actuator).
pub fn modes(p: &VehicleParams) -> Vec<Mode> {
    let mut out = Vec::new();
    // Roll mode, lateral acceleration free (docs/model.md §6 with the reduced inertia).
    let j = p.j_x + p.m2 * p.h * p.h * p.m1 / p.mass();
    let k = p.c_phi - p.m2 * G * p.h;
    let roll: &'static [&'static str] = &["c_phi", "d_phi", "j_x", "m2", "h", "m1"];
    for (re, im) in quadratic_roots(j, p.d_phi, k) {
        out.push(Mode {
            name: "roll mode",
            re,
            im,
            involves: roll,
        });
    }
    // Actuator: second-order part s² + 2ζω s + ω² and first-order part.
    let w = 2.0 * std::f64::consts::PI * p.actuator_fn_hz;
    for (re, im) in quadratic_roots(1.0, 2.0 * p.actuator_zeta * w, w * w) {
        out.push(Mode {
            name: "steering actuator's second-order mode",
            re,
            im,
            involves: &["actuator_fn_hz", "actuator_zeta"],
        });
    }
    out.push(Mode {
        name: "steering actuator's first-order mode",
        re: -2.0 * std::f64::consts::PI * p.actuator_fa_hz,
        im: 0.0,
        involves: &["actuator_fa_hz"],
    });
    out
}

/// Roots of a s² + b s + c (a > 0) as (re, im ≥ 0), both of them.
fn quadratic_roots(a: f64, b: f64, c: f64) -> [(f64, f64); 2] {
    let disc = b * b - 4.0 * a * c;
    if disc >= 0.0 {
        let sq = disc.sqrt();
        // Numerically stable form: q = −(b + sqrt(disc))/2, roots q/a and c/q.
        let q = -0.5 * (b + sq);
        let r1 = q / a;
        let r2 = if q != 0.0 { c / q } else { 0.0 };
        [(r1, 0.0), (r2, 0.0)]
    } else {
        let re = -b / (2.0 * a);
        let im = (-disc).sqrt() / (2.0 * a);
        [(re, im), (re, im)]
    }
}

/// |R(z)| of RK4 at z = re + i·im.
pub fn rk4_amplification(re: f64, im: f64) -> f64 {
    // Horner: R = 1 + z(1 + z/2 (1 + z/3 (1 + z/4))).
    let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let z = (re, im);
    let mut acc = (1.0, 0.0);
    for k in [4.0, 3.0, 2.0, 1.0] {
        let t = mul((z.0 / k, z.1 / k), acc);
        acc = (1.0 + t.0, t.1);
    }
    acc.0.hypot(acc.1)
}

/// The largest step for which RK4 is stable on `mode`: the first s with
/// |R(s λ)| > 1 along the ray, to 1e-6 relative (∞ for λ = 0, 0 for a non-finite λ).
pub fn mode_stable_dt(mode: &Mode) -> f64 {
    let mag = mode.re.hypot(mode.im);
    if !mag.is_finite() {
        return 0.0;
    }
    if mag == 0.0 {
        return f64::INFINITY;
    }
    let stable = |s: f64| rk4_amplification(s * mode.re, s * mode.im) <= 1.0 + 1e-12;
    // The stability region lies within |z| < 3: scan to it, then bisect.
    let hi = 3.2 / mag;
    let n = 400;
    let mut lo = 0.0;
    let mut up = hi;
    for i in 1..=n {
        let s = hi * i as f64 / n as f64;
        if !stable(s) {
            up = s;
            break;
        }
        lo = s;
    }
    if lo == up {
        return lo;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + up);
        if stable(mid) {
            lo = mid;
        } else {
            up = mid;
        }
    }
    lo
}

/// The largest RK4-stable step over [`modes`] \[s] and the mode that sets it.
pub fn largest_stable_dt(p: &VehicleParams) -> (f64, &'static str) {
    modes(p)
        .iter()
        .map(|m| (mode_stable_dt(m), m.name))
        .fold(
            (f64::INFINITY, "no mode"),
            |a, b| if b.0 < a.0 { b } else { a },
        )
}

/// A step that RK4 cannot integrate stably.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "the {mode} (λ = {} {} {}i 1/s) makes RK4 unstable at dt = {} s: it needs dt ≤ {} s (|R(λ·dt)| ≤ 1; on the real axis |λ·dt| ≤ 2.785){}",
    Sig(*.re), if *.im < 0.0 { "-" } else { "+" }, Sig(.im.abs()), Short(*.dt), Sig(*.max_dt), .note
)]
pub struct StiffnessError {
    /// The mode.
    pub mode: &'static str,
    /// Real part of its eigenvalue \[1/s].
    pub re: f64,
    /// Imaginary part \[1/s].
    pub im: f64,
    /// The step asked for \[s].
    pub dt: f64,
    /// The largest stable step \[s].
    pub max_dt: f64,
    /// The parameters the mode depends on.
    pub involves: &'static [&'static str],
    /// Extra advice (e.g. when no allowed step is small enough).
    pub note: String,
}

/// Rejects `dt` if any of [`modes`] is RK4-unstable at it; `min_dt` is the
/// smallest step the caller allows (to say when no allowed step would do).
pub fn check_step_stability(p: &VehicleParams, dt: f64, min_dt: f64) -> Result<(), StiffnessError> {
    for m in modes(p) {
        let max_dt = mode_stable_dt(&m);
        if dt > max_dt {
            let note = if max_dt < min_dt {
                format!(
                    ", below the smallest allowed step {} s: this parameter set cannot be simulated",
                    Short(min_dt)
                )
            } else {
                String::new()
            };
            return Err(StiffnessError {
                mode: m.name,
                re: m.re,
                im: m.im,
                dt,
                max_dt,
                involves: m.involves,
                note,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_finite_estimate_is_a_divergence_naming_its_field() {
        use crate::estimate::{LoadEstimate, StateEstimate};
        use crate::vehicle::{ChassisState, Preset};
        let params = Preset::Truck.params();
        let mut e = StateEstimate {
            t: 1.0,
            chassis: ChassisState {
                v: 20.0,
                beta: 0.0,
                r: 0.0,
                phi: 0.01,
                phi_dot: 0.0,
            },
            load: LoadEstimate {
                m2: params.m2,
                h: params.h,
                sigma_m2: 10.0,
                sigma_h: 0.01,
                consistent: true,
            },
        };
        assert!(check_estimate(&e, 500, 1.0, 2e-3, &params).is_none());
        e.chassis.phi = f64::NAN;
        let d = check_estimate(&e, 500, 1.0, 2e-3, &params).expect("diverged");
        assert_eq!(d.quantity, "estimate.phi");
        assert!(
            d.message.contains("the estimator diverged at step 500"),
            "{}",
            d.message
        );
        e.chassis.phi = 0.0;
        e.load.sigma_h = f64::INFINITY;
        let d = check_estimate(&e, 500, 1.0, 2e-3, &params).expect("diverged");
        assert_eq!(d.quantity, "estimate.sigma_h");
    }

    #[test]
    fn rk4_region_matches_the_known_limits() {
        assert!(rk4_amplification(-2.78, 0.0) <= 1.0);
        assert!(rk4_amplification(-2.79, 0.0) > 1.0);
        assert!(rk4_amplification(0.0, 2.82) <= 1.0);
        assert!(rk4_amplification(0.0, 2.84) > 1.0);
        let real = Mode {
            name: "m",
            re: -1000.0,
            im: 0.0,
            involves: &[],
        };
        assert!((mode_stable_dt(&real) * 1000.0 - RK4_REAL_LIMIT).abs() < 1e-3);
    }

    #[test]
    fn the_presets_are_stable_far_below_their_step() {
        let p = VehicleParams::truck();
        let (dt, _) = largest_stable_dt(&p);
        assert!(dt > 0.01, "{dt}");
        check_step_stability(&p, 0.01, 1e-5).unwrap();
    }

    #[test]
    fn a_stiff_roll_spring_needs_a_small_step() {
        let mut p = VehicleParams::truck();
        p.c_phi = 1e12;
        let e = check_step_stability(&p, 1e-3, 1e-5).unwrap_err();
        assert_eq!(e.mode, "roll mode");
        // ω = sqrt(k/J): RK4 needs ω dt ≤ 2√2 on the imaginary axis.
        let j = p.j_x + p.m2 * p.h * p.h * p.m1 / p.mass();
        let w = ((p.c_phi - p.m2 * G * p.h) / j).sqrt();
        assert!(
            (e.max_dt * w - 8f64.sqrt()).abs() < 0.05,
            "{}",
            e.max_dt * w
        );
        check_step_stability(&p, 1e-4, 1e-5).unwrap();
    }
}
