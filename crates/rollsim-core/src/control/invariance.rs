//! The invariance angle δ^inv of the paper's calculation unit (eq. 13): the
//! road-wheel angle that puts the chassis exactly on a boundary
//! `R(q_x, δ) = target`, shared by every RAC (the discrete RAC's override,
//! and every controller's decision while the truck tips,
//! [`super::off_four_wheel_decision`]).
//!
//! δ^inv is a scalar root in δ, found by Brent's method on a bracket that
//! starts at δ^drv and extends towards the angle that unloads the front tyres
//! (front slip angle zero), then to the angle limit; where no root exists (the
//! roll state alone holds |R| above the target) the admissible angle that
//! minimises |R| is taken (grid plus golden-section refinement).

use crate::numerics::{brent, golden_min, BrentTolerance};
use crate::vehicle::chassis::front_unload_angle;
use crate::vehicle::{AxleForceDemand, ChassisState, VehicleModel};

/// Stop the root finder once |R(δ) − target| is at most this.
pub const ROOT_TOL_R: f64 = 1e-9;
/// Stop the root finder once the bracket is at most this wide \[rad].
pub const ROOT_TOL_ANGLE: f64 = 1e-10;
/// Brent's stopping rule of the calculation unit.
const BRENT_TOL: BrentTolerance = BrentTolerance {
    f: ROOT_TOL_R,
    x: ROOT_TOL_ANGLE,
};
/// Grid points of the search used where no root is found on the first brackets.
pub const SEARCH_GRID: usize = 65;

/// Result of the calculation unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvarianceAngle {
    /// The commanded road-wheel angle δ^inv \[rad], within ±ξ1,max.
    pub angle: f64,
    /// `true`: `R(q, angle)` equals the target to [`ROOT_TOL_R`] (or the
    /// bracket shrank below [`ROOT_TOL_ANGLE`]). `false`: no root exists on
    /// the admissible set and `angle` minimises |R| there.
    pub root_found: bool,
    /// `R(q, angle)`.
    pub r: f64,
    /// Evaluations of R that it took.
    pub evaluations: u32,
}

/// The invariance angle of eq. (13): the road-wheel angle δ with
/// `R(q, δ) = target_r` for the chassis state `q` and axle force demand
/// `demand`, searched from `delta_drv` (the driver's angle) towards the
/// angle that unloads the front tyres and on to the angle limit. Where no
/// admissible root exists, the admissible angle that minimises |R|.
pub fn invariance_angle(
    model: &VehicleModel,
    q: &ChassisState,
    demand: AxleForceDemand,
    target_r: f64,
    delta_drv: f64,
) -> InvarianceAngle {
    let amax = model.actuator().angle_max;
    let mut evals = 0u32;
    let mut f = |d: f64| {
        evals += 1;
        model.rollover_coefficient_with(q, d, demand) - target_r
    };
    let d0 = delta_drv.clamp(-amax, amax);
    let f0 = f(d0);
    if f0.abs() <= ROOT_TOL_R {
        return InvarianceAngle {
            angle: d0,
            root_found: true,
            r: f0 + target_r,
            evaluations: evals,
        };
    }
    // R grows with the wheel angle (more left steer, more left-turn load):
    // lower R by steering right, raise it by steering left.
    let dir = if f0 > 0.0 { -1.0 } else { 1.0 };
    let unload = front_unload_angle(q, model.params().l_f).clamp(-amax, amax);
    let mut ends = [f64::NAN; 2];
    if (unload - d0) * dir > 1e-12 {
        ends[0] = unload;
    }
    ends[1] = dir * amax;
    let (mut a, mut fa) = (d0, f0);
    for &e in ends.iter().filter(|e| e.is_finite()) {
        if (e - a).abs() < 1e-15 {
            continue;
        }
        let fe = f(e);
        if fe.abs() <= ROOT_TOL_R {
            return InvarianceAngle {
                angle: e,
                root_found: true,
                r: fe + target_r,
                evaluations: evals,
            };
        }
        if fe * fa < 0.0 {
            let root = brent(&mut f, a, e, fa, fe, BRENT_TOL);
            return InvarianceAngle {
                angle: root.0,
                root_found: true,
                r: root.1 + target_r,
                evaluations: evals,
            };
        }
        a = e;
        fa = fe;
    }
    // No sign change in the unloading direction. R is not monotone in every
    // state (longitudinal slip, saturation): scan the whole admissible set for a
    // sign change nearest the driver's angle before giving up on a root.
    let n = SEARCH_GRID;
    let grid: Vec<f64> = (0..n)
        .map(|i| -amax + 2.0 * amax * i as f64 / (n - 1) as f64)
        .collect();
    let vals: Vec<f64> = grid.iter().map(|&d| f(d)).collect();
    let mut best_bracket: Option<(usize, f64)> = None;
    for i in 0..n - 1 {
        if vals[i] == 0.0 || vals[i] * vals[i + 1] < 0.0 {
            let mid = 0.5 * (grid[i] + grid[i + 1]);
            let dist = (mid - d0).abs();
            if best_bracket.is_none_or(|(_, d)| dist < d) {
                best_bracket = Some((i, dist));
            }
        }
    }
    if let Some((i, _)) = best_bracket {
        if vals[i] == 0.0 {
            return InvarianceAngle {
                angle: grid[i],
                root_found: true,
                r: target_r,
                evaluations: evals,
            };
        }
        let root = brent(
            &mut f,
            grid[i],
            grid[i + 1],
            vals[i],
            vals[i + 1],
            BRENT_TOL,
        );
        return InvarianceAngle {
            angle: root.0,
            root_found: true,
            r: root.1 + target_r,
            evaluations: evals,
        };
    }
    // No root: minimise |R| = |f + target| over the admissible set.
    let abs_r = |v: f64| (v + target_r).abs();
    let (mut ib, mut best) = (0usize, f64::INFINITY);
    for (i, &v) in vals.iter().enumerate() {
        if abs_r(v) < best {
            best = abs_r(v);
            ib = i;
        }
    }
    let lo = grid[ib.saturating_sub(1)];
    let hi = grid[(ib + 1).min(n - 1)];
    let (mut angle, mut r_best) = (grid[ib], vals[ib] + target_r);
    let (x, fx) = golden_min(|d| abs_r(f(d)), lo, hi, 1e-10);
    if fx < r_best.abs() {
        angle = x;
        r_best = model.rollover_coefficient_with(q, x, demand);
    }
    InvarianceAngle {
        angle,
        root_found: false,
        r: r_best,
        evaluations: evals + 1,
    }
}
