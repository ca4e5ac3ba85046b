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

    /// Whether `point_ned_m` lies inside the obstacle grown by `margin_m` on every side.
    pub fn contains(&self, point_ned_m: [f64; 3], margin_m: f64) -> bool {
        let c = self.centre_ned_m();
        let d = [
            point_ned_m[0] - c[0],
            point_ned_m[1] - c[1],
            point_ned_m[2] - c[2],
        ];
        match self {
            ObstacleSpec::Box {
                size_m, yaw_deg, ..
            } => {
                // Into the box's own axes: turned back by its yaw about the vertical.
                let (s, co) = yaw_deg.to_radians().sin_cos();
                let local = [co * d[0] + s * d[1], -s * d[0] + co * d[1], d[2]];
                (0..3).all(|i| local[i].abs() <= 0.5 * size_m[i] + margin_m)
            }
            ObstacleSpec::Cylinder {
                radius_m, height_m, ..
            } => d[0].hypot(d[1]) <= radius_m + margin_m && d[2].abs() <= 0.5 * height_m + margin_m,
            ObstacleSpec::Sphere { radius_m, .. } => {
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() <= radius_m + margin_m
            }
        }
    }

    /// A few words on what the obstacle is and where: "a box 20 x 20 x 5 m at (0, 0, 10) m".
    pub fn describe(&self) -> String {
        let [x, y, z] = self.centre_ned_m();
        let what = match self {
            ObstacleSpec::Box { size_m, .. } => {
                format!("a box {} x {} x {} m", size_m[0], size_m[1], size_m[2])
            }
            ObstacleSpec::Cylinder {
                radius_m, height_m, ..
            } => format!("a cylinder of radius {radius_m} m, {height_m} m high"),
            ObstacleSpec::Sphere { radius_m, .. } => format!("a sphere of radius {radius_m} m"),
        };
        format!("{what} centred at ({x}, {y}, {z}) m")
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
