//! The deterministic run loop: vehicle + driver + optional controller on a
//! fixed RK4 step.

use serde::Serialize;

use super::{
    ContactPhase, EndReason, Event, SceneInfo, Snapshot, SteeringMode, TelemetryRow, VehicleDims,
};
use crate::control::{ControllerStats, Decision, SampleInput, SteeringController};
use crate::driver::{Driver, DriverCommand, Observation};
use crate::vehicle::integrate::rk4_vehicle_with_eval;
use crate::vehicle::longitudinal::{cruise_demand, pedal_demand};
use crate::vehicle::rk4_vehicle;
use crate::vehicle::{idx, AxleForceDemand, ChassisEval, PhaseEvent, VehicleModel, VehicleState};
use crate::world::Course;

/// How a run is stepped and when it ends.
#[derive(Clone, Debug, PartialEq)]
pub struct SimConfig {
    /// Physics step \[s] (default 1 ms).
    pub dt: f64,
    /// Time limit \[s].
    pub t_max: f64,
    /// The run completes when the CG passes this x \[m].
    pub x_end: f64,
    /// End the run at the first wheel lift (ramp-steer experiments).
    pub stop_on_wheel_lift: bool,
    /// Record a telemetry row every this many steps (1 = every step).
    pub telemetry_every: u32,
    /// Delay the controller's decisions by this many samples (computation delay).
    pub controller_delay_samples: u32,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            t_max: 60.0,
            x_end: f64::INFINITY,
            stop_on_wheel_lift: false,
            telemetry_every: 1,
            controller_delay_samples: 0,
        }
    }
}

/// Figures of a finished (or running) simulation, written to `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Controller name (`none` without one).
    pub controller: String,
    /// The controller's boundary-layer width ε (`null` without a controller).
    pub epsilon: Option<f64>,
    /// Largest |R| over the run (saturates at 1 once wheels lift).
    pub max_abs_r: f64,
    /// Smallest margin 1 − |R|.
    pub min_margin: f64,
    /// Wheels lifted at least once.
    pub wheel_lift: bool,
    /// Number of separate wheel-lift episodes.
    pub wheel_lift_count: u32,
    /// The truck rolled over.
    pub rolled_over: bool,
    /// Pylons hit.
    pub pylons_hit: u32,
    /// A wheel left the road: the outer face of a tyre (±width/2 beside the
    /// front or rear axle) was beyond a road edge at some time.
    pub left_road: bool,
    /// Time with at least one wheel beyond a road edge \[s].
    pub off_road_time_s: f64,
    /// Largest lateral deviation |y − y_ref(x)| of the CG from the course's
    /// reference path, measured across the road \[m].
    pub max_lateral_deviation_m: f64,
    /// Reached the end of the course (x_end, or the time limit) upright and
    /// without a wheel ever leaving the road.
    pub completed: bool,
    /// Why the run ended (`null` if still running).
    pub end_reason: Option<EndReason>,
    /// Simulated time \[s].
    pub sim_time_s: f64,
    /// Wall-clock time the caller measured \[s] (0 if not set).
    pub wall_time_s: f64,
    /// Physics steps.
    pub steps: u64,
    /// Physics step \[s].
    pub dt: f64,
    /// Fraction of time the RAC overrode the driver.
    pub override_fraction: f64,
    /// Number of override episodes.
    pub override_episodes: u32,
    /// RMS of (δ_cmd − δ_drv) at the steering wheel over the whole run \[deg].
    pub rms_override_deg: f64,
    /// Lateral acceleration at the first lift-off \[m/s²] (`null` without lift).
    pub lift_a_y: Option<f64>,
    /// Largest |a_y| \[m/s²].
    pub max_abs_a_y: f64,
    /// Largest |φ| \[rad].
    pub max_abs_phi: f64,
    /// Mean model prediction steps per controller sample (predictive RAC).
    pub mean_prediction_steps: f64,
    /// Worst prediction steps in one sample.
    pub worst_prediction_steps: u64,
    /// Controller work counters.
    pub controller_stats: ControllerStats,
    /// Why the numbers are not real when `end_reason` is `diverged`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub divergence: Option<super::Divergence>,
    /// Events in time order.
    pub events: Vec<Event>,
}

/// A simulation: plant, driver, controller and course, stepped deterministically.
pub struct Simulation {
    name: String,
    model: VehicleModel,
    state: VehicleState,
    course: Course,
    driver: Box<dyn Driver>,
    controller: Option<Box<dyn SteeringController>>,
    controller_enabled: bool,
    config: SimConfig,
    sample_every: u64,
    pending: std::collections::VecDeque<Decision>,
    decision: Decision,
    t: f64,
    step: u64,
    v_set: f64,
    last_cmd: DriverCommand,
    last_delta_drv: f64,
    last_delta_cmd: f64,
    last_throttle: f64,
    last_brake: f64,
    last_a_y: f64,
    last_a_x: f64,
    last_r: f64,
    events: Vec<Event>,
    telemetry: Vec<TelemetryRow>,
    record: bool,
    max_abs_r: f64,
    max_abs_a_y: f64,
    max_abs_phi: f64,
    wheel_lift_count: u32,
    lift_a_y: Option<f64>,
    override_steps: u64,
    override_episodes: u32,
    override_sq_sum: f64,
    pylon_hit: Vec<bool>,
    left_road: bool,
    off_road_steps: u64,
    max_lateral_deviation: f64,
    end: Option<EndReason>,
    divergence: Option<Box<super::Divergence>>,
}

impl Simulation {
    /// A new simulation. `initial` is the plant's starting state; the cruise
    /// set speed is its speed.
    pub fn new(
        name: impl Into<String>,
        model: VehicleModel,
        initial: VehicleState,
        course: Course,
        driver: Box<dyn Driver>,
        controller: Option<Box<dyn SteeringController>>,
        config: SimConfig,
    ) -> Self {
        let sample_every = sample_every(controller.as_deref(), config.dt);
        let n_pylons = course.pylons.len();
        let mut sim = Self {
            name: name.into(),
            model,
            v_set: initial.x[idx::V],
            state: initial,
            course,
            driver,
            controller,
            controller_enabled: true,
            sample_every,
            pending: Default::default(),
            decision: Decision::Driver,
            t: 0.0,
            step: 0,
            last_cmd: DriverCommand::default(),
            last_delta_drv: 0.0,
            last_delta_cmd: 0.0,
            last_throttle: 0.0,
            last_brake: 0.0,
            last_a_y: 0.0,
            last_a_x: 0.0,
            last_r: 0.0,
            events: Vec::new(),
            telemetry: Vec::new(),
            record: true,
            max_abs_r: 0.0,
            max_abs_a_y: 0.0,
            max_abs_phi: 0.0,
            wheel_lift_count: 0,
            lift_a_y: None,
            override_steps: 0,
            override_episodes: 0,
            override_sq_sum: 0.0,
            pylon_hit: vec![false; n_pylons],
            left_road: false,
            off_road_steps: 0,
            max_lateral_deviation: 0.0,
            end: None,
            divergence: None,
            config,
        };
        sim.last_r = sim
            .model
            .rollover_coefficient(&sim.state.chassis(), sim.state.x[idx::XI1]);
        sim
    }

    /// Replaces the driver (e.g. with a [`crate::driver::ReplayDriver`] of a recorded run).
    pub fn set_driver(&mut self, driver: Box<dyn Driver>) {
        self.driver = driver;
    }

    /// Replaces the controller, if there is one, by `wrap(controller)`
    /// (e.g. a wrapper that times or logs each sample around the original);
    /// without a controller `wrap` is not called. The sample period is taken
    /// anew from the wrapped controller.
    pub fn wrap_controller(
        &mut self,
        wrap: impl FnOnce(Box<dyn SteeringController>) -> Box<dyn SteeringController>,
    ) {
        if let Some(c) = self.controller.take() {
            self.controller = Some(wrap(c));
        }
        self.sample_every = sample_every(self.controller.as_deref(), self.config.dt);
    }

    /// Allocates (and touches) room for `rows` telemetry rows up front, so a
    /// real-time loop never page-faults or reallocates while recording.
    pub fn reserve_telemetry(&mut self, rows: usize) {
        let len = self.telemetry.len();
        self.telemetry.resize(len + rows, TelemetryRow::default());
        self.telemetry.truncate(len);
    }

    /// Turns telemetry recording on or off (on by default).
    pub fn set_recording(&mut self, on: bool) {
        self.record = on;
    }
    /// Enables or disables the controller at run time (RAC on/off).
    pub fn set_controller_enabled(&mut self, on: bool) {
        self.controller_enabled = on;
        if !on {
            self.decision = Decision::Driver;
            self.pending.clear();
        }
    }
    /// Whether a controller is present and enabled.
    pub fn controller_active(&self) -> bool {
        self.controller.is_some() && self.controller_enabled
    }
    /// Simulation time \[s].
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Physics step \[s].
    pub fn dt(&self) -> f64 {
        self.config.dt
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// The run reached an end condition. After a rollover [`Self::step`]
    /// keeps animating the fall (for rendering) without recording telemetry.
    pub fn is_finished(&self) -> bool {
        self.end.is_some()
    }
    /// Why the run ended.
    pub fn end_reason(&self) -> Option<EndReason> {
        self.end
    }
    /// What diverged, when the run ended with [`EndReason::Diverged`].
    pub fn divergence(&self) -> Option<&super::Divergence> {
        self.divergence.as_deref()
    }
    /// The plant model.
    pub fn model(&self) -> &VehicleModel {
        &self.model
    }
    /// The plant state.
    pub fn state(&self) -> &VehicleState {
        &self.state
    }
    /// The course.
    pub fn course(&self) -> &Course {
        &self.course
    }
    /// Recorded telemetry.
    pub fn telemetry(&self) -> &[TelemetryRow] {
        &self.telemetry
    }
    /// Events so far.
    pub fn events(&self) -> &[Event] {
        &self.events
    }
    /// The last command the driver gave.
    pub fn last_command(&self) -> DriverCommand {
        self.last_cmd
    }

    /// Static scene description for renderers.
    pub fn scene_info(&self) -> SceneInfo {
        let p = self.model.params();
        SceneInfo {
            name: self.name.clone(),
            course: self.course.clone(),
            vehicle: VehicleDims {
                track: p.track,
                l_f: p.l_f,
                l_r: p.l_r,
                h_roll: p.h_roll,
                h_load: p.h,
                width: p.width,
                length: p.length,
                wheel_radius: p.wheel_radius,
                steering_ratio: p.steering_ratio,
            },
        }
    }

    /// The current state as a [`Snapshot`].
    pub fn snapshot(&self) -> Snapshot {
        let x = &self.state.x;
        let i_s = self.model.params().steering_ratio;
        let mut mask = 0u64;
        for (i, &h) in self.pylon_hit.iter().enumerate().take(64) {
            if h {
                mask |= 1 << i;
            }
        }
        let controller_active = self.controller_active();
        Snapshot {
            t: self.t,
            x: x[idx::X],
            y: x[idx::Y],
            psi: x[idx::PSI],
            v: x[idx::V],
            beta: x[idx::BETA],
            r: x[idx::R],
            phi: x[idx::PHI],
            phi_dot: x[idx::PHI_DOT],
            a_y: self.last_a_y,
            a_x: self.last_a_x,
            rollover_coefficient: self.last_r.clamp(-1.0, 1.0),
            tip_angle: self.state.signed_tip_angle(),
            phase: self.state.phase,
            steering_wheel_driver: self.last_cmd.steering_wheel_angle,
            steering_wheel_command: self.last_delta_cmd * i_s,
            delta_drv: self.last_delta_drv,
            delta_cmd: self.last_delta_cmd,
            delta_wheel: x[idx::XI1],
            throttle: self.last_throttle,
            brake: self.last_brake,
            mode: self.mode(),
            controller_active,
            epsilon: if controller_active {
                self.controller.as_ref().map(|c| c.epsilon())
            } else {
                None
            },
            pylons_hit: self.pylon_hit.iter().filter(|&&h| h).count() as u32,
            pylon_hit_mask: mask,
            wheel_lift: self.wheel_lift_count > 0,
            rolled_over: self.end == Some(EndReason::Rollover),
            left_road: self.left_road,
            finished: self.end.is_some(),
        }
    }

    /// Chassis outputs (accelerations, R) at the current state and phase.
    fn evaluate_chassis(&self, demand: AxleForceDemand) -> ChassisEval {
        let tip = (self.state.phase == ContactPhase::Tipping)
            .then_some((self.state.tip_side, self.state.x[idx::THETA]));
        self.model
            .chassis()
            .evaluate(&self.state.chassis(), self.state.x[idx::XI1], demand, tip)
    }

    fn mode(&self) -> SteeringMode {
        match self.decision {
            Decision::Driver => SteeringMode::Driver,
            Decision::Override(_) => SteeringMode::Override,
        }
    }

    fn observation(&self) -> Observation {
        let x = &self.state.x;
        Observation {
            step: self.step,
            t: self.t,
            x: x[idx::X],
            y: x[idx::Y],
            psi: x[idx::PSI],
            v: x[idx::V],
            r: x[idx::R],
            phi: x[idx::PHI],
            phi_dot: x[idx::PHI_DOT],
            a_y: self.last_a_y,
        }
    }

    /// One physics step with the scenario's own driver.
    pub fn step(&mut self) {
        self.step_inner(None);
    }

    /// One physics step with an external driver command (interactive driving,
    /// replays): the scenario's driver is not consulted.
    pub fn step_with(&mut self, cmd: DriverCommand) {
        self.step_inner(Some(cmd));
    }

    /// Steps until the run ends; returns the number of steps taken.
    pub fn run_to_end(&mut self) -> u64 {
        let start = self.step;
        while self.end.is_none() {
            self.step();
        }
        self.step - start
    }

    fn step_inner(&mut self, external: Option<DriverCommand>) {
        let dt = self.config.dt;
        if self.end.is_some() {
            self.step_after_end(dt);
            return;
        }
        let p = self.model.params();
        let i_s = p.steering_ratio;
        let obs = self.observation();
        let open_loop = external.is_none();
        let cmd = match external {
            Some(c) => c,
            None => self.driver.command(&obs, dt),
        };
        let v = self.state.x[idx::V];
        // Pedals or cruise control (held over the step, like a digital ECU).
        let (demand, throttle, brake) = if cmd.pedals {
            (
                pedal_demand(p, v, cmd.throttle, cmd.brake),
                cmd.throttle.clamp(0.0, 1.0),
                cmd.brake.clamp(0.0, 1.0),
            )
        } else {
            if self.last_cmd.pedals {
                self.v_set = v;
            }
            cruise_demand(p, self.model.chassis(), v, self.v_set)
        };
        self.last_cmd = cmd;
        let delta_drv = cmd.steering_wheel_angle / i_s;

        // Chassis outputs at the current state; phase changes happen here.
        let mut eval = self.evaluate_chassis(demand);
        if let Some(ev) = self
            .model
            .update_phase(&mut self.state, eval.rollover_coefficient)
        {
            self.on_phase_event(ev, eval.a_y);
            if self.end.is_some() {
                self.step_after_end(dt);
                return;
            }
            eval = self.evaluate_chassis(demand);
        }
        let r_now = eval.rollover_coefficient;
        self.last_r = r_now;
        self.last_a_y = eval.a_y;
        self.last_a_x = eval.a_x;

        // Controller sample (decision unit + calculation unit).
        if self.controller_enabled && self.step % self.sample_every == 0 {
            if let Some(c) = self.controller.as_mut() {
                let d = c.sample(&SampleInput {
                    t: self.t,
                    state: &self.state,
                    delta_drv,
                    demand,
                });
                self.pending.push_back(d);
                if self.pending.len() > self.config.controller_delay_samples as usize {
                    let next = self.pending.pop_front().unwrap_or(Decision::Driver);
                    let was = self.mode();
                    self.decision = next;
                    match (was, self.mode()) {
                        (SteeringMode::Driver, SteeringMode::Override) => {
                            self.override_episodes += 1;
                            self.events.push(Event::OverrideStart { t: self.t });
                        }
                        (SteeringMode::Override, SteeringMode::Driver) => {
                            self.events.push(Event::OverrideEnd { t: self.t })
                        }
                        _ => {}
                    }
                }
            }
        }
        let override_angle = match self.decision {
            Decision::Override(a) => Some(a),
            Decision::Driver => None,
        };
        let delta_cmd = override_angle.unwrap_or(delta_drv);
        self.last_delta_drv = delta_drv;
        self.last_delta_cmd = delta_cmd;
        self.last_throttle = throttle;
        self.last_brake = brake;

        // Statistics and telemetry for this instant.
        let r_abs = r_now.abs().min(1.0);
        self.max_abs_r = self.max_abs_r.max(r_abs);
        self.max_abs_a_y = self.max_abs_a_y.max(eval.a_y.abs());
        self.max_abs_phi = self.max_abs_phi.max(self.state.x[idx::PHI].abs());
        if override_angle.is_some() {
            self.override_steps += 1;
        }
        let sw_diff = (delta_cmd - delta_drv) * i_s;
        self.override_sq_sum += sw_diff * sw_diff;
        if self.record && self.step % self.config.telemetry_every.max(1) as u64 == 0 {
            let row = TelemetryRow::from(&self.snapshot());
            self.telemetry.push(row);
        }

        // Integrate: open-loop drivers are evaluated at the stage times.
        let t0 = self.t;
        let profile =
            override_angle.is_none() && open_loop && self.driver.steering_at(t0).is_some();
        if profile {
            let driver = &self.driver;
            rk4_vehicle_with_eval(&self.model, &mut self.state, dt, demand, &eval, |frac| {
                driver.steering_at(t0 + frac * dt).unwrap_or(0.0) / i_s
            });
        } else {
            rk4_vehicle_with_eval(&self.model, &mut self.state, dt, demand, &eval, |_| {
                delta_cmd
            });
        }
        self.step += 1;
        self.t = self.step as f64 * dt;
        let params = self.model.params();
        if let Some(d) = super::divergence::check_state(&self.state, self.step, self.t, dt, params)
        {
            self.divergence = Some(Box::new(d));
            return self.finish(EndReason::Diverged);
        }
        self.check_world();
        self.check_end();
    }

    /// After the end of a run only a rolled-over truck keeps moving: its fall
    /// onto the side is animated (time advances, nothing is recorded).
    fn step_after_end(&mut self, dt: f64) {
        if self.state.phase == ContactPhase::RolledOver {
            rk4_vehicle(
                &self.model,
                &mut self.state,
                dt,
                AxleForceDemand::default(),
                |_| 0.0,
            );
            self.step += 1;
            self.t = self.step as f64 * dt;
        }
    }

    fn on_phase_event(&mut self, ev: PhaseEvent, a_y: f64) {
        match ev {
            PhaseEvent::WheelLift { side } => {
                self.wheel_lift_count += 1;
                if self.lift_a_y.is_none() {
                    self.lift_a_y = Some(a_y);
                }
                self.max_abs_r = 1.0;
                self.events.push(Event::WheelLift {
                    t: self.t,
                    side,
                    a_y,
                });
                if self.config.stop_on_wheel_lift {
                    self.finish(EndReason::WheelLift);
                }
            }
            PhaseEvent::Landed { .. } => self.events.push(Event::Landed { t: self.t }),
            PhaseEvent::Rollover { side } => {
                self.events.push(Event::Rollover { t: self.t, side });
                self.finish(EndReason::Rollover);
            }
        }
    }

    fn finish(&mut self, reason: EndReason) {
        if self.end.is_none() {
            self.end = Some(reason);
            self.events.push(Event::Finished { t: self.t, reason });
        }
    }

    /// Pylon contact (truck footprint vs cone base), road edges (wheels) and
    /// the deviation from the reference path, after each step.
    fn check_world(&mut self) {
        let p = self.model.params();
        let x = &self.state.x;
        let (cx, cy, psi) = (x[idx::X], x[idx::Y], x[idx::PSI]);
        let (s, c) = psi.sin_cos();
        // Footprint: from the rear overhang to the front bumper.
        let overhang = 0.5 * (p.length - p.wheelbase()).max(0.0);
        let front = p.l_f + overhang;
        let rear = p.l_r + overhang;
        let half_w = 0.5 * p.width;
        for (i, py) in self.course.pylons.iter().enumerate() {
            if self.pylon_hit[i] || (py.x - cx).abs() > p.length + 2.0 {
                continue;
            }
            let (dx, dy) = (py.x - cx, py.y - cy);
            let lx = c * dx + s * dy;
            let ly = -s * dx + c * dy;
            let qx = lx.clamp(-rear, front);
            let qy = ly.clamp(-half_w, half_w);
            if (lx - qx).powi(2) + (ly - qy).powi(2) <= py.radius * py.radius {
                self.pylon_hit[i] = true;
                self.events.push(Event::PylonHit {
                    t: self.t,
                    index: i,
                });
            }
        }
        // Road edges: the outer tyre faces beside both axles.
        let road = &self.course.road;
        let wheels = [
            (p.l_f, half_w),
            (p.l_f, -half_w),
            (-p.l_r, half_w),
            (-p.l_r, -half_w),
        ];
        let off = wheels.iter().any(|&(lx, ly)| {
            let y = cy + s * lx + c * ly;
            y > road.left_edge() || y < road.right_edge()
        });
        if off {
            self.off_road_steps += 1;
            if !self.left_road {
                self.left_road = true;
                self.events.push(Event::LeftRoad { t: self.t });
            }
        }
        let deviation = (cy - self.course.reference_y(cx)).abs();
        self.max_lateral_deviation = self.max_lateral_deviation.max(deviation);
    }

    fn check_end(&mut self) {
        let x = &self.state.x;
        if x[idx::X] >= self.config.x_end {
            self.finish(EndReason::Completed);
        } else if self.t >= self.config.t_max - 0.5 * self.config.dt {
            self.finish(EndReason::TimeLimit);
        } else if x[idx::V] < 0.05
            && self.last_cmd.pedals
            && self.last_cmd.brake > 0.0
            && self.step > 10
        {
            self.finish(EndReason::Stopped);
        }
    }

    /// Summary figures so far. `wall_time_s` is left 0 for the caller to fill.
    pub fn summary(&self) -> Summary {
        let stats = self
            .controller
            .as_ref()
            .map(|c| c.stats())
            .unwrap_or_default();
        let steps = self.step.max(1) as f64;
        Summary {
            scenario: self.name.clone(),
            controller: self
                .controller
                .as_ref()
                .map(|c| c.name())
                .unwrap_or("none")
                .to_string(),
            epsilon: self.controller.as_ref().map(|c| c.epsilon()),
            max_abs_r: self.max_abs_r,
            min_margin: 1.0 - self.max_abs_r,
            wheel_lift: self.wheel_lift_count > 0,
            wheel_lift_count: self.wheel_lift_count,
            rolled_over: self.end == Some(EndReason::Rollover),
            pylons_hit: self.pylon_hit.iter().filter(|&&h| h).count() as u32,
            left_road: self.left_road,
            off_road_time_s: self.off_road_steps as f64 * self.config.dt,
            max_lateral_deviation_m: self.max_lateral_deviation,
            completed: matches!(self.end, Some(EndReason::Completed | EndReason::TimeLimit))
                && !self.left_road,
            end_reason: self.end,
            sim_time_s: self.t,
            wall_time_s: 0.0,
            steps: self.step,
            dt: self.config.dt,
            override_fraction: self.override_steps as f64 / steps,
            override_episodes: self.override_episodes,
            rms_override_deg: (self.override_sq_sum / steps).sqrt().to_degrees(),
            lift_a_y: self.lift_a_y,
            max_abs_a_y: self.max_abs_a_y,
            max_abs_phi: self.max_abs_phi,
            mean_prediction_steps: if stats.samples > 0 {
                stats.prediction_steps as f64 / stats.samples as f64
            } else {
                0.0
            },
            worst_prediction_steps: stats.worst_prediction_steps,
            controller_stats: stats,
            divergence: self.divergence.as_deref().cloned(),
            events: self.events.clone(),
        }
    }
}

/// Physics steps per controller sample (1 without a controller).
fn sample_every(controller: Option<&dyn SteeringController>, dt: f64) -> u64 {
    controller
        .map(|c| ((c.sample_period() / dt).round() as u64).max(1))
        .unwrap_or(1)
}
