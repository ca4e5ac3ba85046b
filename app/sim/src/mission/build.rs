//! [`MissionSpec::build`]: the `[mission]` table validated, section by section, into a
//! [`Mission`]: the waypoints, the guidance law (built in `law`), the switching rule and the
//! path with its follower.

use super::patterns::{pattern_segments_at, segment_start};
use super::rays::ray_segments;
use super::{
    Mission, MissionKind, MissionSpec, PathMethodName, PathSpec, SwitchingName,
    PATTERN_SWITCH_RADIUS_M,
};
use crate::error::{Fields, InputError};
use crate::guidance::generate::generate;
use crate::guidance::path::Segment;
use crate::guidance::{PathFollower, Switching};
use glam::DVec3;
use std::path::Path;

/// Legs of a path and the speed wanted on each.
type Legs = (Vec<Segment>, Vec<f64>);

impl MissionSpec {
    /// Validates and builds the mission; `start` is the vehicle's initial position (the first
    /// leg runs from it to the first waypoint); `full_rudder_curvature_per_m` is the
    /// vehicle's, the default curvature limit.
    pub fn build(
        &self,
        path: &Path,
        start: DVec3,
        full_rudder_curvature_per_m: f64,
    ) -> Result<Mission, InputError> {
        let f = Fields::new(path).table("mission");
        self.check_kind_fields(&f)?;
        f.positive("speed_mps", self.speed_mps)?;
        f.positive("rate_hz", self.rate_hz)?;
        let points = self.points(&f)?;
        let law = self.law(&f, full_rudder_curvature_per_m)?;
        let switching = self.switching(&f)?;
        let follower = self.follower(&f, &points, start, full_rudder_curvature_per_m, switching)?;
        Ok(Mission {
            follower,
            law,
            period_s: 1.0 / self.rate_hz,
            gains: self.autopilot,
        })
    }

    /// Every kind-specific field the table gives is one its kind uses: an error names the
    /// first that is not and the kinds that use it.
    fn check_kind_fields(&self, f: &Fields) -> Result<(), InputError> {
        use MissionKind::{Box, Figure8, Snake, Waypoints};
        const PATTERNS: &[MissionKind] = &[Box, Snake, Figure8];
        let fields: [(&str, bool, &[MissionKind]); 7] = [
            ("pattern_scale", self.pattern_scale.is_some(), PATTERNS),
            (
                "pattern_origin_m",
                self.pattern_origin_m.is_some(),
                PATTERNS,
            ),
            ("path", self.path.is_some(), &[Waypoints]),
            (
                "leg_from_start",
                self.leg_from_start.is_some(),
                &[Waypoints],
            ),
            ("repeat", self.repeat.is_some(), &[Waypoints]),
            (
                "loiter_radius_m",
                self.loiter_radius_m.is_some(),
                &[Waypoints],
            ),
            ("depth_m", self.depth_m.is_some(), PATTERNS),
        ];
        for (name, given, kinds) in fields {
            if given && !kinds.contains(&self.kind) {
                let names: Vec<String> = kinds
                    .iter()
                    .map(|k| format!("\"{}\"", k.file_name()))
                    .collect();
                let why = match (name, self.kind) {
                    ("loiter_radius_m", Box | Snake | Figure8) => {
                        "a repeating pattern has no end to loiter at".to_string()
                    }
                    ("depth_m", Waypoints) => {
                        "a waypoints mission gives the depth of each waypoint (z_m)".to_string()
                    }
                    _ => format!(
                        "is used by a {} mission only; a \"{}\" mission does not use it (remove it or change kind)",
                        names.join(" or "),
                        self.kind.file_name()
                    ),
                };
                return Err(f.invalid(name, why));
            }
        }
        if self.loiter_clockwise.is_some() && self.loiter_radius_m.is_none() {
            return Err(f.invalid(
                "loiter_clockwise",
                "says which way to loiter, but no loiter_radius_m asks for a loiter",
            ));
        }
        Ok(())
    }

    /// The waypoints of a `waypoints` mission with the speed on the leg to each; none for the
    /// other kinds, which make their own.
    fn points(&self, f: &Fields) -> Result<Vec<(DVec3, f64)>, InputError> {
        if self.kind != MissionKind::Waypoints {
            if !self.waypoints.is_empty() {
                return Err(f.invalid(
                    "waypoints",
                    format!(
                        "a {:?} mission makes its own waypoints; remove [[mission.waypoints]]",
                        self.kind
                    ),
                ));
            }
            return Ok(Vec::new());
        }
        crate::limits::count_within(
            "waypoints",
            self.waypoints.len(),
            crate::limits::MAX_WAYPOINTS,
        )
        .map_err(|m| f.invalid("waypoints", m))?;
        let mut points = Vec::new();
        for (i, w) in self.waypoints.iter().enumerate() {
            let wf = f.table(format!("waypoints[{i}]"));
            for (n, x) in [("x_m", w.x_m), ("y_m", w.y_m), ("z_m", w.z_m)] {
                let max = crate::limits::MAX_START_M;
                wf.in_range(n, x, -max, max, "m")?;
            }
            let speed = match w.speed_mps {
                Some(s) => wf.positive("speed_mps", s)?,
                None => self.speed_mps,
            };
            points.push((DVec3::new(w.x_m, w.y_m, w.z_m), speed));
        }
        if points.len() < 2 {
            return Err(f.invalid(
                "waypoints",
                format!(
                    "a waypoints mission needs at least two waypoints, got {}",
                    points.len()
                ),
            ));
        }
        for i in 1..points.len() {
            let p = points[i].0;
            if (p - points[i - 1].0).length() < 1e-6 {
                return Err(f.invalid(
                    &format!("waypoints[{i}]"),
                    format!(
                        "repeats waypoint {} at ({}, {}, {}): consecutive waypoints must differ",
                        i - 1,
                        p.x,
                        p.y,
                        p.z
                    ),
                ));
            }
        }
        Ok(points)
    }

    /// When to go on to the next segment.
    fn switching(&self, f: &Fields) -> Result<Switching, InputError> {
        match self.switching {
            // Spatial tracking turns before the waypoint when its forerunner, s0 ahead, crosses
            // onto the next path (Magrino 1991 §VI.A.2).
            SwitchingName::TurnBefore => {
                let default = self
                    .s0_m
                    .unwrap_or(PATTERN_SWITCH_RADIUS_M * self.pattern_scale.unwrap_or(1.0));
                Ok(Switching::TurnBefore {
                    radius_m: f.positive_or("switch_radius_m", self.switch_radius_m, default)?,
                })
            }
            SwitchingName::TurnAfter => {
                if self.switch_radius_m.is_some() {
                    return Err(f.invalid("switch_radius_m", "turn-after switching has no radius"));
                }
                Ok(Switching::TurnAfter)
            }
        }
    }

    /// The path and its follower: the rays, the waypoints' legs, or a pool pattern.
    fn follower(
        &self,
        f: &Fields,
        points: &[(DVec3, f64)],
        start: DVec3,
        full_rudder_curvature_per_m: f64,
        switching: Switching,
    ) -> Result<PathFollower, InputError> {
        if self.kind != MissionKind::Rays && !self.rays.is_empty() {
            return Err(f.invalid(
                "rays",
                format!("rays belong to a rays mission, not {:?}", self.kind),
            ));
        }
        match self.kind {
            MissionKind::Rays => {
                let segs = ray_segments(&self.rays, f)?;
                let n = segs.len();
                Ok(PathFollower::new(segs, vec![self.speed_mps; n], switching))
            }
            MissionKind::Waypoints => {
                self.waypoint_follower(f, points, start, full_rudder_curvature_per_m, switching)
            }
            MissionKind::Box | MissionKind::Snake | MissionKind::Figure8 => {
                self.pattern_follower(f, start, switching)
            }
        }
    }

    /// The legs through the waypoints (straight or generated), closed into a loop for a
    /// repeating mission or ended with a loiter circle.
    fn waypoint_follower(
        &self,
        f: &Fields,
        points: &[(DVec3, f64)],
        start: DVec3,
        full_rudder_curvature_per_m: f64,
        switching: Switching,
    ) -> Result<PathFollower, InputError> {
        let from = if self.leg_from_start() {
            start
        } else {
            points[0].0
        };
        let (mut segments, mut speeds) = match &self.path {
            Some(spec) if spec.method != PathMethodName::Straight => {
                self.generated_legs(f, spec, from, points, full_rudder_curvature_per_m)?
            }
            _ => straight_legs(from, points),
        };
        let (first, last) = (points[0], points[points.len() - 1]);
        // The leg that starts at the first waypoint, where a repeat begins again.
        let first_leg = usize::from(self.leg_from_start() && (first.0 - start).length() > 1e-6);
        if self.repeats() {
            if self.loiter_radius_m.is_some() {
                return Err(f.invalid(
                    "loiter_radius_m",
                    "a repeating mission has no end to loiter at",
                ));
            }
            if (first.0 - last.0).length() > 1e-6 {
                segments.push(Segment::Line {
                    from: last.0,
                    to: first.0,
                });
                speeds.push(first.1);
            }
        }
        if let Some(r) = self.loiter_radius_m {
            segments.push(Segment::Circle {
                center: last.0,
                radius_m: f.positive("loiter_radius_m", r)?,
                clockwise: self.loiter_clockwise(),
            });
            speeds.push(last.1);
        }
        let mut follower = PathFollower::new(segments, speeds, switching);
        if self.repeats() {
            follower.loop_to = Some(first_leg);
        }
        Ok(follower)
    }

    /// The path generated through `from` and the waypoints, flown as the polyline through its
    /// samples at the mission's speed.
    fn generated_legs(
        &self,
        f: &Fields,
        spec: &PathSpec,
        from: DVec3,
        points: &[(DVec3, f64)],
        full_rudder_curvature_per_m: f64,
    ) -> Result<Legs, InputError> {
        if self.repeats() {
            return Err(f.invalid(
                "repeat",
                "a generated path does not repeat; use straight legs",
            ));
        }
        let method = spec.method(f.path(), full_rudder_curvature_per_m)?;
        let mut pts: Vec<DVec3> = Vec::new();
        if (points[0].0 - from).length() > 1e-6 {
            pts.push(from);
        }
        pts.extend(points.iter().map(|p| p.0));
        let sampled = generate(&pts, &method, spec.spacing_m)
            .map_err(|e| f.invalid("path", e.to_string()))?;
        let (mut segments, mut speeds) = (Vec::new(), Vec::new());
        for w in sampled.points.windows(2) {
            if (w[1] - w[0]).length() > 1e-9 {
                segments.push(Segment::Line {
                    from: w[0],
                    to: w[1],
                });
                speeds.push(self.speed_mps);
            }
        }
        Ok((segments, speeds))
    }

    /// A pool pattern: a leg from the start to the pattern, then the pattern over and over.
    fn pattern_follower(
        &self,
        f: &Fields,
        start: DVec3,
        switching: Switching,
    ) -> Result<PathFollower, InputError> {
        let depth = f.non_negative("depth_m", self.depth_m.unwrap_or(1.0))?;
        let scale = f.positive("pattern_scale", self.pattern_scale.unwrap_or(1.0))?;
        let origin = self.pattern_origin_m.unwrap_or([0.0, 0.0]);
        f.finite_each("pattern_origin_m", &origin)?;
        let mut pattern = pattern_segments_at(self.kind, depth, scale, origin);
        // The pattern is joined where the vehicle is nearest to it: the loop starts with the
        // segment after the nearest one, reached straight from the start (a start on the
        // pattern flies the rest of its segment). Joining at a fixed first corner could ask
        // for a turn of 160° a few metres from a wall (the box from the pool's default start).
        let distance_m = |seg: &Segment| {
            let along = seg.errors(start).along_m.clamp(0.0, seg.length_m());
            (seg.point_at(along) - start).length()
        };
        // The figure-8 is joined at its first circle's start, as before: both its circles pass
        // through the pool's centre, and which to join there depends on the heading, which a
        // start position does not give.
        let join_nearest = self.kind != MissionKind::Figure8;
        let nearest_m = pattern.iter().map(distance_m).fold(f64::INFINITY, f64::min);
        // Of the segments as near as that (a start on a corner is on two), the one whose end
        // is nearest: a start at a segment's beginning joins there, with no entry leg.
        let to_end_m = |seg: &Segment| (seg.point_at(seg.length_m()) - start).length();
        let nearest = (0..pattern.len())
            .filter(|&k| distance_m(&pattern[k]) <= nearest_m + 1e-6)
            .min_by(|&a, &b| to_end_m(&pattern[a]).total_cmp(&to_end_m(&pattern[b])))
            .unwrap_or(0);
        let first = match join_nearest {
            true => (nearest + 1) % pattern.len().max(1),
            false => 0,
        };
        pattern.rotate_left(first);
        let entry = segment_start(&pattern[0]);
        let from_start = (entry - start).length() > 1e-6;
        let mut segments = Vec::new();
        if from_start {
            segments.push(Segment::Line {
                from: start,
                to: entry,
            });
        }
        segments.extend(pattern);
        let speeds = vec![self.speed_mps; segments.len()];
        let mut follower = PathFollower::new(segments, speeds, switching);
        follower.loop_to = Some(usize::from(from_start));
        Ok(follower)
    }
}

/// Straight legs from `from` through the waypoints (a waypoint where the vehicle already is
/// gives no leg).
fn straight_legs(mut from: DVec3, points: &[(DVec3, f64)]) -> Legs {
    let (mut segments, mut speeds) = (Vec::new(), Vec::new());
    for (p, speed) in points {
        if (*p - from).length() > 1e-6 {
            segments.push(Segment::Line { from, to: *p });
            speeds.push(*speed);
        }
        from = *p;
    }
    (segments, speeds)
}
