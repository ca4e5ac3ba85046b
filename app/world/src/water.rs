//! The terrain's water: a scenario's start must lie in it, and its mission must not send the
//! vehicle out of the terrain.
//!
//! - The start (`[initial]`, when the file gives a position) must be in the water: inside the
//!   pool's walls or the grid's extent, not above the surface (z ≥ 0) and not below the floor
//!   there (nor on land).
//! - A mission's points (`[[mission.waypoints]]`, the points of `[[mission.rays]]`, a pool
//!   pattern's corners and its `depth_m`), in `[mission]` and in each command's
//!   `mission_start`, must lie in the terrain's box: inside its horizontal extent, from the
//!   surface down to its deepest water. A point outside that box cannot be reached at all: the
//!   vehicle would press against a wall or the floor until the run ends. A point inside the box
//!   but under the floor where it lies is allowed: a survey line at a fixed depth may clip a
//!   shoal, and meeting the floor there is a contact the run logs.

use crate::terrain::Terrain;
use dynasim_sim::error::{Fields, InputError};
use dynasim_sim::guidance::path::Segment;
use dynasim_sim::mission::{MissionSpec, RaySpec};
use dynasim_sim::Scenario;
use glam::DVec3;

/// The terrain's horizontal extent and depth, for messages.
struct Extent<'a> {
    /// "the NPS pool", "the harbor grid", ...
    name: &'a str,
    /// North (NED x) from, to (m).
    x_m: (f64, f64),
    /// East (NED y) from, to (m).
    y_m: (f64, f64),
    /// Its deepest water (m).
    deepest_m: f64,
}

fn extent<'a>(terrain: &Terrain, name: &'a str) -> Extent<'a> {
    match terrain {
        Terrain::Pool(_) => Extent {
            name,
            x_m: (0.0, dynasim_sim::mission::POOL_WIDTH_M),
            y_m: (0.0, dynasim_sim::mission::POOL_LENGTH_M),
            deepest_m: crate::pool::POOL_DEEP_M,
        },
        Terrain::Grid(g) => Extent {
            name,
            x_m: (g.y0_m, g.y0_m + g.height_m()),
            y_m: (g.x0_m, g.x0_m + g.width_m()),
            deepest_m: -g.range_m().0,
        },
    }
}

impl Extent<'_> {
    /// `x_m` and `y_m` of the table `f` inside the extent.
    fn horizontal(&self, f: &Fields, p: DVec3) -> Result<(), InputError> {
        for (field, axis, v, (lo, hi)) in [("x_m", "x", p.x, self.x_m), ("y_m", "y", p.y, self.y_m)]
        {
            if !(lo..=hi).contains(&v) {
                return Err(f.invalid(
                    field,
                    format!(
                        "{v} m is outside {} ({axis} from {lo} to {hi} m)",
                        self.name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A depth `z` (field `field` of `f`) below the surface.
    fn below_surface(&self, f: &Fields, field: &str, z: f64) -> Result<(), InputError> {
        if z < 0.0 {
            return Err(f.invalid(
                field,
                format!(
                    "{z} m is above the water surface of {} (z is depth: 0 at the surface, positive down)",
                    self.name
                ),
            ));
        }
        Ok(())
    }

    /// A mission point (fields `x_m`, `y_m` and `z_m` of `f`) in the terrain's box.
    fn point(&self, f: &Fields, p: DVec3) -> Result<(), InputError> {
        self.horizontal(f, p)?;
        self.depth(f, "z_m", p.z)
    }

    /// A mission depth in the terrain's box.
    fn depth(&self, f: &Fields, field: &str, z: f64) -> Result<(), InputError> {
        self.below_surface(f, field, z)?;
        if z > self.deepest_m {
            return Err(f.invalid(
                field,
                format!(
                    "{z} m is below the deepest water of {} ({:.2} m), out of the vehicle's reach",
                    self.name, self.deepest_m
                ),
            ));
        }
        Ok(())
    }
}

/// Checks the scenario's start and missions against the terrain `name`d in messages ("the NPS
/// pool", ...); the start only when the file gives a position (the terrain's default start is
/// in its water).
pub fn check(scenario: &Scenario, terrain: &Terrain, name: &str) -> Result<(), InputError> {
    let e = extent(terrain, name);
    let top = Fields::new(&scenario.path);
    if scenario.position_given() {
        let f = top.table("initial");
        let p = scenario.initial_state.position_ned_m;
        e.horizontal(&f, p)?;
        e.below_surface(&f, "z_m", p.z)?;
        let floor = terrain.depth_at_ned(p.x, p.y);
        if floor <= 0.0 {
            return Err(f.invalid_table(format!(
                "x_m = {}, y_m = {} is on land in {} (the ground stands {:.2} m above the water there)",
                p.x, p.y, e.name, -floor
            )));
        }
        if p.z > floor {
            return Err(f.invalid(
                "z_m",
                format!(
                    "{} m is below the floor of {}, {floor:.2} m deep at x {} m, y {} m",
                    p.z, e.name, p.x, p.y
                ),
            ));
        }
    }
    if let Some(m) = &scenario.spec.mission {
        mission(&e, &top.table("mission"), m)?;
    }
    for (k, c) in scenario.spec.commands.iter().enumerate() {
        if let Some(m) = &c.mission_start {
            mission(&e, &top.table(format!("commands[{k}].mission_start")), m)?;
        }
    }
    Ok(())
}

/// A mission's points in the terrain's box; `f` is its table.
fn mission(e: &Extent, f: &Fields, m: &MissionSpec) -> Result<(), InputError> {
    for (i, w) in m.waypoints.iter().enumerate() {
        e.point(
            &f.table(format!("waypoints[{i}]")),
            DVec3::new(w.x_m, w.y_m, w.z_m),
        )?;
    }
    for (i, r) in m.rays.iter().enumerate() {
        let (RaySpec::Line { x_m, y_m, z_m, .. }
        | RaySpec::HalfLine { x_m, y_m, z_m, .. }
        | RaySpec::Circle { x_m, y_m, z_m, .. }
        | RaySpec::Curve { x_m, y_m, z_m, .. }) = r;
        e.point(&f.table(format!("rays[{i}]")), DVec3::new(*x_m, *y_m, *z_m))?;
    }
    if m.kind.is_pattern() {
        let depth = m.depth_m.unwrap_or(1.0);
        e.depth(f, "depth_m", depth)?;
        let scale = m.pattern_scale.unwrap_or(1.0);
        for s in m.pattern_path(depth) {
            let (lo, hi) = match s {
                Segment::Line { from, to } => (from.min(to), from.max(to)),
                Segment::Arc {
                    center, radius_m, ..
                }
                | Segment::Circle {
                    center, radius_m, ..
                } => (center - radius_m, center + radius_m),
            };
            for corner in [lo, hi] {
                if e.horizontal(f, corner).is_err() {
                    return Err(f.invalid(
                        "pattern_scale",
                        format!(
                            "the {:?} pattern at scale {scale} reaches ({:.2}, {:.2}) m, outside {} (x from {} to {} m, y from {} to {} m)",
                            m.kind, corner.x, corner.y, e.name, e.x_m.0, e.x_m.1, e.y_m.0, e.y_m.1
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
