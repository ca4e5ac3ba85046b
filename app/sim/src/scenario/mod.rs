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
//!
//! A `[[commands]]` entry ([`CommandSpec`]) sets actuators, switches holds, and does what the
//! console does: `mission_start`, `mission_stop`, `neutral`, `mode`, `sonars`. It acts at the
//! first step `k` with `at_s <= k · dt + dt / 2` ([`crate::steps::is_due`]), before that step's guidance and
//! hydrodynamics, where the live app applies an operator's change; so `at_s = k · dt` acts at
//! step `k`. A recording of a live session ([`crate::recording`]) is a file of this format.

mod operator;
mod schedule;
mod spec;

use crate::limits::MAX_START_M;
pub use crate::simulation::Mode;
pub use schedule::{MissionChange, TimedCasualty, TimedCommand, GROUP_KEYS};
pub use spec::{
    CasualtyKind, CasualtySpec, CommandSpec, CurrentSpec, InitialSpec, PushSpec, ScenarioSpec,
    WaterSpec,
};

use crate::catalog;
use crate::dynamics::VehicleState;
use crate::environment::{Current, GaussMarkov, Water};
use crate::error::{parse_toml, Fields, InputError};
use crate::math::quat_from_euler_zyx;
use crate::mission::MissionSpec;
use crate::tuning::Tuning;
use crate::vehicle::groups;
use crate::vehicle::VehicleModel;
use glam::DVec3;
use schedule::{resolve_casualty, resolve_command, resolve_holds};
use std::path::{Path, PathBuf};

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
    /// The recovery platform and its cage, if the file has a `[platform]`.
    pub platform: Option<(
        crate::recovery::platform::Platform,
        crate::recovery::platform::Cage,
    )>,
}

impl Scenario {
    /// Whether the file gives the start position (any of `initial.x_m`, `y_m`, `z_m`).
    pub fn position_given(&self) -> bool {
        let i = &self.spec.initial;
        i.x_m.is_some() || i.y_m.is_some() || i.z_m.is_some()
    }

    /// Starts the vehicle at `position_ned_m` and, unless the file gives its heading, at
    /// `yaw_deg`: a terrain's default start pose for a scenario that gives no position. The
    /// mission and every `mission_start` command are checked again from the new start (a
    /// path from the start can fit from one place and not from another); on an error the
    /// scenario is left as it was. Move a scenario's start only so: [`crate::ScenarioRun::new`]
    /// relies on its mission building from where it starts.
    pub fn start_at(&mut self, position_ned_m: DVec3, yaw_deg: f64) -> Result<(), InputError> {
        let where_ = |e: InputError| match e {
            InputError::Invalid {
                path,
                field,
                message,
            } => InputError::Invalid {
                path,
                field,
                message: format!(
                    "{message} (flown from ({:.2}, {:.2}, {:.2}) m NED, the terrain's default \
                     start, as the file gives no [initial] x_m, y_m, z_m)",
                    position_ned_m.x, position_ned_m.y, position_ned_m.z
                ),
            },
            other => other,
        };
        let f = Fields::new(&self.path);
        if let Some(m) = &self.spec.mission {
            check_mission(&f, m, &self.model, position_ned_m).map_err(where_)?;
        }
        for (k, c) in self.spec.commands.iter().enumerate() {
            if c.mission_start.is_some() {
                let cf = f.table(format!("commands[{k}]"));
                operator::resolve_mission(
                    &cf,
                    c,
                    &crate::holds::HoldChanges::default(),
                    &self.model,
                    position_ned_m,
                )
                .map_err(where_)?;
            }
        }
        let i = &self.spec.initial;
        self.initial_state.position_ned_m = position_ned_m;
        let yaw = i.yaw_deg.unwrap_or(yaw_deg);
        self.initial_state.world_from_body = quat_from_euler_zyx(
            i.roll_deg.to_radians(),
            i.pitch_deg.to_radians(),
            yaw.to_radians(),
        );
        Ok(())
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, InputError> {
        let text = crate::files::read_toml_text(path).map_err(|source| InputError::Read {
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
        let f = Fields::new(path);
        check_timing(&f, &spec)?;
        use crate::limits::{count_within, MAX_CASUALTIES, MAX_COMMANDS};
        count_within("commands", spec.commands.len(), MAX_COMMANDS)
            .map_err(|m| f.invalid("commands", m))?;
        count_within("casualties", spec.casualties.len(), MAX_CASUALTIES)
            .map_err(|m| f.invalid("casualties", m))?;
        let water = match &spec.water {
            None => Water::default(),
            Some(w) => water(&f.table("water"), w)?,
        };
        let (mut model, vehicle_source) = catalog::resolve(path, &spec.vehicle, water)?;
        if let Some(r) = &spec.recovery {
            if spec.platform.is_none() {
                return Err(f.invalid(
                    "recovery",
                    "an approach needs a [platform] to be recovered into",
                ));
            }
            if r.neutral_buoyancy {
                model = crate::recovery::study::ballasted(path, &model)?;
            }
            r.check(&f, &model, spec.dt_s, spec.duration_s)?;
        }
        let initial_state = initial_state(
            &f.table("initial"),
            &spec.initial,
            &model,
            spec.terrain.is_some(),
        )?;
        let current = match &spec.current {
            None => Current::none(),
            Some(c) => current(&f.table("current"), c, spec.seed)?,
        };
        let commands = commands(
            &f,
            &spec,
            (&model, &vehicle_source),
            initial_state.position_ned_m,
        )?;
        if let Some(m) = &spec.mission {
            check_mission(&f, m, &model, initial_state.position_ned_m)?;
        }
        check_world(&f, &spec)?;
        if let Some(n) = &spec.navigation {
            let place = crate::navigation::spec::Place::Scenario {
                recovery: spec.recovery.is_some(),
            };
            n.check(&f.table("navigation"), place)?;
        }
        let mut casualties = Vec::new();
        for (k, c) in spec.casualties.iter().enumerate() {
            let cf = f.table(format!("casualties[{k}]"));
            casualties.push(resolve_casualty(&cf, c, &model, spec.duration_s)?);
        }
        casualties.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        // A start inside an obstacle is a start inside a wall: the contact response would
        // throw the hull out through the nearest face, however far that is.
        let start = initial_state.position_ned_m.to_array();
        let hull_margin_m = 0.5 * model.spec.beam_m.max(model.spec.height_m);
        if let Some((k, o)) = spec
            .obstacles
            .iter()
            .enumerate()
            .find(|(_, o)| o.contains(start, hull_margin_m))
        {
            return Err(f.invalid(
                &format!("obstacles[{k}]"),
                format!(
                    "the vehicle starts inside it ({}; the start is ({}, {}, {}) m): start \
                     the vehicle clear of it or move it",
                    o.describe(),
                    start[0],
                    start[1],
                    start[2]
                ),
            ));
        }
        let platform = match &spec.platform {
            Some(p) => {
                let (platform, cage) = p.build(&f.table("platform"))?;
                // A start inside the platform's solid parts is a start inside a wall.
                let pose = platform.pose(0.0);
                let r = pose.to_platform(initial_state.position_ned_m);
                let margin = 0.5 * model.spec.beam_m.max(model.spec.height_m);
                if let Some(z) = cage.zones().iter().find(|z| z.contains(r, margin)) {
                    return Err(f.invalid(
                        "platform",
                        format!(
                            "the vehicle starts inside the platform's {} (at ({:.2}, {:.2}, {:.2}) m in the platform's frame); start it clear of the cage and the hull above it",
                            z.name, r.x, r.y, r.z
                        ),
                    ));
                }
                Some((platform, cage))
            }
            None => None,
        };
        Ok(Scenario {
            path: path.to_path_buf(),
            initial_rpm: spec.initial.rpm,
            spec,
            vehicle_source,
            model,
            initial_state,
            current,
            commands,
            casualties,
            platform,
        })
    }
}

/// The most physics steps a scenario may take: at the default dt of 0.01 s, 116 days of
/// simulated time; a headless run steps 0.1 million (in a terrain, with sensors) to 1 million
/// (open water) steps a second on one core of a 2020s machine, so the limit bounds a run's
/// computing time at about three hours. The window's endless session is not bound by it.
pub const MAX_STEPS: f64 = 1e9;

/// The run's length, step and log rate.
fn check_timing(f: &Fields, spec: &ScenarioSpec) -> Result<(), InputError> {
    f.positive("duration_s", spec.duration_s)?;
    f.positive("dt_s", spec.dt_s)?;
    if spec.dt_s > 1.0 {
        return Err(f.invalid(
            "dt_s",
            format!("expected a step of at most 1 s, got {}", spec.dt_s),
        ));
    }
    let steps = spec.duration_s / spec.dt_s;
    if steps > MAX_STEPS {
        return Err(f.invalid(
            "duration_s",
            format!(
                "{} s at dt_s = {} s is {steps:.3e} steps, above the limit of {MAX_STEPS:.0e} \
                 (a quarter of an hour to three hours of computing at 0.1 to 1 million steps \
                 a second); shorten the run or enlarge dt_s",
                spec.duration_s, spec.dt_s
            ),
        ));
    }
    if let Some(hz) = spec.log_hz {
        f.positive("log_hz", hz)?;
    }
    Ok(())
}

/// `[water]`; `f` is the table.
fn water(f: &Fields, w: &WaterSpec) -> Result<Water, InputError> {
    Ok(Water {
        density_kgpm3: f.positive("density_kgpm3", w.density_kgpm3)?,
        gravity_mps2: f.positive("gravity_mps2", w.gravity_mps2)?,
    })
}

/// `[initial]`: the state at time 0 (at the origin, heading north, where the file gives no
/// position or heading); `f` is the table; `on_terrain` when the scenario names a terrain,
/// whose water then bounds the start.
fn initial_state(
    f: &Fields,
    i: &InitialSpec,
    model: &VehicleModel,
    on_terrain: bool,
) -> Result<VehicleState, InputError> {
    let (x, y, z, yaw) = (
        i.x_m.unwrap_or(0.0),
        i.y_m.unwrap_or(0.0),
        i.z_m.unwrap_or(0.0),
        i.yaw_deg.unwrap_or(0.0),
    );
    for (name, v) in [
        ("x_m", x),
        ("y_m", y),
        ("z_m", z),
        ("roll_deg", i.roll_deg),
        ("pitch_deg", i.pitch_deg),
        ("yaw_deg", yaw),
        ("u_mps", i.u_mps),
        ("v_mps", i.v_mps),
        ("w_mps", i.w_mps),
        ("p_degps", i.p_degps),
        ("q_degps", i.q_degps),
        ("r_degps", i.r_degps),
        ("rpm", i.rpm),
    ] {
        f.finite(name, v)?;
    }
    f.in_range("pitch_deg", i.pitch_deg, -90.0, 90.0, "deg")?;
    if !on_terrain {
        // On a terrain, the terrain's own water bounds the start (`dynasim_world::prepare`).
        for (name, v) in [("x_m", x), ("y_m", y), ("z_m", z)] {
            f.in_range(name, v, -MAX_START_M, MAX_START_M, "m")?;
        }
    }
    // The step guard's bounds (crate::guard): a start beyond them would stop at the first step.
    let (speed, rate) = (
        crate::guard::SPEED_LIMIT_MPS,
        crate::guard::RATE_LIMIT_RADPS.to_degrees(),
    );
    for (name, v, limit, unit) in [
        ("u_mps", i.u_mps, speed, "m/s"),
        ("v_mps", i.v_mps, speed, "m/s"),
        ("w_mps", i.w_mps, speed, "m/s"),
        ("p_degps", i.p_degps, rate, "deg/s"),
        ("q_degps", i.q_degps, rate, "deg/s"),
        ("r_degps", i.r_degps, rate, "deg/s"),
    ] {
        if v.abs() > limit {
            return Err(f.invalid(
                name,
                format!(
                    "{} {unit} is beyond the step guard's bound of ±{limit:.0} {unit}, more than \
                     any of these vehicles can reach",
                    crate::error::number(v)
                ),
            ));
        }
    }
    if i.rpm != 0.0 && model.group(groups::MAIN).is_none() {
        return Err(f.invalid(
            "rpm",
            format!(
                "vehicle `{}` has no `main` propeller group",
                model.spec.name
            ),
        ));
    }
    // The screws are started at this speed: no faster than they can turn.
    if let Some(main) = model.group(groups::MAIN) {
        let limit = main
            .iter()
            .map(|&k| model.actuators[k].limit)
            .fold(f64::INFINITY, f64::min);
        if i.rpm.abs() > limit {
            return Err(f.invalid(
                "rpm",
                format!(
                    "{} rpm is beyond the main screws' limit of ±{limit} rpm (vehicle `{}`)",
                    crate::error::number(i.rpm),
                    model.spec.name
                ),
            ));
        }
    }
    Ok(VehicleState {
        position_ned_m: DVec3::new(x, y, z),
        world_from_body: quat_from_euler_zyx(
            i.roll_deg.to_radians(),
            i.pitch_deg.to_radians(),
            yaw.to_radians(),
        ),
        nu: [
            i.u_mps,
            i.v_mps,
            i.w_mps,
            i.p_degps.to_radians(),
            i.q_degps.to_radians(),
            i.r_degps.to_radians(),
        ],
    })
}

/// The strongest current a scenario may give (m/s, steady part and each sigma): some 19 kn,
/// beyond the strongest tidal races.
pub const MAX_CURRENT_MPS: f64 = 10.0;

/// `[current]`: a steady current with optional Gauss–Markov variations seeded by `seed`;
/// `f` is the table.
fn current(f: &Fields, c: &CurrentSpec, seed: u64) -> Result<Current, InputError> {
    f.non_negative("speed_mps", c.speed_mps)?;
    f.at_most("speed_mps", c.speed_mps, MAX_CURRENT_MPS, "m/s")?;
    f.finite("direction_deg", c.direction_deg)?;
    if let Some(sigma) = c.speed_sigma_mps {
        f.at_most("speed_sigma_mps", sigma, MAX_CURRENT_MPS, "m/s")?;
    }
    let varies = c.speed_sigma_mps.is_some() || c.direction_sigma_deg.is_some();
    let tc = match (c.time_constant_s, varies) {
        (Some(t), _) => f.positive("time_constant_s", t)?,
        (None, true) => return Err(f.invalid(
            "time_constant_s",
            "a varying current (speed_sigma_mps or direction_sigma_deg) needs its correlation time",
        )),
        (None, false) => 1.0,
    };
    let gm = |field: &str, s: Option<f64>, to_si: f64| -> Result<_, InputError> {
        s.map(|s| {
            Ok(GaussMarkov {
                sigma: f.non_negative(field, s)? * to_si,
                time_constant_s: tc,
            })
        })
        .transpose()
    };
    Ok(Current::new(
        c.speed_mps,
        c.direction_deg.to_radians(),
        gm("speed_sigma_mps", c.speed_sigma_mps, 1.0)?,
        gm(
            "direction_sigma_deg",
            c.direction_sigma_deg,
            1f64.to_radians(),
        )?,
        seed,
    ))
}

/// `[[commands]]`, in time order within the run, resolved against the vehicle (`model`,
/// loaded from `vehicle_source` as [`catalog::resolve`] says) and the sensors; a
/// `mission_start` is checked as if started at `start`.
fn commands(
    f: &Fields,
    spec: &ScenarioSpec,
    (model, vehicle_source): (&VehicleModel, &str),
    start: DVec3,
) -> Result<Vec<TimedCommand>, InputError> {
    let mut tuning: Option<Tuning> = None;
    let sonar_names: Vec<String> = match &spec.sensors {
        Some(s) => s.sonar.iter().map(|s| s.name.clone()).collect(),
        None => crate::sensors::default_sonars()
            .into_iter()
            .map(|s| s.name)
            .collect(),
    };
    let mut commands = Vec::new();
    let mut last_at = f64::NEG_INFINITY;
    for (k, c) in spec.commands.iter().enumerate() {
        let cf = f.table(format!("commands[{k}]"));
        cf.non_negative("at_s", c.at_s)?;
        if c.at_s < last_at {
            return Err(cf.invalid(
                "at_s",
                format!(
                    "commands must be in time order: {} comes after {last_at}",
                    c.at_s
                ),
            ));
        }
        if c.at_s > spec.duration_s {
            return Err(cf.invalid(
                "at_s",
                format!(
                    "{} is after the end of the run (duration_s = {})",
                    c.at_s, spec.duration_s
                ),
            ));
        }
        last_at = c.at_s;
        let holds = resolve_holds(&cf, c, model)?;
        let tuned = if c.coefficients.is_empty() {
            None
        } else {
            let t = match tuning.as_mut() {
                Some(t) => t,
                None => tuning.insert(
                    Tuning::of_vehicle(vehicle_source, &model.spec.name, model.water)
                        .map_err(|e| cf.invalid("coefficients", e.to_string()))?,
                ),
            };
            let table = cf.table("coefficients");
            let mut tuned = None;
            for (key, &value) in &c.coefficients {
                let m = t.set(key, value).map_err(|e| match e {
                    InputError::Invalid { message, .. } => table.invalid(key, message),
                    other => table.invalid(key, other.to_string()),
                })?;
                tuned = Some(Box::new(m));
            }
            tuned
        };
        commands.push(TimedCommand {
            at_s: c.at_s,
            model: tuned,
            neutral: c.neutral,
            mission: operator::resolve_mission(&cf, c, &holds, model, start)?,
            mode: operator::resolve_mode(&cf, c, model)?,
            settings: resolve_command(&cf, c, model)?,
            holds,
            sonars: operator::resolve_sonars(&cf, c, &sonar_names)?,
            push: match &c.push {
                None => None,
                Some(p) => Some(check_push(&cf.table("push"), p)?),
            },
            recovery_start: match (c.recovery_start, &spec.recovery, &spec.platform) {
                (true, None, None) => {
                    return Err(cf.invalid(
                        "recovery_start",
                        "the scenario has no [platform] to be recovered into",
                    ))
                }
                (true, None, Some(_)) => {
                    if let Err(why) = crate::recovery::fly::Drive::of(model) {
                        return Err(cf.invalid(
                            "recovery_start",
                            format!("the recovery controller cannot fly it: {why}"),
                        ));
                    }
                    true
                }
                (on, _, _) => on,
            },
        });
    }
    Ok(commands)
}

/// The largest push force (N) or moment (N·m) a command may give: a thousand times what any
/// built-in vehicle's screws deliver, so a typo in the exponent is caught.
pub const MAX_PUSH: f64 = 1.0e6;

/// The longest push (s).
pub const MAX_PUSH_S: f64 = 86_400.0;

/// A `push` table checked: finite forces and moments within [`MAX_PUSH`], a duration above
/// zero and within [`MAX_PUSH_S`].
fn check_push(f: &Fields, p: &PushSpec) -> Result<PushSpec, InputError> {
    let names = [
        "surge_n", "sway_n", "heave_n", "roll_nm", "pitch_nm", "yaw_nm",
    ];
    for (name, v) in names.into_iter().zip(p.wrench()) {
        f.in_range(
            name,
            v,
            -MAX_PUSH,
            MAX_PUSH,
            if name.ends_with("nm") { "N·m" } else { "N" },
        )?;
    }
    f.positive("for_s", p.for_s)?;
    f.in_range("for_s", p.for_s, 0.0, MAX_PUSH_S, "s")?;
    Ok(*p)
}

/// `[mission]`: built once to validate (each run builds its own), and the vehicle able to
/// fly it.
fn check_mission(
    f: &Fields,
    m: &MissionSpec,
    model: &VehicleModel,
    start: DVec3,
) -> Result<(), InputError> {
    let k = model
        .kinematic
        .map_or(f64::INFINITY, |k| k.curvature_per_m_at_full_rudder);
    m.build(f.path(), start, k)?;
    m.sliding_mode_for(f.path(), model)?;
    let name = &model.spec.name;
    if m.autopilot.is_none() && model.spec.autopilot.is_none() {
        return Err(f.invalid(
            "mission.autopilot",
            format!("vehicle `{name}` has no [autopilot] gains; give them in [mission.autopilot]"),
        ));
    }
    for g in [groups::RUDDER, groups::STERN_PLANE, groups::MAIN] {
        if model.group(g).is_none() {
            return Err(f.invalid(
                "mission",
                format!("vehicle `{name}` has no `{g}` group for the autopilots"),
            ));
        }
    }
    if model.kinematic.is_none() {
        return Err(f.invalid("mission", format!("vehicle `{name}` has no [kinematic] table (its speed per rpm feeds the speed autopilot)")));
    }
    Ok(())
}

/// `[[obstacles]]`, `[sensors]` and `[avoider]`.
fn check_world(f: &Fields, spec: &ScenarioSpec) -> Result<(), InputError> {
    crate::limits::count_within(
        "obstacles",
        spec.obstacles.len(),
        crate::limits::MAX_OBSTACLES,
    )
    .map_err(|m| f.invalid("obstacles", m))?;
    for (k, o) in spec.obstacles.iter().enumerate() {
        o.validate(f.path(), k)?;
    }
    if let Some(s) = &spec.sensors {
        s.validate(f.path())?;
    }
    if let Some(a) = &spec.avoider {
        if spec.mission.is_none() {
            return Err(f.invalid(
                "avoider",
                "the avoider overrides a mission's path; add a [mission]",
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
        a.validate(f.path(), &names)?;
    }
    Ok(())
}
