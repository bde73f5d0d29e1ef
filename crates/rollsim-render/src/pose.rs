//! Where the truck's parts are: its drawing layout from [`VehicleDims`] and the
//! rigid transforms of chassis, body and wheels for one [`Snapshot`].
//!
//! Frames (ISO 8855, x forward, y left, z up):
//! - **chassis**: origin on the road below the CG, x along the heading ψ; it
//!   tilts by the tip angle θ about the outer wheels' contact line
//!   (y = −T/2 for θ > 0, tipping to the right; y = +T/2 for θ < 0).
//! - **body** (cab and load box): the chassis frame rolled by φ about the roll
//!   axis at height h_R (positive rotation about +x: φ > 0 lifts the left side).
//!
//! When the tilted truck would sink into the road (a truck lying on its side
//! after a rollover), the whole vehicle is lifted so its lowest body corner
//! rests on the ground.

use glam::{Affine3A, Vec3};
use rollsim_core::sim::{Snapshot, VehicleDims};

/// Drawing dimensions of the truck in the chassis/body frame \[m], derived from
/// [`VehicleDims`]. x is measured from the CG, z from the road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruckLayout {
    /// x of the front face of the cab.
    pub front: f32,
    /// x of the rear face of the load box.
    pub rear: f32,
    /// x of the back wall of the cab.
    pub cab_back: f32,
    /// x of the front wall of the load box.
    pub box_front: f32,
    /// Bottom of the cab.
    pub cab_bottom: f32,
    /// Roof of the cab.
    pub cab_top: f32,
    /// Floor of the load box.
    pub box_bottom: f32,
    /// Roof of the load box.
    pub box_top: f32,
    /// Half of the body width.
    pub half_width: f32,
    /// Half of the track width.
    pub half_track: f32,
    /// Front axle x (= l_f).
    pub front_axle: f32,
    /// Rear axle x (= −l_r).
    pub rear_axle: f32,
    /// Tyre radius.
    pub wheel_radius: f32,
    /// Tyre width.
    pub wheel_width: f32,
    /// Roll-joint height h_R.
    pub roll_height: f32,
    /// The driver's eye in the body frame.
    pub eye: Vec3,
}

impl TruckLayout {
    /// Layout for the given dimensions: a cab-over truck with a box body whose
    /// volume centre sits near the load CG height h_R + h.
    pub fn new(d: &VehicleDims) -> Self {
        let length = (d.length as f32).max(3.0);
        let half_width = (d.width as f32).max(1.0) * 0.5;
        let front_axle = d.l_f as f32;
        let rear_axle = -(d.l_r as f32);
        let wheel_radius = (d.wheel_radius as f32).max(0.2);
        let roll_height = d.h_roll as f32;
        let front_overhang = (0.15 * length).clamp(0.8, 1.6);
        let front = front_axle + front_overhang;
        let rear = front - length;
        let cab_len = (0.28 * length).clamp(1.6, 2.4);
        let cab_back = front - cab_len;
        let box_front = cab_back - 0.2;
        let cab_bottom = roll_height + 0.3;
        let box_bottom = (roll_height + 0.5).max(wheel_radius * 2.0 + 0.05);
        let load_cg = roll_height + d.h_load as f32;
        let box_top = (2.0 * load_cg - box_bottom).clamp(box_bottom + 1.2, 4.2);
        let cab_top = (cab_bottom + 2.1).min(box_top).max(cab_bottom + 1.2);
        let half_track = (d.track as f32) * 0.5;
        TruckLayout {
            front,
            rear,
            cab_back,
            box_front,
            cab_bottom,
            cab_top,
            box_bottom,
            box_top,
            half_width,
            half_track,
            front_axle,
            rear_axle,
            wheel_radius,
            wheel_width: 0.38,
            roll_height,
            eye: Vec3::new(front - 0.8, 0.5 * half_width, cab_top - 0.55),
        }
    }

    /// The eight corners of the cab and of the load box, in the body frame.
    pub fn body_corners(&self) -> [Vec3; 16] {
        let mut out = [Vec3::ZERO; 16];
        let boxes = [
            (self.cab_back, self.front, self.cab_bottom, self.cab_top),
            (self.rear, self.box_front, self.box_bottom, self.box_top),
        ];
        let mut k = 0;
        for (x0, x1, z0, z1) in boxes {
            for x in [x0, x1] {
                for y in [-self.half_width, self.half_width] {
                    for z in [z0, z1] {
                        out[k] = Vec3::new(x, y, z);
                        k += 1;
                    }
                }
            }
        }
        out
    }
}

/// Rigid transforms of the truck for one snapshot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehiclePose {
    /// Chassis frame → world.
    pub chassis: Affine3A,
    /// Body frame (cab and load box) → world.
    pub body: Affine3A,
    /// Front road-wheel angle ξ1 \[rad], positive = left.
    pub steer: f32,
    /// How far the vehicle was lifted to keep it above the road \[m].
    pub lift: f32,
}

impl VehiclePose {
    /// Pose of the truck laid out by `layout` in snapshot `s`.
    pub fn new(layout: &TruckLayout, s: &Snapshot) -> Self {
        let yaw = Affine3A::from_translation(Vec3::new(s.x as f32, s.y as f32, 0.0))
            * Affine3A::from_rotation_z(s.psi as f32);
        let tip = s.tip_angle as f32;
        let pivot_y = if tip >= 0.0 {
            -layout.half_track
        } else {
            layout.half_track
        };
        let tip_m = about_x_axis(Vec3::new(0.0, pivot_y, 0.0), tip);
        let roll_m = about_x_axis(Vec3::new(0.0, 0.0, layout.roll_height), s.phi as f32);
        let chassis = yaw * tip_m;
        let body = chassis * roll_m;
        let min_z = layout
            .body_corners()
            .iter()
            .map(|c| body.transform_point3(*c).z)
            .fold(f32::INFINITY, f32::min);
        let lift = (-min_z).max(0.0);
        let up = Affine3A::from_translation(Vec3::new(0.0, 0.0, lift));
        VehiclePose {
            chassis: up * chassis,
            body: up * body,
            steer: s.delta_wheel as f32,
            lift,
        }
    }

    /// The total tilt of the body about the forward axis, φ + θ \[rad].
    pub fn body_tilt(s: &Snapshot) -> f32 {
        (s.phi + s.tip_angle) as f32
    }
}

/// Rotation by `angle` about the line through `pivot` parallel to the x axis.
pub fn about_x_axis(pivot: Vec3, angle: f32) -> Affine3A {
    Affine3A::from_translation(pivot)
        * Affine3A::from_rotation_x(angle)
        * Affine3A::from_translation(-pivot)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The truck of the paper's fixture scene.
    pub(crate) fn dims() -> VehicleDims {
        crate::fixtures::paper_scene().vehicle
    }

    #[test]
    fn layout_is_consistent() {
        let l = TruckLayout::new(&dims());
        assert!((l.front - l.rear - 8.0).abs() < 1e-5);
        assert!(l.front > l.front_axle && l.rear < l.rear_axle);
        assert!(l.cab_back > l.box_front);
        assert!(l.box_top > l.box_bottom && l.cab_top <= l.box_top);
        // The box's volume centre is at the load CG height h_R + h.
        assert!((0.5 * (l.box_top + l.box_bottom) - 2.4).abs() < 1e-5);
        assert!(l.box_bottom > 2.0 * l.wheel_radius);
        assert!(l.eye.z > 2.0 && l.eye.z < l.cab_top);
    }

    #[test]
    fn positive_roll_lifts_the_left_side() {
        let l = TruckLayout::new(&dims());
        let s = Snapshot {
            phi: 0.1,
            ..Default::default()
        };
        let p = VehiclePose::new(&l, &s);
        let left = p
            .body
            .transform_point3(Vec3::new(0.0, l.half_width, l.box_top));
        let right = p
            .body
            .transform_point3(Vec3::new(0.0, -l.half_width, l.box_top));
        assert!(left.z > right.z);
        // Positive rotation about +x: a point on the left (y > 0) rises.
        let lp = p
            .body
            .transform_point3(Vec3::new(0.0, l.half_width, l.roll_height));
        assert!(lp.z > l.roll_height);
        // Up moves to the right (−y): the box top leans right.
        assert!(p.body.transform_vector3(Vec3::Z).y < 0.0);
        // The chassis does not roll.
        assert_eq!(p.chassis.transform_vector3(Vec3::Z), Vec3::Z);
        assert_eq!(p.lift, 0.0);
    }

    #[test]
    fn tipping_pivots_about_the_outer_wheels() {
        let l = TruckLayout::new(&dims());
        for (tip, outer_y) in [(0.3, -1.0), (-0.3, 1.0)] {
            let s = Snapshot {
                tip_angle: tip,
                ..Default::default()
            };
            let p = VehiclePose::new(&l, &s);
            // The outer contact line stays on the road.
            let c = p.chassis.transform_point3(Vec3::new(0.0, outer_y, 0.0));
            assert!(c.z.abs() < 1e-6 && (c.y - outer_y).abs() < 1e-6);
            // The inner wheels are in the air.
            let inner = p.chassis.transform_point3(Vec3::new(0.0, -outer_y, 0.0));
            assert!((inner.z - 2.0 * (tip as f32).abs().sin()).abs() < 1e-5);
        }
    }

    #[test]
    fn lying_truck_rests_on_the_road() {
        let l = TruckLayout::new(&dims());
        let s = Snapshot {
            tip_angle: 1.55,
            phi: 0.2,
            ..Default::default()
        };
        let p = VehiclePose::new(&l, &s);
        assert!(p.lift > 0.0);
        let min_z = l
            .body_corners()
            .iter()
            .map(|c| p.body.transform_point3(*c).z)
            .fold(f32::INFINITY, f32::min);
        assert!(min_z.abs() < 1e-4);
    }

    #[test]
    fn heading_and_position_place_the_truck() {
        let l = TruckLayout::new(&dims());
        let s = Snapshot {
            x: 100.0,
            y: 1.5,
            psi: std::f64::consts::FRAC_PI_2,
            ..Default::default()
        };
        let p = VehiclePose::new(&l, &s);
        let o = p.chassis.transform_point3(Vec3::ZERO);
        assert!((o - Vec3::new(100.0, 1.5, 0.0)).length() < 1e-4);
        let fwd = p.chassis.transform_vector3(Vec3::X);
        assert!((fwd - Vec3::Y).length() < 1e-6);
    }
}
