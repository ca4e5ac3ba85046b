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

mod contact;

pub use contact::{Contact, Hull};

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
