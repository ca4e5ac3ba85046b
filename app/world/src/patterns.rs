//! DYNASIM's Box, Snake and Figure 8 buttons in a world: the pattern started from where the
//! vehicle is ([`MissionSpec::pattern_here`]: its speed through the water and depth), at a
//! depth that keeps the hull clear of the floor along the whole pattern (the NPS pool's floor
//! rises from 2.29 m to 1.07 m at the shallow end, under the patterns' far legs).

use crate::WorldRun;
use dynasim_sim::mission::{pattern_segments, MissionKind, MissionSpec};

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
    let spec = MissionSpec::pattern_here(kind, speed_mps, nav.position_ned_m.z);
    let Some(t) = &w.terrain else {
        return spec;
    };
    // The floor under the pattern as this spec would fly it (its depth and scale).
    let depth_m = spec.depth_m.unwrap_or(nav.position_ned_m.z);
    let floor_m = pattern_segments(kind, depth_m, spec.pattern_scale.unwrap_or(1.0))
        .iter()
        .flat_map(|seg| {
            let n = (seg.length_m() / FLOOR_SAMPLE_M).ceil().max(1.0) as usize;
            (0..=n).map(move |k| seg.point_at(seg.length_m() * k as f64 / n as f64))
        })
        .map(|p| t.depth_at_ned(p.x, p.y))
        .fold(f64::INFINITY, f64::min);
    let capped_m = depth_m.min(floor_m - w.hull_half_m.z - PATTERN_FLOOR_CLEARANCE_M);
    MissionSpec::pattern_here(kind, speed_mps, capped_m)
}
