//! The scenario file as written (serde; unknown fields rejected).

use crate::avoider::AvoiderSpec;
use crate::environment::Water;
use crate::mission::MissionSpec;
use crate::obstacle::ObstacleSpec;
use crate::sensors::SensorsSpec;
use crate::simulation::Mode;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The scenario file as written.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Vehicle name or path.
    pub vehicle: String,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Physics step (s).
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Dynamic or kinematic.
    #[serde(default)]
    pub mode: Mode,
    /// Seed for every random process.
    #[serde(default)]
    pub seed: u64,
    /// CSV log rate (Hz); the CLI's `--log-hz` overrides it.
    #[serde(default)]
    pub log_hz: Option<f64>,
    /// Initial state.
    #[serde(default)]
    pub initial: InitialSpec,
    /// Water properties.
    #[serde(default)]
    pub water: Option<WaterSpec>,
    /// Ocean current.
    #[serde(default)]
    pub current: Option<CurrentSpec>,
    /// The command schedule (open-loop settings and the console's operations).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub commands: Vec<CommandSpec>,
    /// Actuator casualties.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub casualties: Vec<CasualtySpec>,
    /// A mission flown by guidance and autopilots.
    #[serde(default)]
    pub mission: Option<MissionSpec>,
    /// The terrain: `"pool"`, `"harbor"`, `"bay"` or a grid file (ESRI ASCII or GeoTIFF,
    /// relative to this file); open water if omitted. Without `initial.x_m`/`y_m`/`z_m` the
    /// vehicle starts at the terrain's default start pose.
    #[serde(default)]
    pub terrain: Option<String>,
    /// User obstacles.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// Sonars, altimeter and depth sensor; DYNASIM's set if omitted.
    #[serde(default)]
    pub sensors: Option<SensorsSpec>,
    /// The obstacle avoider (needs a mission); off if omitted.
    #[serde(default)]
    pub avoider: Option<AvoiderSpec>,
    /// A recovery platform moving through the world with its cage; none if omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform: Option<crate::recovery::platform::PlatformSpec>,
    /// The recovery study's approach into the platform's cage (needs `[platform]`); none if
    /// omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recovery: Option<crate::recovery::approach::ApproachSpec>,
    /// The vehicle's navigation sensors and estimator: guidance flies on the estimate.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::navigation::spec::scenario_navigation"
    )]
    pub navigation: Option<crate::navigation::NavigationSpec>,
}

fn default_dt() -> f64 {
    0.01
}

/// Initial state; omitted fields are zero, but for the position and heading, which come from
/// the terrain's default start pose when the scenario names a terrain.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct InitialSpec {
    /// North (m).
    pub x_m: Option<f64>,
    /// East (m).
    pub y_m: Option<f64>,
    /// Down, i.e. depth (m).
    pub z_m: Option<f64>,
    /// Roll (deg).
    pub roll_deg: f64,
    /// Pitch (deg).
    pub pitch_deg: f64,
    /// Yaw, i.e. heading (deg).
    pub yaw_deg: Option<f64>,
    /// Surge (m/s).
    pub u_mps: f64,
    /// Sway (m/s).
    pub v_mps: f64,
    /// Heave (m/s).
    pub w_mps: f64,
    /// Roll rate (deg/s).
    pub p_degps: f64,
    /// Pitch rate (deg/s).
    pub q_degps: f64,
    /// Yaw rate (deg/s).
    pub r_degps: f64,
    /// Actual shaft speed of the main screws (rpm); also their initial command.
    pub rpm: f64,
}

/// Water properties.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaterSpec {
    /// Density (kg/m³).
    #[serde(default = "default_density")]
    pub density_kgpm3: f64,
    /// Gravity (m/s²).
    #[serde(default = "default_gravity")]
    pub gravity_mps2: f64,
}

fn default_density() -> f64 {
    Water::default().density_kgpm3
}
fn default_gravity() -> f64 {
    Water::default().gravity_mps2
}

impl Default for WaterSpec {
    /// Sea water, as an empty `[water]` table reads.
    fn default() -> Self {
        WaterSpec {
            density_kgpm3: default_density(),
            gravity_mps2: default_gravity(),
        }
    }
}

/// The ocean current (NED, horizontal).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CurrentSpec {
    /// Mean speed (m/s).
    pub speed_mps: f64,
    /// Direction it flows towards, from north clockwise (deg).
    pub direction_deg: f64,
    /// Standard deviation of a slowly varying speed part (m/s).
    #[serde(default)]
    pub speed_sigma_mps: Option<f64>,
    /// Standard deviation of a slowly varying direction part (deg).
    #[serde(default)]
    pub direction_sigma_deg: Option<f64>,
    /// Correlation time of the varying parts (s).
    #[serde(default)]
    pub time_constant_s: Option<f64>,
}

/// A push: a force (N) and a moment (N·m) in the body frame (x forward, y starboard, z down),
/// held for `for_s` seconds from the command's time, added to the hydrodynamic step's forces.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PushSpec {
    /// Along the body x axis (N).
    #[serde(default)]
    pub surge_n: f64,
    /// Along the body y axis (N).
    #[serde(default)]
    pub sway_n: f64,
    /// Along the body z axis (N).
    #[serde(default)]
    pub heave_n: f64,
    /// About the body x axis (N·m).
    #[serde(default)]
    pub roll_nm: f64,
    /// About the body y axis (N·m).
    #[serde(default)]
    pub pitch_nm: f64,
    /// About the body z axis (N·m).
    #[serde(default)]
    pub yaw_nm: f64,
    /// How long it acts (s).
    pub for_s: f64,
}

impl PushSpec {
    /// The force and moment as one body-frame vector (N, N·m).
    pub fn wrench(&self) -> [f64; 6] {
        [
            self.surge_n,
            self.sway_n,
            self.heave_n,
            self.roll_nm,
            self.pitch_nm,
            self.yaw_nm,
        ]
    }
}

/// One `[[commands]]` entry: what changes at `at_s`; fields not named keep their previous
/// command. Besides open-loop actuator settings and the holds it carries out what DYNASIM's
/// console can do (Magrino 1991, App. C): start or stop a mission, Neutral, the Dynamics box,
/// the sonar boxes, each through the same function the console calls. A recording of a live
/// session ([`crate::recording`]) is a scenario whose operator changes are such entries.
///
/// **When it acts.** The run takes it at the first physics step `k` whose start time
/// `t = k · dt` satisfies `at_s <= t + dt / 2` ([`crate::steps::is_due`]), before that step's
/// casualties, guidance, autopilots and hydrodynamics, and before the sensor readings that end
/// the step: exactly where the live app applies an operator's change, between two steps. So
/// `at_s = k · dt` (the [`crate::Simulation::time_s`] of the step) acts at step `k`, as the
/// change made live at that time did. Entries due at the same step act in file order, and
/// within one entry in this order: `neutral`, `mission_stop`, `mode`, the actuator settings,
/// the holds, `mission_start`, `sonars`.
///
/// ```toml
/// [[commands]]
/// at_s = 12.5
/// fins_deg = { rudder_stern_top = -10.0, rudder_stern_bottom = -10.0 }
/// rpms = { screw_port = 600.0 }
/// sonars = { "1" = false }
/// [[commands]]
/// at_s = 20.0
/// mission_start = { kind = "box", law = "spatial-tracking", speed_mps = 0.3, depth_m = 1.0, s0_m = 4.0 }
/// [[commands]]
/// at_s = 80.0
/// neutral = true
/// mode = "kinematic"
/// ```
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CommandSpec {
    /// When (s).
    pub at_s: f64,
    /// All rudders (group `rudder`), deg; positive turns to port (MSS/Fossen).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rudder_deg: Option<f64>,
    /// Stern planes (group `stern_plane`), deg; positive pitches nose down.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stern_plane_deg: Option<f64>,
    /// Bow planes (group `bow_plane`), deg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bow_plane_deg: Option<f64>,
    /// Main screws (group `main`), rpm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpm: Option<f64>,
    /// Lateral tunnel thrusters (group `lateral`), rpm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_rpm: Option<f64>,
    /// Vertical tunnel thrusters (group `vertical`), rpm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertical_rpm: Option<f64>,
    /// Individual fins by name, deg (each converted with [`f64::to_radians`], as the console's
    /// fin bars convert theirs).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub fins_deg: BTreeMap<String, f64>,
    /// Individual propellers and thrusters by name, rpm.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub rpms: BTreeMap<String, f64>,
    /// Auto Depth: hold the depth of this moment (true) or stop (false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub auto_depth: Option<bool>,
    /// Auto Course: hold the heading of this moment, or stop.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub auto_course: Option<bool>,
    /// Auto Speed: hold the speed of this moment, or stop.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub auto_speed: Option<bool>,
    /// Hold this depth (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_m: Option<f64>,
    /// Hold this heading (deg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_deg: Option<f64>,
    /// Hold this speed through the water (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_mps: Option<f64>,
    /// Hover: keep the present point, depth and heading with the tunnel thrusters (true), or
    /// stop (false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hover: Option<bool>,
    /// Start this mission from where the vehicle is now, as the Control Panel's Box, Snake and
    /// Figure 8 and the planner's Execute Mission do ([`crate::ScenarioRun::start_mission`]): a
    /// whole `[mission]` table, validated as `[mission]` is. The holds end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mission_start: Option<MissionSpec>,
    /// Stop the mission (the Manual button): the actuators keep its last commands.
    #[serde(default, skip_serializing_if = "is_false")]
    pub mission_stop: bool,
    /// Start the scenario's `[recovery]` approach now, planned from where the bow is (the
    /// Control Panel's Recover button; again after an earlier approach ended). Last of all.
    #[serde(default, skip_serializing_if = "is_false")]
    pub recovery_start: bool,
    /// Push the vehicle: a force and moment on the body for a while (the Control Panel's
    /// Push; Magrino 1991 lists a disrupting force among the simulator's uses). A later push
    /// replaces one still acting.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub push: Option<PushSpec>,
    /// Neutral: the mission stops, every hold and hover ends, every fin and screw is commanded
    /// to zero ([`crate::ScenarioRun::neutral`]).
    #[serde(default, skip_serializing_if = "is_false")]
    pub neutral: bool,
    /// The Dynamics box: the full model (`"dynamic"`) or kinematic mode (`"kinematic"`, for a
    /// vehicle with a `[kinematic]` table) from now on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<Mode>,
    /// Sonars switched on (true) or off (false), by name (`[[sensors.sonar]]` names; DYNASIM's
    /// five are `"1"` to `"5"`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub sonars: BTreeMap<String, bool>,
    /// Coefficients of the vehicle set from now on, keyed as the Coefficients panel and
    /// `dynasim manoeuvres VEHICLE --keys` name them (`'hydro.N."u*r"' = -0.004`): each value
    /// replaces the vehicle file's, the model is compiled again and flown from this step with
    /// the state carried on (the Recorder writes the panel's edits so). Done first of all.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub coefficients: BTreeMap<String, f64>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// Kinds of casualty.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum CasualtyKind {
    /// Stuck at `angle_deg` (fins) or `rpm` (propellers).
    Jammed,
    /// Jammed at the limit on `side`.
    Hardover,
    /// Reduced to `effectiveness`.
    Reduced,
    /// No effect; a screw stops.
    Failed,
}

/// A casualty from `at_s` on.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CasualtySpec {
    /// When (s).
    #[serde(default)]
    pub at_s: f64,
    /// Actuator name, or a group name (`rudder`, `main`, ...) for all its members.
    pub actuator: String,
    /// What happens.
    pub kind: CasualtyKind,
    /// Jam angle for `jammed` fins (deg).
    #[serde(default)]
    pub angle_deg: Option<f64>,
    /// Jam speed for `jammed` propellers (rpm).
    #[serde(default)]
    pub rpm: Option<f64>,
    /// `+1` or `-1` for `hardover`.
    #[serde(default)]
    pub side: Option<f64>,
    /// 0..=1 for `reduced`.
    #[serde(default)]
    pub effectiveness: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_what_empty_tables_read() {
        let water: WaterSpec = toml::from_str("").unwrap();
        assert_eq!(WaterSpec::default(), water);
        let initial: InitialSpec = toml::from_str("").unwrap();
        assert_eq!(InitialSpec::default(), initial);
    }
}
