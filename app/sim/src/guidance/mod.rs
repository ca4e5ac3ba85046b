//! Guidance: from where the vehicle is and the reference path to what it should steer.
//!
//! Each law is one type behind [`GuidanceLaw`]; a [`PathFollower`] holds the path, the active
//! segment and the switching rule, and hands each law the errors on the active segment.

pub mod cross_track;
pub mod generate;
pub mod los;
pub mod path;
pub mod point_mass;
pub mod spatial;

use glam::DVec3;
use path::{PathErrors, Segment};

/// What guidance knows of the vehicle (the navigator's estimate; today the true state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavState {
    /// Position (m, NED).
    pub position_ned_m: DVec3,
    /// Velocity over ground (m/s, NED).
    pub velocity_ned_mps: DVec3,
    /// Roll, pitch, yaw (rad).
    pub euler_rad: (f64, f64, f64),
    /// Body velocities relative to the water `[u, v, w]` (m/s).
    pub velocity_rel_body_mps: DVec3,
}

impl NavState {
    /// Course over ground (rad).
    pub fn course_rad(&self) -> f64 {
        self.velocity_ned_mps.y.atan2(self.velocity_ned_mps.x)
    }

    /// Hydrodynamic sideslip `β = atan2(v_r, u_r)` (rad).
    pub fn sideslip_rad(&self) -> f64 {
        let v = self.velocity_rel_body_mps;
        if v.x.abs() < 1e-6 && v.y.abs() < 1e-6 {
            0.0
        } else {
            v.y.atan2(v.x)
        }
    }

    /// Angle of attack `α = atan2(w_r, u_r)` (rad).
    pub fn angle_of_attack_rad(&self) -> f64 {
        let v = self.velocity_rel_body_mps;
        if v.x.abs() < 1e-6 && v.z.abs() < 1e-6 {
            0.0
        } else {
            v.z.atan2(v.x)
        }
    }
}

/// What a guidance law asks of the autopilots, plus its internals for logging.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceOutput {
    /// Desired heading (rad), when the law steers by heading.
    pub heading_rad: Option<f64>,
    /// Desired pitch (rad), when the law steers in the vertical plane.
    pub pitch_rad: Option<f64>,
    /// Desired depth (m), when the law leaves the vertical plane to a depth autopilot.
    pub depth_m: Option<f64>,
    /// Commanded horizontal curvature (1/m, positive to starboard), for laws that steer by
    /// curvature (spatial tracking, cross-track).
    pub curvature_per_m: Option<f64>,
    /// Desired speed through the water (m/s), when the law sets it (cross-track does); the
    /// mission's speed otherwise.
    pub speed_mps: Option<f64>,
    /// Errors on the active segment.
    pub errors: PathErrors,
    /// Line-of-sight point, where the law has one (m, NED).
    pub los_point_ned_m: Option<DVec3>,
    /// Forerunner (spatial tracking's A), where the law has one (m, NED).
    pub forerunner_ned_m: Option<DVec3>,
}

/// A guidance law: called at the guidance rate with the errors on the active segment. Every
/// law is `Clone` (through [`CloneLaw`]), so a run in flight can be copied whole.
pub trait GuidanceLaw: std::fmt::Debug + Send + Sync + CloneLaw {
    /// Short name, as in scenario files.
    fn name(&self) -> &'static str;
    /// One guidance update of `dt_s` seconds, with the errors on the active segment.
    fn update(
        &mut self,
        nav: &NavState,
        errors: &PathErrors,
        segment: &Segment,
        dt_s: f64,
    ) -> GuidanceOutput;
    /// Forget internal state (integrators) when the active segment changes.
    fn on_segment_change(&mut self) {}
}

/// A boxed law's copy: implemented for every `Clone` guidance law.
pub trait CloneLaw {
    /// A copy of the law, its internal state (integrators) included.
    fn clone_law(&self) -> Box<dyn GuidanceLaw>;
}

impl<T: GuidanceLaw + Clone + 'static> CloneLaw for T {
    fn clone_law(&self) -> Box<dyn GuidanceLaw> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn GuidanceLaw> {
    fn clone(&self) -> Self {
        self.clone_law()
    }
}

/// When to go on to the next segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Switching {
    /// When the along-track distance left on the segment is below this radius (m): the turn
    /// starts before the waypoint (Magrino 1991 §VI.A.2's "turn before").
    TurnBefore {
        /// Distance before the waypoint (m).
        radius_m: f64,
    },
    /// When the vehicle's image point reaches the waypoint ("turn after").
    TurnAfter,
}

/// A reference path being followed: segments, the active one, the switching rule.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFollower {
    /// The segments, in order.
    pub segments: Vec<Segment>,
    /// Speed wanted on each segment (m/s).
    pub speeds_mps: Vec<f64>,
    /// The switching rule.
    pub switching: Switching,
    /// Where to go on after the last segment: the index of a segment to loop back to (a
    /// repeating pattern), or none (the path ends).
    pub loop_to: Option<usize>,
    active: usize,
    done: bool,
}

impl PathFollower {
    /// A follower on the first segment.
    pub fn new(segments: Vec<Segment>, speeds_mps: Vec<f64>, switching: Switching) -> PathFollower {
        PathFollower {
            segments,
            speeds_mps,
            switching,
            loop_to: None,
            active: 0,
            done: false,
        }
    }

    /// The active segment.
    pub fn active_segment(&self) -> &Segment {
        &self.segments[self.active]
    }

    /// Index of the active segment.
    pub fn active(&self) -> usize {
        self.active
    }

    /// Whether the last segment has been completed (a final circle never completes).
    pub fn done(&self) -> bool {
        self.done
    }

    /// Speed wanted now (m/s).
    pub fn speed_mps(&self) -> f64 {
        self.speeds_mps.get(self.active).copied().unwrap_or(0.0)
    }

    /// Whether the joint at the end of the active segment is a corner (more than 5°).
    fn corner_ahead(&self) -> bool {
        let next = if self.active + 1 < self.segments.len() {
            Some(self.active + 1)
        } else {
            self.loop_to
        };
        let Some(next) = next else { return true };
        let here = &self.segments[self.active];
        let out = here.course_at(here.length_m());
        let into = self.segments[next].course_at(0.0);
        crate::math::wrap_pi(into - out).abs() > 5f64.to_radians()
    }

    /// Errors on the active segment for position `p`, switching segments first if due.
    /// Returns the errors and whether the segment changed.
    pub fn update(&mut self, p: DVec3) -> (PathErrors, bool) {
        let mut changed = false;
        // At most one lap of switches per update: inside a loop whose every segment is within
        // the switching distance (a repeating mission with waypoints close together), every
        // segment is due, and the follower would go round for ever.
        let mut switches = 0;
        loop {
            let e = self.segments[self.active].errors(p);
            let left = e.length_m - e.along_m;
            let due = match self.switching {
                // Turning early only makes sense at a corner; where the next segment carries
                // on in the same direction (arcs of a figure-8), switch at the joint.
                Switching::TurnBefore { radius_m } if self.corner_ahead() => left <= radius_m,
                _ => left <= 0.0,
            };
            if due && e.length_m.is_finite() {
                let next = if self.active + 1 < self.segments.len() {
                    Some(self.active + 1)
                } else {
                    self.loop_to
                        .filter(|&i| i < self.segments.len() && i != self.active)
                };
                match next {
                    Some(i) if switches < self.segments.len() => {
                        self.active = i;
                        changed = true;
                        switches += 1;
                        continue;
                    }
                    Some(_) => {}
                    None => self.done = true,
                }
            }
            return (e, changed);
        }
    }
}
