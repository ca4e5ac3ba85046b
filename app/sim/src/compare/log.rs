//! A measured run as dynasim reads it: the columns of a log (dynasim's own CSV, or a foreign
//! log through a map file naming its columns, units and frame), checked row by row, turned
//! into SI quantities in the NED world frame and the FRD body frame.

use super::table::Columns;
use crate::error::InputError;
use crate::vehicle::{ActuatorKind, VehicleModel};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a quantity is, for its units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Time.
    Time,
    /// A length or position.
    Length,
    /// A linear speed.
    Speed,
    /// An angle (attitude, a fin).
    Angle,
    /// An angular rate.
    Rate,
    /// A screw's or thruster's speed.
    Spin,
}

impl Kind {
    /// Its units and the factor each takes to SI (s, m, m/s, rad, rad/s, rpm).
    pub fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            Kind::Time => &[
                ("s", 1.0),
                ("ms", 1e-3),
                ("us", 1e-6),
                ("ns", 1e-9),
                ("min", 60.0),
                ("h", 3600.0),
            ],
            Kind::Length => &[
                ("m", 1.0),
                ("cm", 0.01),
                ("mm", 0.001),
                ("km", 1000.0),
                ("ft", 0.3048),
            ],
            Kind::Speed => &[
                ("m/s", 1.0),
                ("cm/s", 0.01),
                ("mm/s", 0.001),
                ("km/h", 1.0 / 3.6),
                ("kn", 1852.0 / 3600.0),
                ("ft/s", 0.3048),
            ],
            Kind::Angle => &[("rad", 1.0), ("deg", std::f64::consts::PI / 180.0)],
            Kind::Rate => &[("rad/s", 1.0), ("deg/s", std::f64::consts::PI / 180.0)],
            Kind::Spin => &[
                ("rpm", 1.0),
                ("rps", 60.0),
                ("rad/s", 60.0 / std::f64::consts::TAU),
            ],
        }
    }

    /// The factor of `unit` to SI, or an error listing the units of this kind.
    fn factor(self, unit: &str) -> Result<f64, String> {
        self.units()
            .iter()
            .find(|(u, _)| *u == unit)
            .map(|(_, f)| *f)
            .ok_or_else(|| {
                let names: Vec<&str> = self.units().iter().map(|(u, _)| *u).collect();
                format!(
                    "unit `{}` is not one for {}; expected one of {}",
                    crate::error::shown(unit),
                    self.what(),
                    names.join(", ")
                )
            })
    }

    /// The largest magnitude a log's value of this kind may have in SI: beyond it the number
    /// is no measurement of a vehicle (and its squares would overflow the figures).
    pub fn bound(self) -> f64 {
        match self {
            Kind::Time => f64::MAX,
            Kind::Length => 1e8,
            Kind::Speed => 1e3,
            Kind::Angle => 1e6,
            Kind::Rate => 1e3,
            Kind::Spin => 1e6,
        }
    }

    fn si_unit(self) -> &'static str {
        match self {
            Kind::Time => "s",
            Kind::Length => "m",
            Kind::Speed => "m/s",
            Kind::Angle => "rad",
            Kind::Rate => "rad/s",
            Kind::Spin => "rpm",
        }
    }

    fn what(self) -> &'static str {
        match self {
            Kind::Time => "a time",
            Kind::Length => "a length",
            Kind::Speed => "a speed",
            Kind::Angle => "an angle",
            Kind::Rate => "an angular rate",
            Kind::Spin => "a screw's speed",
        }
    }
}

/// The state channels a log can hold, in dynasim's CSV names and order: NED position,
/// ZYX Euler angles, body velocities (FRD).
pub const CHANNELS: [(&str, &str, Kind); 12] = [
    ("x_m", "m", Kind::Length),
    ("y_m", "m", Kind::Length),
    ("z_m", "m", Kind::Length),
    ("roll_rad", "rad", Kind::Angle),
    ("pitch_rad", "rad", Kind::Angle),
    ("yaw_rad", "rad", Kind::Angle),
    ("u_mps", "m/s", Kind::Speed),
    ("v_mps", "m/s", Kind::Speed),
    ("w_mps", "m/s", Kind::Speed),
    ("p_radps", "rad/s", Kind::Rate),
    ("q_radps", "rad/s", Kind::Rate),
    ("r_radps", "rad/s", Kind::Rate),
];

/// The current's columns (NED, m/s).
pub const CURRENT: [&str; 2] = ["current_n_mps", "current_e_mps"];

/// Which interval a logged command acted over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Timing {
    /// From its row to the next (a command logged when it was sent).
    #[default]
    HeldFrom,
    /// Over the interval that ends at its row (dynasim's CSV: a row is written after the step
    /// its commands drove).
    HeldUntil,
}

/// The frames a log's numbers are in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Frame {
    /// x north, y east, z down; body x forward, y starboard, z down (dynasim's).
    #[default]
    Ned,
    /// x east, y north, z up; body x forward, y port, z up (ROS REP 103): yaw from east
    /// anticlockwise, pitch nose-up positive.
    Enu,
}

/// One column of a foreign log: its name, its unit, and a linear correction `scale · value +
/// offset` (in the unit given) for a sign or a bias.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnMap {
    /// The column's name in the log's header.
    pub column: String,
    /// Its unit ([`Kind::units`]).
    pub unit: String,
    /// Multiplies the value (−1 flips a sign convention).
    #[serde(default = "one")]
    pub scale: f64,
    /// Added after the scale (in the column's unit).
    #[serde(default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

/// A value held fixed: an actuator the log does not have, or a state it does not start with.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedValue {
    /// The value.
    pub value: f64,
    /// Its unit.
    pub unit: String,
}

/// A map file: how to read a foreign log.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogMap {
    /// The time column.
    pub time: ColumnMap,
    /// The frames its positions, attitudes and velocities are in.
    #[serde(default)]
    pub frame: Frame,
    /// Which interval a logged command acted over (default `held-from`).
    #[serde(default)]
    pub commands: Timing,
    /// The largest gap between rows (s); default ten times the median interval.
    #[serde(default)]
    pub max_gap_s: Option<f64>,
    /// Dynasim's channel ([`CHANNELS`], [`CURRENT`]) → the log's column.
    #[serde(default)]
    pub columns: BTreeMap<String, ColumnMap>,
    /// The initial value of a channel the log does not have.
    #[serde(default)]
    pub initial: BTreeMap<String, FixedValue>,
    /// An actuator or group (`rudder`, `group:rudder`) → the log's column of its command.
    #[serde(default)]
    pub actuators: BTreeMap<String, ColumnMap>,
    /// An actuator or group the log does not have, held at a value.
    #[serde(default)]
    pub fixed: BTreeMap<String, FixedValue>,
}

impl LogMap {
    /// Reads a map file.
    pub fn load(path: &Path) -> Result<LogMap, InputError> {
        let text = crate::files::read_toml_text(path).map_err(|source| InputError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        crate::error::parse_toml(path, &text)
    }
}

/// A command input of the replay: the actuators it moves and its value at each row.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandTrace {
    /// Its name (an actuator, or `group:NAME`).
    pub name: String,
    /// The actuators (indices into the vehicle's).
    pub members: Vec<usize>,
    /// Its value at each row (rad for fins, rpm for screws).
    pub values: Vec<f64>,
}

/// A measured run, in SI, NED and FRD.
#[derive(Debug, Clone, PartialEq)]
pub struct Log {
    /// The file.
    pub path: PathBuf,
    /// Each row's time (s), strictly increasing.
    pub t_s: Vec<f64>,
    /// Each [`CHANNELS`] entry's values, where the log has it.
    pub channels: Vec<Option<Vec<f64>>>,
    /// The initial state, [`CHANNELS`] order.
    pub initial: [f64; 12],
    /// The commands, every actuator covered once.
    pub commands: Vec<CommandTrace>,
    /// Actuators held at a value (members, value).
    pub fixed: Vec<(Vec<usize>, f64)>,
    /// Each actuator's actual value at the first row, where the log has it (dynasim's CSV).
    pub actual0: Vec<Option<f64>>,
    /// The current (north, east; m/s) at each row, where the log has it.
    pub current_ned_mps: Option<(Vec<f64>, Vec<f64>)>,
    /// Which interval a command acted over.
    pub timing: Timing,
    /// Whether it is dynasim's own CSV (no map).
    pub own: bool,
}

/// The actuator or group named `name` in `model`: its members.
fn members(model: &VehicleModel, name: &str) -> Option<Vec<usize>> {
    if let Some(g) = name.strip_prefix("group:") {
        return model.group(g).map(<[usize]>::to_vec);
    }
    if let Some(i) = model.actuators.iter().position(|a| a.name == name) {
        return Some(vec![i]);
    }
    model.group(name).map(<[usize]>::to_vec)
}

fn actuator_kind(model: &VehicleModel, i: usize) -> Kind {
    match model.actuators[i].kind {
        ActuatorKind::Fin => Kind::Angle,
        ActuatorKind::Propeller => Kind::Spin,
    }
}

/// dynasim's CSV columns of actuator `i`: (actual, command).
fn own_actuator_columns(model: &VehicleModel, i: usize) -> (String, String) {
    let a = &model.actuators[i];
    match a.kind {
        ActuatorKind::Fin => (
            format!("fin_{}_rad", a.name),
            format!("fin_{}_cmd_rad", a.name),
        ),
        ActuatorKind::Propeller => (format!("{}_rpm", a.name), format!("{}_cmd_rpm", a.name)),
    }
}

/// The columns a log must have: for dynasim's CSV (`map` `None`), its own names for `model`;
/// otherwise the map's.
pub fn wanted(model: &VehicleModel, map: Option<&LogMap>) -> Vec<String> {
    match map {
        None => {
            let mut w = vec!["t_s".to_string()];
            w.extend(CHANNELS.iter().map(|c| c.0.to_string()));
            for i in 0..model.actuators.len() {
                let (actual, cmd) = own_actuator_columns(model, i);
                w.push(actual);
                w.push(cmd);
            }
            w.extend(CURRENT.iter().map(|c| c.to_string()));
            w
        }
        Some(m) => {
            let mut w = vec![m.time.column.clone()];
            w.extend(m.columns.values().map(|c| c.column.clone()));
            w.extend(m.actuators.values().map(|c| c.column.clone()));
            w.sort();
            w.dedup();
            w
        }
    }
}

impl Log {
    /// The log in `cols` (read with [`wanted`]'s columns) for `model`, through `map` (or
    /// dynasim's own names).
    pub fn build(
        cols: &Columns,
        model: &VehicleModel,
        map: Option<&LogMap>,
        map_path: Option<&Path>,
    ) -> Result<Log, InputError> {
        let path = cols.path.clone();
        let rows = cols.rows();
        if rows < 2 {
            return Err(InputError::invalid(
                &path,
                "rows",
                format!("the log has {rows} row(s); a replay needs at least two"),
            ));
        }
        let mpath = map_path.unwrap_or(&path).to_path_buf();
        let map_err = |field: String, message: String| InputError::invalid(&mpath, field, message);
        // A column in SI: its values × the unit's factor, after scale and offset.
        let column_si = |c: &ColumnMap, kind: Kind, field: &str| -> Result<Vec<f64>, InputError> {
            let f = kind
                .factor(&c.unit)
                .map_err(|m| map_err(format!("{field}.unit"), m))?;
            for (name, v) in [("scale", c.scale), ("offset", c.offset)] {
                if !v.is_finite() {
                    return Err(map_err(
                        format!("{field}.{name}"),
                        format!("expected a finite number, got {v}"),
                    ));
                }
            }
            let data = cols.get(&c.column).ok_or_else(|| cols.missing(&c.column))?;
            let mut out = Vec::with_capacity(data.len());
            for (k, v) in data.iter().enumerate() {
                let si = (c.scale * v + c.offset) * f;
                if si.is_nan() || si.abs() > kind.bound() {
                    return Err(cols.cell_error(
                        k,
                        &c.column,
                        format!(
                            "{} {} is {} {} in SI, beyond what {} of a vehicle can be (at most {:e} {})",
                            crate::error::number(*v),
                            c.unit,
                            crate::error::number(si),
                            kind.si_unit(),
                            kind.what(),
                            kind.bound(),
                            kind.si_unit()
                        ),
                    ));
                }
                out.push(si);
            }
            Ok(out)
        };
        let own = map.is_none();
        let identity = |name: &str, unit: &str| ColumnMap {
            column: name.to_string(),
            unit: unit.to_string(),
            scale: 1.0,
            offset: 0.0,
        };
        // Time.
        let time_map = map.map_or_else(|| identity("t_s", "s"), |m| m.time.clone());
        let t_s = column_si(&time_map, Kind::Time, "time")?;
        check_time(cols, &time_map.column, &t_s, map.and_then(|m| m.max_gap_s))?;
        // The state channels.
        let mut channels: Vec<Option<Vec<f64>>> = vec![None; CHANNELS.len()];
        let mut current: [Option<Vec<f64>>; 2] = [None, None];
        if let Some(m) = map {
            for (key, c) in &m.columns {
                let field = format!("columns.{key}");
                if let Some(k) = CHANNELS.iter().position(|ch| ch.0 == key) {
                    channels[k] = Some(column_si(c, CHANNELS[k].2, &field)?);
                } else if let Some(k) = CURRENT.iter().position(|ch| ch == key) {
                    current[k] = Some(column_si(c, Kind::Speed, &field)?);
                } else {
                    let names: Vec<&str> = CHANNELS.iter().map(|c| c.0).chain(CURRENT).collect();
                    return Err(map_err(
                        field,
                        format!(
                            "not a quantity dynasim compares; expected one of {}",
                            names.join(", ")
                        ),
                    ));
                }
            }
            if m.frame == Frame::Enu {
                to_ned(&mut channels);
            }
        } else {
            for (k, ch) in CHANNELS.iter().enumerate() {
                channels[k] = Some(column_si(&identity(ch.0, ch.1), ch.2, ch.0)?);
            }
            for (k, name) in CURRENT.iter().enumerate() {
                current[k] = Some(column_si(&identity(name, "m/s"), Kind::Speed, name)?);
            }
        }
        // The initial state: the first row, or the map's `initial`.
        let mut initial = [0.0; 12];
        let mut from_map = vec![false; 12];
        if let Some(m) = map {
            for (key, v) in &m.initial {
                let field = format!("initial.{key}");
                let k = CHANNELS.iter().position(|ch| ch.0 == key).ok_or_else(|| {
                    map_err(field.clone(), "not a state channel (x_m … r_radps)".into())
                })?;
                if channels[k].is_some() {
                    return Err(map_err(
                        field,
                        format!(
                            "the log has {key} (columns.{key}): its first row is the initial value"
                        ),
                    ));
                }
                let f = CHANNELS[k]
                    .2
                    .factor(&v.unit)
                    .map_err(|e| map_err(format!("{field}.unit"), e))?;
                initial[k] = bounded(v.value * f, CHANNELS[k].2)
                    .map_err(|e| map_err(format!("{field}.value"), e))?;
                from_map[k] = true;
            }
            if m.frame == Frame::Enu {
                initial_to_ned(&mut initial, &from_map);
                from_map.swap(0, 1);
            }
        }
        let mut absent = Vec::new();
        for k in 0..12 {
            match (&channels[k], from_map[k]) {
                (Some(v), _) => initial[k] = v[0],
                (None, true) => {}
                (None, false) => absent.push(CHANNELS[k].0),
            }
        }
        if !absent.is_empty() {
            return Err(map_err(
                "initial".into(),
                format!(
                    "the log has no {} and the map gives no initial value for them (add a column under [columns] or a value under [initial], e.g. initial.{} = {{ value = 0.0, unit = \"{}\" }})",
                    absent.join(", "),
                    absent[0],
                    CHANNELS.iter().find(|c| c.0 == absent[0]).map_or("", |c| c.1)
                ),
            ));
        }
        // The commands: every actuator once.
        let n = model.actuators.len();
        let mut covered: Vec<Option<String>> = vec![None; n];
        let mut commands = Vec::new();
        let mut fixed = Vec::new();
        let mut actual0 = vec![None; n];
        let mut cover = |name: &str, m: &[usize], field: &str| -> Result<(), InputError> {
            for &i in m {
                if let Some(prev) = &covered[i] {
                    return Err(map_err(
                        field.to_string(),
                        format!(
                            "actuator `{}` is already given by {prev}",
                            model.actuators[i].name
                        ),
                    ));
                }
                covered[i] = Some(name.to_string());
            }
            Ok(())
        };
        match map {
            None => {
                for i in 0..n {
                    let (actual, cmd) = own_actuator_columns(model, i);
                    let kind = actuator_kind(model, i);
                    let unit = if kind == Kind::Angle { "rad" } else { "rpm" };
                    let values = column_si(&identity(&cmd, unit), kind, &cmd)?;
                    actual0[i] = Some(column_si(&identity(&actual, unit), kind, &actual)?[0]);
                    commands.push(CommandTrace {
                        name: model.actuators[i].name.clone(),
                        members: vec![i],
                        values,
                    });
                    covered[i] = Some(cmd);
                }
            }
            Some(m) => {
                for (key, c) in &m.actuators {
                    let field = format!("actuators.{key}");
                    let mem = members(model, key)
                        .ok_or_else(|| unknown_actuator(model, &mpath, &field, key))?;
                    cover(key, &mem, &field)?;
                    let values = column_si(c, actuator_kind(model, mem[0]), &field)?;
                    commands.push(CommandTrace {
                        name: key.clone(),
                        members: mem,
                        values,
                    });
                }
                for (key, v) in &m.fixed {
                    let field = format!("fixed.{key}");
                    let mem = members(model, key)
                        .ok_or_else(|| unknown_actuator(model, &mpath, &field, key))?;
                    cover(key, &mem, &field)?;
                    let f = actuator_kind(model, mem[0])
                        .factor(&v.unit)
                        .map_err(|e| map_err(format!("{field}.unit"), e))?;
                    let si = bounded(v.value * f, actuator_kind(model, mem[0]))
                        .map_err(|e| map_err(format!("{field}.value"), e))?;
                    fixed.push((mem, si));
                }
                let missing: Vec<&str> = (0..n)
                    .filter(|&i| covered[i].is_none())
                    .map(|i| model.actuators[i].name.as_str())
                    .collect();
                if !missing.is_empty() {
                    return Err(map_err(
                        "actuators".into(),
                        format!(
                            "vehicle `{}` has actuators the map gives no command for: {}; give each (or its group) a column under [actuators] or a value under [fixed]",
                            model.spec.name,
                            missing.join(", ")
                        ),
                    ));
                }
            }
        }
        let current_ned_mps = match current {
            [Some(n), Some(e)] => Some((n, e)),
            [None, None] => None,
            _ => {
                return Err(map_err(
                    "columns".into(),
                    "the current needs both current_n_mps and current_e_mps, or neither".into(),
                ))
            }
        };
        Ok(Log {
            path,
            t_s,
            channels,
            initial,
            commands,
            fixed,
            actual0,
            current_ned_mps,
            timing: map.map_or(Timing::HeldUntil, |m| m.commands),
            own,
        })
    }

    /// Rows.
    pub fn rows(&self) -> usize {
        self.t_s.len()
    }
}

/// `si` if within `kind`'s bound, or why not.
fn bounded(si: f64, kind: Kind) -> Result<f64, String> {
    if si.abs() <= kind.bound() {
        Ok(si)
    } else {
        Err(format!(
            "expected a finite number of at most {:e} {} in SI, got {}",
            kind.bound(),
            kind.si_unit(),
            crate::error::number(si)
        ))
    }
}

fn unknown_actuator(model: &VehicleModel, path: &Path, field: &str, key: &str) -> InputError {
    let mut names: Vec<String> = model.actuators.iter().map(|a| a.name.clone()).collect();
    names.extend(model.groups.iter().map(|(g, _)| format!("group:{g}")));
    InputError::invalid(
        path,
        field,
        format!(
            "`{}` is no actuator or group of vehicle `{}`; expected one of {}",
            crate::error::shown(key),
            model.spec.name,
            names.join(", ")
        ),
    )
}

/// Checks the time column: strictly increasing, without a gap over `max_gap_s` (default ten
/// times the median interval).
fn check_time(
    cols: &Columns,
    column: &str,
    t: &[f64],
    max_gap_s: Option<f64>,
) -> Result<(), InputError> {
    for k in 1..t.len() {
        if t[k] <= t[k - 1] {
            return Err(cols.cell_error(
                k,
                column,
                format!(
                    "time {} is not after the row before's {}: the rows must be in time order, each later than the last",
                    crate::error::number(t[k]),
                    crate::error::number(t[k - 1])
                ),
            ));
        }
    }
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    let limit = match max_gap_s {
        Some(g) if g.is_finite() && g > 0.0 => g,
        Some(g) => {
            return Err(InputError::invalid(
                &cols.path,
                "max_gap_s",
                format!("expected a time above 0 s, got {g}"),
            ))
        }
        None => 10.0 * median,
    };
    for k in 1..t.len() {
        let gap = t[k] - t[k - 1];
        if gap > limit {
            return Err(cols.cell_error(
                k,
                column,
                format!(
                    "a gap of {gap:.3} s since the row before (the log's interval is {median:.3} s; at most {limit:.3} s is allowed: a map's max_gap_s sets it)"
                ),
            ));
        }
    }
    Ok(())
}

/// ENU positions, attitudes and FLU velocities to NED and FRD, in place.
fn to_ned(ch: &mut [Option<Vec<f64>>]) {
    // Position: north = y, east = x, down = −z.
    ch.swap(0, 1);
    let neg = |v: &mut Option<Vec<f64>>| {
        if let Some(v) = v {
            v.iter_mut().for_each(|x| *x = -*x);
        }
    };
    neg(&mut ch[2]);
    neg(&mut ch[4]); // pitch nose-up → nose-down positive
    if let Some(yaw) = &mut ch[5] {
        yaw.iter_mut()
            .for_each(|x| *x = std::f64::consts::FRAC_PI_2 - *x);
    }
    // FLU → FRD: v, w, q, r change sign.
    for k in [7, 8, 10, 11] {
        neg(&mut ch[k]);
    }
}

/// [`to_ned`] for the map's initial values (those given there).
fn initial_to_ned(x: &mut [f64; 12], given: &[bool]) {
    let mut ch: Vec<Option<Vec<f64>>> = (0..12).map(|k| given[k].then(|| vec![x[k]])).collect();
    to_ned(&mut ch);
    for k in 0..12 {
        if let Some(v) = &ch[k] {
            x[k] = v[0];
        }
    }
}
