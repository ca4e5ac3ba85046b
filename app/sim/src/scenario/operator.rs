//! The console's operations in a `[[commands]]` entry, resolved against the vehicle and the
//! sensors: `mission_start`, `mission_stop`, `neutral`, `mode` and `sonars` (Magrino 1991,
//! App. C: the Control Panel's mission and Neutral buttons, the Dynamics box, the Sonar
//! panel's boxes).

use super::schedule::MissionChange;
use super::{check_mission, CommandSpec, Mode};
use crate::error::{Fields, InputError};
use crate::holds::HoldChanges;
use crate::vehicle::VehicleModel;
use glam::DVec3;

/// The mission change of one command; `f` is its `[[commands]]` entry, `start` where the
/// vehicle starts (a mission is checked as if started there; it is built again where the
/// vehicle is when the command acts).
pub(super) fn resolve_mission(
    f: &Fields,
    c: &CommandSpec,
    holds: &HoldChanges,
    model: &VehicleModel,
    start: DVec3,
) -> Result<Option<MissionChange>, InputError> {
    let Some(m) = &c.mission_start else {
        return Ok(c.mission_stop.then_some(MissionChange::Stop));
    };
    if c.mission_stop {
        return Err(f.invalid(
            "mission_stop",
            "contradicts mission_start: give one or the other",
        ));
    }
    if *holds != HoldChanges::default() {
        return Err(f.invalid(
            "mission_start",
            "a mission ends every hold; switch the holds in another command",
        ));
    }
    let field = f.name("mission_start");
    check_mission(&Fields::new(f.path()), m, model, start)
        .map_err(|e| renamed(e, "mission", &field))?;
    Ok(Some(MissionChange::Start(Box::new(m.clone()))))
}

/// `e` with a field path that starts with `from` (a `[mission]` table's) starting with `to`
/// instead (the command's `mission_start`).
fn renamed(e: InputError, from: &str, to: &str) -> InputError {
    match e {
        InputError::Invalid {
            path,
            field,
            message,
        } => {
            let field = match field.strip_prefix(from) {
                Some(rest) if rest.is_empty() || rest.starts_with('.') => format!("{to}{rest}"),
                _ => field,
            };
            InputError::Invalid {
                path,
                field,
                message,
            }
        }
        other => other,
    }
}

/// The mode switch of one command: kinematic mode needs the vehicle's `[kinematic]` table.
pub(super) fn resolve_mode(
    f: &Fields,
    c: &CommandSpec,
    model: &VehicleModel,
) -> Result<Option<Mode>, InputError> {
    if c.mode == Some(Mode::Kinematic) && model.kinematic.is_none() {
        return Err(f.invalid(
            "mode",
            format!(
                "vehicle `{}` has no kinematic calibration (a [kinematic] table in its vehicle \
                 file): it cannot run in kinematic mode",
                model.spec.name
            ),
        ));
    }
    Ok(c.mode)
}

/// The sonar switches of one command, by index into `names` (the scenario's sonars, in
/// order).
pub(super) fn resolve_sonars(
    f: &Fields,
    c: &CommandSpec,
    names: &[String],
) -> Result<Vec<(usize, bool)>, InputError> {
    let sf = f.table("sonars");
    c.sonars
        .iter()
        .map(|(name, &on)| match names.iter().position(|n| n == name) {
            Some(i) => Ok((i, on)),
            None => Err(sf.invalid(
                name,
                format!("no sonar named `{name}` (known: {})", names.join(", ")),
            )),
        })
        .collect()
}
