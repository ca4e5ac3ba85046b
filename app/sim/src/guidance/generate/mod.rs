//! Paths through waypoints (Lekkas & Fossen §3): straight legs, Dubins, clothoids, cubic Hermite
//! (CHSI), monotone CHSI (Fritsch–Carlson), natural cubic spline, B-spline; and the path report
//! with the criteria of Lekkas & Fossen §3.2.
//!
//! | method | precision | continuity | control |
//! |---|---|---|---|
//! | straight legs | interpolating | G0 (course jumps at each waypoint) | local |
//! | Dubins | interpolating (each waypoint with the bisector heading) | G1 (curvature jumps between 0 and ±1/r) | local |
//! | clothoid | approximating (cuts each corner; passes through the first and last waypoint) | G2 | local |
//! | CHSI (Catmull-Rom tangents) | interpolating | C1 | local |
//! | monotone CHSI (Fritsch–Carlson) | interpolating | C1 (not curvature-continuous; a cusp where x and y both have an extremum at one waypoint) | partial |
//! | natural cubic spline | interpolating | C2 | global |
//! | B-spline of degree d | approximating except at the two ends | C^(d−1) | local (each waypoint moves d+1 spans) |
//!
//! The shape is horizontal (x north, y east, NED). For the interpolating methods depth varies
//! linearly with arc length between consecutive waypoints; the clothoid's depth is piecewise
//! linear through its tangent points; the B-spline interpolates depth with the same basis as x
//! and y. Splines take the cumulative chord length (3-D distance between waypoints) as their
//! parameter.
//!
//! Signs: course is `atan2(dy, dx)` (rad from north) and curvature is positive turning to
//! starboard (course increasing), which for a parametric curve is
//! `(x'y'' − y'x'') / (x'² + y'²)^{3/2}`. Splines get their curvature from their analytic
//! derivatives; straight legs, Dubins arcs and Euler spirals from their known piecewise
//! curvature. The Euler spirals' Fresnel integrals are computed numerically by composite
//! Simpson's rule on the heading `θ(s) = θ₀ + κ₀ s + c s²/2` (256 intervals over a whole
//! spiral, proportionally fewer for part of one).
//!
//! [`report`] checks every joint from the analytic one-sided values of the two pieces that
//! meet there (not from finite differences of the samples): G0 when the gap between them is
//! under 1e-6 m, G1 when also the course changes by less than 0.5°, G2 when also the curvature
//! jumps by at most 2 % of the larger of the two one-sided curvatures (plus 1e-9 1/m).

use crate::math::wrap_pi;
use glam::DVec3;
use std::f64::consts::TAU;
use std::fmt;
use std::rc::Rc;

mod clothoid;
mod dubins;
mod report;
mod spline;

use clothoid::*;
use dubins::*;
#[allow(unused_imports)]
use report::*;
pub use report::{report, Control, JointReport, PathReport};
use spline::*;

/// Gap between pieces below which a joint is G0 (m).
const G0_GAP_M: f64 = 1e-6;
/// Course change below which a joint is G1 (deg).
const G1_KINK_DEG: f64 = 0.5;
/// Curvature jump, relative to the larger one-sided curvature, below which a G1 joint is G2.
const G2_RELATIVE_JUMP: f64 = 0.02;
/// Absolute slack on the G2 test (1/m), so that two zero curvatures compare equal.
const G2_ABSOLUTE_JUMP_PER_M: f64 = 1e-9;
/// Largest distance from a waypoint to the path for the path to count as interpolating (m).
const INTERPOLATION_TOL_M: f64 = 1e-6;
/// Pieces shorter than this are left out (m); consecutive waypoints closer than this are
/// "repeated".
const MIN_PIECE_M: f64 = 1e-9;
/// Simpson intervals over a whole Euler spiral (and over the unit spiral of a corner).
const SIMPSON_INTERVALS: usize = 256;
/// Steps of the arc-length table used to space the samples of a parametric span.
const TABLE_STEPS: usize = 256;
/// Most samples a path may have: 250 km at the default 0.25 m spacing, about 50 MB of samples
/// (and as much again for the mission's legs through them). Checked before sampling.
pub const MAX_SAMPLES: usize = 1_000_000;

/// How to join the waypoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Straight legs between consecutive waypoints; G0 at the waypoints.
    Straight,
    /// Each waypoint gets a heading (the bisector of its two legs; the first and last along
    /// their leg) and consecutive poses are joined by the shortest of the six Dubins words
    /// (LSL, RSR, LSR, RSL, RLR, LRL: L a port turn, course decreasing; R a starboard turn,
    /// course increasing; S straight) with turning radius `radius_m`; G1.
    Dubins {
        /// Turning radius (m).
        radius_m: f64,
    },
    /// Straight legs joined at each interior waypoint by a symmetric pair of Euler spirals
    /// (curvature linear in arc length, 0 → peak → 0, the peak being `max_curvature_per_m`);
    /// G2. A corner whose spirals do not fit in half the shorter adjacent leg is an error.
    Clothoid {
        /// Peak curvature of each corner (1/m).
        max_curvature_per_m: f64,
    },
    /// Cubic Hermite interpolation with Catmull-Rom tangents
    /// `m_k = (p_{k+1} − p_{k−1}) / (t_{k+1} − t_{k−1})` (one-sided at the ends), parameter =
    /// cumulative chord length; C1.
    Chsi,
    /// Cubic Hermite interpolation with Fritsch–Carlson monotone tangents per coordinate
    /// (x(t), y(t), z(t)), parameter = cumulative chord length; C1, partial control.
    MonotoneChsi,
    /// Natural cubic spline per coordinate (zero second derivative at the ends), parameter =
    /// cumulative chord length, by a tridiagonal solve; C2, global control.
    NaturalSpline,
    /// Clamped uniform B-spline with the waypoints as control points (Cox–de Boor, evaluated
    /// by de Boor's algorithm); approximating except at the ends; C^(degree−1); local control.
    BSpline {
        /// Polynomial degree (at least 1, less than the number of waypoints).
        degree: usize,
    },
}

/// A path sampled about `spacing_m` apart.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SampledPath {
    /// Samples (m, NED: x north, y east, z down).
    pub points: Vec<DVec3>,
    /// Arc length at each sample, as the cumulative chord between samples (m).
    pub s_m: Vec<f64>,
    /// Horizontal tangent direction `atan2(dy, dx)` (rad from north, in (−π, π]).
    pub course_rad: Vec<f64>,
    /// Signed horizontal curvature (1/m, per metre of horizontal arc length), positive turning
    /// to starboard (course increasing).
    /// At a joint sample it is the value at the end of the piece before the joint; at a cusp
    /// (zero parametric velocity, possible with monotone CHSI) it is infinite.
    pub curvature_per_m: Vec<f64>,
    /// Sample index of each place where two pieces meet (waypoints for the splines, tangent
    /// points and waypoints for Dubins, tangent points for clothoids, knots for B-splines),
    /// excluding the two ends.
    pub joints: Vec<usize>,
}

/// Why a path could not be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GenerateError {
    /// Fewer than two waypoints.
    #[error("a path needs at least two waypoints, got {count}")]
    TooFewWaypoints {
        /// How many were given.
        count: usize,
    },
    /// A waypoint has a NaN or infinite coordinate.
    #[error("waypoint {index} is not finite; expected finite NED coordinates (m)")]
    NonFiniteWaypoint {
        /// Its index.
        index: usize,
    },
    /// A waypoint repeats the one before it (closer than 1e-9 m).
    #[error(
        "waypoint {index} is at the same place as the waypoint before it; consecutive waypoints must differ"
    )]
    RepeatedWaypoint {
        /// Index of the second of the two.
        index: usize,
    },
    /// A method that shapes the path by its horizontal course met a purely vertical leg.
    #[error(
        "waypoint {index} is directly above or below the waypoint before it; {method} needs consecutive waypoints at different horizontal positions"
    )]
    VerticalLeg {
        /// Index of the second of the two.
        index: usize,
        /// The method.
        method: &'static str,
    },
    /// A radius, curvature or spacing is zero, negative, NaN or infinite.
    #[error("{name} must be positive and finite, got {value}")]
    BadParameter {
        /// The parameter.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The path would need more than [`MAX_SAMPLES`] samples at the spacing asked for.
    #[error(
        "the path is {length_m:.1} m long (its longest leg, from ({}, {}, {}) to ({}, {}, {}), is {:.1} m): at spacing_m = {spacing_m} m that is {samples:.0} samples, more than the {limit} allowed; space the samples further apart or bring the waypoints closer",
        leg.0.x, leg.0.y, leg.0.z, leg.1.x, leg.1.y, leg.1.z, (leg.1 - leg.0).length()
    )]
    TooManySamples {
        /// Length of the whole path (m).
        length_m: f64,
        /// The longest leg between consecutive waypoints (m, NED).
        leg: (DVec3, DVec3),
        /// The spacing asked for (m).
        spacing_m: f64,
        /// Samples it would take.
        samples: f64,
        /// [`MAX_SAMPLES`].
        limit: usize,
    },
    /// A B-spline degree of 0, or not less than the number of waypoints.
    #[error(
        "B-spline degree {degree} does not fit {waypoints} waypoints; expected 1 <= degree < number of waypoints"
    )]
    BadDegree {
        /// The degree given.
        degree: usize,
        /// The number of waypoints.
        waypoints: usize,
    },
    /// A clothoid corner's spirals, at the given peak curvature, need more than half the
    /// shorter adjacent leg.
    #[error(
        "the clothoid corner at waypoint {index} needs {needed_m:.3} m of each adjacent leg at peak curvature {max_curvature_per_m} 1/m, but only {available_m:.3} m (half the shorter leg) is there; raise max_curvature_per_m or space the waypoints further apart"
    )]
    ClothoidDoesNotFit {
        /// The corner's waypoint.
        index: usize,
        /// Distance from the waypoint to each tangent point (m).
        needed_m: f64,
        /// Half the shorter adjacent leg (m).
        available_m: f64,
        /// The peak curvature asked for (1/m).
        max_curvature_per_m: f64,
    },
}

/// Samples the path through `waypoints` (m, NED) by `method`, about `spacing_m` apart.
pub fn generate(
    waypoints: &[DVec3],
    method: &Method,
    spacing_m: f64,
) -> Result<SampledPath, GenerateError> {
    positive("spacing_m", spacing_m)?;
    let pieces = build(waypoints, method)?;
    // Count the samples before taking them: a path of thousands of kilometres at a quarter of
    // a metre would otherwise fill the memory.
    let lengths: Vec<f64> = pieces.iter().map(Piece::length_3d_m).collect();
    let samples: f64 = lengths
        .iter()
        .map(|l| (l / spacing_m).ceil().max(1.0))
        .sum::<f64>()
        + 1.0;
    if samples.is_nan() || samples > MAX_SAMPLES as f64 {
        let leg = waypoints
            .windows(2)
            .map(|p| (p[0], p[1]))
            .max_by(|a, b| (a.1 - a.0).length().total_cmp(&(b.1 - b.0).length()))
            .unwrap_or_default();
        return Err(GenerateError::TooManySamples {
            length_m: lengths.iter().sum(),
            leg,
            spacing_m,
            samples,
            limit: MAX_SAMPLES,
        });
    }
    let mut out = SampledPath::default();
    for (i, piece) in pieces.iter().enumerate() {
        if i > 0 {
            out.joints.push(out.points.len().saturating_sub(1));
        }
        piece.sample(spacing_m, i == 0, &mut out);
    }
    Ok(out)
}

fn positive(name: &'static str, value: f64) -> Result<(), GenerateError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(GenerateError::BadParameter { name, value })
    }
}

fn validate(w: &[DVec3], method: &Method) -> Result<(), GenerateError> {
    if w.len() < 2 {
        return Err(GenerateError::TooFewWaypoints { count: w.len() });
    }
    if let Some(index) = w.iter().position(|p| !p.is_finite()) {
        return Err(GenerateError::NonFiniteWaypoint { index });
    }
    if let Some(i) = (1..w.len()).find(|&i| (w[i] - w[i - 1]).length() < MIN_PIECE_M) {
        return Err(GenerateError::RepeatedWaypoint { index: i });
    }
    match *method {
        Method::Dubins { radius_m } => positive("radius_m", radius_m),
        Method::Clothoid {
            max_curvature_per_m,
        } => positive("max_curvature_per_m", max_curvature_per_m),
        Method::BSpline { degree } if degree == 0 || degree >= w.len() => {
            Err(GenerateError::BadDegree {
                degree,
                waypoints: w.len(),
            })
        }
        _ => Ok(()),
    }
}

fn require_horizontal_legs(w: &[DVec3], method: &'static str) -> Result<(), GenerateError> {
    match (1..w.len()).find(|&i| horizontal(w[i] - w[i - 1]) < MIN_PIECE_M) {
        Some(index) => Err(GenerateError::VerticalLeg { index, method }),
        None => Ok(()),
    }
}

fn horizontal(v: DVec3) -> f64 {
    v.x.hypot(v.y)
}

fn leg_course(a: DVec3, b: DVec3) -> f64 {
    (b.y - a.y).atan2(b.x - a.x)
}

fn build(w: &[DVec3], method: &Method) -> Result<Vec<Piece>, GenerateError> {
    validate(w, method)?;
    let pieces = match *method {
        Method::Straight => w
            .windows(2)
            .map(|p| Piece::Spiral(Spiral::line(p[0], p[1])))
            .collect(),
        Method::Dubins { radius_m } => dubins_pieces(w, radius_m)?,
        Method::Clothoid {
            max_curvature_per_m,
        } => clothoid_pieces(w, max_curvature_per_m)?,
        Method::Chsi => {
            let h = chords(w);
            hermite_pieces(w, &h, &catmull_rom_tangents(w, &h))
        }
        Method::MonotoneChsi => {
            let h = chords(w);
            hermite_pieces(w, &h, &monotone_tangents(w, &h))
        }
        Method::NaturalSpline => {
            let h = chords(w);
            hermite_pieces(w, &h, &natural_tangents(w, &h))
        }
        Method::BSpline { degree } => bspline_pieces(w, degree),
    };
    Ok(pieces)
}

// ---------------------------------------------------------------------------------------------
// Pieces and sampling.

/// A piece of the path.
#[derive(Debug, Clone)]
enum Piece {
    /// Curvature linear in horizontal arc length: a line, an arc or an Euler spiral.
    Spiral(Spiral),
    /// A span of a parametric curve.
    Param(Param),
}

/// Position, course and curvature at one end of a piece.
#[derive(Debug, Clone, Copy)]
struct End {
    p: DVec3,
    course: f64,
    curvature: f64,
}

impl Piece {
    /// The start (`at_end` false) or the end of the piece, one-sided.
    fn end_state(&self, at_end: bool) -> End {
        match self {
            Piece::Spiral(s) => {
                let sigma = if at_end { s.length_m } else { 0.0 };
                End {
                    p: s.point(if at_end { 1.0 } else { 0.0 }),
                    course: s.course(sigma),
                    curvature: s.curvature(sigma),
                }
            }
            Piece::Param(q) => {
                let (t0, t1) = q.range();
                let (p, d1, d2) = q.eval(if at_end { t1 } else { t0 });
                let side = if at_end { -1.0 } else { 1.0 };
                let (course, curvature) = course_and_curvature(d1, d2, side);
                End {
                    p,
                    course,
                    curvature,
                }
            }
        }
    }

    /// Length in 3-D (m), as the sampling measures it.
    fn length_3d_m(&self) -> f64 {
        match self {
            Piece::Spiral(s) => s.length_m.hypot(s.z_end - s.start.z),
            Piece::Param(q) => q.arc_table().3,
        }
    }

    /// Appends the piece's samples to `out`, its start too when `first`.
    fn sample(&self, spacing_m: f64, first: bool, out: &mut SampledPath) {
        match self {
            Piece::Spiral(s) => s.sample(spacing_m, first, out),
            Piece::Param(q) => q.sample(spacing_m, first, out),
        }
    }
}

fn push_sample(out: &mut SampledPath, p: DVec3, course: f64, curvature: f64) {
    let s = match (out.points.last(), out.s_m.last()) {
        (Some(q), Some(s)) => s + (p - *q).length(),
        _ => 0.0,
    };
    out.points.push(p);
    out.s_m.push(s);
    out.course_rad.push(wrap_pi(course));
    out.curvature_per_m.push(curvature);
}

/// How many steps of about `spacing_m` cover `length_m` (at least one).
fn steps(length_m: f64, spacing_m: f64) -> usize {
    let n = (length_m / spacing_m).ceil();
    if n.is_finite() && n >= 1.0 {
        n as usize
    } else {
        1
    }
}

/// Course and signed curvature from the parametric derivatives. Where the velocity vanishes (a
/// cusp) the course is the limit direction `side · p''` (side −1 approaching the point, +1
/// leaving it) and the curvature is infinite.
fn course_and_curvature(d1: DVec3, d2: DVec3, side: f64) -> (f64, f64) {
    let speed2 = d1.x * d1.x + d1.y * d1.y;
    if speed2 > 1e-24 {
        let cross = d1.x * d2.y - d1.y * d2.x;
        (d1.y.atan2(d1.x), cross / (speed2 * speed2.sqrt()))
    } else {
        let dir = d2 * side;
        (dir.y.atan2(dir.x), f64::INFINITY)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    fn corner_waypoints() -> Vec<DVec3> {
        // North 50 m, then east 50 m: a starboard right-angle turn.
        vec![v(0.0, 0.0, 5.0), v(50.0, 0.0, 5.0), v(50.0, 50.0, 5.0)]
    }

    fn wiggly_waypoints() -> Vec<DVec3> {
        // Monotone in x, up and down in y, descending.
        vec![
            v(0.0, 0.0, 0.0),
            v(20.0, 5.0, 2.0),
            v(40.0, -5.0, 4.0),
            v(60.0, 10.0, 4.0),
            v(80.0, 0.0, 6.0),
        ]
    }

    /// ∫κ ds over the samples, taking each step's curvature at its far end (the step lies in
    /// that sample's piece): the total course change.
    fn turned(path: &SampledPath) -> f64 {
        (1..path.points.len())
            .map(|i| path.curvature_per_m[i] * (path.s_m[i] - path.s_m[i - 1]))
            .sum()
    }

    #[test]
    fn straight_legs_are_g0_but_not_g1_at_a_right_angle() {
        let w = vec![v(0.0, 0.0, 0.0), v(30.0, 0.0, 0.0), v(30.0, 40.0, 0.0)];
        let path = generate(&w, &Method::Straight, 1.0).unwrap();
        assert!((path.s_m.last().unwrap() - 70.0).abs() < 1e-9);
        assert_eq!(path.joints.len(), 1);
        assert!((path.points[path.joints[0]] - w[1]).length() < 1e-9);
        let r = report(&w, &Method::Straight, &path, None);
        assert_eq!(r.joints.len(), 1);
        let j = r.joints[0];
        assert!(j.g0 && !j.g1 && !j.g2);
        assert!((j.kink_deg - 90.0).abs() < 1e-9);
        assert!(r.interpolating);
        assert_eq!(r.control, Control::Local);
        assert!(path
            .s_m
            .windows(2)
            .all(|s| s[1] - s[0] <= 1.0 + 1e-9 && s[1] > s[0]));
    }

    #[test]
    fn dubins_along_a_line_is_the_straight_line() {
        let w = vec![v(0.0, 0.0, 0.0), v(100.0, 0.0, 0.0)];
        let method = Method::Dubins { radius_m: 10.0 };
        let path = generate(&w, &method, 2.0).unwrap();
        assert!((path.s_m.last().unwrap() - 100.0).abs() < 1e-9);
        assert!(path.curvature_per_m.iter().all(|k| *k == 0.0));
        assert!((*path.points.last().unwrap() - w[1]).length() < 1e-9);
    }

    #[test]
    fn dubins_corner_is_g1_within_the_turning_radius() {
        let w = corner_waypoints();
        let r_m = 5.0;
        let method = Method::Dubins { radius_m: r_m };
        let path = generate(&w, &method, 0.5).unwrap();
        let r = report(&w, &method, &path, Some(1.0 / r_m));
        assert!(!r.joints.is_empty());
        assert!(r.joints.iter().all(|j| j.g1), "{r}");
        assert!(r.max_curvature_per_m <= (1.0 / r_m) * (1.0 + 1e-9));
        assert!(!r.exceeds_limit);
        assert!(r.interpolating, "{r}");
        // Net turn to starboard by 90°: positive curvature integrates to +π/2.
        assert!(
            (turned(&path) - FRAC_PI_2).abs() < 5e-3,
            "{}",
            turned(&path)
        );
        assert!(r.length_m >= 100.0 - 1e-9);
    }

    #[test]
    fn clothoid_corner_is_g2_and_within_its_peak_curvature() {
        let w = corner_waypoints();
        let kmax = 0.2;
        let method = Method::Clothoid {
            max_curvature_per_m: kmax,
        };
        let path = generate(&w, &method, 0.5).unwrap();
        let r = report(&w, &method, &path, Some(kmax));
        assert_eq!(r.joints.len(), 3);
        assert!(r.joints.iter().all(|j| j.g2), "{r}");
        assert!(path
            .curvature_per_m
            .iter()
            .all(|k| *k >= -1e-12 && *k <= kmax * (1.0 + 1e-9)));
        assert!(!r.exceeds_limit);
        assert!(!r.interpolating);
        assert!(
            (turned(&path) - FRAC_PI_2).abs() < 5e-3,
            "{}",
            turned(&path)
        );
        assert!((*path.points.last().unwrap() - w[2]).length() < 1e-6);
        // The second spiral ends on the outgoing leg (y runs east along x = 50).
        let exit = r.joints[2].position_ned_m;
        assert!((exit.x - 50.0).abs() < 1e-6, "{exit}");
    }

    #[test]
    fn clothoid_that_does_not_fit_is_an_error() {
        let w = corner_waypoints();
        let e = generate(
            &w,
            &Method::Clothoid {
                max_curvature_per_m: 0.01,
            },
            1.0,
        )
        .unwrap_err();
        assert!(matches!(
            e,
            GenerateError::ClothoidDoesNotFit { index: 1, .. }
        ));
    }

    #[test]
    fn hermite_splines_interpolate_and_are_g1() {
        let w = wiggly_waypoints();
        for method in [Method::Chsi, Method::MonotoneChsi, Method::NaturalSpline] {
            let path = generate(&w, &method, 0.5).unwrap();
            let r = report(&w, &method, &path, None);
            assert!(r.interpolating, "{r}");
            assert_eq!(r.joints.len(), w.len() - 2);
            assert!(r.joints.iter().all(|j| j.g1), "{r}");
            for (j, wp) in path.joints.iter().zip(&w[1..]) {
                assert!((path.points[*j] - *wp).length() < 1e-9);
            }
        }
    }

    #[test]
    fn natural_spline_is_g2_with_global_control() {
        let w = wiggly_waypoints();
        let path = generate(&w, &Method::NaturalSpline, 0.5).unwrap();
        let r = report(&w, &Method::NaturalSpline, &path, None);
        assert!(r.joints.iter().all(|j| j.g2), "{r}");
        assert_eq!(r.control, Control::Global);
        // Zero curvature at the free ends.
        assert!(path.curvature_per_m[0].abs() < 1e-12);
        assert!(path.curvature_per_m.last().unwrap().abs() < 1e-12);
    }

    #[test]
    fn cubic_b_spline_approximates_but_keeps_its_ends() {
        let w = wiggly_waypoints();
        let method = Method::BSpline { degree: 3 };
        let path = generate(&w, &method, 0.5).unwrap();
        assert!((path.points[0] - w[0]).length() < 1e-9);
        assert!((*path.points.last().unwrap() - w[4]).length() < 1e-9);
        for wp in &w[1..4] {
            assert!(distance_to_polyline(*wp, &path.points) > 0.1);
        }
        let r = report(&w, &method, &path, None);
        assert!(!r.interpolating && r.max_waypoint_miss_m > 0.1);
        assert_eq!(r.joints.len(), 1);
        assert!(r.joints.iter().all(|j| j.g2), "{r}");
        assert_eq!(r.control, Control::Local);
    }

    #[test]
    fn monotone_chsi_does_not_overshoot() {
        let w = vec![
            v(0.0, 0.0, 0.0),
            v(10.0, 1.0, 0.0),
            v(20.0, 8.0, 0.0),
            v(30.0, 9.0, 0.0),
            v(40.0, 30.0, 0.0),
        ];
        let path = generate(&w, &Method::MonotoneChsi, 0.25).unwrap();
        assert!(path
            .points
            .iter()
            .all(|p| p.y >= -1e-9 && p.y <= 30.0 + 1e-9));
        let r = report(&w, &Method::MonotoneChsi, &path, None);
        assert_eq!(r.control, Control::Partial);
        assert!(r.interpolating);
    }

    #[test]
    fn depth_is_linear_in_arc_length_for_straight_legs() {
        let w = vec![v(0.0, 0.0, 0.0), v(30.0, 40.0, 10.0)];
        let path = generate(&w, &Method::Straight, 5.0).unwrap();
        let len = (w[1] - w[0]).length();
        for (p, s) in path.points.iter().zip(&path.s_m) {
            assert!((p.z - 10.0 * s / len).abs() < 1e-9);
        }
    }

    #[test]
    fn bad_inputs_give_the_right_errors() {
        let w = corner_waypoints();
        assert!(matches!(
            generate(&w[..1], &Method::Straight, 1.0),
            Err(GenerateError::TooFewWaypoints { count: 1 })
        ));
        let repeated = vec![w[0], w[1], w[1], w[2]];
        assert!(matches!(
            generate(&repeated, &Method::Chsi, 1.0),
            Err(GenerateError::RepeatedWaypoint { index: 2 })
        ));
        assert!(matches!(
            generate(&w, &Method::Dubins { radius_m: 0.0 }, 1.0),
            Err(GenerateError::BadParameter {
                name: "radius_m",
                ..
            })
        ));
        assert!(matches!(
            generate(
                &w,
                &Method::Clothoid {
                    max_curvature_per_m: f64::NAN
                },
                1.0
            ),
            Err(GenerateError::BadParameter {
                name: "max_curvature_per_m",
                ..
            })
        ));
        assert!(matches!(
            generate(&w, &Method::Straight, -1.0),
            Err(GenerateError::BadParameter {
                name: "spacing_m",
                ..
            })
        ));
        assert!(matches!(
            generate(&w, &Method::BSpline { degree: 0 }, 1.0),
            Err(GenerateError::BadDegree { degree: 0, .. })
        ));
        assert!(matches!(
            generate(&w, &Method::BSpline { degree: 3 }, 1.0),
            Err(GenerateError::BadDegree {
                degree: 3,
                waypoints: 3
            })
        ));
        let vertical = vec![v(0.0, 0.0, 0.0), v(0.0, 0.0, 10.0)];
        assert!(matches!(
            generate(&vertical, &Method::Dubins { radius_m: 5.0 }, 1.0),
            Err(GenerateError::VerticalLeg { index: 1, .. })
        ));
        let msg = GenerateError::TooFewWaypoints { count: 1 }.to_string();
        assert!(msg.contains("at least two"));
    }

    #[test]
    fn a_path_needing_more_than_a_million_samples_is_refused_before_sampling() {
        // The held-out fuzz finding: a start 31 536 km down, a Dubins path to the first waypoint
        // at the default 0.25 m spacing; 1.3e8 samples (some 13 GB) before the limit.
        let w = vec![
            v(9.0, 4.0, 31_536_000.0),
            v(9.0, 12.0, 1.2),
            v(5.0, 18.0, 1.4),
        ];
        let e = generate(&w, &Method::Dubins { radius_m: 4.0 }, 0.25).unwrap_err();
        assert!(
            matches!(e, GenerateError::TooManySamples { limit, leg, .. } if limit == MAX_SAMPLES && leg == (w[0], w[1])),
            "{e:?}"
        );
        let msg = e.to_string();
        assert!(
            msg.contains("more than the 1000000 allowed")
                && msg.contains("longest leg, from (9, 4, 31536000) to (9, 12, 1.2)"),
            "{msg}"
        );
        // The limit is where it says: a straight leg of n metres at 1 m is n + 1 samples.
        let leg = |n: f64| vec![v(0.0, 0.0, 1.0), v(n, 0.0, 1.0)];
        let max = MAX_SAMPLES as f64;
        let under = generate(&leg(max - 1.0), &Method::Straight, 1.0).unwrap();
        assert_eq!(under.points.len(), MAX_SAMPLES);
        assert!(matches!(
            generate(&leg(max), &Method::Straight, 1.0),
            Err(GenerateError::TooManySamples { .. })
        ));
    }

    #[test]
    fn report_prints_every_criterion() {
        let w = corner_waypoints();
        let path = generate(&w, &Method::Straight, 1.0).unwrap();
        let text = report(&w, &Method::Straight, &path, Some(0.1)).to_string();
        for needle in [
            "length",
            "G0 yes",
            "G1 no",
            "max curvature",
            "interpolating",
            "local",
        ] {
            assert!(text.contains(needle), "{needle} missing in\n{text}");
        }
    }
}
