//! The controller slot of a [`super::Simulation`]: the optional
//! [`SteeringController`], when it samples, the decisions delayed by the
//! computation delay, and the override episodes they start and end.

use std::collections::VecDeque;

use super::SteeringMode;
use crate::control::{BrakeRequest, ControllerStats, Decision, SampleInput, SteeringController};

/// A change of steering authority at a controller sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ModeChange {
    /// The RAC took over from the driver.
    OverrideStart,
    /// The RAC handed back to the driver.
    OverrideEnd,
}

/// The controller (if any), its sampling and its pending decisions.
pub(crate) struct ControllerSlot {
    controller: Option<Box<dyn SteeringController>>,
    enabled: bool,
    /// Physics steps per controller sample.
    sample_every: u64,
    /// Decisions (with their brake requests) taken but not yet applied
    /// (`delay` samples of computation delay).
    pending: VecDeque<(Decision, BrakeRequest)>,
    /// Samples by which decisions are delayed.
    delay: u32,
    /// The decision in force.
    decision: Decision,
    /// The brake and drive request in force (with `decision`).
    brake: BrakeRequest,
}

impl ControllerSlot {
    /// A slot for `controller` on a physics step `dt` \[s], its decisions
    /// delayed by `delay` samples.
    pub fn new(controller: Option<Box<dyn SteeringController>>, dt: f64, delay: u32) -> Self {
        Self {
            sample_every: sample_every(controller.as_deref(), dt),
            controller,
            enabled: true,
            pending: VecDeque::new(),
            delay,
            decision: Decision::Driver,
            brake: BrakeRequest::NONE,
        }
    }

    /// Replaces the controller, if there is one, by `wrap(controller)`; the
    /// sample period is taken anew from the wrapped controller.
    pub fn wrap(
        &mut self,
        wrap: impl FnOnce(Box<dyn SteeringController>) -> Box<dyn SteeringController>,
        dt: f64,
    ) {
        if let Some(c) = self.controller.take() {
            self.controller = Some(wrap(c));
        }
        self.sample_every = sample_every(self.controller.as_deref(), dt);
    }

    /// Tells the controller the brake system it commands
    /// ([`SteeringController::use_brakes`]).
    pub fn use_brakes(&mut self, config: &crate::vehicle::BrakeConfig) {
        if let Some(c) = self.controller.as_mut() {
            c.use_brakes(config);
        }
    }

    /// Enables or disables the controller; disabling hands back to the
    /// driver at once and drops the pending decisions.
    pub fn set_enabled(&mut self, on: bool) {
        self.enabled = on;
        if !on {
            self.decision = Decision::Driver;
            self.brake = BrakeRequest::NONE;
            self.pending.clear();
        }
    }

    /// A controller is present and enabled.
    #[inline]
    pub fn active(&self) -> bool {
        self.controller.is_some() && self.enabled
    }

    /// Who steers now.
    #[inline]
    pub fn mode(&self) -> SteeringMode {
        match self.decision {
            Decision::Driver => SteeringMode::Driver,
            Decision::Override(_) => SteeringMode::Override,
        }
    }

    /// The override road-wheel angle in force \[rad], if the RAC overrides.
    #[inline]
    pub fn override_angle(&self) -> Option<f64> {
        match self.decision {
            Decision::Override(a) => Some(a),
            Decision::Driver => None,
        }
    }

    /// A sample is due at physics step `step` (enabled, present, on the period).
    #[inline]
    pub fn due(&self, step: u64) -> bool {
        self.active() && step % self.sample_every == 0
    }

    /// At physics step `step`: samples the controller if it is enabled and
    /// due, and applies the decision whose delay has passed. Returns the
    /// change of steering authority this caused, if any.
    #[inline]
    pub fn sample(&mut self, step: u64, input: &SampleInput<'_>) -> Option<ModeChange> {
        if !self.enabled || step % self.sample_every != 0 {
            return None;
        }
        let c = self.controller.as_mut()?;
        let decision = c.sample(input);
        self.pending.push_back((decision, c.brake_request()));
        if self.pending.len() <= self.delay as usize {
            return None;
        }
        let was = self.mode();
        (self.decision, self.brake) = self
            .pending
            .pop_front()
            .unwrap_or((Decision::Driver, BrakeRequest::NONE));
        match (was, self.mode()) {
            (SteeringMode::Driver, SteeringMode::Override) => Some(ModeChange::OverrideStart),
            (SteeringMode::Override, SteeringMode::Driver) => Some(ModeChange::OverrideEnd),
            _ => None,
        }
    }

    /// The brake and drive request in force (none without a controller or
    /// while it is disabled).
    #[inline]
    pub fn brake_request(&self) -> BrakeRequest {
        self.brake
    }

    /// ε of the controller while it is active (`None` for one that does
    /// not steer).
    #[inline]
    pub fn active_epsilon(&self) -> Option<f64> {
        if self.active() {
            self.controller
                .as_ref()
                .filter(|c| c.steers())
                .map(|c| c.epsilon())
        } else {
            None
        }
    }

    /// Name, ε (`None` for a controller that does not steer) and work
    /// counters of the controller (`None` without one).
    pub fn describe(&self) -> Option<(&'static str, Option<f64>, ControllerStats)> {
        self.controller
            .as_ref()
            .map(|c| (c.name(), c.steers().then(|| c.epsilon()), c.stats()))
    }
}

/// Physics steps per controller sample (1 without a controller).
fn sample_every(controller: Option<&dyn SteeringController>, dt: f64) -> u64 {
    controller
        .map(|c| ((c.sample_period() / dt).round() as u64).max(1))
        .unwrap_or(1)
}
