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

impl ObstacleSpec {
    /// Centre (m, NED).
    pub fn centre_ned_m(&self) -> [f64; 3] {
        match self {
            ObstacleSpec::Box { centre_ned_m, .. }
            | ObstacleSpec::Cylinder { centre_ned_m, .. }
            | ObstacleSpec::Sphere { centre_ned_m, .. } => *centre_ned_m,
        }
    }

    /// Checks the values; errors name `obstacles[index].<field>` of `path`.
    pub fn validate(&self, path: &Path, index: usize) -> Result<(), InputError> {
        let f = Fields::new(path).table(format!("obstacles[{index}]"));
        f.finite_each("centre_ned_m", &self.centre_ned_m())?;
        match self {
            ObstacleSpec::Box {
                size_m, yaw_deg, ..
            } => {
                f.positive_each("size_m", size_m)?;
                f.finite("yaw_deg", *yaw_deg)?;
            }
            ObstacleSpec::Cylinder {
                radius_m, height_m, ..
            } => {
                f.positive("radius_m", *radius_m)?;
                f.positive("height_m", *height_m)?;
            }
            ObstacleSpec::Sphere { radius_m, .. } => {
                f.positive("radius_m", *radius_m)?;
            }
        }
        Ok(())
    }
}
