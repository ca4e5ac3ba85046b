//! `dynasim path-report`: a waypoint mission's path judged by Lekkas & Fossen §3.2's criteria.

use anyhow::{bail, Result};
use dynasim_sim::guidance::generate::{generate, report};
use dynasim_sim::mission::{MissionKind, PathMethodName, PathSpec};
use dynasim_sim::Scenario;
use glam::DVec3;
use std::path::Path;

const ALL: [PathMethodName; 7] = [
    PathMethodName::Straight,
    PathMethodName::Dubins,
    PathMethodName::Clothoid,
    PathMethodName::Chsi,
    PathMethodName::MonotoneChsi,
    PathMethodName::NaturalSpline,
    PathMethodName::BSpline,
];

/// Prints the report for the scenario's mission path (or for every method).
pub fn print(path: &Path, all: bool) -> Result<()> {
    let scenario = Scenario::load(path)?;
    let Some(mission) = &scenario.spec.mission else {
        bail!("{}: mission: the scenario has no mission", path.display())
    };
    if mission.kind != MissionKind::Waypoints {
        bail!(
            "{}: mission.kind: path-report needs a waypoints mission, this one is {:?}",
            path.display(),
            mission.kind
        );
    }
    let Some(k) = scenario
        .model
        .kinematic
        .map(|k| k.curvature_per_m_at_full_rudder)
    else {
        bail!(
            "{}: vehicle `{}` has no [kinematic] table to give its curvature limit",
            path.display(),
            scenario.model.spec.name
        )
    };
    let start = scenario.initial_state.position_ned_m;
    let mut waypoints: Vec<DVec3> = Vec::new();
    if mission.leg_from_start()
        && mission
            .waypoints
            .first()
            .is_some_and(|w| (DVec3::new(w.x_m, w.y_m, w.z_m) - start).length() > 1e-6)
    {
        waypoints.push(start);
    }
    waypoints.extend(
        mission
            .waypoints
            .iter()
            .map(|w| DVec3::new(w.x_m, w.y_m, w.z_m)),
    );
    let own = mission.path.unwrap_or(PathSpec {
        method: PathMethodName::Straight,
        radius_m: None,
        max_curvature_per_m: None,
        degree: None,
        spacing_m: 0.25,
    });
    let specs: Vec<PathSpec> = if all {
        ALL.iter()
            .map(|&m| {
                if m == own.method {
                    own
                } else {
                    PathSpec {
                        method: m,
                        radius_m: None,
                        max_curvature_per_m: None,
                        degree: None,
                        spacing_m: own.spacing_m,
                    }
                }
            })
            .collect()
    } else {
        vec![own]
    };
    println!(
        "{}: {} waypoints, vehicle {} (curvature limit {:.4} 1/m, turning radius {:.2} m)",
        path.display(),
        waypoints.len(),
        scenario.model.spec.name,
        k,
        1.0 / k
    );
    for spec in specs {
        let method = spec.method(path, k)?;
        println!();
        match generate(&waypoints, &method, spec.spacing_m) {
            Ok(sampled) => println!("{}", report(&waypoints, &method, &sampled, Some(k))),
            Err(e) => println!("{method:?}: cannot be made for these waypoints: {e}"),
        }
    }
    Ok(())
}
