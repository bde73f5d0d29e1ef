//! The brake system as a braking RAC's ECU models it: its own brake
//! requests through the transport delay and the pressure rise of
//! [`crate::vehicle::brakes`], on the controller's sample grid, and the
//! applied share a planned request gives over a prediction
//! ([`EcuBrake::plan`], docs/rac_backup.md "Braking").
//!
//! Timing as the backup checks see it (one sample of delay): the request in
//! force now holds over the first sample \[0, Δt), a candidate's over
//! \[Δt, 2Δt), the backup's from 2Δt on; each reaches the chambers T_d
//! later (T_d rounded to whole samples, D = round(T_d/Δt)), where the applied
//! share follows the first-order rise τ ṗ = w − p (at once for `ideal`).
//! The driver's pedal is not modelled (select-high with it can only brake
//! more than predicted).

use std::collections::VecDeque;

use crate::vehicle::brakes::{BrakeConfig, BrakeKind};

/// The ECU's model of its brake system: the requests in the delay line and
/// the applied share p, stepped once per controller sample.
#[derive(Clone, Debug)]
pub struct EcuBrake {
    /// Sample period Δt \[s].
    dt: f64,
    /// τ \[s] (0: no lag).
    tau: f64,
    /// e^(−Δt/τ) (0 without lag).
    decay: f64,
    /// The requests in force over the last D samples and now, oldest first
    /// (D + 1 of them): the chamber input of the next D + 1 samples.
    line: VecDeque<f64>,
    /// Applied share p now \[0, 1].
    applied: f64,
}

impl EcuBrake {
    /// A released brake system of `config` seen on the sample period `dt` \[s].
    pub fn new(config: &BrakeConfig, dt: f64) -> Self {
        let (delay, tau) = match config.kind {
            BrakeKind::Ideal => (0.0, 0.0),
            _ => (config.delay.max(0.0), config.time_constant.max(0.0)),
        };
        let d = (delay / dt).round() as usize;
        Self {
            dt,
            tau,
            decay: if tau > 0.0 { (-dt / tau).exp() } else { 0.0 },
            line: VecDeque::from(vec![0.0; d + 1]),
            applied: 0.0,
        }
    }

    /// The applied share p now, as the ECU believes it.
    pub fn applied(&self) -> f64 {
        self.applied
    }

    /// The request in force now (decided at the last sample).
    pub fn in_force(&self) -> f64 {
        self.line.back().copied().unwrap_or(0.0)
    }

    /// Whether nothing is applied or on its way (the brakes released).
    pub fn released(&self) -> bool {
        self.applied == 0.0 && self.line.iter().all(|&w| w == 0.0)
    }

    /// One sample passes with `request` decided for the next one: the
    /// chamber input of this sample acts for Δt and the request joins the line.
    pub fn step(&mut self, request: f64) {
        let w = self.line.pop_front().unwrap_or(0.0);
        self.applied = w + (self.applied - w) * self.decay;
        if self.applied.abs() < 1e-12 {
            self.applied = 0.0;
        }
        self.line.push_back(request.clamp(0.0, 1.0));
    }

    /// The applied share over a prediction of `horizon` \[s] when the
    /// candidate sample requests `candidate` and the backup `backup` from
    /// then on ([`BrakePlan::held`]).
    pub fn plan(&self, candidate: f64, backup: f64, horizon: f64) -> BrakePlan {
        let n = (horizon / self.dt).ceil() as usize + self.line.len() + 2;
        let input = |k: usize| match k.checked_sub(self.line.len()) {
            None => self.line[k],
            Some(0) => candidate,
            Some(_) => backup,
        };
        let inputs: Vec<f64> = (0..=n).map(input).collect();
        let mut at_grid = Vec::with_capacity(n + 1);
        let mut p = self.applied;
        for &w in &inputs {
            at_grid.push(p);
            p = w + (p - w) * self.decay;
        }
        BrakePlan {
            dt: self.dt,
            tau: self.tau,
            at_grid,
            inputs,
            requests: [self.in_force(), candidate, backup],
            zero: self.released() && candidate == 0.0 && backup == 0.0,
        }
    }
}

/// The applied brake share over one prediction ([`EcuBrake::plan`]), time
/// s from the sample instant \[s].
#[derive(Clone, Debug)]
pub struct BrakePlan {
    dt: f64,
    tau: f64,
    /// p at s = kΔt.
    at_grid: Vec<f64>,
    /// The chamber input w over \[kΔt, (k + 1)Δt).
    inputs: Vec<f64>,
    /// The request in force over \[0, Δt), \[Δt, 2Δt) and from 2Δt on.
    requests: [f64; 3],
    /// Nothing applied at any time: the held demand is used unchanged.
    zero: bool,
}

impl BrakePlan {
    /// Whether no brake acts at any time of the plan.
    pub fn is_zero(&self) -> bool {
        self.zero
    }

    /// The applied share p(s) (held at the last grid point past the plan).
    pub fn at(&self, s: f64) -> f64 {
        let last = self.at_grid.len() - 1;
        let k = ((s / self.dt).floor().max(0.0) as usize).min(last);
        let w = self.inputs[k];
        if self.tau <= 0.0 {
            return w;
        }
        let frac = (s - k as f64 * self.dt).max(0.0);
        w + (self.at_grid[k] - w) * (-frac / self.tau).exp()
    }

    /// Whether a brake request is in force at `s` (the drive is then derated).
    pub fn derated(&self, s: f64) -> bool {
        let k = ((s / self.dt).floor().max(0.0) as usize).min(2);
        self.requests[k] > 0.0
    }

    /// The share to hold over a model step \[s, s + h): its value at the
    /// middle of the step (second order in h, like the backup's ramp).
    pub fn held(&self, s: f64, h: f64) -> f64 {
        self.at(s + 0.5 * h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_brakes_apply_the_request_in_force() {
        let mut b = EcuBrake::new(&BrakeConfig::ideal(), 0.01);
        let plan = b.plan(0.5, 1.0, 0.1);
        assert_eq!(plan.at(0.005), 0.0); // the request in force now: none
        assert_eq!(plan.at(0.015), 0.5); // the candidate's sample
        assert_eq!(plan.at(0.05), 1.0); // the backup
        assert!(b.plan(0.0, 0.0, 0.1).is_zero());
        b.step(0.3);
        assert_eq!(b.plan(0.0, 0.0, 0.1).at(0.005), 0.3);
        assert!(!b.plan(0.0, 0.0, 0.1).is_zero());
    }

    #[test]
    fn air_brakes_follow_the_delay_and_the_rise() {
        let c = BrakeConfig::of_kind(BrakeKind::Air);
        let b = EcuBrake::new(&c, 0.01);
        let plan = b.plan(1.0, 1.0, 2.0);
        // The candidate's request reaches the chambers T_d after its sample (Δt).
        assert_eq!(plan.at(0.01 + c.delay - 1e-9), 0.0);
        for s in [0.2, 0.5, 1.0] {
            let t = s - 0.01 - c.delay;
            let want = 1.0 - (-t / c.time_constant).exp();
            assert!((plan.at(0.01 + c.delay + t) - want).abs() < 1e-12, "{s}");
        }
        // The ECU's own state follows the same law sample by sample.
        let mut e = EcuBrake::new(&c, 0.01);
        for _ in 0..50 {
            e.step(1.0);
        }
        // The first request is in force from the next sample, T_d later in the chambers.
        let t = 0.5 - 0.01 - c.delay;
        let want = 1.0 - (-t / c.time_constant).exp();
        assert!(
            (e.applied() - want).abs() < 1e-12,
            "{} vs {want}",
            e.applied()
        );
    }
}
