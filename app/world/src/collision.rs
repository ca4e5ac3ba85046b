//! The collision world (rapier3d): the terrain's surfaces and the user's obstacles as static
//! colliders in NED, the water surface as a ceiling, ray casts against them (the sonars and the
//! altimeter), and the vehicle's hull swept against them (contacts: stop and slide).
//!
//! Frames: colliders live directly in NED (x north, y east, z down). A grid heightfield, which
//! parry builds with y up over an x–z grid, is rotated so that its x is north, its z east and
//! its heights point up (−z).

use crate::grid::ElevationGrid;
use crate::pool::POOL_DEEP_M;
use crate::terrain::Terrain;
use dynasim_sim::mission::{POOL_LENGTH_M, POOL_SHALLOW_M, POOL_WIDTH_M};
use dynasim_sim::obstacle::ObstacleSpec;
use dynasim_sim::sensors::{Echo, RayCaster};
use glam::{DQuat, DVec3};
use rapier3d_f64::parry::query::Ray;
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
}

impl std::fmt::Display for Surface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Surface::Wall => f.write_str("wall"),
            Surface::Floor => f.write_str("floor"),
            Surface::Terrain => f.write_str("terrain"),
            Surface::WaterSurface => f.write_str("water-surface"),
            Surface::Obstacle(i) => write!(f, "obstacle-{i}"),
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

    fn add(&mut self, builder: ColliderBuilder, surface: Surface) {
        let h = self.colliders.insert(builder.build());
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
        // parry (x, y, z) → NED (x, −y ↦ down, z ↦ east): a rotation of −90° about x.
        let rotation = DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2);
        let centre = DVec3::new(g.y0_m + 0.5 * g.height_m(), g.x0_m + 0.5 * g.width_m(), 0.0);
        let pose = rapier3d_f64::math::Pose::from_parts(centre, rotation);
        self.add(
            ColliderBuilder::heightfield(array, scale).position(pose),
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
    fn heightfield_axes_match_the_grid_and_its_bilinear_depth() {
        // Deepening to the east (columns) and to the north (rows), differently.
        let (ncols, nrows) = (5, 4);
        let elevation_m = (0..nrows)
            .flat_map(|r| (0..ncols).map(move |c| -2.0 - 1.0 * c as f64 - 0.25 * r as f64))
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
        // Cell centres span east 105..145 and north 205..235.
        for (north, east) in [(210.0, 110.0), (230.0, 140.0), (220.0, 125.0)] {
            let hit = w
                .cast_ray(DVec3::new(north, east, 0.5), DVec3::Z, 50.0)
                .expect("floor");
            let depth = g.depth_at_ned(north, east);
            assert!(
                (hit.point_ned_m.z - depth).abs() < 1e-6,
                "at ({north}, {east}): ray {} vs grid {depth}",
                hit.point_ned_m.z
            );
        }
    }
}

/// A collision of the vehicle with the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Where the vehicle's origin was stopped (m, NED).
    pub position_ned_m: DVec3,
    /// What it struck.
    pub surface: Surface,
    /// Unit normal of the surface, pointing out of it towards the vehicle (NED).
    pub normal_ned: DVec3,
    /// Speed into the surface at impact (m/s, positive).
    pub normal_speed_mps: f64,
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
            // that swung in is pushed out by `depenetrate`); normals are wanted even at
            // time 0.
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

    /// Resolves a step from `before` to `after` (NED positions, world velocity of `after`):
    /// if the hull would pass into a surface the vehicle stops on it and keeps only the
    /// velocity along it (an inelastic contact: no penetration, no energy gained). Returns the
    /// corrected position and velocity, and the contact if there was one.
    pub fn resolve(
        &self,
        half_extents_m: DVec3,
        before: DVec3,
        after: DVec3,
        world_from_body: DQuat,
        velocity_ned_mps: DVec3,
    ) -> (DVec3, DVec3, Option<Contact>) {
        let Some((toi, n, surface)) = self.sweep(half_extents_m, before, after, world_from_body)
        else {
            // The translation is free, but a turning hull may still have swung into a surface.
            let p = self.depenetrate(half_extents_m, after, world_from_body);
            if p == after {
                return (after, velocity_ned_mps, None);
            }
            let n = (p - after).normalize_or_zero();
            let into = velocity_ned_mps.dot(n);
            let v = velocity_ned_mps - n * into.min(0.0);
            let surface = self.nearest_surface(half_extents_m, after, world_from_body);
            return (
                p,
                v,
                surface.map(|surface| Contact {
                    position_ned_m: p,
                    surface,
                    normal_ned: n,
                    normal_speed_mps: (-into).max(0.0),
                }),
            );
        };
        let into = velocity_ned_mps.dot(n);
        // Stop at the contact, then slide: what is left of the move, without its part into the
        // surface.
        let contact = before + (after - before) * toi;
        let rest = (after - before) * (1.0 - toi);
        let slide = rest - n * rest.dot(n).min(0.0);
        let slid = match self.sweep(half_extents_m, contact, contact + slide, world_from_body) {
            None => contact + slide,
            Some((t2, _, _)) => contact + slide * t2,
        };
        let v = velocity_ned_mps - n * into.min(0.0);
        (
            self.depenetrate(half_extents_m, slid, world_from_body),
            v,
            Some(Contact {
                position_ned_m: contact,
                surface,
                normal_ned: n,
                normal_speed_mps: (-into).max(0.0),
            }),
        )
    }
}

impl CollisionWorld {
    /// Penetrations of the hull (attitude `world_from_body` at `p`): depth (m) and the unit
    /// normal pushing the hull out, for each collider it overlaps.
    fn penetrations(
        &self,
        half_extents_m: DVec3,
        p: DVec3,
        world_from_body: DQuat,
    ) -> Vec<(f64, DVec3, Surface)> {
        use rapier3d_f64::parry::query::contact;
        use rapier3d_f64::parry::shape::Cuboid;
        let hull = Cuboid::new(half_extents_m);
        let pose = rapier3d_f64::math::Pose::from_parts(p, world_from_body);
        let mut out = Vec::new();
        for &(h, surface) in &self.surfaces {
            let Some(c) = self.colliders.get(h) else {
                continue;
            };
            if let Ok(Some(k)) = contact(c.position(), c.shape(), &pose, &hull, 0.0) {
                if k.dist < 0.0 {
                    // normal1 points out of the collider, towards the hull.
                    out.push((-k.dist, k.normal1, surface));
                }
            }
        }
        out
    }

    /// The surface the hull overlaps most deeply, if any.
    fn nearest_surface(&self, half: DVec3, p: DVec3, q: DQuat) -> Option<Surface> {
        self.penetrations(half, p, q)
            .into_iter()
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|x| x.2)
    }

    /// `p` moved just far enough that the hull, turned by `world_from_body`, overlaps nothing
    /// (a few passes, for a hull wedged between two surfaces).
    pub fn depenetrate(&self, half_extents_m: DVec3, p: DVec3, world_from_body: DQuat) -> DVec3 {
        let mut p = p;
        for _ in 0..4 {
            let pens = self.penetrations(half_extents_m, p, world_from_body);
            if pens.is_empty() {
                break;
            }
            for (depth, n, _) in pens {
                p += n * (depth + 1e-6);
            }
        }
        p
    }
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
        let half = DVec3::new(1.0, 0.2, 0.13);
        // Level, 5 cm above the deep floor at 2.29 m.
        let p = DVec3::new(9.0, 8.0, POOL_DEEP_M - 0.13 - 0.05);
        assert_eq!(w.depenetrate(half, p, DQuat::IDENTITY), p);
        // Pitched 20° nose down, the nose would be 0.34 m below the floor: pushed up.
        let q = DQuat::from_rotation_y(-20f64.to_radians());
        let out = w.depenetrate(half, p, q);
        assert!(out.z < p.z - 0.2, "pushed up: {out}");
        assert!(w.penetrations(half, out, q).is_empty());
        // And resolve reports it as a floor contact though the translation was nil.
        let (pos, _, contact) = w.resolve(half, p, p, q, DVec3::new(0.0, 0.0, 0.1));
        assert_eq!(pos, out);
        let c = contact.expect("a contact");
        assert_eq!(c.surface, Surface::Floor);
        assert!(c.normal_ned.z < -0.99, "normal up: {}", c.normal_ned);
    }
}
