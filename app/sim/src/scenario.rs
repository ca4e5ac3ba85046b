//! The scenario file: which vehicle, where it starts, the water and current, and what it is
//! commanded to do. Validated into a [`Scenario`] whose every name is resolved.
//!
//! ```toml
//! vehicle = "nps-auv"        # a name from `dynasim vehicles`, or a path to a vehicle file
//! duration_s = 200.0
//! dt_s = 0.01
//! [initial]
//! u_mps = 2.0
//! rpm = 1000.0
//! [current]
//! speed_mps = 0.0
//! direction_deg = 0.0
//! [[commands]]
//! at_s = 0.0
//! rudder_deg = 10.0
//! ```

use crate::actuators::Casualty;
use crate::catalog;
use crate::dynamics::VehicleState;
use crate::environment::{Current, GaussMarkov, Water};
use crate::error::{check_finite, check_non_negative, parse_toml, InputError};
use crate::math::quat_from_euler_zyx;
use crate::vehicle::{ActuatorKind, VehicleModel};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Dynamic (the 6-DOF model) or kinematic (commands move the vehicle directly).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Full hydrodynamics.
    #[default]
    Dynamic,
    /// Commanded motion, no dynamics (DYNASIM's "Dynamics" toggle off).
    Kinematic,
}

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
    /// Open-loop command schedule.
    #[serde(default)]
    pub commands: Vec<CommandSpec>,
    /// Actuator casualties.
    #[serde(default)]
    pub casualties: Vec<CasualtySpec>,
    /// A mission flown by guidance and autopilots.
    #[serde(default)]
    pub mission: Option<crate::mission::MissionSpec>,
    /// The terrain: `"pool"`, `"harbor"`, `"bay"` or a grid file (ESRI ASCII or GeoTIFF,
    /// relative to this file); open water if omitted. Without `initial.x_m`/`y_m`/`z_m` the
    /// vehicle starts at the terrain's default start pose.
    #[serde(default)]
    pub terrain: Option<String>,
    /// User obstacles.
    #[serde(default)]
    pub obstacles: Vec<crate::obstacle::ObstacleSpec>,
    /// Sonars, altimeter and depth sensor; DYNASIM's set if omitted.
    #[serde(default)]
    pub sensors: Option<crate::sensors::SensorsSpec>,
    /// The obstacle avoider (needs a mission); off if omitted.
    #[serde(default)]
    pub avoider: Option<crate::avoider::AvoiderSpec>,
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

/// A step change of commands at `at_s`; fields not named keep their previous command.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CommandSpec {
    /// When (s).
    pub at_s: f64,
    /// All rudders (group `rudder`), deg; positive turns to port (MSS/Fossen).
    #[serde(default)]
    pub rudder_deg: Option<f64>,
    /// Stern planes (group `stern_plane`), deg; positive pitches nose down.
    #[serde(default)]
    pub stern_plane_deg: Option<f64>,
    /// Bow planes (group `bow_plane`), deg.
    #[serde(default)]
    pub bow_plane_deg: Option<f64>,
    /// Main screws (group `main`), rpm.
    #[serde(default)]
    pub rpm: Option<f64>,
    /// Lateral tunnel thrusters (group `lateral`), rpm.
    #[serde(default)]
    pub lateral_rpm: Option<f64>,
    /// Vertical tunnel thrusters (group `vertical`), rpm.
    #[serde(default)]
    pub vertical_rpm: Option<f64>,
    /// Individual fins by name, deg.
    #[serde(default)]
    pub fins_deg: BTreeMap<String, f64>,
    /// Individual propellers and thrusters by name, rpm.
    #[serde(default)]
    pub rpms: BTreeMap<String, f64>,
    /// Auto Depth: hold the depth of this moment (true) or stop (false).
    #[serde(default)]
    pub auto_depth: Option<bool>,
    /// Auto Course: hold the heading of this moment, or stop.
    #[serde(default)]
    pub auto_course: Option<bool>,
    /// Auto Speed: hold the speed of this moment, or stop.
    #[serde(default)]
    pub auto_speed: Option<bool>,
    /// Hold this depth (m).
    #[serde(default)]
    pub depth_m: Option<f64>,
    /// Hold this heading (deg).
    #[serde(default)]
    pub heading_deg: Option<f64>,
    /// Hold this speed through the water (m/s).
    #[serde(default)]
    pub speed_mps: Option<f64>,
    /// Hover: keep the present point, depth and heading with the tunnel thrusters (true), or
    /// stop (false).
    #[serde(default)]
    pub hover: Option<bool>,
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

/// A resolved command: set these actuators to this value (rad or rpm).
#[derive(Debug, Clone, PartialEq)]
pub struct TimedCommand {
    /// When (s).
    pub at_s: f64,
    /// (actuator index, value).
    pub settings: Vec<(usize, f64)>,
    /// Hold modes switched at this time.
    pub holds: crate::holds::HoldChanges,
}

/// A resolved casualty.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedCasualty {
    /// When (s).
    pub at_s: f64,
    /// Actuators affected.
    pub actuators: Vec<usize>,
    /// What happens.
    pub casualty: Casualty,
}

/// A validated scenario, every name resolved.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file it came from.
    pub path: PathBuf,
    /// As written.
    pub spec: ScenarioSpec,
    /// Where the vehicle came from.
    pub vehicle_source: String,
    /// The vehicle.
    pub model: VehicleModel,
    /// Initial state.
    pub initial_state: VehicleState,
    /// Initial main-screw speed (rpm).
    pub initial_rpm: f64,
    /// The current.
    pub current: Current,
    /// Commands in time order.
    pub commands: Vec<TimedCommand>,
    /// Casualties in time order.
    pub casualties: Vec<TimedCasualty>,
}

/// Command keys and the vehicle group each drives.
pub const GROUP_KEYS: [(&str, &str); 6] = [
    ("rudder_deg", "rudder"),
    ("stern_plane_deg", "stern_plane"),
    ("bow_plane_deg", "bow_plane"),
    ("rpm", "main"),
    ("lateral_rpm", "lateral"),
    ("vertical_rpm", "vertical"),
];

impl Scenario {
    /// Whether the file gives the start position (any of `initial.x_m`, `y_m`, `z_m`).
    pub fn position_given(&self) -> bool {
        let i = &self.spec.initial;
        i.x_m.is_some() || i.y_m.is_some() || i.z_m.is_some()
    }

    /// Starts the vehicle at `position_ned_m` and, unless the file gives its heading, at
    /// `yaw_deg`: a terrain's default start pose for a scenario that gives no position.
    pub fn start_at(&mut self, position_ned_m: DVec3, yaw_deg: f64) {
        let i = &self.spec.initial;
        self.initial_state.position_ned_m = position_ned_m;
        let yaw = i.yaw_deg.unwrap_or(yaw_deg);
        self.initial_state.world_from_body = quat_from_euler_zyx(
            i.roll_deg.to_radians(),
            i.pitch_deg.to_radians(),
            yaw.to_radians(),
        );
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, InputError> {
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(path, &text)
    }

    /// Parses and validates scenario text; `path` names it in errors and anchors relative
    /// vehicle paths.
    pub fn from_toml(path: &Path, text: &str) -> Result<Scenario, InputError> {
        let spec: ScenarioSpec = parse_toml(path, text)?;
        Self::from_spec(path, spec)
    }

    /// Validates a parsed scenario.
    pub fn from_spec(path: &Path, spec: ScenarioSpec) -> Result<Scenario, InputError> {
        let inv = |field: &str, msg: String| InputError::invalid(path, field, msg);
        check_finite(path, "duration_s", spec.duration_s, true)?;
        check_finite(path, "dt_s", spec.dt_s, true)?;
        if spec.dt_s > 1.0 {
            return Err(inv(
                "dt_s",
                format!("expected a step of at most 1 s, got {}", spec.dt_s),
            ));
        }
        if spec.duration_s / spec.dt_s > 1e10 {
            return Err(inv(
                "duration_s",
                "more than 1e10 steps; shorten the run or enlarge dt_s".into(),
            ));
        }
        if let Some(hz) = spec.log_hz {
            check_finite(path, "log_hz", hz, true)?;
        }
        let water = match &spec.water {
            None => Water::default(),
            Some(w) => {
                check_finite(path, "water.density_kgpm3", w.density_kgpm3, true)?;
                check_finite(path, "water.gravity_mps2", w.gravity_mps2, true)?;
                Water {
                    density_kgpm3: w.density_kgpm3,
                    gravity_mps2: w.gravity_mps2,
                }
            }
        };
        let (model, vehicle_source) = catalog::resolve(path, &spec.vehicle, water)?;

        let i = &spec.initial;
        for (name, v) in [
            ("x_m", i.x_m.unwrap_or(0.0)),
            ("y_m", i.y_m.unwrap_or(0.0)),
            ("z_m", i.z_m.unwrap_or(0.0)),
            ("roll_deg", i.roll_deg),
            ("pitch_deg", i.pitch_deg),
            ("yaw_deg", i.yaw_deg.unwrap_or(0.0)),
            ("u_mps", i.u_mps),
            ("v_mps", i.v_mps),
            ("w_mps", i.w_mps),
            ("p_degps", i.p_degps),
            ("q_degps", i.q_degps),
            ("r_degps", i.r_degps),
            ("rpm", i.rpm),
        ] {
            check_finite(path, &format!("initial.{name}"), v, false)?;
        }
        if i.pitch_deg.abs() > 90.0 {
            return Err(inv(
                "initial.pitch_deg",
                format!("expected -90..=90 deg, got {}", i.pitch_deg),
            ));
        }
        if i.rpm != 0.0 && model.group("main").is_none() {
            return Err(inv(
                "initial.rpm",
                format!(
                    "vehicle `{}` has no `main` propeller group",
                    model.spec.name
                ),
            ));
        }
        let initial_state = VehicleState {
            position_ned_m: DVec3::new(
                i.x_m.unwrap_or(0.0),
                i.y_m.unwrap_or(0.0),
                i.z_m.unwrap_or(0.0),
            ),
            world_from_body: quat_from_euler_zyx(
                i.roll_deg.to_radians(),
                i.pitch_deg.to_radians(),
                i.yaw_deg.unwrap_or(0.0).to_radians(),
            ),
            nu: [
                i.u_mps,
                i.v_mps,
                i.w_mps,
                i.p_degps.to_radians(),
                i.q_degps.to_radians(),
                i.r_degps.to_radians(),
            ],
        };

        let current = match &spec.current {
            None => Current::none(),
            Some(c) => {
                check_non_negative(path, "current.speed_mps", c.speed_mps)?;
                check_finite(path, "current.direction_deg", c.direction_deg, false)?;
                let varies = c.speed_sigma_mps.is_some() || c.direction_sigma_deg.is_some();
                let tc = match (c.time_constant_s, varies) {
                    (Some(t), _) => {
                        check_finite(path, "current.time_constant_s", t, true)?;
                        t
                    }
                    (None, true) => {
                        return Err(inv(
                            "current.time_constant_s",
                            "a varying current (speed_sigma_mps or direction_sigma_deg) needs its correlation time".into(),
                        ))
                    }
                    (None, false) => 1.0,
                };
                let gm = |field: &str,
                          s: Option<f64>,
                          to_si: f64|
                 -> Result<Option<GaussMarkov>, InputError> {
                    match s {
                        None => Ok(None),
                        Some(s) => {
                            check_non_negative(path, field, s)?;
                            Ok(Some(GaussMarkov {
                                sigma: s * to_si,
                                time_constant_s: tc,
                            }))
                        }
                    }
                };
                Current::new(
                    c.speed_mps,
                    c.direction_deg.to_radians(),
                    gm("current.speed_sigma_mps", c.speed_sigma_mps, 1.0)?,
                    gm(
                        "current.direction_sigma_deg",
                        c.direction_sigma_deg,
                        1f64.to_radians(),
                    )?,
                    spec.seed,
                )
            }
        };

        let mut commands = Vec::new();
        let mut last_at = f64::NEG_INFINITY;
        for (k, c) in spec.commands.iter().enumerate() {
            let f = format!("commands[{k}]");
            check_non_negative(path, &format!("{f}.at_s"), c.at_s)?;
            if c.at_s < last_at {
                return Err(inv(
                    &format!("{f}.at_s"),
                    format!(
                        "commands must be in time order: {} comes after {last_at}",
                        c.at_s
                    ),
                ));
            }
            if c.at_s > spec.duration_s {
                return Err(inv(
                    &format!("{f}.at_s"),
                    format!(
                        "{} is after the end of the run (duration_s = {})",
                        c.at_s, spec.duration_s
                    ),
                ));
            }
            last_at = c.at_s;
            commands.push(TimedCommand {
                at_s: c.at_s,
                settings: resolve_command(path, &f, c, &model)?,
                holds: resolve_holds(path, &f, c, &model)?,
            });
        }

        if let Some(m) = &spec.mission {
            // Build once to validate; each run builds its own.
            let k = model
                .kinematic
                .map_or(f64::INFINITY, |k| k.curvature_per_m_at_full_rudder);
            m.build(path, initial_state.position_ned_m, k)?;
            m.sliding_mode_for(path, &model)?;
            if m.autopilot.is_none() && model.spec.autopilot.is_none() {
                return Err(inv(
                    "mission.autopilot",
                    format!(
                        "vehicle `{}` has no [autopilot] gains; give them in [mission.autopilot]",
                        model.spec.name
                    ),
                ));
            }
            for g in ["rudder", "stern_plane", "main"] {
                if model.group(g).is_none() {
                    return Err(inv(
                        "mission",
                        format!(
                            "vehicle `{}` has no `{g}` group for the autopilots",
                            model.spec.name
                        ),
                    ));
                }
            }
            if model.kinematic.is_none() {
                return Err(inv("mission", format!("vehicle `{}` has no [kinematic] table (its speed per rpm feeds the speed autopilot)", model.spec.name)));
            }
        }

        for (k, o) in spec.obstacles.iter().enumerate() {
            o.validate(path, k)?;
        }
        if let Some(s) = &spec.sensors {
            s.validate(path)?;
        }
        if let Some(a) = &spec.avoider {
            if spec.mission.is_none() {
                return Err(inv(
                    "avoider",
                    "the avoider overrides a mission's path; add a [mission]".into(),
                ));
            }
            let names: Vec<String> = spec
                .sensors
                .clone()
                .unwrap_or_default()
                .sonar
                .into_iter()
                .map(|s| s.name)
                .collect();
            a.validate(path, &names)?;
        }

        let mut casualties = Vec::new();
        for (k, c) in spec.casualties.iter().enumerate() {
            let f = format!("casualties[{k}]");
            casualties.push(resolve_casualty(path, &f, c, &model, spec.duration_s)?);
        }
        casualties.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));

        Ok(Scenario {
            path: path.to_path_buf(),
            initial_rpm: i.rpm,
            spec,
            vehicle_source,
            model,
            initial_state,
            current,
            commands,
            casualties,
        })
    }
}

fn resolve_command(
    path: &Path,
    f: &str,
    c: &CommandSpec,
    model: &VehicleModel,
) -> Result<Vec<(usize, f64)>, InputError> {
    let mut out = Vec::new();
    let values = [
        c.rudder_deg,
        c.stern_plane_deg,
        c.bow_plane_deg,
        c.rpm,
        c.lateral_rpm,
        c.vertical_rpm,
    ];
    for ((key, group), value) in GROUP_KEYS.iter().zip(values) {
        let Some(v) = value else { continue };
        let field = format!("{f}.{key}");
        check_finite(path, &field, v, false)?;
        match model.group(group) {
            Some(members) => {
                let si = if key.ends_with("_deg") {
                    v.to_radians()
                } else {
                    v
                };
                out.extend(members.iter().map(|&i| (i, si)));
            }
            // Zero for a group the vehicle lacks is a no-op; anything else is a mistake.
            None if v == 0.0 => {}
            None => {
                return Err(InputError::invalid(
                    path,
                    &field,
                    format!(
                        "vehicle `{}` has no `{group}` actuator group",
                        model.spec.name
                    ),
                ))
            }
        }
    }
    for (name, &v) in &c.fins_deg {
        let field = format!("{f}.fins_deg.{name}");
        check_finite(path, &field, v, false)?;
        let i = actuator_of_kind(path, &field, model, name, ActuatorKind::Fin)?;
        out.push((i, v.to_radians()));
    }
    for (name, &v) in &c.rpms {
        let field = format!("{f}.rpms.{name}");
        check_finite(path, &field, v, false)?;
        let i = actuator_of_kind(path, &field, model, name, ActuatorKind::Propeller)?;
        out.push((i, v));
    }
    Ok(out)
}

fn resolve_holds(
    path: &Path,
    f: &str,
    c: &CommandSpec,
    model: &VehicleModel,
) -> Result<crate::holds::HoldChanges, InputError> {
    use crate::holds::HoldChange;
    let pick = |flag: Option<bool>,
                value: Option<f64>,
                flag_name: &str,
                value_name: &str,
                to_si: f64|
     -> Result<Option<HoldChange>, InputError> {
        match (flag, value) {
            (Some(false), Some(_)) => Err(InputError::invalid(
                path,
                format!("{f}.{value_name}"),
                format!("contradicts {flag_name} = false: a held value switches the hold on"),
            )),
            (_, Some(v)) => {
                check_finite(path, &format!("{f}.{value_name}"), v, false)?;
                Ok(Some(HoldChange::Value(v * to_si)))
            }
            (Some(true), None) => Ok(Some(HoldChange::Current)),
            (Some(false), None) => Ok(Some(HoldChange::Off)),
            (None, None) => Ok(None),
        }
    };
    let h = crate::holds::HoldChanges {
        depth: pick(c.auto_depth, c.depth_m, "auto_depth", "depth_m", 1.0)?,
        course: pick(
            c.auto_course,
            c.heading_deg,
            "auto_course",
            "heading_deg",
            std::f64::consts::PI / 180.0,
        )?,
        speed: pick(c.auto_speed, c.speed_mps, "auto_speed", "speed_mps", 1.0)?,
        hover: c.hover,
    };
    let switches_on = [h.depth, h.course, h.speed]
        .iter()
        .any(|x| matches!(x, Some(HoldChange::Current | HoldChange::Value(_))));
    if switches_on && model.spec.autopilot.is_none() {
        return Err(InputError::invalid(
            path,
            f,
            format!(
                "vehicle `{}` has no [autopilot] gains for the hold modes",
                model.spec.name
            ),
        ));
    }
    if h.hover == Some(true) {
        let ok = model.spec.autopilot.is_some_and(|a| a.hover.is_some())
            && model.group("lateral").is_some_and(|g| g.len() == 2)
            && model.group("vertical").is_some()
            && model.group("main").is_some();
        if !ok {
            return Err(InputError::invalid(
                path,
                format!("{f}.hover"),
                format!("vehicle `{}` cannot hover: it needs [autopilot.hover] gains, a `lateral` group of two thrusters (forward, aft), a `vertical` and a `main` group", model.spec.name),
            ));
        }
    }
    if let Some(d) = c.speed_mps {
        check_non_negative(path, &format!("{f}.speed_mps"), d)?;
    }
    Ok(h)
}

fn actuator_of_kind(
    path: &Path,
    field: &str,
    model: &VehicleModel,
    name: &str,
    kind: ActuatorKind,
) -> Result<usize, InputError> {
    let known: Vec<&str> = model
        .actuators
        .iter()
        .filter(|a| a.kind == kind)
        .map(|a| a.name.as_str())
        .collect();
    match model.actuator_index(name) {
        Some(i) if model.actuators[i].kind == kind => Ok(i),
        _ => Err(InputError::invalid(
            path,
            field,
            format!(
                "vehicle `{}` has no {} named `{name}` (known: {})",
                model.spec.name,
                kind_word(kind),
                known.join(", ")
            ),
        )),
    }
}

fn kind_word(kind: ActuatorKind) -> &'static str {
    match kind {
        ActuatorKind::Fin => "fin",
        ActuatorKind::Propeller => "propeller",
    }
}

fn resolve_casualty(
    path: &Path,
    f: &str,
    c: &CasualtySpec,
    model: &VehicleModel,
    duration_s: f64,
) -> Result<TimedCasualty, InputError> {
    let inv = |field: &str, msg: String| InputError::invalid(path, format!("{f}.{field}"), msg);
    check_non_negative(path, &format!("{f}.at_s"), c.at_s)?;
    if c.at_s > duration_s {
        return Err(inv(
            "at_s",
            format!(
                "{} is after the end of the run (duration_s = {duration_s})",
                c.at_s
            ),
        ));
    }
    let actuators: Vec<usize> = match (model.actuator_index(&c.actuator), model.group(&c.actuator))
    {
        (Some(i), _) => vec![i],
        (None, Some(g)) => g.to_vec(),
        (None, None) => {
            let names: Vec<&str> = model.actuators.iter().map(|a| a.name.as_str()).collect();
            return Err(inv(
                "actuator",
                format!(
                    "`{}` is neither an actuator nor a group of `{}` (actuators: {})",
                    c.actuator,
                    model.spec.name,
                    names.join(", ")
                ),
            ));
        }
    };
    let kind = model.actuators[actuators[0]].kind;
    let limit = model.actuators[actuators[0]].limit;
    let casualty = match c.kind {
        CasualtyKind::Jammed => match kind {
            ActuatorKind::Fin => {
                let a = c.angle_deg.ok_or_else(|| {
                    inv(
                        "angle_deg",
                        "a jammed fin needs the angle it is stuck at".into(),
                    )
                })?;
                check_finite(path, &format!("{f}.angle_deg"), a, false)?;
                if a.to_radians().abs() > limit + 1e-12 {
                    return Err(inv(
                        "angle_deg",
                        format!(
                            "{a} deg is beyond the fin's limit of {} deg",
                            limit.to_degrees()
                        ),
                    ));
                }
                Casualty::Jammed(a.to_radians())
            }
            ActuatorKind::Propeller => {
                let n = c.rpm.ok_or_else(|| {
                    inv(
                        "rpm",
                        "a jammed propeller needs the rpm it is stuck at".into(),
                    )
                })?;
                check_finite(path, &format!("{f}.rpm"), n, false)?;
                if n.abs() > limit {
                    return Err(inv(
                        "rpm",
                        format!("{n} rpm is beyond the limit of {limit} rpm"),
                    ));
                }
                Casualty::Jammed(n)
            }
        },
        CasualtyKind::Hardover => {
            let side = c
                .side
                .ok_or_else(|| inv("side", "a hardover needs side = 1 or side = -1".into()))?;
            if side != 1.0 && side != -1.0 {
                return Err(inv("side", format!("expected 1 or -1, got {side}")));
            }
            Casualty::Jammed(side * limit)
        }
        CasualtyKind::Reduced => {
            let e = c.effectiveness.ok_or_else(|| {
                inv(
                    "effectiveness",
                    "a reduced actuator needs effectiveness in 0..=1".into(),
                )
            })?;
            if !(0.0..=1.0).contains(&e) {
                return Err(inv("effectiveness", format!("expected 0..=1, got {e}")));
            }
            Casualty::Reduced(e)
        }
        CasualtyKind::Failed => Casualty::Failed,
    };
    Ok(TimedCasualty {
        at_s: c.at_s,
        actuators,
        casualty,
    })
}
