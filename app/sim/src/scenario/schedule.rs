//! The scenario's schedule resolved against its vehicle: each `[[commands]]` entry into
//! actuator settings and hold changes, each `[[casualties]]` entry into the actuators it
//! strikes.

use super::{CasualtyKind, CasualtySpec, CommandSpec, Mode};
use crate::actuators::Casualty;
use crate::error::{Fields, InputError};
use crate::holds::{HoldChange, HoldChanges};
use crate::mission::MissionSpec;
use crate::vehicle::groups;
use crate::vehicle::{ActuatorKind, VehicleModel};

/// A resolved command: what changes at `at_s`, in the order [`crate::ScenarioRun::apply`]
/// carries it out.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimedCommand {
    /// When (s).
    pub at_s: f64,
    /// The vehicle with the command's coefficient edits (and every earlier command's), flown
    /// from now on; first of all.
    pub model: Option<Box<VehicleModel>>,
    /// Neutral first.
    pub neutral: bool,
    /// A mission stopped (before the settings) or started (after the holds).
    pub mission: Option<MissionChange>,
    /// The Dynamics box.
    pub mode: Option<Mode>,
    /// (actuator index, value).
    pub settings: Vec<(usize, f64)>,
    /// Hold modes switched at this time.
    pub holds: HoldChanges,
    /// Sonars switched, as (index in `[[sensors.sonar]]`, on); the world carries them out.
    pub sonars: Vec<(usize, bool)>,
    /// The `[recovery]` approach started now.
    pub recovery_start: bool,
    /// A push started now.
    pub push: Option<super::PushSpec>,
}

/// A mission started or stopped by a command.
#[derive(Debug, Clone, PartialEq)]
pub enum MissionChange {
    /// Fly this from where the vehicle is.
    Start(Box<MissionSpec>),
    /// Stop the mission.
    Stop,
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

/// Command keys and the vehicle group each drives.
pub const GROUP_KEYS: [(&str, &str); 6] = [
    ("rudder_deg", groups::RUDDER),
    ("stern_plane_deg", groups::STERN_PLANE),
    ("bow_plane_deg", groups::BOW_PLANE),
    ("rpm", groups::MAIN),
    ("lateral_rpm", groups::LATERAL),
    ("vertical_rpm", groups::VERTICAL),
];

/// The actuator settings of one command; `f` is its `[[commands]]` entry.
pub(super) fn resolve_command(
    f: &Fields,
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
        f.finite(key, v)?;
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
                return Err(f.invalid(
                    key,
                    format!(
                        "vehicle `{}` has no `{group}` actuator group",
                        model.spec.name
                    ),
                ))
            }
        }
    }
    let fins = f.table("fins_deg");
    for (name, &v) in &c.fins_deg {
        fins.finite(name, v)?;
        let i = actuator_of_kind(&fins, model, name, ActuatorKind::Fin)?;
        out.push((i, v.to_radians()));
    }
    let rpms = f.table("rpms");
    for (name, &v) in &c.rpms {
        rpms.finite(name, v)?;
        let i = actuator_of_kind(&rpms, model, name, ActuatorKind::Propeller)?;
        out.push((i, v));
    }
    Ok(out)
}

/// The hold changes of one command; `f` is its `[[commands]]` entry.
pub(super) fn resolve_holds(
    f: &Fields,
    c: &CommandSpec,
    model: &VehicleModel,
) -> Result<HoldChanges, InputError> {
    let pick = |flag: Option<bool>,
                value: Option<f64>,
                flag_name: &str,
                value_name: &str,
                to_si: f64|
     -> Result<Option<HoldChange>, InputError> {
        match (flag, value) {
            (Some(false), Some(_)) => Err(f.invalid(
                value_name,
                format!("contradicts {flag_name} = false: a held value switches the hold on"),
            )),
            (_, Some(v)) => Ok(Some(HoldChange::Value(f.finite(value_name, v)? * to_si))),
            (Some(true), None) => Ok(Some(HoldChange::Current)),
            (Some(false), None) => Ok(Some(HoldChange::Off)),
            (None, None) => Ok(None),
        }
    };
    let h = HoldChanges {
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
    check_holds_possible(f, &h, model)?;
    if let Some(d) = c.speed_mps {
        f.non_negative("speed_mps", d)?;
    }
    Ok(h)
}

/// Whether `model` has the autopilot gains and thrusters for the holds `h` switches on.
fn check_holds_possible(
    f: &Fields,
    h: &HoldChanges,
    model: &VehicleModel,
) -> Result<(), InputError> {
    let switches_on = [h.depth, h.course, h.speed]
        .iter()
        .any(|x| matches!(x, Some(HoldChange::Current | HoldChange::Value(_))));
    if switches_on && model.spec.autopilot.is_none() {
        return Err(f.invalid_table(format!(
            "vehicle `{}` has no [autopilot] gains for the hold modes",
            model.spec.name
        )));
    }
    if h.hover == Some(true) {
        let ok = model.spec.autopilot.is_some_and(|a| a.hover.is_some())
            && model.group(groups::LATERAL).is_some_and(|g| g.len() == 2)
            && model.group(groups::VERTICAL).is_some()
            && model.group(groups::MAIN).is_some();
        if !ok {
            return Err(f.invalid(
                "hover",
                format!("vehicle `{}` cannot hover: it needs [autopilot.hover] gains, a `lateral` group of two thrusters (forward, aft), a `vertical` and a `main` group", model.spec.name),
            ));
        }
    }
    Ok(())
}

/// The index of actuator `name`, which must be of `kind`; `f` names the table it is set in.
fn actuator_of_kind(
    f: &Fields,
    model: &VehicleModel,
    name: &str,
    kind: ActuatorKind,
) -> Result<usize, InputError> {
    match model.actuator_index(name) {
        Some(i) if model.actuators[i].kind == kind => Ok(i),
        _ => {
            let known: Vec<&str> = model
                .actuators
                .iter()
                .filter(|a| a.kind == kind)
                .map(|a| a.name.as_str())
                .collect();
            let word = match kind {
                ActuatorKind::Fin => "fin",
                ActuatorKind::Propeller => "propeller",
            };
            Err(f.invalid(
                name,
                format!(
                    "vehicle `{}` has no {word} named `{name}` (known: {})",
                    model.spec.name,
                    known.join(", ")
                ),
            ))
        }
    }
}

/// One casualty; `f` is its `[[casualties]]` entry.
pub(super) fn resolve_casualty(
    f: &Fields,
    c: &CasualtySpec,
    model: &VehicleModel,
    duration_s: f64,
) -> Result<TimedCasualty, InputError> {
    f.non_negative("at_s", c.at_s)?;
    if c.at_s > duration_s {
        return Err(f.invalid(
            "at_s",
            format!(
                "{} is after the end of the run (duration_s = {duration_s})",
                c.at_s
            ),
        ));
    }
    let actuators = struck_actuators(f, c, model)?;
    let kind = model.actuators[actuators[0]].kind;
    let limit = model.actuators[actuators[0]].limit;
    let casualty = match c.kind {
        CasualtyKind::Jammed => match kind {
            ActuatorKind::Fin => jammed_fin(f, c, limit)?,
            ActuatorKind::Propeller => jammed_propeller(f, c, limit)?,
        },
        CasualtyKind::Hardover => {
            let side = c
                .side
                .ok_or_else(|| f.invalid("side", "a hardover needs side = 1 or side = -1"))?;
            if side != 1.0 && side != -1.0 {
                return Err(f.invalid("side", format!("expected 1 or -1, got {side}")));
            }
            Casualty::Jammed(side * limit)
        }
        CasualtyKind::Reduced => {
            let e = c.effectiveness.ok_or_else(|| {
                f.invalid(
                    "effectiveness",
                    "a reduced actuator needs effectiveness in 0..=1",
                )
            })?;
            Casualty::Reduced(f.in_range("effectiveness", e, 0.0, 1.0, "")?)
        }
        CasualtyKind::Failed => Casualty::Failed,
    };
    Ok(TimedCasualty {
        at_s: c.at_s,
        actuators,
        casualty,
    })
}

/// The actuators a casualty strikes: one by name, or every member of a group.
fn struck_actuators(
    f: &Fields,
    c: &CasualtySpec,
    model: &VehicleModel,
) -> Result<Vec<usize>, InputError> {
    match (model.actuator_index(&c.actuator), model.group(&c.actuator)) {
        (Some(i), _) => Ok(vec![i]),
        (None, Some(g)) => Ok(g.to_vec()),
        (None, None) => {
            let names: Vec<&str> = model.actuators.iter().map(|a| a.name.as_str()).collect();
            Err(f.invalid(
                "actuator",
                format!(
                    "`{}` is neither an actuator nor a group of `{}` (actuators: {})",
                    c.actuator,
                    model.spec.name,
                    names.join(", ")
                ),
            ))
        }
    }
}

/// A fin jammed at `angle_deg`, within its `limit` (rad).
fn jammed_fin(f: &Fields, c: &CasualtySpec, limit: f64) -> Result<Casualty, InputError> {
    let a = c
        .angle_deg
        .ok_or_else(|| f.invalid("angle_deg", "a jammed fin needs the angle it is stuck at"))?;
    f.finite("angle_deg", a)?;
    if a.to_radians().abs() > limit + 1e-12 {
        return Err(f.invalid(
            "angle_deg",
            format!(
                "{a} deg is beyond the fin's limit of {} deg",
                limit.to_degrees()
            ),
        ));
    }
    Ok(Casualty::Jammed(a.to_radians()))
}

/// A propeller jammed at `rpm`, within its `limit` (rpm).
fn jammed_propeller(f: &Fields, c: &CasualtySpec, limit: f64) -> Result<Casualty, InputError> {
    let n = c
        .rpm
        .ok_or_else(|| f.invalid("rpm", "a jammed propeller needs the rpm it is stuck at"))?;
    f.finite("rpm", n)?;
    if n.abs() > limit {
        return Err(f.invalid("rpm", format!("{n} rpm is beyond the limit of {limit} rpm")));
    }
    Ok(Casualty::Jammed(n))
}
