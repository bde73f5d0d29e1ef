//! rollsim's backup-manoeuvre safety filter (docs/model.md §4.5, docs/rac_backup.md).
//!
//! A predictive safety filter in the style of Wabersich & Zeilinger and of
//! the backup control barrier functions of Gurriet et al.: the driver's
//! command is passed for the next sample whenever a *fixed recovery
//! manoeuvre* started after it still keeps the rollover coefficient inside
//! the inner region, so the driver keeps authority up to the boundary, and
//! not only while holding the command forever would be safe (the hold test
//! of [`super::RacPredictive`]).
//!
//! Every sample Δt, from the measured state, with the nominal model (RK4 of
//! the prediction, [`super::rac_predictive`]'s stepping and disturbance
//! estimate, all actuator limits included), a candidate command c is
//! **safe** when the trajectory
//! 1. one Δt of the command in force now (covers one sample of delay),
//! 2. one Δt of c,
//! 3. the backup policy π_b ([`BackupPolicy`]) from c on, up to the horizon H,
//!
//! keeps |R| ≤ 1 − ε (peaks between steps interpolated) and either settles
//! (R falling, the remaining roll swing bounded inside the bound) or ends
//! not heading out.
//!
//! The backup policy: the command ramps at the actuator's rate limit
//! ξ̇1,max toward the recovery angle τ(x) = δ_unload(x) − k_φ̇ φ̇ — the
//! front-unload angle (front slip angle zero: no front lateral force, the
//! truck straightens on its rear tyres) with roll-rate damping. Starting the
//! ramp at c (not jumping to τ) makes the check depend on c in proportion,
//! so the nearest safe command is well defined and successive overrides move
//! by at most ξ̇1,max Δt per sample: the RAC's command is as smooth as the
//! actuator can follow.
//!
//! Decision:
//! - δ^drv safe: pass it. While overriding, δ^drv must be safe with itself
//!   in force from now on (what the driver gets once handed back, so the
//!   hand-back does not chatter); the first sample it is, the driver gets
//!   the command back (the switch may jump, the actuator follows at its
//!   rate limit, which the check includes);
//! - otherwise the command nearest δ^drv within ±ξ̇1,max Δt of the last
//!   override (or of δ^drv on entry) that is safe: bisection between that
//!   nearest point and the backup's own next command;
//! - the backup's own command is not safe either: if it peaks at most
//!   [`EMERGENCY_TOL`] above the bound (the sampling mismatch between the
//!   checks of successive samples), it is applied as it is; beyond that (the
//!   plant ran ahead of the model) safety comes first, the rate window is
//!   left and the command nearest it toward τ that is safe is taken
//!   (bisection), else whichever of the two has the lower peak.
//!
//! Robustness (docs/rac_backup.md): one sample of the command in force in
//! every check (one sample of delay); the model-error estimate of the
//! predictive RAC in the dynamics and in R; R taken as the larger of the
//! spring form (c_φ φ + d_φ φ̇) and the load form (the suspension moment the
//! measured roll acceleration implies), which disagree only when the plant
//! does; and a robust box on m2, c_φ, d_φ scaled by the measured model error
//! ([`RacBackup::model_error`], [`RacBackupParams::adaptive_box`]): none on
//! a plant the model matches, so the driver's authority on it reaches 1 − ε.
//!
//! Work is bounded ([`super::RacBackupParams::max_steps_per_sample`]) and
//! counted in [`ControllerStats`]; most checks end within a few steps
//! (quiet states settle at once, unsafe candidates stop at the bound).

use super::ecu_brake::{BrakePlan, EcuBrake};
use super::prediction::{
    derivative_disturbed, interpolated_peak, rk4_held, DisturbanceEstimator, RForm, COMMAND_TOL,
    DISTURBANCE_DECAY_TAU, TERMINAL_LOOKAHEAD,
};
use super::{
    BrakeRequest, ControllerStats, Decision, RacBackupParams, SampleInput, SteeringController,
};
use crate::vehicle::chassis::front_unload_angle;
use crate::vehicle::longitudinal::pedal_demand;
use crate::vehicle::{idx, AxleForceDemand, BrakeConfig, StageSeed, VehicleModel, VehicleState, G};

/// A backup trajectory may end early as settled only after this time \[s].
pub const SETTLE_MIN_TIME: f64 = 0.1;
/// Margin below 1 − ε that a settled backup trajectory must keep (also on its roll-swing bound).
pub const SETTLE_MARGIN: f64 = 0.05;
/// Disturbance estimates (β̇, ṙ, φ̈ channels \[rad/s, rad/s², rad/s²]) that
/// count as a fully measured model error (level 1).
pub const MODEL_ERROR_REF: [f64; 3] = [0.02, 0.1, 0.2];
/// Decay time of the held model-error level \[s].
pub const MODEL_ERROR_HOLD: f64 = 2.0;
/// How far above 1 − ε the backup's own next command may peak before the
/// filter leaves the rate window (an emergency, the plant ran ahead of the
/// model): below it the backup policy is applied as it is, smoothly. It covers
/// the sampling mismatch between the checks of successive samples.
pub const EMERGENCY_TOL: f64 = 0.02;
/// The load's share of the robust box with an estimator: this many σ of
/// the estimated load, relative (√((σ_m2/m̂2)² + (σ_h/ĥ)²), docs/estimation.md).
pub const LOAD_BOX_SIGMAS: f64 = 2.0;
/// The largest load box \[–] (the prior's 2σ exceed it: m2 ± 56 %).
pub const MAX_LOAD_BOX: f64 = 0.5;
/// Up to this many rate steps ξ̇1,max Δt from δ^drv the RAC's command walks
/// to δ^drv before handing back; further away it hands back at once.
pub const HANDBACK_WALK_STEPS: f64 = 3.0;

/// The R the check compares with 1 − ε: the nominal R (with the measured
/// disturbance), or the robust R (box and load form) less `shift`, whichever
/// is further out. The robust R is the one of the worst plant of the box, and
/// only that plant's *wheel lift* has to be excluded (with the margin
/// ε_lift, `shift` = ε − ε_lift): the boundary layer 1 − ε itself is the
/// paper's, on the model.
#[inline]
fn effective_r(nominal: f64, robust: f64, shift: f64) -> f64 {
    let shifted = robust.abs() - shift;
    if shifted > nominal.abs() {
        robust.signum() * shifted
    } else {
        nominal
    }
}

/// The fixed recovery manoeuvre π_b: ramp the command at `rate` toward
/// τ(x) = δ_unload(x) − k_φ̇ φ̇.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BackupPolicy {
    /// Command rate \[rad/s] (the actuator's ξ̇1,max).
    pub rate: f64,
    /// Roll-rate damping k_φ̇ \[s].
    pub roll_rate_gain: f64,
    /// CG to front axle l_f \[m] (for the front-unload angle).
    pub l_f: f64,
    /// Command limit ξ1,max \[rad].
    pub angle_max: f64,
}

impl BackupPolicy {
    /// The recovery angle τ(x) \[rad] for the state `s`.
    #[inline]
    pub fn target(&self, s: &VehicleState) -> f64 {
        let unload = front_unload_angle(&s.chassis(), self.l_f);
        (unload - self.roll_rate_gain * s.x[idx::PHI_DOT]).clamp(-self.angle_max, self.angle_max)
    }
    /// The command `h` seconds after `u`, moving toward τ(`s`) at the rate.
    #[inline]
    pub fn next(&self, u: f64, s: &VehicleState, h: f64) -> f64 {
        self.toward(u, self.target(s), h)
    }
    /// The command `h` seconds after `u`, moving toward the recovery angle
    /// `target` \[rad] ([`Self::target`]) at the rate: [`Self::next`] with
    /// τ(x) given (the check's mid-step and end-of-step commands share one τ).
    #[inline]
    pub fn toward(&self, u: f64, target: f64, h: f64) -> f64 {
        let step = self.rate * h;
        u + (target - u).clamp(-step, step)
    }
}

/// Outcome of one check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BackupCheck {
    /// The candidate keeps a recovery (see the module docs).
    pub safe: bool,
    /// Largest |R| over the part checked.
    pub peak: f64,
    /// Model steps it took.
    pub steps: u64,
}

/// Checks candidates from one start state (see the module docs).
#[derive(Clone, Copy, Debug)]
pub struct BackupChecker<'a> {
    /// The nominal model.
    pub model: &'a VehicleModel,
    /// Held axle force demand.
    pub demand: AxleForceDemand,
    /// Disturbance estimate at the start (decays with [`DISTURBANCE_DECAY_TAU`]).
    pub disturbance: [f64; 3],
    /// Robust box ρ on m2, c_φ, d_φ in R.
    pub robust_box: f64,
    /// 1 − ε.
    pub bound: f64,
    /// ε − ε_lift: how far the robust R may exceed 1 − ε (`effective_r`).
    pub lift_shift: f64,
    /// Δt \[s].
    pub sample_period: f64,
    /// Backup step h_b \[s].
    pub step: f64,
    /// Backup steps up to the horizon.
    pub n_steps: usize,
    /// The recovery manoeuvre.
    pub policy: BackupPolicy,
    /// |R| per unit roll amplitude of a free roll swing, sqrt(k_φ² + (k_d ω)²) \[1/rad].
    pub swing_gain: f64,
    /// Roll natural frequency ω \[rad/s].
    pub roll_omega: f64,
    /// The RAC's own brake over the trajectory (`inputs` with `"brake"`;
    /// `None`: the held `demand` throughout, the steering-only filter).
    pub brake: Option<&'a BrakePlan>,
}

impl BackupChecker<'_> {
    /// The axle force demand held over a model step \[s, s + h) (s from the
    /// sample instant) from `state`: the sample's held demand, or with the
    /// RAC's brake acting or asked (the drive then derated) the demand of
    /// the applied brake share alone ([`pedal_demand`]).
    #[inline]
    fn demand_over(&self, state: &VehicleState, s: f64, h: f64) -> AxleForceDemand {
        match self.brake {
            Some(plan) if !plan.is_zero() => {
                let p = plan.held(s, h);
                if p > 0.0 || plan.derated(s + 0.5 * h) {
                    return pedal_demand(self.model.params(), state.x[idx::V], 0.0, p);
                }
                self.demand
            }
            _ => self.demand,
        }
    }

    /// One RK4 step of `h` from `state`, which is `s` seconds after the
    /// sample instant, with the command `c` held and the disturbance
    /// `dist(t)` (t from the start of the step), returning the check's R
    /// ([`effective_r`]) at the start of the step; `seed` carries the
    /// chassis solve along the trajectory ([`StageSeed`]).
    #[inline]
    fn rk4_step(
        &self,
        state: &mut VehicleState,
        s: f64,
        h: f64,
        c: f64,
        dist: impl Fn(f64) -> [f64; 3],
        seed: &mut StageSeed,
    ) -> f64 {
        let form = RForm {
            robust_box: self.robust_box,
            load_form: true,
        };
        let demand = self.demand_over(state, s, h);
        let (nominal, robust, _) = rk4_held(self.model, state, h, demand, c, dist, form, seed);
        effective_r(nominal, robust, self.lift_shift)
    }

    /// The state one sample Δt after `st` with the command `c` in force
    /// (the tip states zeroed: the checks run the four-wheel model), at one
    /// model step of `budget`.
    fn after_one_sample(&self, st: &VehicleState, c: f64, budget: &mut u64) -> VehicleState {
        let mut s = *st;
        s.x[idx::THETA] = 0.0;
        s.x[idx::THETA_DOT] = 0.0;
        self.rk4_step(
            &mut s,
            0.0,
            self.sample_period,
            c,
            |t| self.disturbance_at(t),
            &mut StageSeed::default(),
        );
        *budget = budget.saturating_sub(1);
        s
    }

    #[inline]
    fn disturbance_at(&self, t: f64) -> [f64; 3] {
        if self.disturbance == [0.0; 3] {
            return self.disturbance;
        }
        let k = (-t / DISTURBANCE_DECAY_TAU).exp();
        self.disturbance.map(|d| d * k)
    }

    /// One sample of `c` from `start`, then the backup policy. With
    /// `exit_above` the check stops as soon as the peak exceeds it (default:
    /// the bound). `budget` counts down model steps.
    pub fn check(
        &self,
        start: &VehicleState,
        c: f64,
        exit_above: Option<f64>,
        budget: &mut u64,
    ) -> BackupCheck {
        let model = self.model;
        let c = c.clamp(-self.policy.angle_max, self.policy.angle_max);
        let exit = exit_above.unwrap_or(self.bound);
        let mut s = *start;
        let mut steps = 0u64;
        let unsafe_at = |peak: f64, steps: u64| BackupCheck {
            safe: false,
            peak,
            steps,
        };
        if *budget == 0 {
            return unsafe_at(0.0, 0);
        }
        // 2. One sample of the candidate.
        let dt = self.sample_period;
        let mut seed = StageSeed::default();
        let r_start = self.rk4_step(&mut s, dt, dt, c, |t| self.disturbance_at(t), &mut seed);
        *budget -= 1;
        steps += 1;
        let mut peak = r_start.abs();
        if peak > exit || peak >= 1.0 {
            return unsafe_at(peak, steps);
        }
        // 3. The backup policy from c on.
        let h = self.step;
        let mut u = c;
        let (mut r2, mut r1) = (f64::NAN, r_start);
        for n in 0..=self.n_steps {
            if *budget == 0 {
                return unsafe_at(peak, steps);
            }
            let t = self.sample_period + n as f64 * h;
            let r = if n < self.n_steps {
                // The ramp held at its mid-step value (second order in h, so
                // the checks of successive samples, whose grids are offset
                // by Δt, see the same continuous ramp).
                let target = self.policy.target(&s);
                let u_mid = self.policy.toward(u, target, 0.5 * h);
                u = self.policy.toward(u, target, h);
                self.rk4_step(
                    &mut s,
                    dt + t,
                    h,
                    u_mid,
                    |tt| self.disturbance_at(t + tt),
                    &mut seed,
                )
            } else {
                let demand = self.demand_over(&s, dt + t, 0.0);
                let (_, nominal, robust) = derivative_disturbed(
                    model,
                    &s,
                    u,
                    demand,
                    self.disturbance_at(t),
                    RForm {
                        robust_box: self.robust_box,
                        load_form: true,
                    },
                    &mut seed,
                );
                effective_r(nominal, robust, self.lift_shift)
            };
            *budget -= 1;
            steps += 1;
            peak = peak.max(r.abs()).max(interpolated_peak(r2, r1, r));
            if peak > exit || peak >= 1.0 {
                return unsafe_at(peak, steps);
            }
            let falling = r.signum() * (r - r1) <= 0.0;
            if n == self.n_steps {
                let r_dot = (r - r1) / h;
                let heading = r.abs() + (r.signum() * r_dot).max(0.0) * TERMINAL_LOOKAHEAD;
                return BackupCheck {
                    safe: heading <= self.bound && peak <= self.bound,
                    peak,
                    steps,
                };
            }
            if t >= SETTLE_MIN_TIME && falling && r.abs() <= self.bound - SETTLE_MARGIN {
                // The rest is a roll swing about a straightening path: bound
                // its R by the free-swing amplitude of the roll state.
                let phi = s.x[idx::PHI];
                let phi_dot = s.x[idx::PHI_DOT];
                let amp = (phi * phi + (phi_dot / self.roll_omega).powi(2)).sqrt();
                if self.swing_gain * amp <= self.bound - SETTLE_MARGIN {
                    return BackupCheck {
                        safe: peak <= self.bound,
                        peak,
                        steps,
                    };
                }
            }
            r2 = r1;
            r1 = r;
        }
        BackupCheck {
            safe: peak <= self.bound,
            peak,
            steps,
        }
    }
}

/// The backup-manoeuvre safety filter (`rac-backup`).
pub struct RacBackup {
    params: RacBackupParams,
    model: VehicleModel,
    stats: ControllerStats,
    est: DisturbanceEstimator,
    /// The decision in force since the last sample.
    prev: Decision,
    /// Measured model-error level in [0, 1] (peak-held, see [`MODEL_ERROR_HOLD`]).
    model_error: f64,
    /// Where the last override's bisection answer lay in its interval
    /// (fraction from the unsafe end), the warm start of the next one.
    last_fraction: std::cell::Cell<Option<f64>>,
    /// The nominal model kept on the estimator's load.
    loaded: super::LoadRefresh,
    /// The robust box of the load's uncertainty (0 without an estimator).
    load_box: f64,
    /// The ECU's model of the brakes it commands (`inputs` with `"brake"`).
    brakes: Option<EcuBrake>,
    /// The brake demand decided at the last sample \[0, 1].
    brake_request: f64,
}

impl RacBackup {
    /// Builds the filter with the nominal model.
    pub fn new(params: RacBackupParams, model: VehicleModel) -> Self {
        let loaded = super::LoadRefresh::new(&model);
        Self {
            model,
            stats: ControllerStats::default(),
            est: DisturbanceEstimator::default(),
            prev: Decision::Driver,
            model_error: 0.0,
            last_fraction: std::cell::Cell::new(None),
            loaded,
            load_box: 0.0,
            brakes: params
                .inputs
                .brakes()
                .then(|| EcuBrake::new(&BrakeConfig::ideal(), params.sample_period)),
            brake_request: 0.0,
            params,
        }
    }

    /// The nominal model.
    pub fn model(&self) -> &VehicleModel {
        &self.model
    }

    /// The parameters.
    pub fn params(&self) -> &RacBackupParams {
        &self.params
    }

    /// The recovery manoeuvre of this filter.
    pub fn policy(&self) -> BackupPolicy {
        let a = self.model.actuator();
        BackupPolicy {
            // Brakes only: the backup holds the candidate steering command.
            rate: if self.params.inputs.steers() {
                a.rate_max
            } else {
                0.0
            },
            roll_rate_gain: self.params.roll_rate_gain,
            l_f: self.model.params().l_f,
            angle_max: a.angle_max,
        }
    }

    /// The checker for a sample with axle force demand `demand`.
    pub fn checker(&self, demand: AxleForceDemand) -> BackupChecker<'_> {
        let p = &self.params;
        let vp = self.model.params();
        let weight = vp.mass() * G * vp.track;
        let omega = vp.roll_natural_frequency();
        let k_phi = 2.0 * vp.c_phi / weight;
        let k_d = 2.0 * vp.d_phi / weight;
        BackupChecker {
            model: &self.model,
            demand,
            disturbance: self.est.get(),
            robust_box: p.robust_box + p.adaptive_box * self.model_error + self.load_box,
            bound: 1.0 - p.epsilon,
            lift_shift: p.lift_margin.map_or(0.0, |m| (p.epsilon - m).max(0.0)),
            sample_period: p.sample_period,
            step: p.prediction_step,
            n_steps: (p.horizon / p.prediction_step).ceil().max(1.0) as usize,
            policy: self.policy(),
            swing_gain: (k_phi * k_phi + (k_d * omega).powi(2)).sqrt(),
            roll_omega: omega,
            brake: None,
        }
    }

    /// The measured model-error level in [0, 1]: the largest disturbance
    /// estimate relative to [`MODEL_ERROR_REF`], held with a decay of
    /// [`MODEL_ERROR_HOLD`]. It scales the robust box
    /// ([`RacBackupParams::adaptive_box`]): zero on a plant that the model
    /// matches, the whole box once the plant is measurably off.
    pub fn model_error(&self) -> f64 {
        self.model_error
    }

    /// The robust box of the estimated load's uncertainty: with a
    /// [`crate::estimate::LoadEstimate`] [`LOAD_BOX_SIGMAS`]·(its relative
    /// σ), plus the whole adaptive box while the estimator's innovations
    /// disagree with its covariance (NIS above its gate); 0 with the oracle
    /// (the box is then `robust_box` and the adaptive part alone). It
    /// shrinks as the load is learnt.
    pub fn load_box(&self) -> f64 {
        self.load_box
    }

    fn update_load_box(&mut self, input: &SampleInput<'_>) {
        if self.params.load_box == super::LoadBox::Fixed {
            return;
        }
        if let Some(l) = input.load {
            let inconsistent = if l.consistent {
                0.0
            } else {
                self.params.adaptive_box
            };
            self.load_box = (LOAD_BOX_SIGMAS * l.relative_sigma() + inconsistent).min(MAX_LOAD_BOX);
        }
    }

    fn update_model_error(&mut self) {
        let d = self.est.get();
        let level = d
            .iter()
            .zip(MODEL_ERROR_REF)
            .map(|(d, r)| d.abs() / r)
            .fold(0.0, f64::max)
            .min(1.0);
        let decay = (-self.params.sample_period / MODEL_ERROR_HOLD).exp();
        self.model_error = level.max(self.model_error * decay);
    }

    /// Bisection between `unsafe_c` and `safe_c` for the safe command nearest
    /// `unsafe_c`, to [`COMMAND_TOL`]; `first`, where strictly between the
    /// two, is tried before the midpoints (the warm start, see
    /// [`RacBackup::recover`]).
    fn bisect(
        chk: &BackupChecker<'_>,
        start: &VehicleState,
        mut unsafe_c: f64,
        mut safe_c: f64,
        first: Option<f64>,
        budget: &mut u64,
    ) -> f64 {
        let mut next = first.filter(|m| (m - unsafe_c) * (safe_c - m) > 0.0);
        while (unsafe_c - safe_c).abs() > COMMAND_TOL && *budget > 0 {
            let m = next.take().unwrap_or(0.5 * (unsafe_c + safe_c));
            if chk.check(start, m, None, budget).safe {
                safe_c = m;
            } else {
                unsafe_c = m;
            }
        }
        safe_c
    }

    fn decide(&mut self, input: &SampleInput<'_>, budget: &mut u64) -> Decision {
        let st = input.state;
        let amax = self.model.actuator().angle_max;
        let bound = 1.0 - self.params.epsilon;
        let drv = input.delta_drv.clamp(-amax, amax);
        if let Some(d) = super::off_four_wheel_decision(&self.model, input, bound, drv) {
            return d;
        }
        let chk = self.checker(input.demand);
        // 1. One sample of the command in force now.
        let in_force = match self.prev {
            Decision::Driver => drv,
            Decision::Override(a) => a,
        };
        let start = chk.after_one_sample(st, in_force, budget);
        match self.prev {
            Decision::Driver => {
                if chk.check(&start, drv, None, budget).safe {
                    return Decision::Driver;
                }
                // Entry: the backup's own next command, from δ^drv.
                self.last_fraction.set(None);
                Self::recover(&chk, &start, drv, drv, &self.last_fraction, budget)
            }
            Decision::Override(a) => {
                Self::overriding(&chk, &chk, st, &start, drv, a, &self.last_fraction, budget)
            }
        }
    }

    /// The decision while the override `a` is in force: hand back or go on
    /// overriding. `first` steps the first sample (the requests in force),
    /// `chk` checks the candidates; `start` is the state after the first
    /// sample of `a`.
    #[allow(clippy::too_many_arguments)]
    fn overriding(
        first: &BackupChecker<'_>,
        chk: &BackupChecker<'_>,
        st: &VehicleState,
        start: &VehicleState,
        drv: f64,
        a: f64,
        last_fraction: &std::cell::Cell<Option<f64>>,
        budget: &mut u64,
    ) -> Decision {
        let max_step = chk.policy.rate * chk.sample_period;
        // Hand-back test with δ^drv in force from now on (what the driver
        // gets once handed back), so that the hand-back does not chatter.
        let start_drv = first.after_one_sample(st, drv, budget);
        // Hand back at the first sample δ^drv passes: the switch from RAC to
        // driver may jump (the actuator follows at its rate limit, which the
        // check includes); walking the command to δ^drv first only kept
        // the driver overridden while their command was already safe. Within
        // HANDBACK_WALK_STEPS rate steps the command walks instead (at most
        // that many samples): a re-entry in the next two samples moves at
        // most two steps from δ^drv, so a jump could then come back (a spike).
        let near = drv.clamp(a - max_step, a + max_step);
        if chk.check(&start_drv, drv, None, budget).safe {
            if near == drv || (drv - a).abs() > HANDBACK_WALK_STEPS * max_step {
                return Decision::Driver;
            }
            return Decision::Override(near);
        }
        if near != drv && chk.check(start, near, None, budget).safe {
            return Decision::Override(near);
        }
        Self::recover(chk, start, near, a, last_fraction, budget)
    }

    /// The decision and the brake demand with `inputs = "brake"` or
    /// `"steer+brake"` (docs/rac_backup.md, "Braking"). The backup brakes at
    /// `brake_level` from the sample after the candidate's on (through the
    /// ECU's model of the brake system: delay, pressure rise). Steering as
    /// [`Self::decide`] does, with these brake rules:
    /// - δ^drv passes without the brake (released, or released now) when it
    ///   is safe with no brake from now on and the steering-only backup;
    /// - else the RAC brakes, and δ^drv passes when it is safe with the
    ///   brake applied from now on (then the backup, braking too);
    /// - else the steering is overridden (with the brake) as without brakes.
    ///
    /// With `"brake"` the backup holds the candidate's steering (the RAC
    /// cannot steer): it brakes, and never overrides the steering.
    fn decide_braking(
        &mut self,
        input: &SampleInput<'_>,
        ecu: &EcuBrake,
        budget: &mut u64,
    ) -> (Decision, f64) {
        let st = input.state;
        let p = &self.params;
        let level = p.brake_level;
        let steers = p.inputs.steers();
        let amax = self.model.actuator().angle_max;
        let bound = 1.0 - p.epsilon;
        let drv = input.delta_drv.clamp(-amax, amax);
        if let Some(d) = super::off_four_wheel_decision(&self.model, input, bound, drv) {
            let tipping = st.phase == crate::vehicle::ContactPhase::Tipping;
            let d = if steers { d } else { Decision::Driver };
            return (d, if tipping { level } else { 0.0 });
        }
        let horizon = 2.0 * p.sample_period + p.horizon + p.prediction_step;
        let base = self.checker(input.demand);
        let with = |plan| BackupChecker {
            brake: Some(plan),
            ..base
        };
        // The brake plans: released (only what the ECU asked already acts)
        // and braking from now on.
        let (free, hold) = (ecu.plan(0.0, 0.0, horizon), ecu.plan(level, level, horizon));
        let (free, hold) = (with(&free), with(&hold));
        let in_force = match self.prev {
            Decision::Driver => drv,
            Decision::Override(a) => a,
        };
        // The first sample is the same under every plan (requests in force).
        let start = free.after_one_sample(st, in_force, budget);
        match self.prev {
            Decision::Driver => {
                if free.check(&start, drv, None, budget).safe {
                    return (Decision::Driver, 0.0);
                }
                if !steers || hold.check(&start, drv, None, budget).safe {
                    return (Decision::Driver, level);
                }
                self.last_fraction.set(None);
                let d = Self::recover(&hold, &start, drv, drv, &self.last_fraction, budget);
                (d, level)
            }
            // Overriding (the brake applied): hand the steering back as
            // [`Self::decide`] does, with the brake kept.
            Decision::Override(a) => {
                let d = Self::overriding(
                    &free,
                    &hold,
                    st,
                    &start,
                    drv,
                    a,
                    &self.last_fraction,
                    budget,
                );
                (d, level)
            }
        }
    }

    /// Override when `near` (the command nearest δ^drv within the rate
    /// window) is not safe; `from` is the command the backup ramps from.
    fn recover(
        chk: &BackupChecker<'_>,
        start: &VehicleState,
        near: f64,
        from: f64,
        last_fraction: &std::cell::Cell<Option<f64>>,
        budget: &mut u64,
    ) -> Decision {
        let policy = chk.policy;
        let b = policy.next(from, start, chk.sample_period);
        let span = b - near;
        let fraction = |c: f64| (span.abs() > COMMAND_TOL).then(|| (c - near) / span);
        // Warm start: in a sustained override the boundary moves little from
        // one sample to the next, so the point where the last answer lay in
        // its interval, and its neighbour one tolerance further, usually
        // settle the bisection in two checks (and spare the check of b).
        let guess = last_fraction
            .get()
            .filter(|_| span.abs() > 2.0 * COMMAND_TOL)
            .map(|g| near + g.clamp(0.0, 1.0) * span);
        let step = 0.99 * COMMAND_TOL * span.signum();
        let mut unsafe_c = near;
        let mut first = None;
        if let Some(m) = guess {
            if chk.check(start, m, None, budget).safe {
                let c = Self::bisect(chk, start, near, m, Some(m - step), budget);
                last_fraction.set(fraction(c));
                return Decision::Override(c);
            }
            unsafe_c = m;
            first = Some(m + step);
        }
        let cb = chk.check(start, b, Some(chk.bound + EMERGENCY_TOL), budget);
        if cb.safe {
            let c = Self::bisect(chk, start, unsafe_c, b, first, budget);
            last_fraction.set(fraction(c));
            return Decision::Override(c);
        }
        last_fraction.set(None);
        if cb.peak <= chk.bound + EMERGENCY_TOL && *budget > 0 {
            // Marginal (the check at the last sample was at the boundary):
            // the backup policy itself, at the rate limit.
            return Decision::Override(b);
        }
        // The backup's own command is not safe: leave the rate window toward τ.
        let tau = policy.target(start);
        if (tau - b).abs() > COMMAND_TOL && chk.check(start, tau, None, budget).safe {
            return Decision::Override(Self::bisect(chk, start, b, tau, None, budget));
        }
        // Nothing is safe: the lower peak of the two.
        let pb = chk.check(start, b, Some(1.0), budget).peak;
        let pt = chk.check(start, tau, Some(1.0), budget).peak;
        Decision::Override(if pt < pb { tau } else { b })
    }
}

impl SteeringController for RacBackup {
    fn name(&self) -> &'static str {
        "rac-backup"
    }
    fn sample_period(&self) -> f64 {
        self.params.sample_period
    }
    fn epsilon(&self) -> f64 {
        self.params.epsilon
    }
    fn sample(&mut self, input: &SampleInput<'_>) -> Decision {
        self.loaded.refresh(&mut self.model, input);
        self.update_load_box(input);
        let cap = self.params.max_steps_per_sample.max(1) as u64;
        let mut budget = cap;
        self.est
            .update(&self.model, input, self.params.sample_period);
        self.update_model_error();
        let d = match self.brakes.take() {
            None => self.decide(input, &mut budget),
            Some(mut ecu) => {
                let (d, brake) = self.decide_braking(input, &ecu, &mut budget);
                self.brake_request = brake;
                ecu.step(brake);
                self.brakes = Some(ecu);
                d
            }
        };
        let used = cap - budget;
        self.stats.record_sample(used);
        self.prev = d;
        d
    }
    fn stats(&self) -> ControllerStats {
        self.stats
    }
    fn steers(&self) -> bool {
        self.params.inputs.steers()
    }
    fn brake_request(&self) -> BrakeRequest {
        if self.brake_request > 0.0 {
            BrakeRequest {
                brake: self.brake_request,
                derate: 1.0,
            }
        } else {
            BrakeRequest::NONE
        }
    }
    fn use_brakes(&mut self, config: &BrakeConfig) {
        if self.params.inputs.brakes() {
            self.brakes = Some(EcuBrake::new(config, self.params.sample_period));
            self.brake_request = 0.0;
        }
    }
}
