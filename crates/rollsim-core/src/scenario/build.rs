//! Validation of a parsed scenario and construction of its [`Simulation`].

use std::path::PathBuf;

use super::courses::{alternating_course, iso3888_1, iso3888_2};
use super::error::{locate_array_element, locate_key};
use super::{ControllerSpec, DriverKind, PylonLayout, Scenario, ScenarioError, ScenarioErrorKind};
use crate::control::SteeringController;
use crate::control::MIN_PREDICTION_STEP;
use crate::driver::{
    Driver, DriverPreset, Fishhook, JTurn, OpenLoopManoeuvre, ProfileDriver, RampSteer,
    SineWithDwell, SteeringProfile, StraightDriver, TwoPointDriver,
};
use crate::numfmt::Short;
use crate::sim::divergence::check_step_stability;
use crate::sim::limits::{MAX_T, MIN_DT};
use crate::sim::{SimConfig, Simulation};
use crate::vehicle::{
    ActuatorOrder, Longitudinal, Preset, VehicleModel, VehicleParams, VehicleState, G,
};
use crate::world::{lane_change_length_for, Course, PathPoint, Road};

/// Longest road \[m].
pub const MAX_ROAD_LENGTH: f64 = 1e6;
/// Most lanes.
pub const MAX_LANES: u32 = 1000;
/// Widest lane \[m].
pub const MAX_LANE_WIDTH: f64 = 100.0;
/// Largest steering-profile file \[bytes] (64 MiB).
pub const MAX_PROFILE_BYTES: u64 = 64 << 20;
/// Narrowest lane \[m] (the truck is 2.5 m wide; a narrower lane is no lane).
pub const MIN_LANE_WIDTH: f64 = 2.0;
/// Most pylons on a course (each is checked for contact every step).
pub const MAX_PYLONS: u64 = 10_000;
/// Largest steering-wheel angle limit `driver.max_angle_deg` \[deg] (10 turns).
pub const MAX_STEERING_WHEEL_DEG: f64 = 3600.0;
/// Largest steering-wheel rate \[deg/s].
pub const MAX_STEERING_RATE_DEG_S: f64 = 1e5;
/// Largest manoeuvre `scalar` (× the 0.3 g steering-wheel angle).
pub const MAX_SCALAR: f64 = 100.0;
/// Largest relative plant error of `[plant]` (exclusive).
pub const MAX_PLANT_ERROR: f64 = 0.9;

impl Scenario {
    /// Checks every range that serde cannot: the same checks as
    /// [`VehicleParams::validate`], [`ControllerSpec::validate`] and
    /// [`SimConfig::validate`] (located in the file), the course, the
    /// driver, and RK4 stability of the step (see [`crate::sim::divergence`]).
    pub(crate) fn validate(&self) -> Result<(), ScenarioError> {
        let f = &self.file;
        let params = self.vehicle_params()?;
        self.actuator_order()?;
        let bad = |section: &str, key: &str, v: f64, allowed: &str| -> ScenarioError {
            self.error(
                section,
                key,
                format!("{} is not allowed: {allowed}", Short(v)),
            )
        };
        let within = |section: &str, key: &str, v: f64, lo: f64, hi: f64, allowed: &str| {
            if v > lo && v <= hi {
                Ok(())
            } else {
                Err(bad(section, key, v, allowed))
            }
        };
        // The name names the output folder (`out/<name>/`): one safe path component.
        if let Some(name) = &f.name {
            if let Err(why) = check_name(name) {
                return Err(self.error("", "name", why));
            }
        }
        // Road.
        within(
            "road",
            "length",
            f.road.length,
            0.0,
            MAX_ROAD_LENGTH,
            "must be in (0, 1e6] m",
        )?;
        if !(f.road.lane_width >= MIN_LANE_WIDTH && f.road.lane_width <= MAX_LANE_WIDTH) {
            return Err(bad(
                "road",
                "lane_width",
                f.road.lane_width,
                "must be in [2, 100] m (a narrower lane holds no truck)",
            ));
        }
        if f.road.lanes == 0 || f.road.lanes > MAX_LANES {
            return Err(bad(
                "road",
                "lanes",
                f.road.lanes as f64,
                "must be in [1, 1000]",
            ));
        }
        // Initial state.
        if f.initial.lane >= f.road.lanes {
            return Err(self.error(
                "initial",
                "lane",
                format!(
                    "lane {} does not exist: lanes are 0..{} (0 = right)",
                    f.initial.lane,
                    f.road.lanes - 1
                ),
            ));
        }
        if !(0.0..=200.0).contains(&f.initial.speed_kmh) {
            return Err(bad(
                "initial",
                "speed_kmh",
                f.initial.speed_kmh,
                "must be in [0, 200] km/h",
            ));
        }
        let road = self.road();
        if !(f.initial.x >= 0.0 && f.initial.x < f.road.length) {
            return Err(bad(
                "initial",
                "x",
                f.initial.x,
                &format!("must be in [0, road.length = {}) m", Short(f.road.length)),
            ));
        }
        if let Some(y) = f.initial.y {
            if !(y > road.right_edge() && y < road.left_edge()) {
                return Err(bad(
                    "initial",
                    "y",
                    y,
                    &format!(
                        "must be on the road, in ({}, {}) m",
                        Short(road.right_edge()),
                        Short(road.left_edge())
                    ),
                ));
            }
        }
        // Integration and end.
        let cfg = self.sim_config();
        cfg.validate().map_err(|e| {
            let (section, key) = match e.field {
                "t_max" => ("end", "t_max"),
                "telemetry_every" => ("sim", "telemetry_every"),
                "controller_delay_samples" => ("sim", "controller_delay_samples"),
                _ => ("sim", "dt"),
            };
            bad(section, key, e.value, &e.allowed)
        })?;
        if let Some(x_end) = f.end.x_end {
            if !(x_end > f.initial.x && x_end <= f.road.length) {
                return Err(bad(
                    "end",
                    "x_end",
                    x_end,
                    &format!(
                        "must be beyond initial.x = {} m and within the road (≤ road.length = {} m)",
                        Short(f.initial.x),
                        Short(f.road.length)
                    ),
                ));
            }
        }
        // Pylons.
        let pl = &f.pylons;
        within(
            "pylons",
            "radius",
            pl.radius,
            0.0,
            10.0,
            "must be in (0, 10] m",
        )?;
        within(
            "pylons",
            "height",
            pl.height,
            0.0,
            10.0,
            "must be in (0, 10] m",
        )?;
        match pl.layout {
            PylonLayout::Alternating if f.road.lanes < 2 => {
                return Err(self.error_of(
                    ScenarioErrorKind::Conflict,
                    "road",
                    "lanes",
                    "the alternating course blocks one lane and changes to another: it needs `lanes` ≥ 2",
                ));
            }
            PylonLayout::Alternating => {
                within(
                    "pylons",
                    "spacing",
                    pl.spacing,
                    0.0,
                    MAX_ROAD_LENGTH,
                    "must be in (0, 1e6] m",
                )?;
                if pl.first_blocked_lane >= f.road.lanes {
                    return Err(self.error(
                        "pylons",
                        "first_blocked_lane",
                        format!("must be < lanes ({})", f.road.lanes),
                    ));
                }
                let n = pl.groups as u64 * pl.cones_per_group as u64;
                if n > MAX_PYLONS {
                    return Err(self.error(
                        "pylons",
                        "groups",
                        format!(
                            "{} groups × {} cones = {n} pylons; at most {MAX_PYLONS} on a course",
                            pl.groups, pl.cones_per_group
                        ),
                    ));
                }
            }
            PylonLayout::Points => {
                if pl.points.len() as u64 > MAX_PYLONS {
                    return Err(self.error(
                        "pylons",
                        "points",
                        format!(
                            "{} pylons; at most {MAX_PYLONS} on a course",
                            pl.points.len()
                        ),
                    ));
                }
            }
            PylonLayout::Iso3888_1 | PylonLayout::Iso3888_2 => {
                if let Some(b) = pl.vehicle_width {
                    within(
                        "pylons",
                        "vehicle_width",
                        b,
                        0.0,
                        20.0,
                        "must be in (0, 20] m",
                    )?;
                }
            }
            PylonLayout::None => {}
        }
        // Every pylon on the road's length (a course past the road's end, or
        // before its start, is not the course the file describes).
        let key = match pl.layout {
            PylonLayout::Points => "points",
            PylonLayout::Alternating => "first_x",
            _ => "start_x",
        };
        if let Some(p) = self
            .course()?
            .pylons
            .iter()
            .find(|p| !(p.x >= 0.0 && p.x <= f.road.length))
        {
            return Err(self.error(
                "pylons",
                key,
                format!(
                    "a pylon at x = {} m is off the road's length [0, {}] m (road.length)",
                    Short(p.x),
                    Short(f.road.length)
                ),
            ));
        }
        // Driver.
        let d = &f.driver;
        if d.kind != DriverKind::Profile && (d.file.is_some() || !d.points.is_empty()) {
            let key = if d.file.is_some() { "file" } else { "points" };
            return Err(self.error_of(
                ScenarioErrorKind::NotApplicable,
                "driver",
                key,
                format!(
                    "a `{}` driver takes no profile: `{key}` belongs to `kind = \"profile\"`",
                    d.kind.name()
                ),
            ));
        }
        if !d.points.is_empty() && d.file.is_some() {
            return Err(self.error_of(
                ScenarioErrorKind::Conflict,
                "driver",
                "file",
                "give the profile as `points` or as `file`, not both",
            ));
        }
        if DriverPreset::from_name(&d.preset).is_none() {
            let names: Vec<&str> = DriverPreset::ALL.iter().map(|p| p.0).collect();
            return Err(self.error(
                "driver",
                "preset",
                format!(
                    "unknown driver preset `{}`: allowed are {}",
                    d.preset,
                    names.join(", ")
                ),
            ));
        }
        for (key, value, _) in d.two_point_keys() {
            let Some(v) = value else { continue };
            let (lo_ok, hi, allowed) = match key {
                "k_far" | "k_near" | "k_integral" => (v >= 0.0, 100.0, "must be in [0, 100]"),
                "near_distance" | "min_preview" => (v > 0.0, 1000.0, "must be in (0, 1000] m"),
                "preview_time" | "lag" => (v > 0.0, 10.0, "must be in (0, 10] s"),
                "max_rate_deg_s" => (v > 0.0, MAX_STEERING_RATE_DEG_S, "must be in (0, 1e5] °/s"),
                _ => (v > 0.0, MAX_STEERING_WHEEL_DEG, "must be in (0, 3600] °"),
            };
            if !(lo_ok && v <= hi) {
                return Err(bad("driver", key, v, allowed));
            }
        }
        if let Some(l) = d.lane_change_length {
            within(
                "driver",
                "lane_change_length",
                l,
                0.0,
                1000.0,
                "must be in (0, 1000] m",
            )?;
        }
        within(
            "driver",
            "lane_change_max_g",
            d.lane_change_max_g,
            0.0,
            1.0,
            "must be in (0, 1] g",
        )?;
        if !(0.0..=1000.0).contains(&d.lane_change_lead) {
            return Err(bad(
                "driver",
                "lane_change_lead",
                d.lane_change_lead,
                "must be in [0, 1000] m",
            ));
        }
        let max_angle_deg = d.steering_wheel_limit_deg();
        within(
            "driver",
            "frequency",
            d.frequency,
            0.0,
            100.0,
            "must be in (0, 100] Hz",
        )?;
        if let Some(r) = d.rate_deg_s {
            within(
                "driver",
                "rate_deg_s",
                r,
                0.0,
                MAX_STEERING_RATE_DEG_S,
                "must be in (0, 1e5] °/s",
            )?;
        }
        if !(0.0..=MAX_T).contains(&d.start) {
            return Err(bad("driver", "start", d.start, "must be in [0, 3600] s"));
        }
        if let Some(w) = d.dwell {
            if !(0.0..=MAX_T).contains(&w) {
                return Err(bad("driver", "dwell", w, "must be in [0, 3600] s"));
            }
        }
        if let Some(a) = d.reversal_after {
            if !(0.0..=MAX_T).contains(&a) {
                return Err(bad("driver", "reversal_after", a, "must be in [0, 3600] s"));
            }
        }
        within(
            "driver",
            "reversal_roll_rate_deg_s",
            d.reversal_roll_rate_deg_s,
            0.0,
            1e4,
            "must be in (0, 1e4] °/s",
        )?;
        if let Some(s) = d.scalar {
            if s.abs() > MAX_SCALAR {
                return Err(bad("driver", "scalar", s, "must be within ±100"));
            }
        }
        let manoeuvre = matches!(
            d.kind,
            DriverKind::RampSteer
                | DriverKind::JTurn
                | DriverKind::Fishhook
                | DriverKind::SineWithDwell
        );
        if let (true, Some(a)) = (manoeuvre, d.amplitude_deg) {
            if a.abs() > max_angle_deg {
                return Err(bad(
                    "driver",
                    "amplitude_deg",
                    a,
                    &format!(
                        "must be within the steering-wheel limit ±max_angle_deg = ±{}°",
                        Short(max_angle_deg)
                    ),
                ));
            }
        }
        if d.kind == DriverKind::RampSteer && !(d.max_deg > 0.0 && d.max_deg <= max_angle_deg) {
            return Err(bad(
                "driver",
                "max_deg",
                d.max_deg,
                &format!("must be in (0, max_angle_deg = {}]°", Short(max_angle_deg)),
            ));
        }
        if d.kind == DriverKind::Profile && d.points.is_empty() && d.file.is_none() {
            return Err(self.error("driver", "kind", "a `profile` driver needs `points = [[t_s, steer_deg], ...]` or `file = \"profile.csv\"`"));
        }
        // Controller.
        f.controller
            .validate()
            .map_err(|e| bad("controller", e.field, e.value, &e.allowed))?;
        // The controller samples every k physics steps: Δt must be k·dt.
        if let Some(sp) = f.controller.sample_period() {
            let k = (sp / f.sim.dt).round();
            if k < 1.0 || (k * f.sim.dt - sp).abs() > 1e-9 * sp {
                return Err(self.error_of(
                    ScenarioErrorKind::Conflict,
                    "controller",
                    "sample_period",
                    format!(
                        "{} s is not a whole multiple of sim.dt = {} s: the controller samples every k physics steps (e.g. {} s)",
                        Short(sp),
                        Short(f.sim.dt),
                        crate::numfmt::Sig(k.max(1.0) * f.sim.dt)
                    ),
                ));
            }
        }
        // RK4 stability of the plant at dt and of the predictive RAC's model at its step.
        check_step_stability(&params, f.sim.dt, MIN_DT).map_err(|e| {
            let (section, key) = self.blame("vehicle", e.involves, "sim", "dt");
            self.error(section, key, e.to_string())
        })?;
        if let ControllerSpec::RacPredictive(p) = &f.controller {
            check_step_stability(&params, p.prediction_step, MIN_PREDICTION_STEP).map_err(|e| {
                self.error(
                    "controller",
                    "prediction_step",
                    format!("the predictive RAC's model: {e}"),
                )
            })?;
        }
        // The plant's errors and the plant they make.
        for (key, e) in f.plant.errors() {
            if !(e > -MAX_PLANT_ERROR && e < MAX_PLANT_ERROR) {
                return Err(bad(
                    "plant",
                    key,
                    e,
                    "must be in (-0.9, 0.9) (a relative error)",
                ));
            }
        }
        if !f.plant.is_empty() {
            let plant = self.plant_params()?;
            check_step_stability(&plant, f.sim.dt, MIN_DT).map_err(|e| {
                self.error(
                    "sim",
                    "dt",
                    format!("the plant with its [plant] errors: {e}"),
                )
            })?;
        }
        // The profile must load too.
        if d.kind == DriverKind::Profile {
            self.profile()?;
        }
        Ok(())
    }

    /// Of the `involves` fields of a violated condition, the one the file
    /// sets last (by line), else `(default_section, default_key)`.
    fn blame<'a>(
        &self,
        section: &'a str,
        involves: &[&'a str],
        default_section: &'a str,
        default_key: &'a str,
    ) -> (&'a str, &'a str) {
        involves
            .iter()
            .filter_map(|k| locate_key(&self.text, section, k).map(|loc| (loc.0, *k)))
            .max_by_key(|(line, _)| *line)
            .map(|(_, k)| (section, k))
            .unwrap_or((default_section, default_key))
    }

    /// The steering actuator's order (`vehicle.actuator_order`, default 3).
    pub fn actuator_order(&self) -> Result<ActuatorOrder, ScenarioError> {
        match self.file.vehicle.actuator_order {
            None => Ok(ActuatorOrder::Third),
            Some(n) => ActuatorOrder::from_number(n).ok_or_else(|| {
                self.error(
                    "vehicle",
                    "actuator_order",
                    format!("{n} is not allowed: must be 2 or 3"),
                )
            }),
        }
    }

    /// The vehicle parameters: preset plus overrides, validated.
    pub fn vehicle_params(&self) -> Result<VehicleParams, ScenarioError> {
        let v = &self.file.vehicle;
        let mut p = v.preset.unwrap_or(Preset::Truck).params();
        v.apply_to(&mut p);
        p.validate().map_err(|e| {
            let (_, field) = self.blame("vehicle", e.involves, "vehicle", e.field);
            let value = p.field(field).unwrap_or(e.value);
            self.error(
                "vehicle",
                field,
                format!("{} is not allowed: {}", Short(value), e.allowed),
            )
        })?;
        Ok(p)
    }

    /// How the speed evolves (`[vehicle] longitudinal`, default `cruise`).
    pub fn longitudinal(&self) -> Longitudinal {
        self.file.vehicle.longitudinal
    }

    /// The simulated plant's parameters: [`Self::vehicle_params`] with the
    /// `[plant]` errors applied (the same without them), validated.
    pub fn plant_params(&self) -> Result<VehicleParams, ScenarioError> {
        let mut p = self.vehicle_params()?;
        let errors = self.file.plant.errors();
        if errors.is_empty() {
            return Ok(p);
        }
        p.apply_relative_errors(errors.iter().copied());
        p.validate().map_err(|e| {
            self.error(
                "plant",
                e.field,
                format!(
                    "the plant with its errors is not valid: {} is not allowed: {}",
                    Short(e.value),
                    e.allowed
                ),
            )
        })?;
        Ok(p)
    }

    /// The road.
    pub fn road(&self) -> Road {
        let r = &self.file.road;
        Road {
            length: r.length,
            lanes: r.lanes,
            lane_width: r.lane_width,
        }
    }

    /// Start position (x, y).
    pub fn start_position(&self) -> (f64, f64) {
        let i = &self.file.initial;
        (i.x, i.y.unwrap_or_else(|| self.road().lane_center(i.lane)))
    }

    /// Length of a lane change on the reference path \[m]: `lane_change_length`,
    /// or the shortest cycloid lane change over one lane width whose peak
    /// lateral acceleration at the initial speed is `lane_change_max_g`.
    pub fn lane_change_length(&self) -> f64 {
        let f = &self.file;
        f.driver.lane_change_length.unwrap_or_else(|| {
            lane_change_length_for(
                f.road.lane_width,
                self.initial_speed(),
                f.driver.lane_change_max_g * G,
            )
        })
    }

    /// The course: road, pylons and reference path.
    pub fn course(&self) -> Result<Course, ScenarioError> {
        let f = &self.file;
        let road = self.road();
        let pl = &f.pylons;
        let (_, y0) = self.start_position();
        let b = match pl.vehicle_width {
            Some(b) => b,
            None => self.vehicle_params()?.width,
        };
        let (pylons, mut path) = match pl.layout {
            PylonLayout::Alternating => alternating_course(
                &road,
                f.initial.lane,
                pl.first_x,
                pl.spacing,
                pl.groups,
                pl.cones_per_group,
                pl.first_blocked_lane,
                pl.radius,
                pl.height,
                self.lane_change_length(),
                f.driver.lane_change_lead,
            ),
            PylonLayout::Iso3888_1 => iso3888_1(pl.start_x, y0, b, pl.radius, pl.height),
            PylonLayout::Iso3888_2 => iso3888_2(pl.start_x, y0, b, pl.radius, pl.height),
            PylonLayout::Points => (
                pl.points
                    .iter()
                    .map(|&[x, y]| crate::world::Pylon {
                        x,
                        y,
                        radius: pl.radius,
                        height: pl.height,
                    })
                    .collect(),
                vec![PathPoint { x: 0.0, y: y0 }],
            ),
            PylonLayout::None => (Vec::new(), vec![PathPoint { x: 0.0, y: y0 }]),
        };
        if path.is_empty() {
            path.push(PathPoint { x: 0.0, y: y0 });
        }
        Ok(Course { road, pylons, path })
    }

    /// The files the run reads besides the scenario (the profile of a
    /// `profile` driver), resolved against the scenario's folder.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let d = &self.file.driver;
        match (&d.kind, &d.file) {
            (DriverKind::Profile, Some(file)) => vec![self.relative(file)],
            _ => Vec::new(),
        }
    }

    fn profile(&self) -> Result<SteeringProfile, ScenarioError> {
        let d = &self.file.driver;
        let max_angle = d.steering_wheel_limit_deg().to_radians();
        if let Some(file) = &d.file {
            let path = self.relative(file);
            let text = super::read_bounded(&path, MAX_PROFILE_BYTES).map_err(|e| {
                let e = match e {
                    super::BoundedReadError::Io(e) => e.to_string(),
                    super::BoundedReadError::TooLarge => {
                        format!("larger than {} MiB", MAX_PROFILE_BYTES >> 20)
                    }
                };
                self.error(
                    "driver",
                    "file",
                    format!("cannot read the profile `{}`: {e}", path.display()),
                )
            })?;
            SteeringProfile::from_csv_limited(&text, max_angle)
                .map_err(|e| self.error("driver", "file", format!("{}: {e}", path.display())))
        } else {
            let pts = d
                .points
                .iter()
                .map(|&[t, deg]| (t, deg.to_radians()))
                .collect();
            SteeringProfile::new_limited(pts, max_angle).map_err(|e| {
                let mut err = self.error("driver", "points", e.to_string());
                if let Some(i) = e.point_index() {
                    if let Some((l, c)) = locate_array_element(&self.text, "driver", "points", i) {
                        err.line = Some(l);
                        err.column = Some(c);
                    }
                }
                err
            })
        }
    }

    fn relative(&self, file: &str) -> PathBuf {
        let p = PathBuf::from(file);
        if p.is_absolute() {
            p
        } else {
            self.path.parent().map(|d| d.join(&p)).unwrap_or(p)
        }
    }

    /// Initial speed \[m/s].
    pub fn initial_speed(&self) -> f64 {
        self.file.initial.speed_kmh / 3.6
    }

    /// Steering-wheel amplitude \[rad] of a manoeuvre: `amplitude_deg`, or
    /// `scalar` × the angle that gives 0.3 g in a slow ramp, or the default scalar.
    fn amplitude(&self, model: &VehicleModel, default_scalar: f64) -> f64 {
        let d = &self.file.driver;
        if let Some(a) = d.amplitude_deg {
            return a.to_radians();
        }
        let scalar = d.scalar.unwrap_or(default_scalar);
        scalar * steer_for_lateral_acceleration(model, self.initial_speed(), 0.3 * G)
    }

    /// Builds the driver.
    pub fn driver(&self, model: &VehicleModel) -> Result<Box<dyn Driver>, ScenarioError> {
        let d = &self.file.driver;
        let p = model.params();
        let rate = |default: f64| d.rate_deg_s.unwrap_or(default).to_radians();
        Ok(match d.kind {
            DriverKind::PathFollower => Box::new(TwoPointDriver::new(
                d.two_point_params()
                    .ok_or_else(|| self.error("driver", "preset", "unknown driver preset"))?,
                p.steering_ratio,
                self.course()?.path,
            )),
            DriverKind::Profile => Box::new(ProfileDriver {
                profile: self.profile()?,
            }),
            DriverKind::RampSteer => Box::new(OpenLoopManoeuvre::Ramp(RampSteer {
                start: d.start,
                rate: rate(10.0) * d.amplitude_deg.map(f64::signum).unwrap_or(1.0),
                max_angle: d.max_deg.to_radians(),
            })),
            DriverKind::JTurn => Box::new(OpenLoopManoeuvre::JTurn(JTurn {
                start: d.start,
                rate: rate(1000.0),
                amplitude: self.amplitude(model, 8.0),
            })),
            DriverKind::SineWithDwell => {
                Box::new(OpenLoopManoeuvre::SineWithDwell(SineWithDwell {
                    start: d.start,
                    frequency: d.frequency,
                    amplitude: self.amplitude(model, 5.0),
                    dwell: d.dwell.unwrap_or(0.5),
                }))
            }
            DriverKind::Fishhook => Box::new(Fishhook::new(
                d.start,
                rate(720.0),
                self.amplitude(model, 6.5),
                d.reversal_roll_rate_deg_s.to_radians(),
                d.dwell.unwrap_or(3.0),
                d.reversal_after,
            )),
            DriverKind::Straight => Box::new(StraightDriver),
        })
    }

    /// Builds the controller with the nominal `model` (`None` for `kind = "none"`).
    pub fn controller(
        &self,
        model: &VehicleModel,
    ) -> Result<Option<Box<dyn SteeringController>>, ScenarioError> {
        self.file
            .controller
            .build(model)
            .map_err(|e| self.error("controller", e.field(), e.to_string()))
    }

    /// The scenario's own vehicle with its longitudinal mode and actuator:
    /// the nominal model that the driver and the controller use.
    pub fn nominal_model(&self) -> Result<VehicleModel, ScenarioError> {
        Ok(VehicleModel::new(self.vehicle_params()?)
            .map_err(|e| self.error("vehicle", e.field, e.to_string()))?
            .with_longitudinal(self.longitudinal())
            .with_actuator_order(self.actuator_order()?))
    }

    /// What building this scenario will compute first, when that takes
    /// seconds: rac-continuous without `u_bound` on a vehicle whose U is not
    /// tabled runs design step 2 (5–40 s in release). `None`: nothing slow.
    pub fn pending_design(&self) -> Result<Option<String>, ScenarioError> {
        let ControllerSpec::RacContinuous(p) = &self.file.controller else {
            return Ok(None);
        };
        if p.u_bound.is_some() {
            return Ok(None);
        }
        let model = self.nominal_model()?;
        Ok(
            (!crate::control::rac_continuous::u_bound_is_ready(&model, p.epsilon)).then(|| {
                "rac-continuous: designing the braking bound U for this vehicle (design step 2, \
             5–40 s; `rollsim design --controller rac-continuous` prints it, \
             `controller.u_bound` skips it)"
                    .to_string()
            }),
        )
    }

    /// The simulation configuration.
    pub fn sim_config(&self) -> SimConfig {
        let f = &self.file;
        SimConfig {
            dt: f.sim.dt,
            t_max: f.end.t_max,
            x_end: f.end.x_end.unwrap_or(f.road.length),
            stop_on_wheel_lift: f.end.stop_on_wheel_lift,
            telemetry_every: f.sim.telemetry_every,
            controller_delay_samples: f.sim.controller_delay_samples,
        }
    }

    /// Builds the simulation with the scenario's own vehicle as the nominal
    /// model and, as the plant, the same with its `[plant]` errors.
    pub fn build(&self) -> Result<Simulation, ScenarioError> {
        let params = self.plant_params()?;
        self.build_with_plant(params)
    }

    /// Builds the simulation with `plant` parameters for the plant while the
    /// driver and controller keep the scenario's nominal model (parameter-error studies).
    pub fn build_with_plant(&self, plant: VehicleParams) -> Result<Simulation, ScenarioError> {
        let longitudinal = self.longitudinal();
        let order = self.actuator_order()?;
        let nominal = self.nominal_model()?;
        let plant = VehicleModel::new(plant)
            .map_err(|e| self.error("vehicle", e.field, e.to_string()))?
            .with_longitudinal(longitudinal)
            .with_actuator_order(order);
        let driver = self.driver(&nominal)?;
        let controller = self.controller(&nominal)?;
        let (x, y) = self.start_position();
        let initial = VehicleState::new(x, y, self.initial_speed());
        Ok(Simulation::new(
            self.name(),
            plant,
            initial,
            self.course()?,
            driver,
            controller,
            self.sim_config(),
        ))
    }
}

/// Longest scenario name \[characters].
pub const MAX_NAME_CHARS: usize = 100;

/// A scenario name is one safe path component (it names `out/<name>/`):
/// 1 to 100 characters of letters, digits, `-`, `_`, `.`, `+`, not starting
/// with `.` or `-`. `Err` says why not.
pub fn check_name(name: &str) -> Result<(), String> {
    let allowed = "a name is one folder name: 1 to 100 letters, digits, `-`, `_`, `.` or `+`, not starting with `.` or `-`";
    let ok = !name.is_empty()
        && name.chars().count() <= MAX_NAME_CHARS
        && !name.starts_with(['.', '-'])
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | '.' | '+'));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "`{}` is not allowed: {allowed}",
            name.escape_debug()
        ))
    }
}

/// Steering-wheel angle \[rad] at which a slow ramp steer (10 °/s at the wheel)
/// at speed `v` first reaches lateral acceleration `a_y` (the manoeuvres'
/// 0.3 g calibration, NHTSA style). Falls back to the linear closed form if
/// the ramp never gets there.
pub fn steer_for_lateral_acceleration(model: &VehicleModel, v: f64, a_y: f64) -> f64 {
    let p = model.params();
    let linear =
        p.steering_ratio * (p.wheelbase() + p.understeer_k() * v * v) * a_y / (v * v).max(1.0);
    // Beyond the steering-wheel angle that saturates the actuator (i_s ξ1,max)
    // steering changes nothing: the ramp stops there, which bounds its work
    // (at walking pace the linear estimate is tens of radians).
    let saturating = 1.05 * p.steering_ratio * p.xi_max;
    let ramp = OpenLoopManoeuvre::Ramp(RampSteer {
        start: 0.5,
        rate: 10f64.to_radians(),
        max_angle: (8.0 * linear.abs().max(0.1)).min(saturating),
    });
    let course = Course {
        road: Road {
            length: 1e6,
            lanes: 1,
            lane_width: 1e3,
        },
        pylons: Vec::new(),
        path: Vec::new(),
    };
    let t_max = 0.5 + ramp.at(1e9).abs() / 10f64.to_radians() + 1.0;
    let mut sim = Simulation::new(
        "calibration",
        model.clone(),
        VehicleState::new(0.0, 0.0, v),
        course,
        Box::new(ramp),
        None,
        SimConfig {
            dt: 2e-3,
            t_max,
            ..SimConfig::default()
        },
    );
    sim.set_recording(false);
    while !sim.is_finished() {
        sim.step();
        let s = sim.snapshot();
        if s.a_y.abs() >= a_y {
            return s.steering_wheel_driver;
        }
    }
    linear
}
