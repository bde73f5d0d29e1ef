//! Vehicle parameters (docs/model.md §2), presets and validation.
//!
//! All values SI: kg, m, kg m², N/rad, N m/rad, N m s/rad, s/m, rad, rad/s.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::numfmt::Short;

/// Gravitational acceleration \[m/s²].
pub const G: f64 = 9.81;

/// The one declaration of the vehicle parameters: calls `$callback!` with
/// every parameter (its doc comment, then its name as in the scenario file,
/// all `f64` in SI units), in declaration order. [`VehicleParams`], its name
/// list and by-name access, and the scenario format's `[vehicle]` keys are
/// all generated from it.
macro_rules! vehicle_param_list {
    ($callback:ident) => {
        $callback! {
            /// Non-rolling (chassis) mass m1 \[kg].
            m1,
            /// Height of the chassis CG above the road z1 \[m].
            z1,
            /// Rolling load mass m2 \[kg].
            m2,
            /// Roll inertia of m2 about its own CG J_x \[kg m²].
            j_x,
            /// Yaw inertia of the whole vehicle J_z \[kg m²].
            j_z,
            /// CG to front axle l_f \[m].
            l_f,
            /// CG to rear axle l_r \[m].
            l_r,
            /// Track width T \[m].
            track,
            /// Roll-joint height above the road h_R \[m].
            h_roll,
            /// Height of the m2 CG above the roll joint h \[m].
            h,
            /// Roll stiffness c_φ \[N m/rad].
            c_phi,
            /// Roll damping d_φ \[N m s/rad].
            d_phi,
            /// Front axle cornering stiffness C_α,f \[N/rad].
            c_alpha_f,
            /// Rear axle cornering stiffness C_α,r \[N/rad].
            c_alpha_r,
            /// Front axle longitudinal slip stiffness C_s,f \[N].
            c_s_f,
            /// Rear axle longitudinal slip stiffness C_s,r \[N].
            c_s_r,
            /// Peak friction coefficient μ0 \[–].
            mu0,
            /// Friction reduction with slip speed A_s \[s/m].
            a_s,
            /// Steering ratio i_s (steering-wheel angle / road-wheel angle) \[–].
            steering_ratio,
            /// Road-wheel angle limit ξ1,max \[rad].
            xi_max,
            /// Road-wheel angle rate limit ξ̇1,max \[rad/s].
            xi_rate_max,
            /// Actuator: natural frequency of the second-order part \[Hz].
            actuator_fn_hz,
            /// Actuator: damping ratio of the second-order part \[–].
            actuator_zeta,
            /// Actuator: corner frequency of the first-order part \[Hz].
            actuator_fa_hz,
            /// Rolling resistance coefficient \[–].
            rolling_resistance,
            /// Drag area c_d·A \[m²].
            drag_area,
            /// Air density \[kg/m³].
            air_density,
            /// Maximum drive power at the wheels \[W].
            max_drive_power,
            /// Maximum drive force (traction limit of the driveline) \[N].
            max_drive_force,
            /// Maximum braking deceleration at full pedal \[m/s²].
            max_brake_decel,
            /// Share of the braking force on the front axle \[–].
            brake_front_share,
            /// Cruise controller gain: commanded acceleration per speed error \[1/s].
            cruise_gain,
            /// Overall body width for drawing and pylon contact \[m].
            width,
            /// Overall body length \[m].
            length,
            /// Tyre radius \[m].
            wheel_radius,
        }
    };
}
pub(crate) use vehicle_param_list;

/// Generates [`VehicleParams`], [`param_name`] and the by-name access from
/// [`vehicle_param_list`].
macro_rules! define_vehicle_params {
    ($($(#[doc = $doc:expr])* $f:ident,)*) => {
        /// Parameters of the extended one-track model with roll mass, its tyres,
        /// steering actuator and longitudinal dynamics.
        ///
        /// Every field can be overridden from a scenario file by its name.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct VehicleParams {
            $($(#[doc = $doc])* pub $f: f64,)*
        }

        /// The name of every vehicle parameter as in the scenario file, one
        /// constant per field (a misspelt name does not compile).
        #[allow(non_upper_case_globals)]
        pub mod param_name {
            $(
                #[doc = concat!("`", stringify!($f), "`")]
                pub const $f: &str = stringify!($f);
            )*
        }

        /// Number of vehicle parameters.
        pub const N_PARAMS: usize = [$(stringify!($f)),*].len();

        impl VehicleParams {
            /// Names of all fields, in declaration order.
            pub const FIELDS: [&'static str; N_PARAMS] = [$(stringify!($f)),*];

            /// Looks up a field by its scenario name (for overrides and error messages).
            pub fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
                match name {
                    $(stringify!($f) => Some(&mut self.$f),)*
                    _ => None,
                }
            }

            /// The value of the field of scenario name `name`.
            pub fn field(&self, name: &str) -> Option<f64> {
                match name {
                    $(stringify!($f) => Some(self.$f),)*
                    _ => None,
                }
            }

            /// (name, value) of every field, in declaration order.
            pub fn fields(&self) -> [(&'static str, f64); N_PARAMS] {
                [$((stringify!($f), self.$f)),*]
            }
        }
    };
}

vehicle_param_list!(define_vehicle_params);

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
static FIELD_NAMES: [&str; N_PARAMS] = VehicleParams::FIELDS;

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
    use param_name as n;
    let r = |lo: f64, lo_inclusive: bool, hi: f64, unit: &'static str| Range {
        lo,
        lo_inclusive,
        hi,
        unit,
    };
    match name {
        n::m1 | n::m2 => r(0.0, false, 1e6, "kg"),
        n::z1 | n::h_roll | n::h => r(0.0, false, 10.0, "m"),
        n::j_x | n::j_z => r(0.0, false, 1e8, "kg m²"),
        n::l_f | n::l_r | n::track | n::width => r(0.0, false, 20.0, "m"),
        n::length => r(0.0, false, 50.0, "m"),
        n::wheel_radius => r(0.0, false, 5.0, "m"),
        n::c_phi => r(0.0, false, 1e15, "N m/rad"),
        n::d_phi => r(0.0, true, 1e15, "N m s/rad"),
        n::c_alpha_f | n::c_alpha_r => r(0.0, false, 1e9, "N/rad"),
        n::c_s_f | n::c_s_r => r(0.0, false, 1e9, "N"),
        n::mu0 => r(0.0, false, 2.0, ""),
        n::a_s => r(0.0, true, 1.0, "s/m"),
        n::steering_ratio => r(0.0, false, 100.0, ""),
        n::xi_max => r(0.0, false, 1.5, "rad"),
        n::xi_rate_max => r(0.0, false, 100.0, "rad/s"),
        n::actuator_fn_hz | n::actuator_fa_hz => r(0.0, false, 1000.0, "Hz"),
        n::actuator_zeta => r(0.0, false, 5.0, ""),
        n::rolling_resistance | n::brake_front_share => r(0.0, true, 1.0, ""),
        n::drag_area => r(0.0, true, 100.0, "m²"),
        n::air_density => r(0.0, true, 10.0, "kg/m³"),
        n::max_drive_power => r(0.0, false, 1e8, "W"),
        n::max_drive_force => r(0.0, false, 1e7, "N"),
        n::max_brake_decel => r(0.0, false, 50.0, "m/s²"),
        n::cruise_gain => r(0.0, false, 100.0, "1/s"),
        _ => r(0.0, false, f64::MAX, ""),
    }
}

/// The parameters that get random relative errors in parameter-error
/// studies (the box ℛ of eq. 11; the adversarial suite's plants), by scenario name.
pub const ERROR_PARAMS: [&str; 8] = [
    param_name::m2,
    param_name::h,
    param_name::j_x,
    param_name::c_phi,
    param_name::d_phi,
    param_name::c_alpha_f,
    param_name::c_alpha_r,
    param_name::mu0,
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

    /// Checks every field against its documented range (finite, and within
    /// the bounds of `range_of`, e.g. `m2` in (0, 1e6] kg), and static roll
    /// stability c_φ > m2 g h (docs/model.md §1).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (i, (name, value)) in self.fields().into_iter().enumerate() {
            let field: &'static str = name;
            let one: &'static [&'static str] = std::slice::from_ref(&FIELD_NAMES[i]);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::VehicleSection;

    /// The generated name list, the by-name access, serde's keys and the
    /// scenario's `[vehicle]` keys all name the same fields in the same order.
    #[test]
    fn one_list_of_parameter_names() {
        let mut p = VehicleParams::truck();
        let json = serde_json::to_value(&p).expect("serialisable");
        let keys: Vec<&str> = json
            .as_object()
            .expect("an object")
            .keys()
            .map(|k| k.as_str())
            .collect();
        let mut sorted = VehicleParams::FIELDS.to_vec();
        sorted.sort_unstable();
        let mut keys_sorted = keys.clone();
        keys_sorted.sort_unstable();
        assert_eq!(keys_sorted, sorted);
        assert_eq!(N_PARAMS, 35);
        for (i, (name, value)) in p.clone().fields().into_iter().enumerate() {
            assert_eq!(name, VehicleParams::FIELDS[i]);
            assert_eq!(Some(value), p.field(name));
            assert_eq!(json[name].as_f64(), Some(value), "{name}");
            *p.field_mut(name).expect("a field") = i as f64;
        }
        for (i, name) in VehicleParams::FIELDS.into_iter().enumerate() {
            assert_eq!(p.field(name), Some(i as f64), "{name}");
        }
        assert_eq!(p.field("mass"), None);
        // Every parameter is a `[vehicle]` key and sets that field.
        for name in VehicleParams::FIELDS {
            let section: VehicleSection =
                toml::from_str(&format!("{name} = 7.5")).expect("a [vehicle] key");
            assert_eq!(section.overrides(), vec![(name, 7.5)]);
            let mut q = VehicleParams::truck();
            section.apply_to(&mut q);
            assert_eq!(q.field(name), Some(7.5));
            let mut expected = VehicleParams::truck();
            *expected.field_mut(name).expect("a field") = 7.5;
            assert_eq!(q, expected);
        }
        assert!(ERROR_PARAMS.iter().all(|n| p.field(n).is_some()));
    }
}
