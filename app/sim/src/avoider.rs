//! The obstacle avoider (Magrino 1991 §III.B.4): "in the event that the vehicle's sensors detect an
//! obstacle in the planned path of the vehicle, the obstacle avoider generates emergency
//! waypoint information to navigate past the obstacle. The linking of a series of these
//! waypoints are then used instead of the reference path until safely past the obstacle and
//! until the vehicle returns back to the reference path."
//!
//! Ours works in the active segment's own coordinates (along-track `s`, lateral `l` positive to
//! starboard). An echo of a forward-looking sonar counts as an obstacle on the path when it
//! lies ahead of the vehicle on the segment, within `corridor_m` of it sideways and
//! `vertical_corridor_m` up or down, nearer than `trigger_range_m`. The avoider then flies four
//! emergency waypoints: abeam the obstacle's near face on the side that needs the smaller
//! detour (ties go to the side whose sonars see farther), along its flank, past it, and back on
//! the segment. Bottom and surface returns (an echo off a surface facing up or down) are not
//! obstacles. While it flies them every echo near the obstacle widens or lengthens what is
//! known of it, and the waypoints move out when it turns out bigger. When the last emergency
//! waypoint is reached, the reference path takes over again at that point of the segment.

use crate::error::{Fields, InputError};
use crate::guidance::{path::Segment, GuidanceLaw, PathFollower};
use crate::sensors::{SensorReadings, SonarSpec};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_1_SQRT_2;
use std::path::Path;

/// A scenario's `[avoider]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AvoiderSpec {
    /// An echo nearer than this starts an avoidance (m).
    #[serde(default = "default_trigger")]
    pub trigger_range_m: f64,
    /// Sideways distance from the path within which an echo is "on the path" (m).
    #[serde(default = "default_corridor")]
    pub corridor_m: f64,
    /// Vertical distance from the path within which an echo counts (m); keeps the floor and
    /// the surface out.
    #[serde(default = "default_vertical_corridor")]
    pub vertical_corridor_m: f64,
    /// Margin kept between the hull's side and the obstacle's seen edge (m).
    #[serde(default = "default_clearance")]
    pub clearance_m: f64,
    /// How far beyond its farthest echo the obstacle is assumed to reach along the path (m).
    #[serde(default = "default_assumed_length")]
    pub assumed_length_m: f64,
    /// Along-track distance over which the vehicle returns to the path after passing (m).
    #[serde(default = "default_rejoin")]
    pub rejoin_m: f64,
    /// The sonars it listens to, by name; by default those looking ahead (bearing within
    /// ±45°, elevation within ±20°).
    #[serde(default)]
    pub sonars: Option<Vec<String>>,
}

fn default_trigger() -> f64 {
    10.0
}
fn default_corridor() -> f64 {
    3.0
}
fn default_vertical_corridor() -> f64 {
    1.0
}
fn default_clearance() -> f64 {
    1.5
}
fn default_assumed_length() -> f64 {
    1.0
}
fn default_rejoin() -> f64 {
    6.0
}

impl Default for AvoiderSpec {
    fn default() -> Self {
        AvoiderSpec {
            trigger_range_m: default_trigger(),
            corridor_m: default_corridor(),
            vertical_corridor_m: default_vertical_corridor(),
            clearance_m: default_clearance(),
            assumed_length_m: default_assumed_length(),
            rejoin_m: default_rejoin(),
            sonars: None,
        }
    }
}

impl AvoiderSpec {
    /// Checks the values against the sonar names; errors name `avoider.<field>` of `path`.
    pub fn validate(&self, path: &Path, sonar_names: &[String]) -> Result<(), InputError> {
        let f = Fields::new(path).table("avoider");
        f.positive("trigger_range_m", self.trigger_range_m)?;
        f.positive("corridor_m", self.corridor_m)?;
        f.positive("vertical_corridor_m", self.vertical_corridor_m)?;
        f.positive("rejoin_m", self.rejoin_m)?;
        f.non_negative("clearance_m", self.clearance_m)?;
        f.non_negative("assumed_length_m", self.assumed_length_m)?;
        for (i, n) in self.sonars.iter().flatten().enumerate() {
            if !sonar_names.contains(n) {
                return Err(f.invalid(
                    &format!("sonars[{i}]"),
                    format!("no sonar named `{n}` (sonars: {})", sonar_names.join(", ")),
                ));
            }
        }
        Ok(())
    }
}

/// What is known of the obstacle being avoided, in the coordinates of the reference segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenObstacle {
    /// Index of the reference segment.
    pub segment: usize,
    /// Nearest and farthest echo along the segment (m).
    pub along_m: (f64, f64),
    /// Leftmost and rightmost echo (m, positive to starboard).
    pub lateral_m: (f64, f64),
    /// The side passed on: +1 starboard, −1 port.
    pub side: f64,
}

/// What the avoider did this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AvoiderEvent {
    /// An obstacle on the path: emergency waypoints take over.
    Started {
        /// The first echo (m, NED).
        echo_ned_m: DVec3,
        /// The side: +1 starboard, −1 port.
        side: f64,
    },
    /// The obstacle turned out bigger: the emergency waypoints moved.
    Replanned,
    /// Past the obstacle and back on the reference path.
    Rejoined {
        /// Where (m, NED).
        at_ned_m: DVec3,
    },
}

/// The avoider of one run.
#[derive(Debug, Clone)]
pub struct Avoider {
    /// Its settings.
    pub spec: AvoiderSpec,
    /// Indices of the sonars it listens to.
    pub sonars: Vec<usize>,
    /// The reference path, set aside while emergency waypoints fly.
    reference: Option<PathFollower>,
    /// The obstacle being avoided.
    pub obstacle: Option<SeenObstacle>,
    /// Half the vehicle's beam (m).
    half_beam_m: f64,
    /// The emergency waypoints in force (m, NED), for display.
    pub waypoints_ned_m: Vec<DVec3>,
}

/// Unit tangent and starboard normal (horizontal) of a segment at `s`.
fn frame_at(seg: &Segment, s: f64) -> (DVec3, DVec3) {
    let (sc, cc) = seg.course_at(s).sin_cos();
    (DVec3::new(cc, sc, 0.0), DVec3::new(-sc, cc, 0.0))
}

/// Along-track and lateral coordinates of `p` on `seg`, and its height offset from the path.
fn path_coords(seg: &Segment, p: DVec3) -> (f64, f64, f64) {
    let e = seg.errors(p);
    let on = seg.point_at(e.along_m);
    let (_, n) = frame_at(seg, e.along_m);
    (e.along_m, (p - on).dot(n), p.z - on.z)
}

impl Avoider {
    /// An avoider listening to `spec.sonars` (or the forward-looking ones of `sonar_specs`).
    pub fn new(spec: AvoiderSpec, sonar_specs: &[SonarSpec], beam_m: f64) -> Avoider {
        let sonars = sonar_specs
            .iter()
            .enumerate()
            .filter(|(_, s)| match &spec.sonars {
                Some(list) => list.contains(&s.name),
                None => {
                    crate::math::wrap_pi(s.bearing_deg.to_radians()).abs() <= 45f64.to_radians()
                        && s.elevation_deg.abs() <= 20.0
                }
            })
            .map(|(i, _)| i)
            .collect();
        Avoider {
            spec,
            sonars,
            reference: None,
            obstacle: None,
            half_beam_m: 0.5 * beam_m,
            waypoints_ned_m: Vec::new(),
        }
    }

    /// The reference path's segments while emergency waypoints fly (for display).
    pub fn reference_segments(&self) -> Option<&[Segment]> {
        self.reference.as_ref().map(|r| r.segments.as_slice())
    }

    /// Whether emergency waypoints are in force.
    pub fn avoiding(&self) -> bool {
        self.reference.is_some()
    }

    /// The reference path: the mission's follower, or the one set aside while avoiding.
    fn reference<'a>(&'a self, follower: &'a PathFollower) -> &'a PathFollower {
        self.reference.as_ref().unwrap_or(follower)
    }

    /// Echoes of the listened sonars (m, NED) with their ranges, but for bottom and surface
    /// returns (surfaces facing within 45° of up or down: the floor, a slope, the surface).
    fn echoes<'a>(&'a self, r: &'a SensorReadings) -> impl Iterator<Item = (f64, DVec3)> + 'a {
        self.sonars
            .iter()
            .filter_map(|&i| r.sonars.get(i))
            .filter(|s| s.normal_ned.is_some_and(|n| n.z.abs() < FRAC_1_SQRT_2))
            .filter_map(|s| Some((s.range_m?, s.hit_ned_m?)))
    }

    /// Looks at the latest readings and, if due, takes over or hands back the mission's path:
    /// `follower` is the path the mission flies (the reference, or the emergency waypoints
    /// while avoiding), `law` its guidance law, told whenever the path is swapped.
    pub fn update(
        &mut self,
        position_ned_m: DVec3,
        readings: &SensorReadings,
        follower: &mut PathFollower,
        law: &mut dyn GuidanceLaw,
    ) -> Option<AvoiderEvent> {
        let reference = self.reference(follower);
        let (seg_index, seg, done) = (
            reference.active(),
            *reference.active_segment(),
            reference.done(),
        );
        match self.obstacle {
            None if done => None,
            None => self.start(position_ned_m, readings, seg_index, &seg, follower, law),
            Some(ob) => self.avoid(position_ned_m, readings, ob, &seg, follower, law),
        }
    }

    /// Starts an avoidance if an echo lies on segment `seg_index` ahead of the vehicle.
    fn start(
        &mut self,
        position_ned_m: DVec3,
        readings: &SensorReadings,
        seg_index: usize,
        seg: &Segment,
        follower: &mut PathFollower,
        law: &mut dyn GuidanceLaw,
    ) -> Option<AvoiderEvent> {
        let AvoiderSpec {
            trigger_range_m,
            corridor_m,
            vertical_corridor_m,
            ..
        } = self.spec;
        let (s_vehicle, _, _) = path_coords(seg, position_ned_m);
        let length = seg.length_m();
        // Echoes on the path ahead.
        let on_path: Vec<(f64, f64, DVec3)> = self
            .echoes(readings)
            .filter(|&(range, _)| range <= trigger_range_m)
            .filter_map(|(_, hit)| {
                let (s, l, dz) = path_coords(seg, hit);
                (s > s_vehicle
                    && s < length
                    && l.abs() <= corridor_m
                    && dz.abs() <= vertical_corridor_m)
                    .then_some((s, l, hit))
            })
            .collect();
        let first = on_path.iter().min_by(|a, b| a.0.total_cmp(&b.0))?;
        let echo = first.2;
        let (mut s0, mut s1, mut l0, mut l1) = (first.0, first.0, first.1, first.1);
        for &(s, l, _) in &on_path {
            s0 = s0.min(s);
            s1 = s1.max(s);
            l0 = l0.min(l);
            l1 = l1.max(l);
        }
        let side = self.choose_side(seg, readings, l0, l1);
        self.obstacle = Some(SeenObstacle {
            segment: seg_index,
            along_m: (s0, s1),
            lateral_m: (l0, l1),
            side,
        });
        self.reference = Some(follower.clone());
        self.plan(position_ned_m, follower, law);
        Some(AvoiderEvent::Started {
            echo_ned_m: echo,
            side,
        })
    }

    /// While avoiding `ob`: learns more of it from the echoes near it, moves the emergency
    /// waypoints out when it turns out bigger, and hands the path back once they are flown.
    fn avoid(
        &mut self,
        position_ned_m: DVec3,
        readings: &SensorReadings,
        mut ob: SeenObstacle,
        seg: &Segment,
        follower: &mut PathFollower,
        law: &mut dyn GuidanceLaw,
    ) -> Option<AvoiderEvent> {
        let mut grew = false;
        for (_, hit) in self.echoes(readings).collect::<Vec<_>>() {
            grew |= self.widen(&mut ob, path_coords(seg, hit));
        }
        self.obstacle = Some(ob);
        if follower.done() {
            // Past it: the reference path takes over again.
            if let Some(r) = self.reference.take() {
                *follower = r;
                law.on_segment_change();
            }
            self.obstacle = None;
            self.waypoints_ned_m.clear();
            return Some(AvoiderEvent::Rejoined {
                at_ned_m: position_ned_m,
            });
        }
        if grew {
            self.plan(position_ned_m, follower, law);
            return Some(AvoiderEvent::Replanned);
        }
        None
    }

    /// Widens and lengthens `ob` by an echo at path coordinates `(s, l, dz)` if it lies near
    /// it; whether the side passed on or the length grew by more than a quarter metre.
    fn widen(&self, ob: &mut SeenObstacle, (s, l, dz): (f64, f64, f64)) -> bool {
        let spec = &self.spec;
        let near_along =
            s >= ob.along_m.0 - 0.5 && s <= ob.along_m.1 + spec.assumed_length_m + spec.clearance_m;
        let near_side =
            l >= ob.lateral_m.0 - spec.corridor_m && l <= ob.lateral_m.1 + spec.corridor_m;
        if !(near_along && near_side && dz.abs() <= spec.vertical_corridor_m) {
            return false;
        }
        let before = *ob;
        ob.along_m = (ob.along_m.0.min(s), ob.along_m.1.max(s));
        ob.lateral_m = (ob.lateral_m.0.min(l), ob.lateral_m.1.max(l));
        let moved = (ob.along_m.1 - before.along_m.1)
            .max(before.along_m.0 - ob.along_m.0)
            .max(if ob.side > 0.0 {
                ob.lateral_m.1 - before.lateral_m.1
            } else {
                before.lateral_m.0 - ob.lateral_m.0
            });
        moved > 0.25
    }

    /// The side needing the smaller detour; within half a metre, the side whose sonars see
    /// farther.
    fn choose_side(&self, seg: &Segment, r: &SensorReadings, l0: f64, l1: f64) -> f64 {
        let (starboard_need, port_need) = (l1, -l0);
        if (starboard_need - port_need).abs() > 0.5 {
            return if starboard_need < port_need {
                1.0
            } else {
                -1.0
            };
        }
        // Free distance seen on each side: the nearest lateral echo of any sonar.
        let mut free = [f64::INFINITY, f64::INFINITY];
        for s in r.sonars.iter() {
            let (Some(range), Some(hit)) = (s.range_m, s.hit_ned_m) else {
                continue;
            };
            let (_, l, _) = path_coords(seg, hit);
            let k = usize::from(l > 0.0);
            if l.abs() > 0.5 {
                free[k] = free[k].min(range);
            }
        }
        if free[1] >= free[0] {
            1.0
        } else {
            -1.0
        }
    }

    /// Emergency waypoints from `p` past the obstacle and back onto the segment.
    fn plan(&mut self, p: DVec3, follower: &mut PathFollower, law: &mut dyn GuidanceLaw) {
        let (Some(ob), Some(reference)) = (self.obstacle, self.reference.as_ref()) else {
            return;
        };
        let seg = reference.segments[ob.segment];
        let spec = &self.spec;
        let margin = spec.clearance_m + self.half_beam_m;
        let offset = if ob.side > 0.0 {
            ob.lateral_m.1 + margin
        } else {
            ob.lateral_m.0 - margin
        };
        let length = seg.length_m();
        let s_in = (ob.along_m.0 - margin).max(0.0);
        let s_past = (ob.along_m.1 + spec.assumed_length_m + margin).min(length);
        let s_back = (s_past + spec.rejoin_m).min(length);
        let at = |s: f64, l: f64| {
            let (_, n) = frame_at(&seg, s);
            seg.point_at(s) + n * l
        };
        let (s_vehicle, _, _) = path_coords(&seg, p);
        let mut pts = vec![p];
        if s_in > s_vehicle + 0.5 {
            pts.push(at(s_in, offset));
        }
        pts.push(at(s_past, offset));
        pts.push(at(s_back, 0.0));
        let segments: Vec<Segment> = pts
            .windows(2)
            .map(|w| Segment::Line {
                from: w[0],
                to: w[1],
            })
            .collect();
        let speed = reference.speed_mps();
        let n = segments.len();
        *follower = PathFollower::new(segments, vec![speed; n], reference.switching);
        law.on_segment_change();
        self.waypoints_ned_m = pts;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::path::PathErrors;
    use crate::guidance::{GuidanceOutput, NavState, Switching};
    use crate::sensors::{default_sonars, SonarReading};

    /// A law that only counts how often it is told of a new path.
    #[derive(Debug, Default, Clone)]
    struct CountingLaw {
        changes: usize,
    }

    impl GuidanceLaw for CountingLaw {
        fn name(&self) -> &'static str {
            "counting"
        }
        fn update(&mut self, _: &NavState, e: &PathErrors, _: &Segment, _: f64) -> GuidanceOutput {
            GuidanceOutput {
                heading_rad: None,
                pitch_rad: None,
                depth_m: None,
                curvature_per_m: None,
                speed_mps: None,
                errors: *e,
                los_point_ned_m: None,
                forerunner_ned_m: None,
            }
        }
        fn on_segment_change(&mut self) {
            self.changes += 1;
        }
    }

    /// The vehicle, 5 m along a path that runs 40 m north at 1 m depth, then east.
    const AT: DVec3 = DVec3::new(5.0, 0.0, 1.0);
    /// A wall facing back along the path (south).
    const WALL: DVec3 = DVec3::new(-1.0, 0.0, 0.0);

    fn reference() -> PathFollower {
        let (a, b, c) = (
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(40.0, 0.0, 1.0),
            DVec3::new(40.0, 20.0, 1.0),
        );
        PathFollower::new(
            vec![
                Segment::Line { from: a, to: b },
                Segment::Line { from: b, to: c },
            ],
            vec![0.6, 0.6],
            Switching::TurnBefore { radius_m: 4.0 },
        )
    }

    /// DYNASIM's five sonars (1 ahead, 2 and 3 at 30° to port and starboard, 4 down, 5 astern)
    /// on a 0.4 m beam hull, with the default settings (trigger 10 m, corridor 3 m, vertical
    /// corridor 1 m, clearance 1.5 m, assumed length 1 m, rejoin 6 m).
    fn avoider() -> Avoider {
        Avoider::new(AvoiderSpec::default(), &default_sonars(), 0.4)
    }

    /// Readings with these sonars (by index) echoing off `hit` on a surface facing `normal`,
    /// seen from the vehicle at `AT`.
    fn readings(echoes: &[(usize, DVec3, DVec3)]) -> SensorReadings {
        let mut sonars = vec![SonarReading::default(); 5];
        for &(i, hit, normal) in echoes {
            sonars[i] = SonarReading {
                range_m: Some((hit - AT).length()),
                hit_ned_m: Some(hit),
                normal_ned: Some(normal),
                axis_ned: (AT, (hit - AT).normalize()),
                at_s: 0.0,
            };
        }
        SensorReadings {
            sonars,
            ..SensorReadings::default()
        }
    }

    /// An obstacle whose echoes lie 0.8 m and 1.6 m to one side (`sign` +1 starboard, −1
    /// port) of the path, 12 m along it.
    fn obstacle_to(sign: f64) -> SensorReadings {
        let near = if sign > 0.0 { 2 } else { 1 };
        readings(&[
            (0, DVec3::new(12.0, 0.8 * sign, 1.0), WALL),
            (near, DVec3::new(12.2, 1.6 * sign, 1.0), WALL),
        ])
    }

    #[test]
    fn default_spec_is_what_an_empty_table_reads() {
        let spec: AvoiderSpec = toml::from_str("").unwrap();
        assert_eq!(AvoiderSpec::default(), spec);
    }

    #[test]
    fn an_echo_ahead_on_the_segment_brings_waypoints_round_the_side_needing_less_detour() {
        for sign in [1.0, -1.0] {
            let (mut a, mut follower, mut law) = (avoider(), reference(), CountingLaw::default());
            let event = a.update(AT, &obstacle_to(sign), &mut follower, &mut law);
            // The obstacle reaches 0.8 m into the path from one side: passing on the other
            // side needs 0.8 m + margin, on its own side 1.6 m + margin.
            assert_eq!(
                event,
                Some(AvoiderEvent::Started {
                    echo_ned_m: DVec3::new(12.0, 0.8 * sign, 1.0),
                    side: -sign,
                })
            );
            assert!(a.avoiding());
            assert_eq!(
                a.reference_segments(),
                Some(reference().segments.as_slice())
            );
            assert_eq!(law.changes, 1, "the law hears of the new path");
            // From the vehicle, abeam the near face, past the far face, back on the path.
            let margin = 1.5 + 0.2;
            let expected = [
                AT,
                DVec3::new(12.0 - margin, (0.8 - margin) * sign, 1.0),
                DVec3::new(12.2 + 1.0 + margin, (0.8 - margin) * sign, 1.0),
                DVec3::new(12.2 + 1.0 + margin + 6.0, 0.0, 1.0),
            ];
            assert_eq!(a.waypoints_ned_m.len(), expected.len());
            for (got, want) in a.waypoints_ned_m.iter().zip(expected) {
                assert!((*got - want).length() < 1e-9, "{got} vs {want}");
            }
            // The mission now flies the emergency waypoints, on the far side of the obstacle.
            assert_eq!(follower.segments.len(), 3);
            assert_eq!(follower.segments[0].point_at(0.0), AT);
            for p in &a.waypoints_ned_m[1..3] {
                assert!(p.y * sign < 0.0, "passes on the other side: {p}");
            }
        }
    }

    #[test]
    fn on_a_centred_obstacle_the_side_whose_sonars_see_farther_is_taken() {
        for sign in [1.0, -1.0] {
            // Sonar 2 (port) or 3 (starboard) sees a wall 3.5 m to that side, off the corridor.
            let side_sonar = if sign > 0.0 { 2 } else { 1 };
            let r = readings(&[
                (0, DVec3::new(12.0, 0.0, 1.0), WALL),
                (
                    side_sonar,
                    DVec3::new(8.0, 3.5 * sign, 1.0),
                    DVec3::Y * -sign,
                ),
            ]);
            let (mut a, mut follower, mut law) = (avoider(), reference(), CountingLaw::default());
            let event = a.update(AT, &r, &mut follower, &mut law);
            assert!(
                matches!(event, Some(AvoiderEvent::Started { side, .. }) if side == -sign),
                "away from the wall: {event:?}"
            );
        }
    }

    #[test]
    fn echoes_off_the_corridor_behind_out_of_range_or_unheard_are_ignored() {
        let cases = [
            ("beside the corridor", 0, DVec3::new(12.0, 3.5, 1.0)),
            ("behind the vehicle", 0, DVec3::new(3.0, 0.5, 1.0)),
            ("beyond the trigger range", 0, DVec3::new(20.0, 0.5, 1.0)),
            ("above the path", 0, DVec3::new(12.0, 0.5, -0.5)),
            ("below the path", 0, DVec3::new(12.0, 0.5, 2.5)),
            ("from the downward sonar", 3, DVec3::new(12.0, 0.0, 1.0)),
        ];
        for (what, sonar, hit) in cases {
            let (mut a, mut follower, mut law) = (avoider(), reference(), CountingLaw::default());
            let event = a.update(
                AT,
                &readings(&[(sonar, hit, WALL)]),
                &mut follower,
                &mut law,
            );
            assert_eq!(event, None, "an echo {what} is no obstacle on the path");
            assert_eq!(follower, reference(), "{what}: the path stays");
            assert!(!a.avoiding() && law.changes == 0, "{what}");
        }
    }

    #[test]
    fn bottom_and_surface_returns_are_ignored_by_their_normal() {
        let on_path = DVec3::new(12.0, 0.0, 1.0);
        let slope = DVec3::new(40f64.to_radians().sin(), 0.0, -40f64.to_radians().cos());
        for (what, normal) in [
            ("the floor", DVec3::new(0.0, 0.0, -1.0)),
            ("the surface", DVec3::new(0.0, 0.0, 1.0)),
            ("a slope 40° from level", slope),
        ] {
            let (mut a, mut follower, mut law) = (avoider(), reference(), CountingLaw::default());
            let event = a.update(
                AT,
                &readings(&[(0, on_path, normal)]),
                &mut follower,
                &mut law,
            );
            assert_eq!(event, None, "{what} is not an obstacle");
            assert_eq!(follower, reference());
        }
        // The same echo off a wall is one.
        let (mut a, mut follower, mut law) = (avoider(), reference(), CountingLaw::default());
        let event = a.update(
            AT,
            &readings(&[(0, on_path, WALL)]),
            &mut follower,
            &mut law,
        );
        assert!(matches!(event, Some(AvoiderEvent::Started { .. })));
    }

    #[test]
    fn after_passing_the_vehicle_rejoins_the_reference_segment() {
        let (mut a, mut follower, mut law) = (avoider(), reference(), CountingLaw::default());
        a.update(AT, &obstacle_to(1.0), &mut follower, &mut law);
        let waypoints = a.waypoints_ned_m.clone();
        let quiet = readings(&[]);
        // Fly the emergency waypoints as the mission would: the follower first, then the avoider.
        for (k, &p) in waypoints.iter().enumerate().skip(1) {
            follower.update(p);
            let event = a.update(p, &quiet, &mut follower, &mut law);
            if k + 1 < waypoints.len() {
                assert_eq!(event, None, "still avoiding at waypoint {k}");
                assert!(a.avoiding());
            } else {
                assert_eq!(event, Some(AvoiderEvent::Rejoined { at_ned_m: p }));
            }
        }
        assert!(!a.avoiding() && a.obstacle.is_none() && a.waypoints_ned_m.is_empty());
        assert_eq!(follower, reference(), "the reference path takes over again");
        assert_eq!(law.changes, 2);
        // Back on the first segment, past the obstacle, on its line.
        let end = waypoints[waypoints.len() - 1];
        let (e, _) = follower.update(end);
        assert_eq!(follower.active(), 0);
        assert!(e.cross_m.abs() < 1e-9 && e.along_m > 12.2 + 1.0, "{e:?}");
    }

    #[test]
    fn an_obstacle_that_turns_out_bigger_moves_the_waypoints_out() {
        let (mut a, mut follower, mut law) = (avoider(), reference(), CountingLaw::default());
        a.update(AT, &obstacle_to(1.0), &mut follower, &mut law);
        let before = a.waypoints_ned_m[1];
        // An echo inside what is known changes nothing.
        let inside = readings(&[(0, DVec3::new(12.1, 1.0, 1.0), WALL)]);
        assert_eq!(a.update(AT, &inside, &mut follower, &mut law), None);
        assert_eq!(a.waypoints_ned_m[1], before);
        // One 0.6 m further into the path moves them 0.6 m further to port.
        let wider = readings(&[(0, DVec3::new(12.5, 0.2, 1.0), WALL)]);
        assert_eq!(
            a.update(AT, &wider, &mut follower, &mut law),
            Some(AvoiderEvent::Replanned)
        );
        let after = a.waypoints_ned_m[1];
        assert!(
            (after.y - (before.y - 0.6)).abs() < 1e-9,
            "{before} → {after}"
        );
        assert_eq!(law.changes, 2);
    }
}
