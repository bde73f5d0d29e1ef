//! rollsim's predictive RAC (docs/model.md §4.3): a safety filter with a backup policy.
//!
//! The paper's discrete RAC (§4.1) inverts the *instantaneous* R(q_x, δ). With
//! a lagging, rate-limited actuator and roll momentum, R keeps rising after an
//! override starts. This controller instead asks, every sample Δt, what the
//! nominal model predicts for the peak |R| over the next H seconds if a command
//! c is held from now on (the backup policy "hold c"):
//!
//! - If the driver's command keeps the predicted peak ≤ 1 − ε, it is passed.
//! - Otherwise the c nearest δ^drv whose predicted peak is ≤ 1 − ε is
//!   commanded: bisection between δ^drv and a known safe command (last
//!   sample's command, else the safe point of a coarse grid nearest δ^drv),
//!   warm-started by galloping from the last sample's answer.
//! - If no command is safe, the minimiser of the predicted peak (grid search
//!   with branch-and-bound pruning, then golden-section refinement; ties
//!   broken towards the command that brings |R| down sooner, see
//!   [`Prediction::cost`]).
//!
//! Prediction ([`Predictor`]): the nominal model, all states, actuator limits
//! included, from the measured state with the measured actuator state, RK4 with
//! the coarse step h_p; the axle force demand of the sample is held (cruise or
//! pedals as they are now). Robustness measures, none of which needs to know
//! the plant's parameter errors or the computation delay:
//! - **one sample late**: every prediction first holds the command that is in
//!   force now (the previous decision, or the live driver angle) for one
//!   sample period, then switches to the candidate. With no delay this is a
//!   little conservative; with one sample of delay it is exactly what happens;
//! - **model-error feedback** (offset-free prediction): the difference between
//!   the measured change of β, r, φ̇ over the last sample and the nominal
//!   model's derivative is low-pass filtered into disturbance accelerations,
//!   added to the prediction (decaying with 1 s) and to R's moment balance. It
//!   makes the prediction follow the plant's own roll equilibrium (e.g. a load
//!   higher than the model's) instead of the model's;
//! - **robust R** ([`RacPredictiveParams::robust_box`], default ρ = 0.1, the
//!   design box ℛ): the predicted R is the largest |R| over ±ρ on m2, c_φ and
//!   d_φ in R's moment balance ([`robust_rollover`]). Given the *measured*
//!   roll state, R still depends on these (the spring moment c_φ φ over the
//!   weight): a plant 20 % lighter and stiffer than the model sits ~20 %
//!   closer to lift at the same φ than the model says, and no measurement of
//!   the kinematic states tells the difference. Without it, ±20 % errors lift
//!   the wheels in ~2 % of the adversarial drives; with it, none (at the
//!   price of driver authority: the steady-turn limit drops from R ≈ 0.9 to ≈ 0.78);
//! - the peak between prediction steps is interpolated (parabola through the
//!   three samples around a local maximum), so a coarse h_p does not hide it;
//! - **terminal condition**: a prediction that has not settled by the horizon
//!   end must not be heading out: `|R_N| + max(0, sgn(R_N) Ṙ_N)·T_ext ≤ 1 − ε`;
//!   a prediction that has settled into a steady turn (actuator at c, roll and
//!   yaw accelerations ≈ 0) with margin ends early as safe (this also bounds the work);
//! - the margin ε itself.
//!
//! Work is bounded: model steps are counted in [`ControllerStats`] and capped
//! per sample ([`RacPredictiveParams::max_steps_per_sample`]); when the cap is
//! reached the best safe command found so far (else the best peak, else the
//! last command) is used.

use super::prediction::*;
use super::{
    invariance_angle, ControllerStats, Decision, RacPredictiveParams, SampleInput,
    SteeringController,
};
use crate::vehicle::chassis::front_unload_angle;
use crate::vehicle::{idx, AxleForceDemand, StageSeed, VehicleModel};

/// Predictive safety filter with a backup policy.
pub struct RacPredictive {
    params: RacPredictiveParams,
    model: VehicleModel,
    stats: ControllerStats,
    /// The decision in force since the last sample.
    prev: Decision,
    /// The last commanded override angle and how much it moved at the last sample.
    prev_override: Option<f64>,
    gallop: f64,
    /// Disturbance estimate (β̇, ṙ, φ̈ channels).
    est: DisturbanceEstimator,
    /// The nominal model kept on the estimator's load.
    loaded: super::LoadRefresh,
}

impl RacPredictive {
    /// Builds the controller with the nominal model.
    pub fn new(params: RacPredictiveParams, model: VehicleModel) -> Self {
        let loaded = super::LoadRefresh::new(&model);
        Self {
            params,
            model,
            stats: ControllerStats::default(),
            prev: Decision::Driver,
            prev_override: None,
            gallop: 4.0 * COMMAND_TOL,
            est: DisturbanceEstimator::default(),
            loaded,
        }
    }

    /// The nominal model the controller uses.
    pub fn model(&self) -> &VehicleModel {
        &self.model
    }

    /// The parameters.
    pub fn params(&self) -> &RacPredictiveParams {
        &self.params
    }

    /// The predictor for a sample with axle force demand `demand`.
    pub fn predictor(&self, demand: AxleForceDemand) -> Predictor<'_> {
        let p = &self.params;
        Predictor {
            model: &self.model,
            demand,
            step: p.prediction_step,
            n_steps: (p.horizon / p.prediction_step).ceil().max(1.0) as usize,
            bound: 1.0 - p.epsilon,
            disturbance: self.est.get(),
            disturbance_tau: DISTURBANCE_DECAY_TAU,
            robust_box: p.robust_box,
        }
    }

    fn decide(&mut self, input: &SampleInput<'_>, budget: &mut u64) -> Decision {
        let st = input.state;
        let amax = self.model.actuator().angle_max;
        let bound = 1.0 - self.params.epsilon;
        let drv = input.delta_drv.clamp(-amax, amax);
        if let Some(d) = super::off_four_wheel_decision(&self.model, input, bound, drv) {
            return d;
        }
        let pred = self.predictor(input.demand);
        // One sample late: the command in force now is held for one Δt first.
        let in_force = match self.prev {
            Decision::Driver => drv,
            Decision::Override(a) => a,
        };
        let mut start = *st;
        start.x[idx::THETA] = 0.0;
        start.x[idx::THETA_DOT] = 0.0;
        rk4_held(
            &self.model,
            &mut start,
            self.params.sample_period,
            input.demand,
            in_force,
            |t| pred.disturbance_at(t),
            RForm::spring(pred.robust_box),
            &mut StageSeed::default(),
        );
        *budget = budget.saturating_sub(1);
        let safe = |c: f64, budget: &mut u64| pred.run(&start, c, Some(bound), budget).safe;

        // 1. The driver's command.
        if safe(drv, budget) {
            return Decision::Driver;
        }
        // 2. A known safe command: the last override, else the nearest safe grid point.
        let mut known: Option<f64> = None;
        if let Some(c) = self.prev_override {
            if (c - drv).abs() > COMMAND_TOL {
                let p = pred.run(&start, c, Some(bound + HOLD_HYSTERESIS), budget);
                if p.safe {
                    known = Some(c);
                } else if p.complete && p.peak <= bound + HOLD_HYSTERESIS {
                    // The last override is only marginally above the bound
                    // now: keep it rather than jump to a far grid point for
                    // one sample (the 10 ms command drops of issue 10: the
                    // grid search used up the budget before the bisection
                    // from the far point converged).
                    return Decision::Override(c);
                }
            }
        }
        if known.is_none() {
            for c in self.grid(input, drv) {
                if *budget == 0 {
                    break;
                }
                if safe(c, budget) {
                    known = Some(c);
                    break;
                }
            }
        }
        match known {
            Some(s0) => {
                // 3. Gallop from the safe point towards the driver, then bisect.
                let (mut u, mut s) = (drv, s0);
                let dir = (u - s).signum();
                let mut step = self.gallop.max(4.0 * COMMAND_TOL);
                // The bracket's nominal width: `step` where the gallop found
                // an unsafe point (|m − s| is `step` rounded), else |δ^drv − s|.
                let mut width = (u - s).abs();
                while *budget > 0 {
                    let m = s + dir * step;
                    if (m - u) * dir >= 0.0 {
                        width = (u - s).abs();
                        break;
                    }
                    if safe(m, budget) {
                        s = m;
                        step *= 2.0;
                    } else {
                        u = m;
                        width = step;
                        break;
                    }
                }
                for _ in 0..bisection_halvings(width) {
                    if *budget == 0 {
                        break;
                    }
                    let m = 0.5 * (u + s);
                    if safe(m, budget) {
                        s = m;
                    } else {
                        u = m;
                    }
                }
                if let Some(p) = self.prev_override {
                    self.gallop = (2.0 * (s - p).abs()).clamp(4.0 * COMMAND_TOL, 0.05);
                }
                Decision::Override(s)
            }
            None => {
                // 4. Nothing is safe: the minimiser of the predicted peak.
                let cands = self.grid(input, drv);
                let mut best: Option<(f64, f64)> = None;
                for &c in &cands {
                    if *budget == 0 {
                        break;
                    }
                    let lim = best.map(|b| b.1);
                    let p = pred.run(&start, c, lim, budget);
                    if p.complete && best.is_none_or(|b| p.cost() < b.1) {
                        best = Some((c, p.cost()));
                    }
                }
                let Some((mut cb, mut pb)) = best else {
                    return match self.prev {
                        Decision::Override(a) => Decision::Override(a),
                        Decision::Driver => Decision::Override(
                            invariance_angle(&self.model, &st.chassis(), input.demand, 0.0, drv)
                                .angle,
                        ),
                    };
                };
                // Golden-section refinement around the best grid point.
                let mut sorted = cands.clone();
                sorted.sort_by(f64::total_cmp);
                let i = sorted.iter().position(|&c| c == cb).unwrap_or(0);
                let lo = sorted[i.saturating_sub(1)];
                let hi = sorted[(i + 1).min(sorted.len() - 1)];
                let invphi = 0.5 * (5f64.sqrt() - 1.0);
                let (mut a, mut b) = (lo, hi);
                while (b - a) > COMMAND_TOL && *budget > 0 {
                    let c1 = b - invphi * (b - a);
                    let c2 = a + invphi * (b - a);
                    let p1 = pred.run(&start, c1, Some(pb), budget);
                    let p2 = pred.run(&start, c2, Some(pb), budget);
                    let (v1, v2) = (p1.cost(), p2.cost());
                    if v1 < pb {
                        (cb, pb) = (c1, v1);
                    }
                    if v2 < pb {
                        (cb, pb) = (c2, v2);
                    }
                    if v1 <= v2 {
                        b = c2;
                    } else {
                        a = c1;
                    }
                }
                Decision::Override(cb)
            }
        }
    }

    /// Coarse grid of candidate commands, nearest δ^drv first: offsets of
    /// growing size around the angle that unloads the front tyres, plus straight
    /// ahead and the current wheel angle.
    fn grid(&self, input: &SampleInput<'_>, drv: f64) -> Vec<f64> {
        let amax = self.model.actuator().angle_max;
        let q = input.state.chassis();
        let unload = front_unload_angle(&q, self.model.params().l_f).clamp(-amax, amax);
        let mut v = vec![unload, 0.0, input.state.x[idx::XI1].clamp(-amax, amax)];
        for off in [0.005, 0.01, 0.02, 0.04, 0.08, 0.16, 0.32] {
            v.push((unload + off).clamp(-amax, amax));
            v.push((unload - off).clamp(-amax, amax));
        }
        v.push(amax);
        v.push(-amax);
        v.sort_by(|a, b| (a - drv).abs().total_cmp(&(b - drv).abs()));
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        v
    }
}

/// Number of bisection steps for a bracket of nominal width `w` \[rad]: the
/// least j ≥ 0 with w · 2^−j < [`COMMAND_TOL`], so that the bracket ends
/// strictly inside the tolerance.
///
/// The count is fixed before the bisection, from the nominal width, instead of
/// testing the rounded |u − s| after every step. The gallop's steps are
/// 4 · COMMAND_TOL · 2^k whenever its length is at its floor (the usual case
/// in a sustained override), so after k + 2 halvings the bracket is
/// COMMAND_TOL *exactly* in exact arithmetic, and the rounded |u − s| lands an
/// ulp above or below it depending on the last bits of the commands: whether
/// one more candidate was predicted was a coin toss, and a change of 1e-16 in
/// the physics changed the decision. Halving a float is exact, so this count
/// depends on `w` alone: j = k + 3 for w = 4 · COMMAND_TOL · 2^k (the bracket
/// ends at COMMAND_TOL / 2; the rounded test took that extra halving in 602 of
/// the 654 such ties of `pylon_course_rac_predictive` at c287d2b).
fn bisection_halvings(w: f64) -> u32 {
    let mut w = w;
    let mut n = 0;
    while w >= COMMAND_TOL && n < 64 {
        w *= 0.5;
        n += 1;
    }
    n
}

impl SteeringController for RacPredictive {
    fn name(&self) -> &'static str {
        "rac-predictive"
    }
    fn sample_period(&self) -> f64 {
        self.params.sample_period
    }
    fn epsilon(&self) -> f64 {
        self.params.epsilon
    }
    fn sample(&mut self, input: &SampleInput<'_>) -> Decision {
        self.loaded.refresh(&mut self.model, input);
        let cap = self.params.max_steps_per_sample.max(1) as u64;
        let mut budget = cap;
        self.est
            .update(&self.model, input, self.params.sample_period);
        let d = self.decide(input, &mut budget);
        let used = cap - budget;
        self.stats.record_sample(used);
        self.prev = d;
        self.prev_override = match d {
            Decision::Override(a) => Some(a),
            Decision::Driver => None,
        };
        d
    }
    fn stats(&self) -> ControllerStats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bisection_halvings_end_strictly_inside_the_tolerance() {
        // The gallop lattice 4 · COMMAND_TOL · 2^k: k + 3 halvings, the last
        // bracket COMMAND_TOL / 2, whatever the commands' bits.
        for k in 0..8 {
            let w = 4.0 * COMMAND_TOL * f64::from(1u32 << k);
            assert_eq!(bisection_halvings(w), k + 3, "k = {k}");
        }
        assert_eq!(bisection_halvings(COMMAND_TOL), 1);
        assert_eq!(bisection_halvings(0.999 * COMMAND_TOL), 0);
        assert_eq!(bisection_halvings(0.0), 0);
        // Off the lattice: the least j with w · 2^−j < COMMAND_TOL.
        for w in [1.3e-3, 7.7e-3, 0.05, 0.123_456] {
            let j = bisection_halvings(w);
            let last = w / f64::from(1u32 << j);
            assert!(last < COMMAND_TOL && 2.0 * last >= COMMAND_TOL, "w = {w}");
        }
    }

    #[test]
    fn the_count_is_the_same_where_the_rounded_test_tosses_a_coin() {
        // A bracket [s, s + 4 · COMMAND_TOL] halved twice: the rounded width
        // |u − s| is COMMAND_TOL ± an ulp depending on s, the count is not.
        let (mut above, mut below) = (0, 0);
        for i in 0..200 {
            let s = 0.0123 + 1.7e-4 * f64::from(i);
            let mut u = s + 4.0 * COMMAND_TOL;
            for _ in 0..2 {
                u = 0.5 * (u + s);
            }
            match (u - s).abs().partial_cmp(&COMMAND_TOL) {
                Some(std::cmp::Ordering::Greater) => above += 1,
                Some(std::cmp::Ordering::Less) => below += 1,
                _ => {}
            }
        }
        assert!(above > 0 && below > 0, "above {above}, below {below}");
        assert_eq!(bisection_halvings(4.0 * COMMAND_TOL), 3);
    }
}
