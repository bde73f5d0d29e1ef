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
    /// blends with a half-cosine (C¹, zero slope at each waypoint).
    pub path: Vec<PathPoint>,
}

impl Course {
    /// Desired lateral position of the reference path at `x` \[m].
    pub fn reference_y(&self, x: f64) -> f64 {
        reference_y(&self.path, x)
    }
}

/// Half-cosine blend through sorted waypoints (constant outside them).
pub fn reference_y(path: &[PathPoint], x: f64) -> f64 {
    match path {
        [] => 0.0,
        [p] => p.y,
        _ => {
            if x <= path[0].x {
                return path[0].y;
            }
            for w in path.windows(2) {
                let (a, b) = (w[0], w[1]);
                if x <= b.x {
                    let span = b.x - a.x;
                    if span <= 0.0 {
                        return b.y;
                    }
                    let s = (x - a.x) / span;
                    let blend = 0.5 - 0.5 * (std::f64::consts::PI * s).cos();
                    return a.y + (b.y - a.y) * blend;
                }
            }
            path[path.len() - 1].y
        }
    }
}
