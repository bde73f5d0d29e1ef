//! Chassis equations of the extended one-track model with roll mass
//! (docs/model.md §1, paper §5 / Fig. 3) and the rollover coefficient (§1.1, eq. 3).

use super::longitudinal::Longitudinal;
use super::params::{VehicleParams, G};
use super::tyre::HsriTyre;
use crate::numerics::NearTrig;

/// Speed below which slip angles and β̇ use this floor in their denominators \[m/s].
pub const LOW_SPEED_GUARD: f64 = 1.0;

/// The chassis state q_x of the paper that the rollover coefficient depends on
/// (position and heading do not enter R).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChassisState {
    /// Speed over ground v \[m/s].
    pub v: f64,
    /// Side-slip angle β \[rad].
    pub beta: f64,
    /// Yaw rate r \[rad/s].
    pub r: f64,
    /// Roll angle φ \[rad].
    pub phi: f64,
    /// Roll rate φ̇ \[rad/s].
    pub phi_dot: f64,
}

impl ChassisState {
    /// The state from the first five entries of `x`, in the order
    /// (v, β, r, φ, φ̇) of the fields (a design point, a smooth-model state).
    pub fn from_slice(x: &[f64]) -> Self {
        Self {
            v: x[0],
            beta: x[1],
            r: x[2],
            phi: x[3],
            phi_dot: x[4],
        }
    }
}

/// Longitudinal force demand per axle \[N] (positive drives, negative brakes),
/// turned into wheel slip for the HSRI tyres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxleForceDemand {
    /// Front axle \[N].
    pub front: f64,
    /// Rear axle \[N].
    pub rear: f64,
}

/// Everything one evaluation of the four-wheel chassis equations yields.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChassisEval {
    /// Lateral acceleration of the chassis a_y = v̇_y + r v_x \[m/s²].
    pub a_y: f64,
    /// Longitudinal acceleration a_x = v̇_x − r v_y \[m/s²].
    pub a_x: f64,
    /// Roll acceleration φ̈ \[rad/s²].
    pub phi_ddot: f64,
    /// Yaw acceleration ṙ \[rad/s²].
    pub r_dot: f64,
    /// Speed derivative v̇ \[m/s²].
    pub v_dot: f64,
    /// Side-slip derivative β̇ \[rad/s].
    pub beta_dot: f64,
    /// Rollover coefficient R (eq. 3 via §1.1), not clamped: |R| > 1 means a lift.
    pub rollover_coefficient: f64,
    /// Lateral force of the front axle in body axes F_Yf \[N].
    pub fy_front: f64,
    /// Lateral force of the rear axle F_yr \[N].
    pub fy_rear: f64,
    /// Longitudinal force in body axes, total \[N].
    pub fx_total: f64,
    /// Front / rear axle vertical loads \[N].
    pub fz_axles: [f64; 2],
    /// Residual |R_out − R_in| of the load ↔ force fixed point when it stopped.
    pub fixed_point_residual: f64,
    /// R − R_kin of this evaluation (R_kin: R of a_y = v r, φ̈ = 0; `None`
    /// in the tip phase): where a next evaluation along the same trajectory
    /// starts its Newton iteration ([`ChassisSeed`]; the offset alone keeps
    /// this struct small enough to be copied without a `memcpy` call).
    pub(crate) r_offset: Option<f64>,
}

/// What successive chassis evaluations along one trajectory (the RK4 stages
/// of its steps) carry from one to the next ([`Chassis::evaluate_seeded`]):
/// β, ξ1 and φ of an earlier evaluation with their sines and cosines (the
/// later ones follow by angle addition, [`NearTrig`]) and the last
/// evaluation's offset of R from its kinematic first guess (the next one
/// starts its Newton iteration there: R moves little from stage to stage).
/// A fresh seed ([`ChassisSeed::default`]) makes [`Chassis::evaluate_seeded`]
/// exactly [`Chassis::evaluate`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChassisSeed {
    /// β, ξ1, φ of the first evaluation with their sines and cosines.
    pub(crate) trig: Option<[NearTrig; 3]>,
    /// R − R_kin of the last four-wheel evaluation (R_kin: R of a_y = v r, φ̈ = 0).
    pub(crate) r_offset: Option<f64>,
}

/// Lateral and vertical acceleration of the load m2 relative to the chassis
/// frame (docs/model.md §1.1) for roll angle `phi`, roll rate `phi_dot`, chassis
/// lateral acceleration `a_y` and roll acceleration `phi_ddot`:
/// `(a_y2, a_z2) = (a_y − h (φ̈ cos φ − φ̇² sin φ), −h (φ̈ sin φ + φ̇² cos φ))`.
#[inline]
pub fn load_accelerations(
    p: &VehicleParams,
    phi: f64,
    phi_dot: f64,
    a_y: f64,
    phi_ddot: f64,
) -> (f64, f64) {
    load_accelerations_trig(p, phi.sin_cos(), phi_dot, a_y, phi_ddot)
}

/// [`load_accelerations`] with `(sin φ, cos φ)` given (computed once per
/// chassis evaluation, not once per step of the load ↔ force loop).
#[inline]
fn load_accelerations_trig(
    p: &VehicleParams,
    (s, c): (f64, f64),
    phi_dot: f64,
    a_y: f64,
    phi_ddot: f64,
) -> (f64, f64) {
    let a_y2 = a_y - p.h * (phi_ddot * c - phi_dot * phi_dot * s);
    let a_z2 = -p.h * (phi_ddot * s + phi_dot * phi_dot * c);
    (a_y2, a_z2)
}

/// The rollover coefficient's moment balance (docs/model.md §1.1):
/// `R = 2 (m1 z1 a_y + m2 h_R a_y2 + M_s + M_d) / (T ((m1 + m2) g + m2 a_z2))`
/// with the load mass `m2`, the suspension's spring moment `spring` (c_φ φ)
/// and damper moment `damper` (d_φ φ̇) given separately, so that callers can
/// vary them ([`crate::control::prediction::robust_rollover`]); the other
/// parameters are taken from `p`. `a_y2`, `a_z2` from [`load_accelerations`].
#[inline]
pub fn rollover_balance(
    p: &VehicleParams,
    m2: f64,
    spring: f64,
    damper: f64,
    a_y: f64,
    a_y2: f64,
    a_z2: f64,
) -> f64 {
    2.0 * (p.m1 * p.z1 * a_y + m2 * p.h_roll * a_y2 + spring + damper)
        / (p.track * ((p.m1 + m2) * G + m2 * a_z2))
}

/// The road-wheel angle that unloads the front tyres (front slip angle zero):
/// `atan2(v sin β + l_f r, max(v cos β, LOW_SPEED_GUARD))` for chassis state
/// `q` and CG-to-front-axle distance `l_f` \[rad], unclamped.
#[inline]
pub fn front_unload_angle(q: &ChassisState, l_f: f64) -> f64 {
    let vx = q.v * q.beta.cos();
    let vy = q.v * q.beta.sin();
    (vy + l_f * q.r).atan2(vx.max(LOW_SPEED_GUARD))
}

/// tanh x, with |x| ≥ 22 answered ±1 without the call: there tanh x rounds
/// to ±1 exactly (1 − tanh 22 ≈ 1.6e−19 < 2⁻⁵⁴; glibc returns ±1 there too),
/// so the result is the same number. The running resistance's tanh(v / 0.3)
/// is ±1 above 6.6 m/s.
#[inline]
fn smooth_sign(x: f64) -> f64 {
    if x.abs() >= 22.0 {
        1.0f64.copysign(x)
    } else {
        x.tanh()
    }
}

/// Pre-computed constants of the chassis equations.
#[derive(Clone, Debug, PartialEq)]
pub struct Chassis {
    p: VehicleParams,
    m: f64,
    l: f64,
    h_cg: f64,
    front: HsriTyre,
    rear: HsriTyre,
    longitudinal: Longitudinal,
    /// Parameter-only terms of eq. (3) and the axle loads, computed once.
    k: ChassisConstants,
}

/// Parameter-only products of the chassis equations, each formed in the
/// order the equations write it (so the results are those of forming them
/// in every evaluation, bit for bit).
#[derive(Clone, Copy, Debug, PartialEq)]
struct ChassisConstants {
    /// J_x + m2 h² \[kg m²].
    roll_inertia: f64,
    /// m2 h \[kg m].
    m2_h: f64,
    /// −m2 h \[kg m].
    neg_m2_h: f64,
    /// m2 g h \[N m].
    m2_g_h: f64,
    /// Static front / rear axle loads m g l_r / l, m g l_f / l \[N].
    static_loads: [f64; 2],
}

/// Maximum tyre-force evaluations of the load fixed point per chassis evaluation.
pub const FIXED_POINT_MAX_EVALS: u32 = 8;
/// Tolerance on R at which the load fixed point stops early.
pub const FIXED_POINT_TOL: f64 = 1e-12;
/// Residual |g(R) − R| below which the load fixed point takes its last
/// Newton step without evaluating the tyres again (the forces extrapolated
/// linearly in R): Newton's next error and the extrapolation's are both
/// O(ΔR²) with ΔR ≈ the residual, below 1e-13 here (the tyre factor's
/// curvature in R is bounded, docs/model.md §1.2).
pub const FIXED_POINT_EXTRAPOLATE: f64 = 1e-7;

impl Chassis {
    /// Builds the chassis from (validated) parameters. Per-wheel tyre stiffness
    /// is half the axle stiffness (docs/model.md §1.2).
    pub fn new(p: &VehicleParams) -> Self {
        Self {
            p: p.clone(),
            m: p.mass(),
            l: p.wheelbase(),
            h_cg: p.h_cg(),
            front: HsriTyre {
                c_alpha: 0.5 * p.c_alpha_f,
                c_s: 0.5 * p.c_s_f,
                mu0: p.mu0,
                a_s: p.a_s,
            },
            rear: HsriTyre {
                c_alpha: 0.5 * p.c_alpha_r,
                c_s: 0.5 * p.c_s_r,
                mu0: p.mu0,
                a_s: p.a_s,
            },
            longitudinal: Longitudinal::Cruise,
            k: ChassisConstants {
                roll_inertia: p.j_x + p.m2 * p.h * p.h,
                m2_h: p.m2 * p.h,
                neg_m2_h: -p.m2 * p.h,
                m2_g_h: p.m2 * G * p.h,
                static_loads: [
                    p.mass() * G * p.l_r / p.wheelbase(),
                    p.mass() * G * p.l_f / p.wheelbase(),
                ],
            },
        }
    }

    /// This chassis with the speed evolving as `mode` says.
    pub fn with_longitudinal(mut self, mode: Longitudinal) -> Self {
        self.longitudinal = mode;
        self
    }

    /// How the speed evolves.
    pub fn longitudinal(&self) -> Longitudinal {
        self.longitudinal
    }

    /// The parameters.
    pub fn params(&self) -> &VehicleParams {
        &self.p
    }

    /// Roll equation (3) terms: `(J_x + m2 h²) φ̈ = m2 h cos φ · a_y + τ(φ, φ̇)`
    /// with `τ = m2 g h sin(φ + θ_s) − c_φ φ − d_φ φ̇`, where θ_s is the signed
    /// tilt of the chassis itself (0 on four wheels, the tip angle while two
    /// wheels are lifted: gravity acts on the load's absolute lean).
    /// Returns (J_x + m2 h², m2 h cos φ, τ).
    #[inline]
    pub fn roll_equation_terms(
        &self,
        phi: f64,
        phi_dot: f64,
        chassis_tilt: f64,
    ) -> (f64, f64, f64) {
        let sin_lean = (phi + chassis_tilt).sin();
        self.roll_equation_terms_trig(phi, phi_dot, phi.cos(), sin_lean)
    }

    /// [`Self::roll_equation_terms`] with cos φ and sin(φ + θ_s) given.
    #[inline]
    fn roll_equation_terms_trig(
        &self,
        phi: f64,
        phi_dot: f64,
        cos_phi: f64,
        sin_lean: f64,
    ) -> (f64, f64, f64) {
        let p = &self.p;
        let coupling = self.k.m2_h * cos_phi;
        let torque = self.k.m2_g_h * sin_lean - p.c_phi * phi - p.d_phi * phi_dot;
        (self.k.roll_inertia, coupling, torque)
    }

    /// Roll acceleration from eq. (3) alone for a given chassis lateral
    /// acceleration a_y (used for the roll mode with the chassis held, §6).
    pub fn roll_acceleration(&self, phi: f64, phi_dot: f64, a_y: f64) -> f64 {
        let (inertia, coupling, torque) = self.roll_equation_terms(phi, phi_dot, 0.0);
        (coupling * a_y + torque) / inertia
    }

    /// Rollover coefficient from the accelerations (docs/model.md §1.1):
    /// `R = 2 (m1 z1 a_y + m2 h_R a_y2 + c_φ φ + d_φ φ̇) / (T (m g + m2 a_z2))`
    /// with `a_y2 = a_y − h (φ̈ cos φ − φ̇² sin φ)`, `a_z2 = −h (φ̈ sin φ + φ̇² cos φ)`.
    #[inline]
    pub fn rollover_from_accelerations(
        &self,
        phi: f64,
        phi_dot: f64,
        a_y: f64,
        phi_ddot: f64,
    ) -> f64 {
        self.rollover_from_accelerations_trig(phi.sin_cos(), phi, phi_dot, a_y, phi_ddot)
    }

    /// [`Self::rollover_from_accelerations`] with `(sin φ, cos φ)` given.
    #[inline]
    fn rollover_from_accelerations_trig(
        &self,
        trig: (f64, f64),
        phi: f64,
        phi_dot: f64,
        a_y: f64,
        phi_ddot: f64,
    ) -> f64 {
        let p = &self.p;
        let (a_y2, a_z2) = load_accelerations_trig(p, trig, phi_dot, a_y, phi_ddot);
        rollover_balance(p, p.m2, p.c_phi * phi, p.d_phi * phi_dot, a_y, a_y2, a_z2)
    }

    /// Static axle loads with longitudinal load transfer for acceleration `a_x` \[N].
    #[inline]
    pub fn axle_loads(&self, a_x: f64) -> [f64; 2] {
        let transfer = self.m * a_x * self.h_cg / self.l;
        [
            (self.k.static_loads[0] - transfer).max(0.0),
            (self.k.static_loads[1] + transfer).max(0.0),
        ]
    }

    /// Running resistance (rolling + air) at speed `v` \[N], smooth through v = 0.
    #[inline]
    pub fn resistance(&self, v: f64) -> f64 {
        let p = &self.p;
        p.rolling_resistance * self.m * G * smooth_sign(v / 0.3)
            + 0.5 * p.air_density * p.drag_area * v * v.abs()
    }

    /// Evaluates the four-wheel chassis equations (1)–(4) for chassis state `q`,
    /// front wheel angle `xi1` and axle force demand.
    ///
    /// Tyre loads depend on R and R on the tyre forces; this algebraic loop is
    /// solved by Newton's method on g(R) − R with the analytic g′(R) (at most
    /// [`FIXED_POINT_MAX_EVALS`] tyre evaluations, stopping at |g(R) − R| ≤
    /// [`FIXED_POINT_TOL`]; docs/model.md §1.2): deterministic and
    /// odd-symmetric. With `tip = Some((s, θ))` the inner wheels are unloaded
    /// (R = s, the tip phase of §1.3), no iteration is needed, and gravity in
    /// the roll equation acts on the load's absolute lean φ + s θ.
    ///
    /// With [`Longitudinal::Held`] the demand is ignored (free-rolling tyres),
    /// the axle loads are the static ones, v̇ = 0, and the force that holds
    /// the speed acts along the body x axis: β̇ = v̇_y / (v cos β) and
    /// a_x = v̇_x − r v_y with v̇_x = −tan β · v̇_y (docs/model.md §1.4).
    pub fn evaluate(
        &self,
        q: &ChassisState,
        xi1: f64,
        demand: AxleForceDemand,
        tip: Option<(f64, f64)>,
    ) -> ChassisEval {
        self.evaluate_seeded(q, xi1, demand, tip, &mut ChassisSeed::default())
    }

    /// [`Self::evaluate`] for one stage of an RK4 step, with what the
    /// step's earlier stages left in `seed` ([`ChassisSeed`]; updated for
    /// the next stage): sin and cos of β, ξ1, φ by angle addition from the
    /// first stage's, and Newton on R started at this state's kinematic
    /// guess plus the last stage's offset from it. The stopping rule is
    /// the same ([`FIXED_POINT_TOL`]), so the result is the same fixed point
    /// to its tolerance, not the same bits.
    pub fn evaluate_seeded(
        &self,
        q: &ChassisState,
        xi1: f64,
        demand: AxleForceDemand,
        tip: Option<(f64, f64)>,
        seed: &mut ChassisSeed,
    ) -> ChassisEval {
        match self.longitudinal {
            Longitudinal::Cruise => self.evaluate_as::<false>(q, xi1, demand, tip, seed),
            Longitudinal::Held => {
                self.evaluate_as::<true>(q, xi1, AxleForceDemand::default(), tip, seed)
            }
        }
    }

    /// [`Self::evaluate`] for a held speed (`HELD`) or not, compiled apart so
    /// that the cruise path carries no test of the mode.
    #[inline(always)]
    fn evaluate_as<const HELD: bool>(
        &self,
        q: &ChassisState,
        xi1: f64,
        demand: AxleForceDemand,
        tip: Option<(f64, f64)>,
        seed: &mut ChassisSeed,
    ) -> ChassisEval {
        let p = &self.p;
        let [trig_beta, trig_xi1, trig_phi] = match &mut seed.trig {
            Some([b, x, f]) => [b.at(q.beta), x.at(xi1), f.at(q.phi)],
            None => {
                let t = [
                    NearTrig::new(q.beta),
                    NearTrig::new(xi1),
                    NearTrig::new(q.phi),
                ];
                seed.trig = Some(t);
                t.map(|t| (t.sin, t.cos))
            }
        };
        let (sb, cb) = trig_beta;
        let vx = q.v * cb;
        let vy = q.v * sb;
        let vx_guard = vx.max(LOW_SPEED_GUARD);
        let (sx, cx) = trig_xi1;
        // tan α of the slip angles α_f = ξ1 − atan2(v_y + l_f r, v_x),
        // α_r = −atan2(v_y − l_r r, v_x) (v_x ≥ the guard > 0), without the
        // atan2 and tan: tan(ξ1 − θ) = (v_x sin ξ1 − w cos ξ1)/(v_x cos ξ1 + w sin ξ1)
        // for tan θ = w / v_x.
        let w_f = vy + p.l_f * q.r;
        let tan_f = (vx_guard * sx - w_f * cx) / (vx_guard * cx + w_f * sx);
        let tan_r = -(vy - p.l_r * q.r) / vx_guard;
        let resist = self.resistance(q.v);
        let a_x_est = if HELD {
            0.0
        } else {
            (demand.front + demand.rear - resist) / self.m
        };
        let fz = self.axle_loads(a_x_est);
        // Wheel slip from the demanded axle force (linear inverse, |s| ≤ 0.5).
        let s_f = (demand.front / p.c_s_f).clamp(-0.5, 0.5);
        let s_r = (demand.rear / p.c_s_r).clamp(-0.5, 0.5);
        let sin_lean = match tip {
            Some((side, theta)) => (q.phi + side * theta).sin(),
            None => trig_phi.0,
        };
        let (inertia, coupling, torque) =
            self.roll_equation_terms_trig(q.phi, q.phi_dot, trig_phi.1, sin_lean);
        let rhs1_extra = self.k.neg_m2_h * q.phi_dot * q.phi_dot * trig_phi.0;
        let det = self.m * inertia - coupling * coupling;
        let inv_det = 1.0 / det;
        // The load-independent half of the four tyres (same slip, slip angle
        // and speed on both wheels of an axle).
        let tyre_f = self.front.operating_point(s_f, tan_f, q.v);
        let tyre_r = self.rear.operating_point(s_r, tan_r, q.v);

        // g(R): tyre forces for loads split by R, then the 2×2 solve, then R
        // again. `forces` also gives the slopes of the axles' factor sums
        // in R (the load slopes of the four tyres; 0 where the split is
        // clamped), hence dF_Y/dR.
        let lateral_f = tyre_f.fx_free * sx + tyre_f.fy_free * cx;
        let longitudinal_f = tyre_f.fx_free * cx - tyre_f.fy_free * sx;
        let forces = |r_in: f64| {
            let rc = r_in.clamp(-1.0, 1.0);
            let right = 0.5 * (1.0 + rc);
            let left = 0.5 * (1.0 - rc);
            let (ffr, dfr) = tyre_f.factor(fz[0] * right);
            let (ffl, dfl) = tyre_f.factor(fz[0] * left);
            let (frr, drr) = tyre_r.factor(fz[1] * right);
            let (frl, drl) = tyre_r.factor(fz[1] * left);
            let (sum_f, sum_r) = (ffr + ffl, frr + frl);
            let fxf = tyre_f.fx_free * sum_f;
            let fyf = tyre_f.fy_free * sum_f;
            let fxr = tyre_r.fx_free * sum_r;
            let fyr = tyre_r.fy_free * sum_r;
            let fy_front = fxf * sx + fyf * cx;
            let fy_total = fy_front + fyr;
            let fx_total = fxf * cx - fyf * sx + fxr;
            let (dsum_f, dsum_r) = if r_in.abs() < 1.0 {
                ((dfr - dfl) * 0.5 * fz[0], (drr - drl) * 0.5 * fz[1])
            } else {
                (0.0, 0.0)
            };
            let dfy_dr = lateral_f * dsum_f + tyre_r.fy_free * dsum_r;
            (fy_front, fyr, fy_total, fx_total, dfy_dr, (dsum_f, dsum_r))
        };
        let solve = |fy_total: f64| {
            // [m, −c; −c, I] [a_y; φ̈] = [F_Y + rhs1_extra; τ]
            let b1 = fy_total + rhs1_extra;
            let a_y = (inertia * b1 + coupling * torque) * inv_det;
            let phi_ddot = (coupling * b1 + self.m * torque) * inv_det;
            (a_y, phi_ddot)
        };

        let mut residual = 0.0;
        let (fy_front, fy_rear, fx_total, a_y, phi_ddot, r_out) = match tip {
            Some((side, _)) => {
                let (ff, fr, ft, fx, _, _) = forces(side);
                let (a_y, phi_ddot) = solve(ft);
                (ff, fr, fx, a_y, phi_ddot, side)
            }
            None => {
                // dR/dF_Y of R = N/D (§1.1): a_y and φ̈ are linear in F_Y
                // (da_y/dF_Y = I/det, dφ̈/dF_Y = c/det), so are N and D:
                // dR/dF_Y = (N' − R D')/D with N' = 2 (m1 z1 a_y' + m2 h_R a_y2'),
                // a_y2' = a_y' − h cos φ φ̈', D' = −T m2 h sin φ φ̈'.
                //
                // So R = (N0 + N1 F_Y)/(D0 + D1 F_Y) with N0, D0 those of
                // F_Y = 0 (a_y = a_y0, φ̈ = φ̈0 below): one division per
                // evaluation of g, a_y and φ̈ only for the final F_Y.
                let (s_phi, c_phi) = trig_phi;
                let (ay1, pd1) = (inertia * inv_det, coupling * inv_det);
                let n1 = 2.0 * (p.m1 * p.z1 * ay1 + p.m2 * p.h_roll * (ay1 - p.h * c_phi * pd1));
                let d1 = -p.track * p.m2 * p.h * s_phi * pd1;
                let (ay0, pd0) = solve(0.0);
                let (ay2_0, az2_0) = load_accelerations_trig(p, trig_phi, q.phi_dot, ay0, pd0);
                let n0 = 2.0
                    * (p.m1 * p.z1 * ay0
                        + p.m2 * p.h_roll * ay2_0
                        + p.c_phi * q.phi
                        + p.d_phi * q.phi_dot);
                let d0 = p.track * ((p.m1 + p.m2) * G + p.m2 * az2_0);
                let g = |r_in: f64| {
                    let f = forces(r_in);
                    let inv_den = 1.0 / (d0 + d1 * f.2);
                    let r_out = (n0 + n1 * f.2) * inv_den;
                    let slope = (n1 - r_out * d1) * inv_den * f.4;
                    (r_out, f, slope)
                };
                // Newton on F(R) = g(R) − R from the R of the kinematic
                // acceleration (a_y ≈ v r, φ̈ = 0); a plain fixed-point step
                // where g' is too close to 1 for Newton.
                let r_kin = self.rollover_from_accelerations_trig(
                    trig_phi,
                    q.phi,
                    q.phi_dot,
                    q.v * q.r,
                    0.0,
                );
                let mut x = match seed.r_offset {
                    Some(offset) => r_kin + offset,
                    None => r_kin,
                };
                let mut evals = 0u32;
                let best = loop {
                    let out = g(x);
                    evals += 1;
                    let f = out.0 - x;
                    residual = f.abs();
                    if residual <= FIXED_POINT_TOL || evals >= FIXED_POINT_MAX_EVALS {
                        break out;
                    }
                    let df = out.2 - 1.0;
                    let next = x - f / df;
                    let newton = df.abs() > 1e-3 && next.is_finite();
                    if newton
                        && residual <= FIXED_POINT_EXTRAPOLATE
                        && x.abs() < 1.0
                        && next.abs() < 1.0
                    {
                        // The Newton step's end without another tyre
                        // evaluation: the forces are affine in R to
                        // O(ΔR²) (ΔR = next − x), a_y and φ̈ linear in F_Y.
                        let dr = next - x;
                        let (ff, fr, _, fx, _, (dsum_f, dsum_r)) = out.1;
                        let ff = ff + lateral_f * dsum_f * dr;
                        let fr = fr + tyre_r.fy_free * dsum_r * dr;
                        let fx = fx + (longitudinal_f * dsum_f + tyre_r.fx_free * dsum_r) * dr;
                        let ft = ff + fr;
                        let r_out = (n0 + n1 * ft) / (d0 + d1 * ft);
                        residual = (r_out - next).abs();
                        break (r_out, (ff, fr, ft, fx, 0.0, (0.0, 0.0)), 0.0);
                    }
                    x = if newton { next } else { out.0 };
                };
                let (r_out, f, _) = best;
                let (a_y, phi_ddot) = solve(f.2);
                seed.r_offset = Some(r_out - r_kin);
                (f.0, f.1, f.3, a_y, phi_ddot, r_out)
            }
        };
        let r_dot = (p.l_f * fy_front - p.l_r * fy_rear) / p.j_z;
        let (a_x, v_dot, beta_dot) = if HELD {
            // v̇_y = a_y − r v_x from the tyres; v̇ = 0 fixes v̇_x = −tan β · v̇_y.
            let vy_dot = a_y - q.r * vx;
            let vx_dot = -sb / cb * vy_dot;
            let beta_dot = vy_dot / (cb * q.v.max(LOW_SPEED_GUARD));
            (vx_dot - q.r * vy, 0.0, beta_dot)
        } else {
            let a_x = (fx_total - resist) / self.m;
            // v̇_x = a_x + r v_y, v̇_y = a_y − r v_x; v̇ and β̇ by rotation into the velocity frame.
            let vx_dot = a_x + q.r * vy;
            let vy_dot = a_y - q.r * vx;
            let v_dot = cb * vx_dot + sb * vy_dot;
            let beta_dot = (cb * vy_dot - sb * vx_dot) / q.v.max(LOW_SPEED_GUARD);
            (a_x, v_dot, beta_dot)
        };
        ChassisEval {
            a_y,
            a_x,
            phi_ddot,
            r_dot,
            v_dot,
            beta_dot,
            rollover_coefficient: r_out,
            fy_front,
            fy_rear,
            fx_total,
            fz_axles: fz,
            fixed_point_residual: residual,
            r_offset: seed.r_offset,
        }
    }
}
