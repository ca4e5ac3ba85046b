//! The obstacle avoider (seed 000 III.B.4): "in the event that the vehicle's sensors detect an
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

use crate::error::{check_finite, check_non_negative, InputError};
use crate::guidance::{path::Segment, PathFollower};
use crate::sensors::SensorReadings;
use crate::simulation::MissionRun;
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
        for (f, v) in [
            ("trigger_range_m", self.trigger_range_m),
            ("corridor_m", self.corridor_m),
            ("vertical_corridor_m", self.vertical_corridor_m),
            ("rejoin_m", self.rejoin_m),
        ] {
            check_finite(path, &format!("avoider.{f}"), v, true)?;
        }
        check_non_negative(path, "avoider.clearance_m", self.clearance_m)?;
        check_non_negative(path, "avoider.assumed_length_m", self.assumed_length_m)?;
        if let Some(list) = &self.sonars {
            for (i, n) in list.iter().enumerate() {
                if !sonar_names.contains(n) {
                    return Err(InputError::invalid(
                        path,
                        format!("avoider.sonars[{i}]"),
                        format!("no sonar named `{n}` (sonars: {})", sonar_names.join(", ")),
                    ));
                }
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
    pub fn new(
        spec: AvoiderSpec,
        sonar_specs: &[crate::sensors::SonarSpec],
        beam_m: f64,
    ) -> Avoider {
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
    fn reference<'a>(&'a self, m: &'a MissionRun) -> &'a PathFollower {
        self.reference.as_ref().unwrap_or(&m.mission.follower)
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

    /// Looks at the latest readings and, if due, takes over or hands back `mission`'s path.
    pub fn update(
        &mut self,
        position_ned_m: DVec3,
        readings: &SensorReadings,
        mission: &mut MissionRun,
    ) -> Option<AvoiderEvent> {
        let AvoiderSpec {
            trigger_range_m,
            corridor_m,
            vertical_corridor_m,
            clearance_m,
            assumed_length_m,
            ..
        } = self.spec;
        let reference = self.reference(mission);
        let seg_index = reference.active();
        let seg = *reference.active_segment();
        let (s_vehicle, _, _) = path_coords(&seg, position_ned_m);
        let length = seg.length_m();

        match self.obstacle {
            None => {
                if reference.done() {
                    return None;
                }
                // Echoes on the path ahead.
                let on_path: Vec<(f64, f64, DVec3)> = self
                    .echoes(readings)
                    .filter(|&(range, _)| range <= trigger_range_m)
                    .filter_map(|(_, hit)| {
                        let (s, l, dz) = path_coords(&seg, hit);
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
                let side = self.choose_side(&seg, readings, l0, l1);
                self.obstacle = Some(SeenObstacle {
                    segment: seg_index,
                    along_m: (s0, s1),
                    lateral_m: (l0, l1),
                    side,
                });
                self.reference = Some(mission.mission.follower.clone());
                self.plan(position_ned_m, mission);
                Some(AvoiderEvent::Started {
                    echo_ned_m: echo,
                    side,
                })
            }
            Some(mut ob) => {
                // Widen and lengthen what is known of the obstacle by echoes near it.
                let mut grew = false;
                for (_, hit) in self.echoes(readings).collect::<Vec<_>>() {
                    let (s, l, dz) = path_coords(&seg, hit);
                    let near_along = s >= ob.along_m.0 - 0.5
                        && s <= ob.along_m.1 + assumed_length_m + clearance_m;
                    let near_side =
                        l >= ob.lateral_m.0 - corridor_m && l <= ob.lateral_m.1 + corridor_m;
                    if !(near_along && near_side && dz.abs() <= vertical_corridor_m) {
                        continue;
                    }
                    let before = ob;
                    ob.along_m = (ob.along_m.0.min(s), ob.along_m.1.max(s));
                    ob.lateral_m = (ob.lateral_m.0.min(l), ob.lateral_m.1.max(l));
                    let moved = (ob.along_m.1 - before.along_m.1)
                        .max(before.along_m.0 - ob.along_m.0)
                        .max(if ob.side > 0.0 {
                            ob.lateral_m.1 - before.lateral_m.1
                        } else {
                            before.lateral_m.0 - ob.lateral_m.0
                        });
                    grew |= moved > 0.25;
                }
                self.obstacle = Some(ob);
                if mission.mission.follower.done() {
                    // Past it: the reference path takes over again.
                    if let Some(r) = self.reference.take() {
                        mission.mission.follower = r;
                        mission.mission.law.on_segment_change();
                    }
                    self.obstacle = None;
                    self.waypoints_ned_m.clear();
                    return Some(AvoiderEvent::Rejoined {
                        at_ned_m: position_ned_m,
                    });
                }
                if grew {
                    self.plan(position_ned_m, mission);
                    return Some(AvoiderEvent::Replanned);
                }
                None
            }
        }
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
    fn plan(&mut self, p: DVec3, mission: &mut MissionRun) {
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
        mission.mission.follower = PathFollower::new(segments, vec![speed; n], reference.switching);
        mission.mission.law.on_segment_change();
        self.waypoints_ned_m = pts;
    }
}
