//! Checks of input files, as `dynasim check` reports them (and the Python module's
//! `Scenario.check()`).

use anyhow::{bail, Result};
use dynasim_sim::environment::Water;
use dynasim_sim::{Scenario, VehicleModel};
use std::path::Path;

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
    let navigation = s.spec.navigation.as_ref().map_or(String::new(), |n| {
        use dynasim_sim::navigation::spec::FilterKind;
        match n.filter {
            FilterKind::Ekf => format!(", guidance on navigation: {}", n.describe()),
            // The rule starts with the approach; before it, the truth.
            FilterKind::Reset => format!(", the approach on navigation: {}", n.describe()),
        }
    });
    format!(
        "{}: ok: scenario, vehicle {} ({}), {} s at dt {} s, {} command steps, {} casualties{mission}{recovery}{navigation}{world}",
        s.path.display(),
        s.model.spec.name,
        s.vehicle_source,
        s.spec.duration_s,
        s.spec.dt_s,
        s.commands.len(),
        s.casualties.len()
    )
}

/// Checks one file, a scenario (it names a `vehicle`), a vehicle file (it has `[mass]`) or a
/// recovery study (it has `runs_per_cell`), and returns `dynasim check`'s line for it.
pub fn check_file(path: &Path) -> Result<String> {
    let text = dynasim_sim::files::read_toml_text(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
    let table: toml::Table = dynasim_sim::error::parse_toml(path, &text)?;
    if table.contains_key("runs_per_cell") {
        let study = dynasim_sim::recovery::Study::from_toml(path, &text)?;
        let runs = study.runs();
        // Planning every start is cheap for a study of thousands of runs; past that, the first.
        const PLAN_CHECKED: usize = 10_000;
        let planned = runs
            .iter()
            .take(PLAN_CHECKED)
            .filter(|id| {
                let s = study.setup(id);
                dynasim_sim::recovery::plan::plan(s.start_m, s.start_yaw_rad, &s.plan).is_ok()
            })
            .count();
        let of = if runs.len() > PLAN_CHECKED {
            format!("{planned} of the first {PLAN_CHECKED}")
        } else {
            format!("{planned} of them")
        };
        Ok(format!(
            "{}: ok: recovery study \"{}\", vehicle {}, {} cells x {} runs = {} runs, {of} plannable from their starts, navigation: {}",
            path.display(),
            study.spec.name,
            study.model.spec.name,
            study.cells().len(),
            study.spec.runs_per_cell,
            runs.len(),
            study.spec.navigation.describe_in_study(),
        ))
    } else if table.contains_key("vehicle") {
        let mut s = Scenario::from_toml(path, &text)?;
        let terrain = dynasim_world::prepare(&mut s)?;
        Ok(scenario_check_line(&s, terrain.as_ref()))
    } else if table.contains_key("mass") {
        let v = VehicleModel::from_toml(path, &text, Water::default())?;
        Ok(format!(
            "{}: ok: vehicle {}, {} actuators, {} hydrodynamic terms, {} cross-flow strips",
            path.display(),
            v.spec.name,
            v.actuators.len(),
            v.terms.len(),
            v.strips.len()
        ))
    } else {
        bail!(
            "{}: neither a scenario (no `vehicle` field), a vehicle file (no [mass] table) nor a recovery study (no `runs_per_cell`)",
            path.display()
        );
    }
}
