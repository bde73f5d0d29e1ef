//! The TOML scenario format (serde, unknown keys rejected). See the README
//! for a commented example; every section except `[vehicle]` is optional.

use serde::{Deserialize, Serialize};

use crate::driver::{DriverPreset, TwoPointParams};
use crate::estimate::{EkfConfig, EstimatorKind, LoadPrior};
use crate::sense::{SensorConfig, SensorKind};
use crate::vehicle::params::vehicle_param_list;
use crate::vehicle::{BrakeConfig, BrakeKind, LoadPreset, Longitudinal, Preset, VehicleParams};
use crate::world::Road;

/// Generates [`VehicleSection`] from [`crate::vehicle::params::vehicle_param_list`].
macro_rules! vehicle_section {
    ($($(#[doc = $doc:expr])* $f:ident,)*) => {
        /// `[vehicle]`: a preset plus any parameter overridden by name.
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct VehicleSection {
            /// `truck` or `truck-high-cg` (default `truck`).
            pub preset: Option<Preset>,
            /// `cruise` (default: the speed follows the drive and brake forces)
            /// or `held` (|v| fixed, no drive or brake force in the tyres).
            #[serde(default)]
            pub longitudinal: Longitudinal,
            /// Steering actuator order, 2 or 3 (default 3, the paper's).
            pub actuator_order: Option<u8>,
            $($(#[doc = $doc])* pub $f: Option<f64>,)*
        }
        impl VehicleSection {
            /// (name, value) of every override that is set.
            pub fn overrides(&self) -> Vec<(&'static str, f64)> {
                let mut v = Vec::new();
                $( if let Some(x) = self.$f { v.push((stringify!($f), x)); } )*
                v
            }

            /// `p` with every override that is set.
            pub fn apply_to(&self, p: &mut VehicleParams) {
                $( if let Some(x) = self.$f { p.$f = x; } )*
            }
        }
    };
}

vehicle_param_list!(vehicle_section);

/// A whole scenario file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name (default: the file stem).
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
    /// Vehicle preset and overrides.
    #[serde(default)]
    pub vehicle: VehicleSection,
    /// The road.
    #[serde(default)]
    pub road: RoadSection,
    /// Pylons.
    #[serde(default)]
    pub pylons: PylonSection,
    /// Initial state.
    #[serde(default)]
    pub initial: InitialSection,
    /// Driver.
    #[serde(default)]
    pub driver: DriverSection,
    /// Controller.
    #[serde(default)]
    pub controller: ControllerSpec,
    /// Integration settings.
    #[serde(default)]
    pub sim: SimSection,
    /// End conditions.
    #[serde(default)]
    pub end: EndSection,
    /// Relative errors of the simulated plant (parameter-error studies).
    #[serde(default, skip_serializing_if = "PlantSection::is_empty")]
    pub plant: PlantSection,
    /// The payload aboard the plant, which the driver and the controller do
    /// not know (`None`: no `[load]`, the plant is `[vehicle]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<LoadSection>,
    /// What the ECU's sensors measure (default `kind = "ideal"`: no sensor
    /// model, nothing recorded).
    #[serde(default, skip_serializing_if = "SensorSection::is_default")]
    pub sensors: SensorSection,
    /// The brake system (default `kind = "ideal"`: brakes act as demanded, at once).
    #[serde(default, skip_serializing_if = "BrakeSection::is_default")]
    pub brakes: BrakeSection,
    /// FMVSS No. 136's J-turn: the test's path, driven by its own path
    /// follower, and its verdict in the summary (`None`: not this test).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fmvss136: Option<Fmvss136Section>,
    /// What feeds the controllers (default `kind = "oracle"`: the true state).
    #[serde(default, skip_serializing_if = "EstimatorSection::is_default")]
    pub estimator: EstimatorSection,
}

/// Generates [`EstimatorSection`] from [`crate::estimate::ekf_setting_list`].
macro_rules! estimator_section {
    ($($(#[doc = $doc:expr])* $f:ident,)*) => {
        /// `[estimator]`: what the controllers read (`crate::estimate`,
        /// docs/estimation.md). `kind = "oracle"` (the default) gives them the
        /// plant's true state and no load estimate; `"ekf"` the extended Kalman
        /// filter of the chassis state, the inertial sensors' offsets and the load
        /// on the `[sensors] kind = "imu"` measurements (required), recorded as
        /// `estimator.csv`. The load prior is the ±2σ interval of m2 and h as shares
        /// of `[vehicle]`'s; the process noises are SI densities. Defaults:
        /// `EkfConfig::default`, listed in docs/scenario-format.md.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct EstimatorSection {
            /// `oracle` (default) or `ekf`.
            pub kind: EstimatorKind,
            /// Prior: m2 from this share of `[vehicle]`'s m2 (default 0.4, −60 %).
            pub m2_min: f64,
            /// Prior: m2 up to this share (default 1.4, +40 %).
            pub m2_max: f64,
            /// Prior: h from this share of `[vehicle]`'s h (default 0.7, −30 %).
            pub h_min: f64,
            /// Prior: h up to this share (default 1.4, +40 %).
            pub h_max: f64,
            $($(#[doc = $doc])* pub $f: f64,)*
        }

        impl Default for EstimatorSection {
            fn default() -> Self {
                let c = EkfConfig::default();
                Self {
                    kind: EstimatorKind::Oracle,
                    m2_min: c.prior.m2_min,
                    m2_max: c.prior.m2_max,
                    h_min: c.prior.h_min,
                    h_max: c.prior.h_max,
                    $($f: c.$f,)*
                }
            }
        }

        impl EstimatorSection {
            /// The section is the default one (not written back).
            pub fn is_default(&self) -> bool {
                *self == Self::default()
            }

            /// The filter's settings.
            pub fn config(&self) -> EkfConfig {
                EkfConfig {
                    prior: LoadPrior {
                        m2_min: self.m2_min,
                        m2_max: self.m2_max,
                        h_min: self.h_min,
                        h_max: self.h_max,
                    },
                    $($f: self.$f,)*
                }
            }
        }
    };
}

crate::estimate::ekf_setting_list!(estimator_section);

/// `[brakes]`: the service brake system between the brake demands (pedal,
/// cruise control, a braking controller) and the brake force in the tyres
/// (`crate::vehicle::brakes`, docs/model.md §1.4.1). `kind = "ideal"` (the
/// default) applies the demand at once; `"air"` adds a transport delay and a
/// first-order pressure rise (defaults 0.10 s and 0.35 s: 60 % of a full
/// application after 0.42 s, inside FMVSS No. 121's 0.45 s to 60 psi);
/// `"ebs"` an electronically controlled brake (defaults 0.02 s and 0.12 s).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrakeSection {
    /// `ideal` (default), `air` or `ebs`.
    pub kind: BrakeKind,
    /// Transport delay T_d \[s] (default: the kind's); a whole number of `sim.dt`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delay_s: Option<f64>,
    /// Pressure-rise time constant τ \[s] (default: the kind's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_constant_s: Option<f64>,
}

impl BrakeSection {
    /// The section is the default one (not written back).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The settings in SI, the kind's defaults where a key is not set.
    pub fn config(&self) -> BrakeConfig {
        let d = BrakeConfig::of_kind(self.kind);
        BrakeConfig {
            delay: self.delay_s.unwrap_or(d.delay),
            time_constant: self.time_constant_s.unwrap_or(d.time_constant),
            ..d
        }
    }
}

/// `[fmvss136]`: FMVSS No. 136's J-turn test (49 CFR 571.136,
/// docs/fmvss136.md). The truck starts on `[initial]`'s lane and speed,
/// drives `entry_length_m` straight and then a left-hand curve of
/// `radius_ft`, following it by pure pursuit with the speed held by the
/// cruise controller ([`crate::driver::CurveFollower`]; `driver.kind` must
/// be left unset). The verdict ([`crate::sim::Fmvss136Verdict`]) judges the
/// speed 3 s and 4 s after the controller first acts and the wheels in a
/// lane of `lane_width_ft` about the path; the road drawn stays straight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Fmvss136Section {
    /// Curve radius \[ft] (default 150).
    pub radius_ft: f64,
    /// Lane width \[ft] (default 12).
    pub lane_width_ft: f64,
    /// Straight entry before the curve, from the start \[m] (default 60).
    pub entry_length_m: f64,
    /// Highest speed 3.0 s after the controller first acts \[mph] (default 47).
    pub speed_3s_mph: f64,
    /// Highest speed 4.0 s after the controller first acts \[mph] (default 45).
    pub speed_4s_mph: f64,
}

impl Default for Fmvss136Section {
    fn default() -> Self {
        Self {
            radius_ft: 150.0,
            lane_width_ft: 12.0,
            entry_length_m: 60.0,
            speed_3s_mph: 47.0,
            speed_4s_mph: 45.0,
        }
    }
}

impl Fmvss136Section {
    /// The test for a start at (x, y) \[m] (SI).
    pub fn test(&self, x: f64, y: f64) -> crate::sim::Fmvss136Test {
        use crate::sim::fmvss136::{FOOT, MPH};
        crate::sim::Fmvss136Test {
            path: crate::world::CurvePath {
                x0: x + self.entry_length_m,
                y0: y,
                radius: self.radius_ft * FOOT,
            },
            lane_width: self.lane_width_ft * FOOT,
            speed_limit_3s: self.speed_3s_mph * MPH,
            speed_limit_4s: self.speed_4s_mph * MPH,
        }
    }
}

/// `[sensors]`: the sensor model of the plant (`crate::sense`,
/// docs/estimation.md), recorded as `sensors.csv`. `kind = "ideal"` (the
/// default) runs none; `"imu"` measures yaw rate, roll rate, lateral and
/// longitudinal acceleration on the rolling body, the steering-wheel and
/// road-wheel angles and the four wheel speeds, each with the errors below.
/// Units are in the key names where they are not SI (`_dps` °/s, `_mg`
/// thousandths of g = 9.81 m/s², `_deg` °, `_kmh` km/h, `_rts` per √s);
/// [`Self::config`] converts them once. Defaults: docs/scenario-format.md.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSection {
    /// `ideal` (default) or `imu`.
    pub kind: SensorKind,
    /// Seed of the noise, the offsets and the drift (default 0).
    pub seed: u64,
    /// Sample rate \[Hz] (default 100); 1/rate a whole multiple of `sim.dt`.
    pub rate_hz: f64,
    /// CAN transport delay \[s] (default 0.01); a whole number of `sim.dt`.
    pub delay_s: f64,
    /// Height of the IMU above the roll joint, on the rolling body \[m] (default 0.5).
    pub imu_height: f64,
    /// Gyro white noise, RMS \[°/s] (default 0.2, Bosch SMI7).
    pub gyro_noise_dps: f64,
    /// Gyro offset bound: uniform in ± this \[°/s] (default 3.5, SMI7).
    pub gyro_offset_dps: f64,
    /// Gyro offset random walk \[°/s/√s] (default 0.005).
    pub gyro_drift_dps_rts: f64,
    /// Gyro LSB \[°/s] (default 0.01).
    pub gyro_lsb_dps: f64,
    /// Accelerometer white noise, RMS \[mg] (default 6, SMI7).
    pub accel_noise_mg: f64,
    /// Accelerometer offset bound \[mg] (default 50, SMI7).
    pub accel_offset_mg: f64,
    /// Accelerometer offset random walk \[mg/√s] (default 0.1).
    pub accel_drift_mg_rts: f64,
    /// Accelerometer LSB \[mg] (default 0.2).
    pub accel_lsb_mg: f64,
    /// Steering-angle sensor noise, RMS \[°] (default 0.05).
    pub steer_noise_deg: f64,
    /// Steering-angle sensor resolution \[°] (default 0.1).
    pub steer_lsb_deg: f64,
    /// Road-wheel angle encoder noise, RMS \[°] (default 0.01).
    pub wheel_angle_noise_deg: f64,
    /// Road-wheel angle encoder resolution \[°] (default 0.01).
    pub wheel_angle_lsb_deg: f64,
    /// Wheel-speed noise, RMS \[km/h] (default 0.1).
    pub wheel_speed_noise_kmh: f64,
    /// Wheel-speed resolution \[km/h] (default 1/256, SAE J1939).
    pub wheel_speed_lsb_kmh: f64,
}

impl Default for SensorSection {
    fn default() -> Self {
        Self {
            kind: SensorKind::Ideal,
            seed: 0,
            rate_hz: 100.0,
            delay_s: 0.01,
            imu_height: 0.5,
            gyro_noise_dps: 0.2,
            gyro_offset_dps: 3.5,
            gyro_drift_dps_rts: 0.005,
            gyro_lsb_dps: 0.01,
            accel_noise_mg: 6.0,
            accel_offset_mg: 50.0,
            accel_drift_mg_rts: 0.1,
            accel_lsb_mg: 0.2,
            steer_noise_deg: 0.05,
            steer_lsb_deg: 0.1,
            wheel_angle_noise_deg: 0.01,
            wheel_angle_lsb_deg: 0.01,
            wheel_speed_noise_kmh: 0.1,
            wheel_speed_lsb_kmh: 1.0 / 256.0,
        }
    }
}

impl SensorSection {
    /// The section is the default one (not written back).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The settings in SI (°/s, mg, °, km/h converted here, once).
    pub fn config(&self) -> SensorConfig {
        let dps = 1f64.to_radians();
        let mg = 1e-3 * crate::vehicle::params::G;
        let kmh = 1.0 / 3.6;
        SensorConfig {
            seed: self.seed,
            rate_hz: self.rate_hz,
            delay: self.delay_s,
            imu_height: self.imu_height,
            gyro_noise: self.gyro_noise_dps * dps,
            gyro_offset: self.gyro_offset_dps * dps,
            gyro_drift: self.gyro_drift_dps_rts * dps,
            gyro_lsb: self.gyro_lsb_dps * dps,
            accel_noise: self.accel_noise_mg * mg,
            accel_offset: self.accel_offset_mg * mg,
            accel_drift: self.accel_drift_mg_rts * mg,
            accel_lsb: self.accel_lsb_mg * mg,
            steer_noise: self.steer_noise_deg * dps,
            steer_lsb: self.steer_lsb_deg * dps,
            wheel_angle_noise: self.wheel_angle_noise_deg * dps,
            wheel_angle_lsb: self.wheel_angle_lsb_deg * dps,
            wheel_speed_noise: self.wheel_speed_noise_kmh * kmh,
            wheel_speed_lsb: self.wheel_speed_lsb_kmh * kmh,
        }
    }
}

/// `[load]`: the payload actually aboard. `[vehicle]` is the truck as the
/// driver and the controller believe it, half laden; the plant carries this
/// payload instead (docs/model.md §2.1, `vehicle::payload`): its body
/// (0.5·m2 at 0.8·h above the roll joint) plus the payload, given as a
/// `preset` or as `payload_kg` at `payload_h` (both, and not with a preset).
/// `[plant]`'s relative errors apply on top of the loaded plant.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSection {
    /// `empty`, `half` (the plant is `[vehicle]`), `laden` or `top-heavy`:
    /// a payload relative to `[vehicle]`'s m2 and h ([`LoadPreset`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<LoadPreset>,
    /// Payload mass m_p \[kg], in \[0, 1e5] (0: the plant is the body alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_kg: Option<f64>,
    /// Height of the payload's CG above the road \[m], in (0, 10].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_h: Option<f64>,
}

impl LoadSection {
    /// The section's preset.
    pub fn preset(preset: LoadPreset) -> Self {
        Self {
            preset: Some(preset),
            ..Self::default()
        }
    }

    /// The section of `payload_kg` \[kg] at `payload_h` \[m] above the road.
    pub fn payload(payload_kg: f64, payload_h: f64) -> Self {
        Self {
            preset: None,
            payload_kg: Some(payload_kg),
            payload_h: Some(payload_h),
        }
    }
}

/// `[plant]`: relative errors of the simulated plant's parameters, while the
/// driver and the controller keep the `[vehicle]` model (`h = 0.05`: the
/// plant's h is 5 % above the model's). The parameters are those of the
/// adversarial suite's plant errors ([`crate::vehicle::ERROR_PARAMS`]);
/// `rollsim design --adversarial N --export K DIR` writes them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSection {
    /// Relative error of m2 (1 = +100 %).
    pub m2: Option<f64>,
    /// Relative error of h.
    pub h: Option<f64>,
    /// Relative error of J_x.
    pub j_x: Option<f64>,
    /// Relative error of c_φ.
    pub c_phi: Option<f64>,
    /// Relative error of d_φ.
    pub d_phi: Option<f64>,
    /// Relative error of C_α,f.
    pub c_alpha_f: Option<f64>,
    /// Relative error of C_α,r.
    pub c_alpha_r: Option<f64>,
    /// Relative error of μ0.
    pub mu0: Option<f64>,
}

impl PlantSection {
    /// (name, relative error) of every error that is set, in
    /// [`crate::vehicle::ERROR_PARAMS`] order.
    pub fn errors(&self) -> Vec<(&'static str, f64)> {
        [
            ("m2", self.m2),
            ("h", self.h),
            ("j_x", self.j_x),
            ("c_phi", self.c_phi),
            ("d_phi", self.d_phi),
            ("c_alpha_f", self.c_alpha_f),
            ("c_alpha_r", self.c_alpha_r),
            ("mu0", self.mu0),
        ]
        .into_iter()
        .filter_map(|(n, e)| e.map(|e| (n, e)))
        .collect()
    }

    /// The section sets no error.
    pub fn is_empty(&self) -> bool {
        self.errors().is_empty()
    }

    /// The section that sets `errors` (names of [`crate::vehicle::ERROR_PARAMS`]).
    pub fn from_errors<'a>(errors: impl IntoIterator<Item = (&'a str, f64)>) -> Self {
        let mut p = Self::default();
        for (n, e) in errors {
            let slot = match n {
                "m2" => &mut p.m2,
                "h" => &mut p.h,
                "j_x" => &mut p.j_x,
                "c_phi" => &mut p.c_phi,
                "d_phi" => &mut p.d_phi,
                "c_alpha_f" => &mut p.c_alpha_f,
                "c_alpha_r" => &mut p.c_alpha_r,
                "mu0" => &mut p.mu0,
                _ => continue,
            };
            *slot = Some(e);
        }
        p
    }
}

/// `[road]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RoadSection {
    /// Length \[m] (default 600).
    pub length: f64,
    /// Number of lanes (default 2).
    pub lanes: u32,
    /// Lane width \[m] (default 3.75).
    pub lane_width: f64,
}

impl Default for RoadSection {
    fn default() -> Self {
        Self {
            length: 600.0,
            lanes: 2,
            lane_width: 3.75,
        }
    }
}

/// `pylons.layout`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PylonLayout {
    /// No pylons.
    #[default]
    None,
    /// Explicit cones (`points`).
    Points,
    /// The paper's course: groups on alternating lanes.
    Alternating,
    /// ISO 3888-1 double lane change.
    #[serde(rename = "iso3888-1")]
    Iso3888_1,
    /// ISO 3888-2 obstacle avoidance.
    #[serde(rename = "iso3888-2")]
    Iso3888_2,
}

/// `driver.kind`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DriverKind {
    /// Holds the wheel straight.
    #[default]
    Straight,
    /// Follows the course's reference path (the paper's scripted driver).
    PathFollower,
    /// An open-loop steering profile (`points` or `file`).
    Profile,
    /// Slowly increasing steer.
    RampSteer,
    /// Step steer, held.
    JTurn,
    /// NHTSA fishhook.
    Fishhook,
    /// Sine with dwell.
    SineWithDwell,
}

impl DriverKind {
    /// The scenario name (`path-follower`, `j-turn`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Self::Straight => "straight",
            Self::PathFollower => "path-follower",
            Self::Profile => "profile",
            Self::RampSteer => "ramp-steer",
            Self::JTurn => "j-turn",
            Self::Fishhook => "fishhook",
            Self::SineWithDwell => "sine-with-dwell",
        }
    }
}

/// `[pylons]`: the layout and the cone size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PylonSection {
    /// `none`, `points`, `alternating` (the paper's course), `iso3888-1`, `iso3888-2`.
    pub layout: PylonLayout,
    /// Explicit cones `[[x, y], ...]` \[m] for `layout = "points"`.
    pub points: Vec<[f64; 2]>,
    /// `alternating`: x of the first group \[m].
    pub first_x: f64,
    /// `alternating`: distance between groups \[m].
    pub spacing: f64,
    /// `alternating`: number of groups.
    pub groups: u32,
    /// `alternating`: cones across the blocked lane in each group.
    pub cones_per_group: u32,
    /// `alternating`: lane blocked by the first group (0 = right).
    pub first_blocked_lane: u32,
    /// ISO 3888: x of the course entry \[m].
    pub start_x: f64,
    /// ISO 3888: vehicle width b for the gate widths \[m] (default: the vehicle's width).
    pub vehicle_width: Option<f64>,
    /// Cone base radius \[m].
    pub radius: f64,
    /// Cone height \[m].
    pub height: f64,
}

impl Default for PylonSection {
    fn default() -> Self {
        Self {
            layout: PylonLayout::None,
            points: Vec::new(),
            first_x: 300.0,
            spacing: 60.0,
            groups: 3,
            cones_per_group: 3,
            first_blocked_lane: 0,
            start_x: 100.0,
            vehicle_width: None,
            radius: 0.15,
            height: 0.75,
        }
    }
}

/// `[initial]`: the start, given as a `lane` or as a lateral position `y`
/// (not both: a file that writes both is refused).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialSection {
    /// Speed \[km/h] (default 60).
    pub speed_kmh: f64,
    /// Start lane (0 = right; default: the lane that holds `y`, else 0),
    /// see [`Self::start_lane`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lane: Option<u32>,
    /// Start x \[m] (default 0).
    pub x: f64,
    /// Start y \[m] (default: the centre of the start lane).
    pub y: Option<f64>,
}

impl Default for InitialSection {
    fn default() -> Self {
        Self {
            speed_kmh: 60.0,
            lane: None,
            x: 0.0,
            y: None,
        }
    }
}

impl InitialSection {
    /// The start lane on `road` (0 = right): `lane` as written; else, when
    /// `y` is given, the lane that holds `y` ([`Road::lane_at`]); else 0.
    /// The truck starts at its centre unless `y` is given, and the
    /// alternating pylon course starts from it.
    pub fn start_lane(&self, road: &Road) -> u32 {
        match (self.lane, self.y) {
            (Some(lane), _) => lane,
            (None, Some(y)) => road.lane_at(y),
            (None, None) => 0,
        }
    }
}

/// `[driver]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriverSection {
    /// `path-follower`, `profile`, `straight`, `ramp-steer`, `j-turn`, `fishhook`, `sine-with-dwell`.
    pub kind: DriverKind,
    /// Path follower (the two-point driver): `calm`, `normal` or `aggressive`;
    /// the keys below override single parameters of the preset.
    pub preset: String,
    /// Path follower: near point ahead of the CG \[m].
    pub near_distance: Option<f64>,
    /// Path follower: far point time headway \[s].
    pub preview_time: Option<f64>,
    /// Path follower: smallest far-point distance \[m].
    pub min_preview: Option<f64>,
    /// Path follower: k_f, far-point gain \[rad/rad].
    pub k_far: Option<f64>,
    /// Path follower: k_n, near-point gain \[rad/rad].
    pub k_near: Option<f64>,
    /// Path follower: k_I, near-point integral gain \[1/s].
    pub k_integral: Option<f64>,
    /// Path follower: neuromuscular first-order lag \[s].
    pub lag: Option<f64>,
    /// Path follower: steering-wheel rate limit \[deg/s].
    pub max_rate_deg_s: Option<f64>,
    /// Path follower: steering-wheel angle limit \[deg].
    pub max_angle_deg: Option<f64>,
    /// Reference path: length of a lane change \[m] (default: the shortest
    /// whose peak lateral acceleration at the initial speed is `lane_change_max_g`).
    pub lane_change_length: Option<f64>,
    /// Reference path: peak lateral acceleration of a lane change at the
    /// initial speed \[g], when `lane_change_length` is not given.
    pub lane_change_max_g: f64,
    /// Reference path: distance before a pylon group by which the lane
    /// change is complete, and after it before the next one starts \[m].
    pub lane_change_lead: f64,
    /// Profile: inline points `[[t_s, steer_deg], ...]`.
    pub points: Vec<[f64; 2]>,
    /// Profile: CSV file of `t_s,steer_deg` lines (relative to the scenario file).
    pub file: Option<String>,
    /// Manoeuvres: start time \[s].
    pub start: f64,
    /// Manoeuvres: steering-wheel rate \[deg/s].
    pub rate_deg_s: Option<f64>,
    /// Manoeuvres: amplitude at the steering wheel \[deg] (sign = direction).
    pub amplitude_deg: Option<f64>,
    /// Manoeuvres: amplitude as a multiple of the steering-wheel angle that gives
    /// 0.3 g in a slow ramp at the initial speed (sign = direction).
    pub scalar: Option<f64>,
    /// Ramp steer: largest steering-wheel angle \[deg].
    pub max_deg: f64,
    /// Fishhook / sine with dwell: dwell time \[s].
    pub dwell: Option<f64>,
    /// Sine with dwell: frequency \[Hz].
    pub frequency: f64,
    /// Fishhook: roll rate at which the reversal starts \[deg/s].
    pub reversal_roll_rate_deg_s: f64,
    /// Fishhook: fixed reversal time after the start \[s] (instead of roll-rate feedback).
    pub reversal_after: Option<f64>,
}

impl Default for DriverSection {
    fn default() -> Self {
        Self {
            kind: DriverKind::Straight,
            preset: "normal".into(),
            near_distance: None,
            preview_time: None,
            min_preview: None,
            k_far: None,
            k_near: None,
            k_integral: None,
            lag: None,
            max_rate_deg_s: None,
            max_angle_deg: None,
            lane_change_length: None,
            lane_change_max_g: 0.25,
            lane_change_lead: 8.0,
            points: Vec::new(),
            file: None,
            start: 1.0,
            rate_deg_s: None,
            amplitude_deg: None,
            scalar: None,
            max_deg: 400.0,
            dwell: None,
            frequency: 0.7,
            reversal_roll_rate_deg_s: 1.5,
            reversal_after: None,
        }
    }
}

/// Where a `[driver]` key lands in [`TwoPointParams`].
type TwoPointSlot = fn(&mut TwoPointParams) -> &mut f64;

impl DriverSection {
    /// The two-point driver's parameters: the preset with the keys that are
    /// set; `None` for an unknown preset.
    pub fn two_point_params(&self) -> Option<TwoPointParams> {
        let mut p = DriverPreset::from_name(&self.preset)?.params();
        for (_, value, slot) in self.two_point_keys() {
            if let Some(v) = value {
                *slot(&mut p) = v;
            }
        }
        Some(p)
    }

    /// The driver's steering-wheel angle limit \[deg]: `max_angle_deg`, else
    /// the preset's (every driver kind clips its steering-wheel angle to it).
    pub fn steering_wheel_limit_deg(&self) -> f64 {
        self.max_angle_deg.unwrap_or_else(|| {
            DriverPreset::from_name(&self.preset)
                .unwrap_or(DriverPreset::Normal)
                .params()
                .max_angle_deg
        })
    }

    /// Every two-point key: its name, its value if set, and its parameter.
    pub fn two_point_keys(&self) -> [(&'static str, Option<f64>, TwoPointSlot); 9] {
        [
            ("near_distance", self.near_distance, |p| {
                &mut p.near_distance
            }),
            ("preview_time", self.preview_time, |p| &mut p.preview_time),
            ("min_preview", self.min_preview, |p| &mut p.min_preview),
            ("k_far", self.k_far, |p| &mut p.k_far),
            ("k_near", self.k_near, |p| &mut p.k_near),
            ("k_integral", self.k_integral, |p| &mut p.k_integral),
            ("lag", self.lag, |p| &mut p.lag),
            ("max_rate_deg_s", self.max_rate_deg_s, |p| {
                &mut p.max_rate_deg_s
            }),
            ("max_angle_deg", self.max_angle_deg, |p| {
                &mut p.max_angle_deg
            }),
        ]
    }
}

/// `[controller]`: the controller's kind and its keys (one type with the
/// campaign's and the command line's, [`crate::control::ControllerSpec`]).
pub use crate::control::ControllerSpec;

/// `[sim]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSection {
    /// Physics step \[s] (default 0.001).
    pub dt: f64,
    /// Telemetry row every N steps (default 1).
    pub telemetry_every: u32,
    /// Controller decisions delayed by N samples (computation delay).
    pub controller_delay_samples: u32,
}

impl Default for SimSection {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            telemetry_every: 1,
            controller_delay_samples: 0,
        }
    }
}

/// `[end]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EndSection {
    /// Time limit \[s] (default 60).
    pub t_max: f64,
    /// Completion x \[m] (default: the road length).
    pub x_end: Option<f64>,
    /// Stop at the first wheel lift.
    pub stop_on_wheel_lift: bool,
}

impl Default for EndSection {
    fn default() -> Self {
        Self {
            t_max: 60.0,
            x_end: None,
            stop_on_wheel_lift: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::scenario::Scenario;
    use crate::vehicle::Longitudinal;

    fn load(text: &str) -> Result<Scenario, String> {
        Scenario::from_str(text, Path::new("t.toml")).map_err(|e| e.to_string())
    }

    #[test]
    fn the_sensor_section_defaults_are_the_sensor_model_defaults() {
        let s = super::SensorSection::default();
        assert_eq!(s.config(), crate::sense::SensorConfig::default());
        assert!(s.is_default());
        let sc = load("[vehicle]\n[sensors]\nkind = \"imu\"\n").unwrap();
        assert_eq!(sc.file().sensors.kind, crate::sense::SensorKind::Imu);
        let e = load("[vehicle]\n[sensors]\nkind = \"gps\"\n").unwrap_err();
        assert_eq!(
            e,
            "t.toml:3:8: `sensors.kind`: unknown variant `gps`, expected `ideal` or `imu`"
        );
    }

    #[test]
    fn longitudinal_defaults_to_cruise_and_names_its_choices() {
        assert_eq!(
            load("[vehicle]\n").unwrap().longitudinal(),
            Longitudinal::Cruise
        );
        let held = load("[vehicle]\nlongitudinal = \"held\"\n").unwrap();
        assert_eq!(held.longitudinal(), Longitudinal::Held);
        let sim = held.build().unwrap();
        assert_eq!(sim.model().longitudinal(), Longitudinal::Held);
        let e = load("[vehicle]\nlongitudinal = \"coast\"\n").unwrap_err();
        assert_eq!(
            e,
            "t.toml:2:16: `vehicle.longitudinal`: unknown variant `coast`, expected `cruise` or `held`"
        );
    }
}
