//! The recovery planner (the recovery study's §2.2): a path in the platform's frame, in three
//! stages, with the speed relative to the platform wanted at each point.
//!
//! - Stage 0, only for a start ahead of the start area: turn back and fly into the area (the
//!   relative speed raised so the vehicle keeps way on through the water against the
//!   platform's motion).
//! - Stage 1 (P0 → P1): clothoids and a circular arc turn the vehicle to the platform's heading
//!   at constant depth (the road-layout transition curve: curvature rising linearly to 1/R,
//!   the arc, curvature falling back to 0).
//! - Stage 2 (P1 → P2): a leg that brings it behind the recovery point at the recovery point's
//!   depth: the lateral offset is removed by a turn toward the axis, a straight, and the turn
//!   back (each turn clothoid, arc, clothoid, so the curvature is continuous), gentle when
//!   there is room and up to square across when the start is close; the depth along a smooth
//!   trapezoid of slope (smooth ramps, a constant climb or dive no steeper than the limit).
//! - Stage 3 (P2 → P3): the final approach, straight along the cage's axis into it, sampled more
//!   finely than the other two stages.
//!
//! The horizontal curvature never exceeds 1/R, with R no smaller than the vehicle's turning
//! radius (6 m for the REMUS 100). Where stage 2 is too short for its depth change at the slope
//! limit, the depth change begins earlier, inside stage 1 (the study keeps stage 1 level; a
//! start close behind the platform with a large depth offset cannot otherwise be planned).

use glam::DVec3;
use std::f64::consts::FRAC_PI_2;

/// How to plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanParams {
    /// Radius of stage 1's arc and stage 2's tightest bend (m).
    pub turn_radius_m: f64,
    /// The vehicle's own turning radius (m): `turn_radius_m` may not be smaller.
    pub vehicle_radius_m: f64,
    /// Length of each of stage 1's clothoids (m).
    pub clothoid_m: f64,
    /// Length of stage 3, the final approach (m).
    pub final_leg_m: f64,
    /// Spacing of the points of stages 1 and 2 (m).
    pub spacing_m: f64,
    /// Spacing of the points of stage 3 (m).
    pub final_spacing_m: f64,
    /// Speed relative to the platform in stages 1 and 2 (m/s).
    pub approach_speed_mps: f64,
    /// Speed relative to the platform in stage 3 and at the recovery point (m/s).
    pub arrival_speed_mps: f64,
    /// Path length over which the speed falls from the approach to the arrival speed, ending
    /// where stage 3 begins (m).
    pub slowdown_m: f64,
    /// Steepest climb or dive of the path (rad).
    pub max_slope_rad: f64,
    /// How far the path runs on past the recovery point (m), so the vehicle has a path until
    /// it arrives.
    pub overrun_m: f64,
    /// The platform's speed (m/s) and yaw rate (rad/s): a point fixed in its frame moves with
    /// it, so the vehicle's speed through the water at a point is that point's velocity plus
    /// the relative velocity wanted there.
    pub platform_speed_mps: f64,
    /// The platform's yaw rate (rad/s; negative to port).
    pub platform_yaw_rate_radps: f64,
    /// The fastest the vehicle may go through the water (m/s): each point's relative speed is
    /// capped so that it need not go faster; 0 for no cap.
    pub top_speed_mps: f64,
    /// The slowest it may go through the water on the leg back into the start area and the
    /// turn after it (stages 0 and 1; m/s; steering needs way on): there the relative speed
    /// is raised so that the speed through the water along the path is at least this.
    pub min_water_speed_mps: f64,
    /// The nearest edge of the start area behind the recovery point (m, negative): a start
    /// ahead of it first turns back and flies to this distance behind (stage 0), then plans
    /// as from inside the area. None: every start is planned from where it is.
    pub start_area_front_m: Option<f64>,
}

impl Default for PlanParams {
    fn default() -> PlanParams {
        PlanParams {
            turn_radius_m: 10.0,
            vehicle_radius_m: 6.0,
            clothoid_m: 10.0,
            final_leg_m: 10.0,
            spacing_m: 1.0,
            final_spacing_m: 0.1,
            approach_speed_mps: 1.0,
            arrival_speed_mps: 0.5,
            slowdown_m: 20.0,
            max_slope_rad: 30f64.to_radians(),
            overrun_m: 3.0,
            platform_speed_mps: 0.0,
            platform_yaw_rate_radps: 0.0,
            top_speed_mps: 0.0,
            min_water_speed_mps: 0.0,
            start_area_front_m: None,
        }
    }
}

/// One point of the plan, in the platform's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanPoint {
    /// Position (m).
    pub position_m: DVec3,
    /// Unit tangent (3-D).
    pub tangent: DVec3,
    /// Speed wanted here relative to the platform (m/s).
    pub speed_mps: f64,
    /// Horizontal curvature (1/m; positive turning to starboard).
    pub curvature_per_m: f64,
    /// Stage 1, 2 or 3 (0: flying back into the start area).
    pub stage: u8,
}

/// A planned path.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Its points in order.
    pub points: Vec<PlanPoint>,
    /// Index of the first point of stage 2 and of stage 3.
    pub stage_starts: [usize; 2],
}

/// Why a start cannot be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A parameter is out of range.
    #[error("plan.{field}: {message}")]
    Param {
        /// The field.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// Stage 1 ends too close behind stage 3 for its lateral offset.
    #[error(
        "the start is too close behind the platform: stage 2 has {available_m:.1} m to remove a \
         lateral offset of {offset_m:.1} m and needs {needed_m:.1} m for a {radius_m} m radius"
    )]
    TooClose {
        /// Length stage 2 has along the platform's axis (m).
        available_m: f64,
        /// Length it needs (m).
        needed_m: f64,
        /// Lateral offset (m).
        offset_m: f64,
        /// Bend radius (m).
        radius_m: f64,
    },
    /// A point of the path moves with the turning platform faster than the vehicle can go.
    #[error(
        "the plan point at ({x_m:.1}, {y_m:.1}) m in the platform's frame moves at \
         {point_mps:.2} m/s with the platform's turn; the vehicle can hold at most \
         {top_mps:.2} m/s through the water"
    )]
    TooFast {
        /// The point along the axis (m).
        x_m: f64,
        /// The point across (m).
        y_m: f64,
        /// Its speed over ground (m/s).
        point_mps: f64,
        /// The vehicle's top speed (m/s).
        top_mps: f64,
    },
    /// The depth change does not fit at the slope limit.
    #[error(
        "a depth change of {depth_m:.1} m needs {needed_m:.1} m of path at {slope_deg}° and \
         stages 1 and 2 have {available_m:.1} m"
    )]
    TooSteep {
        /// Depth change (m).
        depth_m: f64,
        /// Path it needs (m).
        needed_m: f64,
        /// Path there is (m).
        available_m: f64,
        /// Slope limit (deg).
        slope_deg: f64,
    },
}

/// Integration step of the horizontal path (m).
const DS_M: f64 = 0.01;

/// The longest a plan's radius, clothoid, final leg, slow-down or overrun may be (m): ten times
/// the study's and far beyond an AUV's turning circle, and within what the planner integrates
/// (every [`DS_M`]) in a few megabytes.
pub const MAX_PLAN_LENGTH_M: f64 = 2_000.0;

/// The fastest a plan's relative speeds may be (m/s): several times any AUV's top speed.
pub const MAX_PLAN_SPEED_MPS: f64 = 20.0;

/// The depth profile: a smooth trapezoid of slope from `s_a` to `s_b`, from depth `z_a` to
/// `z_b`; ramps of `ramp_m` each.
#[derive(Debug, Clone, Copy)]
struct Vertical {
    s_a: f64,
    s_b: f64,
    z_a: f64,
    z_b: f64,
    ramp_m: f64,
    peak_slope: f64,
}

impl Vertical {
    fn new(s_a: f64, s_b: f64, z_a: f64, z_b: f64) -> Vertical {
        let len = (s_b - s_a).max(0.0);
        let ramp_m = (len / 3.0).min(10.0);
        // Each smooth ramp contributes half its length at full slope.
        let full = len - ramp_m;
        let peak_slope = if full > 0.0 { (z_b - z_a) / full } else { 0.0 };
        Vertical {
            s_a,
            s_b,
            z_a,
            z_b,
            ramp_m,
            peak_slope,
        }
    }

    /// Depth and slope dz/ds at path length `s`.
    fn at(&self, s: f64) -> (f64, f64) {
        if s <= self.s_a || self.s_b <= self.s_a {
            return (self.z_a, 0.0);
        }
        if s >= self.s_b {
            return (self.z_b, 0.0);
        }
        let (r, k) = (self.ramp_m, self.peak_slope);
        // ∫ smoothstep(t) dt = t³ − t⁴/2 (times the ramp's length).
        let ramp_integral = |t: f64| r * (t.powi(3) - 0.5 * t.powi(4));
        let smooth3 = |t: f64| t * t * (3.0 - 2.0 * t);
        let x = s - self.s_a;
        let len = self.s_b - self.s_a;
        if x < r {
            let t = x / r;
            (self.z_a + k * ramp_integral(t), k * smooth3(t))
        } else if x <= len - r {
            (self.z_a + k * (0.5 * r + (x - r)), k)
        } else {
            let t = (len - x) / r;
            (self.z_b - k * ramp_integral(t), k * smooth3(t))
        }
    }
}

/// A horizontal sample: position, heading, curvature, path length.
#[derive(Debug, Clone, Copy)]
struct Sample {
    x: f64,
    y: f64,
    heading: f64,
    curvature: f64,
    s: f64,
    stage: u8,
}

/// Plans from `start_m` (platform frame) with heading `yaw_rad` relative to the platform's.
pub fn plan(start_m: DVec3, yaw_rad: f64, p: &PlanParams) -> Result<Plan, PlanError> {
    check(p)?;
    let mut samples: Vec<Sample> = Vec::new();
    // Stage 1: the turn to the platform's heading.
    let mut cur = Sample {
        x: start_m.x,
        y: start_m.y,
        heading: yaw_rad,
        curvature: 0.0,
        s: 0.0,
        stage: 1,
    };
    samples.push(cur);
    // Stage 0: a start ahead of the start area turns back and flies into it.
    if let Some(front) = p.start_area_front_m.filter(|&f| start_m.x > f) {
        let back_to = front - (0.1 * front.abs()).clamp(2.0, 20.0);
        cur.stage = 0;
        samples[0].stage = 0;
        let toward = std::f64::consts::PI;
        let about = crate::math::wrap_pi(toward - cur.heading);
        turn(&mut cur, about, p, 0, &mut samples);
        cur.heading = toward;
        let back = (cur.x - back_to).max(0.0);
        straight(&mut cur, back, 0, &mut samples);
    }
    let delta = -crate::math::wrap_pi(cur.heading);
    turn(&mut cur, delta, p, 1, &mut samples);
    // The turn ends on the platform's heading exactly (to rounding).
    cur.heading = 0.0;
    // Stage 2: the lateral offset removed over the length left before stage 3: a turn toward
    // the axis, a straight leg, the turn back (each turn clothoid, arc, clothoid), with a
    // straight run along the axis first when the offset is small.
    let (x1, y1) = (cur.x, cur.y);
    let x2 = -p.final_leg_m;
    let available = x2 - x1;
    let stage2_from = samples.len();
    let shift = -y1;
    // θc: the steepest turn the S may use (its two turns alone make the shift, or square
    // across); X(θ), the S's length along the axis, falls from infinity at θ → 0 to X(θc).
    let theta_c = if shift.abs() < 1e-9 {
        0.0
    } else {
        max_turn_for_shift(shift, p)
    };
    let needed = if theta_c > 0.0 {
        s_curve_extent(theta_c, shift, p).0
    } else {
        0.0
    };
    if available < needed.max(p.spacing_m) {
        return Err(PlanError::TooClose {
            available_m: available,
            needed_m: needed.max(p.spacing_m),
            offset_m: y1.abs(),
            radius_m: p.turn_radius_m,
        });
    }
    if theta_c == 0.0 {
        straight(&mut cur, available, 2, &mut samples);
    } else {
        // The turn angle whose S spans exactly the length there is: the gentlest that fits.
        let (mut lo, mut hi) = (1e-9, theta_c);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if s_curve_extent(mid, shift, p).0 > available {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let theta = hi;
        let (x_theta, line_m) = s_curve_extent(theta, shift, p);
        let sign = shift.signum();
        turn(&mut cur, sign * theta, p, 2, &mut samples);
        straight(&mut cur, line_m, 2, &mut samples);
        turn(&mut cur, -sign * theta, p, 2, &mut samples);
        // Whatever the bisection leaves (a hair), flown straight.
        straight(&mut cur, (available - x_theta).max(0.0), 2, &mut samples);
        cur.heading = 0.0;
    }
    // Rounding leaves the end a hair off the axis point: snap it.
    if let Some(last) = samples.last_mut() {
        last.x = x2;
        last.y = 0.0;
    }
    cur.x = x2;
    cur.y = 0.0;
    let s1 = samples[stage2_from].s;
    let s2 = cur.s;
    // Stage 3: straight along the axis into the cage and a little past the recovery point.
    let stage3_from = samples.len();
    let n3 = ((p.final_leg_m + p.overrun_m) / DS_M).round() as usize;
    for i in 1..=n3 {
        cur.x = x2 + i as f64 * DS_M;
        cur.y = 0.0;
        cur.heading = 0.0;
        cur.curvature = 0.0;
        cur.s = s2 + i as f64 * DS_M;
        cur.stage = 3;
        samples.push(cur);
    }
    // The depth profile, in stage 2 if it fits at the slope limit, else begun earlier.
    let dz = -start_m.z;
    let fits = |len: f64| {
        let ramp = (len / 3.0).min(10.0);
        len - ramp > 0.0 && dz.abs() / (len - ramp) <= p.max_slope_rad.tan() + 1e-12
    };
    let s_a = if dz.abs() < 1e-9 || fits(s2 - s1) {
        s1
    } else {
        let needed = dz.abs() / p.max_slope_rad.tan() + 10.0;
        if needed > s2 || !fits(needed) {
            return Err(PlanError::TooSteep {
                depth_m: dz.abs(),
                needed_m: needed,
                available_m: s2,
                slope_deg: p.max_slope_rad.to_degrees(),
            });
        }
        s2 - needed
    };
    let vertical = Vertical::new(s_a, s2, start_m.z, 0.0);
    // Points at the stages' spacings, each with its depth, tangent and speed.
    let speed_at = |s: f64| {
        let from = s2 - p.slowdown_m;
        if s <= from {
            p.approach_speed_mps
        } else if s >= s2 {
            p.arrival_speed_mps
        } else {
            let t = (s - from) / p.slowdown_m;
            let w = t * t * (3.0 - 2.0 * t);
            p.approach_speed_mps + (p.arrival_speed_mps - p.approach_speed_mps) * w
        }
    };
    let mut points = Vec::new();
    let mut stage_starts = [0, 0];
    let mut next_s = 0.0;
    for (i, smp) in samples.iter().enumerate() {
        let spacing = if smp.stage == 3 {
            p.final_spacing_m
        } else {
            p.spacing_m
        };
        let first_of_stage = i == stage2_from || i == stage3_from;
        if smp.s + 1e-9 < next_s && !first_of_stage && i + 1 != samples.len() {
            continue;
        }
        if i == stage2_from {
            stage_starts[0] = points.len();
        }
        if i == stage3_from {
            stage_starts[1] = points.len();
        }
        let (z, slope) = vertical.at(smp.s);
        let tangent = DVec3::new(smp.heading.cos(), smp.heading.sin(), slope).normalize();
        points.push(PlanPoint {
            position_m: DVec3::new(smp.x, smp.y, z),
            tangent,
            speed_mps: speed_at(smp.s),
            curvature_per_m: smp.curvature,
            stage: smp.stage,
        });
        next_s = smp.s + spacing;
    }
    if p.top_speed_mps > 0.0 {
        cap_speeds(&mut points, p)?;
    }
    Ok(Plan {
        points,
        stage_starts,
    })
}

/// Caps each point's relative speed so the speed through the water, the point's own velocity
/// plus the relative velocity along the tangent, stays within the vehicle's top speed.
fn cap_speeds(points: &mut [PlanPoint], p: &PlanParams) -> Result<(), PlanError> {
    let top = p.top_speed_mps;
    for q in points.iter_mut() {
        let r = q.position_m;
        let a = DVec3::new(
            p.platform_speed_mps - p.platform_yaw_rate_radps * r.y,
            p.platform_yaw_rate_radps * r.x,
            0.0,
        );
        let at = a.dot(q.tangent);
        let disc = at * at - a.length_squared() + top * top;
        let cap = if disc >= 0.0 { -at + disc.sqrt() } else { -1.0 };
        // On the leg back into the start area and the turn about after it (stages 0 and 1),
        // the water speed along the tangent, (a + v t)·t, no less than the minimum (elsewhere
        // the plan's own speeds hold; from inside the area the floor lies below them).
        let floor = if q.stage <= 1 {
            p.min_water_speed_mps - at
        } else {
            f64::NEG_INFINITY
        };
        q.speed_mps = q.speed_mps.max(floor);
        if cap < 0.05 || floor > cap {
            return Err(PlanError::TooFast {
                x_m: r.x,
                y_m: r.y,
                point_mps: a.length(),
                top_mps: top,
            });
        }
        q.speed_mps = q.speed_mps.min(cap);
    }
    Ok(())
}

/// Integrates a turn of `delta` (rad) from `cur`: clothoid, arc at 1/R, clothoid (without
/// the arc, and with shorter clothoids of a lower peak curvature, when the turn is too small
/// for full ones).
fn turn(cur: &mut Sample, delta: f64, p: &PlanParams, stage: u8, out: &mut Vec<Sample>) {
    if delta.abs() <= 1e-12 {
        return;
    }
    let k_max = 1.0 / p.turn_radius_m;
    // The clothoids' sharpness (curvature per metre) is fixed: a turn too small for full
    // clothoids gets shorter ones with a lower peak, and no arc.
    let sharpness = k_max / p.clothoid_m;
    let (k_peak, arc_m, lc) = if delta.abs() >= k_max * p.clothoid_m {
        (
            k_max,
            (delta.abs() - k_max * p.clothoid_m) / k_max,
            p.clothoid_m,
        )
    } else {
        let k = (delta.abs() * sharpness).sqrt();
        (k, 0.0, k / sharpness)
    };
    let total = 2.0 * lc + arc_m;
    let sign = delta.signum();
    let kappa = |s: f64| {
        sign * if s < lc {
            k_peak * s / lc
        } else if s < lc + arc_m {
            k_peak
        } else {
            k_peak * ((total - s) / lc).max(0.0)
        }
    };
    let n = (total / DS_M).ceil() as usize;
    let h = total / n as f64;
    for i in 0..n {
        let s0 = i as f64 * h;
        // Midpoint rule for heading and position.
        let k_mid = kappa(s0 + 0.5 * h);
        let heading_mid = cur.heading + 0.5 * h * k_mid;
        cur.x += h * heading_mid.cos();
        cur.y += h * heading_mid.sin();
        cur.heading += h * k_mid;
        cur.s += h;
        cur.curvature = kappa(s0 + h);
        cur.stage = stage;
        out.push(*cur);
    }
}

/// A straight run of `length_m` on the current heading.
fn straight(cur: &mut Sample, length_m: f64, stage: u8, out: &mut Vec<Sample>) {
    if length_m <= 1e-12 {
        return;
    }
    let n = (length_m / DS_M).ceil() as usize;
    let h = length_m / n as f64;
    for _ in 0..n {
        cur.x += h * cur.heading.cos();
        cur.y += h * cur.heading.sin();
        cur.s += h;
        cur.curvature = 0.0;
        cur.stage = stage;
        out.push(*cur);
    }
}

/// Advance and transfer of one turn of `theta` from heading 0 (m).
fn turn_extent(theta: f64, p: &PlanParams) -> (f64, f64) {
    let mut c = Sample {
        x: 0.0,
        y: 0.0,
        heading: 0.0,
        curvature: 0.0,
        s: 0.0,
        stage: 2,
    };
    let mut scratch = Vec::new();
    turn(&mut c, theta, p, 2, &mut scratch);
    (c.x, c.y.abs())
}

/// Along-axis length of the S (turn θ, straight, turn back) that shifts the path sideways by
/// `shift` (m), and the length of its straight (m).
fn s_curve_extent(theta: f64, shift: f64, p: &PlanParams) -> (f64, f64) {
    let (ax, ay) = turn_extent(theta, p);
    let line = ((shift.abs() - 2.0 * ay) / theta.sin()).max(0.0);
    (2.0 * ax + line * theta.cos(), line)
}

/// The turn angle whose two turns alone shift the path by `shift` (the S with no straight),
/// or π/2 if even square turns need a straight between them.
fn max_turn_for_shift(shift: f64, p: &PlanParams) -> f64 {
    if 2.0 * turn_extent(FRAC_PI_2, p).1 <= shift.abs() {
        return FRAC_PI_2;
    }
    let (mut lo, mut hi) = (0.0, FRAC_PI_2);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if 2.0 * turn_extent(mid, p).1 < shift.abs() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

fn check(p: &PlanParams) -> Result<(), PlanError> {
    let bad = |field: &'static str, message: String| Err(PlanError::Param { field, message });
    let positive = [
        ("turn_radius_m", p.turn_radius_m),
        ("clothoid_m", p.clothoid_m),
        ("final_leg_m", p.final_leg_m),
        ("spacing_m", p.spacing_m),
        ("final_spacing_m", p.final_spacing_m),
        ("approach_speed_mps", p.approach_speed_mps),
        ("arrival_speed_mps", p.arrival_speed_mps),
        ("slowdown_m", p.slowdown_m),
        ("overrun_m", p.overrun_m),
    ];
    for (field, v) in positive {
        if !(v.is_finite() && v > 0.0) {
            return bad(field, format!("expected a number > 0, got {v}"));
        }
    }
    // Upper bounds, checked before a point is laid: the path is integrated every DS_M, so a
    // turn radius of 1e308 m asked for more memory than any machine has.
    let lengths = [
        ("turn_radius_m", p.turn_radius_m),
        ("clothoid_m", p.clothoid_m),
        ("final_leg_m", p.final_leg_m),
        ("slowdown_m", p.slowdown_m),
        ("overrun_m", p.overrun_m),
    ];
    for (field, v) in lengths {
        if v > MAX_PLAN_LENGTH_M {
            return bad(
                field,
                format!(
                    "{} m is more than the planner's limit of {MAX_PLAN_LENGTH_M} m",
                    crate::error::number(v)
                ),
            );
        }
    }
    for (field, v) in [
        ("spacing_m", p.spacing_m),
        ("final_spacing_m", p.final_spacing_m),
    ] {
        if v < DS_M {
            return bad(
                field,
                format!(
                    "{} m is finer than the planner's step of {DS_M} m",
                    crate::error::number(v)
                ),
            );
        }
    }
    for (field, v) in [
        ("approach_speed_mps", p.approach_speed_mps),
        ("arrival_speed_mps", p.arrival_speed_mps),
    ] {
        if v > MAX_PLAN_SPEED_MPS {
            return bad(
                field,
                format!(
                    "{} m/s is more than the planner's limit of {MAX_PLAN_SPEED_MPS} m/s",
                    crate::error::number(v)
                ),
            );
        }
    }
    if p.turn_radius_m < p.vehicle_radius_m {
        return bad(
            "turn_radius_m",
            format!(
                "{} m is tighter than the vehicle's turning radius of {} m",
                p.turn_radius_m, p.vehicle_radius_m
            ),
        );
    }
    if !(p.max_slope_rad > 0.0 && p.max_slope_rad < 1.4) {
        return bad(
            "max_slope_deg",
            format!("expected 0 to 80°, got {}°", p.max_slope_rad.to_degrees()),
        );
    }
    if p.spacing_m > 20.0 || p.final_spacing_m > p.final_leg_m {
        return bad(
            "spacing_m",
            "expected at most 20 m, and the final spacing no longer than the final leg".into(),
        );
    }
    Ok(())
}

impl Plan {
    /// Path length (m), along the points.
    pub fn length_m(&self) -> f64 {
        self.points
            .windows(2)
            .map(|w| (w[1].position_m - w[0].position_m).length())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> Plan {
        plan(DVec3::new(-110.0, 20.0, -20.0), 0.0, &PlanParams::default()).unwrap()
    }

    #[test]
    fn the_reference_plan_ends_in_the_cage_on_its_axis_at_the_arrival_speed() {
        let pl = reference();
        let p0 = pl.points[0];
        assert_eq!(p0.position_m, DVec3::new(-110.0, 20.0, -20.0));
        let p2 = pl.points[pl.stage_starts[1]];
        assert!(
            (p2.position_m - DVec3::new(-10.0, 0.0, 0.0)).length() < 0.02,
            "{p2:?}"
        );
        let at_target = pl.points.iter().find(|q| q.position_m.x >= -1e-9).unwrap();
        assert!(at_target.position_m.length() < 0.02);
        assert!((at_target.tangent - DVec3::X).length() < 1e-9);
        assert_eq!(at_target.speed_mps, 0.5);
        assert_eq!(p0.speed_mps, 1.0);
    }

    #[test]
    fn curvature_and_slope_stay_within_their_limits_for_starts_across_the_area() {
        let p = PlanParams::default();
        for x in [-300.0, -200.0, -100.0] {
            for y in [-120.0, 0.0, 120.0] {
                for z in [-40.0, 0.0, 40.0] {
                    for yaw_deg in [-30.0f64, 0.0, 30.0] {
                        let start = DVec3::new(x, y, z);
                        let pl = match plan(start, yaw_deg.to_radians(), &p) {
                            Ok(pl) => pl,
                            Err(e) => panic!("{start} {yaw_deg}: {e}"),
                        };
                        for q in &pl.points {
                            assert!(
                                q.curvature_per_m.abs() <= 1.0 / p.turn_radius_m + 1e-9,
                                "{start}: curvature {}",
                                q.curvature_per_m
                            );
                            let slope = (q.tangent.z / q.tangent.truncate().length()).abs();
                            assert!(slope <= p.max_slope_rad.tan() + 1e-9, "{start}: {slope}");
                        }
                        // Curvature continuous (G2): from point to point it changes no
                        // faster than the clothoids' sharpness allows; and the heading
                        // continuous (G1): no kink between consecutive tangents.
                        let sharpness = 1.0 / (p.turn_radius_m * p.clothoid_m);
                        for w in pl.points.windows(2) {
                            let dk = (w[1].curvature_per_m - w[0].curvature_per_m).abs();
                            assert!(dk <= 1.5 * sharpness * p.spacing_m, "{start}: jump {dk}");
                            let turn = w[0].tangent.angle_between(w[1].tangent);
                            assert!(
                                turn <= 1.2 * p.spacing_m / p.turn_radius_m,
                                "{start}: kink {turn}"
                            );
                        }
                        // Consecutive points no farther apart than their stage's spacing
                        // (and the path is continuous).
                        for w in pl.points.windows(2) {
                            let d = (w[1].position_m - w[0].position_m).length();
                            assert!(d <= 1.2 * p.spacing_m, "{start}: gap {d}");
                        }
                        let last = pl.points.last().unwrap();
                        assert!((last.position_m.x - p.overrun_m).abs() < 0.02);
                    }
                }
            }
        }
    }

    #[test]
    fn stage_one_turns_to_the_platform_heading_at_constant_depth() {
        let pl = plan(
            DVec3::new(-200.0, 0.0, 5.0),
            90f64.to_radians(),
            &PlanParams::default(),
        )
        .unwrap();
        let end1 = pl.points[pl.stage_starts[0]];
        assert!(end1.tangent.y.abs() < 1e-3, "{:?}", end1.tangent);
        for q in &pl.points[..pl.stage_starts[0]] {
            assert_eq!(q.position_m.z, 5.0);
        }
        // A 90° turn to port from heading east: stage 1 bends the path north.
        assert!(pl.points[..pl.stage_starts[0]]
            .iter()
            .all(|q| q.curvature_per_m <= 0.0));
    }

    #[test]
    fn a_start_ahead_of_the_start_area_first_turns_back_into_it() {
        let p = PlanParams {
            start_area_front_m: Some(-100.0),
            ..PlanParams::default()
        };
        let pl = plan(DVec3::new(-40.0, 10.0, 0.0), 0.0, &p).unwrap();
        let back: Vec<&PlanPoint> = pl.points.iter().filter(|q| q.stage == 0).collect();
        assert!(!back.is_empty());
        // It turns about and flies back past the area's front, then on as from inside it.
        let farthest = back
            .iter()
            .map(|q| q.position_m.x)
            .fold(f64::INFINITY, f64::min);
        assert!(farthest < -100.0, "{farthest}");
        assert!(
            back.iter().any(|q| q.tangent.x < -0.99),
            "flies back along the axis"
        );
        let k = 1.0 / p.turn_radius_m + 1e-9;
        assert!(pl.points.iter().all(|q| q.curvature_per_m.abs() <= k));
        let last = pl.points.last().unwrap();
        assert!((last.position_m.x - p.overrun_m).abs() < 0.02);
        // A start inside the area has no stage 0.
        let inside = plan(DVec3::new(-150.0, 10.0, 0.0), 0.0, &p).unwrap();
        assert!(inside.points.iter().all(|q| q.stage != 0));
    }

    #[test]
    fn stage_three_is_sampled_finer_than_the_approach() {
        let pl = reference();
        let gap = |i: usize| (pl.points[i + 1].position_m - pl.points[i].position_m).length();
        assert!((gap(pl.stage_starts[1] + 3) - 0.1).abs() < 0.011);
        assert!((gap(pl.stage_starts[0] + 3) - 1.0).abs() < 0.05);
    }

    #[test]
    fn starts_that_cannot_be_planned_say_why() {
        let p = PlanParams::default();
        let e = plan(DVec3::new(-20.0, 100.0, 0.0), 0.0, &p).unwrap_err();
        assert!(matches!(e, PlanError::TooClose { .. }), "{e}");
        let e = plan(DVec3::new(-40.0, 0.0, 40.0), 0.0, &p).unwrap_err();
        assert!(matches!(e, PlanError::TooSteep { .. }), "{e}");
        let tight = PlanParams {
            turn_radius_m: 4.0,
            ..p
        };
        let e = plan(DVec3::new(-200.0, 0.0, 0.0), 0.0, &tight).unwrap_err();
        assert!(e.to_string().contains("tighter than the vehicle's"), "{e}");
    }
}
