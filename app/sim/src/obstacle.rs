//! User obstacles placed from a scenario (`[[obstacles]]`): boxes, vertical cylinders and
//! spheres, in the world frame (NED). Plain data here; the world crate makes colliders of them
//! and the renderer draws them.
//!
//! ```toml
//! [[obstacles]]
//! shape = "cylinder"          # a pillar from the floor to the surface
//! centre_ned_m = [4.0, 18.0, 1.2]
//! radius_m = 0.4
//! height_m = 2.4
//! ```

use crate::error::{Fields, InputError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One obstacle.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "shape", rename_all = "lowercase", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A box, turned about the vertical by `yaw_deg`.
    Box {
        /// Centre (m, NED).
        centre_ned_m: [f64; 3],
        /// Edge lengths along its own x (north at yaw 0), y and z (m).
        size_m: [f64; 3],
        /// Turn about the vertical, from north (deg).
        #[serde(default)]
        yaw_deg: f64,
    },
    /// A cylinder with a vertical axis.
    Cylinder {
        /// Centre (m, NED).
        centre_ned_m: [f64; 3],
        /// Radius (m).
        radius_m: f64,
        /// Height (m).
        height_m: f64,
    },
    /// A sphere.
    Sphere {
        /// Centre (m, NED).
        centre_ned_m: [f64; 3],
        /// Radius (m).
        radius_m: f64,
    },
}

/// The smallest obstacle dimension (m).
pub const MIN_SIZE_M: f64 = 1e-3;

/// The largest obstacle dimension (m).
pub const MAX_SIZE_M: f64 = 1e4;

impl ObstacleSpec {
    /// Centre (m, NED).
    pub fn centre_ned_m(&self) -> [f64; 3] {
        match self {
            ObstacleSpec::Box { centre_ned_m, .. }
            | ObstacleSpec::Cylinder { centre_ned_m, .. }
            | ObstacleSpec::Sphere { centre_ned_m, .. } => *centre_ned_m,
        }
    }

    /// Checks the values (centre within 1000 km of the origin, sizes from [`MIN_SIZE_M`] to
    /// [`MAX_SIZE_M`]); errors name `obstacles[index].<field>` of `path`.
    pub fn validate(&self, path: &Path, index: usize) -> Result<(), InputError> {
        let f = Fields::new(path).table(format!("obstacles[{index}]"));
        let far = crate::limits::MAX_START_M;
        for (i, c) in self.centre_ned_m().iter().enumerate() {
            f.in_range(&format!("centre_ned_m[{i}]"), *c, -far, far, "m")?;
        }
        // Sizes from a millimetre to 10 km: beyond them the contact geometry degenerates.
        let size = |name: &str, v: f64| f.in_range(name, v, MIN_SIZE_M, MAX_SIZE_M, "m");
        match self {
            ObstacleSpec::Box {
                size_m, yaw_deg, ..
            } => {
                for (i, s) in size_m.iter().enumerate() {
                    size(&format!("size_m[{i}]"), *s)?;
                }
                f.finite("yaw_deg", *yaw_deg)?;
            }
            ObstacleSpec::Cylinder {
                radius_m, height_m, ..
            } => {
                size("radius_m", *radius_m)?;
                size("height_m", *height_m)?;
            }
            ObstacleSpec::Sphere { radius_m, .. } => {
                size("radius_m", *radius_m)?;
            }
        }
        Ok(())
    }
}
