//! `[mission.path]`: how a waypoint mission's waypoints are joined (Lekkas & Fossen §3).

use crate::error::{Fields, InputError};
use crate::guidance::generate::Method;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Path generators by name (Lekkas & Fossen §3).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum PathMethodName {
    /// Straight legs.
    Straight,
    /// Dubins: lines and arcs of `radius_m` (default: the vehicle's turning radius).
    Dubins,
    /// Straight legs with Euler-spiral corners peaking at `max_curvature_per_m` (default: the
    /// vehicle's full-rudder curvature).
    Clothoid,
    /// Cubic Hermite, Catmull-Rom tangents.
    Chsi,
    /// Monotone cubic Hermite (Fritsch–Carlson).
    MonotoneChsi,
    /// Natural cubic spline.
    NaturalSpline,
    /// B-spline of `degree` (default 3).
    BSpline,
}

/// How the waypoints are joined: `[mission.path]`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Generator.
    pub method: PathMethodName,
    /// Dubins turning radius (m).
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Clothoid peak curvature (1/m).
    #[serde(default)]
    pub max_curvature_per_m: Option<f64>,
    /// B-spline degree.
    #[serde(default)]
    pub degree: Option<usize>,
    /// Sample spacing (m); the path is flown as the polyline through the samples.
    #[serde(default = "default_spacing")]
    pub spacing_m: f64,
}

fn default_spacing() -> f64 {
    0.25
}

impl PathSpec {
    /// A `[mission.path]` table giving only `method`: every other field its default, as the
    /// file would read.
    pub fn new(method: PathMethodName) -> PathSpec {
        PathSpec {
            method,
            radius_m: None,
            max_curvature_per_m: None,
            degree: None,
            spacing_m: default_spacing(),
        }
    }

    /// The generator, with the vehicle's turning curvature as the default limit.
    pub fn method(
        &self,
        path: &Path,
        full_rudder_curvature_per_m: f64,
    ) -> Result<Method, InputError> {
        let f = Fields::new(path).table("mission.path");
        let m = match self.method {
            PathMethodName::Dubins => {
                let r = self.radius_m.unwrap_or(1.0 / full_rudder_curvature_per_m);
                Method::Dubins {
                    radius_m: f.positive("radius_m", r)?,
                }
            }
            PathMethodName::Clothoid => {
                let k = self
                    .max_curvature_per_m
                    .unwrap_or(full_rudder_curvature_per_m);
                Method::Clothoid {
                    max_curvature_per_m: f.positive("max_curvature_per_m", k)?,
                }
            }
            PathMethodName::BSpline => {
                let d = self.degree.unwrap_or(3);
                if d == 0 {
                    return Err(f.invalid("degree", "expected a degree of at least 1"));
                }
                Method::BSpline { degree: d }
            }
            PathMethodName::Straight => Method::Straight,
            PathMethodName::Chsi => Method::Chsi,
            PathMethodName::MonotoneChsi => Method::MonotoneChsi,
            PathMethodName::NaturalSpline => Method::NaturalSpline,
        };
        self.check_parameters(&f)?;
        f.positive("spacing_m", self.spacing_m)?;
        Ok(m)
    }

    /// Rejects a parameter given for a method that has no use for it.
    fn check_parameters(&self, f: &Fields) -> Result<(), InputError> {
        let method = self.method;
        for (field, given, owner, others) in [
            (
                "radius_m",
                self.radius_m.is_some(),
                PathMethodName::Dubins,
                "other than dubins",
            ),
            (
                "max_curvature_per_m",
                self.max_curvature_per_m.is_some(),
                PathMethodName::Clothoid,
                "other than clothoid",
            ),
            (
                "degree",
                self.degree.is_some(),
                PathMethodName::BSpline,
                "other than b-spline",
            ),
        ] {
            if given && method != owner {
                return Err(f.invalid(field, format!("is not a parameter of method {others}")));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_is_the_table_that_gives_only_the_method() {
        for (m, name) in [
            (PathMethodName::Straight, "straight"),
            (PathMethodName::Dubins, "dubins"),
            (PathMethodName::Clothoid, "clothoid"),
            (PathMethodName::Chsi, "chsi"),
            (PathMethodName::MonotoneChsi, "monotone-chsi"),
            (PathMethodName::NaturalSpline, "natural-spline"),
            (PathMethodName::BSpline, "b-spline"),
        ] {
            let parsed: PathSpec = toml::from_str(&format!("method = \"{name}\"\n"))
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(PathSpec::new(m), parsed, "{name}");
        }
    }
}
