use serde::{Deserialize, Serialize};

/// A straight road of `lanes` lanes of equal width.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Road {
    /// Length of the road from x = 0 \[m].
    pub length: f64,
    /// Number of lanes (≥ 1).
    pub lanes: u32,
    /// Width of one lane \[m].
    pub lane_width: f64,
}

impl Road {
    /// Total paved width \[m].
    pub fn width(&self) -> f64 {
        self.lanes as f64 * self.lane_width
    }
    /// y of the right road edge \[m].
    pub fn right_edge(&self) -> f64 {
        -0.5 * self.width()
    }
    /// y of the left road edge \[m].
    pub fn left_edge(&self) -> f64 {
        0.5 * self.width()
    }
    /// y of the centre of lane `i` (0 = rightmost) \[m].
    pub fn lane_center(&self, i: u32) -> f64 {
        self.right_edge() + (i as f64 + 0.5) * self.lane_width
    }
    /// The lane (0 = rightmost) that holds lateral position `y` \[m]: lane
    /// k spans \[right edge + k·lane_width, right edge + (k+1)·lane_width)
    /// (a `y` on the line between two lanes is in the left one); a `y`
    /// beyond an edge gives the lane at that edge.
    pub fn lane_at(&self, y: f64) -> u32 {
        let k = ((y - self.right_edge()) / self.lane_width).floor();
        k.clamp(0.0, self.lanes.saturating_sub(1) as f64) as u32
    }
}

/// A traffic cone standing on the road.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pylon {
    /// Position along the road \[m].
    pub x: f64,
    /// Lateral position \[m].
    pub y: f64,
    /// Base radius \[m].
    pub radius: f64,
    /// Height \[m].
    pub height: f64,
}

/// A waypoint of the reference path: at `x` the driver wants to be at `y`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PathPoint {
    /// Along the road \[m].
    pub x: f64,
    /// Desired lateral position \[m].
    pub y: f64,
}

/// Road, pylons and the reference path through them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Course {
    /// The road.
    pub road: Road,
    /// Pylons, in the order their hits are reported.
    pub pylons: Vec<Pylon>,
    /// Reference path as waypoints sorted by x; between waypoints the path
    /// is a sinusoidal-curvature (cycloid) lane change, see [`reference_y`].
    pub path: Vec<PathPoint>,
}

impl Course {
    /// Desired lateral position of the reference path at `x` \[m].
    pub fn reference_y(&self, x: f64) -> f64 {
        reference_y(&self.path, x)
    }
}

/// The segment of `path` that contains `x`: (start, end, s ∈ \[0, 1]), or
/// `None` outside the waypoints (the path is constant there).
fn segment(path: &[PathPoint], x: f64) -> Option<(PathPoint, PathPoint, f64)> {
    if path.len() < 2 || x <= path[0].x {
        return None;
    }
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        if x <= b.x {
            let span = b.x - a.x;
            if span <= 0.0 {
                return None;
            }
            return Some((a, b, (x - a.x) / span));
        }
    }
    None
}

/// Lateral position \[m] of the reference path at `x`: constant outside the
/// waypoints; between two waypoints a ("cycloid") lane change
///
/// y(s) = y_a + (y_b − y_a) (s − sin(2π s)/(2π)),  s = (x − x_a)/(x_b − x_a),
///
/// whose curvature κ ≈ y'' = 2π Δy/L² · sin(2π s) is zero at both ends and
/// continuous (C², no steering-wheel step), with |κ| ≤ 2π |Δy|/L² and
/// |dκ/dx| ≤ 4π² |Δy|/L³ ([`lane_change_limits`]).
pub fn reference_y(path: &[PathPoint], x: f64) -> f64 {
    match segment(path, x) {
        Some((a, b, s)) => {
            let tau = std::f64::consts::TAU;
            a.y + (b.y - a.y) * (s - (tau * s).sin() / tau)
        }
        None => match path {
            [] => 0.0,
            [p, ..] if x <= p.x => p.y,
            _ => path[path.len() - 1].y,
        },
    }
}

/// Curvature \[1/m] of the reference path at `x` (small-slope form y'').
pub fn reference_curvature(path: &[PathPoint], x: f64) -> f64 {
    match segment(path, x) {
        Some((a, b, s)) => {
            let tau = std::f64::consts::TAU;
            let l = b.x - a.x;
            (b.y - a.y) * tau / (l * l) * (tau * s).sin()
        }
        None => 0.0,
    }
}

/// Peak curvature \[1/m] and peak curvature rate along the road \[1/m²] of a
/// cycloid lane change of lateral offset `dy` over `length` \[m]; at speed v
/// the path asks for a peak lateral acceleration v² κ_max and a peak
/// lateral jerk v³ (dκ/dx)_max.
pub fn lane_change_limits(dy: f64, length: f64) -> (f64, f64) {
    let tau = std::f64::consts::TAU;
    let l = length.max(1e-9);
    (tau * dy.abs() / (l * l), tau * tau * dy.abs() / (l * l * l))
}

/// The shortest cycloid lane change \[m] of offset `dy` at speed `v` \[m/s]
/// whose peak lateral acceleration v² κ_max is `a_max` \[m/s²] (its peak
/// lateral jerk is then 2π v a_max / L), and at least [`MIN_LANE_CHANGE`].
pub fn lane_change_length_for(dy: f64, v: f64, a_max: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    (tau * dy.abs() * v * v / a_max.max(1e-9))
        .sqrt()
        .max(MIN_LANE_CHANGE)
}

/// The shortest lane change [`lane_change_length_for`] returns \[m].
pub const MIN_LANE_CHANGE: f64 = 10.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_at_is_the_lane_whose_span_holds_y() {
        let road = Road {
            length: 100.0,
            lanes: 3,
            lane_width: 4.0,
        };
        // Edges at ±6 m: lane 0 is [-6, -2), lane 1 [-2, 2), lane 2 [2, 6).
        for i in 0..3 {
            assert_eq!(road.lane_at(road.lane_center(i)), i);
        }
        assert_eq!(road.lane_at(-6.0), 0);
        assert_eq!(road.lane_at(-2.0), 1);
        assert_eq!(road.lane_at(1.999), 1);
        assert_eq!(road.lane_at(5.999), 2);
        assert_eq!(road.lane_at(-100.0), 0);
        assert_eq!(road.lane_at(100.0), 2);
    }

    #[test]
    fn cycloid_lane_change_shape_and_limits() {
        let path = [
            PathPoint { x: 10.0, y: -1.875 },
            PathPoint { x: 70.0, y: 1.875 },
        ];
        assert_eq!(reference_y(&path, 0.0), -1.875);
        assert_eq!(reference_y(&path, 100.0), 1.875);
        assert!((reference_y(&path, 40.0)).abs() < 1e-12);
        // Curvature zero at both ends, peak 2π Δy / L² at the quarter point.
        let (k_max, dk_max) = lane_change_limits(3.75, 60.0);
        assert!(reference_curvature(&path, 10.0).abs() < 1e-12);
        assert!(reference_curvature(&path, 70.0).abs() < 1e-12);
        assert!((reference_curvature(&path, 25.0) - k_max).abs() < 1e-12);
        // y'' by finite differences matches the closed-form curvature.
        let h = 1e-3;
        for x in [15.0, 33.0, 52.0] {
            let fd = (reference_y(&path, x + h) - 2.0 * reference_y(&path, x)
                + reference_y(&path, x - h))
                / (h * h);
            assert!((fd - reference_curvature(&path, x)).abs() < 1e-5);
        }
        // The curvature rate bound: finite-difference slope of κ at the ends.
        let dk = (reference_curvature(&path, 10.0 + h) - reference_curvature(&path, 10.0)) / h;
        assert!((dk - dk_max).abs() / dk_max < 1e-3);
        // The length for a given peak lateral acceleration meets it exactly.
        let (v, a) = (22.0, 2.5);
        let (k, _) = lane_change_limits(3.75, lane_change_length_for(3.75, v, a));
        assert!((v * v * k - a).abs() < 1e-9);
        assert_eq!(lane_change_length_for(3.75, 0.0, a), MIN_LANE_CHANGE);
    }
}
