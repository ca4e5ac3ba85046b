//! Kanayama's spatial tracking (Magrino 1991 §V.B, §VI.A, App. B), in NED.
//!
//! Each guidance tick: the image point H (closest point of the path), the forerunner A a
//! distance `s0` ahead of H, and a commanded curvature from one of two circles:
//! - case I (eq. 5-40): the circle through the vehicle, tangent to its heading, through A:
//!   `κ = 2 sin(α − ψ) / d`;
//! - case II (eqs. 5-45…5-47): the circle tangent to the heading and to the path:
//!   `κ = (1 − cos γ) / e`, multiplied by the anti-overshoot factor `s0 / s1` (eqs. 5-48,
//!   5-49, `s1 = −e sin γ / (1 − cos γ)`) only when the touch point s1 lies between H and A,
//!   as the text says (App. B's code applies the factor always; we follow the text because
//!   the issue names that rule).
//!
//! Case I is used while the case-I circle would arrive at A on the near side of the path
//! direction (`ψ1 = 2α − ψ`, eq. 5-43); case II when it would cross. App. B decides the side
//! by comparing y coordinates, which only works for paths along +x; we use the signed
//! cross-track error instead, which is the same thing for every path direction.
//!
//! The same planar law runs in the vertical plane of the path for Γ (ch. V.B.4). Both are then
//! limited in magnitude and in rate (ch. VI.A.1), and integrate the spatial posture
//! (eqs. 5-50…5-56): its heading and pitch are what the autopilots track, its curvature their
//! feedforward.
//!
//! Frames: the thesis works in a z-up frame with counter-clockwise angles and κ > 0 to the
//! left. Here every angle is NED (clockwise from north, pitch up positive) and κ > 0 turns to
//! starboard, so every formula is the mirror image of the thesis's, with the thesis's signed
//! distance "to the left" replaced by our cross-track error "to starboard".

use super::path::{PathErrors, Segment};
use super::{GuidanceLaw, GuidanceOutput, NavState};
use crate::math::wrap_pi;
use glam::DVec3;

/// Which circle a curvature came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// Eq. 5-40.
    One,
    /// Eq. 5-47 without the factor.
    Two,
    /// Eq. 5-44: 5-47 times s0/s1.
    TwoWithFactor,
}

/// The planar law in path coordinates: the vehicle is `e` to starboard of a path running
/// along +s, heading `gamma` relative to it (positive to starboard), the forerunner `s0`
/// ahead of the image point. Returns the curvature (positive to starboard) and the case.
pub fn planar_curvature(e: f64, gamma: f64, s0: f64) -> (f64, Case) {
    let gamma = wrap_pi(gamma);
    // Forerunner relative to the vehicle: s0 ahead, e back across the path.
    let alpha = (-e).atan2(s0);
    let d = (s0 * s0 + e * e).sqrt();
    let psi1 = wrap_pi(2.0 * alpha - gamma);
    let case_one = if e > 0.0 {
        psi1 <= 0.0
    } else if e < 0.0 {
        psi1 >= 0.0
    } else {
        true
    };
    if case_one {
        return (2.0 * (alpha - gamma).sin() / d, Case::One);
    }
    let one_minus_cos = 1.0 - gamma.cos();
    if one_minus_cos < 1e-12 {
        return (0.0, Case::Two);
    }
    let k47 = one_minus_cos / e;
    let s1 = -e * gamma.sin() / one_minus_cos;
    if s1 > 0.0 && s1 <= s0 {
        (k47 * s0 / s1, Case::TwoWithFactor)
    } else {
        (k47, Case::Two)
    }
}

/// Curvature limits (ch. VI.A.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limiter {
    /// Largest |κ| (1/m); the thesis's 0.1 per foot is 1/(10 ft).
    pub max_per_m: f64,
    /// Largest change of κ per second (1/(m·s)); the thesis: full range in the 1 s a fin
    /// takes to traverse, i.e. `2 max_per_m` per second.
    pub max_rate_per_m_s: f64,
}

impl Limiter {
    /// `raw` limited in magnitude, then in change from `previous` over `dt_s`.
    pub fn apply(&self, raw: f64, previous: f64, dt_s: f64) -> f64 {
        let k = raw.clamp(-self.max_per_m, self.max_per_m);
        let step = self.max_rate_per_m_s * dt_s;
        k.clamp(previous - step, previous + step)
    }
}

/// Spatial tracking as a guidance law.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialTracking {
    /// Forerunner distance s0 (m).
    pub s0_m: f64,
    /// Horizontal limiter, or none (the point-mass runs of ch. V).
    pub horizontal_limit: Option<Limiter>,
    /// Vertical limiter, or none.
    pub vertical_limit: Option<Limiter>,
    /// Speed used to integrate the spatial posture when the vehicle is slower (m/s).
    pub min_speed_mps: f64,
    kappa: f64,
    gamma: f64,
    posture: Option<(f64, f64)>,
}

impl SpatialTracking {
    /// A law at rest.
    pub fn new(
        s0_m: f64,
        horizontal_limit: Option<Limiter>,
        vertical_limit: Option<Limiter>,
    ) -> SpatialTracking {
        SpatialTracking {
            s0_m,
            horizontal_limit,
            vertical_limit,
            min_speed_mps: 0.05,
            kappa: 0.0,
            gamma: 0.0,
            posture: None,
        }
    }

    /// The last limited curvatures (κ horizontal, Γ vertical; 1/m, positive to starboard and
    /// nose down).
    pub fn curvatures(&self) -> (f64, f64) {
        (self.kappa, self.gamma)
    }

    /// One update from the vehicle's errors on the active segment, its heading `psi` and
    /// pitch `theta`, moving at `speed` for `dt_s`. Returns the new spatial-posture heading
    /// and pitch and the forerunner.
    pub fn step(
        &mut self,
        e: &PathErrors,
        psi: f64,
        theta: f64,
        speed: f64,
        dt_s: f64,
    ) -> (f64, f64, DVec3) {
        let (psi_s, theta_s) = self.posture.unwrap_or((psi, theta));
        // Horizontal: the planar law with our posture heading.
        // On a curved segment the path's own curvature is added (an extension: the thesis
        // flew straight rays only).
        let (planar, _) = planar_curvature(e.cross_m, psi_s - e.course_rad, self.s0_m);
        let raw_k = planar + e.curvature_per_m;
        self.kappa = match self.horizontal_limit {
            Some(l) => l.apply(raw_k, self.kappa, dt_s),
            None => raw_k,
        };
        // Vertical: the same law in the path's vertical plane, with "starboard" read as down
        // and the heading as minus the pitch.
        let (raw_g, _) = planar_curvature(e.vertical_m, -(theta_s - e.climb_rad), self.s0_m);
        self.gamma = match self.vertical_limit {
            Some(l) => l.apply(raw_g, self.gamma, dt_s),
            None => raw_g,
        };
        // Spatial posture update (eqs. 5-53, 5-54, 5-56).
        let ds = speed.max(self.min_speed_mps) * dt_s;
        let psi_new = wrap_pi(psi_s + ds * self.kappa);
        let theta_new = (theta_s - ds * self.gamma).clamp(-1.4, 1.4);
        self.posture = Some((psi_new, theta_new));
        let a = e.closest_ned_m
            + DVec3::new(
                e.course_rad.cos() * e.climb_rad.cos(),
                e.course_rad.sin() * e.climb_rad.cos(),
                -e.climb_rad.sin(),
            ) * self.s0_m;
        (psi_new, theta_new, a)
    }
}

impl GuidanceLaw for SpatialTracking {
    fn name(&self) -> &'static str {
        "spatial-tracking"
    }

    fn update(
        &mut self,
        nav: &NavState,
        e: &PathErrors,
        _segment: &Segment,
        dt_s: f64,
    ) -> GuidanceOutput {
        let (_, theta, psi) = nav.euler_rad;
        let speed = nav.velocity_rel_body_mps.length();
        let (psi_s, theta_s, a) = self.step(e, psi, theta, speed, dt_s);
        GuidanceOutput {
            heading_rad: Some(psi_s),
            pitch_rad: Some(theta_s),
            depth_m: None,
            curvature_per_m: Some(self.kappa),
            speed_mps: None,
            errors: *e,
            los_point_ned_m: None,
            forerunner_ned_m: Some(a),
        }
    }
}

/// A point mass flown by spatial tracking along a straight path through `q0` with course
/// `course_rad` (the thesis's ch. V runs): the posture moves `speed · dt` per tick along its
/// heading and turns by the limited curvature. Returns (x, y, ψ, κ) at every tick.
pub fn point_mass_run(
    law: &mut SpatialTracking,
    start: (f64, f64, f64),
    q0: (f64, f64),
    course_rad: f64,
    speed_mps: f64,
    dt_s: f64,
    ticks: usize,
) -> Vec<(f64, f64, f64, f64)> {
    let seg = Segment::Line {
        from: DVec3::new(q0.0, q0.1, 0.0),
        to: DVec3::new(
            q0.0 + 1e6 * course_rad.cos(),
            q0.1 + 1e6 * course_rad.sin(),
            0.0,
        ),
    };
    let (mut x, mut y, mut psi) = start;
    let mut out = Vec::with_capacity(ticks);
    for _ in 0..ticks {
        let e = seg.errors(DVec3::new(x, y, 0.0));
        law.posture = Some((psi, 0.0));
        let (_, _, _) = law.step(&e, psi, 0.0, speed_mps, dt_s);
        let k = law.kappa;
        // Eqs. 5-50, 5-51, 5-54 with the midpoint heading.
        let ds = speed_mps * dt_s;
        let mid = psi + 0.5 * ds * k;
        x += ds * mid.cos();
        y += ds * mid.sin();
        psi = wrap_pi(psi + ds * k);
        out.push((x, y, psi, k));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_the_path_and_aligned_there_is_no_curvature() {
        assert_eq!(planar_curvature(0.0, 0.0, 4.0), (0.0, Case::One));
    }

    #[test]
    fn case_one_turns_towards_the_path() {
        // 1 m to starboard, heading along the path: turn to port.
        let (k, case) = planar_curvature(1.0, 0.0, 4.0);
        assert_eq!(case, Case::One);
        assert!((k + 2.0 / 17.0).abs() < 1e-12, "κ = −2/(s0²+e²) = {k}");
    }

    #[test]
    fn steep_approach_switches_to_case_two_and_flattens_out() {
        // 1 m to starboard heading straight at the path (γ = −90°): the tangent circle.
        let (k, case) = planar_curvature(1.0, -std::f64::consts::FRAC_PI_2, 4.0);
        assert_eq!(case, Case::TwoWithFactor);
        // κ47 = 1/e = 1, s1 = 1 m, factor s0/s1 = 4: turn to starboard.
        assert!((k - 4.0).abs() < 1e-12, "{k}");
    }

    #[test]
    fn mirror_images_give_opposite_curvatures() {
        for (e, g) in [(0.7, 0.3), (2.0, -1.2), (0.5, -0.1), (3.0, -2.5)] {
            let (a, ca) = planar_curvature(e, g, 3.0);
            let (b, cb) = planar_curvature(-e, -g, 3.0);
            assert!((a + b).abs() < 1e-12 && ca == cb, "{e} {g}: {a} {b}");
        }
    }

    #[test]
    fn limiter_bounds_magnitude_and_rate() {
        let l = Limiter {
            max_per_m: 0.3,
            max_rate_per_m_s: 0.6,
        };
        assert_eq!(l.apply(5.0, 0.0, 0.1), 0.06);
        assert_eq!(l.apply(5.0, 0.29, 0.1), 0.3);
        assert_eq!(l.apply(-5.0, 0.0, 0.1), -0.06);
    }
}
