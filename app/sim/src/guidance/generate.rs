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

/// What moving one waypoint does to the rest of the path (Lekkas & Fossen §3.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Only the nearby pieces change.
    Local,
    /// The whole path changes.
    Global,
    /// Local in some cases only (monotone CHSI: when a secant changes sign, the neighbouring
    /// span changes too).
    Partial,
}

/// Continuity at one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointReport {
    /// Sample index of the joint in the sampled path.
    pub sample: usize,
    /// Where the joint is (m, NED): the end of the piece before it.
    pub position_ned_m: DVec3,
    /// Whether the pieces meet (gap under 1e-6 m).
    pub g0: bool,
    /// Whether also the course is continuous (change under 0.5°).
    pub g1: bool,
    /// Whether also the curvature is continuous (jump at most 2 % of the larger side).
    pub g2: bool,
    /// Change of course across the joint (deg, non-negative).
    pub kink_deg: f64,
    /// Curvature after minus curvature before (1/m).
    pub curvature_jump_per_m: f64,
}

/// A path judged by the criteria of Lekkas & Fossen §3.2: smoothness, length, precision,
/// tractability.
#[derive(Debug, Clone, PartialEq)]
pub struct PathReport {
    /// The method, in words.
    pub method: String,
    /// Length (m).
    pub length_m: f64,
    /// Continuity at each joint.
    pub joints: Vec<JointReport>,
    /// Largest absolute curvature, over the samples and both sides of each joint (1/m).
    pub max_curvature_per_m: f64,
    /// The vehicle's curvature limit, when given (1/m).
    pub curvature_limit_per_m: Option<f64>,
    /// Whether the largest curvature exceeds the limit (by more than one part in 1e9).
    pub exceeds_limit: bool,
    /// Whether the path passes through every waypoint (largest miss under 1e-6 m).
    pub interpolating: bool,
    /// Largest distance from a waypoint to the sampled path (m).
    pub max_waypoint_miss_m: f64,
    /// Local, global or partial control.
    pub control: Control,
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

/// Judges `path`, which should be `generate(waypoints, method, ..)`, by the criteria of
/// Lekkas & Fossen §3.2. Joints are checked on the analytic pieces (rebuilt from `waypoints` and
/// `method`); if those are invalid the joint list is empty.
pub fn report(
    waypoints: &[DVec3],
    method: &Method,
    path: &SampledPath,
    curvature_limit_per_m: Option<f64>,
) -> PathReport {
    let pieces = build(waypoints, method).unwrap_or_default();
    let (joints, joint_max) = joint_reports(&pieces, path);
    let sample_max = path
        .curvature_per_m
        .iter()
        .fold(0.0_f64, |acc, k| acc.max(k.abs()));
    let max_curvature_per_m = sample_max.max(joint_max);
    let max_waypoint_miss_m = waypoints
        .iter()
        .map(|w| distance_to_polyline(*w, &path.points))
        .fold(0.0_f64, f64::max);
    PathReport {
        method: method_name(method),
        length_m: path.s_m.last().copied().unwrap_or(0.0),
        joints,
        max_curvature_per_m,
        curvature_limit_per_m,
        exceeds_limit: curvature_limit_per_m
            .is_some_and(|limit| max_curvature_per_m > limit * (1.0 + 1e-9)),
        interpolating: max_waypoint_miss_m < INTERPOLATION_TOL_M,
        max_waypoint_miss_m,
        control: control_of(method),
    }
}

impl fmt::Display for PathReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "path: {}", self.method)?;
        writeln!(f, "  length: {:.3} m", self.length_m)?;
        writeln!(f, "  joints: {}", self.joints.len())?;
        for (i, j) in self.joints.iter().enumerate() {
            let p = j.position_ned_m;
            writeln!(
                f,
                "    {:>3}: sample {} at ({:.3}, {:.3}, {:.3}) m: G0 {}, G1 {}, G2 {}; kink {:.3} deg, curvature jump {:.6} 1/m",
                i + 1,
                j.sample,
                p.x,
                p.y,
                p.z,
                yes_no(j.g0),
                yes_no(j.g1),
                yes_no(j.g2),
                j.kink_deg,
                j.curvature_jump_per_m
            )?;
        }
        write!(f, "  max curvature: {:.6} 1/m", self.max_curvature_per_m)?;
        match self.curvature_limit_per_m {
            Some(limit) if self.exceeds_limit => writeln!(f, " (limit {limit:.6} 1/m: EXCEEDED)")?,
            Some(limit) => writeln!(f, " (limit {limit:.6} 1/m: within)")?,
            None => writeln!(f, " (no limit given)")?,
        }
        let precision = if self.interpolating {
            "interpolating"
        } else {
            "approximating"
        };
        writeln!(
            f,
            "  precision: {precision} (largest waypoint miss {:.6} m)",
            self.max_waypoint_miss_m
        )?;
        let control = match self.control {
            Control::Local => "local (moving a waypoint changes only the nearby pieces)",
            Control::Global => "global (moving a waypoint changes the whole path)",
            Control::Partial => "partial (local unless a secant changes sign)",
        };
        write!(f, "  control: {control}")
    }
}

fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

fn method_name(method: &Method) -> String {
    match *method {
        Method::Straight => "straight legs".to_string(),
        Method::Dubins { radius_m } => format!("Dubins, turning radius {radius_m} m"),
        Method::Clothoid {
            max_curvature_per_m,
        } => format!("clothoid corners, peak curvature {max_curvature_per_m} 1/m"),
        Method::Chsi => "cubic Hermite (CHSI, Catmull-Rom tangents)".to_string(),
        Method::MonotoneChsi => "monotone cubic Hermite (Fritsch-Carlson)".to_string(),
        Method::NaturalSpline => "natural cubic spline".to_string(),
        Method::BSpline { degree } => format!("clamped uniform B-spline, degree {degree}"),
    }
}

fn control_of(method: &Method) -> Control {
    match method {
        Method::MonotoneChsi => Control::Partial,
        Method::NaturalSpline => Control::Global,
        _ => Control::Local,
    }
}

// ---------------------------------------------------------------------------------------------
// Validation and building the pieces.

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

/// A horizontal piece whose curvature is linear in horizontal arc length σ:
/// `κ(σ) = k0 + dk σ`, course `course0 + k0 σ + dk σ²/2`; depth linear in σ.
#[derive(Debug, Clone, Copy)]
struct Spiral {
    start: DVec3,
    course0: f64,
    k0: f64,
    dk: f64,
    /// Horizontal length (m).
    length_m: f64,
    z_end: f64,
}

impl Spiral {
    fn line(from: DVec3, to: DVec3) -> Spiral {
        Spiral {
            start: from,
            course0: leg_course(from, to),
            k0: 0.0,
            dk: 0.0,
            length_m: horizontal(to - from),
            z_end: to.z,
        }
    }

    fn course(&self, sigma: f64) -> f64 {
        self.course0 + self.k0 * sigma + 0.5 * self.dk * sigma * sigma
    }

    fn curvature(&self, sigma: f64) -> f64 {
        self.k0 + self.dk * sigma
    }

    /// The point at fraction `f` of the piece.
    fn point(&self, f: f64) -> DVec3 {
        let (x, y) = self.offset(f * self.length_m);
        DVec3::new(
            self.start.x + x,
            self.start.y + y,
            self.start.z + f * (self.z_end - self.start.z),
        )
    }

    /// Horizontal offset from the start after arc length `sigma`.
    fn offset(&self, sigma: f64) -> (f64, f64) {
        let c0 = self.course0;
        if self.dk == 0.0 && self.k0 == 0.0 {
            (sigma * c0.cos(), sigma * c0.sin())
        } else if self.dk == 0.0 {
            let c1 = self.course(sigma);
            (
                (c1.sin() - c0.sin()) / self.k0,
                (c0.cos() - c1.cos()) / self.k0,
            )
        } else {
            self.fresnel(sigma)
        }
    }

    /// `(∫cos θ, ∫sin θ)` from 0 to `sigma` by composite Simpson's rule.
    fn fresnel(&self, sigma: f64) -> (f64, f64) {
        let fraction = if self.length_m > 0.0 {
            sigma / self.length_m
        } else {
            1.0
        };
        let half_intervals = steps(fraction * SIMPSON_INTERVALS as f64, 2.0);
        let n = 2 * half_intervals;
        let h = sigma / n as f64;
        let (mut sx, mut sy) = (0.0, 0.0);
        for i in 0..=n {
            let w = simpson_weight(i, n);
            let c = self.course(i as f64 * h);
            sx += w * c.cos();
            sy += w * c.sin();
        }
        (sx * h / 3.0, sy * h / 3.0)
    }

    fn sample(&self, spacing_m: f64, first: bool, out: &mut SampledPath) {
        let length_3d = self.length_m.hypot(self.z_end - self.start.z);
        let m = steps(length_3d, spacing_m);
        for k in (if first { 0 } else { 1 })..=m {
            let f = k as f64 / m as f64;
            let sigma = f * self.length_m;
            push_sample(
                out,
                self.point(f),
                self.course(sigma),
                self.curvature(sigma),
            );
        }
    }
}

fn simpson_weight(i: usize, n: usize) -> f64 {
    if i == 0 || i == n {
        1.0
    } else if i % 2 == 1 {
        4.0
    } else {
        2.0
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

/// A span of a parametric curve.
#[derive(Debug, Clone)]
enum Param {
    /// Cubic Hermite on `t ∈ [0, h]` in x and y; depth linear in horizontal arc length from
    /// `p0.z` to `p1.z`.
    Hermite {
        p0: DVec3,
        p1: DVec3,
        m0: DVec3,
        m1: DVec3,
        h: f64,
    },
    /// The span `[knots[span], knots[span + 1]]` of a B-spline (depth from the basis too).
    BSpline { curve: Rc<BSpline>, span: usize },
}

impl Param {
    fn range(&self) -> (f64, f64) {
        match self {
            Param::Hermite { h, .. } => (0.0, *h),
            Param::BSpline { curve, span } => (curve.knots[*span], curve.knots[*span + 1]),
        }
    }

    /// Depths at the two ends when depth is linear in horizontal arc length.
    fn linear_depth(&self) -> Option<(f64, f64)> {
        match self {
            Param::Hermite { p0, p1, .. } => Some((p0.z, p1.z)),
            Param::BSpline { .. } => None,
        }
    }

    /// Position and first and second derivatives with respect to the parameter.
    fn eval(&self, t: f64) -> (DVec3, DVec3, DVec3) {
        match self {
            Param::Hermite { p0, p1, m0, m1, h } => hermite(*p0, *p1, *m0, *m1, *h, t),
            Param::BSpline { curve, span } => curve.eval(*span, t),
        }
    }

    /// The arc-length table (horizontal where depth is linear in it, 3-D otherwise): the
    /// parameters, the cumulative length at each, the total, and the length in 3-D.
    fn arc_table(&self) -> (Vec<f64>, Vec<f64>, f64, f64) {
        let (t0, t1) = self.range();
        let depth = self.linear_depth();
        let measure = |v: DVec3| {
            if depth.is_some() {
                horizontal(v)
            } else {
                v.length()
            }
        };
        let ts: Vec<f64> = (0..=TABLE_STEPS)
            .map(|i| t0 + (t1 - t0) * i as f64 / TABLE_STEPS as f64)
            .collect();
        let mut cum = Vec::with_capacity(ts.len());
        let mut prev = self.eval(t0).0;
        let mut total = 0.0;
        for &t in &ts {
            let p = self.eval(t).0;
            total += measure(p - prev);
            cum.push(total);
            prev = p;
        }
        let length_3d = match depth {
            Some((z0, z1)) => total.hypot(z1 - z0),
            None => total,
        };
        (ts, cum, total, length_3d)
    }

    fn sample(&self, spacing_m: f64, first: bool, out: &mut SampledPath) {
        let (t0, t1) = self.range();
        let depth = self.linear_depth();
        let (ts, cum, total, length_3d) = self.arc_table();
        let m = steps(length_3d, spacing_m);
        for k in (if first { 0 } else { 1 })..=m {
            let f = k as f64 / m as f64;
            let t = if k == m {
                t1
            } else if total > MIN_PIECE_M {
                invert_table(&ts, &cum, f * total)
            } else {
                t0 + f * (t1 - t0)
            };
            let (mut p, d1, d2) = self.eval(t);
            if let Some((z0, z1)) = depth {
                p.z = z0 + f * (z1 - z0);
            }
            let side = if k == m { -1.0 } else { 1.0 };
            let (course, curvature) = course_and_curvature(d1, d2, side);
            push_sample(out, p, course, curvature);
        }
    }
}

/// The parameter at which the cumulative length `cum` (tabulated at `ts`) reaches `target`.
fn invert_table(ts: &[f64], cum: &[f64], target: f64) -> f64 {
    if cum.len() < 2 {
        return ts.first().copied().unwrap_or(0.0);
    }
    let i = cum.partition_point(|&c| c < target).clamp(1, cum.len() - 1);
    let (c0, c1) = (cum[i - 1], cum[i]);
    let w = if c1 > c0 {
        ((target - c0) / (c1 - c0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ts[i - 1] + w * (ts[i] - ts[i - 1])
}

/// Cubic Hermite on `[0, h]` with end values `p0`, `p1` and end derivatives `m0`, `m1` (per
/// unit parameter): position, first and second derivative at `t`.
fn hermite(p0: DVec3, p1: DVec3, m0: DVec3, m1: DVec3, h: f64, t: f64) -> (DVec3, DVec3, DVec3) {
    let u = t / h;
    let (u2, u3) = (u * u, u * u * u);
    let (a0, b0) = (m0 * h, m1 * h);
    let p = p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
        + a0 * (u3 - 2.0 * u2 + u)
        + p1 * (-2.0 * u3 + 3.0 * u2)
        + b0 * (u3 - u2);
    let d1 = (p0 * (6.0 * u2 - 6.0 * u)
        + a0 * (3.0 * u2 - 4.0 * u + 1.0)
        + p1 * (-6.0 * u2 + 6.0 * u)
        + b0 * (3.0 * u2 - 2.0 * u))
        / h;
    let d2 = (p0 * (12.0 * u - 6.0)
        + a0 * (6.0 * u - 4.0)
        + p1 * (-12.0 * u + 6.0)
        + b0 * (6.0 * u - 2.0))
        / (h * h);
    (p, d1, d2)
}

// ---------------------------------------------------------------------------------------------
// Dubins.

/// A Dubins word: three pieces, each with a turn sign (+1 course increasing = starboard,
/// −1 port, 0 straight) and a length normalised by the radius.
#[derive(Debug, Clone, Copy)]
struct Word {
    turns: [f64; 3],
    lengths: [f64; 3],
}

impl Word {
    fn total(&self) -> f64 {
        self.lengths.iter().sum()
    }
}

/// `a` mod 2π in [0, 2π), with values within 1e-10 of 2π taken as 0 (so that a zero-length
/// turn does not become a full circle through rounding).
fn mod2pi(a: f64) -> f64 {
    let m = a.rem_euclid(TAU);
    if TAU - m < 1e-10 {
        0.0
    } else {
        m
    }
}

/// Headings at the waypoints: the bisector of the two legs; the first and last along their leg.
fn waypoint_headings(w: &[DVec3]) -> Vec<f64> {
    let legs: Vec<f64> = w.windows(2).map(|p| leg_course(p[0], p[1])).collect();
    let n = w.len();
    (0..n)
        .map(|i| {
            if i == 0 {
                legs[0]
            } else if i == n - 1 {
                legs[n - 2]
            } else {
                legs[i - 1] + 0.5 * wrap_pi(legs[i] - legs[i - 1])
            }
        })
        .collect()
}

/// The six Dubins words in normalised form (Shkel & Lumelsky; LaValle §15.3.1), for start and
/// end headings `alpha`, `beta` relative to the line joining the poses and distance `d` in
/// radii. The textbook formulas are written in a frame where "L" increases the heading; with x
/// north and y east the same algebra holds for the course, and increasing course is a
/// starboard turn, so the textbook L is our +1 (starboard) and R our −1 (port).
fn dubins_words(alpha: f64, beta: f64, d: f64) -> [Option<Word>; 6] {
    let (sa, ca, sb, cb) = (alpha.sin(), alpha.cos(), beta.sin(), beta.cos());
    let c_ab = (alpha - beta).cos();
    let word = |turns: [f64; 3], t: f64, p: f64, q: f64| {
        Some(Word {
            turns,
            lengths: [t, p, q],
        })
    };
    // Textbook LSL: starboard, straight, starboard.
    let p2 = 2.0 + d * d - 2.0 * c_ab + 2.0 * d * (sa - sb);
    let lsl = if p2 >= 0.0 {
        let t1 = (cb - ca).atan2(d + sa - sb);
        word(
            [1.0, 0.0, 1.0],
            mod2pi(t1 - alpha),
            p2.sqrt(),
            mod2pi(beta - t1),
        )
    } else {
        None
    };
    // Textbook RSR: port, straight, port.
    let p2 = 2.0 + d * d - 2.0 * c_ab + 2.0 * d * (sb - sa);
    let rsr = if p2 >= 0.0 {
        let t1 = (ca - cb).atan2(d - sa + sb);
        word(
            [-1.0, 0.0, -1.0],
            mod2pi(alpha - t1),
            p2.sqrt(),
            mod2pi(t1 - beta),
        )
    } else {
        None
    };
    // Textbook LSR: starboard, straight, port.
    let p2 = -2.0 + d * d + 2.0 * c_ab + 2.0 * d * (sa + sb);
    let lsr = if p2 >= 0.0 {
        let p = p2.sqrt();
        let t0 = (-ca - cb).atan2(d + sa + sb) - (-2.0_f64).atan2(p);
        word([1.0, 0.0, -1.0], mod2pi(t0 - alpha), p, mod2pi(t0 - beta))
    } else {
        None
    };
    // Textbook RSL: port, straight, starboard.
    let p2 = -2.0 + d * d + 2.0 * c_ab - 2.0 * d * (sa + sb);
    let rsl = if p2 >= 0.0 {
        let p = p2.sqrt();
        let t0 = (ca + cb).atan2(d - sa - sb) - 2.0_f64.atan2(p);
        word([-1.0, 0.0, 1.0], mod2pi(alpha - t0), p, mod2pi(beta - t0))
    } else {
        None
    };
    // Textbook RLR: port, starboard, port.
    let c = (6.0 - d * d + 2.0 * c_ab + 2.0 * d * (sa - sb)) / 8.0;
    let rlr = if c.abs() <= 1.0 {
        let phi = (ca - cb).atan2(d - sa + sb);
        let p = mod2pi(TAU - c.acos());
        let t = mod2pi(alpha - phi + mod2pi(0.5 * p));
        word(
            [-1.0, 1.0, -1.0],
            t,
            p,
            mod2pi(alpha - beta - t + mod2pi(p)),
        )
    } else {
        None
    };
    // Textbook LRL: starboard, port, starboard.
    let c = (6.0 - d * d + 2.0 * c_ab + 2.0 * d * (sb - sa)) / 8.0;
    let lrl = if c.abs() <= 1.0 {
        let phi = (ca - cb).atan2(d + sa - sb);
        let p = mod2pi(TAU - c.acos());
        let t = mod2pi(-alpha - phi + 0.5 * p);
        word([1.0, -1.0, 1.0], t, p, mod2pi(beta - alpha - t + mod2pi(p)))
    } else {
        None
    };
    [lsl, rsr, lsr, rsl, rlr, lrl]
}

/// The shortest Dubins word from pose `(a, ha)` to pose `(b, hb)` with radius `r`.
fn shortest_word(a: DVec3, ha: f64, b: DVec3, hb: f64, r: f64) -> Word {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let d = dx.hypot(dy) / r;
    let theta = mod2pi(dy.atan2(dx));
    let (alpha, beta) = (mod2pi(ha - theta), mod2pi(hb - theta));
    dubins_words(alpha, beta, d)
        .into_iter()
        .flatten()
        .min_by(|x, y| x.total().total_cmp(&y.total()))
        .unwrap_or(Word {
            turns: [0.0; 3],
            lengths: [d, 0.0, 0.0],
        })
}

fn dubins_pieces(w: &[DVec3], r: f64) -> Result<Vec<Piece>, GenerateError> {
    require_horizontal_legs(w, "Dubins")?;
    let headings = waypoint_headings(w);
    let mut pieces = Vec::new();
    for i in 0..w.len() - 1 {
        let word = shortest_word(w[i], headings[i], w[i + 1], headings[i + 1], r);
        push_word(&mut pieces, w[i], headings[i], w[i + 1].z, r, &word);
    }
    Ok(pieces)
}

/// Appends the pieces of `word` from pose `(start, course)`, depth running linearly with arc
/// length to `z_end`.
fn push_word(pieces: &mut Vec<Piece>, start: DVec3, course: f64, z_end: f64, r: f64, word: &Word) {
    let total = word.total() * r;
    let (mut pos, mut course, mut done) = (start, course, 0.0);
    for (turn, len) in word.turns.iter().zip(word.lengths) {
        let length_m = len * r;
        if length_m < MIN_PIECE_M {
            continue;
        }
        done += length_m;
        let spiral = Spiral {
            start: pos,
            course0: course,
            k0: turn / r,
            dk: 0.0,
            length_m,
            z_end: start.z + (z_end - start.z) * (done / total).min(1.0),
        };
        pos = spiral.point(1.0);
        course = spiral.course(length_m);
        pieces.push(Piece::Spiral(spiral));
    }
}

// ---------------------------------------------------------------------------------------------
// Clothoids.

/// A rounded corner: two Euler spirals from `entry`, each of horizontal length `len`.
#[derive(Debug, Clone, Copy)]
struct Corner {
    entry: DVec3,
    course_in: f64,
    /// +1 starboard, −1 port.
    sign: f64,
    len: f64,
    peak: f64,
    z_mid: f64,
    z_exit: f64,
}

/// `(∫₀¹ cos(θe u²) du, ∫₀¹ sin(θe u²) du)` by composite Simpson's rule: the end of a unit
/// spiral that turns by `θe` with curvature rising linearly from 0.
fn unit_spiral(theta_e: f64) -> (f64, f64) {
    let n = SIMPSON_INTERVALS;
    let h = 1.0 / n as f64;
    let (mut sx, mut sy) = (0.0, 0.0);
    for i in 0..=n {
        let u = i as f64 * h;
        let w = simpson_weight(i, n);
        sx += w * (theta_e * u * u).cos();
        sy += w * (theta_e * u * u).sin();
    }
    (sx * h / 3.0, sy * h / 3.0)
}

/// The corner at interior waypoint `i`, or none where the legs are (nearly) in line.
fn corner(w: &[DVec3], i: usize, kmax: f64) -> Result<Option<Corner>, GenerateError> {
    let course_in = leg_course(w[i - 1], w[i]);
    let delta = wrap_pi(leg_course(w[i], w[i + 1]) - course_in);
    if delta.abs() < 1e-9 {
        return Ok(None);
    }
    let half = 0.5 * delta.abs();
    // Each spiral: curvature 0 → kmax over `len` turns by kmax·len/2 = |δ|/2.
    let len = delta.abs() / kmax;
    let (xh, yh) = unit_spiral(half);
    // By symmetry the waypoint lies on the corner's bisector: tangent length X + Y tan(θe).
    let tangent = len * (xh + yh * half.tan());
    let (leg_in, leg_out) = (horizontal(w[i] - w[i - 1]), horizontal(w[i + 1] - w[i]));
    let available = 0.5 * leg_in.min(leg_out);
    if !(tangent.is_finite() && tangent <= available) {
        return Err(GenerateError::ClothoidDoesNotFit {
            index: i,
            needed_m: tangent,
            available_m: available,
            max_curvature_per_m: kmax,
        });
    }
    Ok(Some(Corner {
        entry: w[i] + (w[i - 1] - w[i]) * (tangent / leg_in),
        course_in,
        sign: delta.signum(),
        len,
        peak: kmax,
        z_mid: w[i].z,
        z_exit: w[i].z + (w[i + 1].z - w[i].z) * (tangent / leg_out),
    }))
}

fn clothoid_pieces(w: &[DVec3], kmax: f64) -> Result<Vec<Piece>, GenerateError> {
    require_horizontal_legs(w, "clothoid")?;
    let n = w.len();
    let mut corners = vec![None; n];
    for (i, c) in corners.iter_mut().enumerate().take(n - 1).skip(1) {
        *c = corner(w, i, kmax)?;
    }
    let mut pieces = Vec::new();
    let mut pos = w[0];
    for i in 0..n - 1 {
        let target = corners[i + 1].map_or(w[i + 1], |c: Corner| c.entry);
        if (target - pos).length() >= MIN_PIECE_M {
            pieces.push(Piece::Spiral(Spiral::line(pos, target)));
        }
        pos = target;
        if let Some(c) = corners[i + 1] {
            pos = push_corner(&mut pieces, pos, &c);
        }
    }
    Ok(pieces)
}

/// Appends a corner's two spirals starting at `pos`; returns where they end.
fn push_corner(pieces: &mut Vec<Piece>, pos: DVec3, c: &Corner) -> DVec3 {
    let rate = c.sign * c.peak / c.len;
    let first = Spiral {
        start: pos,
        course0: c.course_in,
        k0: 0.0,
        dk: rate,
        length_m: c.len,
        z_end: c.z_mid,
    };
    let mid = first.point(1.0);
    let second = Spiral {
        start: mid,
        course0: first.course(c.len),
        k0: c.sign * c.peak,
        dk: -rate,
        length_m: c.len,
        z_end: c.z_exit,
    };
    let end = second.point(1.0);
    pieces.push(Piece::Spiral(first));
    pieces.push(Piece::Spiral(second));
    end
}

// ---------------------------------------------------------------------------------------------
// Hermite splines (CHSI, monotone CHSI, natural spline in Hermite form).

/// Chord lengths between consecutive waypoints (the parameter steps).
fn chords(w: &[DVec3]) -> Vec<f64> {
    w.windows(2).map(|p| (p[1] - p[0]).length()).collect()
}

fn hermite_pieces(w: &[DVec3], h: &[f64], m: &[DVec3]) -> Vec<Piece> {
    (0..w.len() - 1)
        .map(|i| {
            Piece::Param(Param::Hermite {
                p0: w[i],
                p1: w[i + 1],
                m0: m[i],
                m1: m[i + 1],
                h: h[i],
            })
        })
        .collect()
}

/// Catmull-Rom tangents for a non-uniform parameter; one-sided at the ends.
fn catmull_rom_tangents(w: &[DVec3], h: &[f64]) -> Vec<DVec3> {
    let n = w.len();
    (0..n)
        .map(|k| {
            if k == 0 {
                (w[1] - w[0]) / h[0]
            } else if k == n - 1 {
                (w[n - 1] - w[n - 2]) / h[n - 2]
            } else {
                (w[k + 1] - w[k - 1]) / (h[k - 1] + h[k])
            }
        })
        .collect()
}

/// Fritsch–Carlson monotone tangents for one coordinate `v` with parameter steps `h`.
fn fritsch_carlson(v: &[f64], h: &[f64]) -> Vec<f64> {
    let n = v.len();
    let delta: Vec<f64> = (0..n - 1).map(|k| (v[k + 1] - v[k]) / h[k]).collect();
    let mut m = vec![0.0; n];
    m[0] = delta[0];
    m[n - 1] = delta[n - 2];
    for k in 1..n - 1 {
        m[k] = if delta[k - 1] * delta[k] <= 0.0 {
            0.0
        } else {
            0.5 * (delta[k - 1] + delta[k])
        };
    }
    for k in 0..n - 1 {
        if delta[k] == 0.0 {
            m[k] = 0.0;
            m[k + 1] = 0.0;
            continue;
        }
        let (a, b) = (m[k] / delta[k], m[k + 1] / delta[k]);
        let s = a * a + b * b;
        if s > 9.0 {
            let tau = 3.0 / s.sqrt();
            m[k] = tau * a * delta[k];
            m[k + 1] = tau * b * delta[k];
        }
    }
    m
}

fn monotone_tangents(w: &[DVec3], h: &[f64]) -> Vec<DVec3> {
    let coord = |f: fn(&DVec3) -> f64| fritsch_carlson(&w.iter().map(f).collect::<Vec<_>>(), h);
    let (mx, my, mz) = (coord(|p| p.x), coord(|p| p.y), coord(|p| p.z));
    (0..w.len())
        .map(|i| DVec3::new(mx[i], my[i], mz[i]))
        .collect()
}

/// Tangents of the natural cubic spline: second derivatives `M` from
/// `h_{i−1}M_{i−1} + 2(h_{i−1}+h_i)M_i + h_i M_{i+1} = 6(δ_i − δ_{i−1})`, `M_0 = M_n = 0`
/// (Thomas algorithm, all three coordinates at once), then
/// `S'(t_i) = δ_i − h_i(2M_i + M_{i+1})/6` and at the last point
/// `δ_{n−1} + h_{n−1}(M_{n−1} + 2M_n)/6`.
fn natural_tangents(w: &[DVec3], h: &[f64]) -> Vec<DVec3> {
    let n = w.len();
    let delta: Vec<DVec3> = (0..n - 1).map(|i| (w[i + 1] - w[i]) / h[i]).collect();
    let mut mm = vec![DVec3::ZERO; n];
    let k = n.saturating_sub(2);
    let mut c_prime = vec![0.0; k];
    let mut d_prime = vec![DVec3::ZERO; k];
    for j in 0..k {
        let i = j + 1;
        let (a, b, c) = (h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i]);
        let rhs = (delta[i] - delta[i - 1]) * 6.0;
        let (cp, dp) = if j == 0 {
            (0.0, DVec3::ZERO)
        } else {
            (c_prime[j - 1], d_prime[j - 1])
        };
        let denom = b - a * cp;
        c_prime[j] = c / denom;
        d_prime[j] = (rhs - dp * a) / denom;
    }
    for j in (0..k).rev() {
        let next = mm[j + 2];
        mm[j + 1] = d_prime[j] - next * c_prime[j];
    }
    (0..n)
        .map(|i| {
            if i < n - 1 {
                delta[i] - (mm[i] * 2.0 + mm[i + 1]) * (h[i] / 6.0)
            } else {
                delta[n - 2] + (mm[n - 2] + mm[n - 1] * 2.0) * (h[n - 2] / 6.0)
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// B-splines.

/// A clamped B-spline with its derivative curves (control points of `p'` and `p''`, on the
/// knot vector with one and two knots taken off each end).
#[derive(Debug)]
struct BSpline {
    degree: usize,
    knots: Vec<f64>,
    ctrl: Vec<DVec3>,
    d1: Vec<DVec3>,
    d2: Vec<DVec3>,
}

impl BSpline {
    /// Clamped uniform knots `0 (degree+1 times), 1, …, n−degree (degree+1 times)`.
    fn new(ctrl: &[DVec3], degree: usize) -> BSpline {
        let spans = ctrl.len() - degree;
        let mut knots = vec![0.0; degree + 1];
        knots.extend((1..spans).map(|i| i as f64));
        knots.extend(std::iter::repeat_n(spans as f64, degree + 1));
        let d1 = derivative_controls(&knots, ctrl, degree);
        let d2 = if degree >= 1 {
            derivative_controls(&knots[1..knots.len() - 1], &d1, degree - 1)
        } else {
            Vec::new()
        };
        BSpline {
            degree,
            knots,
            ctrl: ctrl.to_vec(),
            d1,
            d2,
        }
    }

    /// Position, first and second derivative on knot span `span` (degree ≤ span < n) at `t`.
    fn eval(&self, span: usize, t: f64) -> (DVec3, DVec3, DVec3) {
        let p = self.degree;
        let len = self.knots.len();
        let pos = de_boor(&self.knots, &self.ctrl, p, span, t);
        let d1 = if p >= 1 {
            de_boor(&self.knots[1..len - 1], &self.d1, p - 1, span - 1, t)
        } else {
            DVec3::ZERO
        };
        let d2 = if p >= 2 {
            de_boor(&self.knots[2..len - 2], &self.d2, p - 2, span - 2, t)
        } else {
            DVec3::ZERO
        };
        (pos, d1, d2)
    }
}

/// Control points of the derivative of a B-spline of `degree` on `knots`:
/// `Q_i = degree (P_{i+1} − P_i) / (u_{i+degree+1} − u_{i+1})`.
fn derivative_controls(knots: &[f64], ctrl: &[DVec3], degree: usize) -> Vec<DVec3> {
    if degree == 0 {
        return Vec::new();
    }
    (0..ctrl.len().saturating_sub(1))
        .map(|i| (ctrl[i + 1] - ctrl[i]) * (degree as f64 / (knots[i + degree + 1] - knots[i + 1])))
        .collect()
}

/// De Boor's algorithm on knot span `k` (`knots[k] ≤ t ≤ knots[k+1]`, `k ≥ degree`).
fn de_boor(knots: &[f64], ctrl: &[DVec3], degree: usize, k: usize, t: f64) -> DVec3 {
    let mut d: Vec<DVec3> = (0..=degree).map(|j| ctrl[j + k - degree]).collect();
    for r in 1..=degree {
        for j in (r..=degree).rev() {
            let i = j + k - degree;
            let denom = knots[i + 1 + degree - r] - knots[i];
            let alpha = if denom > 0.0 {
                (t - knots[i]) / denom
            } else {
                0.0
            };
            d[j] = d[j - 1] * (1.0 - alpha) + d[j] * alpha;
        }
    }
    d[degree]
}

fn bspline_pieces(w: &[DVec3], degree: usize) -> Vec<Piece> {
    let curve = Rc::new(BSpline::new(w, degree));
    (degree..w.len())
        .map(|span| {
            Piece::Param(Param::BSpline {
                curve: Rc::clone(&curve),
                span,
            })
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Report helpers.

/// Joint reports from the one-sided ends of consecutive pieces, and the largest one-sided
/// absolute curvature met.
fn joint_reports(pieces: &[Piece], path: &SampledPath) -> (Vec<JointReport>, f64) {
    let same_count = path.joints.len() + 1 == pieces.len();
    let mut max_k = 0.0_f64;
    let reports: Vec<JointReport> = pieces
        .windows(2)
        .enumerate()
        .map(|(i, pair)| {
            let (a, b) = (pair[0].end_state(true), pair[1].end_state(false));
            max_k = max_k.max(a.curvature.abs()).max(b.curvature.abs());
            let sample = if same_count {
                path.joints[i]
            } else {
                nearest_sample(a.p, &path.points)
            };
            joint_report(sample, &a, &b)
        })
        .collect();
    (reports, max_k)
}

fn joint_report(sample: usize, a: &End, b: &End) -> JointReport {
    let g0 = (b.p - a.p).length() < G0_GAP_M;
    let kink_deg = wrap_pi(b.course - a.course).abs().to_degrees();
    let g1 = g0 && kink_deg < G1_KINK_DEG;
    let jump = b.curvature - a.curvature;
    let tol = G2_RELATIVE_JUMP * a.curvature.abs().max(b.curvature.abs()) + G2_ABSOLUTE_JUMP_PER_M;
    JointReport {
        sample,
        position_ned_m: a.p,
        g0,
        g1,
        g2: g1 && jump.abs() <= tol,
        kink_deg,
        curvature_jump_per_m: jump,
    }
}

fn nearest_sample(p: DVec3, points: &[DVec3]) -> usize {
    points
        .iter()
        .enumerate()
        .min_by(|x, y| (*x.1 - p).length().total_cmp(&(*y.1 - p).length()))
        .map_or(0, |(i, _)| i)
}

fn distance_to_polyline(p: DVec3, points: &[DVec3]) -> f64 {
    if points.len() == 1 {
        return (p - points[0]).length();
    }
    points
        .windows(2)
        .map(|s| distance_to_segment(p, s[0], s[1]))
        .fold(f64::INFINITY, f64::min)
}

fn distance_to_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let l2 = d.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - p).length()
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
