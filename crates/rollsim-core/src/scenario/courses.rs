//! Course generators: the paper's alternating pylon course and ISO 3888.

use crate::world::{Course, PathPoint, Pylon, Road};

/// The paper's course (§5.2, Fig. 5): groups of cones across alternate lanes.
/// Returns the pylons and the reference path a driver follows to weave
/// through them (lane change of `change_len` m completed `lead` m before each group).
#[allow(clippy::too_many_arguments)]
pub fn alternating_course(
    road: &Road,
    start_lane: u32,
    first_x: f64,
    spacing: f64,
    groups: u32,
    cones_per_group: u32,
    first_blocked_lane: u32,
    radius: f64,
    height: f64,
    change_len: f64,
    lead: f64,
) -> (Vec<Pylon>, Vec<PathPoint>) {
    let mut pylons = Vec::new();
    let mut path = vec![PathPoint {
        x: 0.0,
        y: road.lane_center(start_lane),
    }];
    let mut lane = start_lane;
    let lanes = road.lanes.max(1);
    for k in 0..groups {
        let gx = first_x + k as f64 * spacing;
        let blocked = if k % 2 == 0 {
            first_blocked_lane % lanes
        } else {
            (first_blocked_lane + 1) % lanes
        };
        let right = road.lane_center(blocked) - 0.5 * road.lane_width;
        let n = cones_per_group.max(1);
        for j in 0..n {
            pylons.push(Pylon {
                x: gx,
                y: right + (j as f64 + 0.5) * road.lane_width / n as f64,
                radius,
                height,
            });
        }
        if lane == blocked && lanes > 1 {
            let free = if blocked == 0 { 1 } else { blocked - 1 };
            let x_done = gx - lead;
            let x_start = (x_done - change_len).max(path.last().map(|p| p.x).unwrap_or(0.0));
            path.push(PathPoint {
                x: x_start,
                y: road.lane_center(lane),
            });
            path.push(PathPoint {
                x: x_done,
                y: road.lane_center(free),
            });
            lane = free;
        }
    }
    // Back to the start lane after the last group.
    if lane != start_lane && groups > 0 {
        let last = first_x + (groups - 1) as f64 * spacing;
        path.push(PathPoint {
            x: last + lead,
            y: road.lane_center(lane),
        });
        path.push(PathPoint {
            x: last + lead + change_len,
            y: road.lane_center(start_lane),
        });
    }
    (pylons, path)
}

/// A gate: two cones at x, centred on y, `width` apart.
fn gate(out: &mut Vec<Pylon>, x: f64, y: f64, width: f64, radius: f64, height: f64) {
    for s in [-1.0, 1.0] {
        out.push(Pylon {
            x,
            y: y + s * (0.5 * width + radius),
            radius,
            height,
        });
    }
}

/// ISO 3888-1 double lane change starting at `x0` in a lane centred on `y0`
/// (sections 15 m entry, 30 m offset, 25 m side lane, 25 m offset, 15 + 15 m
/// exit; lateral offset 3.5 m; gate widths 1.1b + 0.25, 1.2b + 0.25, 1.3b + 0.25).
pub fn iso3888_1(
    x0: f64,
    y0: f64,
    b: f64,
    radius: f64,
    height: f64,
) -> (Vec<Pylon>, Vec<PathPoint>) {
    let mut p = Vec::new();
    let (w1, w2, w3) = (1.1 * b + 0.25, 1.2 * b + 0.25, 1.3 * b + 0.25);
    let y_side = y0 + 3.5;
    for dx in [0.0, 7.5, 15.0] {
        gate(&mut p, x0 + dx, y0, w1, radius, height);
    }
    for dx in [45.0, 57.5, 70.0] {
        gate(&mut p, x0 + dx, y_side, w2, radius, height);
    }
    for dx in [95.0, 102.5, 110.0, 125.0] {
        gate(&mut p, x0 + dx, y0, w3, radius, height);
    }
    let path = vec![
        PathPoint { x: 0.0, y: y0 },
        PathPoint {
            x: x0 + 15.0,
            y: y0,
        },
        PathPoint {
            x: x0 + 45.0,
            y: y_side,
        },
        PathPoint {
            x: x0 + 70.0,
            y: y_side,
        },
        PathPoint {
            x: x0 + 95.0,
            y: y0,
        },
    ];
    (p, path)
}

/// ISO 3888-2 obstacle avoidance (61 m: sections 12, 13.5, 11, 12.5, 12 m).
/// Lane widths 1.1b + 0.25 (entry), b + 1 (side lane), 1.3b + 0.25 (exit, ≥ 3 m);
/// side-lane offset so that its edge is 1 m beside the entry lane.
pub fn iso3888_2(
    x0: f64,
    y0: f64,
    b: f64,
    radius: f64,
    height: f64,
) -> (Vec<Pylon>, Vec<PathPoint>) {
    let mut p = Vec::new();
    let w1 = 1.1 * b + 0.25;
    let w3 = b + 1.0;
    let w5 = (1.3 * b + 0.25).max(3.0);
    let y_side = y0 + 0.5 * w1 + 1.0 + 0.5 * w3;
    for dx in [0.0, 6.0, 12.0] {
        gate(&mut p, x0 + dx, y0, w1, radius, height);
    }
    for dx in [25.5, 31.0, 36.5] {
        gate(&mut p, x0 + dx, y_side, w3, radius, height);
    }
    for dx in [49.0, 55.0, 61.0] {
        gate(&mut p, x0 + dx, y0, w5, radius, height);
    }
    let path = vec![
        PathPoint { x: 0.0, y: y0 },
        PathPoint {
            x: x0 + 12.0,
            y: y0,
        },
        PathPoint {
            x: x0 + 25.5,
            y: y_side,
        },
        PathPoint {
            x: x0 + 36.5,
            y: y_side,
        },
        PathPoint {
            x: x0 + 49.0,
            y: y0,
        },
    ];
    (p, path)
}

/// Assembles a [`Course`].
pub fn course(road: Road, pylons: Vec<Pylon>, path: Vec<PathPoint>) -> Course {
    Course { road, pylons, path }
}
