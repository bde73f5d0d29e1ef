//! What the ECU makes of its measurements (a scenario's `[estimator]`,
//! docs/estimation.md): an extended Kalman filter of the chassis state, the
//! inertial sensors' offsets and the load, on the project's own chassis
//! model, and the ECU's model of its steering actuator.
//!
//! Layering: `vehicle ← sense ← estimate ← control`. The filter knows the
//! truck as the controller does (`[vehicle]`, read as the truck half laden)
//! and the sensors as their datasheet does ([`SensorConfig`]); it sees only
//! [`Measurement`]s and the ECU's own drive demand.
//!
//! **State** x (10), indices in [`sidx`]:
//!
//! ```text
//! x = [v, β, r, φ, φ̇, b_p, b_r, b_ay, m2, h]
//! ```
//!
//! the chassis states of the RACs (v from the wheel speeds), the roll-gyro,
//! yaw-gyro and lateral-accelerometer offsets (random walks), and the
//! rolling mass m2 with its CG height h above the roll joint (random walks).
//!
//! **Process model** (continuous, input the measured road-wheel angle δ_w,m
//! held between samples, the ECU's axle force demand):
//!
//! ```text
//! (v̇, β̇, ṙ, φ̈) = Chassis::evaluate(q, δ_w,m, demand)   with the params of (m2, h) by the payload rule
//! φ̇ = φ̇,   ḃ = w_b,   ṁ2 = w_m,   ḣ = w_h
//! ```
//!
//! The load's parameters follow [`crate::vehicle::payload`]: body 0.5·m2⁰ at
//! 0.8·h⁰ (of `[vehicle]`), payload m_p = m2 − m_b at z_p = (m2 h − m_b h_b)/m_p,
//! J_x = J_b + m_b (h_b − h)² + m_p (z_p − h)², J_z scaled with m1 + m2
//! ([`load_params`]).
//!
//! Discretisation: the mean by the midpoint rule (RK2), the covariance with
//! Φ = I + AΔt + (AΔt)²/2, A = ∂f/∂x by forward differences
//! ([`FD_STEPS`]) on the chassis evaluation, P ← Φ P Φᵀ + Q Δt.
//!
//! **Measurement model** (docs/estimation.md's sensor equations):
//!
//! ```text
//! z = [p_m, r_m, ay_m, v_rear, r_wheel]
//! p_m     = φ̇ + b_p
//! r_m     = r + b_r
//! ay_m    = a_y cos φ + g sin φ − s φ̈ + b_ay          (a_y, φ̈ of the chassis evaluation)
//! v_rear  = (v_RL + v_RR)/2 = v cos β
//! r_wheel = (v_RR − v_RL)/T = r
//! ```
//!
//! Update in Joseph form; NIS νᵀS⁻¹ν of each update, its exponential
//! average over [`NIS_WINDOW`]; while the average is above the gate
//! (`EkfConfig::nis_gate`) the load's covariance fades back toward the
//! prior (the box of rac-backup grows back, the load is learnt again) and,
//! with `EkfConfig::fade_rate` > 0, the other states' covariance fades
//! (fading memory). The load is kept within the prior's ±3σ
//! ([`LOAD_BOUND_SIGMAS`]).

mod csv;

pub use csv::*;

use nalgebra::{SMatrix, SVector};
use thiserror::Error;

use crate::sense::{Measurement, SensorConfig};
use crate::vehicle::params::G;
use crate::vehicle::payload::Body;
use crate::vehicle::{
    Actuator, AxleForceDemand, Chassis, ChassisEval, ChassisState, Longitudinal, PayloadError,
    VehicleModel, VehicleParams,
};

/// The load estimate is kept within this many σ of the prior's mean
/// (projected onto it after every prediction and update: the admissible
/// loads; with the default prior m2 0.2…1.65 (the ±3σ's 0.15 raised to the
/// payload rule's 0.2) and h 0.525…1.575 of `[vehicle]`, around every
/// payload the four `[load]` presets span).
pub const LOAD_BOUND_SIGMAS: f64 = 3.0;
/// The states whose covariance fades while the NIS average is above the
/// gate (`EkfConfig::fade_rate`): the chassis states v, β, r, φ, φ̇ and the
/// sensor offsets, every state but the load (which has its own fade back to
/// the prior). Fading the chassis states alone lets the model's error pile
/// up in the offsets (measured, 2000 unknown-truck drives cold: 4 lifts
/// against 1, docs/estimation.md).
pub const FADED_STATES: [usize; 8] = [
    sidx::V,
    sidx::BETA,
    sidx::R,
    sidx::PHI,
    sidx::PHI_DOT,
    sidx::B_P,
    sidx::B_R,
    sidx::B_AY,
];

/// Number of filter states.
pub const N_EST: usize = 10;
/// Number of measurement channels the filter uses.
pub const N_MEAS: usize = 5;

/// The filter's state indices.
pub mod sidx {
    /// Speed v \[m/s].
    pub const V: usize = 0;
    /// Side-slip β \[rad].
    pub const BETA: usize = 1;
    /// Yaw rate r \[rad/s].
    pub const R: usize = 2;
    /// Roll angle φ \[rad].
    pub const PHI: usize = 3;
    /// Roll rate φ̇ \[rad/s].
    pub const PHI_DOT: usize = 4;
    /// Roll-gyro offset b_p \[rad/s].
    pub const B_P: usize = 5;
    /// Yaw-gyro offset b_r \[rad/s].
    pub const B_R: usize = 6;
    /// Lateral-accelerometer offset b_ay \[m/s²].
    pub const B_AY: usize = 7;
    /// Rolling mass m2 \[kg].
    pub const M2: usize = 8;
    /// Height of the m2 CG above the roll joint h \[m].
    pub const H: usize = 9;
}

/// The filter's state vector.
pub type EstVector = SVector<f64, N_EST>;
/// The filter's covariance.
pub type EstMatrix = SMatrix<f64, N_EST, N_EST>;

/// Forward-difference steps of the Jacobians, per state (v relative to
/// max(v, 1 m/s), m2 and h relative to their value): small enough for the
/// linearisation, large against the chassis' fixed-point tolerance (1e-12 on R).
pub const FD_STEPS: [f64; N_EST] = [1e-5, 1e-6, 1e-6, 1e-6, 1e-5, 0.0, 0.0, 0.0, 1e-5, 1e-5];

/// Longest covariance step of the prediction \[s] (longer gaps are split).
pub const MAX_PREDICT_STEP: f64 = 0.01;
/// Default fading-memory rate of the chassis states \[1/s]
/// (`EkfConfig::fade_rate`): off. 2 /s takes the unknown-truck campaign's
/// lifts down (2000 drives: 2 → 1 cold, 1 → 0 warm) but, with twice the
/// sensor errors the filter is not told of, lets 2 of 400 drives roll over
/// cold (none with it off): docs/estimation.md, "Fading memory".
pub const DEFAULT_FADE_RATE: f64 = 0.0;
/// Time constant of the NIS average \[s].
pub const NIS_WINDOW: f64 = 2.0;
/// Time constant with which the load's covariance fades back to the prior
/// while the NIS average is above the gate \[s].
pub const LOAD_FADE_TAU: f64 = 1.0;
/// Smallest payload mass share of the body the payload rule uses for J_x
/// (m_p ≥ 0.02·m_b: an estimate at the empty truck keeps a finite J_x).
pub const MIN_PAYLOAD_SHARE: f64 = 0.02;

/// Which estimator feeds the controllers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EstimatorKind {
    /// The true plant state, no load estimate (rollsim before `[estimator]`).
    #[default]
    Oracle,
    /// The extended Kalman filter of this module on `[sensors] kind = "imu"`.
    Ekf,
}

/// The load prior: the ±2σ interval of m2 and of h, as shares of
/// `[vehicle]`'s m2 and h (mean the middle, σ a quarter of the width).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadPrior {
    /// m2 from this share of `[vehicle]`'s m2 (default 0.4: −60 %).
    pub m2_min: f64,
    /// m2 up to this share (default 1.4: +40 %).
    pub m2_max: f64,
    /// h from this share of `[vehicle]`'s h (default 0.7: −30 %).
    pub h_min: f64,
    /// h up to this share (default 1.4: +40 %).
    pub h_max: f64,
}

impl Default for LoadPrior {
    fn default() -> Self {
        Self {
            m2_min: 0.4,
            m2_max: 1.4,
            h_min: 0.7,
            h_max: 1.4,
        }
    }
}

impl LoadPrior {
    /// (mean, σ) of m2 \[kg] and of h \[m] on `vehicle`.
    pub fn moments(&self, vehicle: &VehicleParams) -> [(f64, f64); 2] {
        let ms = |lo: f64, hi: f64, base: f64| (0.5 * (lo + hi) * base, 0.25 * (hi - lo) * base);
        [
            ms(self.m2_min, self.m2_max, vehicle.m2),
            ms(self.h_min, self.h_max, vehicle.h),
        ]
    }
}

/// The one declaration of the filter's scalar settings: calls `$callback!`
/// with each (its doc comment, then its name as in `[estimator]`, all `f64`
/// in SI units), in order. [`EkfConfig`]'s fields after the prior and the
/// scenario format's `[estimator]` keys (`scenario::EstimatorSection`) are
/// both generated from it; the defaults are [`EkfConfig::default`]'s.
macro_rules! ekf_setting_list {
    ($callback:ident) => {
        $callback! {
            /// Process noise on v̇ \[m/s/√s] (the held demand, the resistance).
            speed_noise,
            /// Process noise on β̇ \[rad/√s] (the held road-wheel angle, tyre model).
            beta_noise,
            /// Process noise on ṙ \[rad/s/√s].
            yaw_noise,
            /// Process noise on φ̇ \[rad/√s].
            roll_noise,
            /// Process noise on φ̈ \[rad/s/√s].
            roll_rate_noise,
            /// Relative random walk of m2 and h \[1/√s] (a load that may shift).
            load_drift,
            /// NIS average (5 degrees of freedom) above which the load's covariance
            /// fades back toward the prior (and, with `fade_rate`, the chassis
            /// states' covariance fades).
            nis_gate,
            /// Lateral acceleration the accelerometer must read (less its
            /// estimated offset) for the load to be updated \[m/s²]: straight
            /// ahead m2 and h are not observable.
            load_excitation,
            /// Fading memory of the chassis states and offsets \[1/s] while the
            /// NIS average is above the gate: at every update P ← D P D on
            /// [`crate::estimate::FADED_STATES`], D = √(1 + fade_rate·Δt·(NIS_avg/gate − 1))
            /// (0: off, the default; docs/estimation.md).
            fade_rate,
        }
    };
}
pub(crate) use ekf_setting_list;

macro_rules! define_ekf_config {
    ($($(#[doc = $doc:expr])* $f:ident,)*) => {
        /// The filter's settings (SI).
        #[derive(Clone, Debug, PartialEq)]
        pub struct EkfConfig {
            /// The load prior.
            pub prior: LoadPrior,
            $($(#[doc = $doc])* pub $f: f64,)*
        }
    };
}
ekf_setting_list!(define_ekf_config);

impl Default for EkfConfig {
    fn default() -> Self {
        Self {
            prior: LoadPrior::default(),
            speed_noise: 0.01,
            beta_noise: 1e-4,
            yaw_noise: 3e-4,
            roll_noise: 3e-5,
            roll_rate_noise: 3e-4,
            load_drift: 1e-3,
            nis_gate: 15.0,
            load_excitation: 0.5,
            fade_rate: DEFAULT_FADE_RATE,
        }
    }
}

/// A filter that cannot be built for this vehicle.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum EstimatorError {
    /// The payload rule has no body for this vehicle.
    #[error("the estimator's load model: {0}")]
    Payload(#[from] PayloadError),
}

/// The load the estimator believes, with its uncertainty (what the RACs get).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadEstimate {
    /// Rolling mass m̂2 \[kg].
    pub m2: f64,
    /// CG height above the roll joint ĥ \[m].
    pub h: f64,
    /// σ of m̂2 \[kg].
    pub sigma_m2: f64,
    /// σ of ĥ \[m].
    pub sigma_h: f64,
    /// The NIS average is within the gate (the filter's innovations agree
    /// with its covariance).
    pub consistent: bool,
}

impl LoadEstimate {
    /// The relative uncertainty of the load √((σ_m2/m̂2)² + (σ_h/ĥ)²).
    pub fn relative_sigma(&self) -> f64 {
        ((self.sigma_m2 / self.m2).powi(2) + (self.sigma_h / self.h).powi(2)).sqrt()
    }
}

/// The parameters of `vehicle` (read as the truck half laden) with rolling
/// mass `m2` \[kg] at `h` \[m] above the roll joint by the payload rule
/// ([`crate::vehicle::payload`]): the payload m_p = m2 − m_b (at least
/// [`MIN_PAYLOAD_SHARE`]·m_b for J_x), at z_p = (m2 h − m_b h_b)/m_p, so
/// J_x = J_b + m_b (h_b − h)² + m_b² (h − h_b)²/m_p; J_z scaled with the
/// total mass. m2 and h themselves are used as given.
pub fn load_params(vehicle: &VehicleParams, body: &Body, m2: f64, h: f64) -> VehicleParams {
    let mut p = vehicle.clone();
    let m_p = (m2 - body.mass).max(MIN_PAYLOAD_SHARE * body.mass);
    let arm = h - body.h;
    p.m2 = m2;
    p.h = h;
    p.j_x = body.j + body.mass * arm * arm + (body.mass * arm).powi(2) / m_p;
    p.j_z = vehicle.j_z * (vehicle.m1 + m2) / vehicle.mass();
    p
}

/// The chassis of `vehicle` with the load (`m2`, `h`) ([`load_params`]).
fn loaded_chassis(
    vehicle: &VehicleParams,
    body: &Body,
    mode: Longitudinal,
    m2: f64,
    h: f64,
) -> Chassis {
    Chassis::new(&load_params(vehicle, body, m2, h)).with_longitudinal(mode)
}

/// The state estimate at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateEstimate {
    /// Time it refers to \[s].
    pub t: f64,
    /// The chassis state (v, β, r, φ, φ̇).
    pub chassis: ChassisState,
    /// The load.
    pub load: LoadEstimate,
}

/// One processed measurement as the run records it: the `estimator.csv`
/// row and the posterior covariance of the chassis states (β, r, φ, φ̇), for
/// consistency tests (NEES).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateRecord {
    /// The row of `estimator.csv`.
    pub row: EstimateRow,
    /// Posterior covariance of (β, r, φ, φ̇) \[rad², rad²/s², ...].
    pub chassis_covariance: SMatrix<f64, 4, 4>,
}

/// The extended Kalman filter (module docs).
#[derive(Clone, Debug)]
pub struct Ekf {
    vehicle: VehicleParams,
    actuator: Actuator,
    body: Body,
    mode: Longitudinal,
    config: EkfConfig,
    imu_height: f64,
    track: f64,
    /// Measurement noise variances of the five channels.
    r_diag: [f64; N_MEAS],
    /// Process noise densities (variance per second) of every state.
    q_diag: [f64; N_EST],
    /// Prior variances of m2 and h (the fade's ceiling).
    load_var0: [f64; 2],
    /// Bounds the load estimate is kept in (\[m2], \[h]).
    load_bounds: [(f64, f64); 2],
    x: EstVector,
    p: EstMatrix,
    /// Time of the estimate \[s] (the last measurement's t_sample); None before the first.
    t: Option<f64>,
    /// Road-wheel angle of the last measurement \[rad].
    delta: f64,
    nis: f64,
    nis_avg: f64,
    last_row: EstimateRow,
}

/// Variance of a channel with white noise `noise` and quantisation `lsb`,
/// floored so that an exact sensor keeps S invertible.
fn channel_var(noise: f64, lsb: f64, floor: f64) -> f64 {
    (noise * noise + lsb * lsb / 12.0).max(floor * floor)
}

impl Ekf {
    /// The filter for the truck the controller believes (`nominal`: its
    /// parameters and longitudinal mode) with the sensors of `sensors`.
    pub fn new(
        nominal: &VehicleModel,
        sensors: &SensorConfig,
        config: EkfConfig,
    ) -> Result<Self, EstimatorError> {
        let vehicle = nominal.params().clone();
        let body = Body::of(&vehicle)?;
        let [(m2, sm2), (h, sh)] = config.prior.moments(&vehicle);
        let track = vehicle.track;
        let s = sensors;
        let ws = channel_var(s.wheel_speed_noise, s.wheel_speed_lsb, 1e-4);
        let r_diag = [
            channel_var(s.gyro_noise, s.gyro_lsb, 1e-5),
            channel_var(s.gyro_noise, s.gyro_lsb, 1e-5),
            channel_var(s.accel_noise, s.accel_lsb, 1e-4),
            0.5 * ws,
            2.0 * ws / (track * track),
        ];
        let c = &config;
        let q_diag = [
            c.speed_noise.powi(2),
            c.beta_noise.powi(2),
            c.yaw_noise.powi(2),
            c.roll_noise.powi(2),
            c.roll_rate_noise.powi(2),
            s.gyro_drift.powi(2),
            s.gyro_drift.powi(2),
            s.accel_drift.powi(2),
            (c.load_drift * m2).powi(2),
            (c.load_drift * h).powi(2),
        ];
        let mut x = EstVector::zeros();
        x[sidx::M2] = m2;
        x[sidx::H] = h;
        // Uniform offsets within ±bound: σ = bound/√3.
        let off = |b: f64| (b / 3f64.sqrt()).max(1e-6).powi(2);
        let p0 = [
            1.0,
            0.02f64.powi(2),
            0.02f64.powi(2),
            0.02f64.powi(2),
            0.02f64.powi(2),
            off(s.gyro_offset),
            off(s.gyro_offset),
            off(s.accel_offset),
            sm2 * sm2,
            sh * sh,
        ];
        let p = EstMatrix::from_diagonal(&EstVector::from_column_slice(&p0));
        // The prior's ±LOAD_BOUND_SIGMAS σ, inside the payload rule's
        // working range (0.2…3 m2, 0.3…3 h of `[vehicle]`).
        let bound = |mean: f64, sd: f64, base: f64, lo: f64| {
            (
                (mean - LOAD_BOUND_SIGMAS * sd).max(lo * base),
                (mean + LOAD_BOUND_SIGMAS * sd).min(3.0 * base),
            )
        };
        let load_bounds = [
            bound(m2, sm2, vehicle.m2, 0.2),
            bound(h, sh, vehicle.h, 0.3),
        ];
        Ok(Self {
            vehicle,
            actuator: *nominal.actuator(),
            body,
            mode: nominal.longitudinal(),
            imu_height: sensors.imu_height,
            track,
            r_diag,
            q_diag,
            load_var0: [sm2 * sm2, sh * sh],
            load_bounds,
            config,
            x,
            p,
            t: None,
            delta: 0.0,
            nis: 0.0,
            nis_avg: N_MEAS as f64,
            last_row: EstimateRow::default(),
        })
    }

    /// The steering actuator the ECU believes (the nominal model's), for
    /// its [`EcuActuator`].
    pub fn actuator(&self) -> Actuator {
        self.actuator
    }

    /// The settings.
    pub fn config(&self) -> &EkfConfig {
        &self.config
    }
    /// The state vector now (at [`Self::time`]).
    pub fn state(&self) -> &EstVector {
        &self.x
    }
    /// The covariance now.
    pub fn covariance(&self) -> &EstMatrix {
        &self.p
    }
    /// The time of the estimate (the last measurement's sample time), None before the first.
    pub fn time(&self) -> Option<f64> {
        self.t
    }
    /// The NIS of the last update and its average over [`NIS_WINDOW`].
    pub fn nis(&self) -> (f64, f64) {
        (self.nis, self.nis_avg)
    }
    /// The row of the last update (`estimator.csv`).
    pub fn last_row(&self) -> &EstimateRow {
        &self.last_row
    }

    /// The record of the last update: its row and the posterior covariance
    /// of (β, r, φ, φ̇).
    pub fn last_record(&self) -> EstimateRecord {
        EstimateRecord {
            row: self.last_row,
            chassis_covariance: self
                .p
                .fixed_view::<4, 4>(sidx::BETA, sidx::BETA)
                .into_owned(),
        }
    }

    /// The load estimate now.
    pub fn load(&self) -> LoadEstimate {
        LoadEstimate {
            m2: self.x[sidx::M2],
            h: self.x[sidx::H],
            sigma_m2: self.p[(sidx::M2, sidx::M2)].max(0.0).sqrt(),
            sigma_h: self.p[(sidx::H, sidx::H)].max(0.0).sqrt(),
            consistent: self.nis_avg <= self.config.nis_gate,
        }
    }

    /// Starts the filter from a load estimate carried in (a converged
    /// estimate of an earlier drive, "warm"): m̂2 = `m2` \[kg], ĥ = `h` \[m]
    /// (clamped to the filter's bounds) with standard deviations `sigma_m2`
    /// \[kg] and `sigma_h` \[m], uncorrelated with each other and with the
    /// chassis states and offsets. The prior's variances stay the ceiling
    /// the load's covariance fades back to when the innovations disagree.
    /// Call it before the first measurement.
    pub fn with_load(mut self, m2: f64, h: f64, sigma_m2: f64, sigma_h: f64) -> Self {
        let [(m_lo, m_hi), (h_lo, h_hi)] = self.load_bounds;
        self.x[sidx::M2] = m2.clamp(m_lo, m_hi);
        self.x[sidx::H] = h.clamp(h_lo, h_hi);
        for (i, var) in [
            (sidx::M2, sigma_m2 * sigma_m2),
            (sidx::H, sigma_h * sigma_h),
        ] {
            self.reset_covariance(i, var.max(0.0));
        }
        self
    }

    /// Starts the filter from sensor offsets carried in (learnt on an
    /// earlier stretch of driving, "warm"): the roll-gyro, yaw-gyro
    /// \[rad/s] and lateral-accelerometer \[m/s²] offsets `offsets` with
    /// standard deviations `sigmas` (same units), uncorrelated with the
    /// other states. Call it before the first measurement.
    pub fn with_offsets(mut self, offsets: [f64; 3], sigmas: [f64; 3]) -> Self {
        for ((i, b), sd) in [sidx::B_P, sidx::B_R, sidx::B_AY]
            .into_iter()
            .zip(offsets)
            .zip(sigmas)
        {
            self.x[i] = b;
            self.reset_covariance(i, sd * sd);
        }
        self
    }

    /// State `i` uncorrelated with every other, with variance `var`.
    fn reset_covariance(&mut self, i: usize, var: f64) {
        for j in 0..N_EST {
            self.p[(i, j)] = 0.0;
            self.p[(j, i)] = 0.0;
        }
        self.p[(i, i)] = var;
    }

    /// P ← D P D with D the identity but `f` at state `i`: σ_i scaled by
    /// `f`, its correlations kept (the load's fade and the fading memory).
    fn scale_state(&mut self, i: usize, f: f64) {
        for j in 0..N_EST {
            self.p[(i, j)] *= f;
            self.p[(j, i)] *= f;
        }
    }

    fn chassis_of(x: &EstVector) -> ChassisState {
        ChassisState {
            v: x[sidx::V],
            beta: x[sidx::BETA],
            r: x[sidx::R],
            phi: x[sidx::PHI],
            phi_dot: x[sidx::PHI_DOT],
        }
    }

    fn chassis_for(&self, x: &EstVector) -> Chassis {
        loaded_chassis(
            &self.vehicle,
            &self.body,
            self.mode,
            x[sidx::M2],
            x[sidx::H],
        )
    }

    /// f(x) and the chassis evaluation it used.
    fn derivative(
        ch: &Chassis,
        x: &EstVector,
        delta: f64,
        demand: AxleForceDemand,
    ) -> (EstVector, ChassisEval) {
        let e = ch.evaluate(&Self::chassis_of(x), delta, demand, None);
        let mut f = EstVector::zeros();
        f[sidx::V] = e.v_dot;
        f[sidx::BETA] = e.beta_dot;
        f[sidx::R] = e.r_dot;
        f[sidx::PHI] = x[sidx::PHI_DOT];
        f[sidx::PHI_DOT] = e.phi_ddot;
        (f, e)
    }

    /// The measurement function h(x) from the chassis evaluation `e` at x.
    fn measure(&self, x: &EstVector, e: &ChassisEval) -> SVector<f64, N_MEAS> {
        let phi = x[sidx::PHI];
        SVector::<f64, N_MEAS>::new(
            x[sidx::PHI_DOT] + x[sidx::B_P],
            x[sidx::R] + x[sidx::B_R],
            e.a_y * phi.cos() + G * phi.sin() - self.imu_height * e.phi_ddot + x[sidx::B_AY],
            x[sidx::V] * x[sidx::BETA].cos(),
            x[sidx::R],
        )
    }

    fn fd_step(&self, x: &EstVector, j: usize) -> f64 {
        match j {
            sidx::V => FD_STEPS[j] * x[j].max(1.0),
            sidx::M2 | sidx::H => FD_STEPS[j] * x[j],
            _ => FD_STEPS[j],
        }
    }

    /// The columns of ∂f/∂x, ∂ay/∂x and ∂R/∂x by forward differences at x
    /// (f0, e0 its evaluation there); the offsets enter f not at all and the
    /// measurement linearly, so their columns are analytic.
    fn jacobians(
        &self,
        ch: &Chassis,
        x: &EstVector,
        delta: f64,
        demand: AxleForceDemand,
        f0: &EstVector,
        e0: &ChassisEval,
    ) -> (EstMatrix, SVector<f64, N_EST>, SVector<f64, N_EST>) {
        let mut a = EstMatrix::zeros();
        let mut day = SVector::<f64, N_EST>::zeros();
        let mut dr = SVector::<f64, N_EST>::zeros();
        let ay_of = |x: &EstVector, e: &ChassisEval| {
            let phi = x[sidx::PHI];
            e.a_y * phi.cos() + G * phi.sin() - self.imu_height * e.phi_ddot
        };
        let ay0 = ay_of(x, e0);
        for j in [
            sidx::V,
            sidx::BETA,
            sidx::R,
            sidx::PHI,
            sidx::PHI_DOT,
            sidx::M2,
            sidx::H,
        ] {
            let hstep = self.fd_step(x, j);
            let mut xp = *x;
            xp[j] += hstep;
            let (f, e) = if j == sidx::M2 || j == sidx::H {
                Self::derivative(&self.chassis_for(&xp), &xp, delta, demand)
            } else {
                Self::derivative(ch, &xp, delta, demand)
            };
            a.set_column(j, &((f - f0) / hstep));
            day[j] = (ay_of(&xp, &e) - ay0) / hstep;
            dr[j] = (e.rollover_coefficient - e0.rollover_coefficient) / hstep;
        }
        day[sidx::B_AY] = 1.0;
        (a, day, dr)
    }

    /// Propagates the estimate by `dt` \[s] with the road-wheel angle
    /// `delta` \[rad] held (mean by the midpoint rule, covariance by Φ).
    fn predict(&mut self, dt: f64, delta: f64, demand: AxleForceDemand) {
        let n = (dt / MAX_PREDICT_STEP - 1e-9).ceil().max(1.0);
        let h = dt / n;
        for _ in 0..n as usize {
            let ch = self.chassis_for(&self.x);
            let (f0, e0) = Self::derivative(&ch, &self.x, delta, demand);
            let (a, _, _) = self.jacobians(&ch, &self.x, delta, demand, &f0, &e0);
            let mid = self.x + f0 * (0.5 * h);
            let (fm, _) = Self::derivative(&ch, &mid, delta, demand);
            self.x += fm * h;
            let ah = a * h;
            let phi = EstMatrix::identity() + ah + ah * ah * 0.5;
            self.p = phi * self.p * phi.transpose();
            for i in 0..N_EST {
                self.p[(i, i)] += self.q_diag[i] * h;
            }
            self.clamp_load();
        }
    }

    fn clamp_load(&mut self) {
        for (i, (lo, hi)) in [sidx::M2, sidx::H].into_iter().zip(self.load_bounds) {
            self.x[i] = self.x[i].clamp(lo, hi);
        }
    }

    /// Processes one delivered measurement (at its sample time `m.t_sample`)
    /// with the ECU's axle force demand now; returns the posterior's row.
    pub fn update(&mut self, m: &Measurement, demand: AxleForceDemand) -> EstimateRow {
        let rear = 0.5 * (m.wheel_speed_rl + m.wheel_speed_rr);
        let z = SVector::<f64, N_MEAS>::new(
            m.roll_rate,
            m.yaw_rate,
            m.a_y,
            rear,
            (m.wheel_speed_rr - m.wheel_speed_rl) / self.track,
        );
        let dt = match self.t {
            None => {
                // First sample: the speed from the wheels, everything else level.
                self.x[sidx::V] = rear;
                0.0
            }
            Some(t0) => (m.t_sample - t0).max(0.0),
        };
        if dt > 0.0 {
            // The road-wheel angle between the two samples: their mean.
            self.predict(dt, 0.5 * (self.delta + m.delta_wheel), demand);
        }
        self.t = Some(m.t_sample);
        self.delta = m.delta_wheel;

        let ch = self.chassis_for(&self.x);
        let (f0, e0) = Self::derivative(&ch, &self.x, m.delta_wheel, demand);
        let (_, day, dr) = self.jacobians(&ch, &self.x, m.delta_wheel, demand, &f0, &e0);
        let mut hm = SMatrix::<f64, N_MEAS, N_EST>::zeros();
        hm[(0, sidx::PHI_DOT)] = 1.0;
        hm[(0, sidx::B_P)] = 1.0;
        hm[(1, sidx::R)] = 1.0;
        hm[(1, sidx::B_R)] = 1.0;
        hm.set_row(2, &day.transpose());
        let (sb, cb) = self.x[sidx::BETA].sin_cos();
        hm[(3, sidx::V)] = cb;
        hm[(3, sidx::BETA)] = -self.x[sidx::V] * sb;
        hm[(4, sidx::R)] = 1.0;
        let nu = z - self.measure(&self.x, &e0);
        let mut s = hm * self.p * hm.transpose();
        for i in 0..N_MEAS {
            s[(i, i)] += self.r_diag[i];
        }
        let Some(s_inv) = s.try_inverse() else {
            return self.row(&ch, m.delta_wheel, demand, &dr);
        };
        let mut k = self.p * hm.transpose() * s_inv;
        // Without roll excitation the load is not updated (Schmidt's
        // consider states: its gain rows zero, the covariance still the
        // exact one of that gain by the Joseph form): straight ahead m2 and
        // h are not observable, and the linearisation would otherwise
        // "learn" them from the filter's own transients.
        let excited = (z[2] - self.x[sidx::B_AY]).abs() >= self.config.load_excitation;
        if !excited {
            k.row_mut(sidx::M2).fill(0.0);
            k.row_mut(sidx::H).fill(0.0);
        }
        self.nis = (nu.transpose() * s_inv * nu)[(0, 0)];
        self.x += k * nu;
        let ikh = EstMatrix::identity() - k * hm;
        let mut rk = SMatrix::<f64, N_MEAS, N_MEAS>::zeros();
        for i in 0..N_MEAS {
            rk[(i, i)] = self.r_diag[i];
        }
        self.p = ikh * self.p * ikh.transpose() + k * rk * k.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
        self.clamp_load();

        // Consistency: the NIS average, and the load's fade while it is off.
        let period = if dt > 0.0 { dt } else { MAX_PREDICT_STEP };
        let alpha = (period / NIS_WINDOW).min(1.0);
        self.nis_avg += alpha * (self.nis - self.nis_avg);
        if self.nis_avg > self.config.nis_gate {
            let grow = (2.0 * period / LOAD_FADE_TAU).exp();
            for (k, i) in [sidx::M2, sidx::H].into_iter().enumerate() {
                let v = self.p[(i, i)];
                if v < self.load_var0[k] {
                    self.scale_state(i, (grow.min(self.load_var0[k] / v)).sqrt());
                }
            }
        }
        // Fading memory of the chassis states while the innovations
        // disagree with the covariance (module docs).
        if self.config.fade_rate > 0.0 && self.nis_avg > self.config.nis_gate {
            let excess = self.nis_avg / self.config.nis_gate - 1.0;
            let f = (1.0 + self.config.fade_rate * period * excess).sqrt();
            for i in FADED_STATES {
                self.scale_state(i, f);
            }
        }
        let ch = self.chassis_for(&self.x);
        self.row(&ch, m.delta_wheel, demand, &dr)
    }

    /// The row of the posterior (R̂ at the posterior, its σ from the prior's ∇R).
    fn row(
        &mut self,
        ch: &Chassis,
        delta: f64,
        demand: AxleForceDemand,
        dr: &SVector<f64, N_EST>,
    ) -> EstimateRow {
        let x = &self.x;
        let e = ch.evaluate(&Self::chassis_of(x), delta, demand, None);
        let sd = |i: usize| self.p[(i, i)].max(0.0).sqrt();
        let var_r = (dr.transpose() * self.p * dr)[(0, 0)];
        self.last_row = EstimateRow {
            t: self.t.unwrap_or(0.0),
            est_v: x[sidx::V],
            est_beta: x[sidx::BETA],
            est_r: x[sidx::R],
            est_phi: x[sidx::PHI],
            est_phi_dot: x[sidx::PHI_DOT],
            est_roll_gyro_offset: x[sidx::B_P],
            est_yaw_gyro_offset: x[sidx::B_R],
            est_accel_offset: x[sidx::B_AY],
            est_m2: x[sidx::M2],
            est_h: x[sidx::H],
            est_rollover_coefficient: e.rollover_coefficient,
            sigma_v: sd(sidx::V),
            sigma_beta: sd(sidx::BETA),
            sigma_r: sd(sidx::R),
            sigma_phi: sd(sidx::PHI),
            sigma_phi_dot: sd(sidx::PHI_DOT),
            sigma_roll_gyro_offset: sd(sidx::B_P),
            sigma_yaw_gyro_offset: sd(sidx::B_R),
            sigma_accel_offset: sd(sidx::B_AY),
            sigma_m2: sd(sidx::M2),
            sigma_h: sd(sidx::H),
            sigma_rollover_coefficient: var_r.max(0.0).sqrt(),
            nis: self.nis,
            nis_average: self.nis_avg,
        };
        self.last_row
    }

    /// The estimate carried forward (mean only, the last road-wheel angle
    /// held) from its time to `t` \[s]: what the ECU knows at `t` with the
    /// CAN delay bridged by the model. Before the first measurement: the
    /// prior at rest.
    pub fn estimate_at(&self, t: f64, demand: AxleForceDemand) -> StateEstimate {
        let mut x = self.x;
        if let Some(t0) = self.t {
            let span = t - t0;
            if span > 0.0 {
                let n = (span / MAX_PREDICT_STEP - 1e-9).ceil().max(1.0);
                let h = span / n;
                let ch = self.chassis_for(&x);
                for _ in 0..n as usize {
                    let (f0, _) = Self::derivative(&ch, &x, self.delta, demand);
                    let mid = x + f0 * (0.5 * h);
                    let (fm, _) = Self::derivative(&ch, &mid, self.delta, demand);
                    x += fm * h;
                }
            }
        }
        StateEstimate {
            t,
            chassis: Self::chassis_of(&x),
            load: self.load(),
        }
    }
}

/// The ECU's model of its steer-by-wire actuator: the actuator equations
/// (`vehicle::actuator`) driven by the commands the ECU itself sends, one
/// RK4 step per physics step, with ξ1 pulled toward the encoder's reading
/// at each measurement (gain [`ECU_ACTUATOR_GAIN`], against the model's
/// value at the reading's sample time, as corrected since).
#[derive(Clone, Debug)]
pub struct EcuActuator {
    actuator: Actuator,
    xi: [f64; 3],
    /// (time, ξ1) of the model over the last CAN delay, oldest first.
    history: std::collections::VecDeque<(f64, f64)>,
}

/// Share of the encoder's innovation that corrects the ECU's actuator model per sample.
pub const ECU_ACTUATOR_GAIN: f64 = 0.2;

impl EcuActuator {
    /// The model of `actuator`, at rest.
    pub fn new(actuator: Actuator) -> Self {
        Self {
            actuator,
            xi: [0.0; 3],
            history: std::collections::VecDeque::new(),
        }
    }

    /// The actuator state \[ξ1, ξ2, ξ3] the ECU believes.
    pub fn state(&self) -> [f64; 3] {
        self.xi
    }

    /// One step of `dt` \[s] from time `t` with the command `delta` \[rad] held.
    pub fn step(&mut self, t: f64, dt: f64, delta: f64) {
        self.history.push_back((t, self.xi[0]));
        if self.history.len() > 4096 {
            self.history.pop_front();
        }
        let a = &self.actuator;
        let add =
            |x: [f64; 3], k: [f64; 3], s: f64| [x[0] + s * k[0], x[1] + s * k[1], x[2] + s * k[2]];
        let k1 = a.derivative(self.xi, delta);
        let k2 = a.derivative(add(self.xi, k1, 0.5 * dt), delta);
        let k3 = a.derivative(add(self.xi, k2, 0.5 * dt), delta);
        let k4 = a.derivative(add(self.xi, k3, dt), delta);
        for i in 0..3 {
            self.xi[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        a.project(&mut self.xi);
    }

    /// The encoder read `measured` \[rad] at `t_sample` \[s].
    pub fn correct(&mut self, t_sample: f64, measured: f64) {
        while let Some(&(t, _)) = self.history.front() {
            if t < t_sample - 1e-9 {
                self.history.pop_front();
            } else {
                break;
            }
        }
        let xi_then = self.history.front().map_or(self.xi[0], |&(_, x)| x);
        let correction = ECU_ACTUATOR_GAIN * (measured - xi_then);
        self.xi[0] += correction;
        // The values still to be compared move with it: a reading is
        // compared with the model as corrected since (no over-correction
        // while the readings of the delay are on the bus).
        for (_, x) in self.history.iter_mut() {
            *x += correction;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::payload::loaded;
    use crate::vehicle::{LoadPreset, Preset};

    #[test]
    fn load_params_follow_the_payload_rule() {
        let v = Preset::TruckHighCg.params();
        let body = Body::of(&v).unwrap();
        for preset in [LoadPreset::Half, LoadPreset::Laden, LoadPreset::TopHeavy] {
            let exact = loaded(&v, preset.payload(&v)).unwrap();
            let p = load_params(&v, &body, exact.m2, exact.h);
            assert!((p.j_x - exact.j_x).abs() <= 1e-9 * exact.j_x, "{preset:?}");
            assert!((p.j_z - exact.j_z).abs() <= 1e-9 * exact.j_z, "{preset:?}");
        }
        // The empty truck: m_p floored, h at the body's: J_x the body's.
        let p = load_params(&v, &body, body.mass, body.h);
        assert!((p.j_x - body.j).abs() < 1e-9 * body.j);
    }

    #[test]
    fn the_prior_spans_the_stated_shares() {
        let v = Preset::Truck.params();
        let [(m, sm), (h, sh)] = LoadPrior::default().moments(&v);
        assert!(((m - 2.0 * sm) / v.m2 - 0.4).abs() < 1e-12);
        assert!(((m + 2.0 * sm) / v.m2 - 1.4).abs() < 1e-12);
        assert!(((h - 2.0 * sh) / v.h - 0.7).abs() < 1e-12);
        assert!(((h + 2.0 * sh) / v.h - 1.4).abs() < 1e-12);
    }
}
