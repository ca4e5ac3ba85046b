//! Checks of input files, as `dynasim check` reports them (and the Python module's
//! `Scenario.check()`).

use dynasim_sim::Scenario;

/// `dynasim check`'s line for a scenario prepared in its world (`terrain`, if it names one).
pub fn scenario_check_line(s: &Scenario, terrain: Option<&dynasim_world::Terrain>) -> String {
    let world = match (&s.spec.terrain, terrain) {
        (Some(name), Some(_)) => format!(", terrain {name}"),
        _ => String::new(),
    };
    let mission = s.spec.mission.as_ref().map_or(String::new(), |m| {
        format!(", mission {:?} flown by {:?}", m.kind, m.law)
    });
    let recovery = s.spec.recovery.as_ref().map_or(String::new(), |r| {
        format!(", recovery into the platform's cage from t = {} s", r.at_s)
    });
    format!(
        "{}: ok: scenario, vehicle {} ({}), {} s at dt {} s, {} command steps, {} casualties{mission}{recovery}{world}",
        s.path.display(),
        s.model.spec.name,
        s.vehicle_source,
        s.spec.duration_s,
        s.spec.dt_s,
        s.commands.len(),
        s.casualties.len()
    )
}
