//! DYNASIM's Box, Snake and Figure 8 buttons in a world: the pattern started from where the
//! vehicle is ([`MissionSpec::pattern_here`]: its speed through the water and depth), sized to
//! the vehicle's turning circle and put in the terrain's free water, at a depth that keeps the
//! hull clear of the floor along the whole pattern (the NPS pool's floor rises from 2.29 m to
//! 1.07 m at the shallow end, under the patterns' far legs).
//!
//! In the pool the patterns are the pool's, as DYNASIM's were (a vehicle that turns wider than
//! they do, the REMUS 100 or Healey & Lienard's NPS AUV, flies them as tightly as it can). In
//! the harbor, the bay or open water they are enlarged until their tightest turns, the figure
//! 8's circles, are half again the vehicle's full-rudder turning radius, and centred on the
//! vehicle, or moved to the nearest place round it where the whole pattern has water under it.

use crate::{Terrain, WorldRun};
use dynasim_sim::mission::{MissionKind, MissionSpec, PATTERN_S0_M, POOL_LENGTH_M, POOL_WIDTH_M};
use glam::DVec2;

/// The radius of the patterns' tightest turns at scale 1 (m): the figure 8's circles.
pub const PATTERN_TURN_RADIUS_M: f64 = 5.0;

/// The patterns' tightest turns over the vehicle's full-rudder turning radius.
pub const TURN_MARGIN: f64 = 1.5;

/// The scale the patterns need for a vehicle that turns `turn_radius_m` at full rudder: at
/// least 1 (the pool's own patterns).
pub fn pattern_scale_for(turn_radius_m: f64) -> f64 {
    (TURN_MARGIN * turn_radius_m / PATTERN_TURN_RADIUS_M).max(1.0)
}

/// Water kept between the hull's underside and the floor under a pattern (m): room for the
/// depth the hull loses in a pattern's corners (the NPS AUV III sags some 0.2 m there) and for
/// overshooting a corner over a rising floor.
pub const PATTERN_FLOOR_CLEARANCE_M: f64 = 0.45;

/// Along-path spacing at which the floor under a pattern is looked up (m).
const FLOOR_SAMPLE_M: f64 = 0.25;

/// The pattern `kind` as the console starts it in `w`: from where the vehicle is, at its
/// speed and depth, but no deeper than the shallowest floor under the pattern less the hull's
/// half-height and [`PATTERN_FLOOR_CLEARANCE_M`] (nor shallower than the pattern's minimum).
pub fn pattern_here(w: &WorldRun, kind: MissionKind) -> MissionSpec {
    let nav = w.run.nav_state();
    let speed_mps = nav.velocity_rel_body_mps.x;
    let mut spec = MissionSpec::pattern_here(kind, speed_mps, nav.position_ned_m.z);
    let pool = matches!(w.terrain, Some(Terrain::Pool(_)));
    if !pool {
        let turn_m = w
            .run
            .sim
            .model
            .kinematic
            .map_or(0.0, |k| 1.0 / k.curvature_per_m_at_full_rudder);
        let scale = pattern_scale_for(turn_m);
        let here = DVec2::new(nav.position_ned_m.x, nav.position_ned_m.y);
        let depth_m = spec.depth_m.unwrap_or(nav.position_ned_m.z);
        let centre = free_water(w, here, scale, depth_m).unwrap_or(here);
        let half = DVec2::new(POOL_WIDTH_M, POOL_LENGTH_M) * scale / 2.0;
        let origin = centre - half;
        spec.pattern_scale = Some(scale);
        spec.pattern_origin_m = Some([origin.x, origin.y]);
        spec.s0_m = Some(PATTERN_S0_M * scale);
    }
    let Some(t) = &w.terrain else {
        return spec;
    };
    // The floor under the pattern as this spec would fly it (its depth, scale and place).
    let depth_m = spec.depth_m.unwrap_or(nav.position_ned_m.z);
    let floor_m = spec
        .pattern_path(depth_m)
        .iter()
        .flat_map(|seg| {
            let n = (seg.length_m() / FLOOR_SAMPLE_M).ceil().max(1.0) as usize;
            (0..=n).map(move |k| seg.point_at(seg.length_m() * k as f64 / n as f64))
        })
        .map(|p| t.depth_at_ned(p.x, p.y))
        .fold(f64::INFINITY, f64::min);
    let capped_m = depth_m.min(floor_m - w.hull_half_m.z - PATTERN_FLOOR_CLEARANCE_M);
    let capped = MissionSpec::pattern_here(kind, speed_mps, capped_m);
    spec.depth_m = capped.depth_m;
    spec
}

/// The centre nearest `here` of a pattern at `scale` whose whole footprint (the pool's
/// rectangle enlarged by `scale`) lies over water at least `depth_m` plus the hull and
/// [`PATTERN_FLOOR_CLEARANCE_M`] deep, inside the terrain; `None` if there is none within two
/// footprints (open water is free everywhere).
fn free_water(w: &WorldRun, here: DVec2, scale: f64, depth_m: f64) -> Option<DVec2> {
    let Some(t) = &w.terrain else {
        return Some(here);
    };
    let size = DVec2::new(POOL_WIDTH_M, POOL_LENGTH_M) * scale;
    let need_m = depth_m + w.hull_half_m.z + PATTERN_FLOOR_CLEARANCE_M;
    let free = |c: DVec2| {
        const N: usize = 12;
        (0..=N).all(|i| {
            (0..=N).all(|j| {
                let p = c - size / 2.0
                    + DVec2::new(size.x * i as f64 / N as f64, size.y * j as f64 / N as f64);
                let inside = match t {
                    Terrain::Grid(g) => {
                        (g.y0_m..=g.y0_m + g.height_m()).contains(&p.x)
                            && (g.x0_m..=g.x0_m + g.width_m()).contains(&p.y)
                    }
                    Terrain::Pool(_) => true,
                };
                let d = t.depth_at_ned(p.x, p.y);
                inside && d.is_finite() && d >= need_m
            })
        })
    };
    // Rings of candidate centres a quarter footprint apart, nearest first.
    let step = size.min_element() / 4.0;
    std::iter::once(here)
        .chain((1..=8).flat_map(|ring| {
            let r = step * ring as f64;
            let n = 8 * ring;
            (0..n).map(move |k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                here + DVec2::new(a.cos(), a.sin()) * r
            })
        }))
        .find(|&c| free(c))
}
