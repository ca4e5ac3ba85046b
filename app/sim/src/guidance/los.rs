//! Line-of-sight guidance (Lekkas & Fossen, *Line-of-Sight Guidance for Path Following of Marine
//! Vehicles*, §4–5): horizontal LOS with sideslip compensation (eqs. 27, 29), vertical LOS with
//! angle-of-attack compensation (eq. 51), both together on 3-D straight paths (eqs. 65, 73),
//! time-varying lookahead, integral LOS (conventional with anti-windup, eqs. 78–80; Børhaug et
//! al., eqs. 81–82) and course-control LOS (eq. 84).
//!
//! Signs: cross-track error `e` is positive to starboard of the path, so the law turns to port
//! (`χ_d = χ_p − atan(e/Δ)`); vertical error `h` is positive below the path, so the law pitches
//! up (`θ_d = θ_p + atan(h/Δ_v) + α`).

use super::path::{PathErrors, Segment};
use super::{GuidanceLaw, GuidanceOutput, NavState};
use crate::math::wrap_pi;

/// How far ahead the line of sight looks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lookahead {
    /// A constant Δ (m).
    Constant(f64),
    /// `Δ(e) = (Δmax − Δmin) exp(−γ e²) + Δmin`: short when far from the path (steer hard),
    /// long near it (no overshoot).
    Varying {
        /// Δmin (m).
        min_m: f64,
        /// Δmax (m).
        max_m: f64,
        /// γ (1/m²).
        gamma_per_m2: f64,
    },
}

impl Lookahead {
    /// Δ for cross-track error `e_m`.
    pub fn at(&self, e_m: f64) -> f64 {
        match *self {
            Lookahead::Constant(d) => d,
            Lookahead::Varying {
                min_m,
                max_m,
                gamma_per_m2,
            } => (max_m - min_m) * (-gamma_per_m2 * e_m * e_m).exp() + min_m,
        }
    }
}

/// How the vertical plane is steered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Vertical {
    /// Hand the path's depth at the image point to the depth autopilot.
    Depth,
    /// Vertical LOS (eq. 51) with this lookahead, pitch commanded directly.
    Los {
        /// Δ_v (m).
        lookahead_m: f64,
        /// Add the angle of attack α.
        aoa_compensation: bool,
    },
}

/// Which heading law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HorizontalLaw {
    /// Plain LOS, eq. 27 (no compensation) or 29 (sideslip).
    Plain {
        /// Subtract the hydrodynamic sideslip β (eq. 29).
        sideslip_compensation: bool,
    },
    /// Conventional integral LOS (eqs. 78–80): `ψ_d = χ_p − atan(Kp e + Ki ∫e)`, with the
    /// integral clamped (anti-windup) so that `Ki |∫e| ≤ limit`.
    Integral {
        /// Ki (1/(m·s)); Kp is 1/Δ.
        ki: f64,
        /// Anti-windup bound on `Ki ∫e` (dimensionless, the argument of atan).
        limit: f64,
    },
    /// Børhaug et al. (eqs. 81–82): `ψ_d = χ_p − atan((e + κ e_int)/Δ)`,
    /// `ė_int = Δ e / ((e + κ e_int)² + Δ²)`.
    Borhaug {
        /// κ > 0.
        kappa: f64,
    },
    /// Course control (eq. 84): `χ_d = χ_p − atan(e/Δ)` tracked by the heading autopilot as
    /// `ψ_d = ψ + (χ_d − χ)`, so the current's crab angle is compensated.
    Course,
}

/// The LOS family behind one type.
#[derive(Debug, Clone, PartialEq)]
pub struct LineOfSight {
    /// Heading law.
    pub horizontal: HorizontalLaw,
    /// Lookahead.
    pub lookahead: Lookahead,
    /// Vertical plane.
    pub vertical: Vertical,
    integral: f64,
}

impl LineOfSight {
    /// A law.
    pub fn new(horizontal: HorizontalLaw, lookahead: Lookahead, vertical: Vertical) -> LineOfSight {
        LineOfSight {
            horizontal,
            lookahead,
            vertical,
            integral: 0.0,
        }
    }

    /// The integrator state (m for Børhaug, m·s for conventional).
    pub fn integral(&self) -> f64 {
        self.integral
    }
}

impl GuidanceLaw for LineOfSight {
    fn name(&self) -> &'static str {
        match self.horizontal {
            HorizontalLaw::Plain { .. } => "los",
            HorizontalLaw::Integral { .. } => "ilos",
            HorizontalLaw::Borhaug { .. } => "ilos-borhaug",
            HorizontalLaw::Course => "course-los",
        }
    }

    fn update(
        &mut self,
        nav: &NavState,
        e: &PathErrors,
        _segment: &Segment,
        dt_s: f64,
    ) -> GuidanceOutput {
        let y = e.cross_m;
        let delta = self.lookahead.at(y);
        let (_, _, yaw) = nav.euler_rad;
        let heading = match self.horizontal {
            HorizontalLaw::Plain {
                sideslip_compensation,
            } => {
                let beta = if sideslip_compensation {
                    nav.sideslip_rad()
                } else {
                    0.0
                };
                e.course_rad - (y / delta).atan() - beta
            }
            HorizontalLaw::Integral { ki, limit } => {
                self.integral += y * dt_s;
                if ki > 0.0 {
                    self.integral = self.integral.clamp(-limit / ki, limit / ki);
                }
                e.course_rad - (y / delta + ki * self.integral).atan()
            }
            HorizontalLaw::Borhaug { kappa } => {
                let s = y + kappa * self.integral;
                self.integral += dt_s * delta * y / (s * s + delta * delta);
                e.course_rad - ((y + kappa * self.integral) / delta).atan()
            }
            HorizontalLaw::Course => {
                let chi_d = e.course_rad - (y / delta).atan();
                let speed =
                    (nav.velocity_ned_mps.x.powi(2) + nav.velocity_ned_mps.y.powi(2)).sqrt();
                // Without way over ground there is no course; steer the heading.
                if speed > 0.05 {
                    yaw + wrap_pi(chi_d - nav.course_rad())
                } else {
                    chi_d
                }
            }
        };
        let (pitch, depth) = match self.vertical {
            Vertical::Depth => (None, Some(e.closest_ned_m.z)),
            Vertical::Los {
                lookahead_m,
                aoa_compensation,
            } => {
                let alpha = if aoa_compensation {
                    nav.angle_of_attack_rad()
                } else {
                    0.0
                };
                (
                    Some(e.climb_rad + (e.vertical_m / lookahead_m).atan() + alpha),
                    None,
                )
            }
        };
        let along = e.course_rad;
        let los_point = e.closest_ned_m
            + glam::DVec3::new(along.cos(), along.sin(), -e.climb_rad.tan()) * delta;
        GuidanceOutput {
            heading_rad: Some(wrap_pi(heading)),
            pitch_rad: pitch,
            depth_m: depth,
            curvature_per_m: None,
            speed_mps: None,
            errors: *e,
            los_point_ned_m: Some(los_point),
            forerunner_ned_m: None,
        }
    }

    fn on_segment_change(&mut self) {
        self.integral = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::super::path::Segment;
    use super::*;
    use glam::DVec3;

    fn nav_at(p: DVec3) -> NavState {
        NavState {
            position_ned_m: p,
            velocity_ned_mps: DVec3::new(1.0, 0.0, 0.0),
            euler_rad: (0.0, 0.0, 0.0),
            velocity_rel_body_mps: DVec3::new(1.0, 0.0, 0.0),
        }
    }

    #[test]
    fn plain_los_points_at_the_lookahead_point() {
        let seg = Segment::Line {
            from: DVec3::ZERO,
            to: DVec3::new(100.0, 0.0, 0.0),
        };
        let p = DVec3::new(10.0, 5.0, 0.0); // 5 m to starboard of a northbound path
        let mut law = LineOfSight::new(
            HorizontalLaw::Plain {
                sideslip_compensation: false,
            },
            Lookahead::Constant(5.0),
            Vertical::Depth,
        );
        let out = law.update(&nav_at(p), &seg.errors(p), &seg, 0.1);
        let heading = out.heading_rad.unwrap();
        assert!(
            (heading + std::f64::consts::FRAC_PI_4).abs() < 1e-12,
            "{heading}"
        );
        let los = out.los_point_ned_m.unwrap();
        assert!((los - DVec3::new(15.0, 0.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn varying_lookahead_shrinks_far_from_the_path() {
        let l = Lookahead::Varying {
            min_m: 2.0,
            max_m: 10.0,
            gamma_per_m2: 0.1,
        };
        assert_eq!(l.at(0.0), 10.0);
        assert!(l.at(10.0) < 2.01);
    }

    #[test]
    fn vertical_los_climbs_when_below_the_path() {
        let seg = Segment::Line {
            from: DVec3::new(0.0, 0.0, 5.0),
            to: DVec3::new(100.0, 0.0, 5.0),
        };
        let p = DVec3::new(10.0, 0.0, 8.0);
        let mut law = LineOfSight::new(
            HorizontalLaw::Plain {
                sideslip_compensation: false,
            },
            Lookahead::Constant(5.0),
            Vertical::Los {
                lookahead_m: 3.0,
                aoa_compensation: false,
            },
        );
        let out = law.update(&nav_at(p), &seg.errors(p), &seg, 0.1);
        assert!((out.pitch_rad.unwrap() - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    }

    #[test]
    fn integral_laws_accumulate_a_steady_error_and_reset_on_a_new_segment() {
        let seg = Segment::Line {
            from: DVec3::ZERO,
            to: DVec3::new(100.0, 0.0, 0.0),
        };
        let p = DVec3::new(10.0, 1.0, 0.0);
        for h in [
            HorizontalLaw::Integral {
                ki: 0.05,
                limit: 0.5,
            },
            HorizontalLaw::Borhaug { kappa: 1.0 },
        ] {
            let mut law = LineOfSight::new(h, Lookahead::Constant(5.0), Vertical::Depth);
            let first = law
                .update(&nav_at(p), &seg.errors(p), &seg, 0.1)
                .heading_rad
                .unwrap();
            let mut later = first;
            for _ in 0..100 {
                later = law
                    .update(&nav_at(p), &seg.errors(p), &seg, 0.1)
                    .heading_rad
                    .unwrap();
            }
            assert!(
                later < first,
                "{h:?}: the integral steers harder to port: {first} -> {later}"
            );
            law.on_segment_change();
            assert_eq!(law.integral(), 0.0);
        }
        // Anti-windup: Ki ∫e stays within the limit.
        let mut law = LineOfSight::new(
            HorizontalLaw::Integral {
                ki: 0.05,
                limit: 0.5,
            },
            Lookahead::Constant(5.0),
            Vertical::Depth,
        );
        for _ in 0..100_000 {
            law.update(&nav_at(p), &seg.errors(p), &seg, 0.1);
        }
        assert!((0.05 * law.integral() - 0.5).abs() < 1e-12);
    }
}
