//! DYNASIM's preprogrammed pool patterns (box, snake, figure-8) as closed loops of segments.

use super::{MissionKind, POOL_LENGTH_M, POOL_WIDTH_M};
use crate::guidance::path::Segment;
use glam::DVec3;

/// The preprogrammed pool patterns at `depth_m`, in the pool frame (x across the width, y
/// along the length), 4 m clear of the walls: closed loops of
/// segments, flown over and over. The box and the snake are straight legs; the figure-8 is two
/// 5 m circles touching at the pool's centre, the first flown clockwise, the second
/// counter-clockwise, so the path is tangent-continuous where they meet.
///
/// `scale` enlarges the pattern horizontally about the pool frame's origin, for vehicles that
/// turn too widely for the real pool (Healey & Lienard's 5.3 m NPS AUV needs about 6×).
pub fn pattern_segments(kind: MissionKind, depth_m: f64, scale: f64) -> Vec<Segment> {
    // Built with the first coordinate along the length, then reflected into the pool frame.
    along_length(kind, depth_m, scale)
        .into_iter()
        .map(reflect)
        .collect()
}

/// Swaps x and y: a reflection, so arcs change direction.
fn reflect(s: Segment) -> Segment {
    let sw = |p: DVec3| DVec3::new(p.y, p.x, p.z);
    match s {
        Segment::Line { from, to } => Segment::Line {
            from: sw(from),
            to: sw(to),
        },
        Segment::Arc {
            center,
            radius_m,
            clockwise,
            start_angle_rad,
            sweep_rad,
        } => Segment::Arc {
            center: sw(center),
            radius_m,
            clockwise: !clockwise,
            start_angle_rad: std::f64::consts::FRAC_PI_2 - start_angle_rad,
            sweep_rad,
        },
        Segment::Circle {
            center,
            radius_m,
            clockwise,
        } => Segment::Circle {
            center: sw(center),
            radius_m,
            clockwise: !clockwise,
        },
    }
}

fn along_length(kind: MissionKind, depth_m: f64, scale: f64) -> Vec<Segment> {
    let (x0, x1) = (4.0, POOL_LENGTH_M - 4.0);
    let (y0, y1) = (4.0, POOL_WIDTH_M - 4.0);
    let p = |x: f64, y: f64| DVec3::new(x * scale, y * scale, depth_m);
    let closed_polygon = |pts: Vec<DVec3>| -> Vec<Segment> {
        (0..pts.len())
            .map(|i| Segment::Line {
                from: pts[i],
                to: pts[(i + 1) % pts.len()],
            })
            .collect()
    };
    match kind {
        MissionKind::Box => closed_polygon(vec![p(x0, y0), p(x1, y0), p(x1, y1), p(x0, y1)]),
        MissionKind::Snake => {
            let n = 4;
            let mut pts = Vec::new();
            for i in 0..n {
                let x = x0 + (x1 - x0) * i as f64 / (n - 1) as f64;
                let (a, b) = if i % 2 == 0 { (y0, y1) } else { (y1, y0) };
                pts.push(p(x, a));
                pts.push(p(x, b));
            }
            closed_polygon(pts)
        }
        MissionKind::Figure8 => {
            let r = 5.0 * scale;
            let c = p(POOL_LENGTH_M / 2.0, POOL_WIDTH_M / 2.0);
            let west = c - DVec3::new(r, 0.0, 0.0);
            let east = c + DVec3::new(r, 0.0, 0.0);
            let pi = std::f64::consts::PI;
            let arc = |center, clockwise, start_angle_rad| Segment::Arc {
                center,
                radius_m: r,
                clockwise,
                start_angle_rad,
                sweep_rad: pi,
            };
            // Half circles, so each arc's along-track distance is unambiguous.
            vec![
                arc(west, true, 0.0),
                arc(west, true, pi),
                arc(east, false, pi),
                arc(east, false, 0.0),
            ]
        }
        MissionKind::Waypoints | MissionKind::Rays => Vec::new(),
    }
}

/// The pattern `kind` at `depth_m`, enlarged by `scale` about the pool frame's origin and then
/// moved so that origin is at `origin_ne_m` (north, east; m): the pattern in open water or a
/// harbor, away from the NED origin.
pub fn pattern_segments_at(
    kind: MissionKind,
    depth_m: f64,
    scale: f64,
    origin_ne_m: [f64; 2],
) -> Vec<Segment> {
    let by = DVec3::new(origin_ne_m[0], origin_ne_m[1], 0.0);
    pattern_segments(kind, depth_m, scale)
        .into_iter()
        .map(|s| s.translated(by))
        .collect()
}

/// Where a segment starts.
pub(super) fn segment_start(s: &Segment) -> DVec3 {
    s.point_at(0.0)
}
