//! Reference paths as chains of segments, and the path-following errors of a point relative to
//! one: along-track `s`, cross-track `e` (positive to starboard of the path) and vertical-track
//! `h` (positive below it), in the path-tangential frame of Lekkas & Fossen §2.

use crate::math::wrap_pi;
use glam::DVec3;

/// One segment of a reference path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// A straight leg from one point to another (the thesis's half line, ending at `to`).
    Line {
        /// Start (m, NED).
        from: DVec3,
        /// End (m, NED).
        to: DVec3,
    },
    /// A horizontal arc at depth `center.z` from `start_angle_rad` (the angle of the start
    /// point seen from the centre, from north) through `sweep_rad` (at most 2π).
    Arc {
        /// Centre (m, NED).
        center: DVec3,
        /// Radius (m).
        radius_m: f64,
        /// Seen from above: clockwise (true) or counter-clockwise.
        clockwise: bool,
        /// Angle of the start point from the centre (rad from north).
        start_angle_rad: f64,
        /// Angle swept (rad, positive, at most 2π).
        sweep_rad: f64,
    },
    /// A horizontal circle at depth `center.z`, flown until the mission ends (a loiter).
    Circle {
        /// Centre (m, NED).
        center: DVec3,
        /// Radius (m).
        radius_m: f64,
        /// Seen from above: clockwise (true) or counter-clockwise.
        clockwise: bool,
    },
}

/// Where a point is relative to a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathErrors {
    /// Distance along the segment from its start (m); for a circle, arc length from the
    /// point at angle 0.
    pub along_m: f64,
    /// Horizontal distance to starboard of the path (m).
    pub cross_m: f64,
    /// Distance below the path, perpendicular to it in its vertical plane (m).
    pub vertical_m: f64,
    /// Course of the path at the closest point (rad from north).
    pub course_rad: f64,
    /// Climb angle of the path (rad, positive going up).
    pub climb_rad: f64,
    /// Horizontal curvature of the path (1/m, positive turning to starboard).
    pub curvature_per_m: f64,
    /// The closest point of the path (m, NED): the image point.
    pub closest_ned_m: DVec3,
    /// Length of the segment (m); infinite for a circle.
    pub length_m: f64,
}

impl Segment {
    /// The segment moved by `by` (m, NED).
    pub fn translated(self, by: DVec3) -> Segment {
        match self {
            Segment::Line { from, to } => Segment::Line {
                from: from + by,
                to: to + by,
            },
            Segment::Arc {
                center,
                radius_m,
                clockwise,
                start_angle_rad,
                sweep_rad,
            } => Segment::Arc {
                center: center + by,
                radius_m,
                clockwise,
                start_angle_rad,
                sweep_rad,
            },
            Segment::Circle {
                center,
                radius_m,
                clockwise,
            } => Segment::Circle {
                center: center + by,
                radius_m,
                clockwise,
            },
        }
    }

    /// Length (m); infinite for a circle.
    pub fn length_m(&self) -> f64 {
        match self {
            Segment::Line { from, to } => (*to - *from).length(),
            Segment::Arc {
                radius_m,
                sweep_rad,
                ..
            } => radius_m * sweep_rad,
            Segment::Circle { .. } => f64::INFINITY,
        }
    }

    /// Course of the path (rad from north) at arc length `s`.
    pub fn course_at(&self, s: f64) -> f64 {
        self.errors(self.point_at(s)).course_rad
    }

    /// The point at arc length `s` from the start (a circle starts at angle 0).
    pub fn point_at(&self, s: f64) -> DVec3 {
        match *self {
            Segment::Line { from, to } => from + (to - from).normalize_or_zero() * s,
            Segment::Arc {
                center,
                radius_m,
                clockwise,
                start_angle_rad,
                ..
            } => {
                let a = start_angle_rad
                    + if clockwise {
                        s / radius_m
                    } else {
                        -s / radius_m
                    };
                center + DVec3::new(radius_m * a.cos(), radius_m * a.sin(), 0.0)
            }
            Segment::Circle {
                center,
                radius_m,
                clockwise,
            } => {
                let a = if clockwise {
                    s / radius_m
                } else {
                    -s / radius_m
                };
                center + DVec3::new(radius_m * a.cos(), radius_m * a.sin(), 0.0)
            }
        }
    }

    /// Errors of point `p` relative to this segment.
    pub fn errors(&self, p: DVec3) -> PathErrors {
        match *self {
            Segment::Line { from, to } => {
                let d = to - from;
                let len = d.length();
                let t = if len > 0.0 { d / len } else { DVec3::X };
                let course = t.y.atan2(t.x);
                let horizontal = (t.x * t.x + t.y * t.y).sqrt();
                let climb = (-t.z).atan2(horizontal);
                let n_h = DVec3::new(-course.sin(), course.cos(), 0.0);
                let n_v = DVec3::new(
                    climb.sin() * course.cos(),
                    climb.sin() * course.sin(),
                    climb.cos(),
                );
                let r = p - from;
                let s = r.dot(t);
                PathErrors {
                    along_m: s,
                    cross_m: r.dot(n_h),
                    vertical_m: r.dot(n_v),
                    course_rad: course,
                    climb_rad: climb,
                    curvature_per_m: 0.0,
                    closest_ned_m: from + t * s,
                    length_m: len,
                }
            }
            Segment::Arc {
                center,
                radius_m,
                clockwise,
                start_angle_rad,
                sweep_rad,
            } => {
                let mut e = Segment::Circle {
                    center,
                    radius_m,
                    clockwise,
                }
                .errors(p);
                let angle = (p - center).y.atan2((p - center).x);
                // Angle travelled from the start, unambiguous within ±π of the arc's middle.
                let travelled = if clockwise {
                    angle - start_angle_rad
                } else {
                    start_angle_rad - angle
                };
                let half = 0.5 * sweep_rad;
                e.along_m = radius_m * (wrap_pi(travelled - half) + half);
                e.length_m = radius_m * sweep_rad;
                e
            }
            Segment::Circle {
                center,
                radius_m,
                clockwise,
            } => {
                let r = p - center;
                let rho = (r.x * r.x + r.y * r.y).sqrt();
                let angle = r.y.atan2(r.x);
                // Seen from above in NED (x north, y east), clockwise is increasing angle.
                let (course, cross, along, k) = if clockwise {
                    (
                        wrap_pi(angle + std::f64::consts::FRAC_PI_2),
                        radius_m - rho,
                        angle * radius_m,
                        1.0 / radius_m,
                    )
                } else {
                    (
                        wrap_pi(angle - std::f64::consts::FRAC_PI_2),
                        rho - radius_m,
                        -angle * radius_m,
                        -1.0 / radius_m,
                    )
                };
                let dir = if rho > 0.0 {
                    DVec3::new(r.x / rho, r.y / rho, 0.0)
                } else {
                    DVec3::X
                };
                PathErrors {
                    along_m: along,
                    cross_m: cross,
                    vertical_m: r.z,
                    course_rad: course,
                    climb_rad: 0.0,
                    curvature_per_m: k,
                    closest_ned_m: center + dir * radius_m,
                    length_m: f64::INFINITY,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn line_errors_in_the_path_frame() {
        let seg = Segment::Line {
            from: DVec3::new(0.0, 0.0, 5.0),
            to: DVec3::new(0.0, 10.0, 5.0),
        };
        // Heading east; a point north of it is to port (negative cross-track), below is positive.
        let e = seg.errors(DVec3::new(2.0, 3.0, 6.0));
        assert!((e.course_rad - FRAC_PI_2).abs() < 1e-12);
        assert!((e.along_m - 3.0).abs() < 1e-12);
        assert!((e.cross_m + 2.0).abs() < 1e-12);
        assert!((e.vertical_m - 1.0).abs() < 1e-12);
        assert_eq!(e.closest_ned_m, DVec3::new(0.0, 3.0, 5.0));
    }

    #[test]
    fn climbing_line_has_positive_climb_and_perpendicular_vertical_error() {
        let seg = Segment::Line {
            from: DVec3::new(0.0, 0.0, 10.0),
            to: DVec3::new(10.0, 0.0, 0.0),
        };
        let e = seg.errors(DVec3::new(5.0, 0.0, 5.0));
        assert!((e.climb_rad - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        assert!(e.vertical_m.abs() < 1e-12 && e.cross_m.abs() < 1e-12);
        let below = seg.errors(DVec3::new(5.0, 0.0, 6.0));
        assert!(below.vertical_m > 0.0);
    }

    #[test]
    fn arc_along_track_runs_from_its_start() {
        let arc = Segment::Arc {
            center: DVec3::ZERO,
            radius_m: 5.0,
            clockwise: true,
            start_angle_rad: 0.0,
            sweep_rad: std::f64::consts::PI,
        };
        let e = arc.errors(DVec3::new(0.0, 5.0, 0.0)); // a quarter of the way round, clockwise
        assert!((e.along_m - 5.0 * FRAC_PI_2).abs() < 1e-12);
        assert!((arc.length_m() - 5.0 * std::f64::consts::PI).abs() < 1e-12);
        assert!((arc.point_at(5.0 * FRAC_PI_2) - DVec3::new(0.0, 5.0, 0.0)).length() < 1e-12);
        let ccw = Segment::Arc {
            center: DVec3::ZERO,
            radius_m: 5.0,
            clockwise: false,
            start_angle_rad: std::f64::consts::PI,
            sweep_rad: std::f64::consts::PI,
        };
        // From the south point counter-clockwise (north up, east right) the east point comes first.
        let e = ccw.errors(DVec3::new(0.0, 5.0, 0.0));
        assert!((e.along_m - 5.0 * FRAC_PI_2).abs() < 1e-12, "{}", e.along_m);
    }

    #[test]
    fn circle_cross_track_sign_follows_the_direction() {
        let cw = Segment::Circle {
            center: DVec3::ZERO,
            radius_m: 10.0,
            clockwise: true,
        };
        // North of the centre, flying clockwise means heading east; outside is to port.
        let e = cw.errors(DVec3::new(12.0, 0.0, 0.0));
        assert!((e.course_rad - FRAC_PI_2).abs() < 1e-12);
        assert!((e.cross_m + 2.0).abs() < 1e-12);
        let ccw = Segment::Circle {
            center: DVec3::ZERO,
            radius_m: 10.0,
            clockwise: false,
        };
        let e = ccw.errors(DVec3::new(12.0, 0.0, 0.0));
        assert!((e.course_rad + FRAC_PI_2).abs() < 1e-12);
        assert!((e.cross_m - 2.0).abs() < 1e-12);
    }
}
