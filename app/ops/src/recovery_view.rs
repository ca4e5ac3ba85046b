//! Pictures of a recovery run by the offscreen renderer: the vehicle, the path planned in the
//! platform's frame carried into the world at that moment, the flown trail, and the cage and
//! forbidden zones as boxes turned with the platform.

use crate::render_cmd::Size;
use anyhow::Result;
use dynasim_render::SceneRenderer;
use dynasim_scene::scene::{Overlay, VehicleView};
use dynasim_scene::CameraKind;
use dynasim_sim::math::quat_from_euler_zyx;
use dynasim_sim::obstacle::ObstacleSpec;
use dynasim_sim::recovery::fly::{Setup, TraceRow};
use dynasim_sim::recovery::plan::{plan, Plan};
use glam::DVec3;
use std::path::Path;

/// The overlay at trace row `at` of a run flying `plan`: the plan as it was tracked (no
/// waypoint markers: its points are closely spaced), the trail, the cage and zones.
pub fn overlay(setup: &Setup, plan: &Plan, trace: &[TraceRow], at: usize) -> Overlay {
    let row = trace[at.min(trace.len() - 1)];
    let pose = setup.platform.pose(row.t_s);
    // The planned trajectory in the world: each point the controller tracked, where it was
    // when the vehicle tracked it (the plan is fixed in the moving platform's frame).
    let mut planned: Vec<DVec3> = Vec::new();
    let mut last_index = usize::MAX;
    for r in trace {
        if r.errors.index != last_index {
            last_index = r.errors.index;
            let p = plan.points[r.errors.index.min(plan.points.len() - 1)];
            planned.push(setup.platform.pose(r.t_s).to_world(p.position_m));
        }
    }
    // Ahead of the vehicle: the rest of the plan where it is now.
    let now = trace[at.min(trace.len() - 1)].errors.index;
    planned.extend(
        plan.points[now.min(plan.points.len() - 1)..]
            .iter()
            .map(|p| pose.to_world(p.position_m)),
    );
    let obstacles = setup
        .cage
        .zones()
        .iter()
        .map(|z| ObstacleSpec::Box {
            centre_ned_m: pose.to_world(0.5 * (z.min_m + z.max_m)).to_array(),
            size_m: (z.max_m - z.min_m).to_array(),
            yaw_deg: pose.heading_rad.to_degrees(),
        })
        .collect();
    let (yaw, pitch, roll) = row.attitude_rad;
    let fins = setup
        .model
        .actuators
        .iter()
        .filter(|a| a.kind == dynasim_sim::vehicle::ActuatorKind::Fin)
        .count();
    Overlay {
        vehicle: Some(VehicleView {
            spec: setup.model.spec.clone(),
            position_ned_m: row.position_ned_m,
            world_from_body: quat_from_euler_zyx(roll, pitch, yaw + pose.heading_rad),
            fin_rad: vec![0.0; fins],
            shaft_rad: vec![0.0; setup.model.propellers.len()],
        }),
        planned,
        trail: trace[..=at.min(trace.len() - 1)]
            .iter()
            .map(|r| r.position_ned_m)
            .collect(),
        obstacles,
        ..Overlay::default()
    }
}

/// Trace row `at` from behind the vehicle, a little below it and 25° off the platform's
/// heading, `near_m` away, by `r` (its scenery re-centred there, so that lines are sized for
/// this view): how the cage's open mouth looks as the bow comes to it.
pub fn from_behind(
    r: &mut SceneRenderer,
    setup: &Setup,
    plan: &Plan,
    trace: &[TraceRow],
    at: usize,
    near_m: f64,
    size: Size,
) -> Result<dynasim_render::Picture> {
    let row = &trace[at.min(trace.len() - 1)];
    r.set_scenery(dynasim_scene::Scenery::new(None, row.position_ned_m));
    let o = overlay(setup, plan, trace, at);
    let mut view = r.default_view(CameraKind::Follow, setup.model.spec.length_m);
    view.near_m = near_m;
    view.inclination_deg = -12.0;
    view.azimuth_deg = setup.platform.pose(row.t_s).heading_rad.to_degrees() + 25.0;
    let camera = r.camera(CameraKind::Follow, view, &o);
    Ok(r.render(&o, &camera, size.width_px(), size.height_px())?)
}

/// Draws run `setup`'s trace twice into `dir`: near the cage as the bow enters it
/// (`NAME-arrival.png`) and from farther back over the whole approach (`NAME-approach.png`).
/// Returns the files written.
pub fn pictures(setup: &Setup, trace: &[TraceRow], dir: &Path, name: &str) -> Result<Vec<String>> {
    // A run that could not be planned flew nothing.
    let Ok(plan) = plan(setup.start_m, setup.start_yaw_rad, &setup.plan) else {
        return Ok(Vec::new());
    };
    if trace.is_empty() {
        return Ok(Vec::new());
    }
    let last = trace.len() - 1;
    let mut written = Vec::new();
    // Near the cage, from behind its open mouth and a little below (clear of the hull above
    // it), as the bow enters it.
    let arrival = trace.iter().position(|t| t.bow_m.x > -1.0).unwrap_or(last);
    let mut r = SceneRenderer::new(None, trace[arrival].position_ned_m)?;
    let p = dir.join(format!("{name}-arrival.png"));
    from_behind(&mut r, setup, &plan, trace, arrival, 7.0, Size::HD)?
        .save_with_format(&p, image::ImageFormat::Png)
        .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
    written.push(p.display().to_string());
    // The approach: from the side, under the surface, far enough to see the start and the
    // cage.
    let mid = last / 2;
    let o = overlay(setup, &plan, trace, last);
    let span = (trace[0].position_ned_m - trace[last].position_ned_m).length();
    // The same device, its scenery round the middle of the approach.
    r.set_scenery(dynasim_scene::Scenery::new(None, trace[mid].position_ned_m));
    let mut view = r.default_view(CameraKind::Follow, setup.model.spec.length_m);
    view.near_m = 0.8 * span.max(10.0);
    view.inclination_deg = 10.0;
    view.azimuth_deg = setup.platform.pose(trace[mid].t_s).heading_rad.to_degrees() + 80.0;
    view.aim_body_x_m = -0.45 * span;
    let camera = r.camera(CameraKind::Follow, view, &o);
    let p = dir.join(format!("{name}-approach.png"));
    r.render(&o, &camera, Size::HD.width_px(), Size::HD.height_px())?
        .save_with_format(&p, image::ImageFormat::Png)
        .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
    written.push(p.display().to_string());
    Ok(written)
}
