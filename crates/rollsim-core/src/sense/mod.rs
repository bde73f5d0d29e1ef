//! What a truck's ECU can measure (a scenario's `[sensors]`, docs/estimation.md):
//! a seeded, deterministic model of the stability-control sensor cluster,
//! the steering-angle sensors and the ABS wheel-speed sensors.
//!
//! Layering: `numerics ← vehicle ← sense ← sim`. This module knows the
//! plant only through a [`PlantTruth`] (the true values at a sample
//! instant, filled in by the run loop) and the vehicle's geometry; the
//! [`crate::sim::Simulation`] owns the [`SensorModel`] and records every
//! [`Measurement`] it delivers (`Simulation::sensor_log`).
//!
//! **What is measured** (and only this; never φ, β, R or wheel loads):
//!
//! ```text
//! yaw rate        r_m   = r + b_r + n                  (gyro, body z ≈ chassis z)
//! roll rate       p_m   = φ̇ + b_p + n                  (gyro on the rolling body)
//! lateral accel.  ay_m  = a_y cos φ + g sin φ − s φ̈ + b_ay + n
//! long. accel.    ax_m  = a_x + b_ax + n
//! steering wheel  δ_H,m = δ_H + n                      (driver's, steering-angle sensor)
//! road wheel      δ_w,m = ξ1 + n                       (steer-by-wire actuator's encoder)
//! wheel speeds    v_ij  = v_x,ij + n                   (ABS, rolling speed of each wheel)
//! ```
//!
//! then quantised to each channel's LSB. The accelerometer sits on the
//! rolling body at `s` above the roll joint; its y axis is the body's,
//! rolled by φ about x (φ > 0 rolled right, so the body's y axis points up
//! to the left, (0, cos φ, sin φ) in the chassis frame). The specific force
//! of a point at s on the body (chassis acceleration a_y, plus the body
//! point's ÿ = −s(φ̈ cos φ − φ̇² sin φ), z̈ = −s(φ̈ sin φ + φ̇² cos φ), plus
//! +g up) projected onto that axis is exactly a_y cos φ + g sin φ − s φ̈:
//! the φ̇² terms cancel. In a left turn a_y > 0 and φ > 0, so the gravity
//! term adds to the reading. φ̈ is the chassis evaluation's (the 2×2 solve of
//! each step, docs/model.md §1), so the term costs nothing.
//!
//! Wheel speeds: the one-track model has no wheel spin and no longitudinal
//! slip, so a wheel's speed is the speed of its contact point along its
//! rolling direction. With v_x = v cos β, the front axle's lateral speed
//! v_y,f = v sin β + l_f r, track T: rear v_x ∓ r T/2 (left −, right +),
//! front (v_x ∓ r T/2) cos ξ1 + v_y,f sin ξ1 (both front wheels steered by
//! ξ1; the rear axle's own lateral speed does not roll the rear wheels).
//!
//! Errors per channel: white noise of a set RMS at every sample, an offset
//! drawn once per run uniform within ±its bound (gyros and accelerometers),
//! a random-walk drift of the offset of a set density, quantisation. The
//! sample period must be a whole number of physics steps, so must the CAN
//! delay (checked by [`SensorModel::new`] and, located in the file, by the
//! scenario's checks).

mod csv;

use std::collections::VecDeque;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

use crate::numfmt::{Short, Sig};
use crate::vehicle::params::G;

pub use csv::*;

/// The ChaCha stream of the sensor noise: a seed gives the same numbers as
/// no other random stream of rollsim (which use stream 0).
pub const SENSOR_STREAM: u64 = 0x5e45_0125;

/// Which sensor model runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorKind {
    /// No sensor model: nothing is measured or recorded (rollsim before `[sensors]`).
    #[default]
    Ideal,
    /// The IMU, steering-angle and wheel-speed sensors of this module.
    Imu,
}

/// The sensor model's settings, SI (rad, rad/s, m/s², m/s, s, Hz). The
/// defaults are those of docs/scenario-format.md `[sensors]` (Bosch SMI7
/// class cluster, 0.1° steering-angle sensor, ABS wheel speeds on J1939's
/// 1/256 km/h).
#[derive(Clone, Debug, PartialEq)]
pub struct SensorConfig {
    /// Seed of the noise, offsets and drift.
    pub seed: u64,
    /// Sample rate \[Hz]; 1/rate must be a whole number of physics steps.
    pub rate_hz: f64,
    /// CAN transport delay \[s]; a whole number of physics steps.
    pub delay: f64,
    /// Height of the IMU above the roll joint, on the rolling body \[m].
    pub imu_height: f64,
    /// Gyro white noise, RMS per sample \[rad/s].
    pub gyro_noise: f64,
    /// Gyro offset bound: each gyro's offset is uniform in ±this \[rad/s].
    pub gyro_offset: f64,
    /// Gyro offset random-walk density \[rad/s/√s].
    pub gyro_drift: f64,
    /// Gyro LSB \[rad/s] (0: not quantised).
    pub gyro_lsb: f64,
    /// Accelerometer white noise, RMS \[m/s²].
    pub accel_noise: f64,
    /// Accelerometer offset bound \[m/s²].
    pub accel_offset: f64,
    /// Accelerometer offset random-walk density \[m/s²/√s].
    pub accel_drift: f64,
    /// Accelerometer LSB \[m/s²].
    pub accel_lsb: f64,
    /// Steering-wheel angle noise, RMS \[rad].
    pub steer_noise: f64,
    /// Steering-wheel angle LSB \[rad].
    pub steer_lsb: f64,
    /// Road-wheel angle noise, RMS \[rad].
    pub wheel_angle_noise: f64,
    /// Road-wheel angle LSB \[rad].
    pub wheel_angle_lsb: f64,
    /// Wheel-speed noise, RMS \[m/s].
    pub wheel_speed_noise: f64,
    /// Wheel-speed LSB \[m/s].
    pub wheel_speed_lsb: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        let dps = 1f64.to_radians();
        let mg = 1e-3 * G;
        let kmh = 1.0 / 3.6;
        Self {
            seed: 0,
            rate_hz: 100.0,
            delay: 0.01,
            imu_height: 0.5,
            gyro_noise: 0.2 * dps,
            gyro_offset: 3.5 * dps,
            gyro_drift: 0.005 * dps,
            gyro_lsb: 0.01 * dps,
            accel_noise: 6.0 * mg,
            accel_offset: 50.0 * mg,
            accel_drift: 0.1 * mg,
            accel_lsb: 0.2 * mg,
            steer_noise: 0.05 * dps,
            steer_lsb: 0.1 * dps,
            wheel_angle_noise: 0.01 * dps,
            wheel_angle_lsb: 0.01 * dps,
            wheel_speed_noise: 0.1 * kmh,
            wheel_speed_lsb: kmh / 256.0,
        }
    }
}

impl SensorConfig {
    /// The same settings without any error: no noise, offset, drift,
    /// quantisation or delay (the measurements are the true values).
    pub fn exact(self) -> Self {
        Self {
            delay: 0.0,
            gyro_noise: 0.0,
            gyro_offset: 0.0,
            gyro_drift: 0.0,
            gyro_lsb: 0.0,
            accel_noise: 0.0,
            accel_offset: 0.0,
            accel_drift: 0.0,
            accel_lsb: 0.0,
            steer_noise: 0.0,
            steer_lsb: 0.0,
            wheel_angle_noise: 0.0,
            wheel_angle_lsb: 0.0,
            wheel_speed_noise: 0.0,
            wheel_speed_lsb: 0.0,
            ..self
        }
    }
}

/// A sample rate or a delay that is not a whole number of physics steps.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SensorConfigError {
    /// 1/rate is not a whole multiple of dt.
    #[error(
        "{} Hz is not a whole fraction of the physics rate 1/sim.dt = {} Hz: the sensors sample \
         every k physics steps, so 1/rate_hz must be a whole multiple of sim.dt = {} s (e.g. {} Hz)",
        Short(*rate_hz), Sig(1.0 / *dt), Short(*dt), Sig(*suggestion)
    )]
    Rate {
        /// The rate \[Hz].
        rate_hz: f64,
        /// The physics step \[s].
        dt: f64,
        /// The nearest rate that works \[Hz].
        suggestion: f64,
    },
    /// The delay is not a whole number of steps.
    #[error(
        "{} s is not a whole number of physics steps of sim.dt = {} s: the CAN delay holds each \
         measurement for n steps (e.g. {} s)",
        Short(*delay), Short(*dt), Sig(*suggestion)
    )]
    Delay {
        /// The delay \[s].
        delay: f64,
        /// The physics step \[s].
        dt: f64,
        /// The nearest delay that works \[s].
        suggestion: f64,
    },
}

/// How many physics steps of `dt` one sensor period at `rate_hz` is, if whole.
pub fn sample_steps(rate_hz: f64, dt: f64) -> Result<u64, SensorConfigError> {
    let period = 1.0 / rate_hz;
    let k = (period / dt).round();
    if k >= 1.0 && (k * dt - period).abs() <= 1e-9 * period {
        Ok(k as u64)
    } else {
        Err(SensorConfigError::Rate {
            rate_hz,
            dt,
            suggestion: 1.0 / (k.max(1.0) * dt),
        })
    }
}

/// How many physics steps of `dt` the delay is, if whole.
pub fn delay_steps(delay: f64, dt: f64) -> Result<u64, SensorConfigError> {
    let n = (delay / dt).round();
    if n >= 0.0 && (n * dt - delay).abs() <= 1e-9 * dt {
        Ok(n as u64)
    } else {
        Err(SensorConfigError::Delay {
            delay,
            dt,
            suggestion: n.max(0.0) * dt,
        })
    }
}

/// The vehicle's geometry the wheel speeds need \[m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorGeometry {
    /// Track width T.
    pub track: f64,
    /// CG to front axle l_f.
    pub l_f: f64,
}

/// The true plant values at a sample instant (SI, the telemetry's signs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantTruth {
    /// Time \[s].
    pub t: f64,
    /// Speed over ground v \[m/s].
    pub v: f64,
    /// Side-slip angle β \[rad].
    pub beta: f64,
    /// Yaw rate r \[rad/s].
    pub r: f64,
    /// Roll angle φ \[rad] (> 0 rolled right).
    pub phi: f64,
    /// Roll rate φ̇ \[rad/s].
    pub phi_dot: f64,
    /// Roll acceleration φ̈ \[rad/s²].
    pub phi_ddot: f64,
    /// Chassis lateral acceleration a_y \[m/s²] (> 0 in a left turn).
    pub a_y: f64,
    /// Chassis longitudinal acceleration a_x \[m/s²].
    pub a_x: f64,
    /// Driver's steering-wheel angle \[rad] (> 0 left).
    pub steering_wheel: f64,
    /// Front road-wheel angle ξ1 = δ_w \[rad].
    pub delta_wheel: f64,
}

impl PlantTruth {
    /// The error-free measurement of this instant: what every channel reads
    /// without noise, offset, drift or quantisation (module docs).
    pub fn exact(&self, geometry: SensorGeometry, imu_height: f64) -> Measurement {
        let (s, c) = self.phi.sin_cos();
        let vx = self.v * self.beta.cos();
        let vy_f = self.v * self.beta.sin() + geometry.l_f * self.r;
        let half = 0.5 * geometry.track * self.r;
        let (sd, cd) = self.delta_wheel.sin_cos();
        let front = |vx_side: f64| vx_side * cd + vy_f * sd;
        Measurement {
            t: self.t,
            t_sample: self.t,
            yaw_rate: self.r,
            roll_rate: self.phi_dot,
            a_y: self.a_y * c + G * s - imu_height * self.phi_ddot,
            a_x: self.a_x,
            steering_wheel: self.steering_wheel,
            delta_wheel: self.delta_wheel,
            wheel_speed_fl: front(vx - half),
            wheel_speed_fr: front(vx + half),
            wheel_speed_rl: vx - half,
            wheel_speed_rr: vx + half,
        }
    }
}

/// One gyro or accelerometer's error state.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Inertial {
    /// Offset now (initial draw plus drift).
    offset: f64,
    noise: f64,
    /// Drift per sample, RMS: density · √(sample period).
    drift_step: f64,
    lsb: f64,
}

/// The seeded sensor model: call [`Self::step`] at every physics step.
#[derive(Clone, Debug)]
pub struct SensorModel {
    config: SensorConfig,
    geometry: SensorGeometry,
    every: u64,
    delay: u64,
    rng: ChaCha8Rng,
    /// Yaw gyro, roll gyro, lateral and longitudinal accelerometer.
    inertial: [Inertial; 4],
    /// Measurements in flight: (step at which they arrive, measurement).
    queue: VecDeque<(u64, Measurement)>,
}

/// `x` rounded to a whole number of `lsb` (unchanged for `lsb` = 0).
fn quantise(x: f64, lsb: f64) -> f64 {
    if lsb > 0.0 {
        (x / lsb).round() * lsb
    } else {
        x
    }
}

impl SensorModel {
    /// The model of `config` on a plant stepped at `dt` \[s]; the offsets
    /// are drawn here, from the seed.
    pub fn new(
        config: SensorConfig,
        geometry: SensorGeometry,
        dt: f64,
    ) -> Result<Self, SensorConfigError> {
        let every = sample_steps(config.rate_hz, dt)?;
        let delay = delay_steps(config.delay, dt)?;
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        rng.set_stream(SENSOR_STREAM);
        let period = every as f64 * dt;
        let c = &config;
        // (offset bound, noise, drift density, LSB) of the yaw gyro, roll
        // gyro, lateral and longitudinal accelerometer; each offset drawn in
        // that order.
        let gyro = (c.gyro_offset, c.gyro_noise, c.gyro_drift, c.gyro_lsb);
        let accel = (c.accel_offset, c.accel_noise, c.accel_drift, c.accel_lsb);
        let inertial = [gyro, gyro, accel, accel].map(|(bound, noise, density, lsb)| {
            let u: f64 = rng.random();
            Inertial {
                offset: bound * (2.0 * u - 1.0),
                noise,
                drift_step: density * period.sqrt(),
                lsb,
            }
        });
        Ok(Self {
            config,
            geometry,
            every,
            delay,
            rng,
            inertial,
            queue: VecDeque::new(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }
    /// Physics steps per sample.
    pub fn sample_every_steps(&self) -> u64 {
        self.every
    }
    /// The delay in physics steps.
    pub fn delay_steps(&self) -> u64 {
        self.delay
    }
    /// The offsets now of the yaw gyro, roll gyro \[rad/s], lateral and
    /// longitudinal accelerometer \[m/s²] (drawn at the start, then drifting).
    pub fn offsets(&self) -> [f64; 4] {
        self.inertial.map(|i| i.offset)
    }

    /// A standard normal number (Box–Muller, one per call).
    fn normal(&mut self) -> f64 {
        let u1: f64 = 1.0 - self.rng.random::<f64>();
        let u2: f64 = self.rng.random();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Physics step `step` (time `t` = step·dt), with the plant's true
    /// values `truth` at this instant (only read on a sample step): samples
    /// the sensors when a sample is due and returns the measurement that
    /// arrives now, if one does (its `t` is now, its `t_sample` when it
    /// was taken).
    pub fn step(
        &mut self,
        step: u64,
        t: f64,
        truth: impl FnOnce() -> PlantTruth,
    ) -> Option<Measurement> {
        if step % self.every == 0 {
            let m = self.measure(&truth());
            self.queue.push_back((step + self.delay, m));
        }
        match self.queue.front() {
            Some(&(arrival, _)) if arrival <= step => {
                let (_, mut m) = self.queue.pop_front()?;
                m.t = t;
                Some(m)
            }
            _ => None,
        }
    }

    /// One measurement of `truth`, with its errors; the drift then moves on
    /// by one sample. The random numbers are drawn in a fixed order (yaw
    /// gyro noise and drift, roll gyro, lateral, longitudinal accelerometer,
    /// steering wheel, road wheel, wheel speeds FL, FR, RL, RR), whatever
    /// the settings, so a seed gives the same stream.
    fn measure(&mut self, truth: &PlantTruth) -> Measurement {
        let mut m = truth.exact(self.geometry, self.config.imu_height);
        for (i, value) in [&mut m.yaw_rate, &mut m.roll_rate, &mut m.a_y, &mut m.a_x]
            .into_iter()
            .enumerate()
        {
            let n = self.normal();
            let w = self.normal();
            let ch = &mut self.inertial[i];
            *value = quantise(*value + ch.offset + ch.noise * n, ch.lsb);
            ch.offset += ch.drift_step * w;
        }
        let c = self.config.clone();
        let n = self.normal();
        m.steering_wheel = quantise(m.steering_wheel + c.steer_noise * n, c.steer_lsb);
        let n = self.normal();
        m.delta_wheel = quantise(m.delta_wheel + c.wheel_angle_noise * n, c.wheel_angle_lsb);
        for w in [
            &mut m.wheel_speed_fl,
            &mut m.wheel_speed_fr,
            &mut m.wheel_speed_rl,
            &mut m.wheel_speed_rr,
        ] {
            let n = self.normal();
            *w = quantise(*w + c.wheel_speed_noise * n, c.wheel_speed_lsb);
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_and_delays_must_be_whole_steps() {
        assert_eq!(sample_steps(100.0, 1e-3), Ok(10));
        assert_eq!(sample_steps(1000.0, 1e-3), Ok(1));
        assert!(sample_steps(300.0, 1e-3).is_err());
        assert!(sample_steps(2000.0, 1e-3).is_err());
        assert_eq!(delay_steps(0.01, 1e-3), Ok(10));
        assert_eq!(delay_steps(0.0, 1e-3), Ok(0));
        assert!(delay_steps(0.0105, 1e-3).is_err());
    }

    #[test]
    fn a_rolled_body_reads_gravity_toward_its_raised_side() {
        // Standing still, body rolled right by 0.1 rad: the accelerometer's
        // y axis points up to the left and reads +g sin φ.
        let truth = PlantTruth {
            phi: 0.1,
            ..PlantTruth::default()
        };
        let g = SensorGeometry {
            track: 2.0,
            l_f: 1.0,
        };
        let m = truth.exact(g, 0.5);
        assert!((m.a_y - G * 0.1f64.sin()).abs() < 1e-15);
        // A left turn: inner (left) wheels slower.
        let turn = PlantTruth {
            v: 10.0,
            r: 0.5,
            ..PlantTruth::default()
        };
        let m = turn.exact(g, 0.5);
        assert_eq!((m.wheel_speed_rl, m.wheel_speed_rr), (9.5, 10.5));
    }

    #[test]
    fn offsets_are_within_their_bounds_and_seeded() {
        let g = SensorGeometry {
            track: 2.0,
            l_f: 1.0,
        };
        let c = SensorConfig::default();
        let a = SensorModel::new(c.clone(), g, 1e-3).unwrap();
        let b = SensorModel::new(c.clone(), g, 1e-3).unwrap();
        let other = SensorModel::new(
            SensorConfig {
                seed: 1,
                ..c.clone()
            },
            g,
            1e-3,
        )
        .unwrap();
        assert_eq!(a.offsets(), b.offsets());
        assert_ne!(a.offsets(), other.offsets());
        for (i, o) in a.offsets().into_iter().enumerate() {
            let bound = if i < 2 { c.gyro_offset } else { c.accel_offset };
            assert!(o.abs() <= bound);
        }
    }
}
