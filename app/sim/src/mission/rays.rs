//! The thesis's four ray kinds (Magrino 1991 §III.A.2) as mission segments.

use crate::error::{Fields, InputError};
use crate::guidance::path::Segment;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The thesis's four ray kinds (Magrino 1991 §III.A.2, Fig. 3-2). Angles in degrees NED (course
/// from north, climb positive up); curvatures and radii signed as the thesis signs them:
/// positive turns counter-clockwise seen from above, i.e. to port.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RaySpec {
    /// A continuous line through a point, with no beginning or end: never left.
    Line {
        /// Point north (m).
        x_m: f64,
        /// Point east (m).
        y_m: f64,
        /// Point depth (m).
        z_m: f64,
        /// Course (deg).
        course_deg: f64,
        /// Climb (deg).
        #[serde(default)]
        climb_deg: f64,
    },
    /// A half line from a point, ending `length_m` along it.
    HalfLine {
        /// Start north (m).
        x_m: f64,
        /// Start east (m).
        y_m: f64,
        /// Start depth (m).
        z_m: f64,
        /// Course (deg).
        course_deg: f64,
        /// Climb (deg).
        #[serde(default)]
        climb_deg: f64,
        /// Length to the end point (m).
        length_m: f64,
    },
    /// A horizontal circle, flown until the mission ends: either a centre and a signed radius,
    /// or a point on it with a course and a signed curvature.
    Circle {
        /// Centre (or point) north (m).
        x_m: f64,
        /// Centre (or point) east (m).
        y_m: f64,
        /// Depth (m).
        z_m: f64,
        /// Signed radius (m) with the centre given.
        #[serde(default)]
        radius_m: Option<f64>,
        /// Course at the point (deg), with a curvature.
        #[serde(default)]
        course_deg: Option<f64>,
        /// Signed xy curvature (1/m) with a point on the circle.
        #[serde(default)]
        curvature_xy_per_m: Option<f64>,
    },
    /// A curve from a point with curvature a polynomial in the distance s along it:
    /// `κ(s) = c₀ + c₁ s + c₂ s² …`, for `length_m`.
    Curve {
        /// Start north (m).
        x_m: f64,
        /// Start east (m).
        y_m: f64,
        /// Depth (m).
        z_m: f64,
        /// Course at the start (deg).
        course_deg: f64,
        /// Coefficients of κ(s) (1/m, 1/m², …).
        curvature_per_m: Vec<f64>,
        /// Length (m).
        length_m: f64,
    },
}

/// Segments for a list of rays; `mission` names the `[mission]` table in errors.
pub(super) fn ray_segments(rays: &[RaySpec], mission: &Fields) -> Result<Vec<Segment>, InputError> {
    let mut out = Vec::new();
    for (i, r) in rays.iter().enumerate() {
        let f = mission.table(format!("rays[{i}]"));
        out.extend(r.segments(&f)?);
        let p = r.point();
        for (n, v) in [("x_m", p.x), ("y_m", p.y), ("z_m", p.z)] {
            f.finite(n, v)?;
        }
    }
    if rays.is_empty() {
        return Err(mission.invalid("rays", "a rays mission needs at least one [[mission.rays]]"));
    }
    Ok(out)
}

impl RaySpec {
    /// The point the ray is given by (m, NED).
    fn point(&self) -> DVec3 {
        match self {
            RaySpec::Line { x_m, y_m, z_m, .. }
            | RaySpec::HalfLine { x_m, y_m, z_m, .. }
            | RaySpec::Circle { x_m, y_m, z_m, .. }
            | RaySpec::Curve { x_m, y_m, z_m, .. } => DVec3::new(*x_m, *y_m, *z_m),
        }
    }

    /// The ray as segments; `f` is its `[[mission.rays]]` entry.
    fn segments(&self, f: &Fields) -> Result<Vec<Segment>, InputError> {
        let p = self.point();
        Ok(match self {
            &RaySpec::Line {
                course_deg,
                climb_deg,
                ..
            } => {
                // Far enough never to be reached, near enough to keep f64 precision (1e-11 m).
                let t = direction(course_deg, climb_deg) * 1e5;
                vec![Segment::Line {
                    from: p - t,
                    to: p + t,
                }]
            }
            &RaySpec::HalfLine {
                course_deg,
                climb_deg,
                length_m,
                ..
            } => {
                f.positive("length_m", length_m)?;
                vec![Segment::Line {
                    from: p,
                    to: p + direction(course_deg, climb_deg) * length_m,
                }]
            }
            &RaySpec::Circle {
                radius_m,
                course_deg,
                curvature_xy_per_m,
                ..
            } => vec![circle(f, p, radius_m, course_deg, curvature_xy_per_m)?],
            RaySpec::Curve {
                course_deg,
                curvature_per_m,
                length_m,
                ..
            } => curve(f, p, *course_deg, curvature_per_m, *length_m)?,
        })
    }
}

/// Unit direction of a course and climb (deg).
fn direction(course_deg: f64, climb_deg: f64) -> DVec3 {
    let (c, g) = (course_deg.to_radians(), climb_deg.to_radians());
    DVec3::new(c.cos() * g.cos(), c.sin() * g.cos(), -g.sin())
}

/// A circle by its centre `p` and signed radius, or through `p` on a course with a signed
/// curvature.
fn circle(
    f: &Fields,
    p: DVec3,
    radius_m: Option<f64>,
    course_deg: Option<f64>,
    curvature_xy_per_m: Option<f64>,
) -> Result<Segment, InputError> {
    let (center, radius, ccw) = match (radius_m, course_deg, curvature_xy_per_m) {
        (Some(r), None, None) if r != 0.0 && r.is_finite() => (p, r.abs(), r > 0.0),
        (None, Some(c), Some(k)) if k != 0.0 && k.is_finite() => {
            // The centre lies 1/|κ| to port (κ > 0) or starboard of the course.
            let c = c.to_radians();
            let port = DVec3::new(c.sin(), -c.cos(), 0.0);
            (p + port * (1.0 / k), 1.0 / k.abs(), k > 0.0)
        }
        _ => {
            return Err(f.invalid(
                "radius_m",
                "a circle needs either radius_m (signed, non-zero) with its centre, or course_deg and curvature_xy_per_m (signed, non-zero) at a point on it",
            ))
        }
    };
    Ok(Segment::Circle {
        center,
        radius_m: radius,
        clockwise: !ccw,
    })
}

/// Step of a curve's polyline (m).
const CURVE_STEP_M: f64 = 0.05;
/// Most steps a curve may take (50 km): its polyline is held in memory.
pub const MAX_CURVE_STEPS: usize = 1_000_000;

/// A curve from `start` on `course_deg` whose curvature is the polynomial `coefficients` in
/// the distance along it, for `length_m`, as a polyline of 0.05 m steps.
fn curve(
    f: &Fields,
    start: DVec3,
    course_deg: f64,
    coefficients: &[f64],
    length_m: f64,
) -> Result<Vec<Segment>, InputError> {
    f.positive("length_m", length_m)?;
    if length_m > CURVE_STEP_M * MAX_CURVE_STEPS as f64 {
        return Err(f.invalid(
            "length_m",
            format!(
                "{length_m} m is more than the {} km a curve may run ({MAX_CURVE_STEPS} steps of {CURVE_STEP_M} m)",
                CURVE_STEP_M * MAX_CURVE_STEPS as f64 / 1000.0
            ),
        ));
    }
    if coefficients.is_empty() || coefficients.iter().any(|c| !c.is_finite()) {
        return Err(f.invalid(
            "curvature_per_m",
            "expected at least one finite coefficient",
        ));
    }
    // Integrate the heading along s in 0.05 m steps (midpoint rule) into a polyline.
    let ds = CURVE_STEP_M;
    let n = (length_m / ds).ceil() as usize;
    let h = length_m / n as f64;
    let kappa = |s: f64| coefficients.iter().rev().fold(0.0, |acc, c| acc * s + c);
    let (mut p, mut course) = (start, course_deg.to_radians());
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        // Positive κ turns to port: the course decreases.
        let mid = course - 0.5 * h * kappa((k as f64 + 0.5) * h);
        let next = p + DVec3::new(mid.cos(), mid.sin(), 0.0) * h;
        out.push(Segment::Line { from: p, to: next });
        course -= h * kappa((k as f64 + 0.5) * h);
        p = next;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn a_curve_longer_than_its_step_limit_is_refused_before_its_polyline_is_made() {
        let f = Fields::new(Path::new("r.toml")).table("mission.rays[0]");
        let e = curve(&f, DVec3::ZERO, 0.0, &[0.01], 1e12)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "r.toml: mission.rays[0].length_m: 1000000000000 m is more than the 50 km a curve may run (1000000 steps of 0.05 m)"
        );
        let ok = curve(&f, DVec3::ZERO, 0.0, &[0.01], 50_000.0).unwrap();
        assert_eq!(ok.len(), MAX_CURVE_STEPS);
    }
}
