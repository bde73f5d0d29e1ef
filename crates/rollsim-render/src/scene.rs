//! What to draw, as plain data: the static world mesh of a course (ground,
//! shoulders, road, markings) and the per-frame instance lists (truck, pylons,
//! posts, trees, shadow). No GPU code here, so all of it is unit-tested.

use glam::{Affine3A, Mat4, Quat, Vec3};
use rollsim_core::sim::{SceneInfo, Snapshot};
use rollsim_core::world::{Course, Pylon};

use crate::mesh::Mesh;
use crate::palette::scene as col;
use crate::pose::{TruckLayout, VehiclePose};

/// How far the drawn road extends before x = 0 \[m].
pub const ROAD_BEFORE: f32 = 100.0;
/// How far the drawn road extends after the course's end \[m].
pub const ROAD_AFTER: f32 = 400.0;
/// Half size of the square ground plane \[m] (at 3 km the fog has
/// reached the horizon colour).
pub const GROUND_HALF: f32 = 3000.0;
/// Largest grass cell near the road \[m]: fog is computed per vertex, and
/// linear interpolation of 1 − exp(−(d/L)²) over 150 m errs by less than 0.5 %.
pub const GRASS_CELL: f32 = 150.0;
/// Beyond [`NEAR_BAND`] from the road the camera is at least that far away,
/// the fog's curvature is smaller, and cells may be this large \[m].
pub const FAR_GRASS_CELL: f32 = 450.0;
/// Width of the band beside the road with the finer grass cells \[m].
pub const NEAR_BAND: f32 = 450.0;
/// Largest cell along the road strips \[m].
pub const STRIP_CELL: f32 = 100.0;
/// Width of an edge line or lane divider \[m].
pub const LINE_WIDTH: f32 = 0.15;
/// Distance of the edge lines from the paved edge \[m].
pub const EDGE_LINE_INSET: f32 = 0.25;
/// Dash and gap of the lane dividers \[m] (German rural roads: 6 m / 12 m).
pub const DASH: (f32, f32) = (6.0, 12.0);
/// Width of the gravel shoulder beside the pavement \[m].
pub const SHOULDER: f32 = 1.2;
/// Spacing of the roadside reflector posts \[m].
pub const POST_SPACING: f32 = 50.0;

/// Per-instance data the shaders read (96 bytes): a rigid model matrix, a
/// non-uniform scale applied before it, and a colour tint.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Instance {
    /// Rigid model → world transform (column-major).
    pub model: [[f32; 4]; 4],
    /// Scale applied in model space before `model` (xyz; w unused).
    pub scale: [f32; 4],
    /// Linear RGBA multiplied with the vertex colour.
    pub tint: [f32; 4],
}

impl Instance {
    /// An instance from a rigid transform, a scale and a tint.
    pub fn new(model: Affine3A, scale: Vec3, tint: [f32; 4]) -> Self {
        Instance {
            model: Mat4::from(model).to_cols_array_2d(),
            scale: scale.extend(1.0).to_array(),
            tint,
        }
    }

    /// Translation part of the model matrix.
    pub fn position(&self) -> Vec3 {
        Vec3::new(self.model[3][0], self.model[3][1], self.model[3][2])
    }
}

/// The unit meshes instances refer to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeshKind {
    /// [`crate::mesh::unit_box`].
    Box,
    /// [`crate::mesh::wheel`].
    Wheel,
    /// The banded traffic cone.
    Pylon,
    /// A plain cone (trees), tinted.
    Cone,
    /// [`crate::mesh::unit_quad`], drawn as a translucent ground decal.
    Shadow,
    /// The sky dome around the camera, unlit.
    Sky,
}

/// Instances grouped by mesh, in draw order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawList {
    /// Boxes (truck parts, posts, cone bases, tree trunks).
    pub boxes: Vec<Instance>,
    /// Wheels.
    pub wheels: Vec<Instance>,
    /// Traffic cones.
    pub pylons: Vec<Instance>,
    /// Plain cones (tree crowns).
    pub cones: Vec<Instance>,
    /// Ground decals (the truck's shadow), multiplied onto the ground.
    pub shadows: Vec<Instance>,
    /// The sky dome (one instance, centred on the camera).
    pub sky: Vec<Instance>,
}

impl DrawList {
    /// Removes all instances, keeping the allocations.
    pub fn clear(&mut self) {
        self.boxes.clear();
        self.wheels.clear();
        self.pylons.clear();
        self.cones.clear();
        self.shadows.clear();
        self.sky.clear();
    }

    /// The instances of one mesh kind.
    pub fn of(&self, kind: MeshKind) -> &[Instance] {
        match kind {
            MeshKind::Box => &self.boxes,
            MeshKind::Wheel => &self.wheels,
            MeshKind::Pylon => &self.pylons,
            MeshKind::Cone => &self.cones,
            MeshKind::Shadow => &self.shadows,
            MeshKind::Sky => &self.sky,
        }
    }

    /// Appends all instances of `other`.
    pub fn extend(&mut self, other: &DrawList) {
        self.boxes.extend_from_slice(&other.boxes);
        self.wheels.extend_from_slice(&other.wheels);
        self.pylons.extend_from_slice(&other.pylons);
        self.cones.extend_from_slice(&other.cones);
        self.shadows.extend_from_slice(&other.shadows);
        self.sky.extend_from_slice(&other.sky);
    }

    /// Total number of instances.
    pub fn len(&self) -> usize {
        self.boxes.len()
            + self.wheels.len()
            + self.pylons.len()
            + self.cones.len()
            + self.shadows.len()
            + self.sky.len()
    }

    /// Whether there are no instances.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The x range of the drawn road for a course \[m].
pub fn road_x_range(course: &Course) -> (f32, f32) {
    (-ROAD_BEFORE, course.road.length as f32 + ROAD_AFTER)
}

/// The flat, static part of the world: grass around the road (four strips
/// that leave the road area free, so no pixel is shaded twice), the gravel
/// shoulders, the pavement, then the edge lines and lane dividers on top.
/// Drawn in this order without depth test against each other.
pub fn world_mesh(course: &Course) -> Mesh {
    let road = &course.road;
    let (x0, x1) = road_x_range(course);
    let (yr, yl) = (road.right_edge() as f32, road.left_edge() as f32);
    let (sr, sl) = (yr - SHOULDER, yl + SHOULDER);
    let mut m = Mesh::new();
    let cx = 0.5 * (x0 + x1);
    let (gx0, gx1) = (cx - GROUND_HALF, cx + GROUND_HALF);
    let grass = col::grass();
    let (g, s) = (GRASS_CELL, STRIP_CELL);
    let (nl, nr) = (sl + NEAR_BAND, sr - NEAR_BAND);
    m.push_ground_grid(gx0, gx1, sl, nl, 0.0, grass, g);
    m.push_ground_grid(gx0, gx1, nl, GROUND_HALF, 0.0, grass, FAR_GRASS_CELL);
    m.push_ground_grid(gx0, gx1, nr, sr, 0.0, grass, g);
    m.push_ground_grid(gx0, gx1, -GROUND_HALF, nr, 0.0, grass, FAR_GRASS_CELL);
    m.push_ground_grid(gx0, x0, sr, sl, 0.0, grass, g);
    m.push_ground_grid(x1, gx1, sr, sl, 0.0, grass, g);
    m.push_ground_grid(x0, x1, sr, yr, 0.0, col::shoulder(), s);
    m.push_ground_grid(x0, x1, yl, sl, 0.0, col::shoulder(), s);
    m.push_ground_grid(x0, x1, yr, yl, 0.0, col::asphalt(), s);
    let w = LINE_WIDTH;
    for y in [yr + EDGE_LINE_INSET, yl - EDGE_LINE_INSET] {
        m.push_ground_grid(x0, x1, y - 0.5 * w, y + 0.5 * w, 0.0, col::marking(), s);
    }
    let (dash, gap) = DASH;
    for lane in 1..road.lanes {
        let y = yr + lane as f32 * road.lane_width as f32;
        let mut x = x0;
        while x < x1 {
            m.push_ground_rect(
                x,
                (x + dash).min(x1),
                y - 0.5 * w,
                y + 0.5 * w,
                0.0,
                col::marking(),
            );
            x += dash + gap;
        }
    }
    m
}

/// Number of dashes of one lane divider for a course.
pub fn dash_count(course: &Course) -> usize {
    let (x0, x1) = road_x_range(course);
    ((x1 - x0) / (DASH.0 + DASH.1)).ceil() as usize
}

/// Small deterministic hash → 0..1 (for tree placement).
fn hash01(i: u32, salt: u32) -> f32 {
    let mut h = i.wrapping_mul(0x9E37_79B9) ^ salt.wrapping_mul(0x85EB_CA6B);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297A_2D39);
    h ^= h >> 15;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// Instances that never move for a course: reflector posts every
/// [`POST_SPACING`] m on both sides and rows of trees further out.
pub fn static_instances(course: &Course) -> DrawList {
    let mut out = DrawList::default();
    let road = &course.road;
    let (x0, x1) = road_x_range(course);
    let (yr, yl) = (road.right_edge() as f32, road.left_edge() as f32);
    let mut x = (x0 / POST_SPACING).ceil() * POST_SPACING;
    while x <= x1 {
        for y in [yr - SHOULDER - 0.3, yl + SHOULDER + 0.3] {
            let at = |z: f32| Affine3A::from_translation(Vec3::new(x, y, z));
            out.boxes.push(Instance::new(
                at(0.5),
                Vec3::new(0.12, 0.12, 1.0),
                col::post(),
            ));
            out.boxes.push(Instance::new(
                at(0.78),
                Vec3::new(0.13, 0.13, 0.2),
                col::post_band(),
            ));
        }
        x += POST_SPACING;
    }
    // Trees: one every ~22 m per side, 12..70 m from the road.
    let mut i = 0u32;
    let mut x = x0;
    while x <= x1 + 200.0 {
        for side in [-1.0f32, 1.0] {
            i += 1;
            let dist = 12.0 + 58.0 * hash01(i, 1).powi(2);
            let y = if side > 0.0 { yl + dist } else { yr - dist };
            let xx = x + 15.0 * hash01(i, 2);
            let h = 6.0 + 6.0 * hash01(i, 3);
            let r = 1.6 + 1.2 * hash01(i, 4);
            let shade = 0.75 + 0.35 * hash01(i, 5);
            let green = crate::palette::srgb(46, 110, 52);
            let tint = [green[0] * shade, green[1] * shade, green[2] * shade, 1.0];
            let base = Affine3A::from_translation(Vec3::new(xx, y, 0.0));
            out.boxes.push(Instance::new(
                base * Affine3A::from_translation(Vec3::Z * 0.75),
                Vec3::new(0.35, 0.35, 1.5),
                crate::palette::srgb(90, 62, 40),
            ));
            out.cones.push(Instance::new(
                base * Affine3A::from_translation(Vec3::Z * 1.2),
                Vec3::new(r, r, h),
                tint,
            ));
        }
        x += 22.0;
    }
    out
}

/// Transform of pylon `index` — standing, or knocked over (lying on its side,
/// pushed ahead and to one side) when `hit`.
pub fn pylon_transform(p: &Pylon, index: usize, hit: bool) -> Affine3A {
    let base = Vec3::new(p.x as f32, p.y as f32, 0.0);
    if !hit {
        return Affine3A::from_translation(base);
    }
    // Knocked forward and alternately left/right.
    let side: f32 = if index % 2 == 0 { 1.0 } else { -1.0 };
    let yaw = side * 0.6;
    let dir = Vec3::new(yaw.cos(), yaw.sin(), 0.0);
    let axis = Vec3::Z.cross(dir).normalize();
    let (r, h) = (p.radius as f32, p.height as f32);
    // Tilt until the slant side lies on the road, pivoting about the rim.
    let tilt = std::f32::consts::FRAC_PI_2 - (r / h.max(1e-3)).atan();
    let pivot = base + dir * (r + 1.2);
    Affine3A::from_translation(pivot)
        * Affine3A::from_quat(Quat::from_axis_angle(axis, tilt))
        * Affine3A::from_translation(-dir * r)
}

/// Adds the pylons of `course`; pylon i is knocked over when bit i of
/// `hit_mask` is set (pylons past the 64th always stand).
pub fn push_pylons(out: &mut DrawList, course: &Course, hit_mask: u64) {
    for (i, p) in course.pylons.iter().enumerate() {
        let hit = i < 64 && hit_mask & (1u64 << i) != 0;
        let t = pylon_transform(p, i, hit);
        let (r, h) = (p.radius as f32, p.height as f32);
        let plate = 0.04;
        out.boxes.push(Instance::new(
            t * Affine3A::from_translation(Vec3::Z * (0.5 * plate)),
            Vec3::new(2.3 * r, 2.3 * r, plate),
            crate::palette::srgb(40, 40, 40),
        ));
        out.pylons.push(Instance::new(
            t * Affine3A::from_translation(Vec3::Z * plate),
            Vec3::new(r, r, h - plate),
            col::white(),
        ));
    }
}

/// One part of the truck: a box in the chassis or the body frame.
fn part(frame: Affine3A, x0: f32, x1: f32, y0: f32, y1: f32, z0: f32, z1: f32) -> (Affine3A, Vec3) {
    let c = Vec3::new(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1));
    let size = Vec3::new((x1 - x0).abs(), (y1 - y0).abs(), (z1 - z0).abs());
    (frame * Affine3A::from_translation(c), size)
}

/// Adds the truck in `pose`: frame, bumper and wheels on the chassis; cab,
/// windows, load box, stripe and lights on the rolling body; and its shadow.
pub fn push_truck(out: &mut DrawList, l: &TruckLayout, pose: &VehiclePose) {
    let mut add = |(m, s): (Affine3A, Vec3), c: [f32; 4]| out.boxes.push(Instance::new(m, s, c));
    let (ch, bd) = (pose.chassis, pose.body);
    let hw = l.half_width;
    let rh = l.roll_height;
    // Chassis: frame rails and bumper.
    add(
        part(
            ch,
            l.rear + 0.3,
            l.front - 0.3,
            -0.5,
            0.5,
            rh - 0.2,
            rh + 0.25,
        ),
        col::frame(),
    );
    add(
        part(
            ch,
            l.front - 0.12,
            l.front + 0.06,
            -hw + 0.05,
            hw - 0.05,
            rh - 0.25,
            rh + 0.25,
        ),
        col::frame(),
    );
    for y in [-hw + 0.35, hw - 0.35] {
        add(
            part(
                ch,
                l.front + 0.05,
                l.front + 0.08,
                y - 0.2,
                y + 0.2,
                rh - 0.05,
                rh + 0.12,
            ),
            col::headlight(),
        );
    }
    // Body: cab with windscreen and side windows.
    add(
        part(bd, l.cab_back, l.front, -hw, hw, l.cab_bottom, l.cab_top),
        col::cab(),
    );
    let glass_z0 = l.cab_top - 1.05;
    add(
        part(
            bd,
            l.front - 0.02,
            l.front + 0.02,
            -hw + 0.15,
            hw - 0.15,
            glass_z0,
            l.cab_top - 0.15,
        ),
        col::glass(),
    );
    for y in [-hw, hw] {
        add(
            part(
                bd,
                l.front - 1.1,
                l.front - 0.2,
                y - 0.02,
                y + 0.02,
                glass_z0 + 0.1,
                l.cab_top - 0.2,
            ),
            col::glass(),
        );
    }
    // Body: load box, side stripes, rear door seam and tail lights.
    add(
        part(bd, l.rear, l.box_front, -hw, hw, l.box_bottom, l.box_top),
        col::load_box(),
    );
    let zs = l.box_bottom + 0.35 * (l.box_top - l.box_bottom);
    for y in [-hw, hw] {
        add(
            part(
                bd,
                l.rear + 0.3,
                l.box_front - 0.3,
                y - 0.015,
                y + 0.015,
                zs,
                zs + 0.35,
            ),
            col::stripe(),
        );
    }
    add(
        part(
            bd,
            l.rear - 0.015,
            l.rear + 0.015,
            -0.03,
            0.03,
            l.box_bottom + 0.1,
            l.box_top - 0.1,
        ),
        col::frame(),
    );
    for y in [-hw + 0.25, hw - 0.25] {
        add(
            part(
                bd,
                l.rear - 0.03,
                l.rear + 0.01,
                y - 0.15,
                y + 0.15,
                l.box_bottom + 0.1,
                l.box_bottom + 0.3,
            ),
            col::taillight(),
        );
    }
    // Wheels: the front pair steers by ξ1.
    let r = l.wheel_radius;
    for (x, steer) in [(l.front_axle, pose.steer), (l.rear_axle, 0.0)] {
        for y in [-l.half_track, l.half_track] {
            let m = ch
                * Affine3A::from_translation(Vec3::new(x, y, r))
                * Affine3A::from_rotation_z(steer);
            out.wheels.push(Instance::new(
                m,
                Vec3::new(r, l.wheel_width, r),
                col::white(),
            ));
        }
    }
    // Shadow: the body's footprint projected straight down.
    let centre = bd.transform_point3(Vec3::new(
        0.5 * (l.front + l.rear),
        0.0,
        0.5 * (l.box_bottom + l.box_top),
    ));
    let heading = ch.transform_vector3(Vec3::X);
    let yaw = heading.y.atan2(heading.x);
    let up = bd.transform_vector3(Vec3::Z);
    let tilt = up.z.clamp(-1.0, 1.0).acos();
    let height = l.box_top - l.box_bottom;
    let width = 2.0 * hw * tilt.cos().abs() + height * tilt.sin().abs() + 0.2;
    let m = Affine3A::from_translation(Vec3::new(centre.x, centre.y, 0.0))
        * Affine3A::from_rotation_z(yaw);
    out.shadows.push(Instance::new(
        m,
        Vec3::new(l.front - l.rear + 0.2, width, 1.0),
        SHADOW_FACTOR,
    ));
}

/// What the shadow decal multiplies the ground by (gamma-encoded).
pub const SHADOW_FACTOR: [f32; 4] = [0.68, 0.68, 0.70, 1.0];

/// The sky dome around `camera`, just inside its far plane.
pub fn sky_instance(camera: &crate::camera::Camera) -> Instance {
    let r = 0.9 * camera.far;
    Instance::new(
        Affine3A::from_translation(camera.eye),
        Vec3::splat(r),
        col::white(),
    )
}

/// The dynamic instances of a frame: pylons (with hits) and, if
/// `show_vehicle`, the truck and its shadow.
pub fn frame_instances(out: &mut DrawList, scene: &SceneInfo, s: &Snapshot, show_vehicle: bool) {
    push_pylons(out, &scene.course, s.pylon_hit_mask);
    if show_vehicle {
        let layout = TruckLayout::new(&scene.vehicle);
        let pose = VehiclePose::new(&layout, s);
        push_truck(out, &layout, &pose);
    }
}

/// Opacity of the compare view's translucent truck.
pub const GHOST_ALPHA: f32 = 0.42;
/// Tint of the translucent truck (a cool white, so it reads as "what if").
pub const GHOST_TINT: [f32; 3] = [0.80, 0.90, 1.0];

/// Adds the compare view's translucent truck in snapshot `s` to `ghost`
/// (boxes and wheels, tinted, with alpha [`GHOST_ALPHA`]) and its shadow to
/// `solid` (the shadow is a ground decal like the solid truck's).
pub fn push_ghost(ghost: &mut DrawList, solid: &mut DrawList, scene: &SceneInfo, s: &Snapshot) {
    let layout = TruckLayout::new(&scene.vehicle);
    let pose = VehiclePose::new(&layout, s);
    push_truck(ghost, &layout, &pose);
    for i in ghost.boxes.iter_mut().chain(ghost.wheels.iter_mut()) {
        for (c, t) in i.tint.iter_mut().zip(GHOST_TINT) {
            *c *= t;
        }
        i.tint[3] *= GHOST_ALPHA;
    }
    solid.shadows.append(&mut ghost.shadows);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rollsim_core::world::Road;

    pub(crate) fn course() -> Course {
        let road = Road {
            length: 600.0,
            lanes: 2,
            lane_width: 3.75,
        };
        let mut pylons = vec![];
        for (k, x) in [300.0, 360.0, 420.0].into_iter().enumerate() {
            let lane = k as u32 % 2;
            let c = road.lane_center(lane);
            for dy in [-1.2, 0.0, 1.2] {
                pylons.push(Pylon {
                    x,
                    y: c + dy,
                    radius: 0.2,
                    height: 0.75,
                });
            }
        }
        Course {
            road,
            pylons,
            path: vec![],
        }
    }

    /// Triangles of `m` with colour `c`, as (min x, max x, min y, max y, area).
    fn triangles_of(m: &Mesh, c: [f32; 4]) -> Vec<(f32, f32, f32, f32, f32)> {
        m.indices
            .chunks(3)
            .filter(|t| m.vertices[t[0] as usize].color == c)
            .map(|t| {
                let p: Vec<Vec3> = t
                    .iter()
                    .map(|i| Vec3::from(m.vertices[*i as usize].position))
                    .collect();
                let area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
                let fold = |f: fn(f32, f32) -> f32, init: f32, k: usize| {
                    p.iter().map(|v| v[k]).fold(init, f)
                };
                (
                    fold(f32::min, f32::MAX, 0),
                    fold(f32::max, f32::MIN, 0),
                    fold(f32::min, f32::MAX, 1),
                    fold(f32::max, f32::MIN, 1),
                    area,
                )
            })
            .collect()
    }

    #[test]
    fn road_spans_the_course_and_lanes() {
        let c = course();
        let m = world_mesh(&c);
        crate::mesh::tests::assert_well_formed(&m);
        assert!(m
            .vertices
            .iter()
            .all(|v| v.normal == [0.0, 0.0, 1.0] && v.position[2] == 0.0));
        let road = triangles_of(&m, col::asphalt());
        let xmin = road.iter().map(|t| t.0).fold(f32::MAX, f32::min);
        let xmax = road.iter().map(|t| t.1).fold(f32::MIN, f32::max);
        let ymin = road.iter().map(|t| t.2).fold(f32::MAX, f32::min);
        let ymax = road.iter().map(|t| t.3).fold(f32::MIN, f32::max);
        assert_eq!((xmin, xmax), (-ROAD_BEFORE, 600.0 + ROAD_AFTER));
        assert_eq!((ymin, ymax), (-3.75, 3.75));
        let area: f32 = road.iter().map(|t| t.4).sum();
        assert!((area - 7.5 * (600.0 + ROAD_BEFORE + ROAD_AFTER)).abs() < 1.0);
        // Grass and shoulders leave the pavement free (no pixel shaded twice).
        for colour in [col::grass(), col::shoulder()] {
            for t in triangles_of(&m, colour) {
                let inside_x = t.0 < 600.0 + ROAD_AFTER && t.1 > -ROAD_BEFORE;
                let inside_y = t.2 < 3.75 - 1e-3 && t.3 > -3.75 + 1e-3;
                assert!(
                    !(inside_x && inside_y),
                    "ground triangle over the road: {t:?}"
                );
            }
        }
        // The grass is cut into cells small enough for per-vertex fog.
        for t in triangles_of(&m, col::grass()) {
            let near = t.2.abs().min(t.3.abs()) < NEAR_BAND;
            let cell = if near { GRASS_CELL } else { FAR_GRASS_CELL } + 1e-2;
            assert!(t.1 - t.0 <= cell && t.3 - t.2 <= cell, "{t:?}");
        }
    }

    #[test]
    fn lane_divider_sits_between_the_lanes() {
        let c = course();
        let m = world_mesh(&c);
        let lines = triangles_of(&m, col::marking());
        let dashes: Vec<_> = lines
            .iter()
            .filter(|t| t.1 - t.0 <= DASH.0 + 1e-3)
            .collect();
        assert_eq!(dashes.len(), 2 * dash_count(&c));
        for t in dashes {
            assert!((t.2 + 0.5 * LINE_WIDTH).abs() < 1e-6 && (t.3 - 0.5 * LINE_WIDTH).abs() < 1e-6);
        }
    }

    #[test]
    fn knocked_pylons_lie_down_and_move() {
        let c = course();
        let mut d = DrawList::default();
        push_pylons(&mut d, &c, 0b10);
        assert_eq!(d.pylons.len(), 9);
        let up = |i: usize| Mat4::from_cols_array_2d(&d.pylons[i].model).transform_vector3(Vec3::Z);
        assert!(up(0).z > 0.999, "standing pylon is upright");
        assert!(up(1).z < 0.35, "knocked pylon lies down: {}", up(1));
        let p1 = &c.pylons[1];
        let moved = d.pylons[1].position() - Vec3::new(p1.x as f32, p1.y as f32, 0.0);
        assert!(moved.length() > 0.5);
        // Still on (not under) the road.
        assert!(d.pylons[1].position().z > -1e-3);
    }

    #[test]
    fn truck_instances_and_shadow() {
        let l = TruckLayout::new(&crate::pose::tests::dims());
        let s = Snapshot {
            x: 10.0,
            delta_wheel: 0.2,
            ..Default::default()
        };
        let pose = VehiclePose::new(&l, &s);
        let mut d = DrawList::default();
        push_truck(&mut d, &l, &pose);
        assert_eq!(d.wheels.len(), 4);
        assert_eq!(d.shadows.len(), 1);
        assert!(d.boxes.len() > 8);
        // Front wheels steer, rear wheels do not.
        let axis =
            |i: usize| Mat4::from_cols_array_2d(&d.wheels[i].model).transform_vector3(Vec3::Y);
        assert!((axis(0).x + 0.2f32.sin()).abs() < 1e-5);
        assert!(axis(2).x.abs() < 1e-6);
        // Shadow under the truck.
        let sh = d.shadows[0].position();
        assert!(sh.z == 0.0 && (sh.y).abs() < 1e-4);
    }

    #[test]
    fn ghost_truck_is_translucent_and_casts_a_shadow() {
        let scene = crate::fixtures::paper_scene();
        let s = Snapshot {
            x: 50.0,
            tip_angle: 0.4,
            ..Default::default()
        };
        let (mut ghost, mut solid) = (DrawList::default(), DrawList::default());
        push_ghost(&mut ghost, &mut solid, &scene, &s);
        assert_eq!(ghost.wheels.len(), 4);
        assert!(ghost.shadows.is_empty() && solid.shadows.len() == 1);
        assert!(ghost
            .boxes
            .iter()
            .chain(&ghost.wheels)
            .all(|i| i.tint[3] > 0.0 && i.tint[3] <= GHOST_ALPHA));
        // It tips where its snapshot says: the inner wheels are in the air.
        assert!(ghost.wheels.iter().any(|w| w.position().z > 1.0));
    }

    #[test]
    fn static_instances_are_deterministic_and_off_road() {
        let c = course();
        let a = static_instances(&c);
        assert_eq!(a, static_instances(&c));
        for t in &a.cones {
            assert!(t.position().y.abs() > 3.75 + SHOULDER + 5.0);
        }
    }
}
