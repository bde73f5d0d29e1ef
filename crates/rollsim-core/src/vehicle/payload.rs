//! The payload actually aboard (a scenario's `[load]`, docs/model.md §2.1):
//! the plant carries it, the driver and the controller do not know it.
//!
//! All values SI: kg, m, kg m². Heights of the rolling mass are measured
//! above the roll joint (as `VehicleParams::h`) unless a name says "above
//! the road".
//!
//! **The split.** `VehicleParams` describes the rolling mass m2 with its CG
//! at h above the roll joint and its roll inertia J_x about its own CG. rollsim
//! reads `[vehicle]` as the truck *half laden* (what the controller believes)
//! and splits its rolling mass into
//!
//! - the unladen **body**: mass m_b = [`BODY_MASS_SHARE`]·m2 = 0.5·m2, CG at
//!   h_b = [`BODY_CG_SHARE`]·h = 0.8·h above the roll joint, own roll inertia
//!   J_b (below);
//! - the believed **half payload**, a point mass: m_p = [`HALF_MASS_SHARE`]·m2
//!   = 0.5·m2 at z_p = [`HALF_CG_SHARE`]·h = 1.2·h above the roll joint.
//!
//! Body plus half payload reproduce `[vehicle]` exactly: mass
//! m_b + m_p = m2, first moment m_b h_b + m_p z_p = m2 h, and, by the
//! parallel-axis (Steiner) rule about the composite CG at h,
//!
//! ```text
//! J_x = J_b + m_b (h_b − h)² + m_p (z_p − h)²        (+ the payload's own J, 0 for a point mass)
//! ⇒ J_b = J_x − m_b (0.2 h)² − m_p (0.2 h)² = J_x − 0.04·m2·h²
//! ```
//!
//! A vehicle with J_b ≤ 0 has no such body and is refused
//! ([`PayloadError::BodyInertia`]).
//!
//! **The loaded plant.** With a payload of mass m_p ≥ 0 at z_p above the roll
//! joint instead of the half payload, the rolling mass is
//!
//! ```text
//! m2' = m_b + m_p
//! h'  = (m_b h_b + m_p z_p) / m2'
//! J_x' = J_b + m_b (h_b − h')² + m_p (z_p − h')²
//! ```
//!
//! In yaw the payload is not a point: it is spread along the load bed like
//! the vehicle's own mass, so the yaw radius of gyration k_z = √(J_z/m) stays
//! `[vehicle]`'s and the yaw inertia scales with the total mass m = m1 + m2:
//!
//! ```text
//! J_z' = J_z · (m1 + m2') / (m1 + m2)
//! ```
//!
//! (with J_z kept, an empty truck would keep a half-laden truck's yaw
//! inertia on 56 % of its mass: on the pylon course, `truck-high-cg` empty,
//! the driver–vehicle loop then oscillates to 0.67 g and rolls it over; with
//! the rule its peak is 0.24 g). Nothing
//! else changes: the chassis (m1, z1), the suspension (c_φ, d_φ), the tyres'
//! stiffnesses and friction and the axle distances l_f, l_r stay those of
//! `[vehicle]` (the payload's CG is over the vehicle's CG in plan view); the
//! wheel loads follow from the new masses (docs/model.md §1.2).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::VehicleParams;
use crate::numfmt::{Short, Sig};

/// Share of `[vehicle]`'s rolling mass m2 that is the unladen body, m_b = 0.5·m2.
pub const BODY_MASS_SHARE: f64 = 0.5;
/// Height of the body's CG above the roll joint as a share of `[vehicle]`'s
/// h, h_b = 0.8·h.
pub const BODY_CG_SHARE: f64 = 0.8;
/// Share of m2 that is the believed (half) payload: the rest of m2,
/// 1 − [`BODY_MASS_SHARE`] = 0.5.
pub const HALF_MASS_SHARE: f64 = 0.5;
/// Height of the believed payload's CG above the roll joint as a share of
/// h: the one that keeps the first moment, (1 − 0.5·0.8)/0.5 = 1.2.
pub const HALF_CG_SHARE: f64 = 1.2;

/// A point-mass payload.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Payload {
    /// Mass m_p \[kg], ≥ 0 (0: no payload).
    pub mass: f64,
    /// Height of its CG above the roll joint z_p \[m].
    pub z: f64,
}

impl Payload {
    /// No payload: the plant is the unladen body.
    pub const NONE: Payload = Payload { mass: 0.0, z: 0.0 };

    /// `mass` \[kg] with its CG `height` \[m] above the road (the scenario's
    /// `payload_kg`, `payload_h`): z_p = height − h_R of `vehicle`.
    pub fn above_road(mass: f64, height: f64, vehicle: &VehicleParams) -> Self {
        Self {
            mass,
            z: height - vehicle.h_roll,
        }
    }

    /// The height of its CG above the road h_R + z_p \[m].
    pub fn height_above_road(&self, vehicle: &VehicleParams) -> f64 {
        vehicle.h_roll + self.z
    }
}

/// The rolling mass of the roll model: what `VehicleParams` holds as m2, h, J_x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollingMass {
    /// Mass m2 \[kg].
    pub m2: f64,
    /// CG height above the roll joint h \[m].
    pub h: f64,
    /// Roll inertia about its own CG J_x \[kg m²].
    pub j_x: f64,
}

impl RollingMass {
    /// The rolling mass of `p`.
    pub fn of(p: &VehicleParams) -> Self {
        Self {
            m2: p.m2,
            h: p.h,
            j_x: p.j_x,
        }
    }

    /// `p` with this rolling mass.
    pub fn apply_to(&self, p: &mut VehicleParams) {
        p.m2 = self.m2;
        p.h = self.h;
        p.j_x = self.j_x;
    }
}

/// The unladen body of a vehicle's rolling mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Mass m_b = 0.5·m2 \[kg].
    pub mass: f64,
    /// CG height above the roll joint h_b = 0.8·h \[m].
    pub h: f64,
    /// Own roll inertia about its CG J_b = J_x − 0.04·m2·h² \[kg m²], > 0.
    pub j: f64,
}

/// A payload or vehicle that makes no loaded plant.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum PayloadError {
    /// The vehicle's J_x is too small for its body to have a positive own
    /// roll inertia J_b = J_x − 0.04·m2·h².
    #[error(
        "the unladen body's own roll inertia J_b = J_x − 0.04·m2·h² = {} kg m² must be > 0 \
         (J_x = {} kg m², m2 = {} kg, h = {} m; [vehicle] is the truck half laden, its body \
         0.5·m2 at 0.8·h): raise j_x above {} kg m²",
        Sig(*j_b), Short(*j_x), Short(*m2), Short(*h), Sig(*j_x - *j_b)
    )]
    BodyInertia {
        /// J_b \[kg m²] (≤ 0).
        j_b: f64,
        /// The vehicle's J_x \[kg m²].
        j_x: f64,
        /// The vehicle's m2 \[kg].
        m2: f64,
        /// The vehicle's h \[m].
        h: f64,
    },
    /// A payload mass that is negative or not finite, or a height that is not finite.
    #[error("a payload of {} kg at {} m above the roll joint: the mass must be finite and ≥ 0, the height finite", Short(*mass), Short(*z))]
    Payload {
        /// m_p \[kg].
        mass: f64,
        /// z_p \[m].
        z: f64,
    },
}

impl Body {
    /// The body of `vehicle` read as the truck half laden (module docs).
    pub fn of(vehicle: &VehicleParams) -> Result<Self, PayloadError> {
        let (m2, h) = (vehicle.m2, vehicle.h);
        let mass = BODY_MASS_SHARE * m2;
        let h_b = BODY_CG_SHARE * h;
        let half = Payload::half(vehicle);
        // Parallel-axis rule about the composite CG at h, solved for J_b.
        let j = vehicle.j_x - mass * (h_b - h).powi(2) - half.mass * (half.z - h).powi(2);
        if j > 0.0 {
            Ok(Self { mass, h: h_b, j })
        } else {
            Err(PayloadError::BodyInertia {
                j_b: j,
                j_x: vehicle.j_x,
                m2,
                h,
            })
        }
    }

    /// The rolling mass of this body with `payload` aboard:
    /// m2' = m_b + m_p, h' = (m_b h_b + m_p z_p)/m2',
    /// J_x' = J_b + m_b (h_b − h')² + m_p (z_p − h')².
    pub fn with(&self, payload: Payload) -> Result<RollingMass, PayloadError> {
        if !(payload.mass.is_finite() && payload.mass >= 0.0 && payload.z.is_finite()) {
            return Err(PayloadError::Payload {
                mass: payload.mass,
                z: payload.z,
            });
        }
        let m2 = self.mass + payload.mass;
        let h = (self.mass * self.h + payload.mass * payload.z) / m2;
        let j_x =
            self.j + self.mass * (self.h - h).powi(2) + payload.mass * (payload.z - h).powi(2);
        Ok(RollingMass { m2, h, j_x })
    }
}

impl Payload {
    /// The payload `vehicle` is believed to carry (half laden): 0.5·m2 at
    /// 1.2·h above the roll joint.
    pub fn half(vehicle: &VehicleParams) -> Self {
        Self {
            mass: HALF_MASS_SHARE * vehicle.m2,
            z: HALF_CG_SHARE * vehicle.h,
        }
    }
}

/// `vehicle` (read as the truck half laden) carrying `payload` instead:
/// its rolling mass replaced by the body's with `payload` aboard
/// ([`Body::with`]: m2, h, J_x), its yaw inertia scaled with the total mass
/// (J_z' = J_z m'/m, the yaw radius of gyration kept); every other
/// parameter as it was. Not validated: the caller checks
/// [`VehicleParams::validate`].
pub fn loaded(vehicle: &VehicleParams, payload: Payload) -> Result<VehicleParams, PayloadError> {
    let rolling = Body::of(vehicle)?.with(payload)?;
    let mut p = vehicle.clone();
    rolling.apply_to(&mut p);
    p.j_z = vehicle.j_z * (p.mass() / vehicle.mass());
    Ok(p)
}

/// Named payloads, relative to `[vehicle]` (its m2 and h).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoadPreset {
    /// No payload: the plant is the body (m2 −50 %, h −20 %).
    Empty,
    /// 0.5·m2 at 1.2·h: the plant is `[vehicle]` (what the controller believes).
    Half,
    /// 0.9·m2 at 1.2·h (m2 +40 %, h +5.7 %).
    Laden,
    /// 0.7·m2 at 1.75·h (m2 +20 %, h +35.4 %).
    TopHeavy,
}

impl LoadPreset {
    /// Every preset with its scenario name.
    pub const ALL: [(&'static str, LoadPreset); 4] = [
        ("empty", LoadPreset::Empty),
        ("half", LoadPreset::Half),
        ("laden", LoadPreset::Laden),
        ("top-heavy", LoadPreset::TopHeavy),
    ];

    /// Parses a preset name (`empty`, `half`, `laden`, `top-heavy`).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|(_, p)| *p)
    }

    /// The scenario name.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, p)| *p == self)
            .map(|(n, _)| *n)
            .unwrap_or("half")
    }

    /// (payload mass / m2, payload CG height above the roll joint / h).
    pub fn shares(self) -> (f64, f64) {
        match self {
            Self::Empty => (0.0, 0.0),
            Self::Half => (HALF_MASS_SHARE, HALF_CG_SHARE),
            Self::Laden => (0.9, HALF_CG_SHARE),
            Self::TopHeavy => (0.7, 1.75),
        }
    }

    /// The payload of this preset on `vehicle`.
    pub fn payload(self, vehicle: &VehicleParams) -> Payload {
        let (mass, z) = self.shares();
        Payload {
            mass: mass * vehicle.m2,
            z: z * vehicle.h,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::Preset;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// The two vehicles the presets ship.
    fn vehicles() -> [VehicleParams; 2] {
        [Preset::Truck.params(), Preset::TruckHighCg.params()]
    }

    #[test]
    fn the_half_share_is_the_rest_of_the_vehicle() {
        assert_eq!(BODY_MASS_SHARE + HALF_MASS_SHARE, 1.0);
        let moment = BODY_MASS_SHARE * BODY_CG_SHARE + HALF_MASS_SHARE * HALF_CG_SHARE;
        assert!((moment - 1.0).abs() < 1e-15, "{moment}");
    }

    #[test]
    fn the_half_payload_reproduces_the_vehicle() {
        for v in vehicles() {
            let body = Body::of(&v).unwrap();
            // J_b = J_x − 0.04 m2 h².
            assert!(rel(body.j, v.j_x - 0.04 * v.m2 * v.h * v.h) < 1e-12);
            for half in [Payload::half(&v), LoadPreset::Half.payload(&v)] {
                let p = loaded(&v, half).unwrap();
                assert!(rel(p.m2, v.m2) < 1e-12, "m2 {} vs {}", p.m2, v.m2);
                assert!(rel(p.h, v.h) < 1e-12, "h {} vs {}", p.h, v.h);
                assert!(rel(p.j_x, v.j_x) < 1e-12, "J_x {} vs {}", p.j_x, v.j_x);
                assert_eq!(p.j_z, v.j_z, "the same total mass, the same J_z");
                let mut rest = p.clone();
                RollingMass::of(&v).apply_to(&mut rest);
                assert_eq!(rest, v, "nothing but m2, h, J_x (and J_z) changes");
            }
            // Given as above the road, the same.
            let by_road = Payload::above_road(0.5 * v.m2, v.h_roll + 1.2 * v.h, &v);
            let p = loaded(&v, by_road).unwrap();
            assert!(rel(p.h, v.h) < 1e-12 && rel(p.j_x, v.j_x) < 1e-12);
            assert!((by_road.height_above_road(&v) - (v.h_roll + 1.2 * v.h)).abs() < 1e-15);
        }
    }

    #[test]
    fn mass_and_first_moment_are_conserved() {
        for v in vehicles() {
            let body = Body::of(&v).unwrap();
            for payload in [
                Payload::NONE,
                Payload {
                    mass: 3000.0,
                    z: 2.0,
                },
                Payload {
                    mass: 20_000.0,
                    z: 0.3,
                },
                Payload { mass: 1.0, z: -0.4 },
            ] {
                let r = body.with(payload).unwrap();
                assert!(rel(r.m2, body.mass + payload.mass) < 1e-15);
                let moment = body.mass * body.h + payload.mass * payload.z;
                assert!(rel(r.m2 * r.h, moment) < 1e-12);
                // J_x' ≥ J_b: the parallel-axis terms are never negative.
                assert!(r.j_x >= body.j);
            }
        }
    }

    #[test]
    fn the_loaded_roll_inertia_by_hand() {
        // Truck (m2 = 12 500 kg, h = 1.15 m, J_x = 24 000 kg m²), laden:
        // J_b = 24 000 − 0.04·12 500·1.15² = 23 338.75; m_b = 6 250 at 0.92 m;
        // payload 11 250 kg at 1.38 m; m2' = 17 500 kg,
        // h' = (6 250·0.92 + 11 250·1.38)/17 500 = 21 275/17 500 = 1.215 714 285 7 m,
        // J_x' = 23 338.75 + 6 250 (0.92 − h')² + 11 250 (1.38 − h')²
        //      = 23 338.75 + 546.543 367 3 + 303.635 204 1 = 24 188.928 571 4 kg m².
        let v = Preset::Truck.params();
        let p = loaded(&v, LoadPreset::Laden.payload(&v)).unwrap();
        assert!(rel(p.m2, 17_500.0) < 1e-15);
        assert!(rel(p.h, 21_275.0 / 17_500.0) < 1e-14);
        let hh = 21_275.0 / 17_500.0;
        let by_hand =
            23_338.75 + 6_250.0 * (0.92 - hh) * (0.92 - hh) + 11_250.0 * (1.38 - hh) * (1.38 - hh);
        assert!(rel(p.j_x, by_hand) < 1e-12);
        assert!((p.j_x - 24_188.928_571_4).abs() < 1e-6, "{}", p.j_x);
        // Empty: the body alone.
        let e = loaded(&v, LoadPreset::Empty.payload(&v)).unwrap();
        assert_eq!(e.m2, 6_250.0);
        assert!(rel(e.h, 0.92) < 1e-15 && rel(e.j_x, 23_338.75) < 1e-12);
    }

    #[test]
    fn total_mass_and_composite_cg_are_consistent() {
        for v in vehicles() {
            let body = Body::of(&v).unwrap();
            for (_, preset) in LoadPreset::ALL {
                let payload = preset.payload(&v);
                let p = loaded(&v, payload).unwrap();
                let m = v.m1 + body.mass + payload.mass;
                assert!(rel(p.mass(), m) < 1e-15);
                // The composite CG of chassis, body and payload, each at its
                // height above the road.
                let h_cg = (v.m1 * v.z1
                    + body.mass * (v.h_roll + body.h)
                    + payload.mass * payload.height_above_road(&v))
                    / m;
                assert!(rel(p.h_cg(), h_cg) < 1e-12, "{preset:?}");
            }
        }
    }

    #[test]
    fn the_yaw_radius_of_gyration_is_kept() {
        for v in vehicles() {
            for (_, preset) in LoadPreset::ALL {
                let p = loaded(&v, preset.payload(&v)).unwrap();
                assert!(
                    rel(p.j_z / p.mass(), v.j_z / v.mass()) < 1e-15,
                    "{preset:?}"
                );
                let mut rest = p.clone();
                RollingMass::of(&v).apply_to(&mut rest);
                rest.j_z = v.j_z;
                assert_eq!(rest, v, "{preset:?}: only m2, h, J_x and J_z change");
            }
        }
        // Truck, empty: 35 000 kg m² · 8 050 / 14 300.
        let v = Preset::Truck.params();
        let e = loaded(&v, Payload::NONE).unwrap();
        assert!(rel(e.j_z, 35_000.0 * 8_050.0 / 14_300.0) < 1e-15);
    }

    #[test]
    fn the_presets_change_mass_and_height_as_documented() {
        for v in vehicles() {
            let at = |preset: LoadPreset| loaded(&v, preset.payload(&v)).unwrap();
            let (empty, laden, top) = (
                at(LoadPreset::Empty),
                at(LoadPreset::Laden),
                at(LoadPreset::TopHeavy),
            );
            assert!(rel(empty.m2, 0.5 * v.m2) < 1e-15 && rel(empty.h, 0.8 * v.h) < 1e-15);
            assert!(rel(laden.m2, 1.4 * v.m2) < 1e-15);
            assert!(rel(laden.h, 1.48 / 1.4 * v.h) < 1e-14); // +5.7 %
            assert!(rel(top.m2, 1.2 * v.m2) < 1e-15);
            assert!(rel(top.h, 1.625 / 1.2 * v.h) < 1e-14); // +35.4 %
            assert!(top.h_cg() > laden.h_cg() && laden.h_cg() > v.h_cg());
            assert!(v.h_cg() > empty.h_cg());
        }
        for (name, preset) in LoadPreset::ALL {
            assert_eq!(LoadPreset::from_name(name), Some(preset));
            assert_eq!(preset.name(), name);
            let json = serde_json::to_string(&preset).unwrap();
            assert_eq!(json, format!("\"{name}\""));
        }
        assert_eq!(LoadPreset::from_name("full"), None);
    }

    #[test]
    fn a_body_without_roll_inertia_is_refused() {
        let mut v = Preset::Truck.params();
        // 0.04·10 000·1.15² = 529 kg m².
        v.m2 = 10_000.0;
        v.j_x = 500.0;
        let e = Body::of(&v).unwrap_err();
        assert!(matches!(e, PayloadError::BodyInertia { j_b, .. } if (j_b + 29.0).abs() < 1e-9));
        assert_eq!(
            e.to_string(),
            "the unladen body's own roll inertia J_b = J_x − 0.04·m2·h² = -29 kg m² must be > 0 \
             (J_x = 500 kg m², m2 = 10000 kg, h = 1.15 m; [vehicle] is the truck half laden, \
             its body 0.5·m2 at 0.8·h): raise j_x above 529 kg m²"
        );
        v.j_x = 530.0;
        assert!(Body::of(&v).is_ok_and(|b| (b.j - 1.0).abs() < 1e-9));
        let body = Body::of(&Preset::Truck.params()).unwrap();
        assert!(body.with(Payload { mass: -1.0, z: 1.0 }).is_err());
        assert!(body
            .with(Payload {
                mass: f64::NAN,
                z: 1.0
            })
            .is_err());
        assert!(body
            .with(Payload {
                mass: 1.0,
                z: f64::INFINITY
            })
            .is_err());
    }
}
