//! The "unknown truck" campaign (issue 21): every drive's plant carries a
//! payload drawn over the whole range of the load presets (empty … laden,
//! top-heavy: far outside the ±20 % the controllers are designed for) while
//! the controllers' nominal model stays `[vehicle]` read as half laden
//! (vehicle/payload.rs); what the controllers learn of that load is the
//! setting's [`TruckEstimator`]: nothing (the true state only), the true load
//! (σ = 0), or the EKF's estimate on the IMU cluster (estimate/), cold (from
//! its prior) or warm (a converged estimate carried in).
//!
//! **The draw.** Per drive, after its steering profile, from the drive's own
//! ChaCha stream (so every case of a campaign without this setting is
//! unchanged): the payload mass share m_p/m2 uniform in
//! \[0, max over [`LoadPreset::ALL`]] = \[0, 0.9], its CG height share
//! z_p/h uniform between the lowest and highest of the presets that carry a
//! payload, \[1.2, 1.75]; the plant is [`payload::loaded`] with it
//! (m2' ∈ \[0.5, 1.4]·m2, h' ∈ \[0.8, 1.41]·h), then the suite's relative
//! errors on every parameter of [`ERROR_PARAMS`] but m2 and h (the load's).

use serde::{Deserialize, Serialize};

use crate::estimate::{Ekf, EkfConfig, LoadEstimate};
use crate::sense::{
    delay_steps, sample_steps, SensorConfig, SensorConfigError, SensorGeometry, SensorKind,
    SensorModel,
};
use crate::vehicle::payload::{self, LoadPreset, Payload};
use crate::vehicle::{param_name, VehicleModel, VehicleParams, ERROR_PARAMS};

/// What the controllers are told of the drawn load.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TruckEstimator {
    /// The true state, no load: the controllers keep `[vehicle]`'s (not told).
    OracleState,
    /// The true state and the true load, m2 and h with σ = 0 ("oracle load").
    #[default]
    Oracle,
    /// The EKF's state and load on the IMU cluster (`sensors` = `imu`).
    Ekf,
}

impl TruckEstimator {
    /// The command-line / file name.
    pub fn name(self) -> &'static str {
        match self {
            Self::OracleState => "oracle-state",
            Self::Oracle => "oracle",
            Self::Ekf => "ekf",
        }
    }
}

/// Relative σ of m2 of a warm start's load estimate (1 %).
pub const WARM_SIGMA_M2: f64 = 0.01;
/// Relative σ of h of a warm start's load estimate (0.5 %).
pub const WARM_SIGMA_H: f64 = 0.005;
/// σ of a warm start's gyro offsets \[rad/s]: what the filter reaches
/// after the pylon course's 25 s (0.010 °/s on both gyros, laden,
/// docs/estimation.md).
pub const WARM_SIGMA_GYRO_OFFSET: f64 = 2e-4;
/// σ of a warm start's lateral-accelerometer offset \[m/s²] (the same
/// drive: 2.6e-3 m/s²).
pub const WARM_SIGMA_ACCEL_OFFSET: f64 = 3e-3;
/// Largest sensor noise scale.
pub const MAX_NOISE_SCALE: f64 = 10.0;

fn one() -> f64 {
    1.0
}

/// The unknown-truck setting of a suite (module docs). Absent: the plant is
/// the preset with the suite's errors (today's campaign).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnknownTruck {
    /// The sensor model on the plant (`imu`: `[sensors]`' defaults, the
    /// SMI7-grade cluster, seeded per drive; `ideal`: none).
    pub sensors: SensorKind,
    /// Every error of the sensors but their quantisation (white noise,
    /// offset bounds, drift densities) scaled by this (1: the datasheet).
    /// The EKF keeps the datasheet's figures: it is not told.
    #[serde(default = "one")]
    pub noise_scale: f64,
    /// What the controllers are told.
    pub estimator: TruckEstimator,
    /// With the EKF: start from a converged estimate, what the ECU has
    /// learnt after a stretch of ordinary driving: the plant's m2 and h with
    /// σ of [`WARM_SIGMA_M2`] and [`WARM_SIGMA_H`] ([`Ekf::with_load`]) and
    /// the sensors' offsets at the start with σ of
    /// [`WARM_SIGMA_GYRO_OFFSET`] and [`WARM_SIGMA_ACCEL_OFFSET`]
    /// ([`Ekf::with_offsets`]); otherwise from its prior (cold).
    #[serde(default)]
    pub warm: bool,
    /// With the EKF: its fading memory of the chassis states \[1/s]
    /// (`[estimator] fade_rate`, in [0, [`MAX_FADE_RATE`]]; default
    /// [`crate::estimate::DEFAULT_FADE_RATE`], off).
    #[serde(default = "default_fade_rate")]
    pub fade_rate: f64,
}

fn default_fade_rate() -> f64 {
    crate::estimate::DEFAULT_FADE_RATE
}

/// Largest fading-memory rate \[1/s] (as `[estimator] fade_rate`).
pub const MAX_FADE_RATE: f64 = 100.0;

/// An unknown-truck setting that cannot run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnknownTruckError {
    /// A noise scale outside (0, [`MAX_NOISE_SCALE`]].
    #[error("`noise_scale` = {}: must be in (0, 10]", crate::numfmt::Short(*.0))]
    NoiseScale(f64),
    /// A fading-memory rate outside [0, [`MAX_FADE_RATE`]].
    #[error("`fade_rate` = {}: must be in [0, 100] (1/s)", crate::numfmt::Short(*.0))]
    FadeRate(f64),
    /// A fading memory without the EKF.
    #[error("`fade_rate` needs `estimator` = \"ekf\" (only the filter fades)")]
    FadeWithoutEkf,
    /// The EKF without the IMU.
    #[error("`estimator` = \"ekf\" needs `sensors` = \"imu\" (the filter reads the IMU cluster)")]
    EkfWithoutImu,
    /// A warm start without the EKF.
    #[error("`warm` needs `estimator` = \"ekf\" (only the filter starts from an estimate)")]
    WarmWithoutEkf,
    /// The sensors' rate or delay is not a whole number of the suite's steps.
    #[error("`sensors` = \"imu\": {0}")]
    Sensors(#[from] SensorConfigError),
}

impl UnknownTruck {
    /// Checks the setting for a suite stepped at `dt` \[s].
    pub fn validate(&self, dt: f64) -> Result<(), UnknownTruckError> {
        if !(self.noise_scale > 0.0 && self.noise_scale <= MAX_NOISE_SCALE) {
            return Err(UnknownTruckError::NoiseScale(self.noise_scale));
        }
        if self.estimator == TruckEstimator::Ekf && self.sensors != SensorKind::Imu {
            return Err(UnknownTruckError::EkfWithoutImu);
        }
        if self.warm && self.estimator != TruckEstimator::Ekf {
            return Err(UnknownTruckError::WarmWithoutEkf);
        }
        if !(self.fade_rate >= 0.0 && self.fade_rate <= MAX_FADE_RATE) {
            return Err(UnknownTruckError::FadeRate(self.fade_rate));
        }
        if self.fade_rate != default_fade_rate() && self.estimator != TruckEstimator::Ekf {
            return Err(UnknownTruckError::FadeWithoutEkf);
        }
        if self.sensors == SensorKind::Imu {
            let c = SensorConfig::default();
            sample_steps(c.rate_hz, dt)?;
            delay_steps(c.delay, dt)?;
        }
        Ok(())
    }

    /// A short description for a table's header, e.g. `load drawn empty…
    /// top-heavy, sensors imu ×2, estimator ekf (warm)`.
    pub fn describe(&self) -> String {
        let sensors = match self.sensors {
            SensorKind::Ideal => "ideal".to_string(),
            SensorKind::Imu if self.noise_scale == 1.0 => "imu".to_string(),
            SensorKind::Imu => format!("imu, errors ×{}", crate::numfmt::Short(self.noise_scale)),
        };
        let start = match (self.estimator, self.warm) {
            (TruckEstimator::Ekf, true) => " (warm: converged load and sensor offsets carried in)",
            (TruckEstimator::Ekf, false) => " (cold: prior only)",
            (TruckEstimator::Oracle, _) => " (true state and true load)",
            (TruckEstimator::OracleState, _) => " (true state, load not told)",
        };
        let fade = if self.fade_rate != default_fade_rate() {
            format!(
                ", fading memory {} /s",
                crate::numfmt::Short(self.fade_rate)
            )
        } else {
            String::new()
        };
        format!(
            "unknown truck: payload drawn per drive over empty…top-heavy (m_p ∈ [0, {:.1}]·m2 at z_p ∈ [{:.2}, {:.2}]·h), sensors {sensors}, estimator {}{start}{fade}",
            PAYLOAD_MASS_SHARE.1,
            PAYLOAD_HEIGHT_SHARE.0,
            PAYLOAD_HEIGHT_SHARE.1,
            self.estimator.name()
        )
    }

    /// The plant's sensor settings of drive seed `seed`: the datasheet with
    /// its errors scaled by [`Self::noise_scale`].
    pub fn sensor_config(&self, seed: u64) -> SensorConfig {
        let k = self.noise_scale;
        let c = SensorConfig {
            seed,
            ..SensorConfig::default()
        };
        SensorConfig {
            gyro_noise: k * c.gyro_noise,
            gyro_offset: k * c.gyro_offset,
            gyro_drift: k * c.gyro_drift,
            accel_noise: k * c.accel_noise,
            accel_offset: k * c.accel_offset,
            accel_drift: k * c.accel_drift,
            steer_noise: k * c.steer_noise,
            wheel_angle_noise: k * c.wheel_angle_noise,
            wheel_speed_noise: k * c.wheel_speed_noise,
            ..c
        }
    }
}

/// The range of the payload's mass share m_p/m2 drawn: \[0, the largest of
/// the presets'] (from [`LoadPreset::ALL`]).
pub const PAYLOAD_MASS_SHARE: (f64, f64) = (0.0, max_share(0));
/// The range of the payload's CG height share z_p/h drawn: the lowest and
/// highest of the presets that carry a payload.
pub const PAYLOAD_HEIGHT_SHARE: (f64, f64) = (min_height_share(), max_share(1));

const fn shares(p: LoadPreset) -> (f64, f64) {
    // `LoadPreset::shares` is not const; this mirrors it and the test
    // `the_draw_spans_the_presets` checks that it does.
    match p {
        LoadPreset::Empty => (0.0, 0.0),
        LoadPreset::Half => (payload::HALF_MASS_SHARE, payload::HALF_CG_SHARE),
        LoadPreset::Laden => (0.9, payload::HALF_CG_SHARE),
        LoadPreset::TopHeavy => (0.7, 1.75),
    }
}

const fn max_share(k: usize) -> f64 {
    let mut m = 0.0;
    let mut i = 0;
    while i < LoadPreset::ALL.len() {
        let s = shares(LoadPreset::ALL[i].1);
        let v = if k == 0 { s.0 } else { s.1 };
        if v > m {
            m = v;
        }
        i += 1;
    }
    m
}

const fn min_height_share() -> f64 {
    let mut m = f64::MAX;
    let mut i = 0;
    while i < LoadPreset::ALL.len() {
        let s = shares(LoadPreset::ALL[i].1);
        if s.0 > 0.0 && s.1 < m {
            m = s.1;
        }
        i += 1;
    }
    m
}

/// One drive's draw of the unknown truck.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawnTruck {
    /// Payload mass / `[vehicle]`'s m2.
    pub mass_share: f64,
    /// Payload CG height above the roll joint / `[vehicle]`'s h.
    pub height_share: f64,
    /// Seed of the drive's sensor noise, offsets and drift.
    pub sensor_seed: u64,
}

impl DrawnTruck {
    /// Draws one from `rng` (module docs).
    pub fn draw(rng: &mut impl rand::Rng) -> Self {
        let (m0, m1) = PAYLOAD_MASS_SHARE;
        let (z0, z1) = PAYLOAD_HEIGHT_SHARE;
        Self {
            mass_share: rng.random_range(m0..=m1),
            height_share: rng.random_range(z0..=z1),
            sensor_seed: rng.random(),
        }
    }

    /// The payload on `vehicle`.
    pub fn payload(&self, vehicle: &VehicleParams) -> Payload {
        Payload {
            mass: self.mass_share * vehicle.m2,
            z: self.height_share * vehicle.h,
        }
    }

    /// The plant: `nominal` carrying this payload ([`payload::loaded`]) with
    /// the relative `errors` ([`ERROR_PARAMS`] order) on every parameter but
    /// m2 and h.
    pub fn plant(&self, nominal: &VehicleParams, errors: &[f64]) -> VehicleParams {
        let mut p = payload::loaded(nominal, self.payload(nominal))
            .expect("the presets' [vehicle] have a body (J_b > 0)");
        p.apply_relative_errors(
            ERROR_PARAMS
                .iter()
                .zip(errors.iter().copied())
                .filter(|(n, _)| **n != param_name::m2 && **n != param_name::h),
        );
        p
    }
}

/// Installs the setting `truck` on `sim` (a drive of `drawn` on `plant`,
/// with the controllers' `nominal` model, stepped at `dt`): the sensor
/// model, and the EKF or the told load. `truck` must have passed
/// [`UnknownTruck::validate`] for `dt`.
pub fn install_truck(
    sim: &mut crate::sim::Simulation,
    truck: &UnknownTruck,
    drawn: &DrawnTruck,
    nominal: &VehicleModel,
    plant: &VehicleParams,
    dt: f64,
) {
    let mut offsets = None;
    if truck.sensors == SensorKind::Imu {
        let geometry = SensorGeometry {
            track: plant.track,
            l_f: plant.l_f,
        };
        let sensors = SensorModel::new(truck.sensor_config(drawn.sensor_seed), geometry, dt)
            .expect("UnknownTruck::validate checked the rate and delay for dt");
        offsets = Some(sensors.offsets());
        sim.set_sensors(sensors);
    }
    match truck.estimator {
        TruckEstimator::OracleState => {}
        TruckEstimator::Oracle => sim.set_told_load(LoadEstimate {
            m2: plant.m2,
            h: plant.h,
            sigma_m2: 0.0,
            sigma_h: 0.0,
            consistent: true,
        }),
        TruckEstimator::Ekf => {
            let datasheet = SensorConfig {
                seed: drawn.sensor_seed,
                ..SensorConfig::default()
            };
            let config = EkfConfig {
                fade_rate: truck.fade_rate,
                ..EkfConfig::default()
            };
            let mut ekf = Ekf::new(nominal, &datasheet, config)
                .expect("the presets' [vehicle] have a body (J_b > 0)");
            if truck.warm {
                ekf = ekf.with_load(
                    plant.m2,
                    plant.h,
                    WARM_SIGMA_M2 * plant.m2,
                    WARM_SIGMA_H * plant.h,
                );
                if let Some([yaw, roll, ay, _]) = offsets {
                    ekf = ekf.with_offsets(
                        [roll, yaw, ay],
                        [
                            WARM_SIGMA_GYRO_OFFSET,
                            WARM_SIGMA_GYRO_OFFSET,
                            WARM_SIGMA_ACCEL_OFFSET,
                        ],
                    );
                }
            }
            sim.set_estimator(ekf);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::Preset;

    #[test]
    fn the_draw_spans_the_presets() {
        for (_, p) in LoadPreset::ALL {
            assert_eq!(shares(p), p.shares());
            let (m, z) = p.shares();
            assert!(m >= PAYLOAD_MASS_SHARE.0 && m <= PAYLOAD_MASS_SHARE.1);
            assert!(m == 0.0 || (z >= PAYLOAD_HEIGHT_SHARE.0 && z <= PAYLOAD_HEIGHT_SHARE.1));
        }
        assert_eq!(PAYLOAD_MASS_SHARE, (0.0, 0.9));
        assert_eq!(PAYLOAD_HEIGHT_SHARE, (1.2, 1.75));
    }

    #[test]
    fn every_corner_of_the_draw_and_the_box_is_a_valid_plant() {
        for preset in [Preset::Truck, Preset::TruckHighCg] {
            let v = preset.params();
            for mass_share in [PAYLOAD_MASS_SHARE.0, PAYLOAD_MASS_SHARE.1] {
                for height_share in [PAYLOAD_HEIGHT_SHARE.0, PAYLOAD_HEIGHT_SHARE.1] {
                    for e in [-0.1, 0.1] {
                        let d = DrawnTruck {
                            mass_share,
                            height_share,
                            sensor_seed: 0,
                        };
                        let p = d.plant(&v, &[e; ERROR_PARAMS.len()]);
                        assert!(
                            p.validate().is_ok(),
                            "{preset:?} {mass_share} {height_share} {e}"
                        );
                        // m2 and h are the load's, untouched by the errors.
                        let body = payload::Body::of(&v).unwrap();
                        let want = body.with(d.payload(&v)).unwrap();
                        assert!((p.m2 - want.m2).abs() < 1e-9 && (p.h - want.h).abs() < 1e-12);
                        assert!((p.c_phi / v.c_phi - (1.0 + e)).abs() < 1e-12);
                    }
                }
            }
        }
    }

    #[test]
    fn the_setting_refuses_what_cannot_run() {
        let ok = UnknownTruck {
            sensors: SensorKind::Imu,
            noise_scale: 2.0,
            estimator: TruckEstimator::Ekf,
            warm: true,
            fade_rate: 2.0,
        };
        assert_eq!(ok.validate(2e-3), Ok(()));
        let bad = |t: UnknownTruck| t.validate(2e-3).unwrap_err().to_string();
        for rate in [-1.0, 101.0, f64::NAN] {
            assert!(bad(UnknownTruck {
                fade_rate: rate,
                ..ok.clone()
            })
            .contains("`fade_rate` = "));
        }
        assert!(bad(UnknownTruck {
            estimator: TruckEstimator::Oracle,
            warm: false,
            ..ok.clone()
        })
        .contains("`fade_rate` needs `estimator` = \"ekf\""));
        assert!(bad(UnknownTruck {
            noise_scale: 0.0,
            ..ok.clone()
        })
        .contains("`noise_scale` = 0"));
        assert!(bad(UnknownTruck {
            sensors: SensorKind::Ideal,
            ..ok.clone()
        })
        .contains("needs `sensors` = \"imu\""));
        assert!(bad(UnknownTruck {
            estimator: TruckEstimator::Oracle,
            ..ok.clone()
        })
        .contains("`warm` needs"));
        assert!(
            ok.validate(3e-3).is_err(),
            "10 ms is not a whole number of 3 ms steps"
        );
    }
}
