//! Course generators: the paper's alternating pylon course and ISO 3888.

use crate::world::{Course, PathPoint, Pylon, Road};

/// The paper's course (§5.2, Fig. 5): groups of cones across alternate lanes.
/// Returns the pylons and the reference path a driver follows to weave
/// through them: a lane change (a cycloid, see [`crate::world::reference_y`])
/// of `change_len` m completed `lead` m before each group that blocks the
/// current lane, starting no earlier than `lead` m after the previous group
/// (where the groups are closer than `change_len + 2 lead` the lane change is
/// shortened to fit).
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
            let after_previous = if k > 0 { gx - spacing + lead } else { 0.0 };
            let x_start = (x_done - change_len)
                .max(after_previous)
                .max(path.last().map(|p| p.x).unwrap_or(0.0));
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

/// One section of a lane-change course: gate positions (relative to the
/// entry x) and the gate width, in the entry lane or the side lane.
struct Section<'a> {
    gates: &'a [f64],
    width: f64,
    side: bool,
}

/// An entry lane / side lane / exit lane course: cones at every gate, and a
/// reference path that leaves each lane at its last gate and enters the next
/// at its first.
fn lane_change_course(
    x0: f64,
    y0: f64,
    y_side: f64,
    sections: [Section<'_>; 3],
    radius: f64,
    height: f64,
) -> (Vec<Pylon>, Vec<PathPoint>) {
    let mut p = Vec::new();
    let mut path = vec![PathPoint { x: 0.0, y: y0 }];
    for s in &sections {
        let y = if s.side { y_side } else { y0 };
        for &dx in s.gates {
            gate(&mut p, x0 + dx, y, s.width, radius, height);
        }
        let (first, last) = (s.gates[0], s.gates[s.gates.len() - 1]);
        path.push(PathPoint { x: x0 + first, y });
        path.push(PathPoint { x: x0 + last, y });
    }
    // The exit lane is held from its first gate on.
    path.pop();
    // The entry lane starts at x = 0, not at its first gate.
    path.remove(1);
    (p, path)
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
    let sections = [
        Section {
            gates: &[0.0, 7.5, 15.0],
            width: 1.1 * b + 0.25,
            side: false,
        },
        Section {
            gates: &[45.0, 57.5, 70.0],
            width: 1.2 * b + 0.25,
            side: true,
        },
        Section {
            gates: &[95.0, 102.5, 110.0, 125.0],
            width: 1.3 * b + 0.25,
            side: false,
        },
    ];
    lane_change_course(x0, y0, y0 + 3.5, sections, radius, height)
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
    let w1 = 1.1 * b + 0.25;
    let w3 = b + 1.0;
    let sections = [
        Section {
            gates: &[0.0, 6.0, 12.0],
            width: w1,
            side: false,
        },
        Section {
            gates: &[25.5, 31.0, 36.5],
            width: w3,
            side: true,
        },
        Section {
            gates: &[49.0, 55.0, 61.0],
            width: (1.3 * b + 0.25).max(3.0),
            side: false,
        },
    ];
    lane_change_course(
        x0,
        y0,
        y0 + 0.5 * w1 + 1.0 + 0.5 * w3,
        sections,
        radius,
        height,
    )
}

/// Assembles a [`Course`].
pub fn course(road: Road, pylons: Vec<Pylon>, path: Vec<PathPoint>) -> Course {
    Course { road, pylons, path }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso3888_2_gates_and_path() {
        let (b, y0) = (2.5, -1.875);
        let (p, path) = iso3888_2(100.0, y0, b, 0.15, 0.75);
        assert_eq!(p.len(), 18);
        let w1 = 1.1 * b + 0.25;
        let y_side = y0 + 0.5 * w1 + 1.0 + 0.5 * (b + 1.0);
        let xs: Vec<(f64, f64)> = path.iter().map(|q| (q.x, q.y)).collect();
        assert_eq!(
            xs,
            vec![
                (0.0, y0),
                (112.0, y0),
                (125.5, y_side),
                (136.5, y_side),
                (149.0, y0)
            ]
        );
        // Entry gate cones sit just outside the lane width.
        assert!((p[1].y - p[0].y - (w1 + 2.0 * 0.15)).abs() < 1e-12);
    }
}
