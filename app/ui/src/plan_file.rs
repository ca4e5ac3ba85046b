//! A planned mission written as a scenario file that `dynasim run` accepts: the session's
//! scenario (vehicle, terrain, step, seed, sensors, obstacles, current) with the vehicle
//! starting where it is now and the planned mission in `[mission]`.

use dynasim_sim::mission::MissionSpec;
use dynasim_sim::vehicle::groups;
use dynasim_sim::Scenario;
use dynasim_world::WorldRun;
use std::path::Path;

/// The scenario text of `mission` flown from where `w`'s vehicle is, in the session of
/// `start`.
pub fn scenario_text(
    start: &Scenario,
    w: &WorldRun,
    mission: MissionSpec,
) -> Result<String, String> {
    let mut spec = start.spec.clone();
    let sim = &w.run.sim;
    let s = &sim.state;
    let (roll, pitch, yaw) = sim.euler_rad();
    let p = s.position_ned_m;
    spec.initial.x_m = Some(p.x);
    spec.initial.y_m = Some(p.y);
    spec.initial.z_m = Some(p.z);
    spec.initial.roll_deg = roll.to_degrees();
    spec.initial.pitch_deg = pitch.to_degrees();
    spec.initial.yaw_deg = Some(yaw.to_degrees());
    spec.initial.u_mps = s.nu[0];
    spec.initial.v_mps = s.nu[1];
    spec.initial.w_mps = s.nu[2];
    spec.initial.p_degps = s.nu[3].to_degrees();
    spec.initial.q_degps = s.nu[4].to_degrees();
    spec.initial.r_degps = s.nu[5].to_degrees();
    spec.initial.rpm = w
        .run
        .sim
        .model
        .group(groups::MAIN)
        .and_then(|g| g.first())
        .map_or(0.0, |&i| sim.actuators.actuators[i].actual);
    spec.commands.clear();
    spec.casualties.clear();
    // Long enough to fly the plan at its slowest speed, and some.
    let mut from = p;
    let mut t = 0.0;
    for wp in &mission.waypoints {
        let to = glam::DVec3::new(wp.x_m, wp.y_m, wp.z_m);
        t += from.distance(to) / wp.speed_mps.unwrap_or(mission.speed_mps).max(0.05);
        from = to;
    }
    spec.duration_s = (1.5 * t + 30.0).ceil();
    spec.mission = Some(mission);
    // Files the session's scenario named relative to itself, named so they are found from
    // anywhere.
    let base = start.path.parent().unwrap_or(Path::new("."));
    if start.vehicle_source != "built-in" {
        spec.vehicle = absolute(base, &spec.vehicle);
    }
    if let Some(t) = &spec.terrain {
        if !matches!(t.as_str(), "pool" | "harbor" | "bay") {
            spec.terrain = Some(absolute(base, t));
        }
    }
    let body = toml::to_string(&spec).map_err(|e| format!("the plan cannot be written: {e}"))?;
    Ok(format!(
        "# A mission planned in dynasim's Mission Planner, flown from where the vehicle was\n\
         # at t = {:.2} s of the session (`dynasim run` this file).\n{body}",
        sim.time_s()
    ))
}

fn absolute(base: &Path, p: &str) -> String {
    let path = Path::new(p);
    let full = if path.is_relative() {
        base.join(path)
    } else {
        path.to_path_buf()
    };
    std::fs::canonicalize(&full)
        .unwrap_or(full)
        .to_string_lossy()
        .into_owned()
}
