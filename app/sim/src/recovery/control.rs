//! Errors against the plan and the three PID controllers of the recovery study (§2.3 II and
//! §2.4, eqs. 1–8).
//!
//! Errors are taken at the plan point nearest the estimated bow, in the platform's frame:
//! - horizontal position error e_h (eq. 1): the bow's offset from the point across the path
//!   (positive to starboard; the along-path part of eq. 1's vector is the points' spacing, not
//!   an error of the vehicle);
//! - vertical position error e_z (eq. 2): the bow's depth below the point's;
//! - orientation errors ξ_h, ξ_z (eqs. 3–4): the direction of the vehicle's velocity relative to
//!   the platform against the path's tangent, horizontally and vertically (ξ_z positive
//!   climbing more steeply than the path);
//! - velocity error e_v (eq. 5): the speed wanted at the point less the relative velocity's
//!   component along the tangent.
//!
//! Passed points are dropped as the study does: point n goes when the bow is farther from it
//! than from points n + 1 and n + 2.
//!
//! The rudder follows eq. 6 (α times a PID of e_h plus β times a PID of ξ_h), the planes eq. 7
//! with the signs that make the vehicle climb when it is too deep, and the screw eq. 8 (a PID of
//! e_v) added to the rpm that would give the wanted speed through the water in steady flight (a
//! feed-forward the study does not write: eq. 8 alone gives 0 rpm at zero error). Fins are held
//! to ±20° (their 60° in 0.2 s is the vehicle's own rate limit); the rpm command rises by at
//! most `rpm_up_per_step` and falls by at most `rpm_down_per_step` per control step (our
//! reading of the study's "100 rps or 200 rps at each time step").

use super::plan::Plan;
use crate::math::wrap_pi;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// One PID: `kp · (e + td · de/dt + (1/ti) ∫e dt)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidGains {
    /// Proportional gain.
    pub kp: f64,
    /// Derivative time (s).
    #[serde(default)]
    pub td_s: f64,
    /// Integral time (s); none when omitted or infinite.
    #[serde(default = "no_integral")]
    pub ti_s: f64,
}

fn no_integral() -> f64 {
    f64::INFINITY
}

/// Eq. 6 or 7: the weights of the position and orientation PIDs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisGains {
    /// Position PID (Kpd, Tdd, Tid).
    pub position: PidGains,
    /// Orientation PID (Kpa, Tda, Tia).
    pub orientation: PidGains,
    /// Weight α of the position PID.
    pub alpha: f64,
    /// Weight β of the orientation PID.
    pub beta: f64,
}

/// The recovery controller's gains and limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlGains {
    /// Control period (s).
    pub period_s: f64,
    /// Rudder (eq. 6).
    pub yaw: AxisGains,
    /// Planes (eq. 7).
    pub pitch: AxisGains,
    /// Screw (eq. 8; rpm per m/s).
    pub speed: PidGains,
    /// Fin command limit (deg).
    pub fin_limit_deg: f64,
    /// Largest rise of the rpm command per control step.
    pub rpm_up_per_step: f64,
    /// Largest fall of the rpm command per control step.
    pub rpm_down_per_step: f64,
    /// Time constant of the filter on every derivative (s).
    pub derivative_filter_s: f64,
    /// Speed through the water the fin gains are for (m/s): at speed U the rudder and plane
    /// outputs are scaled by (U₀/U)², held to `schedule_limits`, since a fin's force grows with
    /// U². 0 keeps the gains fixed, as the study's are; we schedule them (at 1 m/s) because
    /// one fixed set could not hold ±5° at both 0.5 and 1.5 m/s through the water.
    pub schedule_speed_mps: f64,
    /// Smallest and largest scale of the gain schedule.
    pub schedule_limits: [f64; 2],
}

impl Default for ControlGains {
    fn default() -> ControlGains {
        ControlGains {
            period_s: 0.05,
            yaw: AxisGains {
                position: PidGains {
                    kp: 0.25,
                    td_s: 1.0,
                    ti_s: 60.0,
                },
                orientation: PidGains {
                    kp: 1.5,
                    td_s: 1.3,
                    ti_s: f64::INFINITY,
                },
                alpha: 1.0,
                beta: 1.0,
            },
            pitch: AxisGains {
                position: PidGains {
                    kp: 0.8,
                    td_s: 1.5,
                    ti_s: 30.0,
                },
                orientation: PidGains {
                    kp: 1.5,
                    td_s: 0.6,
                    ti_s: f64::INFINITY,
                },
                alpha: 1.0,
                beta: 1.0,
            },
            speed: PidGains {
                kp: 1000.0,
                td_s: 0.0,
                ti_s: 5.0,
            },
            fin_limit_deg: 20.0,
            rpm_up_per_step: 100.0,
            rpm_down_per_step: 200.0,
            derivative_filter_s: 0.3,
            schedule_speed_mps: 1.0,
            schedule_limits: [0.5, 2.5],
        }
    }
}

/// A PID's memory.
#[derive(Debug, Clone, Copy, Default)]
struct PidState {
    integral: f64,
    previous: Option<f64>,
    derivative: f64,
}

impl PidState {
    /// The PID's output for error `e` after `dt_s`; the integral is held so that its term
    /// stays within `integral_limit`.
    fn update(&mut self, g: &PidGains, e: f64, dt_s: f64, tf_s: f64, integral_limit: f64) -> f64 {
        if g.ti_s.is_finite() {
            let bound = integral_limit * g.ti_s / g.kp.abs().max(1e-12);
            self.integral = (self.integral + e * dt_s).clamp(-bound, bound);
        }
        let raw = self.previous.map_or(0.0, |p| (e - p) / dt_s);
        self.derivative += (raw - self.derivative) * dt_s / (tf_s + dt_s);
        self.previous = Some(e);
        let i = if g.ti_s.is_finite() {
            self.integral / g.ti_s
        } else {
            0.0
        };
        g.kp * (e + g.td_s * self.derivative + i)
    }
}

/// The errors at one control step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathErrors {
    /// Plan point they are taken at.
    pub index: usize,
    /// e_h (m; positive: the bow is to starboard of the path).
    pub horizontal_m: f64,
    /// e_z (m; positive: deeper than the path).
    pub vertical_m: f64,
    /// ξ_h (rad; positive: heading to starboard of the path's direction).
    pub yaw_rad: f64,
    /// ξ_z (rad; positive: climbing more steeply than the path).
    pub climb_rad: f64,
    /// e_v (m/s; positive: slower than wanted).
    pub speed_mps: f64,
    /// Distance from the bow to the point (m).
    pub distance_m: f64,
}

/// Follows the plan: drops passed points and finds the nearest.
#[derive(Debug, Clone, Default)]
pub struct Tracker {
    /// First point not yet dropped.
    pub first: usize,
}

/// How many points past the first are searched for the nearest.
const SEARCH: usize = 400;

impl Tracker {
    /// The errors of a bow at `bow_m` moving at `velocity_m` (both platform frame; the
    /// velocity relative to the platform).
    pub fn errors(&mut self, plan: &Plan, bow_m: DVec3, velocity_m: DVec3) -> PathErrors {
        let pts = &plan.points;
        let d = |i: usize| (pts[i].position_m - bow_m).length();
        while self.first + 2 < pts.len()
            && d(self.first) > d(self.first + 1)
            && d(self.first) > d(self.first + 2)
        {
            self.first += 1;
        }
        let end = (self.first + SEARCH).min(pts.len());
        let mut index = self.first;
        let mut best = d(index);
        for i in self.first + 1..end {
            let di = d(i);
            if di < best {
                best = di;
                index = i;
            }
        }
        // The foot of the perpendicular on the segment to the neighbour on the bow's side:
        // errors against the path between the points, not against the point (with 1 m between
        // points a sloping path would make the depth error jump at each change of point).
        let (a, b) = if index + 1 < pts.len() && (index == 0 || d(index + 1) <= d(index - 1)) {
            (index, index + 1)
        } else {
            (index - 1, index)
        };
        let (pa, pb) = (pts[a], pts[b]);
        let seg = pb.position_m - pa.position_m;
        let u = if seg.length_squared() > 0.0 {
            ((bow_m - pa.position_m).dot(seg) / seg.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let on_path = pa.position_m + seg * u;
        let t = (pa.tangent * (1.0 - u) + pb.tangent * u).normalize_or(pa.tangent);
        let speed = pa.speed_mps + (pb.speed_mps - pa.speed_mps) * u;
        let th = t.truncate();
        let th_len = th.length().max(1e-12);
        let normal = DVec3::new(-th.y, th.x, 0.0) / th_len;
        let offset = bow_m - on_path;
        let vh = velocity_m.truncate();
        let course = vh.y.atan2(vh.x);
        let climb = (-velocity_m.z).atan2(vh.length());
        let path_climb = (-t.z).atan2(th_len);
        PathErrors {
            index,
            horizontal_m: offset.dot(normal),
            vertical_m: offset.z,
            yaw_rad: wrap_pi(course - th.y.atan2(th.x)),
            climb_rad: climb - path_climb,
            speed_mps: speed - velocity_m.dot(t),
            distance_m: offset.length(),
        }
    }
}

/// What the controller commands.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Commands {
    /// Rudder (rad; positive turns to port on the REMUS 100).
    pub rudder_rad: f64,
    /// Stern planes (rad; positive pitches the nose down).
    pub plane_rad: f64,
    /// Screw (rpm).
    pub rpm: f64,
}

/// The three controllers.
#[derive(Debug, Clone)]
pub struct Controller {
    gains: ControlGains,
    yaw_position: PidState,
    yaw_orientation: PidState,
    pitch_position: PidState,
    pitch_orientation: PidState,
    speed: PidState,
    rpm_command: f64,
    max_rpm: f64,
}

impl Controller {
    /// A controller starting with the screw at `rpm`.
    pub fn new(gains: ControlGains, rpm: f64, max_rpm: f64) -> Controller {
        Controller {
            gains,
            yaw_position: PidState::default(),
            yaw_orientation: PidState::default(),
            pitch_position: PidState::default(),
            pitch_orientation: PidState::default(),
            speed: PidState::default(),
            rpm_command: rpm,
            max_rpm,
        }
    }

    /// The gains.
    pub fn gains(&self) -> &ControlGains {
        &self.gains
    }

    /// Commands for errors `e`, with `feed_forward_rpm` for the wanted speed through water and
    /// the vehicle's estimated speed through the water `speed_mps` (for the gain schedule).
    pub fn update(&mut self, e: &PathErrors, feed_forward_rpm: f64, speed_mps: f64) -> Commands {
        let g = self.gains;
        let (dt, tf) = (g.period_s, g.derivative_filter_s);
        let fin = g.fin_limit_deg.to_radians();
        let rudder = g.yaw.alpha
            * self
                .yaw_position
                .update(&g.yaw.position, e.horizontal_m, dt, tf, fin)
            + g.yaw.beta
                * self
                    .yaw_orientation
                    .update(&g.yaw.orientation, e.yaw_rad, dt, tf, fin);
        let plane = -g.pitch.alpha
            * self
                .pitch_position
                .update(&g.pitch.position, e.vertical_m, dt, tf, fin)
            + g.pitch.beta
                * self
                    .pitch_orientation
                    .update(&g.pitch.orientation, e.climb_rad, dt, tf, fin);
        let wanted = (feed_forward_rpm
            + self
                .speed
                .update(&g.speed, e.speed_mps, dt, tf, 0.5 * self.max_rpm))
        .clamp(0.0, self.max_rpm);
        self.rpm_command = wanted.clamp(
            self.rpm_command - g.rpm_down_per_step,
            self.rpm_command + g.rpm_up_per_step,
        );
        let scale = if g.schedule_speed_mps > 0.0 {
            let [lo, hi] = g.schedule_limits;
            (g.schedule_speed_mps / speed_mps.max(1e-3))
                .powi(2)
                .clamp(lo, hi)
        } else {
            1.0
        };
        Commands {
            rudder_rad: (scale * rudder).clamp(-fin, fin),
            plane_rad: (scale * plane).clamp(-fin, fin),
            rpm: self.rpm_command,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::plan::{plan, PlanParams};
    use super::*;

    fn straight_plan() -> Plan {
        plan(DVec3::new(-100.0, 0.0, 0.0), 0.0, &PlanParams::default()).unwrap()
    }

    #[test]
    fn errors_on_constructed_cases() {
        let pl = straight_plan();
        let mut t = Tracker::default();
        // Half a metre to starboard and 0.2 m deep, moving along the path at 0.8 m/s and
        // 10° to starboard, with the point wanting 1 m/s.
        let v = DVec3::new(10f64.to_radians().cos(), 10f64.to_radians().sin(), 0.0) * 0.8;
        let e = t.errors(&pl, DVec3::new(-50.0, 0.5, 0.2), v);
        assert!((e.horizontal_m - 0.5).abs() < 1e-9, "{e:?}");
        assert!((e.vertical_m - 0.2).abs() < 1e-9);
        assert!((e.yaw_rad.to_degrees() - 10.0).abs() < 1e-9);
        assert!(e.climb_rad.abs() < 1e-12);
        assert!((e.speed_mps - (1.0 - 0.8 * 10f64.to_radians().cos())).abs() < 1e-9);
        // Climbing at 5° relative to a level path.
        let up = DVec3::new(5f64.to_radians().cos(), 0.0, -5f64.to_radians().sin());
        let e = t.errors(&pl, DVec3::new(-50.0, -0.3, 0.0), up);
        assert!((e.climb_rad.to_degrees() - 5.0).abs() < 1e-9);
        assert!((e.horizontal_m + 0.3).abs() < 1e-9, "port is negative");
    }

    #[test]
    fn passed_points_are_dropped_and_never_come_back() {
        let pl = straight_plan();
        let mut t = Tracker::default();
        t.errors(&pl, DVec3::new(-60.0, 0.0, 0.0), DVec3::X);
        let first = t.first;
        assert!(pl.points[first].position_m.x > -61.5, "{first}");
        // Going back does not bring dropped points back.
        let e = t.errors(&pl, DVec3::new(-90.0, 0.0, 0.0), DVec3::X);
        assert_eq!(t.first, first);
        assert!(e.index >= first);
    }

    #[test]
    fn the_controller_turns_and_climbs_the_right_way_and_limits_its_outputs() {
        let mut c = Controller::new(ControlGains::default(), 500.0, 1500.0);
        let to_starboard_deep = PathErrors {
            horizontal_m: 2.0,
            vertical_m: 1.0,
            ..PathErrors::default()
        };
        let out = c.update(&to_starboard_deep, 500.0, 1.0);
        assert!(out.rudder_rad > 0.0, "port rudder for a bow to starboard");
        assert!(out.plane_rad < 0.0, "nose up when too deep");
        let far = PathErrors {
            horizontal_m: 100.0,
            speed_mps: 10.0,
            ..PathErrors::default()
        };
        let out = c.update(&far, 500.0, 1.0);
        assert_eq!(out.rudder_rad, 20f64.to_radians());
        assert_eq!(out.rpm, 600.0, "at most 100 rpm up per step");
        let slow = PathErrors {
            speed_mps: -10.0,
            ..PathErrors::default()
        };
        assert_eq!(
            c.update(&slow, 0.0, 1.0).rpm,
            400.0,
            "at most 200 rpm down per step"
        );
    }
}
