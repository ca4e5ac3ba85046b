//! The recovery platform: its motion in the world and the frame that moves with it.
//!
//! The platform moves at a set depth and speed on a straight line or on a circle turning to
//! port (the recovery study's tests: 0, 1 and 2 kn; radius 100 m, 500 m or straight). Its frame
//! has its origin at the recovery point inside the cage, x forward along the platform's
//! heading, y to starboard, z down; it turns with the platform's heading.

use glam::{DQuat, DVec3};

/// One knot (m/s).
pub const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// How the platform moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Platform {
    /// Speed over ground (m/s).
    pub speed_mps: f64,
    /// Radius of its circle (m); infinite for a straight line. It turns to port.
    pub radius_m: f64,
    /// Depth of its recovery point (m).
    pub depth_m: f64,
    /// Heading at time 0 (rad, from north).
    pub heading0_rad: f64,
    /// Recovery point north and east at time 0 (m).
    pub origin0_ned_m: DVec3,
}

/// Where the platform is at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformPose {
    /// The recovery point (m, NED).
    pub origin_ned_m: DVec3,
    /// Heading (rad).
    pub heading_rad: f64,
    /// Velocity of the recovery point (m/s, NED).
    pub velocity_ned_mps: DVec3,
    /// Yaw rate (rad/s; negative: turning to port).
    pub yaw_rate_radps: f64,
}

impl Platform {
    /// A platform at `depth_m` whose recovery point is at the world's origin at time 0,
    /// heading north.
    pub fn new(speed_mps: f64, radius_m: f64, depth_m: f64) -> Platform {
        Platform {
            speed_mps,
            radius_m,
            depth_m,
            heading0_rad: 0.0,
            origin0_ned_m: DVec3::new(0.0, 0.0, depth_m),
        }
    }

    /// Yaw rate (rad/s): −V/R on a circle to port, 0 on a straight line.
    pub fn yaw_rate_radps(&self) -> f64 {
        if self.radius_m.is_finite() && self.speed_mps != 0.0 {
            -self.speed_mps / self.radius_m
        } else {
            0.0
        }
    }

    /// The pose at `t_s`.
    pub fn pose(&self, t_s: f64) -> PlatformPose {
        let omega = self.yaw_rate_radps();
        let heading = self.heading0_rad + omega * t_s;
        let origin = if omega == 0.0 {
            let d = self.speed_mps * t_s;
            self.origin0_ned_m
                + DVec3::new(
                    self.heading0_rad.cos() * d,
                    self.heading0_rad.sin() * d,
                    0.0,
                )
        } else {
            // The centre lies to port, a radius away.
            let r = self.radius_m;
            let port = self.heading0_rad - std::f64::consts::FRAC_PI_2;
            let centre = self.origin0_ned_m + DVec3::new(port.cos() * r, port.sin() * r, 0.0);
            let out = heading + std::f64::consts::FRAC_PI_2;
            centre + DVec3::new(out.cos() * r, out.sin() * r, 0.0)
        };
        PlatformPose {
            origin_ned_m: origin,
            heading_rad: heading,
            velocity_ned_mps: DVec3::new(heading.cos(), heading.sin(), 0.0) * self.speed_mps,
            yaw_rate_radps: omega,
        }
    }
}

impl PlatformPose {
    /// The rotation from the platform's frame to the world's.
    pub fn world_from_platform(&self) -> DQuat {
        DQuat::from_rotation_z(self.heading_rad)
    }

    /// A world point in the platform's frame.
    pub fn to_platform(&self, p_ned_m: DVec3) -> DVec3 {
        self.world_from_platform().conjugate() * (p_ned_m - self.origin_ned_m)
    }

    /// A platform-frame point in the world.
    pub fn to_world(&self, r_m: DVec3) -> DVec3 {
        self.origin_ned_m + self.world_from_platform() * r_m
    }

    /// World velocity of the platform-fixed point at world position `p_ned_m`.
    pub fn point_velocity_ned_mps(&self, p_ned_m: DVec3) -> DVec3 {
        let omega = DVec3::new(0.0, 0.0, self.yaw_rate_radps);
        self.velocity_ned_mps + omega.cross(p_ned_m - self.origin_ned_m)
    }

    /// A world velocity at world position `p_ned_m` as seen in the platform's frame (the
    /// velocity relative to the platform-fixed point there, in platform axes).
    pub fn relative_velocity(&self, p_ned_m: DVec3, v_ned_mps: DVec3) -> DVec3 {
        self.world_from_platform().conjugate() * (v_ned_mps - self.point_velocity_ned_mps(p_ned_m))
    }
}

/// The cage at the recovery point and the zones around it the vehicle must not enter (the
/// recovery study's Fig. 4), in the platform's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Cage {
    /// Inside width and height (m).
    pub inner_width_m: f64,
    /// Inside height (m).
    pub inner_height_m: f64,
    /// From the cage's open mouth to the recovery point (m).
    pub mouth_m: f64,
    /// From the recovery point to the cage's closed front (m).
    pub front_m: f64,
    /// Wall thickness (m).
    pub wall_m: f64,
}

/// A forbidden box in the platform's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zone {
    /// What it is.
    pub name: &'static str,
    /// Lower corner (m).
    pub min_m: DVec3,
    /// Upper corner (m).
    pub max_m: DVec3,
}

impl Zone {
    /// Whether `p` lies inside the box grown by `margin_m`.
    pub fn contains(&self, p: DVec3, margin_m: f64) -> bool {
        let m = DVec3::splat(margin_m);
        p.cmpge(self.min_m - m).all() && p.cmple(self.max_m + m).all()
    }
}

impl Default for Cage {
    fn default() -> Cage {
        Cage {
            inner_width_m: 1.0,
            inner_height_m: 1.0,
            mouth_m: 2.0,
            front_m: 0.5,
            wall_m: 0.2,
        }
    }
}

/// The zones' names in [`Cage::zones`]'s order, as a contact with one is logged.
pub const ZONE_NAMES: [&str; 6] = [
    "cage-port-wall",
    "cage-starboard-wall",
    "cage-roof",
    "cage-floor",
    "cage-front",
    "platform-hull",
];

impl Cage {
    /// The forbidden zones: the cage's four walls and its front, and the platform's hull
    /// above the cage (in the order of [`ZONE_NAMES`]).
    pub fn zones(&self) -> Vec<Zone> {
        let (hw, hh, t) = (
            0.5 * self.inner_width_m,
            0.5 * self.inner_height_m,
            self.wall_m,
        );
        let (x0, x1) = (-self.mouth_m, self.front_m);
        vec![
            Zone {
                name: "cage port wall",
                min_m: DVec3::new(x0, -hw - t, -hh - t),
                max_m: DVec3::new(x1, -hw, hh + t),
            },
            Zone {
                name: "cage starboard wall",
                min_m: DVec3::new(x0, hw, -hh - t),
                max_m: DVec3::new(x1, hw + t, hh + t),
            },
            Zone {
                name: "cage roof",
                min_m: DVec3::new(x0, -hw - t, -hh - t),
                max_m: DVec3::new(x1, hw + t, -hh),
            },
            Zone {
                name: "cage floor",
                min_m: DVec3::new(x0, -hw - t, hh),
                max_m: DVec3::new(x1, hw + t, hh + t),
            },
            Zone {
                name: "cage front",
                min_m: DVec3::new(x1, -hw - t, -hh - t),
                max_m: DVec3::new(x1 + t, hw + t, hh + t),
            },
            Zone {
                name: "platform hull",
                min_m: DVec3::new(-12.0, -3.0, -6.0),
                max_m: DVec3::new(8.0, 3.0, -hh - t),
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circling_platform_turns_to_port_at_its_speed() {
        let p = Platform::new(KNOT_MPS, 100.0, 50.0);
        let (a, b) = (p.pose(0.0), p.pose(10.0));
        assert!(b.heading_rad < a.heading_rad, "to port");
        // Speed along the circle: the chord over 10 s is V·10 to within the sagitta.
        let chord = (b.origin_ned_m - a.origin_ned_m).length();
        assert!((chord - 10.0 * KNOT_MPS).abs() < 1e-3, "{chord}");
        // Its velocity is the derivative of its position.
        let h = 1e-4;
        let fd = (p.pose(5.0 + h).origin_ned_m - p.pose(5.0 - h).origin_ned_m) / (2.0 * h);
        assert!((fd - p.pose(5.0).velocity_ned_mps).length() < 1e-8, "{fd}");
    }

    #[test]
    fn the_frame_round_trips_and_fixed_points_move_with_it() {
        let p = Platform::new(2.0 * KNOT_MPS, 500.0, 50.0);
        let pose = p.pose(37.0);
        let r = DVec3::new(-110.0, 20.0, -20.0);
        assert!((pose.to_platform(pose.to_world(r)) - r).length() < 1e-9);
        // A platform-fixed point's world velocity is the derivative of its world position.
        let h = 1e-4;
        let fd = (p.pose(37.0 + h).to_world(r) - p.pose(37.0 - h).to_world(r)) / (2.0 * h);
        let v = pose.point_velocity_ned_mps(pose.to_world(r));
        assert!((fd - v).length() < 1e-7, "{fd} vs {v}");
        assert!(pose.relative_velocity(pose.to_world(r), v).length() < 1e-12);
    }

    #[test]
    fn the_zone_names_follow_the_zones() {
        let zones = Cage::default().zones();
        assert_eq!(zones.len(), ZONE_NAMES.len());
        for (z, n) in zones.iter().zip(ZONE_NAMES) {
            assert_eq!(z.name.replace(' ', "-"), n);
        }
    }

    #[test]
    fn the_cage_inside_is_free_and_its_walls_are_not() {
        let zones = Cage::default().zones();
        let free = |p: DVec3| zones.iter().all(|z| !z.contains(p, 0.0));
        assert!(free(DVec3::ZERO));
        assert!(free(DVec3::new(-1.9, 0.4, -0.4)));
        assert!(!free(DVec3::new(-1.0, 0.55, 0.0)), "starboard wall");
        assert!(!free(DVec3::new(0.6, 0.0, 0.0)), "front");
        assert!(!free(DVec3::new(-5.0, 0.0, -2.0)), "hull above");
        assert!(free(DVec3::new(-5.0, 0.0, 0.0)), "behind the mouth");
    }
}

/// A scenario's `[platform]` table: a recovery platform moving through the world, its cage a
/// collider the vehicle meets (in the world crate), drawn and streamed with the platform.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformSpec {
    /// Speed over ground (kn).
    #[serde(default)]
    pub speed_kn: f64,
    /// Radius of its circle to port (m); straight when omitted or `inf`.
    #[serde(default = "straight")]
    pub radius_m: f64,
    /// Depth of the recovery point (m).
    pub depth_m: f64,
    /// Heading at time 0 (deg).
    #[serde(default)]
    pub heading_deg: f64,
    /// Recovery point north at time 0 (m).
    #[serde(default)]
    pub north_m: f64,
    /// Recovery point east at time 0 (m).
    #[serde(default)]
    pub east_m: f64,
    /// Cage inside width (m).
    #[serde(default = "one")]
    pub cage_width_m: f64,
    /// Cage inside height (m).
    #[serde(default = "one")]
    pub cage_height_m: f64,
    /// Cage mouth to recovery point (m).
    #[serde(default = "two")]
    pub cage_mouth_m: f64,
}

fn straight() -> f64 {
    f64::INFINITY
}
fn one() -> f64 {
    1.0
}
fn two() -> f64 {
    2.0
}

impl PlatformSpec {
    /// The platform and its cage, each field checked (`f` names the `[platform]` table).
    pub fn build(
        &self,
        f: &crate::error::Fields,
    ) -> Result<(Platform, Cage), crate::error::InputError> {
        f.in_range("speed_kn", self.speed_kn, 0.0, 10.0, "kn")?;
        if !(self.radius_m == f64::INFINITY
            || (self.radius_m.is_finite() && (20.0..=1e6).contains(&self.radius_m)))
        {
            return Err(f.invalid(
                "radius_m",
                format!(
                    "{}: expected 20 m to 1000 km, or inf for a straight line",
                    crate::error::number(self.radius_m)
                ),
            ));
        }
        f.in_range("depth_m", self.depth_m, 1.0, 6000.0, "m")?;
        f.in_range("heading_deg", self.heading_deg, -360.0, 360.0, "deg")?;
        let max = crate::limits::MAX_START_M;
        f.in_range("north_m", self.north_m, -max, max, "m")?;
        f.in_range("east_m", self.east_m, -max, max, "m")?;
        for (name, v) in [
            ("cage_width_m", self.cage_width_m),
            ("cage_height_m", self.cage_height_m),
            ("cage_mouth_m", self.cage_mouth_m),
        ] {
            f.in_range(name, v, 0.05, 50.0, "m")?;
        }
        let platform = Platform {
            speed_mps: self.speed_kn * KNOT_MPS,
            radius_m: self.radius_m,
            depth_m: self.depth_m,
            heading0_rad: self.heading_deg.to_radians(),
            origin0_ned_m: DVec3::new(self.north_m, self.east_m, self.depth_m),
        };
        let cage = Cage {
            inner_width_m: self.cage_width_m,
            inner_height_m: self.cage_height_m,
            mouth_m: self.cage_mouth_m,
            ..Cage::default()
        };
        Ok((platform, cage))
    }
}
