//! Fixed scenes for tests, benchmarks and examples (no physics needed).

use rollsim_core::sim::{SceneInfo, VehicleDims};
use rollsim_core::world::{Course, PathPoint, Pylon, Road};

/// The paper's course with the h = 1.8 m truck: 2 lanes × 3.75 m, 600 m; pylon groups at x = 300, 360, 420 blocking the
/// right, left, right lane with 3 cones across it.
pub fn paper_scene() -> SceneInfo {
    let road = Road {
        length: 600.0,
        lanes: 2,
        lane_width: 3.75,
    };
    let mut pylons = Vec::new();
    for (k, x) in [300.0, 360.0, 420.0].into_iter().enumerate() {
        let centre = road.lane_center(k as u32 % 2);
        for dy in [-1.25, 0.0, 1.25] {
            pylons.push(Pylon {
                x,
                y: centre + dy,
                radius: 0.2,
                height: 0.75,
            });
        }
    }
    let path = vec![
        PathPoint {
            x: 0.0,
            y: road.lane_center(0),
        },
        PathPoint {
            x: 250.0,
            y: road.lane_center(0),
        },
        PathPoint {
            x: 300.0,
            y: road.lane_center(1),
        },
        PathPoint {
            x: 360.0,
            y: road.lane_center(0),
        },
        PathPoint {
            x: 420.0,
            y: road.lane_center(1),
        },
    ];
    SceneInfo {
        name: "screenshot course".into(),
        course: Course { road, pylons, path },
        vehicle: VehicleDims {
            track: 2.0,
            l_f: 1.95,
            l_r: 1.54,
            h_roll: 0.6,
            h_load: 1.8,
            width: 2.5,
            length: 8.0,
            wheel_radius: 0.5,
            steering_ratio: 20.0,
        },
    }
}
