//! Missions in the scenario file: waypoint missions with a guidance law, and DYNASIM's
//! preprogrammed pool patterns (box, snake, figure-8), sized to the NPS pool.
//!
//! ```toml
//! [mission]
//! kind = "waypoints"          # or "box", "snake", "figure8"
//! law = "los"                 # los, ilos, ilos-borhaug, course-los
//! speed_mps = 0.6
//! lookahead_m = 3.0
//! [[mission.waypoints]]
//! x_m = 5.0
//! y_m = 4.0
//! z_m = 1.2
//! ```
//!
//! The table as written is [`MissionSpec`] (module `spec`, with `path_spec` for
//! `[mission.path]`, `rays` and `patterns` for the paths the mission makes itself);
//! [`MissionSpec::build`] (modules `build` and `law`) validates it into a [`Mission`], which a
//! [`MissionRun`] (module `run`) flies with the vehicle's autopilots.

use crate::guidance::{GuidanceLaw, PathFollower};
use crate::vehicle::spec::AutopilotGains;
use serde::{Deserialize, Serialize};

mod build;
mod law;
mod path_spec;
mod patterns;
mod rays;
mod run;
mod spec;

pub use path_spec::{PathMethodName, PathSpec};
pub use patterns::{pattern_segments, pattern_segments_at};
pub use rays::RaySpec;
pub use run::MissionRun;
pub use spec::{MissionSpec, WaypointSpec};

/// The NPS pool (Magrino 1991 §III.C.2.a): 35.84 m long, 18.40 m wide. The pool frame is the
/// thesis's: origin at the near left corner, x along the lower (near, short) wall, y along the
/// left (long) wall, so x spans the width and y the length. (App. B's box waypoints, in
/// inches, only fit this way round.) It is used as NED x and y directly.
pub const POOL_LENGTH_M: f64 = 35.84;
/// Pool width (m): the extent in x.
pub const POOL_WIDTH_M: f64 = 18.40;
/// Shallowest pool depth (m).
pub const POOL_SHALLOW_M: f64 = 1.07;
/// Lookahead of the pool patterns when the file gives none (m).
pub const PATTERN_LOOKAHEAD_M: f64 = 3.0;
/// Turn-before distance when the file gives none (m).
pub const PATTERN_SWITCH_RADIUS_M: f64 = 4.0;
/// Spatial tracking's forerunner distance s0 for the pool patterns of
/// [`MissionSpec::pattern`] (m): about the 150 in (3.8 m) of the box in the pool tests of
/// Magrino 1991 §VI.B.1, and what the pool-box scenario flies.
pub const PATTERN_S0_M: f64 = 4.0;
/// The slowest speed through the water a pattern is flown at when started from where the
/// vehicle is ([`MissionSpec::pattern_here`]): the console's Box, Snake and Figure 8 started
/// at rest fly at this speed (m/s).
pub const PATTERN_MIN_SPEED_MPS: f64 = 0.3;
/// The shallowest depth a pattern started from where the vehicle is flies at (m).
pub const PATTERN_MIN_DEPTH_M: f64 = 0.3;

/// Kinds of mission.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum MissionKind {
    /// Waypoints given in the file.
    Waypoints,
    /// DYNASIM's box around the pool.
    Box,
    /// DYNASIM's snake (lawn-mower) down the pool.
    Snake,
    /// DYNASIM's figure-8 in the pool.
    Figure8,
    /// The thesis's rays (Magrino 1991 §III.A.2), given in `[[mission.rays]]`.
    Rays,
}

impl MissionKind {
    /// Whether this is one of DYNASIM's preprogrammed pool patterns (box, snake, figure-8),
    /// which make their own path.
    pub fn is_pattern(self) -> bool {
        matches!(
            self,
            MissionKind::Box | MissionKind::Snake | MissionKind::Figure8
        )
    }

    /// The name the file gives it (`kind = "figure8"`).
    pub fn file_name(self) -> &'static str {
        match self {
            MissionKind::Waypoints => "waypoints",
            MissionKind::Box => "box",
            MissionKind::Snake => "snake",
            MissionKind::Figure8 => "figure8",
            MissionKind::Rays => "rays",
        }
    }
}

/// Guidance laws by name.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum LawName {
    /// Horizontal LOS (Lekkas & Fossen eqs. 27, 29) with depth or vertical LOS.
    Los,
    /// Conventional integral LOS (eqs. 78–80).
    Ilos,
    /// Børhaug et al.'s integral LOS (eqs. 81–82).
    IlosBorhaug,
    /// Course-control LOS (eq. 84).
    CourseLos,
    /// Kanayama's spatial tracking (Magrino 1991 §V.B, ch. VI).
    SpatialTracking,
    /// Kanayama's cross-track guidance (Magrino 1991 §V.A, App. A).
    CrossTrack,
}

/// Switching rules by name.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SwitchingName {
    /// Turn before the waypoint, `switch_radius_m` ahead of it.
    #[default]
    TurnBefore,
    /// Turn when the image point reaches the waypoint.
    TurnAfter,
}

/// Depth controllers by name.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DepthControl {
    /// Depth → pitch → stern plane PID cascade.
    #[default]
    Pid,
    /// Sliding mode on [q, θ, z].
    SlidingMode,
}

/// Vertical steering by name.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum VerticalName {
    /// Depth autopilot to the path's depth.
    #[default]
    Depth,
    /// Vertical LOS (eq. 51).
    Los,
}

/// A mission ready to fly.
#[derive(Debug, Clone)]
pub struct Mission {
    /// The path and its switching.
    pub follower: PathFollower,
    /// The guidance law.
    pub law: Box<dyn GuidanceLaw>,
    /// Guidance period (s).
    pub period_s: f64,
    /// Autopilot gains to use instead of the vehicle's.
    pub gains: Option<AutopilotGains>,
}
