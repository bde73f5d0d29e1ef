//! Contact geometry of the truck with the world, as pure functions: the
//! body footprint against a pylon's base, the tyres against the road edges.
//!
//! The truck is seen from above in its pose (CG position x, y and heading ψ);
//! body coordinates are x forward from the CG, y to the left.

use super::{Pylon, Road};

/// Where the truck stands on the road: CG position and heading (its sine
/// and cosine computed once for all contact tests of a step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// CG x along the road \[m].
    pub x: f64,
    /// CG y across the road \[m].
    pub y: f64,
    /// sin ψ of the heading ψ.
    pub sin_psi: f64,
    /// cos ψ of the heading ψ.
    pub cos_psi: f64,
}

impl Pose {
    /// The pose with the CG at (`x`, `y`) \[m] and heading `psi` \[rad].
    #[inline]
    pub fn new(x: f64, y: f64, psi: f64) -> Self {
        let (sin_psi, cos_psi) = psi.sin_cos();
        Self {
            x,
            y,
            sin_psi,
            cos_psi,
        }
    }
}

/// The truck's outline for contact: a rectangle about the CG and the
/// outer tyre faces beside both axles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// CG to the front bumper \[m].
    pub front: f64,
    /// CG to the rear end \[m].
    pub rear: f64,
    /// Half the body width \[m] (also the tyres' outer faces).
    pub half_width: f64,
    /// CG to the front axle l_f \[m].
    pub l_f: f64,
    /// CG to the rear axle l_r \[m].
    pub l_r: f64,
    /// Pylons farther than this along x from the CG are not tested \[m].
    pub reach: f64,
}

impl Footprint {
    /// The footprint of a body of `length` and `width` whose axles are
    /// `l_f` ahead of and `l_r` behind the CG \[m]: the overhang beyond the
    /// wheelbase is split equally between front and rear.
    pub fn new(l_f: f64, l_r: f64, width: f64, length: f64) -> Self {
        let overhang = 0.5 * (length - (l_f + l_r)).max(0.0);
        Self {
            front: l_f + overhang,
            rear: l_r + overhang,
            half_width: 0.5 * width,
            l_f,
            l_r,
            reach: length + 2.0,
        }
    }

    /// Whether the footprint at `pose` touches the base circle of `pylon`
    /// (the closest point of the rectangle within the cone's radius).
    #[inline]
    pub fn touches(&self, pose: Pose, pylon: &Pylon) -> bool {
        if (pylon.x - pose.x).abs() > self.reach {
            return false;
        }
        let (s, c) = (pose.sin_psi, pose.cos_psi);
        let (dx, dy) = (pylon.x - pose.x, pylon.y - pose.y);
        let lx = c * dx + s * dy;
        let ly = -s * dx + c * dy;
        let qx = lx.clamp(-self.rear, self.front);
        let qy = ly.clamp(-self.half_width, self.half_width);
        (lx - qx).powi(2) + (ly - qy).powi(2) <= pylon.radius * pylon.radius
    }

    /// Whether the outer face of a tyre (±half width beside the front or
    /// rear axle) at `pose` is beyond an edge of `road`.
    #[inline]
    pub fn off_road(&self, pose: Pose, road: &Road) -> bool {
        let (s, c) = (pose.sin_psi, pose.cos_psi);
        let hw = self.half_width;
        let wheels = [
            (self.l_f, hw),
            (self.l_f, -hw),
            (-self.l_r, hw),
            (-self.l_r, -hw),
        ];
        wheels.iter().any(|&(lx, ly)| {
            let y = pose.y + s * lx + c * ly;
            y > road.left_edge() || y < road.right_edge()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cone(x: f64, y: f64) -> Pylon {
        Pylon {
            x,
            y,
            radius: 0.15,
            height: 0.75,
        }
    }

    /// An 8 m × 2.5 m body, axles 1.95 m ahead and 1.54 m behind the CG:
    /// 2.255 m overhang each end, so the body spans x ∈ [−3.795, 4.205].
    #[test]
    fn footprint_touches_cones_at_its_outline_only() {
        let fp = Footprint::new(1.95, 1.54, 2.5, 8.0);
        assert!((fp.front - 4.205).abs() < 1e-12 && (fp.rear - 3.795).abs() < 1e-12);
        let pose = Pose::new(100.0, 0.0, 0.0);
        // Beside the body: 1.25 m half width + 0.15 m radius.
        assert!(fp.touches(pose, &cone(100.0, 1.39)));
        assert!(!fp.touches(pose, &cone(100.0, 1.41)));
        // Ahead of the front bumper, and behind the rear.
        assert!(fp.touches(pose, &cone(104.35, 0.0)));
        assert!(!fp.touches(pose, &cone(104.36, 0.0)));
        assert!(!fp.touches(pose, &cone(100.0 - 3.95, 0.0)));
        // Turned by 90° (heading +y): x is across the body, y along it.
        let turned = Pose::new(100.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!(fp.touches(turned, &cone(101.39, 0.0)));
        assert!(!fp.touches(turned, &cone(101.41, 0.0)));
        assert!(fp.touches(turned, &cone(100.0, 4.3)));
        assert!(!fp.touches(pose, &cone(100.0, 4.3)));
    }

    #[test]
    fn off_road_when_a_tyre_face_crosses_an_edge() {
        let fp = Footprint::new(1.95, 1.54, 2.5, 8.0);
        let road = Road {
            length: 600.0,
            lanes: 2,
            lane_width: 3.75,
        };
        let at = |y: f64, psi: f64| Pose::new(50.0, y, psi);
        assert!(!fp.off_road(at(0.0, 0.0), &road));
        // Left edge at 3.75 m: the left faces at y + 1.25.
        assert!(!fp.off_road(at(2.49, 0.0), &road));
        assert!(fp.off_road(at(2.51, 0.0), &road));
        assert!(fp.off_road(at(-2.51, 0.0), &road));
        // Yawed, the front axle swings out first.
        assert!(fp.off_road(at(2.3, 0.2), &road));
        assert!(!fp.off_road(at(2.3, 0.0), &road));
    }
}
