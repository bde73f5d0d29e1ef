//! The deterministic run loop: vehicle + driver + optional controller on a
//! fixed RK4 step.

use super::controller_slot::{ControllerSlot, ModeChange};
use super::stats::{RunInfo, RunStats};
use super::{
    ContactPhase, EndReason, Event, SceneInfo, Snapshot, SteeringMode, Summary, TelemetryRow,
    VehicleDims,
};
use crate::control::{SampleInput, SteeringController};
use crate::driver::{Driver, DriverCommand, Observation};
use crate::estimate::{EcuActuator, Ekf, EstimateRecord};
use crate::sense::{Measurement, PlantTruth, SensorModel};
use crate::vehicle::integrate::rk4_vehicle_with_eval;
use crate::vehicle::longitudinal::{brake_axle_forces, cruise_demand, pedal_demand};
use crate::vehicle::rk4_vehicle;
use crate::vehicle::BrakeSystem;
use crate::vehicle::{
    idx, AxleForceDemand, ChassisEval, Longitudinal, PhaseEvent, VehicleModel, VehicleState,
};
use crate::world::{Course, Footprint, Pose};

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

/// A simulation: plant, driver, controller and course, stepped deterministically.
pub struct Simulation {
    name: String,
    model: VehicleModel,
    state: VehicleState,
    course: Course,
    footprint: Footprint,
    driver: Box<dyn Driver>,
    controller: ControllerSlot,
    config: SimConfig,
    t: f64,
    step: u64,
    v_set: f64,
    last_cmd: DriverCommand,
    last_delta_drv: f64,
    last_delta_cmd: f64,
    last_throttle: f64,
    last_brake: f64,
    last_brake_rac: f64,
    last_derate: f64,
    last_brake_forces: (f64, f64),
    last_a_y: f64,
    last_a_x: f64,
    last_r: f64,
    events: Vec<Event>,
    telemetry: Vec<TelemetryRow>,
    record: bool,
    stats: RunStats,
    end: Option<EndReason>,
    divergence: Option<Box<super::Divergence>>,
    sensors: Option<Box<SensorModel>>,
    sensor_log: Vec<Measurement>,
    last_measurement: Option<Measurement>,
    brakes: BrakeSystem,
    fmvss136: Option<super::Fmvss136Test>,
    /// The state estimator and the ECU's actuator model (`[estimator] kind = "ekf"`).
    estimator: Option<Box<(Ekf, EcuActuator)>>,
    estimate_log: Vec<EstimateRecord>,
    /// The load the controllers are told without an estimator
    /// ([`Self::set_told_load`]).
    told_load: Option<crate::estimate::LoadEstimate>,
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
        let p = model.params();
        let footprint = Footprint::new(p.l_f, p.l_r, p.width, p.length);
        let stats = RunStats::new(course.pylons.len());
        let mut sim = Self {
            name: name.into(),
            model,
            v_set: initial.x[idx::V],
            state: initial,
            course,
            footprint,
            driver,
            controller: ControllerSlot::new(controller, config.dt, config.controller_delay_samples),
            t: 0.0,
            step: 0,
            last_cmd: DriverCommand::default(),
            last_delta_drv: 0.0,
            last_delta_cmd: 0.0,
            last_throttle: 0.0,
            last_brake: 0.0,
            last_brake_rac: 0.0,
            last_derate: 0.0,
            last_brake_forces: (0.0, 0.0),
            last_a_y: 0.0,
            last_a_x: 0.0,
            last_r: 0.0,
            events: Vec::new(),
            telemetry: Vec::new(),
            record: true,
            stats,
            end: None,
            divergence: None,
            sensors: None,
            sensor_log: Vec::new(),
            last_measurement: None,
            brakes: BrakeSystem::new(Default::default(), config.dt)
                .expect("the ideal brake system has no delay"),
            fmvss136: None,
            estimator: None,
            estimate_log: Vec::new(),
            told_load: None,
            config,
        };
        sim.last_r = sim
            .model
            .rollover_coefficient(&sim.state.chassis(), sim.state.x[idx::XI1]);
        let brakes = *sim.brakes.config();
        sim.controller.use_brakes(&brakes);
        sim
    }

    /// Installs a sensor model (`[sensors] kind = "imu"`): from the next
    /// step on it samples the plant and every measurement it delivers is
    /// recorded ([`Self::sensor_log`]). Nothing reads it yet; without one
    /// (the default) nothing is measured.
    pub fn set_sensors(&mut self, sensors: SensorModel) {
        self.sensors = Some(Box::new(sensors));
    }

    /// Installs the brake system (`[brakes]`, `vehicle::brakes`): from the
    /// next step on the driver's pedal, the cruise controller's braking and
    /// a braking controller's demand go through it. Without one (the
    /// default) the brakes are ideal: applied as demanded, at once.
    pub fn set_brakes(&mut self, brakes: BrakeSystem) {
        self.controller.use_brakes(brakes.config());
        self.brakes = brakes;
    }

    /// The brake system.
    pub fn brakes(&self) -> &BrakeSystem {
        &self.brakes
    }

    /// Judges the run as FMVSS No. 136's J-turn `test` (`[fmvss136]`): the
    /// summary then carries its verdict (from the telemetry, so recording
    /// must be on).
    pub fn set_fmvss136(&mut self, test: super::Fmvss136Test) {
        self.fmvss136 = Some(test);
    }

    /// The FMVSS No. 136 J-turn verdict of the run so far (`None` unless
    /// [`Self::set_fmvss136`]).
    pub fn fmvss136_verdict(&self) -> Option<super::Fmvss136Verdict> {
        let test = self.fmvss136?;
        let p = self.model.params();
        let rollover_t = self.events.iter().find_map(|e| match e {
            Event::Rollover { t, .. } => Some(*t),
            _ => None,
        });
        Some(test.judge(&self.telemetry, rollover_t, p.l_f, p.l_r, p.track))
    }

    /// The sensor model, if one runs.
    pub fn sensors(&self) -> Option<&SensorModel> {
        self.sensors.as_deref()
    }

    /// Every measurement delivered so far (empty without a sensor model),
    /// one per sensor sample that has arrived (`sensors.csv`).
    pub fn sensor_log(&self) -> &[Measurement] {
        &self.sensor_log
    }

    /// The latest measurement that reached the ECU (recording on or off;
    /// `None` before the first one arrives or without a sensor model): what
    /// a controller on the truck could read now.
    pub fn last_measurement(&self) -> Option<&Measurement> {
        self.last_measurement.as_ref()
    }

    /// Installs a state estimator (`[estimator] kind = "ekf"`): every
    /// measurement the sensor model delivers updates it, and every
    /// controller sample gets its estimate (carried forward to the sample
    /// time) and its load instead of the plant's state; the actuator states
    /// come from the ECU's own model of the actuator, driven by the commands
    /// it sends and corrected by the encoder. Without a sensor model it
    /// never updates (the scenario checks refuse that).
    pub fn set_estimator(&mut self, ekf: Ekf) {
        let actuator = ekf.actuator();
        self.estimator = Some(Box::new((ekf, EcuActuator::new(actuator))));
    }

    /// Tells the controllers the load `load` at every sample while no
    /// estimator runs (with the true state: the "oracle load", e.g. the
    /// plant's m2 and h with σ = 0). Without it (the default) they get no
    /// load and keep their nominal model's; an estimator's load replaces it.
    pub fn set_told_load(&mut self, load: crate::estimate::LoadEstimate) {
        self.told_load = Some(load);
    }

    /// The estimator, if one runs.
    pub fn estimator(&self) -> Option<&Ekf> {
        self.estimator.as_deref().map(|(e, _)| e)
    }

    /// Every estimate so far (empty without an estimator), one per
    /// measurement processed (`estimator.csv`).
    pub fn estimate_log(&self) -> &[EstimateRecord] {
        &self.estimate_log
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
        self.controller.wrap(wrap, self.config.dt);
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
        self.controller.set_enabled(on);
    }
    /// Whether a controller is present and enabled.
    pub fn controller_active(&self) -> bool {
        self.controller.active()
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
            brake_rac: self.last_brake_rac,
            brake_force_front: self.last_brake_forces.0,
            brake_force_rear: self.last_brake_forces.1,
            derate: self.last_derate,
            mode: self.mode(),
            controller_active,
            epsilon: self.controller.active_epsilon(),
            pylons_hit: self.stats.pylons_hit(),
            pylon_hit_mask: self.stats.pylon_hit_mask(),
            wheel_lift: self.stats.wheel_lift_count > 0,
            rolled_over: self.end == Some(EndReason::Rollover),
            left_road: self.stats.left_road,
            finished: self.end.is_some(),
            estimate: self.estimator().map(|e| {
                let r = e.last_row();
                super::EstimateView {
                    rollover_coefficient: r.est_rollover_coefficient,
                    m2: r.est_m2,
                    sigma_m2: r.sigma_m2,
                    h: r.est_h,
                    sigma_h: r.sigma_h,
                }
            }),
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
        self.controller.mode()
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
        let (demand, throttle, brake) = self.longitudinal_demand(&cmd);
        let (demand, throttle, brake) = self.through_brakes(&cmd, demand, throttle, brake);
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

        if let Some(d) = self.sample_controller(delta_drv, demand) {
            self.divergence = Some(Box::new(d));
            return self.finish(EndReason::Diverged);
        }
        let override_angle = self.controller.override_angle();
        let delta_cmd = override_angle.unwrap_or(delta_drv);
        self.last_delta_drv = delta_drv;
        self.last_delta_cmd = delta_cmd;
        self.last_throttle = throttle;
        self.last_brake = brake;

        // Statistics and telemetry for this instant.
        self.stats.record_instant(
            r_now,
            eval.a_y,
            self.state.x[idx::PHI],
            override_angle.is_some(),
            (delta_cmd - delta_drv) * i_s,
        );
        self.stats
            .record_longitudinal(self.state.x[idx::V], self.last_brake_rac > 0.0);
        if self.record && self.step % self.config.telemetry_every.max(1) as u64 == 0 {
            let row = TelemetryRow::from(&self.snapshot());
            self.telemetry.push(row);
        }
        self.sample_sensors(&eval, demand);
        if let Some(est) = self.estimator.as_mut() {
            est.1.step(self.t, dt, delta_cmd);
        }

        let profile = override_angle.is_none() && open_loop;
        self.integrate(demand, &eval, delta_cmd, profile);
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

    /// The axle force demand and the (throttle, brake) it amounts to for the
    /// driver's command `cmd`: pedals or cruise control (held over the step,
    /// like a digital ECU), nothing with a held speed.
    fn longitudinal_demand(&mut self, cmd: &DriverCommand) -> (AxleForceDemand, f64, f64) {
        let p = self.model.params();
        let v = self.state.x[idx::V];
        if self.model.longitudinal() == Longitudinal::Held {
            (AxleForceDemand::default(), 0.0, 0.0)
        } else if cmd.pedals {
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
        }
    }

    /// The longitudinal demand after the brake system: the driver's or the
    /// cruise controller's brake share and the controller's brake demand
    /// (select-high) go through [`BrakeSystem::step`], the drive is derated
    /// by the controller's request in force, and the axle forces are those
    /// of the applied brake share ([`pedal_demand`]). While a controller
    /// brakes, the cruise set speed follows the speed down (the intervention
    /// cancels the cruise speed it would otherwise drive back to). With
    /// ideal brakes and no request the demand is unchanged (bit for bit).
    fn through_brakes(
        &mut self,
        cmd: &DriverCommand,
        demand: AxleForceDemand,
        throttle: f64,
        brake: f64,
    ) -> (AxleForceDemand, f64, f64) {
        let req = self.controller.brake_request();
        self.last_brake_rac = req.brake;
        self.last_derate = req.derate;
        let p = self.model.params();
        let v = self.state.x[idx::V];
        if self.model.longitudinal() == Longitudinal::Held {
            self.last_brake_forces = (0.0, 0.0);
            return (demand, throttle, brake);
        }
        if self.brakes.is_ideal() && !req.acts() {
            self.brakes.step(brake);
            self.last_brake_forces = brake_axle_forces(p, v, brake);
            return (demand, throttle, brake);
        }
        if req.brake > 0.0 && !cmd.pedals {
            self.v_set = self.v_set.min(v);
        }
        let applied = self.brakes.step(brake.max(req.brake));
        let throttle = throttle * (1.0 - req.derate.clamp(0.0, 1.0));
        self.last_brake_forces = brake_axle_forces(p, v, applied);
        (pedal_demand(p, v, throttle, applied), throttle, applied)
    }

    /// The sensor model's step, if one runs: it samples the plant at this
    /// instant when a sample is due, and a measurement that arrives now is
    /// recorded (while recording is on).
    fn sample_sensors(&mut self, eval: &ChassisEval, demand: AxleForceDemand) {
        let Some(sensors) = self.sensors.as_mut() else {
            return;
        };
        let x = &self.state.x;
        let truth = || PlantTruth {
            t: self.t,
            v: x[idx::V],
            beta: x[idx::BETA],
            r: x[idx::R],
            phi: x[idx::PHI],
            phi_dot: x[idx::PHI_DOT],
            phi_ddot: eval.phi_ddot,
            a_y: eval.a_y,
            a_x: eval.a_x,
            steering_wheel: self.last_cmd.steering_wheel_angle,
            delta_wheel: x[idx::XI1],
        };
        if let Some(m) = sensors.step(self.step, self.t, truth) {
            self.last_measurement = Some(m);
            if self.record {
                self.sensor_log.push(m);
            }
            if let Some(est) = self.estimator.as_mut() {
                let (ekf, actuator) = &mut **est;
                ekf.update(&m, demand);
                actuator.correct(m.t_sample, m.delta_wheel);
                if self.record {
                    self.estimate_log.push(ekf.last_record());
                }
            }
        }
    }

    /// The controller sample of this step (decision unit + calculation
    /// unit), if one is due, with the override episode it starts or ends;
    /// the divergence of the estimator if its estimate is no longer finite
    /// (the controller is then not asked).
    fn sample_controller(
        &mut self,
        delta_drv: f64,
        demand: AxleForceDemand,
    ) -> Option<super::Divergence> {
        let mut estimated;
        let mut input = SampleInput {
            t: self.t,
            state: &self.state,
            delta_drv,
            demand,
            load: self.told_load,
        };
        if let Some(est) = self.estimator.as_deref() {
            if !self.controller.due(self.step) {
                return None;
            }
            let (ekf, actuator) = est;
            let e = ekf.estimate_at(self.t, demand);
            if let Some(d) = super::divergence::check_estimate(
                &e,
                self.step,
                self.t,
                self.config.dt,
                self.model.params(),
            ) {
                return Some(d);
            }
            // Only what the ECU knows: the estimate, its actuator model;
            // position and heading are not estimated (no RAC reads them),
            // a lifted wheel is not detected (four wheels).
            estimated = VehicleState::new(0.0, 0.0, e.chassis.v);
            let x = &mut estimated.x;
            x[idx::BETA] = e.chassis.beta;
            x[idx::R] = e.chassis.r;
            x[idx::PHI] = e.chassis.phi;
            x[idx::PHI_DOT] = e.chassis.phi_dot;
            let [xi1, xi2, xi3] = actuator.state();
            x[idx::XI1] = xi1;
            x[idx::XI2] = xi2;
            x[idx::XI3] = xi3;
            input.state = &estimated;
            input.load = Some(e.load);
        }
        match self.controller.sample(self.step, &input) {
            Some(ModeChange::OverrideStart) => {
                self.stats.override_episodes += 1;
                self.events.push(Event::OverrideStart { t: self.t });
            }
            Some(ModeChange::OverrideEnd) => self.events.push(Event::OverrideEnd { t: self.t }),
            None => {}
        }
        None
    }

    /// One RK4 step of the plant from the chassis evaluation `eval` of this
    /// state, commanding `delta_cmd` \[rad]; with `open_loop_driver` and a
    /// driver that has a steering profile, the profile is evaluated at the
    /// stage times instead.
    fn integrate(
        &mut self,
        demand: AxleForceDemand,
        eval: &ChassisEval,
        delta_cmd: f64,
        open_loop_driver: bool,
    ) {
        let dt = self.config.dt;
        let t0 = self.t;
        let i_s = self.model.params().steering_ratio;
        if open_loop_driver && self.driver.steering_at(t0).is_some() {
            let driver = &self.driver;
            rk4_vehicle_with_eval(&self.model, &mut self.state, dt, demand, eval, |frac| {
                driver.steering_at(t0 + frac * dt).unwrap_or(0.0) / i_s
            });
        } else {
            rk4_vehicle_with_eval(&self.model, &mut self.state, dt, demand, eval, |_| {
                delta_cmd
            });
        }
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
                self.stats.on_wheel_lift(a_y);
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
    /// the deviation from the reference path, after each step
    /// ([`crate::world::contact`]).
    fn check_world(&mut self) {
        let x = &self.state.x;
        let pose = Pose::new(x[idx::X], x[idx::Y], x[idx::PSI]);
        for (i, py) in self.course.pylons.iter().enumerate() {
            if !self.stats.pylon_hit[i]
                && self.footprint.touches(pose, py)
                && self.stats.hit_pylon(i)
            {
                self.events.push(Event::PylonHit {
                    t: self.t,
                    index: i,
                });
            }
        }
        if self.footprint.off_road(pose, &self.course.road) && self.stats.off_road_step() {
            self.events.push(Event::LeftRoad { t: self.t });
        }
        self.stats
            .deviation((pose.y - self.course.reference_y(pose.x)).abs());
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
        let mut summary = self.stats.summary(RunInfo {
            scenario: &self.name,
            controller: self.controller.describe(),
            end: self.end,
            t: self.t,
            steps: self.step,
            dt: self.config.dt,
            divergence: self.divergence.as_deref(),
            events: &self.events,
        });
        summary.fmvss136 = self.fmvss136_verdict();
        summary
    }
}
