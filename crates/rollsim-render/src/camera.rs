//! Cameras: a driver's-eye view that rolls with the cab, a chase view, and
//! the compare view's two-truck camera ([`Camera::pair`]).
//!
//! A [`Camera`] is plain data (eye, viewing direction, up, field of view), so
//! a caller can blend two of them ([`Camera::lerp`]) or build its own.

use glam::{Mat4, Vec3};
use rollsim_core::sim::{SceneInfo, Snapshot};

use crate::pose::{TruckLayout, VehiclePose};

/// Which of the built-in cameras to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CameraKind {
    /// The driver's eye in the cab: rolls with the body (φ) and with the tip
    /// angle, so the horizon tilts as in the paper's simulator.
    #[default]
    Driver,
    /// Behind and above the truck, following its heading, not its roll.
    Chase,
}

impl std::str::FromStr for CameraKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "driver" => Ok(CameraKind::Driver),
            "chase" => Ok(CameraKind::Chase),
            other => Err(format!("unknown camera `{other}` (use driver or chase)")),
        }
    }
}

/// Downward pitch of the driver's view \[rad].
pub const DRIVER_PITCH: f32 = 0.05;
/// Vertical field of view of the driver's view \[rad] (50°).
pub const DRIVER_FOV_Y: f32 = 50.0 * std::f32::consts::PI / 180.0;
/// Distance of the chase camera behind the CG \[m].
pub const CHASE_DISTANCE: f32 = 16.0;
/// Offset of the chase camera to the left of the truck's axis \[m].
pub const CHASE_SIDE: f32 = 4.5;
/// Height of the chase camera above the road \[m].
pub const CHASE_HEIGHT: f32 = 5.5;
/// Vertical field of view of the chase view \[rad] (45°).
pub const CHASE_FOV_Y: f32 = 45.0 * std::f32::consts::PI / 180.0;

/// The compare view's camera: both trucks in the frame ([`Camera::pair`],
/// the default) or one of the built-in cameras on the solid truck.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CompareCamera {
    /// Both trucks and the road between them, framed as they diverge.
    #[default]
    Both,
    /// A built-in camera on the solid truck.
    On(CameraKind),
}

impl CompareCamera {
    /// Its name in file names and messages (`both`, `driver`, `chase`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Both => "both",
            Self::On(CameraKind::Driver) => "driver",
            Self::On(CameraKind::Chase) => "chase",
        }
    }

    /// The next one (the compare window's C key): both → driver → chase → both.
    pub fn next(self) -> Self {
        match self {
            Self::Both => Self::On(CameraKind::Driver),
            Self::On(CameraKind::Driver) => Self::On(CameraKind::Chase),
            Self::On(CameraKind::Chase) => Self::Both,
        }
    }

    /// The camera for `solid` (drawn opaque) and `other` (the ghost) in a
    /// frame of `aspect` = width / height.
    pub fn camera(
        self,
        scene: &SceneInfo,
        solid: &Snapshot,
        other: &Snapshot,
        aspect: f32,
    ) -> Camera {
        match self {
            Self::Both => Camera::pair(scene, solid, other, aspect),
            Self::On(kind) => Camera::for_kind(kind, scene, solid),
        }
    }
}

/// Fraction of the frame's half-width and half-height the two-truck camera
/// keeps both trucks within (the rest is margin).
pub const PAIR_FILL: f32 = 0.85;

/// A perspective camera in world coordinates (x forward along the road, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position \[m].
    pub eye: Vec3,
    /// Viewing direction (unit).
    pub forward: Vec3,
    /// Up direction (unit, perpendicular to `forward`).
    pub up: Vec3,
    /// Vertical field of view \[rad].
    pub fov_y: f32,
    /// Near clip distance \[m].
    pub near: f32,
    /// Far clip distance \[m].
    pub far: f32,
    /// Whether to draw the own truck (off for the driver's view from inside the cab).
    pub show_vehicle: bool,
}

impl Camera {
    /// The built-in camera `kind` for this snapshot.
    pub fn for_kind(kind: CameraKind, scene: &SceneInfo, s: &Snapshot) -> Self {
        match kind {
            CameraKind::Driver => Self::driver(scene, s),
            CameraKind::Chase => Self::chase(scene, s),
        }
    }

    /// The driver's eye, fixed to the cab: it rolls by φ about the roll axis
    /// and tips with the vehicle, so the horizon tilts by φ + θ.
    pub fn driver(scene: &SceneInfo, s: &Snapshot) -> Self {
        let layout = TruckLayout::new(&scene.vehicle);
        let pose = VehiclePose::new(&layout, s);
        let (sp, cp) = DRIVER_PITCH.sin_cos();
        // Pitched down about the body's y axis.
        let fwd_body = Vec3::new(cp, 0.0, -sp);
        let up_body = Vec3::new(sp, 0.0, cp);
        Camera {
            eye: pose.body.transform_point3(layout.eye),
            forward: pose.body.transform_vector3(fwd_body).normalize(),
            up: pose.body.transform_vector3(up_body).normalize(),
            fov_y: DRIVER_FOV_Y,
            near: 0.1,
            far: 5000.0,
            show_vehicle: false,
        }
    }

    /// Behind, above and a little to the left of the truck along its heading
    /// ψ (a three-quarter view that shows the left side, the cab and the roll),
    /// looking at the truck; the world's up stays up.
    pub fn chase(_scene: &SceneInfo, s: &Snapshot) -> Self {
        let (sy, cy) = (s.psi as f32).sin_cos();
        let heading = Vec3::new(cy, sy, 0.0);
        let left = Vec3::new(-sy, cy, 0.0);
        let cg = Vec3::new(s.x as f32, s.y as f32, 0.0);
        let eye = cg - heading * CHASE_DISTANCE + left * CHASE_SIDE + Vec3::Z * CHASE_HEIGHT;
        let target = cg + heading * 2.0 + Vec3::Z * 1.2;
        Self::looking_at(eye, target, CHASE_FOV_Y)
    }

    /// Both trucks `a` and `b` and the road between them in a frame of
    /// `aspect`: the chase camera's direction (behind, above and left of
    /// `a`'s heading) aimed at the midpoint of the two, as close as the chase
    /// camera while they are together and farther back, just enough to keep
    /// every corner of both trucks (body height included, so a truck on its
    /// side too) within [`PAIR_FILL`] of the frame as they diverge. A
    /// continuous function of the two states: the view follows them without
    /// jumps.
    pub fn pair(scene: &SceneInfo, a: &Snapshot, b: &Snapshot, aspect: f32) -> Self {
        let points = pair_points(scene, a, b);
        let (sy, cy) = (a.psi as f32).sin_cos();
        let heading = Vec3::new(cy, sy, 0.0);
        let left = Vec3::new(-sy, cy, 0.0);
        let back = (-heading * CHASE_DISTANCE + left * CHASE_SIDE + Vec3::Z * (CHASE_HEIGHT - 1.2))
            .normalize();
        let centre = Vec3::new(0.5 * (a.x + b.x) as f32, 0.5 * (a.y + b.y) as f32, 1.2);
        let at = |d: f32| Self::looking_at(centre + back * d, centre, CHASE_FOV_Y);
        let fits = |d: f32| {
            let vp = at(d).view_proj(aspect);
            points.iter().all(|p| {
                let c = vp * p.extend(1.0);
                c.w > 0.5 && (c.x / c.w).abs() <= PAIR_FILL && (c.y / c.w).abs() <= PAIR_FILL
            })
        };
        // Farther back only shrinks the picture: bisect for the nearest fit.
        let near =
            (CHASE_DISTANCE.powi(2) + CHASE_SIDE.powi(2) + (CHASE_HEIGHT - 1.2).powi(2)).sqrt();
        if fits(near) {
            return at(near);
        }
        let mut hi = near * 2.0;
        while !fits(hi) && hi < 4000.0 {
            hi *= 2.0;
        }
        let mut lo = near;
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if fits(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        at(hi)
    }

    /// A camera at `eye` looking at `target` with z up.
    pub fn looking_at(eye: Vec3, target: Vec3, fov_y: f32) -> Self {
        let forward = (target - eye).normalize();
        let right = forward.cross(Vec3::Z).normalize();
        let up = right.cross(forward).normalize();
        Camera {
            eye,
            forward,
            up,
            fov_y,
            near: 0.2,
            far: 5000.0,
            show_vehicle: true,
        }
    }

    /// World → view transform (right-handed, looking down −z in view space).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_to_mat4(self.eye, self.forward, self.up)
    }

    /// View → clip transform for `aspect` = width / height (wgpu's NDC:
    /// depth 0..1, y up).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(
            self.fov_y,
            aspect.max(1e-3),
            self.near,
            self.far,
        )
    }

    /// World → clip.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Blend towards `other` by `t` (0..1): positions and field of view
    /// linearly, directions normalised (a cheap slerp for nearby views).
    pub fn lerp(&self, other: &Camera, t: f32) -> Camera {
        let forward = self
            .forward
            .lerp(other.forward, t)
            .normalize_or(other.forward);
        let up_raw = self.up.lerp(other.up, t);
        let right = forward
            .cross(up_raw)
            .normalize_or(forward.any_orthonormal_vector());
        Camera {
            eye: self.eye.lerp(other.eye, t),
            forward,
            up: right.cross(forward).normalize(),
            fov_y: self.fov_y + (other.fov_y - self.fov_y) * t,
            near: self.near.min(other.near),
            far: self.far.max(other.far),
            show_vehicle: if t < 0.5 {
                self.show_vehicle
            } else {
                other.show_vehicle
            },
        }
    }

    /// Screen-space angle of the horizon \[rad], counter-clockwise positive
    /// (NDC, y up), computed by projecting two directions on the horizon.
    pub fn horizon_angle(&self, aspect: f32) -> f32 {
        let vp = self.view_proj(aspect);
        let flat = Vec3::new(self.forward.x, self.forward.y, 0.0).normalize();
        let side = Vec3::Z.cross(flat);
        let project = |d: Vec3| {
            let c = vp * d.extend(0.0);
            glam::Vec2::new(c.x / c.w * aspect, c.y / c.w)
        };
        let a = project(flat - side * 0.2);
        let b = project(flat + side * 0.2);
        // `side` points left, so a is right of b on screen.
        let d = b - a;
        (-d.y).atan2(-d.x)
    }
}

/// The corners of both trucks' bounding boxes: the body's length and width
/// on the road, up to the roof; widened to the roof height on both sides so
/// that a truck lying on its side stays inside too.
pub fn pair_points(scene: &SceneInfo, a: &Snapshot, b: &Snapshot) -> Vec<Vec3> {
    let layout = TruckLayout::new(&scene.vehicle);
    let half = layout.half_width.max(layout.box_top.max(layout.cab_top));
    let top = layout.box_top.max(layout.cab_top);
    let mut out = Vec::with_capacity(16);
    for s in [a, b] {
        let (sy, cy) = (s.psi as f32).sin_cos();
        let heading = Vec3::new(cy, sy, 0.0);
        let left = Vec3::new(-sy, cy, 0.0);
        let cg = Vec3::new(s.x as f32, s.y as f32, 0.0);
        for x in [layout.front, layout.rear] {
            for y in [-half, half] {
                for z in [0.0, top] {
                    out.push(cg + heading * x + left * y + Vec3::Z * z);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::tests::dims;
    use rollsim_core::world::{Course, Road};

    fn scene() -> SceneInfo {
        SceneInfo {
            name: "t".into(),
            course: Course {
                road: Road {
                    length: 600.0,
                    lanes: 2,
                    lane_width: 3.75,
                },
                pylons: vec![],
                path: vec![],
            },
            vehicle: dims(),
        }
    }

    fn ndc(cam: &Camera, p: Vec3) -> Vec3 {
        let c = cam.view_proj(16.0 / 9.0) * p.extend(1.0);
        c.truncate() / c.w
    }

    #[test]
    fn driver_horizon_is_level_at_rest() {
        let cam = Camera::driver(&scene(), &Snapshot::default());
        assert!(cam.horizon_angle(16.0 / 9.0).abs() < 1e-4);
        assert!(!cam.show_vehicle);
        // Looks along +x from the cab, above the road.
        assert!(cam.forward.x > 0.99);
        assert!(cam.eye.z > 2.0);
    }

    #[test]
    fn driver_horizon_tilts_by_roll_plus_tip() {
        let aspect = 16.0 / 9.0;
        for (phi, tip) in [(0.05, 0.0), (-0.08, 0.0), (0.06, 0.1), (0.0, -0.2)] {
            let s = Snapshot {
                phi,
                tip_angle: tip,
                ..Default::default()
            };
            let cam = Camera::driver(&scene(), &s);
            let expected = (phi + tip) as f32;
            let got = cam.horizon_angle(aspect);
            // The pitch (3°) makes the roll act about a slightly different axis.
            assert!(
                (got - expected).abs() < 0.02 * expected.abs() + 1e-4,
                "phi {phi} tip {tip}: horizon {got} expected {expected}"
            );
        }
    }

    #[test]
    fn chase_camera_looks_at_the_truck() {
        let s = Snapshot {
            x: 250.0,
            y: -1.8,
            psi: 0.1,
            phi: 0.1,
            ..Default::default()
        };
        let cam = Camera::chase(&scene(), &s);
        assert!(cam.show_vehicle);
        // The truck's CG projects near the screen centre, in front of the camera.
        let p = ndc(&cam, Vec3::new(250.0, -1.8, 1.5));
        assert!(p.x.abs() < 0.2 && p.y.abs() < 0.2, "{p}");
        assert!(p.z > 0.0 && p.z < 1.0);
        // Behind the truck along its heading, above it; no roll.
        let to_truck = Vec3::new(250.0, -1.8, 0.0) - cam.eye;
        assert!(to_truck.dot(Vec3::new(0.1f32.cos(), 0.1f32.sin(), 0.0)) > 15.0);
        assert!(cam.eye.z > 5.0);
        assert!(cam.horizon_angle(16.0 / 9.0).abs() < 1e-4);
    }

    #[test]
    fn lerp_endpoints() {
        let a = Camera::driver(&scene(), &Snapshot::default());
        let b = Camera::chase(&scene(), &Snapshot::default());
        let m0 = a.lerp(&b, 0.0);
        let m1 = a.lerp(&b, 1.0);
        assert!((m0.eye - a.eye).length() < 1e-5 && (m0.forward - a.forward).length() < 1e-5);
        assert!((m1.eye - b.eye).length() < 1e-5 && (m1.up - b.up).length() < 1e-5);
    }

    #[test]
    fn camera_kind_parses() {
        assert_eq!("driver".parse::<CameraKind>(), Ok(CameraKind::Driver));
        assert_eq!("Chase".parse::<CameraKind>(), Ok(CameraKind::Chase));
        assert!("top".parse::<CameraKind>().is_err());
    }

    #[test]
    fn the_pair_camera_keeps_both_trucks_in_the_frame_as_they_diverge() {
        let sc = scene();
        let a = Snapshot {
            x: 300.0,
            y: -1.8,
            psi: 0.02,
            ..Snapshot::default()
        };
        let aspect = 16.0 / 9.0;
        // Together: the chase camera's distance.
        let together = Camera::pair(&sc, &a, &a, aspect);
        let chase = Camera::chase(&sc, &a);
        let d = |c: &Camera| (c.eye - Vec3::new(a.x as f32, a.y as f32, 1.2)).length();
        assert!(
            (d(&together) - d(&chase)).abs() < 1.0,
            "{} vs {}",
            d(&together),
            d(&chase)
        );
        let mut last: Option<Camera> = None;
        for k in 0..=400 {
            // The ghost drifts off to the right and falls behind, then rolls.
            let t = k as f64 * 0.05;
            let b = Snapshot {
                x: 300.0 - 2.0 * t,
                y: -1.8 - 3.0 * t,
                psi: -0.3 * (t / 20.0),
                tip_angle: (t / 10.0).min(1.6),
                ..Snapshot::default()
            };
            let cam = Camera::pair(&sc, &a, &b, aspect);
            for p in pair_points(&sc, &a, &b) {
                let n = ndc(&cam, p);
                assert!(
                    n.x.abs() <= 1.0 && n.y.abs() <= 1.0 && n.z > 0.0,
                    "t = {t}: {p} at {n}"
                );
            }
            // No jumps: 50 ms of drift moves the eye by centimetres to a metre or so.
            if let Some(prev) = last {
                assert!(
                    (cam.eye - prev.eye).length() < 2.0,
                    "t = {t}: the view jumped"
                );
            }
            last = Some(cam);
        }
    }

    #[test]
    fn the_compare_camera_cycles_and_names() {
        let mut c = CompareCamera::default();
        let mut names = Vec::new();
        for _ in 0..3 {
            names.push(c.name());
            c = c.next();
        }
        assert_eq!(names, ["both", "driver", "chase"]);
        assert_eq!(c, CompareCamera::Both);
    }
}
