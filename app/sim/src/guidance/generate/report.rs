//! The path report (Lekkas & Fossen §3.2): continuity at every joint from the analytic
//! one-sided values of the pieces that meet there, length, precision and control.

#[allow(unused_imports)]
use super::*;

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

pub(super) fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

pub(super) fn method_name(method: &Method) -> String {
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

pub(super) fn control_of(method: &Method) -> Control {
    match method {
        Method::MonotoneChsi => Control::Partial,
        Method::NaturalSpline => Control::Global,
        _ => Control::Local,
    }
}

// ---------------------------------------------------------------------------------------------
// Validation and building the pieces.

/// Joint reports from the one-sided ends of consecutive pieces, and the largest one-sided
/// absolute curvature met.
pub(super) fn joint_reports(pieces: &[Piece], path: &SampledPath) -> (Vec<JointReport>, f64) {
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

pub(super) fn joint_report(sample: usize, a: &End, b: &End) -> JointReport {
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

pub(super) fn nearest_sample(p: DVec3, points: &[DVec3]) -> usize {
    points
        .iter()
        .enumerate()
        .min_by(|x, y| (*x.1 - p).length().total_cmp(&(*y.1 - p).length()))
        .map_or(0, |(i, _)| i)
}

pub(super) fn distance_to_polyline(p: DVec3, points: &[DVec3]) -> f64 {
    if points.len() == 1 {
        return (p - points[0]).length();
    }
    points
        .windows(2)
        .map(|s| distance_to_segment(p, s[0], s[1]))
        .fold(f64::INFINITY, f64::min)
}

pub(super) fn distance_to_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let l2 = d.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - p).length()
}
