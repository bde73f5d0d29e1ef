//! The suite's drives: their kinds, the configuration, generation from (seed, index) and the open road.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::driver::SteeringProfile;
use crate::vehicle::{Preset, VehicleParams, ERROR_PARAMS};
use crate::world::{Course, Road};

use super::{DrawnTruck, UnknownTruck};

/// Largest fishhook / sweep amplitude at the steering wheel \[deg].
pub const MAX_MANOEUVRE_DEG: f64 = 270.0;
/// Fishhook steering rate \[deg/s].
pub const FISHHOOK_RATE_DEG_S: f64 = 720.0;

/// The kind of an adversarial drive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DriveKind {
    /// Random ramps and holds up to the actuator's limits.
    RandomSteering,
    /// Full-rate switching between ±A.
    BangBang,
    /// Fishhook with random timing and amplitude.
    Fishhook,
    /// Sine sweep (chirp).
    SineSweep,
}

impl DriveKind {
    /// All kinds, in generation order.
    pub const ALL: [DriveKind; 4] = [
        DriveKind::RandomSteering,
        DriveKind::BangBang,
        DriveKind::Fishhook,
        DriveKind::SineSweep,
    ];
    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            DriveKind::RandomSteering => "random",
            DriveKind::BangBang => "bang-bang",
            DriveKind::Fishhook => "fishhook",
            DriveKind::SineSweep => "sine-sweep",
        }
    }
}

/// How a suite is generated and run.
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteConfig {
    /// Master seed.
    pub seed: u64,
    /// Relative parameter error bound of the plant (0.1 = ±10 %).
    pub error_box: f64,
    /// Length of each run \[s].
    pub duration: f64,
    /// Physics step \[s].
    pub dt: f64,
    /// Controller decisions delayed by this many samples (the controller is not told).
    pub delay_samples: u32,
    /// Lowest and highest speed \[km/h].
    pub speed_kmh: (f64, f64),
    /// The unknown-truck setting (a payload drawn per drive, sensors and
    /// what the controllers are told, [`UnknownTruck`]); `None`: the plant
    /// is the preset with the errors.
    pub truck: Option<UnknownTruck>,
    /// The brake system of the plant (and of a braking controller's ECU
    /// model, [`crate::control::SteeringController::use_brakes`]).
    pub brakes: crate::vehicle::BrakeKind,
}

impl Default for SuiteConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            error_box: 0.1,
            duration: 5.0,
            dt: 2e-3,
            delay_samples: 0,
            speed_kmh: (50.0, 90.0),
            truck: None,
            brakes: crate::vehicle::BrakeKind::Ideal,
        }
    }
}

/// Longest suite drive \[s].
pub const MAX_DURATION: f64 = 60.0;
/// Largest controller delay of the suite \[samples].
pub const MAX_DELAY: u32 = 100;

/// A suite setting outside its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{field}` = {}: {allowed}", crate::numfmt::Short(*.value))]
pub struct SuiteConfigError {
    /// The [`SuiteConfig`] field.
    pub field: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What is allowed.
    pub allowed: &'static str,
}

impl SuiteConfig {
    /// Checks every setting: the same ranges for the command line and for a
    /// campaign read back from a file.
    pub fn validate(&self) -> Result<(), SuiteConfigError> {
        let (lo, hi) = self.speed_kmh;
        let checks = [
            (
                "error_box",
                self.error_box,
                (0.0..0.5).contains(&self.error_box),
                "must be in [0, 0.5)",
            ),
            (
                "delay_samples",
                f64::from(self.delay_samples),
                self.delay_samples <= MAX_DELAY,
                "must be ≤ 100 samples",
            ),
            (
                "duration",
                self.duration,
                self.duration > 0.0 && self.duration <= MAX_DURATION,
                "must be in (0, 60] s",
            ),
            (
                "dt",
                self.dt,
                self.dt > 0.0 && self.dt <= 0.01,
                "must be in (0, 0.01] s",
            ),
            (
                "speed_kmh",
                lo,
                lo > 0.0 && lo <= hi && hi <= 200.0,
                "must be 0 < lowest ≤ highest ≤ 200 km/h",
            ),
            (
                "brakes",
                self.brakes.default_delay(),
                crate::vehicle::BrakeSystem::new(
                    crate::vehicle::BrakeConfig::of_kind(self.brakes),
                    self.dt,
                )
                .is_ok(),
                "the brake system's transport delay must be a whole number of dt steps",
            ),
        ];
        for (field, value, ok, allowed) in checks {
            if !(ok && value.is_finite()) {
                return Err(SuiteConfigError {
                    field,
                    value,
                    allowed,
                });
            }
        }
        Ok(())
    }
}

/// One adversarial drive.
#[derive(Clone, Debug, PartialEq)]
pub struct AdversarialCase {
    /// Index within the suite.
    pub index: usize,
    /// Vehicle preset (nominal model).
    pub preset: Preset,
    /// Initial and cruise speed \[km/h].
    pub speed_kmh: f64,
    /// Drive kind.
    pub kind: DriveKind,
    /// Steering-wheel angle over time \[rad].
    pub profile: SteeringProfile,
    /// Relative errors of the plant, in [`ERROR_PARAMS`] order.
    pub errors: [f64; ERROR_PARAMS.len()],
    /// Run length \[s].
    pub duration: f64,
    /// The drawn payload and sensor seed (with [`SuiteConfig::truck`]).
    pub truck: Option<DrawnTruck>,
}

impl AdversarialCase {
    /// The nominal parameters (what controllers and the design know).
    pub fn nominal_params(&self) -> VehicleParams {
        self.preset.params()
    }
    /// The plant's parameters: nominal with the relative errors applied;
    /// with a drawn truck, nominal carrying its payload with the errors on
    /// every other parameter ([`DrawnTruck::plant`]).
    pub fn plant_params(&self) -> VehicleParams {
        if let Some(t) = &self.truck {
            return t.plant(&self.nominal_params(), &self.errors);
        }
        let mut p = self.nominal_params();
        p.apply_relative_errors(ERROR_PARAMS.iter().zip(self.errors));
        p
    }
}

/// Generates case `index` of the suite `cfg` (depends only on `cfg.seed`,
/// `cfg.error_box`, `cfg.duration`, `cfg.speed_kmh`, whether `cfg.truck`
/// is set and `index`; the truck is drawn last, so the rest of a case is
/// the same with it or without).
pub fn generate_case(cfg: &SuiteConfig, index: usize) -> AdversarialCase {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    rng.set_stream(index as u64);
    let kind = DriveKind::ALL[index % DriveKind::ALL.len()];
    let preset = if rng.random_bool(0.5) {
        Preset::Truck
    } else {
        Preset::TruckHighCg
    };
    let (v0, v1) = cfg.speed_kmh;
    let speed_kmh = rng.random_range(v0..=v1);
    let mut errors = [0.0; ERROR_PARAMS.len()];
    for e in errors.iter_mut() {
        *e = if cfg.error_box > 0.0 {
            rng.random_range(-cfg.error_box..=cfg.error_box)
        } else {
            0.0
        };
    }
    let p = preset.params();
    let i_s = p.steering_ratio;
    let amax = p.xi_max * i_s; // steering-wheel angle at the actuator's angle limit
    let rate_max = p.xi_rate_max * i_s; // steering-wheel rate at its rate limit
    let t_end = cfg.duration;
    let t0 = rng.random_range(0.2..0.8);
    let mut pts: Vec<(f64, f64)> = vec![(0.0, 0.0), (t0, 0.0)];
    let deg = f64::to_radians;
    // Amplitudes log-uniform between a moderate and the largest angle.
    let log_uniform = |rng: &mut ChaCha8Rng, lo: f64, hi: f64| -> f64 {
        (rng.random_range(lo.ln()..=hi.ln())).exp()
    };
    let sign = |rng: &mut ChaCha8Rng| if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    match kind {
        DriveKind::RandomSteering => {
            let a_lim = log_uniform(&mut rng, deg(60.0), amax);
            let (mut t, mut a) = (t0, 0.0);
            while t < t_end {
                let target: f64 = rng.random_range(-a_lim..=a_lim);
                let rate = rng.random_range(0.2..=1.0) * rate_max;
                t += ((target - a).abs() / rate).max(1e-3);
                a = target;
                pts.push((t, a));
                t += rng.random_range(0.05..0.8);
                pts.push((t, a));
            }
        }
        DriveKind::BangBang => {
            let amp = log_uniform(&mut rng, deg(60.0), amax);
            let mut a = 0.0;
            let mut t = t0;
            let mut s = sign(&mut rng);
            while t < t_end {
                let target = s * amp;
                t += (target - a).abs() / rate_max;
                a = target;
                pts.push((t, a));
                t += rng.random_range(0.3..2.0);
                pts.push((t, a));
                s = -s;
            }
        }
        DriveKind::Fishhook => {
            let amp = rng.random_range(deg(90.0)..=deg(MAX_MANOEUVRE_DEG)) * sign(&mut rng);
            let rate = deg(FISHHOOK_RATE_DEG_S);
            let ramp = amp.abs() / rate;
            let t1 = t0 + ramp;
            let t_rev = t1 + rng.random_range(0.3..1.5);
            let t2 = t_rev + 2.0 * ramp;
            let t3 = t2 + rng.random_range(0.5..3.0);
            let t4 = t3 + ramp;
            pts.extend([(t1, amp), (t_rev, amp), (t2, -amp), (t3, -amp), (t4, 0.0)]);
        }
        DriveKind::SineSweep => {
            let amp = rng.random_range(deg(60.0)..=deg(MAX_MANOEUVRE_DEG)) * sign(&mut rng);
            let f0 = rng.random_range(0.2..0.5);
            let f1 = rng.random_range(0.8..1.5);
            let len = (t_end - t0).max(0.1);
            let n = (len / 0.01).ceil() as usize;
            for k in 1..=n {
                let tau = k as f64 * len / n as f64;
                // Linear chirp: phase = 2π (f0 τ + (f1 − f0) τ² / (2 len)).
                let phase =
                    2.0 * std::f64::consts::PI * (f0 * tau + 0.5 * (f1 - f0) * tau * tau / len);
                pts.push((t0 + tau, amp * phase.sin()));
            }
        }
    }
    pts.dedup_by(|b, a| b.0 <= a.0);
    let profile = SteeringProfile::new(pts).expect("generated profile is valid");
    let truck = cfg.truck.as_ref().map(|_| DrawnTruck::draw(&mut rng));
    AdversarialCase {
        index,
        preset,
        speed_kmh,
        kind,
        profile,
        errors,
        duration: cfg.duration,
        truck,
    }
}

/// Generates cases `0..n`.
pub fn generate_suite(cfg: &SuiteConfig, n: usize) -> Vec<AdversarialCase> {
    (0..n).map(|i| generate_case(cfg, i)).collect()
}

/// The open road the drives run on (no pylons; wide enough never to leave it).
pub fn open_road() -> Course {
    Course {
        road: Road {
            length: 1e5,
            lanes: 1,
            lane_width: 4e3,
        },
        pylons: Vec::new(),
        path: Vec::new(),
    }
}
