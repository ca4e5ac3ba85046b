//! The collision world (rapier3d): the terrain's surfaces and the user's obstacles as static
//! colliders in NED, the water surface as a ceiling, ray casts against them (the sonars and the
//! altimeter), and the vehicle's hull against them: its translation swept (stop and slide),
//! overlaps pushed out, and inelastic impulses through the vehicle's mass matrix at the hull
//! points on a surface, so that the hull neither passes into a surface nor gains energy from
//! one ([`CollisionWorld::respond`]).
//!
//! Frames: colliders live directly in NED (x north, y east, z down). A grid heightfield, which
//! parry builds with y up over an x–z grid, is rotated so that its x is north, its z east and
//! its heights point up (−z).

use crate::grid::ElevationGrid;
use crate::pool::POOL_DEEP_M;
use crate::terrain::Terrain;
use dynasim_sim::math::{mat6_mul_vec, Mat6, Vec6};
use dynasim_sim::mission::{POOL_LENGTH_M, POOL_SHALLOW_M, POOL_WIDTH_M};
use dynasim_sim::obstacle::ObstacleSpec;
use dynasim_sim::sensors::{Echo, RayCaster};
use dynasim_sim::{VehicleModel, VehicleState};
use glam::{DQuat, DVec3};
use rapier3d_f64::parry::query::Ray;
use rapier3d_f64::parry::shape::{HeightField, HeightFieldCellStatus, SharedShape};
use rapier3d_f64::parry::utils::Array2;
use rapier3d_f64::prelude::{ColliderBuilder, ColliderHandle, ColliderSet};

/// What a collider is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// A pool wall.
    Wall,
    /// The pool floor.
    Floor,
    /// A terrain heightfield.
    Terrain,
    /// The water surface, seen from below.
    WaterSurface,
    /// A user obstacle: its index in the scenario's `[[obstacles]]`.
    Obstacle(usize),
    /// A forbidden zone of the recovery platform: its index in
    /// [`dynasim_sim::recovery::platform::Cage::zones`] (the cage's port, starboard, roof and
    /// floor walls, its front, the hull above it).
    Platform(usize),
}

impl std::fmt::Display for Surface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Surface::Wall => f.write_str("wall"),
            Surface::Floor => f.write_str("floor"),
            Surface::Terrain => f.write_str("terrain"),
            Surface::WaterSurface => f.write_str("water-surface"),
            Surface::Obstacle(i) => write!(f, "obstacle-{i}"),
            Surface::Platform(i) => match dynasim_sim::recovery::platform::ZONE_NAMES.get(*i) {
                Some(name) => write!(f, "platform-{name}"),
                None => write!(f, "platform-{i}"),
            },
        }
    }
}

/// Where a ray struck.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// Distance along the ray (m).
    pub distance_m: f64,
    /// The point (m, NED).
    pub point_ned_m: DVec3,
    /// Unit normal of the surface there, pointing back towards the ray (NED).
    pub normal_ned: DVec3,
    /// What was struck.
    pub surface: Surface,
}

/// Static colliders of a terrain.
pub struct CollisionWorld {
    colliders: ColliderSet,
    surfaces: Vec<(ColliderHandle, Surface)>,
    /// Each collider's bounding box (NED, min and max corners).
    aabbs: Vec<(DVec3, DVec3)>,
}

impl std::fmt::Debug for CollisionWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionWorld")
            .field("colliders", &self.surfaces.len())
            .finish()
    }
}

/// Wall and slab thickness (m).
const THICK_M: f64 = 1.0;

impl CollisionWorld {
    /// The colliders of a terrain: for the pool its four walls and two floor surfaces (the
    /// thesis's six polygons), for a grid its heightfield; and the water surface.
    pub fn for_terrain(terrain: &Terrain) -> CollisionWorld {
        let mut w = CollisionWorld::open_water();
        match terrain {
            Terrain::Pool(_) => w.add_pool(),
            Terrain::Grid(g) => w.add_grid(g),
        }
        w
    }

    /// No terrain at all (open water, no surface ceiling): obstacles only.
    pub fn open_water() -> CollisionWorld {
        CollisionWorld {
            colliders: ColliderSet::new(),
            surfaces: Vec::new(),
            aabbs: Vec::new(),
        }
    }

    /// Adds the scenario's obstacles; obstacle `i` reports as [`Surface::Obstacle`]`(i)`.
    pub fn add_obstacles(&mut self, obstacles: &[ObstacleSpec]) {
        for (i, o) in obstacles.iter().enumerate() {
            let c = DVec3::from_array(o.centre_ned_m());
            let pose = |q: DQuat| rapier3d_f64::math::Pose::from_parts(c, q);
            let builder = match *o {
                ObstacleSpec::Box {
                    size_m, yaw_deg, ..
                } => {
                    let h = 0.5 * DVec3::from_array(size_m);
                    ColliderBuilder::cuboid(h.x, h.y, h.z)
                        .position(pose(DQuat::from_rotation_z(yaw_deg.to_radians())))
                }
                // parry's cylinder stands along its y axis; turn it onto NED z.
                ObstacleSpec::Cylinder {
                    radius_m, height_m, ..
                } => ColliderBuilder::cylinder(0.5 * height_m, radius_m)
                    .position(pose(DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2))),
                ObstacleSpec::Sphere { radius_m, .. } => {
                    ColliderBuilder::ball(radius_m).position(pose(DQuat::IDENTITY))
                }
            };
            self.add(builder, Surface::Obstacle(i));
        }
    }

    /// The recovery platform's forbidden zones as boxes in the platform's own frame; zone `i`
    /// reports as [`Surface::Platform`]`(i)`.
    pub fn platform_zones(zones: &[dynasim_sim::recovery::platform::Zone]) -> CollisionWorld {
        let mut w = CollisionWorld::open_water();
        for (i, z) in zones.iter().enumerate() {
            let h = 0.5 * (z.max_m - z.min_m);
            let c = 0.5 * (z.max_m + z.min_m);
            let b = ColliderBuilder::cuboid(h.x, h.y, h.z)
                .position(rapier3d_f64::math::Pose::from_parts(c, DQuat::IDENTITY));
            w.add(b, Surface::Platform(i));
        }
        w
    }

    fn add(&mut self, builder: ColliderBuilder, surface: Surface) {
        let collider = builder.build();
        let aabb = collider.compute_aabb();
        self.aabbs.push((aabb.mins, aabb.maxs));
        let h = self.colliders.insert(collider);
        self.surfaces.push((h, surface));
    }

    fn cuboid(&mut self, centre: DVec3, half: DVec3, rotation: DQuat, surface: Surface) {
        let pose = rapier3d_f64::math::Pose::from_parts(centre, rotation);
        self.add(
            ColliderBuilder::cuboid(half.x, half.y, half.z).position(pose),
            surface,
        );
    }

    fn add_pool(&mut self) {
        let (lx, ly, deep, t) = (POOL_WIDTH_M, POOL_LENGTH_M, POOL_DEEP_M, THICK_M);
        let zc = 0.5 * (deep + t) - t;
        let hz = 0.5 * (deep + 2.0 * t);
        // Walls: beyond x = 0, x = width, y = 0, y = length.
        self.cuboid(
            DVec3::new(-0.5 * t, 0.5 * ly, zc),
            DVec3::new(0.5 * t, 0.5 * ly + t, hz),
            DQuat::IDENTITY,
            Surface::Wall,
        );
        self.cuboid(
            DVec3::new(lx + 0.5 * t, 0.5 * ly, zc),
            DVec3::new(0.5 * t, 0.5 * ly + t, hz),
            DQuat::IDENTITY,
            Surface::Wall,
        );
        self.cuboid(
            DVec3::new(0.5 * lx, -0.5 * t, zc),
            DVec3::new(0.5 * lx + t, 0.5 * t, hz),
            DQuat::IDENTITY,
            Surface::Wall,
        );
        self.cuboid(
            DVec3::new(0.5 * lx, ly + 0.5 * t, zc),
            DVec3::new(0.5 * lx + t, 0.5 * t, hz),
            DQuat::IDENTITY,
            Surface::Wall,
        );
        // Floor: the flat deep half, then the slope up to the shallow end.
        let half = 0.5 * ly;
        self.cuboid(
            DVec3::new(0.5 * lx, 0.5 * half, deep + 0.5 * t),
            DVec3::new(0.5 * lx, 0.5 * half, 0.5 * t),
            DQuat::IDENTITY,
            Surface::Floor,
        );
        let rise = deep - POOL_SHALLOW_M;
        let angle = (rise / half).atan();
        let slope_len = (half * half + rise * rise).sqrt();
        // A slab whose top face runs from (y = half, z = deep) to (y = length, z = shallow).
        let mid_top = DVec3::new(0.5 * lx, 1.5 * half, 0.5 * (deep + POOL_SHALLOW_M));
        // Rotating about x by −angle tips the slab's y axis up (towards −z) as y grows.
        let rotation = DQuat::from_rotation_x(-angle);
        let down = rotation * DVec3::Z;
        self.cuboid(
            mid_top + down * (0.5 * t),
            DVec3::new(0.5 * lx, 0.5 * slope_len, 0.5 * t),
            rotation,
            Surface::Floor,
        );
        self.add_surface(
            DVec3::new(0.5 * lx, 0.5 * ly, 0.0),
            DVec3::new(0.5 * lx + t, 0.5 * ly + t, 0.0),
        );
    }

    fn add_grid(&mut self, g: &ElevationGrid) {
        // parry: rows along z (our east... see below), columns along x, heights along y.
        // We put parry x = north (grid rows), parry z = east (grid columns), parry y = up.
        let mut heights = Vec::with_capacity(g.elevation_m.len());
        // Array2 is column-major: element (i, j) at j * nrows + i, with i along parry z (east,
        // grid columns) and j along parry x (north, grid rows).
        for row in 0..g.nrows {
            for col in 0..g.ncols {
                heights.push(g.cell(col, row));
            }
        }
        let array = Array2::new(g.ncols, g.nrows, heights);
        let scale = DVec3::new(
            (g.nrows - 1) as f64 * g.cell_m,
            1.0,
            (g.ncols - 1) as f64 * g.cell_m,
        );
        // Each cell split along the diagonal from its south-west to its north-east corner
        // (parry's zigzag subdivision, in these axes): the triangles of
        // `ElevationGrid::elevation_at` and of the rendered terrain.
        let mut field = HeightField::new(array, scale);
        for status in field.cells_statuses_mut().data_mut() {
            status.insert(HeightFieldCellStatus::ZIGZAG_SUBDIVISION);
        }
        // parry (x, y, z) → NED (x, −y ↦ down, z ↦ east): a rotation of −90° about x.
        let rotation = DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2);
        let centre = DVec3::new(g.y0_m + 0.5 * g.height_m(), g.x0_m + 0.5 * g.width_m(), 0.0);
        let pose = rapier3d_f64::math::Pose::from_parts(centre, rotation);
        self.add(
            ColliderBuilder::new(SharedShape::new(field)).position(pose),
            Surface::Terrain,
        );
        self.add_surface(
            DVec3::new(centre.x, centre.y, 0.0),
            DVec3::new(0.5 * g.height_m(), 0.5 * g.width_m(), 0.0),
        );
    }

    /// The water surface as a slab above z = 0 over the terrain's extent.
    fn add_surface(&mut self, centre: DVec3, half: DVec3) {
        self.cuboid(
            DVec3::new(centre.x, centre.y, -0.5 * THICK_M),
            DVec3::new(half.x, half.y, 0.5 * THICK_M),
            DQuat::IDENTITY,
            Surface::WaterSurface,
        );
    }

    /// The nearest surface along a ray from `origin` (NED) in direction `dir` within `max_m`.
    pub fn cast_ray(&self, origin_ned_m: DVec3, dir_ned: DVec3, max_m: f64) -> Option<RayHit> {
        let dir = dir_ned.normalize_or_zero();
        if dir == DVec3::ZERO {
            return None;
        }
        let ray = Ray::new(origin_ned_m, dir);
        let mut best: Option<RayHit> = None;
        for &(h, surface) in &self.surfaces {
            let Some(c) = self.colliders.get(h) else {
                continue;
            };
            if let Some(hit) = c
                .shape()
                .cast_ray_and_get_normal(c.position(), &ray, max_m, true)
            {
                if best.is_none_or(|b| hit.time_of_impact < b.distance_m) {
                    best = Some(RayHit {
                        distance_m: hit.time_of_impact,
                        point_ned_m: origin_ned_m + dir * hit.time_of_impact,
                        normal_ned: hit.normal,
                        surface,
                    });
                }
            }
        }
        best
    }
}

impl RayCaster for CollisionWorld {
    fn cast(&self, origin_ned_m: DVec3, dir_ned: DVec3, max_m: f64) -> Option<Echo> {
        self.cast_ray(origin_ned_m, dir_ned, max_m).map(|h| Echo {
            range_m: h.distance_m,
            normal_ned: h.normal_ned,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool() -> CollisionWorld {
        CollisionWorld::for_terrain(
            &Terrain::load("pool").unwrap_or(Terrain::Pool(crate::pool::Pool)),
        )
    }

    #[test]
    fn rays_in_the_pool_return_the_known_ranges() {
        let w = pool();
        let p = DVec3::new(9.2, 10.0, 1.0);
        let down = w.cast_ray(p, DVec3::Z, 10.0).expect("floor");
        assert!(
            (down.distance_m - (POOL_DEEP_M - 1.0)).abs() < 1e-9 && down.surface == Surface::Floor
        );
        let north = w.cast_ray(p, DVec3::X, 50.0).expect("wall");
        assert!(
            (north.distance_m - (POOL_WIDTH_M - 9.2)).abs() < 1e-9
                && north.surface == Surface::Wall
        );
        let west = w.cast_ray(p, -DVec3::Y, 50.0).expect("wall");
        assert!((west.distance_m - 10.0).abs() < 1e-9);
        let up = w.cast_ray(p, -DVec3::Z, 5.0).expect("surface");
        assert!((up.distance_m - 1.0).abs() < 1e-9 && up.surface == Surface::WaterSurface);
        // Over the slope, three quarters along: the floor is half way between 2.29 and 1.07.
        let over_slope = w
            .cast_ray(DVec3::new(9.2, 26.88, 0.5), DVec3::Z, 10.0)
            .expect("slope");
        assert!(
            (over_slope.distance_m - (0.5 * (POOL_DEEP_M + POOL_SHALLOW_M) - 0.5)).abs() < 1e-9,
            "{over_slope:?}"
        );
        // Three quarters of the way up the slope the floor is at 2.29 − 0.75 · 1.22 m.
        let shallow = w
            .cast_ray(DVec3::new(9.2, 31.36, 0.5), DVec3::Z, 10.0)
            .expect("slope");
        assert!(
            (shallow.distance_m + 0.5 - (POOL_DEEP_M - 0.75 * (POOL_DEEP_M - POOL_SHALLOW_M)))
                .abs()
                < 1e-9,
            "{shallow:?}"
        );
        assert!(w.cast_ray(p, DVec3::X, 1.0).is_none(), "beyond max range");
    }

    #[test]
    fn rays_against_a_grid_heightfield_find_its_depth() {
        let g = ElevationGrid {
            ncols: 3,
            nrows: 4,
            cell_m: 10.0,
            x0_m: 0.0,
            y0_m: 0.0,
            elevation_m: vec![-5.0; 12],
        };
        let w = CollisionWorld::for_terrain(&Terrain::Grid(g));
        let hit = w
            .cast_ray(DVec3::new(15.0, 12.0, 1.0), DVec3::Z, 50.0)
            .expect("floor");
        assert!(
            (hit.distance_m - 4.0).abs() < 1e-9 && hit.surface == Surface::Terrain,
            "{hit:?}"
        );
        assert!(
            hit.normal_ned.z < -0.99,
            "normal points up, back at the ray: {:?}",
            hit.normal_ned
        );
    }

    #[test]
    fn heightfield_axes_and_triangles_match_the_grid_depth() {
        // Deepening to the east (columns) and to the north (rows), differently, with every
        // other cell centre raised 0.7 m, so that no cell is flat and the way each is split
        // into triangles shows.
        let (ncols, nrows) = (5, 4);
        let elevation_m = (0..nrows)
            .flat_map(|r| {
                (0..ncols).map(move |c| {
                    -2.0 - 1.0 * c as f64 - 0.25 * r as f64 + 0.7 * ((c + r) % 2) as f64
                })
            })
            .collect();
        let g = ElevationGrid {
            ncols,
            nrows,
            cell_m: 10.0,
            x0_m: 100.0,
            y0_m: 200.0,
            elevation_m,
        };
        let w = CollisionWorld::for_terrain(&Terrain::Grid(g.clone()));
        // Cell centres span east 105..145 and north 205..235; points on both sides of the
        // cells' diagonals.
        for (north, east) in [
            (210.0, 110.0),
            (230.0, 140.0),
            (220.0, 125.0),
            (207.5, 112.5),
            (212.5, 107.5),
            (226.0, 133.0),
            (233.0, 136.0),
        ] {
            let hit = w
                .cast_ray(DVec3::new(north, east, 0.5), DVec3::Z, 50.0)
                .expect("floor");
            let depth = g.depth_at_ned(north, east);
            assert!(
                (hit.point_ned_m.z - depth).abs() < 1e-9,
                "at ({north}, {east}): ray {} vs grid {depth}",
                hit.point_ned_m.z
            );
        }
    }
}

/// A collision of the vehicle with the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Where the vehicle's origin was after the contact was resolved (m, NED).
    pub position_ned_m: DVec3,
    /// What it struck.
    pub surface: Surface,
    /// Unit normal of the surface, pointing out of it towards the vehicle (NED).
    pub normal_ned: DVec3,
    /// Speed into the surface at impact (m/s, positive) of the hull point that struck it
    /// (its motion with the hull's turning included).
    pub normal_speed_mps: f64,
}

/// The vehicle's hull as the collision world meets it: a box along the body axes, centred on
/// the body origin, and the vehicle's inverse mass matrix `(M_RB + M_A)⁻¹` (body frame, the
/// order of ν), through which a contact's impulse changes its velocities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hull {
    /// Half the length, beam and height (m, body x, y, z).
    pub half_extents_m: DVec3,
    /// `(M_RB + M_A)⁻¹`.
    pub m_inv: Mat6,
}

impl Hull {
    /// The hull of a vehicle: its `length_m`, `beam_m` and `height_m` box and its mass.
    pub fn of(model: &VehicleModel) -> Hull {
        let v = &model.spec;
        Hull {
            half_extents_m: 0.5 * DVec3::new(v.length_m, v.beam_m, v.height_m),
            m_inv: model.m_inv,
        }
    }

    /// The hull points tried against every surface besides the deepest point of each (body
    /// frame, m): the eight corners and, along the four long edges, five points between.
    fn probe_points(&self) -> impl Iterator<Item = DVec3> + '_ {
        let h = self.half_extents_m;
        let corners = (0..8).map(move |k| {
            let s = |bit: u32| if k & (1 << bit) == 0 { -1.0 } else { 1.0 };
            DVec3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z)
        });
        let edges = (0..4).flat_map(move |e| {
            let (sy, sz) = (
                if e & 1 == 0 { -1.0 } else { 1.0 },
                if e & 2 == 0 { -1.0 } else { 1.0 },
            );
            (1..EDGE_POINTS + 1).map(move |i| {
                let x = -h.x + 2.0 * h.x * i as f64 / (EDGE_POINTS + 1) as f64;
                DVec3::new(x, sy * h.y, sz * h.z)
            })
        });
        corners.chain(edges)
    }
}

/// Points tried along each long edge of the hull, between its corners.
const EDGE_POINTS: usize = 5;
/// Position passes: each moves the hull out of its deepest overlap.
const POSITION_PASSES: usize = 32;
/// An overlap at most this deep is left alone (m).
const DEPTH_TOLERANCE_M: f64 = 1e-6;
/// How far clear of a surface a pass leaves the point it moves (m).
const CLEARANCE_M: f64 = 1e-5;
/// Hull points this close to a surface (m) take part in the velocity impulses.
const VELOCITY_MARGIN_M: f64 = 1e-3;
/// Sweeps of the impulse solver over the contact points.
const VELOCITY_PASSES: usize = 16;

/// A hull point against one surface.
#[derive(Debug, Clone, Copy)]
struct Touch {
    /// The point (body frame, from the body origin; m).
    r_body_m: DVec3,
    /// Out of the surface, towards the hull (NED).
    normal_ned: DVec3,
    /// How deep the point is inside the surface (m; negative: clear of it by that much).
    depth_m: f64,
    surface: Surface,
}

impl Touch {
    /// The Jacobian row of the point's speed along the normal, `J ν` (body frame), and
    /// `M⁻¹ Jᵀ`. The hull is a body of revolution about its x axis: a frictionless push on it
    /// passes through that axis, so it has no rolling moment (and rolling moves no point of a
    /// round hull into a surface). The collision box's corners stand in for the round hull's
    /// points, so their lever arm about the axis is dropped: with it, a strike converted the
    /// energy of the approach into roll (the soak saw 20 rad/s after a grazing contact).
    fn jacobian(&self, q: DQuat, m_inv: &Mat6) -> (Vec6, Vec6) {
        let n = q.conjugate() * self.normal_ned;
        let a = self.r_body_m.cross(n);
        let j = [n.x, n.y, n.z, 0.0, a.y, a.z];
        (j, mat6_mul_vec(m_inv, &j))
    }
}

fn dot6(a: &Vec6, b: &Vec6) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl CollisionWorld {
    /// The first collider the vehicle's box (half extents along its body axes) meets moving from
    /// `from` to `to` (translation swept, attitude of `to`): the fraction of the move done, the
    /// outward normal and the surface.
    pub fn sweep(
        &self,
        half_extents_m: DVec3,
        from: DVec3,
        to: DVec3,
        world_from_body: DQuat,
    ) -> Option<(f64, DVec3, Surface)> {
        use rapier3d_f64::parry::query::{cast_shapes, ShapeCastOptions};
        use rapier3d_f64::parry::shape::Cuboid;
        let hull = Cuboid::new(half_extents_m);
        let pose = rapier3d_f64::math::Pose::from_parts(from, world_from_body);
        let motion = to - from;
        let mut best: Option<(f64, DVec3, Surface)> = None;
        for &(h, surface) in &self.surfaces {
            let Some(c) = self.colliders.get(h) else {
                continue;
            };
            // A hull already touching a surface and moving away from it is free (a turning hull
            // that swung in is pushed out afterwards); normals are wanted even at time 0.
            let options = ShapeCastOptions {
                max_time_of_impact: 1.0,
                stop_at_penetration: false,
                compute_impact_geometry_on_penetration: true,
                ..ShapeCastOptions::default()
            };
            if let Ok(Some(hit)) = cast_shapes(
                c.position(),
                DVec3::ZERO,
                c.shape(),
                &pose,
                motion,
                &hull,
                options,
            ) {
                if best.is_none_or(|b| hit.time_of_impact < b.0) {
                    let normal = (c.position().rotation * hit.normal1).normalize_or_zero();
                    best = Some((hit.time_of_impact, normal, surface));
                }
            }
        }
        best
    }

    /// Resolves the hull's contacts at the end of a physics step that moved the vehicle's
    /// origin from `before_ned_m` to `state`'s position (NED): `state` is corrected in place.
    ///
    /// 1. The translation is swept (at the attitude of the step's end): a hull that would pass
    ///    into a surface stops on it and keeps only the part of its move along it.
    /// 2. Whatever still overlaps (a turning hull swings its ends into a surface) is pushed
    ///    out, the deepest overlap first, each push a small move and turn of the whole hull
    ///    along `M⁻¹ Jᵀ`, J the overlapping point's normal row, so a nose pressed into the
    ///    floor turns up as much as the body rises, as an impulse there would make it.
    /// 3. The hull points on a surface take inelastic, frictionless impulses, `Δν = M⁻¹ Jᵀ λ`
    ///    with every `λ ≥ 0`, until none of them moves into its surface (projected
    ///    Gauss–Seidel from `λ = 0`). Each such update lowers the kinetic energy
    ///    `½ νᵀ M ν` (it minimises `½ λᵀ J M⁻¹ Jᵀ λ + λᵀ J ν`, the change of the energy, one
    ///    `λ` at a time), so a contact never adds energy, however many points share it.
    ///
    /// Returns the contact, if the hull struck or overlapped anything: the surface struck
    /// hardest (by the speed of its point into it), or the deepest overlap.
    pub fn respond(
        &self,
        hull: &Hull,
        before_ned_m: DVec3,
        state: &mut VehicleState,
    ) -> Option<Contact> {
        let half = hull.half_extents_m;
        let after = state.position_ned_m;
        let mut q = state.world_from_body;
        let mut struck: Option<(DVec3, Surface)> = None;
        let mut p = match self.sweep(half, before_ned_m, after, q) {
            None => after,
            Some((toi, n, surface)) => {
                struck = Some((n, surface));
                // Stop at the contact, then slide: what is left of the move, without its part
                // into the surface.
                let contact = before_ned_m + (after - before_ned_m) * toi;
                let rest = (after - before_ned_m) * (1.0 - toi);
                let slide = rest - n * rest.dot(n).min(0.0);
                match self.sweep(half, contact, contact + slide, q) {
                    None => contact + slide,
                    Some((t2, _, _)) => contact + slide * t2,
                }
            }
        };
        for _ in 0..POSITION_PASSES {
            let Some(t) = self
                .touches(hull, p, q, 0.0)
                .into_iter()
                .max_by(|a, b| a.depth_m.total_cmp(&b.depth_m))
            else {
                break;
            };
            if t.depth_m <= DEPTH_TOLERANCE_M {
                break;
            }
            struck = struck.or(Some((t.normal_ned, t.surface)));
            let (j, wj) = t.jacobian(q, &hull.m_inv);
            let mu = (t.depth_m + CLEARANCE_M) / dot6(&j, &wj);
            p += q * DVec3::new(wj[0], wj[1], wj[2]) * mu;
            q = (q * DQuat::from_scaled_axis(DVec3::new(wj[3], wj[4], wj[5]) * mu)).normalize();
        }
        let touches = self.touches(hull, p, q, VELOCITY_MARGIN_M);
        let rows: Vec<(Vec6, Vec6, f64)> = touches
            .iter()
            .map(|t| {
                let (j, wj) = t.jacobian(q, &hull.m_inv);
                let a = dot6(&j, &wj);
                (j, wj, a)
            })
            .collect();
        let mut nu = state.nu;
        // The hardest-struck point: its speed into its surface before any impulse.
        let hardest = touches
            .iter()
            .zip(&rows)
            .map(|(t, (j, _, _))| (t, -dot6(j, &nu)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let mut lambda = vec![0.0; rows.len()];
        for _ in 0..VELOCITY_PASSES {
            for ((j, wj, a), l) in rows.iter().zip(lambda.iter_mut()) {
                let next = (*l - dot6(j, &nu) / a).max(0.0);
                let d = next - *l;
                if d != 0.0 {
                    for (v, w) in nu.iter_mut().zip(wj) {
                        *v += w * d;
                    }
                    *l = next;
                }
            }
        }
        state.position_ned_m = p;
        state.world_from_body = q;
        state.nu = nu;
        let contact = match (hardest, struck) {
            (Some((t, speed)), _) if speed > 0.0 => Some((t.normal_ned, t.surface, speed)),
            (_, Some((n, surface))) => Some((n, surface, 0.0)),
            _ => None,
        };
        contact.map(|(normal_ned, surface, speed)| Contact {
            position_ned_m: p,
            surface,
            normal_ned,
            normal_speed_mps: speed,
        })
    }

    /// The hull (at `p`, turned by `q`) against every surface within `margin_m` of it: for
    /// each collider its deepest point and every probe point inside it or within the margin.
    fn touches(&self, hull: &Hull, p: DVec3, q: DQuat, margin_m: f64) -> Vec<Touch> {
        use rapier3d_f64::parry::query::contact;
        use rapier3d_f64::parry::shape::Cuboid;
        let half = hull.half_extents_m;
        let cuboid = Cuboid::new(half);
        let pose = rapier3d_f64::math::Pose::from_parts(p, q);
        let reach = half.length() + margin_m;
        let mut out = Vec::new();
        for (&(h, surface), aabb) in self.surfaces.iter().zip(&self.aabbs) {
            let Some(c) = self.colliders.get(h) else {
                continue;
            };
            if (p - p.clamp(aabb.0, aabb.1)).length() > reach {
                continue;
            }
            if let Ok(Some(k)) = contact(c.position(), c.shape(), &pose, &cuboid, margin_m) {
                let n = k.normal1.normalize_or_zero();
                if n != DVec3::ZERO {
                    out.push(Touch {
                        r_body_m: q.conjugate() * (k.point2 - p),
                        normal_ned: n,
                        depth_m: -k.dist,
                        surface,
                    });
                }
            }
            for r in hull.probe_points() {
                let at = p + q * r;
                let found = match c.shape().as_heightfield() {
                    Some(field) => heightfield_depth(field, c.position(), at),
                    _ => {
                        let proj = c.shape().project_point(c.position(), at, true);
                        let gap = proj.point - at;
                        let d = gap.length();
                        if d > 1e-9 {
                            Some(if proj.is_inside {
                                (d, gap / d)
                            } else {
                                (-d, -gap / d)
                            })
                        } else {
                            // On the boundary: the normal from a point a micrometre back
                            // towards the hull's centre, which is outside the collider.
                            let back = at + (p - at).normalize_or_zero() * 1e-6;
                            let proj = c.shape().project_point(c.position(), back, true);
                            let out = (back - proj.point).normalize_or_zero();
                            (out != DVec3::ZERO).then_some((0.0, out))
                        }
                    }
                };
                if let Some((depth_m, normal_ned)) = found.filter(|f| f.0 > -margin_m) {
                    out.push(Touch {
                        r_body_m: r,
                        normal_ned,
                        depth_m,
                        surface,
                    });
                }
            }
        }
        out
    }
}

/// How deep a point (NED) is below a heightfield's surface (its triangle under the point),
/// along the triangle's normal, and that normal (NED, up out of the floor); `None` outside the
/// field, which spans the grid's cell centres.
fn heightfield_depth(
    field: &HeightField,
    pose: &rapier3d_f64::math::Pose,
    at: DVec3,
) -> Option<(f64, DVec3)> {
    let local = pose.inverse_transform_point(at);
    let (i, j) = field.cell_at_point(local)?;
    let (first, second) = field.triangles_at(i, j);
    for t in [first, second].into_iter().flatten() {
        // Barycentric coordinates of the point's projection on the field's plane (x, z).
        let (ab, ac, ap) = (t.b - t.a, t.c - t.a, local - t.a);
        let det = ab.x * ac.z - ac.x * ab.z;
        if det.abs() < 1e-15 {
            continue;
        }
        let u = (ap.x * ac.z - ac.x * ap.z) / det;
        let v = (ab.x * ap.z - ap.x * ab.z) / det;
        if u < -1e-9 || v < -1e-9 || u + v > 1.0 + 1e-9 {
            continue;
        }
        let height = t.a.y + u * ab.y + v * ac.y;
        let mut n = ab.cross(ac).normalize_or_zero();
        if n.y < 0.0 {
            n = -n;
        }
        return Some(((height - local.y) * n.y, pose.rotation * n));
    }
    None
}

#[cfg(test)]
mod obstacle_tests {
    use super::*;

    #[test]
    fn rays_meet_each_obstacle_shape_at_its_surface() {
        let mut w = CollisionWorld::open_water();
        w.add_obstacles(&[
            ObstacleSpec::Box {
                centre_ned_m: [10.0, 0.0, 0.0],
                size_m: [2.0, 4.0, 2.0],
                yaw_deg: 0.0,
            },
            ObstacleSpec::Cylinder {
                centre_ned_m: [0.0, 10.0, 0.0],
                radius_m: 1.0,
                height_m: 4.0,
            },
            ObstacleSpec::Sphere {
                centre_ned_m: [0.0, -10.0, 0.0],
                radius_m: 2.0,
            },
            // A box turned 45°: its corner points at the origin.
            ObstacleSpec::Box {
                centre_ned_m: [-10.0, 0.0, 0.0],
                size_m: [2.0, 2.0, 2.0],
                yaw_deg: 45.0,
            },
        ]);
        let o = DVec3::ZERO;
        let hit = |d: DVec3| w.cast_ray(o, d, 50.0).expect("a hit");
        let b = hit(DVec3::X);
        assert!((b.distance_m - 9.0).abs() < 1e-9 && b.surface == Surface::Obstacle(0));
        let c = hit(DVec3::Y);
        assert!((c.distance_m - 9.0).abs() < 1e-9 && c.surface == Surface::Obstacle(1));
        // The cylinder is vertical: 2 m tall either side of z = 0, so a ray at z = 1.9 hits it
        // and one at z = 2.1 passes over.
        assert!(w
            .cast_ray(DVec3::new(0.0, 0.0, 1.9), DVec3::Y, 50.0)
            .is_some());
        assert!(w
            .cast_ray(DVec3::new(0.0, 0.0, 2.1), DVec3::Y, 50.0)
            .is_none());
        let s = hit(-DVec3::Y);
        assert!((s.distance_m - 8.0).abs() < 1e-9 && s.surface == Surface::Obstacle(2));
        let t = hit(-DVec3::X);
        assert!(
            (t.distance_m - (10.0 - 2f64.sqrt())).abs() < 1e-9,
            "corner at {}",
            t.distance_m
        );
        assert!(w.cast_ray(o, DVec3::Z, 50.0).is_none(), "open water below");
    }

    #[test]
    fn a_hull_turned_into_the_floor_is_pushed_out() {
        let w = CollisionWorld::for_terrain(&Terrain::Pool(crate::pool::Pool));
        let mut m_inv = [[0.0; 6]; 6];
        for (i, row) in m_inv.iter_mut().enumerate() {
            row[i] = if i < 3 { 1.0 / 50.0 } else { 1.0 / 10.0 };
        }
        let hull = Hull {
            half_extents_m: DVec3::new(1.0, 0.2, 0.13),
            m_inv,
        };
        // Level, 5 cm above the deep floor at 2.29 m: nothing to do.
        let p = DVec3::new(9.0, 8.0, POOL_DEEP_M - 0.13 - 0.05);
        let mut level = VehicleState {
            position_ned_m: p,
            world_from_body: DQuat::IDENTITY,
            nu: [0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
        };
        assert_eq!(w.respond(&hull, p, &mut level), None);
        assert_eq!(level.position_ned_m, p);
        // Pitched 20° nose down, the nose would be 0.34 m below the floor: pushed out, though
        // the translation was nil, and reported as a floor contact.
        let mut nose_down = VehicleState {
            world_from_body: DQuat::from_rotation_y(-20f64.to_radians()),
            ..level
        };
        let c = w.respond(&hull, p, &mut nose_down).expect("a contact");
        assert_eq!(c.surface, Surface::Floor);
        assert!(c.normal_ned.z < -0.99, "normal up: {}", c.normal_ned);
        let deepest = w
            .touches(
                &hull,
                nose_down.position_ned_m,
                nose_down.world_from_body,
                0.0,
            )
            .into_iter()
            .fold(0.0_f64, |d, t| d.max(t.depth_m));
        assert!(deepest <= DEPTH_TOLERANCE_M, "still {deepest} m inside");
        let nose =
            nose_down.position_ned_m + nose_down.world_from_body * DVec3::new(1.0, 0.0, 0.13);
        assert!(nose.z <= POOL_DEEP_M + 1e-4, "nose at {nose}");
    }
}
