//! CPU-side triangle meshes: the vertex format and the primitive shapes the
//! scene is built from (box, wheel, cone, flat quad). Pure code, no GPU.
//!
//! Every primitive is counter-clockwise when seen from outside (front face)
//! and carries unit normals. Primitives are "unit" shapes that instances scale
//! non-uniformly; the shader transforms normals by the inverse scale.

use std::f32::consts::TAU;

/// One vertex as the shaders read it (40 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position in model space \[m].
    pub position: [f32; 3],
    /// Unit normal in model space.
    pub normal: [f32; 3],
    /// Linear RGBA colour, multiplied by the instance tint.
    pub color: [f32; 4],
}

/// An indexed triangle list.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle indices into `vertices`, three per triangle, counter-clockwise.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// An empty mesh.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Appends one vertex and returns its index.
    pub fn push_vertex(&mut self, position: [f32; 3], normal: [f32; 3], color: [f32; 4]) -> u32 {
        let i = self.vertices.len() as u32;
        self.vertices.push(Vertex {
            position,
            normal,
            color,
        });
        i
    }

    /// Appends a planar quad `a b c d` (counter-clockwise seen from the side
    /// `normal` points to) with a flat normal.
    pub fn push_quad(&mut self, corners: [[f32; 3]; 4], normal: [f32; 3], color: [f32; 4]) {
        let base = self.vertices.len() as u32;
        for c in corners {
            self.push_vertex(c, normal, color);
        }
        self.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }

    /// Appends a horizontal rectangle at height `z`, facing up (+z).
    pub fn push_ground_rect(
        &mut self,
        x0: f32,
        x1: f32,
        y0: f32,
        y1: f32,
        z: f32,
        color: [f32; 4],
    ) {
        let (xa, xb) = (x0.min(x1), x0.max(x1));
        let (ya, yb) = (y0.min(y1), y0.max(y1));
        self.push_quad(
            [[xa, ya, z], [xb, ya, z], [xb, yb, z], [xa, yb, z]],
            [0.0, 0.0, 1.0],
            color,
        );
    }

    /// Appends a horizontal rectangle at height `z` facing up, split into a
    /// grid of cells no larger than `cell` (so per-vertex fog interpolates
    /// well across it).
    #[allow(clippy::too_many_arguments)]
    pub fn push_ground_grid(
        &mut self,
        x0: f32,
        x1: f32,
        y0: f32,
        y1: f32,
        z: f32,
        color: [f32; 4],
        cell: f32,
    ) {
        let (xa, xb) = (x0.min(x1), x0.max(x1));
        let (ya, yb) = (y0.min(y1), y0.max(y1));
        let nx = (((xb - xa) / cell).ceil() as u32).max(1);
        let ny = (((yb - ya) / cell).ceil() as u32).max(1);
        let base = self.vertices.len() as u32;
        for j in 0..=ny {
            let y = ya + (yb - ya) * j as f32 / ny as f32;
            for i in 0..=nx {
                let x = xa + (xb - xa) * i as f32 / nx as f32;
                self.push_vertex([x, y, z], [0.0, 0.0, 1.0], color);
            }
        }
        let at = |i: u32, j: u32| base + j * (nx + 1) + i;
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                self.indices.extend_from_slice(&[a, b, c, a, c, d]);
            }
        }
    }

    /// Appends another mesh.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }
}

/// A cube of edge 1 centred on the origin, flat-shaded, white (24 vertices, 12 triangles).
pub fn unit_box() -> Mesh {
    let mut m = Mesh::new();
    let w = [1.0, 1.0, 1.0, 1.0];
    let h = 0.5;
    // +x, -x, +y, -y, +z, -z; corners counter-clockwise seen from outside.
    m.push_quad(
        [[h, -h, -h], [h, h, -h], [h, h, h], [h, -h, h]],
        [1.0, 0.0, 0.0],
        w,
    );
    m.push_quad(
        [[-h, h, -h], [-h, -h, -h], [-h, -h, h], [-h, h, h]],
        [-1.0, 0.0, 0.0],
        w,
    );
    m.push_quad(
        [[h, h, -h], [-h, h, -h], [-h, h, h], [h, h, h]],
        [0.0, 1.0, 0.0],
        w,
    );
    m.push_quad(
        [[-h, -h, -h], [h, -h, -h], [h, -h, h], [-h, -h, h]],
        [0.0, -1.0, 0.0],
        w,
    );
    m.push_quad(
        [[-h, -h, h], [h, -h, h], [h, h, h], [-h, h, h]],
        [0.0, 0.0, 1.0],
        w,
    );
    m.push_quad(
        [[-h, h, -h], [h, h, -h], [h, -h, -h], [-h, -h, -h]],
        [0.0, 0.0, -1.0],
        w,
    );
    m
}

/// A unit quad in the z = 0 plane, x and y in −0.5..0.5, facing up, white.
pub fn unit_quad() -> Mesh {
    let mut m = Mesh::new();
    m.push_ground_rect(-0.5, 0.5, -0.5, 0.5, 0.0, [1.0; 4]);
    m
}

/// A wheel: a cylinder of radius 1 and width 1 whose axis is the y axis
/// (y in −0.5..0.5), tread in `tyre`, the side faces with a `rim` hub of
/// radius `hub` (0..1). `segments` ≥ 3 around.
///
/// Vertex count: [`wheel_vertex_count`].
pub fn wheel(segments: u32, hub: f32, tyre: [f32; 4], rim: [f32; 4]) -> Mesh {
    let n = segments.max(3);
    let mut m = Mesh::new();
    // Tread: smooth radial normals.
    let base = m.vertices.len() as u32;
    for i in 0..=n {
        let a = TAU * i as f32 / n as f32;
        let (s, c) = a.sin_cos();
        // Circle in the x-z plane.
        let (x, z) = (c, s);
        m.push_vertex([x, -0.5, z], [x, 0.0, z], tyre);
        m.push_vertex([x, 0.5, z], [x, 0.0, z], tyre);
    }
    for i in 0..n {
        let a0 = base + 2 * i;
        let (b0, a1, b1) = (a0 + 1, a0 + 2, a0 + 3);
        // Angle grows from +x towards +z: seen from outside, (y=-.5 → y=+.5) x (angle) points out.
        m.indices.extend_from_slice(&[a0, b0, b1, a0, b1, a1]);
    }
    // Side faces: a tyre annulus and a rim disc on each side.
    for side in [-1.0f32, 1.0] {
        let y = 0.5 * side;
        let normal = [0.0, side, 0.0];
        let centre = m.push_vertex([0.0, y, 0.0], normal, rim);
        let ring0 = m.vertices.len() as u32;
        for i in 0..n {
            let (s, c) = (TAU * i as f32 / n as f32).sin_cos();
            m.push_vertex([hub * c, y, hub * s], normal, rim); // inner, rim colour
            m.push_vertex([hub * c, y, hub * s], normal, tyre); // inner, tyre colour
            m.push_vertex([c, y, s], normal, tyre); // outer
        }
        for i in 0..n {
            let j = (i + 1) % n;
            let (ri, rj) = (ring0 + 3 * i, ring0 + 3 * j);
            // Counter-clockwise seen from +y means clockwise in (x, z) when side = +1.
            let (ti, tj, oi, oj) = (ri + 1, rj + 1, ri + 2, rj + 2);
            if side > 0.0 {
                m.indices.extend_from_slice(&[centre, rj, ri]);
                m.indices.extend_from_slice(&[ti, tj, oj, ti, oj, oi]);
            } else {
                m.indices.extend_from_slice(&[centre, ri, rj]);
                m.indices.extend_from_slice(&[ti, oi, oj, ti, oj, tj]);
            }
        }
    }
    m
}

/// Number of vertices [`wheel`] produces for `segments` (≥ 3).
pub fn wheel_vertex_count(segments: u32) -> usize {
    let n = segments.max(3) as usize;
    2 * (n + 1) + 2 * (1 + 3 * n)
}

/// One colour band of a cone, from `z0` to `z1` (fractions of the height).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Lower edge, 0..1 of the height.
    pub z0: f32,
    /// Upper edge, 0..1 of the height.
    pub z1: f32,
    /// Colour of the band.
    pub color: [f32; 4],
}

/// A traffic cone of base radius 1 and height 1 (apex at z = 1) around the z
/// axis, built from `bands` (each a frustum with its own colour, bottom to top),
/// closed by a base disc in `base_color`. `segments` ≥ 3 around.
///
/// Vertex count: [`cone_vertex_count`].
pub fn cone(segments: u32, bands: &[Band], base_color: [f32; 4]) -> Mesh {
    let n = segments.max(3);
    let mut m = Mesh::new();
    // Unit cone: radius(z) = 1 - z; outward normal ∝ (cos a, sin a, 1).
    let k = 1.0 / 2.0f32.sqrt();
    for band in bands {
        let base = m.vertices.len() as u32;
        for i in 0..=n {
            let (s, c) = (TAU * i as f32 / n as f32).sin_cos();
            let normal = [c * k, s * k, k];
            for z in [band.z0, band.z1] {
                let r = 1.0 - z;
                m.push_vertex([r * c, r * s, z], normal, band.color);
            }
        }
        for i in 0..n {
            let a0 = base + 2 * i; // bottom at angle i
            let (t0, a1, t1) = (a0 + 1, a0 + 2, a0 + 3);
            if band.z1 >= 1.0 {
                // The top ring collapses to the apex: one triangle per segment.
                m.indices.extend_from_slice(&[a0, a1, t0]);
            } else {
                m.indices.extend_from_slice(&[a0, a1, t1, a0, t1, t0]);
            }
        }
    }
    // Base disc facing down.
    let centre = m.push_vertex([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], base_color);
    let ring = m.vertices.len() as u32;
    for i in 0..n {
        let (s, c) = (TAU * i as f32 / n as f32).sin_cos();
        m.push_vertex([c, s, 0.0], [0.0, 0.0, -1.0], base_color);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        m.indices.extend_from_slice(&[centre, ring + j, ring + i]);
    }
    m
}

/// Number of vertices [`cone`] produces for `segments` (≥ 3) and `bands` bands.
pub fn cone_vertex_count(segments: u32, bands: usize) -> usize {
    let n = segments.max(3) as usize;
    bands * 2 * (n + 1) + 1 + n
}

/// A sky dome of radius 1 around the origin: rings at the given elevations
/// \[rad] (ascending, the last one may be π/2 for the zenith), `segments`
/// around, each ring coloured by `colour(elevation)`. Normals point inward
/// (towards the viewer at the centre), triangles are counter-clockwise seen
/// from inside.
pub fn sky_dome(segments: u32, elevations: &[f32], colour: impl Fn(f32) -> [f32; 4]) -> Mesh {
    let n = segments.max(3);
    let mut m = Mesh::new();
    for &e in elevations {
        let (se, ce) = e.sin_cos();
        for i in 0..=n {
            let (sa, ca) = (TAU * i as f32 / n as f32).sin_cos();
            let p = [ce * ca, ce * sa, se];
            m.push_vertex(p, [-p[0], -p[1], -p[2]], colour(e));
        }
    }
    let row = n + 1;
    for r in 0..elevations.len().saturating_sub(1) as u32 {
        for i in 0..n {
            let (a, b) = (r * row + i, r * row + i + 1);
            let (c, d) = (a + row, b + row);
            // Seen from inside, azimuth runs clockwise: (a, c, b), (b, c, d).
            m.indices.extend_from_slice(&[a, c, b, b, c, d]);
        }
    }
    m
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use glam::Vec3;

    /// Asserts unit normals and counter-clockwise winding that agrees with them.
    pub(crate) fn assert_well_formed(m: &Mesh) {
        assert_eq!(m.indices.len() % 3, 0);
        for v in &m.vertices {
            let n = Vec3::from(v.normal);
            assert!((n.length() - 1.0).abs() < 1e-5, "normal {n} not unit");
        }
        for t in m.indices.chunks(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| &m.vertices[i as usize]);
            let (pa, pb, pc) = (
                Vec3::from(a.position),
                Vec3::from(b.position),
                Vec3::from(c.position),
            );
            let geo = (pb - pa).cross(pc - pa);
            if geo.length() < 1e-7 {
                continue; // degenerate (cone apex)
            }
            let avg = Vec3::from(a.normal) + Vec3::from(b.normal) + Vec3::from(c.normal);
            assert!(
                geo.dot(avg) > 0.0,
                "triangle {t:?} winds against its normals: {geo} vs {avg}"
            );
        }
    }

    fn bands() -> Vec<Band> {
        vec![
            Band {
                z0: 0.0,
                z1: 0.4,
                color: [1.0, 0.5, 0.0, 1.0],
            },
            Band {
                z0: 0.4,
                z1: 0.6,
                color: [1.0; 4],
            },
            Band {
                z0: 0.6,
                z1: 1.0,
                color: [1.0, 0.5, 0.0, 1.0],
            },
        ]
    }

    #[test]
    fn box_counts_and_extent() {
        let m = unit_box();
        assert_eq!(m.vertices.len(), 24);
        assert_eq!(m.triangle_count(), 12);
        for v in &m.vertices {
            assert!(v.position.iter().all(|c| c.abs() == 0.5));
        }
        assert_well_formed(&m);
    }

    #[test]
    fn cone_counts_normals_and_winding() {
        for seg in [3, 8, 16] {
            let m = cone(seg, &bands(), [0.5; 4]);
            assert_eq!(m.vertices.len(), cone_vertex_count(seg, 3));
            // Two bands of 2 triangles per segment, the apex band 1, the base 1.
            assert_eq!(m.triangle_count(), (seg as usize) * (2 + 2 + 1 + 1));
            assert_well_formed(&m);
            let top = m
                .vertices
                .iter()
                .map(|v| v.position[2])
                .fold(f32::MIN, f32::max);
            assert_eq!(top, 1.0);
        }
    }

    #[test]
    fn wheel_counts_normals_and_winding() {
        for seg in [6, 16] {
            let m = wheel(seg, 0.6, [0.1; 4], [0.7; 4]);
            assert_eq!(m.vertices.len(), wheel_vertex_count(seg));
            assert_eq!(m.triangle_count(), seg as usize * (2 + 2 * 3));
            assert_well_formed(&m);
        }
    }

    #[test]
    fn quad_faces_up() {
        let m = unit_quad();
        assert_eq!(m.vertices.len(), 4);
        assert_well_formed(&m);
        assert!(m.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
    }

    #[test]
    fn ground_grid_covers_the_rectangle() {
        let mut m = Mesh::new();
        m.push_ground_grid(0.0, 300.0, -10.0, 10.0, 0.0, [1.0; 4], 100.0);
        assert_eq!(m.vertices.len(), 4 * 2);
        assert_eq!(m.triangle_count(), 3 * 2);
        assert_well_formed(&m);
        let area: f32 = m
            .indices
            .chunks(3)
            .map(|t| {
                let p = |i: u32| Vec3::from(m.vertices[i as usize].position);
                0.5 * (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).length()
            })
            .sum();
        assert!((area - 300.0 * 20.0).abs() < 1e-2);
    }

    #[test]
    fn sky_dome_faces_inward() {
        let e = [-0.3, 0.0, 0.2, 0.6, std::f32::consts::FRAC_PI_2];
        let m = sky_dome(12, &e, |_| [1.0; 4]);
        assert_eq!(m.vertices.len(), 5 * 13);
        assert_eq!(m.triangle_count(), 4 * 12 * 2);
        assert_well_formed(&m);
    }

    #[test]
    fn append_offsets_indices() {
        let mut a = unit_quad();
        a.append(&unit_quad());
        assert_eq!(a.indices[6], 4);
        assert_eq!(a.vertices.len(), 8);
    }
}
