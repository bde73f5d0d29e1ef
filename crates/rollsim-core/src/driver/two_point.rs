//! The scripted lane-following driver: Salvucci & Gray's two-point visual
//! control model of steering, with a neuromuscular lag and a steering-rate
//! limit.
//!
//! D. D. Salvucci, R. Gray, "A two-point visual control model of steering",
//! *Perception* 33(10), 1233–1248, 2004, doi:10.1068/p5343. The driver looks
//! at two points of the road ahead: a **near point** that keeps the vehicle
//! centred on its path and a **far point** that anticipates the path's
//! course. Only the visual directions θ_n, θ_f of these points (the angle
//! between the heading and the line of sight) enter the control law
//! (their eq. 3):
//!
//! ```text
//! dδ/dt = k_f dθ_f/dt + k_n dθ_n/dt + k_I θ_n
//! ```
//!
//! The far point's term steers into what is coming, the near point's rate
//! term damps, and its integral term removes a steady offset. Here the law
//! acts on the road-wheel angle δ (so the gains carry over between steering
//! ratios; Salvucci & Gray's gains are at a car's steering wheel), the points
//! lie on the course's reference path at distances measured from the CG
//! along the road, and the resulting steering-wheel angle i_s δ reaches the
//! wheel through a first-order neuromuscular lag and the driver's
//! steering-wheel rate limit (both beyond the original model, where steering
//! is instantaneous).
use super::{Driver, DriverCommand, Observation};
use crate::world::{reference_y, PathPoint};

/// Parameters of the two-point driver. Distances from the CG \[m], times \[s].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TwoPointParams {
    /// Distance of the near point ahead \[m] (Salvucci & Gray: a fixed
    /// distance close to the vehicle).
    pub near_distance: f64,
    /// Time headway of the far point: it lies `preview_time · v` ahead \[s].
    pub preview_time: f64,
    /// Smallest far-point distance (low speeds) \[m].
    pub min_preview: f64,
    /// k_f: road-wheel angle per far-point angle (rate term) \[rad/rad].
    pub k_far: f64,
    /// k_n: road-wheel angle per near-point angle (rate term) \[rad/rad].
    pub k_near: f64,
    /// k_I: road-wheel angle rate per near-point angle (integral term) \[1/s].
    pub k_integral: f64,
    /// Neuromuscular lag: first-order time constant between the intended
    /// and the actual steering-wheel angle \[s].
    pub lag: f64,
    /// Steering-wheel rate limit of the driver \[deg/s].
    pub max_rate_deg_s: f64,
    /// Steering-wheel angle limit \[deg].
    pub max_angle_deg: f64,
}

/// Named driver styles, from calm to aggressive (`driver.preset`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriverPreset {
    /// Long preview, soft gains, slow hands: cuts the lane changes short.
    Calm,
    /// A typical attentive driver.
    Normal,
    /// Short preview, high gains, quick hands: follows the path tightly,
    /// with the path's full lateral acceleration.
    Aggressive,
}

impl DriverPreset {
    /// Every preset with its scenario name.
    pub const ALL: [(&'static str, DriverPreset); 3] = [
        ("calm", DriverPreset::Calm),
        ("normal", DriverPreset::Normal),
        ("aggressive", DriverPreset::Aggressive),
    ];

    /// The preset called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|p| p.0 == name).map(|p| p.1)
    }

    /// The parameters of the preset.
    ///
    /// The far point's time headway spans 0.9 s (Salvucci & Gray's far
    /// region, see also Neumann & Deml 2011) to 1.5 s; lags span the
    /// 0.1–0.25 s of neuromuscular models. The near point lies 15 m ahead of
    /// the CG (about 12 m ahead of the truck's cab; Salvucci & Gray's car
    /// drivers: about 8 m). Gains and near distance were tuned on the trucks
    /// of docs/model.md §2 (a grid search over the pylon course at 70–92 km/h):
    /// a near point closer than about 12 m or k_n ≥ 0.3 with these lags
    /// excites the roll mode (0.62 Hz for h = 1.8 m) and the loop oscillates.
    pub fn params(self) -> TwoPointParams {
        match self {
            DriverPreset::Calm => TwoPointParams {
                near_distance: 15.0,
                preview_time: 1.5,
                min_preview: 15.0,
                k_far: 0.5,
                k_near: 0.2,
                k_integral: 0.05,
                lag: 0.25,
                max_rate_deg_s: 200.0,
                max_angle_deg: 540.0,
            },
            DriverPreset::Normal => TwoPointParams {
                near_distance: 15.0,
                preview_time: 1.3,
                min_preview: 15.0,
                k_far: 0.5,
                k_near: 0.2,
                k_integral: 0.05,
                lag: 0.2,
                max_rate_deg_s: 300.0,
                max_angle_deg: 540.0,
            },
            DriverPreset::Aggressive => TwoPointParams {
                near_distance: 15.0,
                preview_time: 0.9,
                min_preview: 10.0,
                k_far: 0.5,
                k_near: 0.2,
                k_integral: 0.05,
                lag: 0.1,
                max_rate_deg_s: 600.0,
                max_angle_deg: 540.0,
            },
        }
    }
}

impl Default for TwoPointParams {
    fn default() -> Self {
        DriverPreset::Normal.params()
    }
}

/// Salvucci & Gray's two-point driver following a reference path y(x).
#[derive(Clone, Debug)]
pub struct TwoPointDriver {
    params: TwoPointParams,
    steering_ratio: f64,
    path: Vec<PathPoint>,
    /// Visual angles (θ_n, θ_f) of the last step \[rad]; `None` before the first.
    last_angles: Option<(f64, f64)>,
    /// Intended road-wheel angle δ of the two-point law \[rad].
    intended: f64,
    /// Actual steering-wheel angle after lag and rate limit \[rad].
    steering: f64,
}

impl TwoPointDriver {
    /// A driver following `path` (waypoints sorted by x) with a vehicle of
    /// steering ratio `steering_ratio`.
    pub fn new(params: TwoPointParams, steering_ratio: f64, path: Vec<PathPoint>) -> Self {
        Self {
            params,
            steering_ratio,
            path,
            last_angles: None,
            intended: 0.0,
            steering: 0.0,
        }
    }

    /// Visual direction \[rad] of the path point `distance` ahead (along the
    /// road) relative to the heading: positive to the left.
    fn angle_to(&self, obs: &Observation, distance: f64) -> f64 {
        let x = obs.x + distance;
        let dy = reference_y(&self.path, x) - obs.y;
        let (s, c) = obs.psi.sin_cos();
        let (xv, yv) = (c * distance + s * dy, -s * distance + c * dy);
        yv.atan2(xv)
    }

    /// The near and far points' distances ahead at speed `v` \[m].
    pub fn distances(&self, v: f64) -> (f64, f64) {
        let p = &self.params;
        let far = (p.preview_time * v).max(p.min_preview).max(p.near_distance);
        (p.near_distance, far)
    }
}

impl Driver for TwoPointDriver {
    fn command(&mut self, obs: &Observation, dt: f64) -> DriverCommand {
        let p = &self.params;
        let (d_near, d_far) = self.distances(obs.v);
        let theta_n = self.angle_to(obs, d_near);
        let theta_f = self.angle_to(obs, d_far);
        let (last_n, last_f) = self.last_angles.unwrap_or((theta_n, theta_f));
        self.last_angles = Some((theta_n, theta_f));
        // Salvucci & Gray eq. (3), integrated over the step.
        let max_wheel = p.max_angle_deg.to_radians() / self.steering_ratio;
        self.intended = (self.intended
            + p.k_far * (theta_f - last_f)
            + p.k_near * (theta_n - last_n)
            + p.k_integral * theta_n * dt)
            .clamp(-max_wheel, max_wheel);
        // Neuromuscular lag and rate limit at the steering wheel.
        let target = self.steering_ratio * self.intended;
        let rate_max = p.max_rate_deg_s.to_radians();
        let rate = ((target - self.steering) / p.lag.max(dt)).clamp(-rate_max, rate_max);
        self.steering += rate * dt;
        DriverCommand::steer(self.steering)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(x: f64, y: f64, psi: f64) -> Observation {
        Observation {
            x,
            y,
            psi,
            v: 20.0,
            ..Observation::default()
        }
    }

    #[test]
    fn presets_by_name_and_in_order() {
        for (name, p) in DriverPreset::ALL {
            assert_eq!(DriverPreset::from_name(name), Some(p));
        }
        assert_eq!(DriverPreset::from_name("reckless"), None);
        let (c, a) = (
            DriverPreset::Calm.params(),
            DriverPreset::Aggressive.params(),
        );
        assert!(c.preview_time > a.preview_time && c.lag > a.lag);
        assert!(c.max_rate_deg_s < a.max_rate_deg_s);
    }

    #[test]
    fn steers_towards_the_path_and_not_on_it() {
        let path = vec![PathPoint { x: 0.0, y: 0.0 }];
        // On the path and aligned: nothing to do.
        let mut d = TwoPointDriver::new(TwoPointParams::default(), 20.0, path.clone());
        for k in 0..100 {
            let c = d.command(&obs(k as f64 * 0.02, 0.0, 0.0), 1e-3);
            assert_eq!(c.steering_wheel_angle, 0.0);
        }
        // Right of the path (y < 0): the integral term steers left, and
        // the steering-wheel rate limit holds.
        let mut d = TwoPointDriver::new(TwoPointParams::default(), 20.0, path);
        let mut last = 0.0;
        for _ in 0..200 {
            let c = d.command(&obs(0.0, -1.0, 0.0), 1e-3);
            assert!(c.steering_wheel_angle > last);
            assert!(c.steering_wheel_angle - last <= 400f64.to_radians() * 1e-3 + 1e-15);
            last = c.steering_wheel_angle;
        }
    }
}
