//! Triangle meshes built on the CPU: primitives (boxes, cylinders, spheres, tubes along
//! polylines, rings), the vehicle's hull as a body of revolution, and the depth colour ramp.
//! Positions are in the world frame (NED, metres) as f32; each vertex carries a normal, a
//! linear RGBA colour and a material the shader reads ([`Material`]).

use dynasim_sim::math::across;
use glam::{DQuat, DVec3, Vec3};

/// How the fragment shader treats a vertex's surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Material {
    /// Lit by the sun, coloured by the vertex.
    Lit = 0,
    /// The pool's tiles: white tiles with grout lines and dark lane stripes on the floor.
    Tiles = 1,
    /// Terrain: the vertex's depth colour with contour lines.
    Terrain = 2,
    /// Unlit: lines and markers keep their colour whatever the light.
    Unlit = 3,
}

/// One vertex as the GPU reads it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position (m, NED).
    pub position: [f32; 3],
    /// Unit normal (NED).
    pub normal: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
    /// [`Material`] as a float, and a spare.
    pub material: [f32; 2],
}

/// A growing triangle list.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangles, three indices each.
    pub indices: Vec<u32>,
}

/// Linear RGBA from sRGB components 0–255.
pub fn srgb(r: u8, g: u8, b: u8) -> [f32; 4] {
    let lin = |c: u8| {
        let c = f32::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    [lin(r), lin(g), lin(b), 1.0]
}

fn lerp4(a: [f32; 4], b: [f32; 4], t: f32) -> [f32; 4] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
        a[3] + (b[3] - a[3]) * t,
    ]
}

/// The depth colour ramp: land in greens and browns by height, water from sand at the shore
/// through turquoise and blue to deep navy. `t` is depth as a fraction of the deepest water
/// (negative on land, as a fraction of the highest land).
pub fn depth_color(t: f64) -> [f32; 4] {
    let stops_water = [
        (0.0, srgb(222, 204, 150)),
        (0.08, srgb(96, 200, 190)),
        (0.3, srgb(40, 140, 200)),
        (0.6, srgb(30, 70, 170)),
        (1.0, srgb(20, 24, 90)),
    ];
    let stops_land = [
        (0.0, srgb(120, 160, 80)),
        (0.5, srgb(140, 130, 80)),
        (1.0, srgb(200, 190, 180)),
    ];
    let (stops, t): (&[(f64, [f32; 4])], f64) = if t >= 0.0 {
        (&stops_water, t.min(1.0))
    } else {
        (&stops_land, (-t).min(1.0))
    };
    for w in stops.windows(2) {
        if t <= w[1].0 {
            let f = ((t - w[0].0) / (w[1].0 - w[0].0)) as f32;
            return lerp4(w[0].1, w[1].1, f);
        }
    }
    stops[stops.len() - 1].1
}

fn v3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

impl Mesh {
    /// Adds a vertex; returns its index.
    pub fn vertex(&mut self, p: DVec3, n: DVec3, color: [f32; 4], m: Material) -> u32 {
        self.vertices.push(Vertex {
            position: v3(p),
            normal: n.normalize_or_zero().as_vec3().to_array(),
            color,
            material: [m as u32 as f32, 0.0],
        });
        (self.vertices.len() - 1) as u32
    }

    /// Adds a triangle.
    pub fn triangle(&mut self, a: u32, b: u32, c: u32) {
        self.indices.extend_from_slice(&[a, b, c]);
    }

    /// Adds another mesh.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// A flat quad `a b c d` (in order round its edge) with one normal.
    pub fn quad(&mut self, q: [DVec3; 4], color: [f32; 4], m: Material) {
        let n = (q[1] - q[0]).cross(q[2] - q[0]);
        let i: Vec<u32> = q.iter().map(|&p| self.vertex(p, n, color, m)).collect();
        self.triangle(i[0], i[1], i[2]);
        self.triangle(i[0], i[2], i[3]);
    }

    /// A box with half extents `half` along the axes of `rotation`, centred at `centre`.
    pub fn cuboid(
        &mut self,
        centre: DVec3,
        half: DVec3,
        rotation: DQuat,
        color: [f32; 4],
        m: Material,
    ) {
        let corner = |sx: f64, sy: f64, sz: f64| {
            centre + rotation * DVec3::new(sx * half.x, sy * half.y, sz * half.z)
        };
        let faces = [
            [(1., -1., -1.), (1., 1., -1.), (1., 1., 1.), (1., -1., 1.)],
            [
                (-1., -1., -1.),
                (-1., -1., 1.),
                (-1., 1., 1.),
                (-1., 1., -1.),
            ],
            [(-1., 1., -1.), (-1., 1., 1.), (1., 1., 1.), (1., 1., -1.)],
            [
                (-1., -1., -1.),
                (1., -1., -1.),
                (1., -1., 1.),
                (-1., -1., 1.),
            ],
            [(-1., -1., 1.), (1., -1., 1.), (1., 1., 1.), (-1., 1., 1.)],
            [
                (-1., -1., -1.),
                (-1., 1., -1.),
                (1., 1., -1.),
                (1., -1., -1.),
            ],
        ];
        for f in faces {
            let q = f.map(|(x, y, z)| corner(x, y, z));
            self.quad(q, color, m);
        }
    }

    /// A closed cylinder from `a` to `b` of `radius`, `sides` around.
    pub fn cylinder(
        &mut self,
        a: DVec3,
        b: DVec3,
        radius: f64,
        sides: u32,
        color: [f32; 4],
        m: Material,
    ) {
        let axis = (b - a).normalize_or_zero();
        if axis == DVec3::ZERO {
            return;
        }
        let (u, w) = across(axis);
        let ring = |k: u32| {
            let t = std::f64::consts::TAU * f64::from(k) / f64::from(sides);
            u * t.cos() + w * t.sin()
        };
        let base = self.vertices.len() as u32;
        for k in 0..sides {
            let r = ring(k);
            self.vertex(a + r * radius, r, color, m);
            self.vertex(b + r * radius, r, color, m);
        }
        for k in 0..sides {
            let (i, j) = (base + 2 * k, base + 2 * ((k + 1) % sides));
            self.triangle(i, j, i + 1);
            self.triangle(j, j + 1, i + 1);
        }
        for (end, n) in [(a, -axis), (b, axis)] {
            let c = self.vertex(end, n, color, m);
            let first = self.vertices.len() as u32;
            for k in 0..sides {
                self.vertex(end + ring(k) * radius, n, color, m);
            }
            for k in 0..sides {
                self.triangle(c, first + k, first + (k + 1) % sides);
            }
        }
    }

    /// An open tube (a duct) from `a` to `b`: outer and inner walls of `radius` and
    /// `radius − wall`.
    pub fn ring(&mut self, a: DVec3, b: DVec3, radius: f64, wall: f64, color: [f32; 4]) {
        let axis = (b - a).normalize_or_zero();
        if axis == DVec3::ZERO {
            return;
        }
        let (u, w) = across(axis);
        let sides = 16;
        for (r, sign) in [(radius, 1.0), (radius - wall, -1.0)] {
            let base = self.vertices.len() as u32;
            for k in 0..sides {
                let t = std::f64::consts::TAU * f64::from(k) / f64::from(sides);
                let d = u * t.cos() + w * t.sin();
                self.vertex(a + d * r, d * sign, color, Material::Lit);
                self.vertex(b + d * r, d * sign, color, Material::Lit);
            }
            for k in 0..sides {
                let (i, j) = (base + 2 * k, base + 2 * ((k + 1) % sides));
                self.triangle(i, j, i + 1);
                self.triangle(j, j + 1, i + 1);
            }
        }
    }

    /// A UV sphere.
    pub fn sphere(&mut self, centre: DVec3, radius: f64, color: [f32; 4], m: Material) {
        let (rings, segs) = (10u32, 16u32);
        let base = self.vertices.len() as u32;
        for i in 0..=rings {
            let phi = std::f64::consts::PI * f64::from(i) / f64::from(rings);
            for j in 0..=segs {
                let th = std::f64::consts::TAU * f64::from(j) / f64::from(segs);
                let n = DVec3::new(phi.sin() * th.cos(), phi.sin() * th.sin(), phi.cos());
                self.vertex(centre + n * radius, n, color, m);
            }
        }
        for i in 0..rings {
            for j in 0..segs {
                let a = base + i * (segs + 1) + j;
                let b = a + segs + 1;
                self.triangle(a, b, a + 1);
                self.triangle(a + 1, b, b + 1);
            }
        }
    }

    /// A tube of `radius` along a polyline (6 sides, mitred at the joints by averaging).
    pub fn tube(&mut self, points: &[DVec3], radius: f64, color: [f32; 4], m: Material) {
        let pts: Vec<DVec3> = points
            .iter()
            .copied()
            .fold(Vec::<DVec3>::new(), |mut v, p| {
                if v.last().is_none_or(|l| l.distance(p) > radius * 0.25) {
                    v.push(p);
                }
                v
            });
        if pts.len() < 2 {
            return;
        }
        let sides = 6u32;
        let base = self.vertices.len() as u32;
        let mut prev_u: Option<DVec3> = None;
        for (i, &p) in pts.iter().enumerate() {
            let t = if i == 0 {
                pts[1] - pts[0]
            } else if i + 1 == pts.len() {
                pts[i] - pts[i - 1]
            } else {
                (pts[i + 1] - pts[i]).normalize_or_zero()
                    + (pts[i] - pts[i - 1]).normalize_or_zero()
            }
            .normalize_or_zero();
            // Keep the tube's seam from twisting: carry the previous ring's first direction.
            let (u, w) = match prev_u {
                Some(pu) => {
                    let u = (pu - t * pu.dot(t)).normalize_or_zero();
                    if u == DVec3::ZERO {
                        across(t)
                    } else {
                        (u, t.cross(u))
                    }
                }
                None => across(t),
            };
            prev_u = Some(u);
            for k in 0..sides {
                let a = std::f64::consts::TAU * f64::from(k) / f64::from(sides);
                let d = u * a.cos() + w * a.sin();
                self.vertex(p + d * radius, d, color, m);
            }
        }
        for i in 0..pts.len() as u32 - 1 {
            for k in 0..sides {
                let a = base + i * sides + k;
                let b = base + i * sides + (k + 1) % sides;
                self.triangle(a, b, a + sides);
                self.triangle(b, b + sides, a + sides);
            }
        }
    }

    /// Bounds of the vertices (min, max), or `None` when empty.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut it = self.vertices.iter().map(|v| Vec3::from_array(v.position));
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
    }
}

/// The radius of a hull of length 1 at `xi` ∈ [0, 1] from the nose, as a fraction of its
/// maximum: an ellipsoidal nose over the first 15 %, parallel middle body, a tail cone over
/// the last 30 % tapering to 35 %.
pub fn hull_profile(xi: f64) -> f64 {
    let xi = xi.clamp(0.0, 1.0);
    if xi < 0.15 {
        let s = 1.0 - xi / 0.15;
        (1.0 - s * s).max(0.0).sqrt()
    } else if xi > 0.7 {
        let s = (xi - 0.7) / 0.3;
        1.0 - 0.65 * s * s.sqrt()
    } else {
        1.0
    }
}

/// The hull of a vehicle of `length` × `beam` × `height` (body frame, x forward, origin at the
/// middle), placed by `world_from_body` at `position`.
pub fn hull(
    mesh: &mut Mesh,
    length: f64,
    beam: f64,
    height: f64,
    position: DVec3,
    world_from_body: DQuat,
    color: [f32; 4],
) {
    let (stations, around) = (40u32, 24u32);
    let base = mesh.vertices.len() as u32;
    let (a, b) = (0.5 * beam, 0.5 * height);
    for i in 0..=stations {
        let xi = f64::from(i) / f64::from(stations);
        let r = hull_profile(xi);
        let dr = (hull_profile(xi + 1e-3) - hull_profile(xi - 1e-3)) / 2e-3 / length;
        let x = 0.5 * length - xi * length;
        for k in 0..around {
            let t = std::f64::consts::TAU * f64::from(k) / f64::from(around);
            let (c, s) = (t.cos(), t.sin());
            let p = DVec3::new(x, a * r * c, b * r * s);
            // The normal of an elliptical section, tilted by the profile's slope.
            let n = DVec3::new(dr * r.max(0.05) * (a + b) * 0.5, c / a, s / b).normalize_or_zero();
            mesh.vertex(
                position + world_from_body * p,
                world_from_body * n,
                color,
                Material::Lit,
            );
        }
    }
    for i in 0..stations {
        for k in 0..around {
            let p = base + i * around + k;
            let q = base + i * around + (k + 1) % around;
            mesh.triangle(p, q, p + around);
            mesh.triangle(q, q + around, p + around);
        }
    }
    // Close the stern.
    let stern = -0.5 * length;
    let c = mesh.vertex(
        position + world_from_body * DVec3::new(stern, 0.0, 0.0),
        world_from_body * -DVec3::X,
        color,
        Material::Lit,
    );
    let last = base + stations * around;
    for k in 0..around {
        mesh.triangle(c, last + (k + 1) % around, last + k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_runs_from_sand_to_navy() {
        let sand = depth_color(0.0);
        let navy = depth_color(1.0);
        assert!(
            sand[0] > navy[0] && sand[1] > navy[1],
            "deep water is darker"
        );
        assert!(navy[2] > navy[0], "deep water is blue");
        let land = depth_color(-0.2);
        assert!(land[1] > land[2], "land is green");
    }

    #[test]
    fn a_tube_has_six_vertices_a_point_and_twelve_triangles_a_span() {
        let mut m = Mesh::default();
        let pts = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0)];
        m.tube(&pts, 0.05, [1.0; 4], Material::Unlit);
        assert_eq!(m.vertices.len(), 18);
        assert_eq!(m.indices.len(), 2 * 12 * 3);
        let (lo, hi) = m.bounds().unwrap();
        assert!(lo.x > -0.06 && hi.y < 1.06);
    }

    #[test]
    fn the_hull_fits_its_box() {
        let mut m = Mesh::default();
        hull(
            &mut m,
            2.0,
            0.4,
            0.25,
            DVec3::ZERO,
            DQuat::IDENTITY,
            [1.0; 4],
        );
        let (lo, hi) = m.bounds().unwrap();
        assert!((hi.x - 1.0).abs() < 1e-6 && (lo.x + 1.0).abs() < 1e-6);
        assert!((hi.y - 0.2).abs() < 1e-3 && (hi.z - 0.125).abs() < 1e-3);
    }
}
