//! The checks of a parsed scenario ([`Scenario::validate`]): one function
//! per section of the file, run in a fixed order (so a file with several
//! errors always reports the same one first), and [`KEY_RANGES`], the table
//! of the plain numeric ranges, each entry of which both performs its check
//! and writes its message (`5e6 is not allowed: must be in (0, 1e6] m`).
//! The checks that are not plain ranges (a lane that exists, pylons on the
//! road, the profile's keys, the controller's sampling, RK4 stability, the
//! payload's form, the plant's errors) are code in their section's function.

use std::fmt;

use super::{
    ControllerSpec, DriverKind, PylonLayout, Scenario, ScenarioError, ScenarioErrorKind,
    ScenarioFile,
};
use crate::control::MIN_PREDICTION_STEP;
use crate::driver::DriverPreset;
use crate::estimate::EstimatorKind;
use crate::numfmt::Short;
use crate::sense::{delay_steps, sample_steps, SensorKind};
use crate::sim::divergence::check_step_stability;
use crate::sim::limits::{MAX_T, MIN_DT};
use crate::vehicle::payload::Body;
use crate::vehicle::{LoadPreset, VehicleParams};

use End::{Closed, Open};

/// Longest road \[m].
pub const MAX_ROAD_LENGTH: f64 = 1e6;
/// Most lanes.
pub const MAX_LANES: u32 = 1000;
/// Widest lane \[m].
pub const MAX_LANE_WIDTH: f64 = 100.0;
/// Narrowest lane \[m] (the truck is 2.5 m wide; a narrower lane is no lane).
pub const MIN_LANE_WIDTH: f64 = 2.0;
/// Fastest start `initial.speed_kmh` \[km/h].
pub const MAX_INITIAL_SPEED_KMH: f64 = 200.0;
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
/// Heaviest `load.payload_kg` \[kg].
pub const MAX_PAYLOAD_KG: f64 = 1e5;
/// Highest `load.payload_h` above the road \[m].
pub const MAX_PAYLOAD_H: f64 = 10.0;
/// Fastest `sensors.rate_hz` \[Hz] (one sample per step at dt = 1e-4 s).
pub const MAX_SENSOR_RATE_HZ: f64 = 1e4;
/// Longest `sensors.delay_s` \[s].
pub const MAX_SENSOR_DELAY_S: f64 = 1.0;
/// Longest `brakes.delay_s` \[s].
pub const MAX_BRAKE_DELAY_S: f64 = 2.0;
/// Longest `brakes.time_constant_s` \[s].
pub const MAX_BRAKE_TIME_CONSTANT_S: f64 = 5.0;
/// Longest scenario name \[characters].
pub const MAX_NAME_CHARS: usize = 100;

/// One end of an allowed interval, in the unit of its [`Limit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End {
    /// The bound itself is allowed (`[`, `]`).
    Closed(f64),
    /// The bound itself is not allowed (`(`, `)`).
    Open(f64),
}

/// The values a numeric key allows, in the unit of its [`Limit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interval {
    /// From the lower to the upper end (`[0, 200]`, `(0, 1e6]`).
    Between(End, End),
    /// |value| ≤ the bound (`±100`).
    Within(f64),
}

impl Interval {
    /// `v` is allowed (NaN never is).
    pub fn contains(self, v: f64) -> bool {
        match self {
            Self::Between(lo, hi) => {
                let above = match lo {
                    Closed(l) => v >= l,
                    Open(l) => v > l,
                };
                let below = match hi {
                    Closed(h) => v <= h,
                    Open(h) => v < h,
                };
                above && below
            }
            Self::Within(m) => v.abs() <= m,
        }
    }
}

/// A bound as messages write it: [`Short`], except that a power of ten from
/// 1e4 up prints as one (`1e4`, `1e5`, `1e6`; `3600` stays `3600`).
struct Bound(f64);

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = format!("{:e}", self.0);
        if self.0.abs() >= 1e4 && (e.starts_with("1e") || e.starts_with("-1e")) {
            f.write_str(&e)
        } else {
            write!(f, "{}", Short(self.0))
        }
    }
}

impl fmt::Display for Interval {
    /// `[0, 200]`, `(0, 1e6]`, `(-0.9, 0.9)`, `±100`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Between(lo, hi) => {
                let (open, lo) = match lo {
                    Closed(l) => ('[', l),
                    Open(l) => ('(', l),
                };
                let (close, hi) = match hi {
                    Closed(h) => (']', h),
                    Open(h) => (')', h),
                };
                write!(f, "{open}{}, {}{close}", Bound(lo), Bound(hi))
            }
            Self::Within(m) => write!(f, "±{}", Bound(m)),
        }
    }
}

/// What a numeric key allows, and how its message says so.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// The allowed values.
    pub interval: Interval,
    /// The unit of the value and of the bounds, as messages write it (`m`,
    /// `km/h`, `°/s`; empty: a pure number).
    pub unit: &'static str,
    /// Why, written in parentheses after the range (empty: nothing).
    pub note: &'static str,
}

impl Limit {
    /// Values from `lo` to `hi` \[`unit`].
    pub const fn between(lo: End, hi: End, unit: &'static str) -> Self {
        Self {
            interval: Interval::Between(lo, hi),
            unit,
            note: "",
        }
    }

    /// Values of magnitude at most `max` \[`unit`].
    pub const fn within(max: f64, unit: &'static str) -> Self {
        Self {
            interval: Interval::Within(max),
            unit,
            note: "",
        }
    }

    /// The same limit with `note` (why) after the range in its message.
    pub const fn because(self, note: &'static str) -> Self {
        Self { note, ..self }
    }

    /// What is allowed, as messages write it: `must be in (0, 1e6] m`,
    /// `must be in [2, 100] m (a narrower lane holds no truck)`,
    /// `must be within ±100`.
    pub fn allowed(&self) -> String {
        let mut s = match self.interval {
            Interval::Between(..) => format!("must be in {}", self.interval),
            Interval::Within(_) => format!("must be within {}", self.interval),
        };
        if !self.unit.is_empty() {
            s.push(' ');
            s.push_str(self.unit);
        }
        if !self.note.is_empty() {
            s.push_str(&format!(" ({})", self.note));
        }
        s
    }
}

/// One plain numeric range of [`KEY_RANGES`]: the key, how to read its
/// value from the file, and what it allows (in the key's unit).
#[derive(Clone, Copy, Debug)]
pub struct KeyRange {
    /// The key's section (`road`).
    pub section: &'static str,
    /// The key (`length`).
    pub key: &'static str,
    /// The key's value in the file (its default where the file does not
    /// write it), in the unit of `limit`; `None`: not written and without
    /// a default, or not used by what the file describes (no check).
    pub value: fn(&ScenarioFile) -> Option<f64>,
    /// What is allowed.
    pub limit: Limit,
}

impl KeyRange {
    /// The entry as one Markdown list item: `` `road.length`: (0, 1e6] m ``.
    pub fn markdown(&self) -> String {
        let l = &self.limit;
        let mut s = format!("`{}.{}`: {}", self.section, self.key, l.interval);
        if !l.unit.is_empty() {
            s.push(' ');
            s.push_str(l.unit);
        }
        if !l.note.is_empty() {
            s.push_str(&format!(" ({})", l.note));
        }
        s
    }
}

/// Every plain numeric range of a scenario file, by section in the order
/// the section checks them (each section's function runs its entries at
/// one point of its checks, see [`Scenario::validate`]). A value outside
/// its range is refused as `VALUE is not allowed: ALLOWED` ([`Limit::allowed`])
/// on `section.key`, located in the file.
pub static KEY_RANGES: [KeyRange; 57] = [
    KeyRange {
        section: "road",
        key: "length",
        value: |f| Some(f.road.length),
        limit: Limit::between(Open(0.0), Closed(MAX_ROAD_LENGTH), "m"),
    },
    KeyRange {
        section: "road",
        key: "lane_width",
        value: |f| Some(f.road.lane_width),
        limit: Limit::between(Closed(MIN_LANE_WIDTH), Closed(MAX_LANE_WIDTH), "m")
            .because("a narrower lane holds no truck"),
    },
    KeyRange {
        section: "road",
        key: "lanes",
        value: |f| Some(f.road.lanes as f64),
        limit: Limit::between(Closed(1.0), Closed(MAX_LANES as f64), ""),
    },
    KeyRange {
        section: "initial",
        key: "speed_kmh",
        value: |f| Some(f.initial.speed_kmh),
        limit: Limit::between(Closed(0.0), Closed(MAX_INITIAL_SPEED_KMH), "km/h"),
    },
    KeyRange {
        section: "pylons",
        key: "radius",
        value: |f| Some(f.pylons.radius),
        limit: Limit::between(Open(0.0), Closed(10.0), "m"),
    },
    KeyRange {
        section: "pylons",
        key: "height",
        value: |f| Some(f.pylons.height),
        limit: Limit::between(Open(0.0), Closed(10.0), "m"),
    },
    // The alternating course's spacing, once the course can exist (with
    // fewer than 2 lanes the section refuses `road.lanes` instead).
    KeyRange {
        section: "pylons",
        key: "spacing",
        value: |f| {
            (f.pylons.layout == PylonLayout::Alternating && f.road.lanes >= 2)
                .then_some(f.pylons.spacing)
        },
        limit: Limit::between(Open(0.0), Closed(MAX_ROAD_LENGTH), "m"),
    },
    KeyRange {
        section: "pylons",
        key: "vehicle_width",
        value: |f| match f.pylons.layout {
            PylonLayout::Iso3888_1 | PylonLayout::Iso3888_2 => f.pylons.vehicle_width,
            _ => None,
        },
        limit: Limit::between(Open(0.0), Closed(20.0), "m"),
    },
    KeyRange {
        section: "driver",
        key: "lane_change_length",
        value: |f| f.driver.lane_change_length,
        limit: Limit::between(Open(0.0), Closed(1000.0), "m"),
    },
    KeyRange {
        section: "driver",
        key: "lane_change_max_g",
        value: |f| Some(f.driver.lane_change_max_g),
        limit: Limit::between(Open(0.0), Closed(1.0), "g"),
    },
    KeyRange {
        section: "driver",
        key: "lane_change_lead",
        value: |f| Some(f.driver.lane_change_lead),
        limit: Limit::between(Closed(0.0), Closed(1000.0), "m"),
    },
    KeyRange {
        section: "driver",
        key: "frequency",
        value: |f| Some(f.driver.frequency),
        limit: Limit::between(Open(0.0), Closed(100.0), "Hz"),
    },
    KeyRange {
        section: "driver",
        key: "rate_deg_s",
        value: |f| f.driver.rate_deg_s,
        limit: Limit::between(Open(0.0), Closed(MAX_STEERING_RATE_DEG_S), "°/s"),
    },
    KeyRange {
        section: "driver",
        key: "start",
        value: |f| Some(f.driver.start),
        limit: Limit::between(Closed(0.0), Closed(MAX_T), "s"),
    },
    KeyRange {
        section: "driver",
        key: "dwell",
        value: |f| f.driver.dwell,
        limit: Limit::between(Closed(0.0), Closed(MAX_T), "s"),
    },
    KeyRange {
        section: "driver",
        key: "reversal_after",
        value: |f| f.driver.reversal_after,
        limit: Limit::between(Closed(0.0), Closed(MAX_T), "s"),
    },
    KeyRange {
        section: "driver",
        key: "reversal_roll_rate_deg_s",
        value: |f| Some(f.driver.reversal_roll_rate_deg_s),
        limit: Limit::between(Open(0.0), Closed(1e4), "°/s"),
    },
    // × the steering-wheel angle of 0.3 g in a slow ramp.
    KeyRange {
        section: "driver",
        key: "scalar",
        value: |f| f.driver.scalar,
        limit: Limit::within(MAX_SCALAR, ""),
    },
    KeyRange {
        section: "load",
        key: "payload_kg",
        value: |f| f.load.as_ref().and_then(|l| l.payload_kg),
        limit: Limit::between(Closed(0.0), Closed(MAX_PAYLOAD_KG), "kg"),
    },
    // Above the road.
    KeyRange {
        section: "load",
        key: "payload_h",
        value: |f| f.load.as_ref().and_then(|l| l.payload_h),
        limit: Limit::between(Open(0.0), Closed(MAX_PAYLOAD_H), "m"),
    },
    // `[sensors]`, in the file's units (°/s, mg, °, km/h).
    KeyRange {
        section: "sensors",
        key: "rate_hz",
        value: |f| Some(f.sensors.rate_hz),
        limit: Limit::between(Open(0.0), Closed(MAX_SENSOR_RATE_HZ), "Hz"),
    },
    KeyRange {
        section: "sensors",
        key: "delay_s",
        value: |f| Some(f.sensors.delay_s),
        limit: Limit::between(Closed(0.0), Closed(MAX_SENSOR_DELAY_S), "s"),
    },
    KeyRange {
        section: "sensors",
        key: "imu_height",
        value: |f| Some(f.sensors.imu_height),
        limit: Limit::within(10.0, "m"),
    },
    KeyRange {
        section: "sensors",
        key: "gyro_noise_dps",
        value: |f| Some(f.sensors.gyro_noise_dps),
        limit: Limit::between(Closed(0.0), Closed(100.0), "°/s"),
    },
    KeyRange {
        section: "sensors",
        key: "gyro_offset_dps",
        value: |f| Some(f.sensors.gyro_offset_dps),
        limit: Limit::between(Closed(0.0), Closed(100.0), "°/s"),
    },
    KeyRange {
        section: "sensors",
        key: "gyro_drift_dps_rts",
        value: |f| Some(f.sensors.gyro_drift_dps_rts),
        limit: Limit::between(Closed(0.0), Closed(10.0), "°/s/√s"),
    },
    KeyRange {
        section: "sensors",
        key: "gyro_lsb_dps",
        value: |f| Some(f.sensors.gyro_lsb_dps),
        limit: Limit::between(Closed(0.0), Closed(10.0), "°/s"),
    },
    KeyRange {
        section: "sensors",
        key: "accel_noise_mg",
        value: |f| Some(f.sensors.accel_noise_mg),
        limit: Limit::between(Closed(0.0), Closed(1000.0), "mg"),
    },
    KeyRange {
        section: "sensors",
        key: "accel_offset_mg",
        value: |f| Some(f.sensors.accel_offset_mg),
        limit: Limit::between(Closed(0.0), Closed(1000.0), "mg"),
    },
    KeyRange {
        section: "sensors",
        key: "accel_drift_mg_rts",
        value: |f| Some(f.sensors.accel_drift_mg_rts),
        limit: Limit::between(Closed(0.0), Closed(100.0), "mg/√s"),
    },
    KeyRange {
        section: "sensors",
        key: "accel_lsb_mg",
        value: |f| Some(f.sensors.accel_lsb_mg),
        limit: Limit::between(Closed(0.0), Closed(100.0), "mg"),
    },
    KeyRange {
        section: "sensors",
        key: "steer_noise_deg",
        value: |f| Some(f.sensors.steer_noise_deg),
        limit: Limit::between(Closed(0.0), Closed(10.0), "°"),
    },
    KeyRange {
        section: "sensors",
        key: "steer_lsb_deg",
        value: |f| Some(f.sensors.steer_lsb_deg),
        limit: Limit::between(Closed(0.0), Closed(10.0), "°"),
    },
    KeyRange {
        section: "sensors",
        key: "wheel_angle_noise_deg",
        value: |f| Some(f.sensors.wheel_angle_noise_deg),
        limit: Limit::between(Closed(0.0), Closed(10.0), "°"),
    },
    KeyRange {
        section: "sensors",
        key: "wheel_angle_lsb_deg",
        value: |f| Some(f.sensors.wheel_angle_lsb_deg),
        limit: Limit::between(Closed(0.0), Closed(10.0), "°"),
    },
    KeyRange {
        section: "sensors",
        key: "wheel_speed_noise_kmh",
        value: |f| Some(f.sensors.wheel_speed_noise_kmh),
        limit: Limit::between(Closed(0.0), Closed(10.0), "km/h"),
    },
    KeyRange {
        section: "sensors",
        key: "wheel_speed_lsb_kmh",
        value: |f| Some(f.sensors.wheel_speed_lsb_kmh),
        limit: Limit::between(Closed(0.0), Closed(10.0), "km/h"),
    }, // `[estimator]`: the load prior as shares of `[vehicle]`, SI noise densities.
    KeyRange {
        section: "estimator",
        key: "m2_min",
        value: |f| Some(f.estimator.m2_min),
        limit: Limit::between(Open(0.0), Closed(10.0), "").because("a share of [vehicle]'s m2"),
    },
    KeyRange {
        section: "estimator",
        key: "m2_max",
        value: |f| Some(f.estimator.m2_max),
        limit: Limit::between(Open(0.0), Closed(10.0), "").because("a share of [vehicle]'s m2"),
    },
    KeyRange {
        section: "estimator",
        key: "h_min",
        value: |f| Some(f.estimator.h_min),
        limit: Limit::between(Open(0.0), Closed(10.0), "").because("a share of [vehicle]'s h"),
    },
    KeyRange {
        section: "estimator",
        key: "h_max",
        value: |f| Some(f.estimator.h_max),
        limit: Limit::between(Open(0.0), Closed(10.0), "").because("a share of [vehicle]'s h"),
    },
    KeyRange {
        section: "estimator",
        key: "speed_noise",
        value: |f| Some(f.estimator.speed_noise),
        limit: Limit::between(Closed(0.0), Closed(100.0), "m/s/√s"),
    },
    KeyRange {
        section: "estimator",
        key: "beta_noise",
        value: |f| Some(f.estimator.beta_noise),
        limit: Limit::between(Closed(0.0), Closed(10.0), "rad/√s"),
    },
    KeyRange {
        section: "estimator",
        key: "yaw_noise",
        value: |f| Some(f.estimator.yaw_noise),
        limit: Limit::between(Closed(0.0), Closed(10.0), "rad/s/√s"),
    },
    KeyRange {
        section: "estimator",
        key: "roll_noise",
        value: |f| Some(f.estimator.roll_noise),
        limit: Limit::between(Closed(0.0), Closed(10.0), "rad/√s"),
    },
    KeyRange {
        section: "estimator",
        key: "roll_rate_noise",
        value: |f| Some(f.estimator.roll_rate_noise),
        limit: Limit::between(Closed(0.0), Closed(100.0), "rad/s/√s"),
    },
    KeyRange {
        section: "estimator",
        key: "load_drift",
        value: |f| Some(f.estimator.load_drift),
        limit: Limit::between(Closed(0.0), Closed(1.0), "1/√s"),
    },
    KeyRange {
        section: "estimator",
        key: "nis_gate",
        value: |f| Some(f.estimator.nis_gate),
        limit: Limit::between(Open(0.0), Closed(1e6), ""),
    },
    KeyRange {
        section: "estimator",
        key: "load_excitation",
        value: |f| Some(f.estimator.load_excitation),
        limit: Limit::between(Closed(0.0), Closed(100.0), "m/s²"),
    },
    KeyRange {
        section: "estimator",
        key: "fade_rate",
        value: |f| Some(f.estimator.fade_rate),
        limit: Limit::between(Closed(0.0), Closed(100.0), "1/s"),
    },
    // `[brakes]`: the keys a file sets (the kinds' defaults are in range).
    KeyRange {
        section: "brakes",
        key: "delay_s",
        value: |f| f.brakes.delay_s,
        limit: Limit::between(Closed(0.0), Closed(MAX_BRAKE_DELAY_S), "s"),
    },
    KeyRange {
        section: "brakes",
        key: "time_constant_s",
        value: |f| f.brakes.time_constant_s,
        limit: Limit::between(Closed(0.0), Closed(MAX_BRAKE_TIME_CONSTANT_S), "s"),
    },
    // `[fmvss136]`, in the standard's units (ft, mph).
    KeyRange {
        section: "fmvss136",
        key: "radius_ft",
        value: |f| f.fmvss136.as_ref().map(|s| s.radius_ft),
        limit: Limit::between(Closed(30.0), Closed(3000.0), "ft"),
    },
    KeyRange {
        section: "fmvss136",
        key: "lane_width_ft",
        value: |f| f.fmvss136.as_ref().map(|s| s.lane_width_ft),
        limit: Limit::between(Closed(8.0), Closed(30.0), "ft"),
    },
    KeyRange {
        section: "fmvss136",
        key: "entry_length_m",
        value: |f| f.fmvss136.as_ref().map(|s| s.entry_length_m),
        limit: Limit::between(Closed(0.0), Closed(1e4), "m"),
    },
    KeyRange {
        section: "fmvss136",
        key: "speed_3s_mph",
        value: |f| f.fmvss136.as_ref().map(|s| s.speed_3s_mph),
        limit: Limit::between(Open(0.0), Closed(120.0), "mph"),
    },
    KeyRange {
        section: "fmvss136",
        key: "speed_4s_mph",
        value: |f| f.fmvss136.as_ref().map(|s| s.speed_4s_mph),
        limit: Limit::between(Open(0.0), Closed(120.0), "mph"),
    },
];

/// The range of a two-point driver key ([`super::DriverSection::two_point_keys`]):
/// gains \[rad/rad, 1/s], distances \[m], times \[s], the rate limit
/// \[°/s] and the angle limit `max_angle_deg` \[°].
pub fn two_point_limit(key: &str) -> Limit {
    match key {
        "k_far" | "k_near" | "k_integral" => Limit::between(Closed(0.0), Closed(100.0), ""),
        "near_distance" | "min_preview" => Limit::between(Open(0.0), Closed(1000.0), "m"),
        "preview_time" | "lag" => Limit::between(Open(0.0), Closed(10.0), "s"),
        "max_rate_deg_s" => Limit::between(Open(0.0), Closed(MAX_STEERING_RATE_DEG_S), "°/s"),
        _ => Limit::between(Open(0.0), Closed(MAX_STEERING_WHEEL_DEG), "°"),
    }
}

/// The range of every `[plant]` relative error (1 = +100 %).
pub const PLANT_ERROR_LIMIT: Limit =
    Limit::between(Open(-MAX_PLANT_ERROR), Open(MAX_PLANT_ERROR), "").because("a relative error");

/// A scenario name is one safe path component (it names `out/<name>/`):
/// 1 to 100 characters of letters, digits, `-`, `_`, `.`, `+`, not starting
/// with `.` or `-`. `Err` says why not.
pub fn check_name(name: &str) -> Result<(), NameError> {
    let ok = !name.is_empty()
        && name.chars().count() <= MAX_NAME_CHARS
        && !name.starts_with(['.', '-'])
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | '.' | '+'));
    if ok {
        Ok(())
    } else {
        Err(NameError {
            name: name.to_string(),
        })
    }
}

/// A scenario name that is not one safe folder name ([`check_name`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{}` is not allowed: a name is one folder name: 1 to 100 letters, digits, `-`, `_`, `.` or `+`, not starting with `.` or `-`", name.escape_debug())]
pub struct NameError {
    /// The name refused.
    pub name: String,
}

impl Scenario {
    /// Checks every range that serde cannot: the same checks as
    /// [`VehicleParams::validate`], [`ControllerSpec::validate`] and
    /// [`crate::sim::SimConfig::validate`] (located in the file), the
    /// [`KEY_RANGES`], the course, the driver, and RK4 stability of the step
    /// (see [`crate::sim::divergence`]). The sections in this order; the
    /// first error is returned.
    pub(crate) fn validate(&self) -> Result<(), ScenarioError> {
        let params = self.vehicle_params()?;
        self.actuator_order()?;
        self.check_scenario_name()?;
        self.check_road()?;
        self.check_initial()?;
        self.check_sim_and_end()?;
        self.check_pylons()?;
        self.check_driver()?;
        self.check_controller()?;
        self.check_stability(&params)?;
        self.check_load()?;
        self.check_plant()?;
        self.check_sensors()?;
        self.check_brakes()?;
        self.check_fmvss136()?;
        self.check_estimator(&params)?;
        self.check_profile()
    }

    /// `VALUE is not allowed: ALLOWED` about `section.key`.
    fn not_allowed(&self, section: &str, key: &str, v: f64, allowed: &str) -> ScenarioError {
        self.error(
            section,
            key,
            format!("{} is not allowed: {allowed}", Short(v)),
        )
    }

    /// `v` of `section.key` is within `limit`.
    fn check_limit(
        &self,
        section: &str,
        key: &str,
        v: f64,
        limit: &Limit,
    ) -> Result<(), ScenarioError> {
        if limit.interval.contains(v) {
            Ok(())
        } else {
            Err(self.not_allowed(section, key, v, &limit.allowed()))
        }
    }

    /// Every [`KEY_RANGES`] entry of `section`, in the table's order.
    fn check_ranges(&self, section: &str) -> Result<(), ScenarioError> {
        KEY_RANGES
            .iter()
            .filter(|r| r.section == section)
            .try_for_each(|r| match (r.value)(&self.file) {
                Some(v) => self.check_limit(r.section, r.key, v, &r.limit),
                None => Ok(()),
            })
    }

    /// `name` names the output folder (`out/<name>/`): one safe path
    /// component ([`check_name`]).
    fn check_scenario_name(&self) -> Result<(), ScenarioError> {
        match &self.file.name {
            Some(name) => check_name(name).map_err(|e| self.error("", "name", e.to_string())),
            None => Ok(()),
        }
    }

    /// `[road]`: its ranges.
    fn check_road(&self) -> Result<(), ScenarioError> {
        self.check_ranges("road")
    }

    /// `[initial]`: the start lane, the speed, and x on the road's length
    /// and y between its edges \[m].
    fn check_initial(&self) -> Result<(), ScenarioError> {
        let f = &self.file;
        let i = &f.initial;
        self.check_start_lane()?;
        self.check_ranges("initial")?;
        if !Interval::Between(Closed(0.0), Open(f.road.length)).contains(i.x) {
            return Err(self.not_allowed(
                "initial",
                "x",
                i.x,
                &format!("must be in [0, road.length = {}) m", Short(f.road.length)),
            ));
        }
        let road = self.road();
        let on_road = Interval::Between(Open(road.right_edge()), Open(road.left_edge()));
        match i.y {
            Some(y) if !on_road.contains(y) => Err(self.not_allowed(
                "initial",
                "y",
                y,
                &format!(
                    "must be on the road, in ({}, {}) m",
                    Short(road.right_edge()),
                    Short(road.left_edge())
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The start given as `lane` or as `y`, not both (a `Conflict`), and a
    /// written lane that exists.
    fn check_start_lane(&self) -> Result<(), ScenarioError> {
        let f = &self.file;
        if f.initial.lane.is_some() && f.initial.y.is_some() {
            return Err(self.error_of(
                ScenarioErrorKind::Conflict,
                "initial",
                "y",
                "give the start as `lane` or as `y`, not both",
            ));
        }
        match f.initial.lane {
            Some(lane) if lane >= f.road.lanes => Err(self.error(
                "initial",
                "lane",
                format!(
                    "lane {lane} does not exist: lanes are 0..{} (0 = right)",
                    f.road.lanes - 1
                ),
            )),
            _ => Ok(()),
        }
    }

    /// `[sim]` and `[end]`: [`crate::sim::SimConfig::validate`] located in
    /// the file, and `x_end` beyond the start and on the road \[m].
    fn check_sim_and_end(&self) -> Result<(), ScenarioError> {
        let f = &self.file;
        self.sim_config().validate().map_err(|e| {
            let (section, key) = match e.field {
                "t_max" => ("end", "t_max"),
                "telemetry_every" => ("sim", "telemetry_every"),
                "controller_delay_samples" => ("sim", "controller_delay_samples"),
                _ => ("sim", "dt"),
            };
            self.not_allowed(section, key, e.value, &e.allowed)
        })?;
        let beyond_start = Interval::Between(Open(f.initial.x), Closed(f.road.length));
        match f.end.x_end {
            Some(x_end) if !beyond_start.contains(x_end) => Err(self.not_allowed(
                "end",
                "x_end",
                x_end,
                &format!(
                    "must be beyond initial.x = {} m and within the road (≤ road.length = {} m)",
                    Short(f.initial.x),
                    Short(f.road.length)
                ),
            )),
            _ => Ok(()),
        }
    }

    /// `[pylons]`: the ranges; the alternating course's lanes, blocked lane
    /// and number of cones; the number of explicit cones; every pylon on
    /// the road's length.
    fn check_pylons(&self) -> Result<(), ScenarioError> {
        let f = &self.file;
        let pl = &f.pylons;
        self.check_ranges("pylons")?;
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
            PylonLayout::Points if pl.points.len() as u64 > MAX_PYLONS => {
                return Err(self.error(
                    "pylons",
                    "points",
                    format!(
                        "{} pylons; at most {MAX_PYLONS} on a course",
                        pl.points.len()
                    ),
                ));
            }
            _ => {}
        }
        self.check_pylons_on_road()
    }

    /// Every pylon on the road's length \[m] (a course past the road's
    /// end, or before its start, is not the course the file describes).
    fn check_pylons_on_road(&self) -> Result<(), ScenarioError> {
        let f = &self.file;
        let key = match f.pylons.layout {
            PylonLayout::Points => "points",
            PylonLayout::Alternating => "first_x",
            _ => "start_x",
        };
        let on_length = Interval::Between(Closed(0.0), Closed(f.road.length));
        match self
            .course()?
            .pylons
            .iter()
            .find(|p| !on_length.contains(p.x))
        {
            Some(p) => Err(self.error(
                "pylons",
                key,
                format!(
                    "a pylon at x = {} m is off the road's length [0, {}] m (road.length)",
                    Short(p.x),
                    Short(f.road.length)
                ),
            )),
            None => Ok(()),
        }
    }

    /// `[driver]`: what its kind takes, the two-point keys, the ranges, the
    /// manoeuvres' angles within the steering-wheel limit, a profile given.
    fn check_driver(&self) -> Result<(), ScenarioError> {
        self.check_driver_inputs()?;
        self.check_two_point_keys()?;
        self.check_ranges("driver")?;
        self.check_manoeuvre_angles()?;
        let d = &self.file.driver;
        if d.kind == DriverKind::Profile && d.points.is_empty() && d.file.is_none() {
            return Err(self.error("driver", "kind", "a `profile` driver needs `points = [[t_s, steer_deg], ...]` or `file = \"profile.csv\"`"));
        }
        Ok(())
    }

    /// A profile (`points`, `file`) only for `kind = "profile"`, and one of
    /// them; a known preset.
    fn check_driver_inputs(&self) -> Result<(), ScenarioError> {
        let d = &self.file.driver;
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
        Ok(())
    }

    /// Every two-point key that is set, within [`two_point_limit`].
    fn check_two_point_keys(&self) -> Result<(), ScenarioError> {
        self.file
            .driver
            .two_point_keys()
            .into_iter()
            .try_for_each(|(key, value, _)| match value {
                Some(v) => self.check_limit("driver", key, v, &two_point_limit(key)),
                None => Ok(()),
            })
    }

    /// A manoeuvre's `amplitude_deg` and a ramp's `max_deg` within the
    /// steering-wheel limit `max_angle_deg` \[deg].
    fn check_manoeuvre_angles(&self) -> Result<(), ScenarioError> {
        let d = &self.file.driver;
        let max_angle_deg = d.steering_wheel_limit_deg();
        let manoeuvre = matches!(
            d.kind,
            DriverKind::RampSteer
                | DriverKind::JTurn
                | DriverKind::Fishhook
                | DriverKind::SineWithDwell
        );
        if let (true, Some(a)) = (manoeuvre, d.amplitude_deg) {
            if !Interval::Within(max_angle_deg).contains(a) {
                return Err(self.not_allowed(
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
        if d.kind == DriverKind::RampSteer
            && !Interval::Between(Open(0.0), Closed(max_angle_deg)).contains(d.max_deg)
        {
            return Err(self.not_allowed(
                "driver",
                "max_deg",
                d.max_deg,
                &format!("must be in (0, max_angle_deg = {}]°", Short(max_angle_deg)),
            ));
        }
        Ok(())
    }

    /// `[controller]`: [`ControllerSpec::validate`] located in the file,
    /// and a sample period Δt \[s] that is a whole multiple k·dt of the
    /// physics step (the controller samples every k steps).
    fn check_controller(&self) -> Result<(), ScenarioError> {
        let f = &self.file;
        f.controller
            .validate()
            .map_err(|e| self.not_allowed("controller", e.field, e.value, &e.allowed))?;
        let Some(sp) = f.controller.sample_period() else {
            return Ok(());
        };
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
        Ok(())
    }

    /// RK4 stability of the plant `params` at `sim.dt` \[s] and of the
    /// predictive RAC's model at its `prediction_step` \[s].
    fn check_stability(&self, params: &VehicleParams) -> Result<(), ScenarioError> {
        check_step_stability(params, self.file.sim.dt, MIN_DT).map_err(|e| {
            let (section, key) = self.blame("vehicle", e.involves, "sim", "dt");
            self.error(section, key, e.to_string())
        })?;
        if let ControllerSpec::RacPredictive(p) = &self.file.controller {
            check_step_stability(params, p.prediction_step, MIN_PREDICTION_STEP).map_err(|e| {
                self.error(
                    "controller",
                    "prediction_step",
                    format!("the predictive RAC's model: {e}"),
                )
            })?;
        }
        Ok(())
    }

    /// `[load]`: the payload as `preset` or as `payload_kg` and `payload_h`
    /// (a preset with either key: `Conflict`; one key alone, or an empty
    /// section: `Missing`), the ranges, a vehicle whose body has a positive
    /// own roll inertia, and the loaded plant valid and RK4-stable at
    /// `sim.dt` ([`Scenario::loaded_params`]).
    fn check_load(&self) -> Result<(), ScenarioError> {
        let Some(load) = &self.file.load else {
            return Ok(());
        };
        let presets: Vec<&str> = LoadPreset::ALL.iter().map(|p| p.0).collect();
        let explicit = [
            ("payload_kg", load.payload_kg),
            ("payload_h", load.payload_h),
        ];
        if load.preset.is_some() {
            if let Some((key, _)) = explicit.iter().find(|(_, v)| v.is_some()) {
                return Err(self.error_of(
                    ScenarioErrorKind::Conflict,
                    "load",
                    key,
                    "give the payload as `preset` or as `payload_kg` and `payload_h`, not both",
                ));
            }
        } else {
            match (load.payload_kg, load.payload_h) {
                (None, None) => {
                    return Err(self.error_of(
                        ScenarioErrorKind::Missing,
                        "",
                        "load",
                        format!(
                            "`[load]` needs a `preset` ({}) or `payload_kg` and `payload_h`; without the section the plant is [vehicle]",
                            presets.join(", ")
                        ),
                    ));
                }
                (Some(_), None) => {
                    return Err(self.error_of(
                        ScenarioErrorKind::Missing,
                        "load",
                        "payload_h",
                        "`payload_kg` needs `payload_h`, the height of the payload's CG above the road [m]",
                    ));
                }
                (None, Some(_)) => {
                    return Err(self.error_of(
                        ScenarioErrorKind::Missing,
                        "load",
                        "payload_kg",
                        "`payload_h` needs `payload_kg`, the payload's mass [kg]",
                    ));
                }
                (Some(_), Some(_)) => {}
            }
        }
        self.check_ranges("load")?;
        let plant = self.loaded_params()?;
        check_step_stability(&plant, self.file.sim.dt, MIN_DT).map_err(|e| {
            self.error(
                "load",
                self.load_key(e.involves),
                format!("the plant with this payload: {e}"),
            )
        })
    }

    /// `[plant]`: every relative error within [`PLANT_ERROR_LIMIT`], and
    /// the plant they make valid and RK4-stable at `sim.dt`.
    fn check_plant(&self) -> Result<(), ScenarioError> {
        let errors = self.file.plant.errors();
        for &(key, e) in &errors {
            self.check_limit("plant", key, e, &PLANT_ERROR_LIMIT)?;
        }
        if errors.is_empty() {
            return Ok(());
        }
        let plant = self.plant_params()?;
        check_step_stability(&plant, self.file.sim.dt, MIN_DT).map_err(|e| {
            self.error(
                "sim",
                "dt",
                format!("the plant with its [plant] errors: {e}"),
            )
        })
    }

    /// `[sensors]`: the ranges, and with `kind = "imu"` a sample period
    /// 1/rate_hz and a delay that are whole numbers of `sim.dt` (the sensor
    /// model samples every k physics steps and holds each measurement n
    /// steps; `crate::sense::sample_steps`, `delay_steps`).
    fn check_sensors(&self) -> Result<(), ScenarioError> {
        self.check_ranges("sensors")?;
        let s = &self.file.sensors;
        if s.kind != SensorKind::Imu {
            return Ok(());
        }
        let dt = self.file.sim.dt;
        sample_steps(s.rate_hz, dt).map_err(|e| {
            self.error_of(
                ScenarioErrorKind::Conflict,
                "sensors",
                "rate_hz",
                e.to_string(),
            )
        })?;
        delay_steps(s.delay_s, dt).map_err(|e| {
            self.error_of(
                ScenarioErrorKind::Conflict,
                "sensors",
                "delay_s",
                e.to_string(),
            )
        })?;
        Ok(())
    }

    /// `[brakes]`: the ranges, and a transport delay that is a whole number
    /// of `sim.dt` (the delay line holds one demand per physics step).
    fn check_brakes(&self) -> Result<(), ScenarioError> {
        self.check_ranges("brakes")?;
        crate::vehicle::BrakeSystem::new(self.file.brakes.config(), self.file.sim.dt).map_err(
            |e| {
                self.error_of(
                    ScenarioErrorKind::Conflict,
                    "brakes",
                    "delay_s",
                    e.to_string(),
                )
            },
        )?;
        Ok(())
    }

    /// `[fmvss136]`: the ranges, and no `driver.kind` (the test drives its
    /// own path follower).
    fn check_fmvss136(&self) -> Result<(), ScenarioError> {
        if self.file.fmvss136.is_none() {
            return Ok(());
        }
        self.check_ranges("fmvss136")?;
        if self.file.driver.kind != DriverKind::Straight {
            return Err(self.error_of(
                ScenarioErrorKind::Conflict,
                "driver",
                "kind",
                "the [fmvss136] J-turn drives its own path follower: leave driver.kind unset",
            ));
        }
        Ok(())
    }

    /// `[estimator]`: the ranges, each prior interval not empty, and with
    /// `kind = "ekf"` the `[sensors] kind = "imu"` it estimates from and a
    /// vehicle the payload rule has a body for (its load model).
    fn check_estimator(&self, params: &VehicleParams) -> Result<(), ScenarioError> {
        self.check_ranges("estimator")?;
        let e = &self.file.estimator;
        for (lo, hi, lo_v, hi_v, of) in [
            ("m2_min", "m2_max", e.m2_min, e.m2_max, "m2"),
            ("h_min", "h_max", e.h_min, e.h_max, "h"),
        ] {
            if lo_v >= hi_v {
                return Err(self.error_of(
                    ScenarioErrorKind::Conflict,
                    "estimator",
                    hi,
                    format!(
                        "{} is not above `{lo}` = {}: the load prior of {of} is the interval [{lo}, {hi}]",
                        Short(hi_v),
                        Short(lo_v)
                    ),
                ));
            }
        }
        if e.kind != EstimatorKind::Ekf {
            return Ok(());
        }
        if self.file.sensors.kind != SensorKind::Imu {
            return Err(self.error_of(
                ScenarioErrorKind::Conflict,
                "estimator",
                "kind",
                "\"ekf\" estimates from the sensors' measurements: it needs [sensors] kind = \"imu\" \
                 (the sensors are \"ideal\", nothing is measured)",
            ));
        }
        Body::of(params).map(|_| ()).map_err(|err| {
            self.error(
                "estimator",
                "kind",
                format!("the estimator's load model: {err}"),
            )
        })
    }

    /// A profile driver's profile loads (the file or the points).
    fn check_profile(&self) -> Result<(), ScenarioError> {
        if self.file.driver.kind == DriverKind::Profile {
            self.profile()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn load(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_str(text, Path::new("t.toml"))
    }

    #[test]
    fn a_start_given_as_lane_and_as_y_is_refused() {
        let e = load("[vehicle]\n[initial]\nlane = 1\ny = 0.5\n").unwrap_err();
        assert_eq!(e.kind, ScenarioErrorKind::Conflict);
        assert_eq!(
            e.to_string(),
            "t.toml:4:5: `initial.y`: give the start as `lane` or as `y`, not both"
        );
        // Each alone is a start.
        assert_eq!(
            load("[vehicle]\n[initial]\nlane = 1\n")
                .unwrap()
                .start_lane(),
            1
        );
        assert_eq!(
            load("[vehicle]\n[initial]\ny = 0.5\n")
                .unwrap()
                .start_lane(),
            1
        );
        assert_eq!(load("[vehicle]\n").unwrap().start_lane(), 0);
    }

    #[test]
    fn a_start_y_in_the_left_lane_starts_the_alternating_course_there() {
        let course =
            "[vehicle]\n[pylons]\nlayout = \"alternating\"\n[driver]\nkind = \"path-follower\"\n";
        let by_y = load(&format!("{course}[initial]\ny = 1.5\n")).unwrap();
        let by_lane = load(&format!("{course}[initial]\nlane = 1\n")).unwrap();
        let right = load(course).unwrap();
        let road = by_y.road();
        assert_eq!(by_y.start_lane(), 1);
        assert_eq!(by_y.start_position(), (0.0, 1.5));
        let path = by_y.course().unwrap().path;
        assert_eq!(path[0].y, road.lane_center(1));
        assert_eq!(path, by_lane.course().unwrap().path);
        assert_ne!(path, right.course().unwrap().path);
        assert_eq!(right.course().unwrap().path[0].y, road.lane_center(0));
    }

    #[test]
    fn the_table_writes_the_messages_of_its_ranges() {
        let allowed: Vec<String> = KEY_RANGES
            .iter()
            .map(|r| format!("{}.{}: {}", r.section, r.key, r.limit.allowed()))
            .collect();
        assert_eq!(
            allowed,
            [
                "road.length: must be in (0, 1e6] m",
                "road.lane_width: must be in [2, 100] m (a narrower lane holds no truck)",
                "road.lanes: must be in [1, 1000]",
                "initial.speed_kmh: must be in [0, 200] km/h",
                "pylons.radius: must be in (0, 10] m",
                "pylons.height: must be in (0, 10] m",
                "pylons.spacing: must be in (0, 1e6] m",
                "pylons.vehicle_width: must be in (0, 20] m",
                "driver.lane_change_length: must be in (0, 1000] m",
                "driver.lane_change_max_g: must be in (0, 1] g",
                "driver.lane_change_lead: must be in [0, 1000] m",
                "driver.frequency: must be in (0, 100] Hz",
                "driver.rate_deg_s: must be in (0, 1e5] °/s",
                "driver.start: must be in [0, 3600] s",
                "driver.dwell: must be in [0, 3600] s",
                "driver.reversal_after: must be in [0, 3600] s",
                "driver.reversal_roll_rate_deg_s: must be in (0, 1e4] °/s",
                "driver.scalar: must be within ±100",
                "load.payload_kg: must be in [0, 1e5] kg",
                "load.payload_h: must be in (0, 10] m",
                "sensors.rate_hz: must be in (0, 1e4] Hz",
                "sensors.delay_s: must be in [0, 1] s",
                "sensors.imu_height: must be within ±10 m",
                "sensors.gyro_noise_dps: must be in [0, 100] °/s",
                "sensors.gyro_offset_dps: must be in [0, 100] °/s",
                "sensors.gyro_drift_dps_rts: must be in [0, 10] °/s/√s",
                "sensors.gyro_lsb_dps: must be in [0, 10] °/s",
                "sensors.accel_noise_mg: must be in [0, 1000] mg",
                "sensors.accel_offset_mg: must be in [0, 1000] mg",
                "sensors.accel_drift_mg_rts: must be in [0, 100] mg/√s",
                "sensors.accel_lsb_mg: must be in [0, 100] mg",
                "sensors.steer_noise_deg: must be in [0, 10] °",
                "sensors.steer_lsb_deg: must be in [0, 10] °",
                "sensors.wheel_angle_noise_deg: must be in [0, 10] °",
                "sensors.wheel_angle_lsb_deg: must be in [0, 10] °",
                "sensors.wheel_speed_noise_kmh: must be in [0, 10] km/h",
                "sensors.wheel_speed_lsb_kmh: must be in [0, 10] km/h",
                "estimator.m2_min: must be in (0, 10] (a share of [vehicle]'s m2)",
                "estimator.m2_max: must be in (0, 10] (a share of [vehicle]'s m2)",
                "estimator.h_min: must be in (0, 10] (a share of [vehicle]'s h)",
                "estimator.h_max: must be in (0, 10] (a share of [vehicle]'s h)",
                "estimator.speed_noise: must be in [0, 100] m/s/√s",
                "estimator.beta_noise: must be in [0, 10] rad/√s",
                "estimator.yaw_noise: must be in [0, 10] rad/s/√s",
                "estimator.roll_noise: must be in [0, 10] rad/√s",
                "estimator.roll_rate_noise: must be in [0, 100] rad/s/√s",
                "estimator.load_drift: must be in [0, 1] 1/√s",
                "estimator.nis_gate: must be in (0, 1e6]",
                "estimator.load_excitation: must be in [0, 100] m/s²",
                "estimator.fade_rate: must be in [0, 100] 1/s",
                "brakes.delay_s: must be in [0, 2] s",
                "brakes.time_constant_s: must be in [0, 5] s",
                "fmvss136.radius_ft: must be in [30, 3000] ft",
                "fmvss136.lane_width_ft: must be in [8, 30] ft",
                "fmvss136.entry_length_m: must be in [0, 1e4] m",
                "fmvss136.speed_3s_mph: must be in (0, 120] mph",
                "fmvss136.speed_4s_mph: must be in (0, 120] mph",
            ]
        );
        assert_eq!(
            PLANT_ERROR_LIMIT.allowed(),
            "must be in (-0.9, 0.9) (a relative error)"
        );
        assert_eq!(
            two_point_limit("max_angle_deg").allowed(),
            "must be in (0, 3600] °"
        );
        assert_eq!(
            KEY_RANGES[1].markdown(),
            "`road.lane_width`: [2, 100] m (a narrower lane holds no truck)"
        );
    }

    #[test]
    fn the_ends_are_open_or_closed() {
        let i = Interval::Between(Closed(0.0), Open(1.0));
        assert!(i.contains(0.0) && i.contains(0.5) && !i.contains(1.0) && !i.contains(-1e-9));
        assert!(!i.contains(f64::NAN));
        let w = Interval::Within(2.0);
        assert!(w.contains(-2.0) && w.contains(2.0) && !w.contains(2.5) && !w.contains(f64::NAN));
    }

    #[test]
    fn every_default_is_within_its_range() {
        let f = ScenarioFile::default();
        for r in &KEY_RANGES {
            if let Some(v) = (r.value)(&f) {
                assert!(
                    r.limit.interval.contains(v),
                    "{}.{} = {v}",
                    r.section,
                    r.key
                );
            }
        }
    }
}
