use super::{Driver, DriverCommand, Observation};
use crate::world::{reference_y, PathPoint};

/// Parameters of the preview path-following driver.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathFollowerParams {
    /// Preview time: the aim point lies `preview_time · v` ahead \[s].
    pub preview_time: f64,
    /// Minimum preview distance \[m].
    pub min_preview: f64,
    /// Human neuromuscular lag (first-order time constant) \[s].
    pub lag: f64,
    /// Steering-wheel rate limit of the human \[deg/s].
    pub max_rate_deg_s: f64,
    /// Steering-wheel angle limit \[deg].
    pub max_angle_deg: f64,
}

impl Default for PathFollowerParams {
    fn default() -> Self {
        Self {
            preview_time: 0.9,
            min_preview: 8.0,
            lag: 0.15,
            max_rate_deg_s: 600.0,
            max_angle_deg: 540.0,
        }
    }
}

/// Vehicle geometry the driver "knows" from experience (no model access).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriverVehicleKnowledge {
    /// Wheelbase \[m].
    pub wheelbase: f64,
    /// Understeer coefficient K in r = v ξ1 / (l + K v²) \[s²].
    pub understeer_k: f64,
    /// Steering ratio i_s.
    pub steering_ratio: f64,
}

/// A preview (pure-pursuit) driver that follows a reference path y(x) with a
/// human-like first-order lag and steering-rate limit.
///
/// Aim point at distance L = max(v T_p, L_min) on the path; curvature to reach
/// it κ = 2 e_y / d²; steady-state inverse δ = κ (l + K v²) (model.md §6);
/// steering-wheel target i_s δ, then lag and rate limit.
#[derive(Clone, Debug)]
pub struct PathFollower {
    params: PathFollowerParams,
    vehicle: DriverVehicleKnowledge,
    path: Vec<PathPoint>,
    steering: f64,
}

impl PathFollower {
    /// A driver following `path` (waypoints sorted by x).
    pub fn new(
        params: PathFollowerParams,
        vehicle: DriverVehicleKnowledge,
        path: Vec<PathPoint>,
    ) -> Self {
        Self {
            params,
            vehicle,
            path,
            steering: 0.0,
        }
    }
}

impl Driver for PathFollower {
    fn command(&mut self, obs: &Observation, dt: f64) -> DriverCommand {
        let p = &self.params;
        let l_aim = (p.preview_time * obs.v).max(p.min_preview);
        let x_aim = obs.x + l_aim;
        let y_aim = reference_y(&self.path, x_aim);
        let (s, c) = obs.psi.sin_cos();
        let (dx, dy) = (x_aim - obs.x, y_aim - obs.y);
        // Aim point in vehicle axes.
        let xv = c * dx + s * dy;
        let yv = -s * dx + c * dy;
        let d2 = (xv * xv + yv * yv).max(1e-6);
        let kappa = 2.0 * yv / d2;
        let k = &self.vehicle;
        let delta = kappa * (k.wheelbase + k.understeer_k * obs.v * obs.v);
        let max_angle = p.max_angle_deg.to_radians();
        let target = (k.steering_ratio * delta).clamp(-max_angle, max_angle);
        let lag = p.lag.max(dt);
        let rate = ((target - self.steering) / lag).clamp(
            -p.max_rate_deg_s.to_radians(),
            p.max_rate_deg_s.to_radians(),
        );
        self.steering += rate * dt;
        DriverCommand::steer(self.steering)
    }
}
