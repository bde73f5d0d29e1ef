//! Vehicle parameters (docs/model.md §2), presets and validation.
//!
//! All values SI: kg, m, kg m², N/rad, N m/rad, N m s/rad, s/m, rad, rad/s.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::numfmt::Short;

/// Gravitational acceleration \[m/s²].
pub const G: f64 = 9.81;

/// Parameters of the extended one-track model with roll mass, its tyres,
/// steering actuator and longitudinal dynamics.
///
/// Every field can be overridden from a scenario file by its name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Non-rolling (chassis) mass m1 \[kg].
    pub m1: f64,
    /// Height of the chassis CG above the road z1 \[m].
    pub z1: f64,
    /// Rolling load mass m2 \[kg].
    pub m2: f64,
    /// Roll inertia of m2 about its own CG J_x \[kg m²].
    pub j_x: f64,
    /// Yaw inertia of the whole vehicle J_z \[kg m²].
    pub j_z: f64,
    /// CG to front axle l_f \[m].
    pub l_f: f64,
    /// CG to rear axle l_r \[m].
    pub l_r: f64,
    /// Track width T \[m].
    pub track: f64,
    /// Roll-joint height above the road h_R \[m].
    pub h_roll: f64,
    /// Height of the m2 CG above the roll joint h \[m].
    pub h: f64,
    /// Roll stiffness c_φ \[N m/rad].
    pub c_phi: f64,
    /// Roll damping d_φ \[N m s/rad].
    pub d_phi: f64,
    /// Front axle cornering stiffness C_α,f \[N/rad].
    pub c_alpha_f: f64,
    /// Rear axle cornering stiffness C_α,r \[N/rad].
    pub c_alpha_r: f64,
    /// Front axle longitudinal slip stiffness C_s,f \[N].
    pub c_s_f: f64,
    /// Rear axle longitudinal slip stiffness C_s,r \[N].
    pub c_s_r: f64,
    /// Peak friction coefficient μ0 \[–].
    pub mu0: f64,
    /// Friction reduction with slip speed A_s \[s/m].
    pub a_s: f64,
    /// Steering ratio i_s (steering-wheel angle / road-wheel angle) \[–].
    pub steering_ratio: f64,
    /// Road-wheel angle limit ξ1,max \[rad].
    pub xi_max: f64,
    /// Road-wheel angle rate limit ξ̇1,max \[rad/s].
    pub xi_rate_max: f64,
    /// Actuator: natural frequency of the second-order part \[Hz].
    pub actuator_fn_hz: f64,
    /// Actuator: damping ratio of the second-order part \[–].
    pub actuator_zeta: f64,
    /// Actuator: corner frequency of the first-order part \[Hz].
    pub actuator_fa_hz: f64,
    /// Rolling resistance coefficient \[–].
    pub rolling_resistance: f64,
    /// Drag area c_d·A \[m²].
    pub drag_area: f64,
    /// Air density \[kg/m³].
    pub air_density: f64,
    /// Maximum drive power at the wheels \[W].
    pub max_drive_power: f64,
    /// Maximum drive force (traction limit of the driveline) \[N].
    pub max_drive_force: f64,
    /// Maximum braking deceleration at full pedal \[m/s²].
    pub max_brake_decel: f64,
    /// Share of the braking force on the front axle \[–].
    pub brake_front_share: f64,
    /// Cruise controller gain: commanded acceleration per speed error \[1/s].
    pub cruise_gain: f64,
    /// Overall body width for drawing and pylon contact \[m].
    pub width: f64,
    /// Overall body length \[m].
    pub length: f64,
    /// Tyre radius \[m].
    pub wheel_radius: f64,
}

/// Named parameter sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Single-unit truck, load CG 1.15 m above the roll joint.
    Truck,
    /// The paper's experiment: the same truck with h = 1.8 m.
    TruckHighCg,
}

impl Preset {
    /// All presets with their scenario names.
    pub const ALL: [(&'static str, Preset); 2] = [
        ("truck", Preset::Truck),
        ("truck-high-cg", Preset::TruckHighCg),
    ];

    /// Parses a preset name (`truck`, `truck-high-cg`).
    pub fn from_name(name: &str) -> Option<Preset> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|(_, p)| *p)
    }

    /// The parameter set of this preset.
    pub fn params(self) -> VehicleParams {
        let mut p = VehicleParams::truck();
        if self == Preset::TruckHighCg {
            p.h = 1.8;
        }
        p
    }
}

/// A parameter outside its admissible range.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("vehicle parameter `{field}` = {}: {allowed}", Short(*.value))]
pub struct ParamError {
    /// Field name as in the scenario file.
    pub field: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What is allowed.
    pub allowed: String,
    /// Every field the violated condition involves (`field` first); a
    /// scenario names the one it set, e.g. `h` for c_φ > m2 g h.
    pub involves: &'static [&'static str],
}

/// The field names with a `'static` home (for [`ParamError::involves`]).
static FIELD_NAMES: [&str; 35] = VehicleParams::FIELDS;

/// Admissible range of a vehicle parameter: `lo` (inclusive or not) to `hi` (inclusive).
struct Range {
    lo: f64,
    lo_inclusive: bool,
    hi: f64,
    unit: &'static str,
}

/// The documented range of every field (SI units). Upper bounds are far
/// beyond any real truck; they keep every derived number finite.
fn range_of(name: &str) -> Range {
    let r = |lo: f64, lo_inclusive: bool, hi: f64, unit: &'static str| Range {
        lo,
        lo_inclusive,
        hi,
        unit,
    };
    match name {
        "m1" | "m2" => r(0.0, false, 1e6, "kg"),
        "z1" | "h_roll" | "h" => r(0.0, false, 10.0, "m"),
        "j_x" | "j_z" => r(0.0, false, 1e8, "kg m²"),
        "l_f" | "l_r" | "track" | "width" => r(0.0, false, 20.0, "m"),
        "length" => r(0.0, false, 50.0, "m"),
        "wheel_radius" => r(0.0, false, 5.0, "m"),
        "c_phi" => r(0.0, false, 1e15, "N m/rad"),
        "d_phi" => r(0.0, true, 1e15, "N m s/rad"),
        "c_alpha_f" | "c_alpha_r" => r(0.0, false, 1e9, "N/rad"),
        "c_s_f" | "c_s_r" => r(0.0, false, 1e9, "N"),
        "mu0" => r(0.0, false, 2.0, ""),
        "a_s" => r(0.0, true, 1.0, "s/m"),
        "steering_ratio" => r(0.0, false, 100.0, ""),
        "xi_max" => r(0.0, false, 1.5, "rad"),
        "xi_rate_max" => r(0.0, false, 100.0, "rad/s"),
        "actuator_fn_hz" | "actuator_fa_hz" => r(0.0, false, 1000.0, "Hz"),
        "actuator_zeta" => r(0.0, false, 5.0, ""),
        "rolling_resistance" | "brake_front_share" => r(0.0, true, 1.0, ""),
        "drag_area" => r(0.0, true, 100.0, "m²"),
        "air_density" => r(0.0, true, 10.0, "kg/m³"),
        "max_drive_power" => r(0.0, false, 1e8, "W"),
        "max_drive_force" => r(0.0, false, 1e7, "N"),
        "max_brake_decel" => r(0.0, false, 50.0, "m/s²"),
        "cruise_gain" => r(0.0, false, 100.0, "1/s"),
        _ => r(0.0, false, f64::MAX, ""),
    }
}

/// The parameters that get random relative errors in parameter-error
/// studies (the box ℛ of eq. 11; the adversarial suite's plants), by scenario name.
pub const ERROR_PARAMS: [&str; 8] = [
    "m2",
    "h",
    "j_x",
    "c_phi",
    "d_phi",
    "c_alpha_f",
    "c_alpha_r",
    "mu0",
];

impl VehicleParams {
    /// The `truck` preset (docs/model.md §2).
    pub fn truck() -> Self {
        Self {
            m1: 1800.0,
            z1: 0.5,
            m2: 12_500.0,
            j_x: 24_000.0,
            j_z: 35_000.0,
            l_f: 1.95,
            l_r: 1.54,
            track: 2.0,
            h_roll: 0.6,
            h: 1.15,
            c_phi: 1.2e6,
            d_phi: 1.0e5,
            c_alpha_f: 582e3,
            c_alpha_r: 783e3,
            c_s_f: 1.0e6,
            c_s_r: 1.6e6,
            mu0: 0.9,
            a_s: 0.015,
            steering_ratio: 20.0,
            xi_max: 0.6,
            xi_rate_max: 0.6,
            actuator_fn_hz: 3.0,
            actuator_zeta: 0.8,
            actuator_fa_hz: 10.0,
            rolling_resistance: 0.007,
            drag_area: 5.6,
            air_density: 1.2,
            max_drive_power: 250e3,
            max_drive_force: 40e3,
            max_brake_decel: 6.0,
            brake_front_share: 0.6,
            cruise_gain: 1.0,
            width: 2.5,
            length: 8.0,
            wheel_radius: 0.5,
        }
    }

    /// Total mass m = m1 + m2 \[kg].
    pub fn mass(&self) -> f64 {
        self.m1 + self.m2
    }
    /// Wheelbase l = l_f + l_r \[m].
    pub fn wheelbase(&self) -> f64 {
        self.l_f + self.l_r
    }
    /// Composite CG height h_cg = (m1 z1 + m2 (h_R + h)) / m \[m] (docs/model.md §6).
    pub fn h_cg(&self) -> f64 {
        (self.m1 * self.z1 + self.m2 * (self.h_roll + self.h)) / self.mass()
    }
    /// Static stability factor SSF = T / (2 h_cg) \[–].
    pub fn static_stability_factor(&self) -> f64 {
        self.track / (2.0 * self.h_cg())
    }
    /// Understeer gradient K = (m/l)(l_r/C_α,f − l_f/C_α,r) \[s²/m]... in the
    /// form of docs/model.md §6: steady yaw rate r = v ξ1 / (l + K v²), K in \[s²/m].
    pub fn understeer_k(&self) -> f64 {
        self.mass() / self.wheelbase() * (self.l_r / self.c_alpha_f - self.l_f / self.c_alpha_r)
    }
    /// Net roll stiffness c_φ − m2 g h \[N m/rad]; must be positive.
    pub fn net_roll_stiffness(&self) -> f64 {
        self.c_phi - self.m2 * G * self.h
    }
    /// Steady roll angle per lateral acceleration φ/a_y = m2 h / (c_φ − m2 g h) \[rad s²/m].
    pub fn roll_gain(&self) -> f64 {
        self.m2 * self.h / self.net_roll_stiffness()
    }
    /// Roll-compliant steady lift-off threshold a_y*/g (docs/model.md §6).
    pub fn steady_lift_threshold_g(&self) -> f64 {
        let m = self.mass();
        m * self.track
            / (2.0
                * (self.m2 * (self.h_roll + self.h)
                    + self.m1 * self.z1
                    + self.m2 * self.m2 * G * self.h * self.h / self.net_roll_stiffness()))
    }
    /// Undamped natural frequency of the roll mode with the chassis held
    /// laterally, ω_n = sqrt((c_φ − m2 g h)/(J_x + m2 h²)) \[rad/s] (docs/model.md §6).
    pub fn roll_natural_frequency(&self) -> f64 {
        (self.net_roll_stiffness() / (self.j_x + self.m2 * self.h * self.h)).sqrt()
    }
    /// Damping ratio of that roll mode, ζ = d_φ / (2 sqrt((c_φ − m2 g h)(J_x + m2 h²))).
    pub fn roll_damping_ratio(&self) -> f64 {
        self.d_phi
            / (2.0 * (self.net_roll_stiffness() * (self.j_x + self.m2 * self.h * self.h)).sqrt())
    }

    /// Looks up a field by its scenario name (for overrides and error messages).
    pub fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "m1" => &mut self.m1,
            "z1" => &mut self.z1,
            "m2" => &mut self.m2,
            "j_x" => &mut self.j_x,
            "j_z" => &mut self.j_z,
            "l_f" => &mut self.l_f,
            "l_r" => &mut self.l_r,
            "track" => &mut self.track,
            "h_roll" => &mut self.h_roll,
            "h" => &mut self.h,
            "c_phi" => &mut self.c_phi,
            "d_phi" => &mut self.d_phi,
            "c_alpha_f" => &mut self.c_alpha_f,
            "c_alpha_r" => &mut self.c_alpha_r,
            "c_s_f" => &mut self.c_s_f,
            "c_s_r" => &mut self.c_s_r,
            "mu0" => &mut self.mu0,
            "a_s" => &mut self.a_s,
            "steering_ratio" => &mut self.steering_ratio,
            "xi_max" => &mut self.xi_max,
            "xi_rate_max" => &mut self.xi_rate_max,
            "actuator_fn_hz" => &mut self.actuator_fn_hz,
            "actuator_zeta" => &mut self.actuator_zeta,
            "actuator_fa_hz" => &mut self.actuator_fa_hz,
            "rolling_resistance" => &mut self.rolling_resistance,
            "drag_area" => &mut self.drag_area,
            "air_density" => &mut self.air_density,
            "max_drive_power" => &mut self.max_drive_power,
            "max_drive_force" => &mut self.max_drive_force,
            "max_brake_decel" => &mut self.max_brake_decel,
            "brake_front_share" => &mut self.brake_front_share,
            "cruise_gain" => &mut self.cruise_gain,
            "width" => &mut self.width,
            "length" => &mut self.length,
            "wheel_radius" => &mut self.wheel_radius,
            _ => return None,
        })
    }

    /// Scales fields by relative errors: for each `(name, e)` the field of
    /// that scenario name is multiplied by `1 + e` (names that are no field
    /// are skipped). Parameter-error studies build their plants with it.
    pub fn apply_relative_errors<N: AsRef<str>>(
        &mut self,
        errors: impl IntoIterator<Item = (N, f64)>,
    ) {
        for (name, e) in errors {
            if let Some(v) = self.field_mut(name.as_ref()) {
                *v *= 1.0 + e;
            }
        }
    }

    /// Names of all fields, in declaration order.
    pub const FIELDS: [&'static str; 35] = [
        "m1",
        "z1",
        "m2",
        "j_x",
        "j_z",
        "l_f",
        "l_r",
        "track",
        "h_roll",
        "h",
        "c_phi",
        "d_phi",
        "c_alpha_f",
        "c_alpha_r",
        "c_s_f",
        "c_s_r",
        "mu0",
        "a_s",
        "steering_ratio",
        "xi_max",
        "xi_rate_max",
        "actuator_fn_hz",
        "actuator_zeta",
        "actuator_fa_hz",
        "rolling_resistance",
        "drag_area",
        "air_density",
        "max_drive_power",
        "max_drive_force",
        "max_brake_decel",
        "brake_front_share",
        "cruise_gain",
        "width",
        "length",
        "wheel_radius",
    ];

    /// Checks every field against its documented range (finite, and within
    /// the bounds of `range_of`, e.g. `m2` in (0, 1e6] kg), and static roll
    /// stability c_φ > m2 g h (docs/model.md §1).
    pub fn validate(&self) -> Result<(), ParamError> {
        let mut copy = self.clone();
        for name in Self::FIELDS {
            let value = *copy.field_mut(name).expect("field list matches field_mut");
            let field: &'static str = name;
            let one: &'static [&'static str] = match FIELD_NAMES.iter().position(|f| *f == name) {
                Some(i) => std::slice::from_ref(&FIELD_NAMES[i]),
                None => &[],
            };
            if !value.is_finite() {
                return Err(ParamError {
                    field,
                    value,
                    allowed: "must be a finite number".into(),
                    involves: one,
                });
            }
            let r = range_of(name);
            let above_lo = if r.lo_inclusive {
                value >= r.lo
            } else {
                value > r.lo
            };
            if !(above_lo && value <= r.hi) {
                let unit = if r.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", r.unit)
                };
                let allowed = if value < r.lo || (!r.lo_inclusive && value == r.lo) {
                    format!(
                        "must be {} {}",
                        if r.lo_inclusive { "≥" } else { ">" },
                        r.lo
                    )
                } else {
                    format!(
                        "must be in {}{}, {}]{unit}",
                        if r.lo_inclusive { "[" } else { "(" },
                        Short(r.lo),
                        Short(r.hi)
                    )
                };
                return Err(ParamError {
                    field,
                    value,
                    allowed,
                    involves: one,
                });
            }
        }
        if self.net_roll_stiffness() <= 0.0 {
            return Err(ParamError {
                field: "c_phi",
                value: self.c_phi,
                allowed: format!(
                    "must exceed m2·g·h = {} N m/rad for static roll stability (c_phi > m2 g h; c_phi = {}, m2 = {} kg, h = {} m)",
                    Short((self.m2 * G * self.h).round()),
                    Short(self.c_phi),
                    Short(self.m2),
                    Short(self.h)
                ),
                involves: &["c_phi", "m2", "h"],
            });
        }
        Ok(())
    }
}
