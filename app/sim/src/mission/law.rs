//! The guidance law a `[mission]` table asks for: the LOS family with its lookahead and
//! vertical steering, Kanayama's spatial tracking with its limiters, or cross-track guidance.

use super::{LawName, MissionKind, MissionSpec, VerticalName, PATTERN_LOOKAHEAD_M};
use crate::error::{Fields, InputError};
use crate::guidance::cross_track::{CrossTrack, CrossTrackGains};
use crate::guidance::los::{HorizontalLaw, LineOfSight, Lookahead, Vertical};
use crate::guidance::spatial::{Limiter, SpatialTracking};
use crate::guidance::GuidanceLaw;

/// The LOS family: the laws that steer by a lookahead point.
const LOS_FAMILY: &[LawName] = &[
    LawName::Los,
    LawName::Ilos,
    LawName::IlosBorhaug,
    LawName::CourseLos,
];

impl LawName {
    /// The name as the file writes it (`law = "ilos-borhaug"`).
    pub fn file_name(self) -> &'static str {
        match self {
            LawName::Los => "los",
            LawName::Ilos => "ilos",
            LawName::IlosBorhaug => "ilos-borhaug",
            LawName::CourseLos => "course-los",
            LawName::SpatialTracking => "spatial-tracking",
            LawName::CrossTrack => "cross-track",
        }
    }
}

/// `"los", "ilos" or "course-los"`.
fn law_list(laws: &[LawName]) -> String {
    let names: Vec<String> = laws
        .iter()
        .map(|l| format!("\"{}\"", l.file_name()))
        .collect();
    match names.as_slice() {
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
        [] => String::new(),
    }
}

impl MissionSpec {
    /// The law-specific fields of `[mission]`: name, whether the table gives it, and the laws
    /// that use it.
    fn law_fields(&self) -> [(&'static str, bool, &'static [LawName]); 17] {
        const SPATIAL: &[LawName] = &[LawName::SpatialTracking];
        const CROSS: &[LawName] = &[LawName::CrossTrack];
        [
            ("lookahead_m", self.lookahead_m.is_some(), LOS_FAMILY),
            (
                "lookahead_min_m",
                self.lookahead_min_m.is_some(),
                LOS_FAMILY,
            ),
            (
                "lookahead_max_m",
                self.lookahead_max_m.is_some(),
                LOS_FAMILY,
            ),
            (
                "lookahead_gamma_per_m2",
                self.lookahead_gamma_per_m2.is_some(),
                LOS_FAMILY,
            ),
            ("vertical", self.vertical.is_some(), LOS_FAMILY),
            (
                "vertical_lookahead_m",
                self.vertical_lookahead_m.is_some(),
                LOS_FAMILY,
            ),
            (
                "aoa_compensation",
                self.aoa_compensation.is_some(),
                LOS_FAMILY,
            ),
            (
                "sideslip_compensation",
                self.sideslip_compensation.is_some(),
                &[LawName::Los],
            ),
            ("ilos_ki", self.ilos_ki.is_some(), &[LawName::Ilos]),
            ("ilos_limit", self.ilos_limit.is_some(), &[LawName::Ilos]),
            (
                "borhaug_kappa",
                self.borhaug_kappa.is_some(),
                &[LawName::IlosBorhaug],
            ),
            ("s0_m", self.s0_m.is_some(), SPATIAL),
            (
                "curvature_limit_per_m",
                self.curvature_limit_per_m.is_some(),
                SPATIAL,
            ),
            (
                "curvature_rate_limit_per_m_s",
                self.curvature_rate_limit_per_m_s.is_some(),
                SPATIAL,
            ),
            ("limiters", self.limiters.is_some(), SPATIAL),
            ("cross_track_gains", self.cross_track_gains.is_some(), CROSS),
            (
                "cross_track_min_speed_mps",
                self.cross_track_min_speed_mps.is_some(),
                CROSS,
            ),
        ]
    }

    /// Every law-specific field the table gives is one its law uses: an error names the
    /// first that is not, and the laws that use it. Within the LOS family, the vertical LOS
    /// fields need `vertical = "los"` and the lookahead's γ the time-varying lookahead.
    fn check_law_fields(&self, f: &Fields) -> Result<(), InputError> {
        for (name, given, laws) in self.law_fields() {
            if given && !laws.contains(&self.law) {
                return Err(f.invalid(
                    name,
                    format!(
                        "is used by law {} only; law \"{}\" does not use it (remove it or change law)",
                        law_list(laws),
                        self.law.file_name()
                    ),
                ));
            }
        }
        if self.vertical != Some(VerticalName::Los) {
            for (name, given) in [
                ("vertical_lookahead_m", self.vertical_lookahead_m.is_some()),
                ("aoa_compensation", self.aoa_compensation.is_some()),
            ] {
                if given {
                    return Err(f.invalid(
                        name,
                        "is used by vertical LOS only; give vertical = \"los\" or remove it",
                    ));
                }
            }
        }
        if self.lookahead_gamma_per_m2.is_some()
            && self.lookahead_min_m.is_none()
            && self.lookahead_max_m.is_none()
        {
            return Err(f.invalid(
                "lookahead_gamma_per_m2",
                "is used by the time-varying lookahead only; give lookahead_min_m and \
                 lookahead_max_m with it",
            ));
        }
        Ok(())
    }

    /// The guidance law; a law-specific field given to a law that does not use it is an
    /// error ([`MissionSpec::check_law_fields`]).
    pub(super) fn law(
        &self,
        f: &Fields,
        full_rudder_curvature_per_m: f64,
    ) -> Result<Box<dyn GuidanceLaw>, InputError> {
        self.check_law_fields(f)?;
        let lookahead = self.lookahead(f)?;
        let spatial = self.spatial(f, full_rudder_curvature_per_m)?;
        let cross_track = self.cross_track(f)?;
        let horizontal = self.horizontal(f)?;
        let vertical = self.vertical(f)?;
        Ok(match (spatial, cross_track) {
            (Some(st), _) => Box::new(st),
            (None, Some(ct)) => Box::new(ct),
            (None, None) => Box::new(LineOfSight::new(horizontal, lookahead, vertical)),
        })
    }

    /// The LOS lookahead: constant or time-varying; the pool patterns and Kanayama's laws
    /// (which have none) get a pool-sized constant.
    fn lookahead(&self, f: &Fields) -> Result<Lookahead, InputError> {
        match (self.lookahead_m, self.lookahead_min_m, self.lookahead_max_m) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => Err(f.invalid(
                "lookahead_m",
                "give either lookahead_m or lookahead_min_m/lookahead_max_m, not both",
            )),
            (None, Some(_), _) | (None, _, Some(_)) => {
                let needed = |name: &str, v: Option<f64>| {
                    v.ok_or_else(|| {
                        f.invalid(
                            name,
                            "the time-varying lookahead needs lookahead_min_m, lookahead_max_m \
                             and lookahead_gamma_per_m2, each > 0",
                        )
                    })
                    .and_then(|v| distance(f, name, Some(v)))
                };
                let min = needed("lookahead_min_m", self.lookahead_min_m)?;
                let max = needed("lookahead_max_m", self.lookahead_max_m)?;
                if max < min {
                    return Err(f.invalid(
                        "lookahead_max_m",
                        format!("{max} is below lookahead_min_m = {min}"),
                    ));
                }
                let gamma = needed("lookahead_gamma_per_m2", self.lookahead_gamma_per_m2)?;
                Ok(Lookahead::Varying {
                    min_m: min,
                    max_m: max,
                    gamma_per_m2: gamma,
                })
            }
            (None, None, None)
                if self.kind != MissionKind::Waypoints
                    || matches!(self.law, LawName::SpatialTracking | LawName::CrossTrack) =>
            {
                Ok(Lookahead::Constant(
                    PATTERN_LOOKAHEAD_M * self.pattern_scale.unwrap_or(1.0),
                ))
            }
            (l, None, None) => {
                let given = distance(f, "lookahead_m", l).map_err(|_| {
                    f.invalid(
                        "lookahead_m",
                        format!(
                            "expected a lookahead > 0 (m), got {}",
                            l.map_or("nothing".to_string(), |x| x.to_string())
                        ),
                    )
                })?;
                Ok(Lookahead::Constant(given))
            }
        }
    }

    /// Spatial tracking with its limiters, for `law = "spatial-tracking"`.
    fn spatial(
        &self,
        f: &Fields,
        full_rudder_curvature_per_m: f64,
    ) -> Result<Option<SpatialTracking>, InputError> {
        if self.law != LawName::SpatialTracking {
            return Ok(None);
        }
        let s0 = self.s0_m.ok_or_else(|| {
            f.invalid(
                "s0_m",
                "spatial-tracking needs the forerunner distance s0_m > 0",
            )
        })?;
        let s0 = distance(f, "s0_m", Some(s0))?;
        let limiter = if self.limiters.unwrap_or(true) {
            let max = f.positive_or(
                "curvature_limit_per_m",
                self.curvature_limit_per_m,
                full_rudder_curvature_per_m,
            )?;
            let rate = f.positive_or(
                "curvature_rate_limit_per_m_s",
                self.curvature_rate_limit_per_m_s,
                2.0 * max,
            )?;
            Some(Limiter {
                max_per_m: max,
                max_rate_per_m_s: rate,
            })
        } else {
            None
        };
        Ok(Some(SpatialTracking::new(s0, limiter, limiter)))
    }

    /// Cross-track guidance, for `law = "cross-track"`.
    fn cross_track(&self, f: &Fields) -> Result<Option<CrossTrack>, InputError> {
        if self.law != LawName::CrossTrack {
            return Ok(None);
        }
        let gains = match self.cross_track_gains {
            None => CrossTrackGains::default(),
            Some([kx, k2, k3]) => {
                for (n, v) in [("Kx", kx), ("K2", k2), ("K3", k3)] {
                    if !v.is_finite() || v <= 0.0 {
                        return Err(
                            f.invalid("cross_track_gains", format!("{n} must be > 0, got {v}"))
                        );
                    }
                }
                CrossTrackGains { kx, k2, k3 }
            }
        };
        let mut ct = CrossTrack::new(gains, self.speed_mps);
        if let Some(v) = self.cross_track_min_speed_mps {
            ct.min_speed_mps = f.non_negative("cross_track_min_speed_mps", v)?;
        }
        Ok(Some(ct))
    }

    /// The horizontal LOS law of the LOS family (plain for Kanayama's laws, which do not use it).
    fn horizontal(&self, f: &Fields) -> Result<HorizontalLaw, InputError> {
        Ok(match self.law {
            LawName::SpatialTracking | LawName::CrossTrack => HorizontalLaw::Plain {
                sideslip_compensation: false,
            },
            LawName::Los => HorizontalLaw::Plain {
                sideslip_compensation: self.sideslip_compensation.unwrap_or(true),
            },
            LawName::Ilos => HorizontalLaw::Integral {
                ki: f.positive_or("ilos_ki", self.ilos_ki, 0.02)?,
                limit: f.positive_or("ilos_limit", self.ilos_limit, 0.6)?,
            },
            LawName::IlosBorhaug => HorizontalLaw::Borhaug {
                kappa: f.positive_or("borhaug_kappa", self.borhaug_kappa, 0.3)?,
            },
            LawName::CourseLos => HorizontalLaw::Course,
        })
    }

    /// Vertical steering of the LOS family: a depth autopilot or vertical LOS.
    fn vertical(&self, f: &Fields) -> Result<Vertical, InputError> {
        Ok(match self.vertical.unwrap_or_default() {
            VerticalName::Depth => Vertical::Depth,
            VerticalName::Los => Vertical::Los {
                lookahead_m: f
                    .positive_or("vertical_lookahead_m", self.vertical_lookahead_m, 0.0)
                    .map_err(|_| {
                        f.invalid(
                            "vertical_lookahead_m",
                            "vertical = \"los\" needs vertical_lookahead_m > 0",
                        )
                    })?,
                aoa_compensation: self.aoa_compensation.unwrap_or(true),
            },
        })
    }
}

/// A guidance distance (lookahead, forerunner): from a millimetre to 100 km (a denormal
/// lookahead of 5e-324 m turned the law's gains into NaN); absent is 0, refused.
fn distance(f: &Fields, field: &str, v: Option<f64>) -> Result<f64, InputError> {
    f.in_range(field, v.unwrap_or(0.0), 1e-3, 1e5, "m")
}
