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

/// Prints the report for the scenario's mission path (or for every method); for a recovery
/// study file, the plan of its first run.
pub fn print(path: &Path, all: bool) -> Result<()> {
    let text = dynasim_sim::files::read_toml_text(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
    let table: toml::Table = dynasim_sim::error::parse_toml(path, &text)?;
    if table.contains_key("runs_per_cell") {
        return print_study(path, &text);
    }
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

/// The recovery plan of a study's first run: its stages, curvature against the vehicle's limit
/// and the plan's own radius, curvature continuity, slope, and the speeds it asks for.
fn print_study(path: &Path, text: &str) -> Result<()> {
    use dynasim_sim::recovery::plan::plan;
    use dynasim_sim::recovery::study::Study;
    let study = Study::from_toml(path, text)?;
    let Some(id) = study.runs().first().copied() else {
        bail!("{}: the study has no runs", path.display());
    };
    let setup = study.setup(&id);
    let p = &setup.plan;
    let pl = plan(setup.start_m, setup.start_yaw_rad, p)
        .map_err(|e| anyhow::anyhow!("{}: run 0 cannot be planned: {e}", path.display()))?;
    let pts = &pl.points;
    let len = |a: usize, b: usize| -> f64 {
        pts[a..=b.min(pts.len() - 1)]
            .windows(2)
            .map(|w| (w[1].position_m - w[0].position_m).length())
            .sum()
    };
    let [s2, s3] = pl.stage_starts;
    let end = pts
        .iter()
        .position(|q| q.position_m.x >= 0.0)
        .unwrap_or(pts.len() - 1);
    let k_max = pts
        .iter()
        .map(|q| q.curvature_per_m.abs())
        .fold(0.0, f64::max);
    let dk_max = pts
        .windows(2)
        .map(|w| (w[1].curvature_per_m - w[0].curvature_per_m).abs())
        .fold(0.0, f64::max);
    let slope_max = pts
        .iter()
        .map(|q| (q.tangent.z / q.tangent.truncate().length()).atan().abs())
        .fold(0.0, f64::max);
    let vehicle_k = 1.0 / p.vehicle_radius_m;
    // A clothoid's curvature changes by sharpness × spacing from point to point; a jump well
    // beyond it is a break in the curvature.
    let sharpness = 1.0 / (p.turn_radius_m * p.clothoid_m);
    let g2 = dk_max <= 1.5 * sharpness * p.spacing_m;
    let pose = setup.platform.pose(0.0);
    let water = pts
        .iter()
        .map(|q| {
            let at = pose.to_world(q.position_m);
            (pose.point_velocity_ned_mps(at)
                + pose.world_from_platform() * (q.tangent * q.speed_mps))
                .length()
        })
        .fold(0.0, f64::max);
    println!(
        "{}: run 0 of cell 0 (refresh {} s, platform {} kn, radius {} m), from ({:.1}, {:.1}, {:.1}) m, heading {:.1}° relative",
        path.display(),
        id.cell.refresh_s,
        id.cell.platform_speed_kn,
        id.cell.radius_m,
        setup.start_m.x,
        setup.start_m.y,
        setup.start_m.z,
        setup.start_yaw_rad.to_degrees()
    );
    println!(
        "stages    1: {:.1} m (turn to the platform's heading, level), 2: {:.1} m (behind the recovery point, at its depth), 3: {:.1} m to the recovery point (straight, {} m spacing); {} points",
        len(0, s2),
        len(s2, s3),
        len(s3, end),
        p.final_spacing_m,
        pts.len()
    );
    println!(
        "curvature largest {k_max:.4} 1/m (radius {:.1} m) against the plan's {:.4} and the vehicle's {vehicle_k:.4} 1/m ({}); largest change between points {dk_max:.5} 1/m ({})",
        1.0 / k_max.max(1e-12),
        1.0 / p.turn_radius_m,
        if k_max <= vehicle_k * (1.0 + 1e-9) { "within" } else { "EXCEEDS the vehicle's" },
        if g2 { "G2: continuous, as clothoids change it" } else { "a JUMP in curvature" }
    );
    println!(
        "slope     steepest {:.1}° (limit {:.1}°)",
        slope_max.to_degrees(),
        p.max_slope_rad.to_degrees()
    );
    println!(
        "speeds    {:.2} m/s relative on the approach, {:.2} m/s at arrival; the most through the water {water:.2} m/s (the vehicle's top speed {:.2} m/s)",
        pts[0].speed_mps,
        pts[end].speed_mps,
        study.top_speed_mps()
    );
    Ok(())
}
