//! Validation of a parsed scenario and construction of its [`Simulation`].

use std::path::PathBuf;

use super::courses::{alternating_course, iso3888_1, iso3888_2};
use super::{ControllerSection, Scenario, ScenarioError};
use crate::control::{EpsilonSpec, RacDiscrete, RacPredictive, SteeringController};
use crate::driver::{
    Driver, DriverPreset, Fishhook, JTurn, OpenLoopManoeuvre, ProfileDriver, RampSteer,
    SineWithDwell, SteeringProfile, StraightDriver, TwoPointDriver,
};
use crate::sim::{SimConfig, Simulation};
use crate::vehicle::{Preset, VehicleModel, VehicleParams, VehicleState, G};
use crate::world::{lane_change_length_for, Course, PathPoint, Road};

/// Driver kinds a scenario may name.
pub const DRIVER_KINDS: [&str; 7] = [
    "straight",
    "path-follower",
    "profile",
    "ramp-steer",
    "j-turn",
    "fishhook",
    "sine-with-dwell",
];
/// Pylon layouts a scenario may name.
pub const PYLON_LAYOUTS: [&str; 5] = ["none", "points", "alternating", "iso3888-1", "iso3888-2"];

impl Scenario {
    /// Checks every range that serde cannot.
    pub(crate) fn validate(&self) -> Result<(), ScenarioError> {
        let f = &self.file;
        self.vehicle_params()?;
        let pos = |section: &str, key: &str, v: f64| -> Result<(), ScenarioError> {
            if v > 0.0 {
                Ok(())
            } else {
                Err(self.error(section, key, format!("{v} is not allowed: must be > 0")))
            }
        };
        pos("road", "length", f.road.length)?;
        pos("road", "lane_width", f.road.lane_width)?;
        if f.road.lanes == 0 {
            return Err(self.error("road", "lanes", "0 is not allowed: must be ≥ 1"));
        }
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
            return Err(self.error(
                "initial",
                "speed_kmh",
                format!(
                    "{} is not allowed: must be in [0, 200] km/h",
                    f.initial.speed_kmh
                ),
            ));
        }
        if !(f.sim.dt > 0.0 && f.sim.dt <= 0.01) {
            return Err(self.error(
                "sim",
                "dt",
                format!("{} is not allowed: must be in (0, 0.01] s", f.sim.dt),
            ));
        }
        if f.sim.telemetry_every == 0 {
            return Err(self.error("sim", "telemetry_every", "0 is not allowed: must be ≥ 1"));
        }
        pos("end", "t_max", f.end.t_max)?;
        if f.end.t_max > 3600.0 {
            return Err(self.error("end", "t_max", "must be ≤ 3600 s"));
        }
        pos("pylons", "radius", f.pylons.radius)?;
        pos("pylons", "height", f.pylons.height)?;
        if !PYLON_LAYOUTS.contains(&f.pylons.layout.as_str()) {
            return Err(self.error(
                "pylons",
                "layout",
                format!(
                    "unknown layout `{}`: allowed are {}",
                    f.pylons.layout,
                    PYLON_LAYOUTS.join(", ")
                ),
            ));
        }
        if f.pylons.layout == "alternating" {
            pos("pylons", "spacing", f.pylons.spacing)?;
            if f.pylons.first_blocked_lane >= f.road.lanes {
                return Err(self.error(
                    "pylons",
                    "first_blocked_lane",
                    format!("must be < lanes ({})", f.road.lanes),
                ));
            }
        }
        let d = &f.driver;
        if !DRIVER_KINDS.contains(&d.kind.as_str()) {
            return Err(self.error(
                "driver",
                "kind",
                format!(
                    "unknown driver `{}`: allowed are {}",
                    d.kind,
                    DRIVER_KINDS.join(", ")
                ),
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
            if key.starts_with("k_") {
                if v < 0.0 {
                    return Err(self.error(
                        "driver",
                        key,
                        format!("{v} is not allowed: must be ≥ 0"),
                    ));
                }
            } else {
                pos("driver", key, v)?;
            }
        }
        if let Some(l) = d.lane_change_length {
            pos("driver", "lane_change_length", l)?;
        }
        if !(d.lane_change_max_g > 0.0 && d.lane_change_max_g <= 1.0) {
            return Err(self.error(
                "driver",
                "lane_change_max_g",
                format!(
                    "{} is not allowed: must be in (0, 1] g",
                    d.lane_change_max_g
                ),
            ));
        }
        if d.lane_change_lead < 0.0 {
            return Err(self.error("driver", "lane_change_lead", "must be ≥ 0 m"));
        }
        pos("driver", "frequency", d.frequency)?;
        if let Some(r) = d.rate_deg_s {
            pos("driver", "rate_deg_s", r)?;
        }
        if let Some(w) = d.dwell {
            if w < 0.0 {
                return Err(self.error("driver", "dwell", "must be ≥ 0 s"));
            }
        }
        if d.kind == "profile" && d.points.is_empty() && d.file.is_none() {
            return Err(self.error("driver", "kind", "a `profile` driver needs `points = [[t_s, steer_deg], ...]` or `file = \"profile.csv\"`"));
        }
        match &f.controller {
            ControllerSection::None => {}
            ControllerSection::RacDiscrete(p) => {
                if !(p.sample_period > 0.0 && p.sample_period <= 0.1) {
                    return Err(self.error("controller", "sample_period", "must be in (0, 0.1] s"));
                }
                if let EpsilonSpec::Value(e) = p.epsilon {
                    if !(e > 0.0 && e < 1.0) {
                        return Err(self.error(
                            "controller",
                            "epsilon",
                            format!("{e} is not allowed: must be in (0, 1) or \"theorem2\""),
                        ));
                    }
                }
            }
            ControllerSection::RacPredictive(p) => {
                if !(p.sample_period > 0.0 && p.sample_period <= 0.1) {
                    return Err(self.error("controller", "sample_period", "must be in (0, 0.1] s"));
                }
                if !(p.epsilon > 0.0 && p.epsilon < 1.0) {
                    return Err(self.error(
                        "controller",
                        "epsilon",
                        format!("{} is not allowed: must be in (0, 1)", p.epsilon),
                    ));
                }
                if !(p.horizon > 0.0 && p.horizon <= 5.0) {
                    return Err(self.error("controller", "horizon", "must be in (0, 5] s"));
                }
                if !(p.max_steps_per_sample >= 10 && p.max_steps_per_sample <= 100_000) {
                    return Err(self.error(
                        "controller",
                        "max_steps_per_sample",
                        format!(
                            "{} is not allowed: must be in [10, 100000]",
                            p.max_steps_per_sample
                        ),
                    ));
                }
                if !(0.0..0.5).contains(&p.robust_box) {
                    return Err(self.error(
                        "controller",
                        "robust_box",
                        format!("{} is not allowed: must be in [0, 0.5)", p.robust_box),
                    ));
                }
                if !(p.prediction_step > 0.0 && p.prediction_step <= p.horizon) {
                    return Err(self.error(
                        "controller",
                        "prediction_step",
                        "must be > 0 and ≤ horizon",
                    ));
                }
            }
        }
        // The profile must load too.
        if d.kind == "profile" {
            self.profile()?;
        }
        Ok(())
    }

    /// The vehicle parameters: preset plus overrides, validated.
    pub fn vehicle_params(&self) -> Result<VehicleParams, ScenarioError> {
        let v = &self.file.vehicle;
        let preset_name = v.preset.as_deref().unwrap_or("truck");
        let preset = Preset::from_name(preset_name).ok_or_else(|| {
            let names: Vec<&str> = Preset::ALL.iter().map(|p| p.0).collect();
            self.error(
                "vehicle",
                "preset",
                format!(
                    "unknown preset `{preset_name}`: allowed are {}",
                    names.join(", ")
                ),
            )
        })?;
        let mut p = preset.params();
        for (name, value) in v.overrides() {
            if let Some(slot) = p.field_mut(name) {
                *slot = value;
            }
        }
        p.validate().map_err(|e| {
            self.error(
                "vehicle",
                e.field,
                format!("{} is not allowed: {}", e.value, e.allowed),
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
        let (pylons, mut path) = match pl.layout.as_str() {
            "alternating" => alternating_course(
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
            "iso3888-1" => iso3888_1(pl.start_x, y0, b, pl.radius, pl.height),
            "iso3888-2" => iso3888_2(pl.start_x, y0, b, pl.radius, pl.height),
            "points" => (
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
            _ => (Vec::new(), vec![PathPoint { x: 0.0, y: y0 }]),
        };
        if path.is_empty() {
            path.push(PathPoint { x: 0.0, y: y0 });
        }
        Ok(Course { road, pylons, path })
    }

    fn profile(&self) -> Result<SteeringProfile, ScenarioError> {
        let d = &self.file.driver;
        if let Some(file) = &d.file {
            let path = self.relative(file);
            let text = std::fs::read_to_string(&path).map_err(|e| {
                self.error(
                    "driver",
                    "file",
                    format!("cannot read the profile `{}`: {e}", path.display()),
                )
            })?;
            SteeringProfile::from_csv(&text)
                .map_err(|e| self.error("driver", "file", format!("{}: {e}", path.display())))
        } else {
            let pts = d
                .points
                .iter()
                .map(|&[t, deg]| (t, deg.to_radians()))
                .collect();
            SteeringProfile::new(pts).map_err(|e| self.error("driver", "points", e.to_string()))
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
        Ok(match d.kind.as_str() {
            "path-follower" => Box::new(TwoPointDriver::new(
                d.two_point_params()
                    .ok_or_else(|| self.error("driver", "preset", "unknown driver preset"))?,
                p.steering_ratio,
                self.course()?.path,
            )),
            "profile" => Box::new(ProfileDriver {
                profile: self.profile()?,
            }),
            "ramp-steer" => Box::new(OpenLoopManoeuvre::Ramp(RampSteer {
                start: d.start,
                rate: rate(10.0) * d.amplitude_deg.map(f64::signum).unwrap_or(1.0),
                max_angle: d.max_deg.to_radians(),
            })),
            "j-turn" => Box::new(OpenLoopManoeuvre::JTurn(JTurn {
                start: d.start,
                rate: rate(1000.0),
                amplitude: self.amplitude(model, 8.0),
            })),
            "sine-with-dwell" => Box::new(OpenLoopManoeuvre::SineWithDwell(SineWithDwell {
                start: d.start,
                frequency: d.frequency,
                amplitude: self.amplitude(model, 5.0),
                dwell: d.dwell.unwrap_or(0.5),
            })),
            "fishhook" => Box::new(Fishhook::new(
                d.start,
                rate(720.0),
                self.amplitude(model, 6.5),
                d.reversal_roll_rate_deg_s.to_radians(),
                d.dwell.unwrap_or(3.0),
                d.reversal_after,
            )),
            _ => Box::new(StraightDriver),
        })
    }

    /// Builds the controller with the nominal `model` (`None` for `kind = "none"`).
    pub fn controller(
        &self,
        model: &VehicleModel,
    ) -> Result<Option<Box<dyn SteeringController>>, ScenarioError> {
        Ok(match &self.file.controller {
            ControllerSection::None => None,
            ControllerSection::RacDiscrete(p) => {
                let eps = match p.epsilon {
                    EpsilonSpec::Value(e) => e,
                    EpsilonSpec::Named(_) => {
                        crate::control::theorem2_epsilon(model, p.sample_period)
                            .map_err(|e| self.error("controller", "epsilon", e))?
                    }
                };
                Some(Box::new(RacDiscrete::new(p.clone(), model.clone(), eps)))
            }
            ControllerSection::RacPredictive(p) => {
                Some(Box::new(RacPredictive::new(p.clone(), model.clone())))
            }
        })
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

    /// Builds the simulation with the scenario's own vehicle as plant and nominal model.
    pub fn build(&self) -> Result<Simulation, ScenarioError> {
        let params = self.vehicle_params()?;
        self.build_with_plant(params)
    }

    /// Builds the simulation with `plant` parameters for the plant while the
    /// driver and controller keep the scenario's nominal model (parameter-error studies).
    pub fn build_with_plant(&self, plant: VehicleParams) -> Result<Simulation, ScenarioError> {
        let nominal = VehicleModel::new(self.vehicle_params()?)
            .map_err(|e| self.error("vehicle", e.field, e.to_string()))?;
        let plant =
            VehicleModel::new(plant).map_err(|e| self.error("vehicle", e.field, e.to_string()))?;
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

/// Steering-wheel angle \[rad] at which a slow ramp steer (10 °/s at the wheel)
/// at speed `v` first reaches lateral acceleration `a_y` (the manoeuvres'
/// 0.3 g calibration, NHTSA style). Falls back to the linear closed form if
/// the ramp never gets there.
pub fn steer_for_lateral_acceleration(model: &VehicleModel, v: f64, a_y: f64) -> f64 {
    let p = model.params();
    let linear =
        p.steering_ratio * (p.wheelbase() + p.understeer_k() * v * v) * a_y / (v * v).max(1.0);
    let ramp = OpenLoopManoeuvre::Ramp(RampSteer {
        start: 0.5,
        rate: 10f64.to_radians(),
        max_angle: 8.0 * linear.abs().max(0.1),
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
