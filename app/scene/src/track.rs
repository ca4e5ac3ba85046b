//! What a frame of a run shows: [`Tracker`] follows a run to collect it (the travelled trail,
//! the screws' shaft angles), [`overlay`] turns a moment of a [`WorldRun`] into an
//! [`Overlay`], and [`CameraKind`] names DYNASIM's cameras.

use crate::scene::{Overlay, VehicleView};
use dynasim_sim::vehicle::ActuatorKind;
use dynasim_world::WorldRun;
use glam::DVec3;

/// Follows a run step by step: the trail (a point every `trail_every_s`) and each screw's
/// shaft angle, integrated from its actual rpm.
#[derive(Debug, Clone, Default)]
pub struct Tracker {
    /// Where the vehicle has been (m, NED).
    pub trail: Vec<DVec3>,
    /// Shaft angle of each propeller (rad), in the vehicle file's order.
    pub shaft_rad: Vec<f64>,
    /// Spacing of trail points (s).
    pub trail_every_s: f64,
    next_trail_s: f64,
}

impl Tracker {
    /// A tracker that keeps a trail point every `trail_every_s`.
    pub fn new(trail_every_s: f64) -> Tracker {
        Tracker {
            trail_every_s,
            ..Tracker::default()
        }
    }

    /// Takes note of the run after a step (and once before the first).
    pub fn observe(&mut self, w: &WorldRun) {
        let sim = &w.run.sim;
        let t = sim.time_s();
        if t + 1e-9 >= self.next_trail_s {
            self.trail.push(sim.state.position_ned_m);
            self.next_trail_s = t + self.trail_every_s;
        }
        let props = sim
            .model
            .actuators
            .iter()
            .zip(&sim.actuators.actuators)
            .filter(|(spec, _)| spec.kind == ActuatorKind::Propeller);
        let n = props.clone().count();
        self.shaft_rad.resize(n, 0.0);
        for (k, (_, a)) in props.enumerate() {
            let turned = a.actual / 60.0 * std::f64::consts::TAU * sim.dt_s;
            self.shaft_rad[k] = (self.shaft_rad[k] + turned).rem_euclid(std::f64::consts::TAU);
        }
    }
}

/// The recovery platform's cage and forbidden zones where the platform is now, as boxes
/// turned with it (none without a `[platform]`).
pub fn platform_boxes(w: &WorldRun) -> Vec<dynasim_sim::obstacle::ObstacleSpec> {
    let Some(pw) = &w.platform else {
        return Vec::new();
    };
    let pose = pw.platform.pose(w.run.sim.time_s());
    pw.cage
        .zones()
        .iter()
        .map(|z| dynasim_sim::obstacle::ObstacleSpec::Box {
            centre_ned_m: pose.to_world(0.5 * (z.min_m + z.max_m)).to_array(),
            size_m: (z.max_m - z.min_m).to_array(),
            yaw_deg: pose.heading_rad.to_degrees(),
        })
        .collect()
}

/// What a frame of `w` shows, with the trail and shaft angles of `tracker`.
pub fn overlay(w: &WorldRun, tracker: &Tracker) -> Overlay {
    let sim = &w.run.sim;
    let fins = sim
        .model
        .actuators
        .iter()
        .zip(&sim.actuators.actuators)
        .filter(|(spec, _)| spec.kind == ActuatorKind::Fin)
        .map(|(_, a)| a.actual)
        .collect();
    let mut trail = tracker.trail.clone();
    trail.push(sim.state.position_ned_m);
    let sonar_beams = w
        .sensors
        .spec
        .sonar
        .iter()
        .zip(&w.sensors.readings.sonars)
        .filter(|(s, r)| s.enabled && r.at_s >= 0.0)
        .map(|(s, r)| {
            let (o, d) = r.axis_ned;
            match r.hit_ned_m {
                Some(h) => (o, h, true),
                None => (o, o + d * s.max_range_m, false),
            }
        })
        .collect();
    Overlay {
        vehicle: Some(VehicleView {
            spec: sim.model.spec.clone(),
            position_ned_m: sim.state.position_ned_m,
            world_from_body: sim.state.world_from_body,
            fin_rad: fins,
            shaft_rad: tracker.shaft_rad.clone(),
        }),
        path: w
            .run
            .mission
            .as_ref()
            .map(|m| {
                w.avoider
                    .as_ref()
                    .and_then(|a| a.reference_segments())
                    .unwrap_or(&m.mission.follower.segments)
                    .to_vec()
            })
            .unwrap_or_default(),
        // The recovery approach's plan, where the platform is now.
        planned: w
            .run
            .approach
            .as_ref()
            .map(|a| a.plan_ned_m(sim.time_s()))
            .unwrap_or_default(),
        trail,
        obstacles: platform_boxes(w),
        contacts: w.contacts().map(|c| c.contact.position_ned_m).collect(),
        sonar_beams,
        emergency: w
            .avoider
            .as_ref()
            .map(|a| a.waypoints_ned_m.clone())
            .unwrap_or_default(),
        hide_near: None,
        ghost: None,
        reference_trail: Vec::new(),
        estimate: w.run.navigation.as_ref().map(|n| {
            let f = &n.filter;
            let c = &f.cov;
            (
                VehicleView {
                    spec: sim.model.spec.clone(),
                    position_ned_m: f.position_ned_m,
                    world_from_body: f.world_from_body,
                    fin_rad: Vec::new(),
                    shaft_rad: Vec::new(),
                },
                crate::scene::ellipse_3sigma(f.position_ned_m, c[(0, 0)], c[(0, 1)], c[(1, 1)], 48),
            )
        }),
    }
}

/// Which camera, as the command line names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraKind {
    /// The still external view of the whole terrain.
    External,
    /// From the nose.
    Cockpit,
    /// The external view centred on the vehicle.
    Follow,
}
