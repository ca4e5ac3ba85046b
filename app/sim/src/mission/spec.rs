//! The `[mission]` table as written, and its constructors.

use super::{
    DepthControl, LawName, MissionKind, PathSpec, RaySpec, SwitchingName, VerticalName,
    PATTERN_MIN_DEPTH_M, PATTERN_MIN_SPEED_MPS, PATTERN_S0_M,
};
use crate::autopilot::sliding_mode::{SlidingModeDepth, SlidingModeParams};
use crate::error::{Fields, InputError};
use crate::vehicle::groups;
use crate::vehicle::spec::AutopilotGains;
use crate::vehicle::VehicleModel;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One waypoint.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaypointSpec {
    /// North (m).
    pub x_m: f64,
    /// East (m).
    pub y_m: f64,
    /// Depth (m).
    pub z_m: f64,
    /// Speed on the leg to this waypoint (m/s); the mission's speed when omitted.
    #[serde(default)]
    pub speed_mps: Option<f64>,
}

/// The `[mission]` table.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MissionSpec {
    /// What kind.
    pub kind: MissionKind,
    /// Guidance law.
    #[serde(default = "default_law")]
    pub law: LawName,
    /// Speed through the water (m/s).
    pub speed_mps: f64,
    /// Depth of a pattern (m); waypoint missions give it per waypoint.
    #[serde(default)]
    pub depth_m: Option<f64>,
    /// Constant lookahead Δ (m; pool patterns default to 3 m), or
    #[serde(default)]
    pub lookahead_m: Option<f64>,
    /// time-varying lookahead: Δmin (m),
    #[serde(default)]
    pub lookahead_min_m: Option<f64>,
    /// Δmax (m),
    #[serde(default)]
    pub lookahead_max_m: Option<f64>,
    /// and γ (1/m²).
    #[serde(default)]
    pub lookahead_gamma_per_m2: Option<f64>,
    /// Subtract the sideslip (eq. 29; plain LOS only; on when omitted).
    #[serde(default)]
    pub sideslip_compensation: Option<bool>,
    /// Vertical steering of the LOS family (a depth autopilot when omitted).
    #[serde(default)]
    pub vertical: Option<VerticalName>,
    /// Vertical LOS lookahead (m).
    #[serde(default)]
    pub vertical_lookahead_m: Option<f64>,
    /// Add the angle of attack to the vertical LOS (eq. 51; on when omitted).
    #[serde(default)]
    pub aoa_compensation: Option<bool>,
    /// Integral gain of `ilos` (1/(m·s)).
    #[serde(default)]
    pub ilos_ki: Option<f64>,
    /// Anti-windup bound of `ilos`.
    #[serde(default)]
    pub ilos_limit: Option<f64>,
    /// κ of `ilos-borhaug`.
    #[serde(default)]
    pub borhaug_kappa: Option<f64>,
    /// Switching rule.
    #[serde(default)]
    pub switching: SwitchingName,
    /// Turn-before distance (m; default 4 m).
    #[serde(default)]
    pub switch_radius_m: Option<f64>,
    /// Guidance rate (Hz); the thesis runs at 10 Hz.
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
    /// Loiter on a circle of this radius around the last waypoint when done (m).
    #[serde(default)]
    pub loiter_radius_m: Option<f64>,
    /// Loiter clockwise seen from above (the default; needs `loiter_radius_m`).
    #[serde(default)]
    pub loiter_clockwise: Option<bool>,
    /// Waypoints of a `waypoints` mission.
    #[serde(default)]
    pub waypoints: Vec<WaypointSpec>,
    /// Rays of a `rays` mission, in order.
    #[serde(default)]
    pub rays: Vec<RaySpec>,
    /// Begin with a leg from the vehicle's start to the first waypoint (default); with false
    /// the path begins at the first waypoint and the vehicle joins it from wherever it is.
    #[serde(default)]
    pub leg_from_start: Option<bool>,
    /// Fly the waypoints over and over, closing the loop back to the first (the thesis's box);
    /// otherwise the vehicle holds the last leg's line after the last waypoint, or loiters.
    #[serde(default)]
    pub repeat: Option<bool>,
    /// Depth control: the PID cascade (default) or sliding mode (Lekkas & Fossen §5.3.2).
    #[serde(default)]
    pub depth_control: DepthControl,
    /// Sliding-mode design (defaults: poles −0.3, −0.4, −0.5 1/s, η 1 1/s, φ 1).
    #[serde(default)]
    pub sliding_mode: Option<SlidingModeParams>,
    /// Enlarge a pool pattern by this factor (default 1: the real pool).
    #[serde(default)]
    pub pattern_scale: Option<f64>,
    /// Where a pool pattern's frame (the pool's corner, about which it is enlarged) is put:
    /// north and east (m; default the NED origin, where the real pool is).
    #[serde(default)]
    pub pattern_origin_m: Option<[f64; 2]>,
    /// How the waypoints are joined (straight legs when omitted).
    #[serde(default)]
    pub path: Option<PathSpec>,
    /// Autopilot gains instead of the vehicle's.
    #[serde(default)]
    pub autopilot: Option<AutopilotGains>,
    /// Spatial tracking's forerunner distance s0 (m).
    #[serde(default)]
    pub s0_m: Option<f64>,
    /// Spatial tracking's curvature limit (1/m); the vehicle's full-rudder curvature when
    /// omitted.
    #[serde(default)]
    pub curvature_limit_per_m: Option<f64>,
    /// Spatial tracking's curvature-rate limit (1/(m·s)); twice the curvature limit (full
    /// range in the 1 s a fin takes to traverse) when omitted.
    #[serde(default)]
    pub curvature_rate_limit_per_m_s: Option<f64>,
    /// Cross-track gains Kx, K2, K3 (App. A's 1.0, 5.07, 0.75 when omitted).
    #[serde(default)]
    pub cross_track_gains: Option<[f64; 3]>,
    /// The slowest cross-track guidance may ask the vehicle to go (m/s; default 0, as App. A).
    #[serde(default)]
    pub cross_track_min_speed_mps: Option<f64>,
    /// Spatial tracking's curvature limiters; `false` switches them off (the point-mass runs
    /// of the thesis's ch. V); on when omitted.
    #[serde(default)]
    pub limiters: Option<bool>,
}

fn default_law() -> LawName {
    LawName::Los
}
fn default_rate() -> f64 {
    10.0
}

impl MissionSpec {
    /// Whether a waypoint mission begins with a leg from the vehicle's start (the default).
    pub fn leg_from_start(&self) -> bool {
        self.leg_from_start.unwrap_or(true)
    }

    /// Whether a waypoint mission flies its waypoints over and over.
    pub fn repeats(&self) -> bool {
        self.repeat.unwrap_or(false)
    }

    /// Whether the loiter circle runs clockwise seen from above (the default).
    pub fn loiter_clockwise(&self) -> bool {
        self.loiter_clockwise.unwrap_or(true)
    }

    /// A `[mission]` table giving only `kind` and `speed_mps`: every other field its default,
    /// as the file would read (law LOS, 10 Hz, turn-before switching, ...).
    pub fn new(kind: MissionKind, speed_mps: f64) -> MissionSpec {
        MissionSpec {
            kind,
            law: default_law(),
            speed_mps,
            depth_m: None,
            lookahead_m: None,
            lookahead_min_m: None,
            lookahead_max_m: None,
            lookahead_gamma_per_m2: None,
            sideslip_compensation: None,
            vertical: None,
            vertical_lookahead_m: None,
            aoa_compensation: None,
            ilos_ki: None,
            ilos_limit: None,
            borhaug_kappa: None,
            switching: SwitchingName::default(),
            switch_radius_m: None,
            rate_hz: default_rate(),
            loiter_radius_m: None,
            loiter_clockwise: None,
            waypoints: Vec::new(),
            rays: Vec::new(),
            leg_from_start: None,
            repeat: None,
            depth_control: DepthControl::default(),
            sliding_mode: None,
            pattern_scale: None,
            pattern_origin_m: None,
            path: None,
            autopilot: None,
            s0_m: None,
            curvature_limit_per_m: None,
            curvature_rate_limit_per_m_s: None,
            cross_track_gains: None,
            cross_track_min_speed_mps: None,
            limiters: None,
        }
    }

    /// DYNASIM's preprogrammed pattern `kind` (box, snake or figure-8) in the NPS pool at
    /// `speed_mps` and `depth_m`, flown with Kanayama's spatial tracking as DYNASIM flew it
    /// (Magrino 1991 §VI, App. C): forerunner distance [`PATTERN_S0_M`], the vehicle's
    /// full-rudder curvature as the limit, turning before each corner when the forerunner
    /// reaches it. For `Waypoints` or `Rays` the spec has no waypoints or rays, and
    /// [`MissionSpec::build`] rejects it; see [`MissionKind::is_pattern`].
    pub fn pattern(kind: MissionKind, speed_mps: f64, depth_m: f64) -> MissionSpec {
        MissionSpec {
            law: LawName::SpatialTracking,
            depth_m: Some(depth_m),
            s0_m: Some(PATTERN_S0_M),
            ..MissionSpec::new(kind, speed_mps)
        }
    }

    /// The pattern `kind` as the console's Box, Snake and Figure 8 buttons start it from where
    /// the vehicle is: at its present speed through the water and depth, but at least
    /// [`PATTERN_MIN_SPEED_MPS`] and [`PATTERN_MIN_DEPTH_M`] (so a vehicle at rest at the
    /// surface still flies it).
    pub fn pattern_here(
        kind: MissionKind,
        speed_through_water_mps: f64,
        depth_m: f64,
    ) -> MissionSpec {
        MissionSpec::pattern(
            kind,
            speed_through_water_mps.max(PATTERN_MIN_SPEED_MPS),
            depth_m.max(PATTERN_MIN_DEPTH_M),
        )
    }

    /// A pattern mission's segments at `depth_m`, at its scale and origin.
    pub fn pattern_path(&self, depth_m: f64) -> Vec<crate::guidance::path::Segment> {
        super::pattern_segments_at(
            self.kind,
            depth_m,
            self.pattern_scale.unwrap_or(1.0),
            self.pattern_origin_m.unwrap_or([0.0, 0.0]),
        )
    }

    /// The sliding-mode depth controller this mission asks for, designed for `model` at the
    /// mission's speed; `None` for PID depth control.
    pub fn sliding_mode_for(
        &self,
        path: &Path,
        model: &VehicleModel,
    ) -> Result<Option<SlidingModeDepth>, InputError> {
        let f = Fields::new(path).table("mission");
        if self.depth_control != DepthControl::SlidingMode {
            if self.sliding_mode.is_some() {
                return Err(f.invalid(
                    "sliding_mode",
                    "given, but depth_control is not \"sliding-mode\"",
                ));
            }
            return Ok(None);
        }
        let params = self.sliding_mode.unwrap_or(SlidingModeParams {
            poles_per_s: [-0.3, -0.4, -0.5],
            eta_per_s: 1.0,
            boundary_layer: 1.0,
        });
        let inv = |msg: String| f.invalid("sliding_mode", msg);
        let k = model.kinematic.ok_or_else(|| {
            inv(format!(
                "vehicle `{}` has no [kinematic] table for its speed per rpm",
                model.spec.name
            ))
        })?;
        let limit = model
            .group(groups::STERN_PLANE)
            .map(|g| model.actuators[g[0]].limit)
            .ok_or_else(|| inv(format!("vehicle `{}` has no stern planes", model.spec.name)))?;
        let rpm = self.speed_mps / k.speed_mps_per_rpm;
        SlidingModeDepth::design(model, self.speed_mps, rpm, &params, limit)
            .map(Some)
            .map_err(|e| inv(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn parse(text: &str) -> MissionSpec {
        toml::from_str(text).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn new_is_the_table_that_gives_only_kind_and_speed() {
        for (kind, name) in [
            (MissionKind::Waypoints, "waypoints"),
            (MissionKind::Box, "box"),
            (MissionKind::Snake, "snake"),
            (MissionKind::Figure8, "figure8"),
            (MissionKind::Rays, "rays"),
        ] {
            let text = format!("kind = \"{name}\"\nspeed_mps = 0.6\n");
            assert_eq!(MissionSpec::new(kind, 0.6), parse(&text), "{name}");
        }
    }

    #[test]
    fn pattern_is_the_pool_pattern_table_with_spatial_tracking() {
        let spec = MissionSpec::pattern(MissionKind::Box, 0.6, 0.8);
        let text = "kind = \"box\"\nlaw = \"spatial-tracking\"\nspeed_mps = 0.6\ndepth_m = 0.8\ns0_m = 4.0\n";
        assert_eq!(spec, parse(text));
        // Without the law the table would fly LOS.
        let bare = parse("kind = \"box\"\nspeed_mps = 0.6\ndepth_m = 0.8\n");
        assert_eq!(bare.law, LawName::Los);
        for kind in [MissionKind::Box, MissionKind::Snake, MissionKind::Figure8] {
            assert!(kind.is_pattern());
            let m = MissionSpec::pattern(kind, 0.6, 0.8)
                .build(Path::new("panel"), DVec3::new(9.2, 4.0, 0.8), 0.3)
                .unwrap_or_else(|e| panic!("{kind:?}: {e}"));
            assert_eq!(m.law.name(), "spatial-tracking", "{kind:?}");
        }
        for kind in [MissionKind::Waypoints, MissionKind::Rays] {
            assert!(!kind.is_pattern());
            let built =
                MissionSpec::pattern(kind, 0.6, 0.8).build(Path::new("panel"), DVec3::ZERO, 0.3);
            assert!(built.is_err(), "{kind:?} is no pattern");
        }
    }
}
