//! The small types through which the simulation talks to everything above it
//! (renderer, HUD, force feedback, plots): a per-step [`Snapshot`] of the state
//! and a static [`SceneInfo`] describing the course and the vehicle's size.
//!
//! Conventions (ISO 8855): x forward, y left, z up; SI units; angles in radians.
//! φ > 0 means the load body is rolled to the right (left side up), which is
//! what a left turn (a_y > 0) produces. R > 0 loads the right wheels.

use crate::world::Course;

/// Which authority currently steers the front wheels.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum SteeringMode {
    /// The driver's command reaches the actuator unchanged.
    #[default]
    Driver,
    /// The rollover avoidance controller overrides the driver.
    Override,
}

impl SteeringMode {
    /// 0 for `Driver`, 1 for `Override` (the telemetry's `mode` column).
    pub fn as_index(self) -> u8 {
        match self {
            SteeringMode::Driver => 0,
            SteeringMode::Override => 1,
        }
    }
}

pub use crate::vehicle::ContactPhase;

/// The state of one simulation instant, as everything outside the core sees it.
///
/// Plain `Copy` data: a render thread, a force-feedback thread or a replay can
/// hold one without touching the physics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Snapshot {
    /// Simulation time \[s].
    pub t: f64,
    /// Position of the CG on the road, forward \[m].
    pub x: f64,
    /// Position of the CG on the road, left \[m] (0 = road centre line).
    pub y: f64,
    /// Heading \[rad], 0 = along the road, positive turning left.
    pub psi: f64,
    /// Speed over ground \[m/s].
    pub v: f64,
    /// Side-slip angle \[rad].
    pub beta: f64,
    /// Yaw rate \[rad/s].
    pub r: f64,
    /// Roll angle of the load body relative to the chassis \[rad] (φ > 0: rolled right).
    pub phi: f64,
    /// Roll rate \[rad/s].
    pub phi_dot: f64,
    /// Lateral acceleration of the chassis \[m/s²] (positive in a left turn).
    pub a_y: f64,
    /// Longitudinal acceleration \[m/s²].
    pub a_x: f64,
    /// Rollover coefficient R = (F_zR − F_zL)/(F_zR + F_zL) (paper eq. 3), clamped to \[−1, 1].
    pub rollover_coefficient: f64,
    /// Tilt of the whole vehicle about its outer wheels \[rad], signed like φ
    /// (positive = tipping to the right about the right wheels); 0 on four wheels.
    pub tip_angle: f64,
    /// Contact phase.
    pub phase: ContactPhase,
    /// Driver's steering-wheel angle \[rad] (positive = left).
    pub steering_wheel_driver: f64,
    /// Steering-wheel angle equivalent of the command sent to the actuator \[rad]
    /// (equal to the driver's unless the RAC overrides).
    pub steering_wheel_command: f64,
    /// Driver's road-wheel angle command δ^drv = steering-wheel angle / i_s \[rad].
    pub delta_drv: f64,
    /// Road-wheel angle command δ sent to the actuator \[rad].
    pub delta_cmd: f64,
    /// Actual front road-wheel angle ξ1 = δ^w \[rad].
    pub delta_wheel: f64,
    /// Throttle 0..1 actually applied (driver or cruise control).
    pub throttle: f64,
    /// Brake 0..1 actually applied.
    pub brake: f64,
    /// Who steers.
    pub mode: SteeringMode,
    /// Whether a rollover avoidance controller is active at all.
    pub controller_active: bool,
    /// Boundary-layer width ε of the active controller (override when |R| ≥ 1 − ε);
    /// `None` without a controller.
    pub epsilon: Option<f64>,
    /// Number of pylons hit so far.
    pub pylons_hit: u32,
    /// Bit i set when pylon i (in [`Course::pylons`] order, first 64) has been hit.
    pub pylon_hit_mask: u64,
    /// At least one wheel has lifted during this run.
    pub wheel_lift: bool,
    /// The run ended in a rollover.
    pub rolled_over: bool,
    /// The vehicle left the road surface at some time.
    pub left_road: bool,
    /// The run reached its end condition.
    pub finished: bool,
}

/// Overall dimensions of the vehicle for drawing \[m].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VehicleDims {
    /// Track width T.
    pub track: f64,
    /// CG to front axle l_f.
    pub l_f: f64,
    /// CG to rear axle l_r.
    pub l_r: f64,
    /// Roll-joint height above the road h_R.
    pub h_roll: f64,
    /// Height of the load mass CG above the roll joint h.
    pub h_load: f64,
    /// Overall body width (for drawing and pylon contact).
    pub width: f64,
    /// Overall length.
    pub length: f64,
    /// Tyre radius.
    pub wheel_radius: f64,
    /// Steering ratio i_s (steering-wheel angle / road-wheel angle).
    pub steering_ratio: f64,
}

/// Everything static a renderer needs: the course and the vehicle's size.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneInfo {
    /// Scenario name.
    pub name: String,
    /// Road and pylons.
    pub course: Course,
    /// Vehicle dimensions.
    pub vehicle: VehicleDims,
}
