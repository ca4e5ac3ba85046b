//! Frames of a run: [`SceneRenderer`] holds the terrain on the GPU and draws any moment of a
//! [`WorldRun`] from any camera; [`Tracker`] follows a run to collect what a frame shows
//! (the travelled trail, the screws' shaft angles).

use crate::camera::{Camera, CameraMode, ExternalView};
use crate::gpu::{Picture, RenderError, Renderer};
use crate::mesh::{srgb, Material, Mesh};
use crate::scene::{overlay_mesh, terrain_mesh, Overlay, Style, TerrainMesh, VehicleView};
use dynasim_sim::vehicle::ActuatorKind;
use dynasim_world::{Terrain, WorldRun};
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
        trail,
        obstacles: Vec::new(),
        contacts: w.contacts().map(|c| c.contact.position_ned_m).collect(),
        sonar_beams,
        emergency: w
            .avoider
            .as_ref()
            .map(|a| a.waypoints_ned_m.clone())
            .unwrap_or_default(),
        hide_near: None,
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

/// The terrain on the GPU, ready to draw frames.
pub struct SceneRenderer {
    renderer: Renderer,
    terrain: TerrainMesh,
    water: Mesh,
    /// The scenario's obstacles, drawn in every frame.
    pub obstacles: Vec<dynasim_sim::obstacle::ObstacleSpec>,
}

impl std::fmt::Debug for SceneRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneRenderer")
            .field("renderer", &self.renderer)
            .finish()
    }
}

impl SceneRenderer {
    /// A renderer for `terrain` (open water round `start` when `None`).
    pub fn new(terrain: Option<&Terrain>, start: DVec3) -> Result<SceneRenderer, RenderError> {
        let mut renderer = Renderer::new()?;
        let t = terrain_mesh(terrain, start, 200.0, true);
        renderer.set_terrain(&t.mesh);
        let (n0, n1, e0, e1) = t.water;
        let mut water = Mesh::default();
        water.quad(
            [
                DVec3::new(n0, e0, 0.0),
                DVec3::new(n0, e1, 0.0),
                DVec3::new(n1, e1, 0.0),
                DVec3::new(n1, e0, 0.0),
            ],
            srgb(40, 120, 150),
            Material::Lit,
        );
        water.append(&t.water_sides);
        Ok(SceneRenderer {
            renderer,
            terrain: t,
            water,
            obstacles: Vec::new(),
        })
    }

    /// The adapter drawing the frames.
    pub fn adapter_name(&self) -> &str {
        &self.renderer.adapter_name
    }

    /// DYNASIM's start-up dials for this terrain (external) or this vehicle (follow).
    pub fn default_view(&self, kind: CameraKind, vehicle_length_m: f64) -> ExternalView {
        match kind {
            CameraKind::Follow => ExternalView::dynasim(2.5 * vehicle_length_m),
            _ => ExternalView::dynasim(0.8 * self.terrain.size_m),
        }
    }

    /// The camera for `kind` and `view` looking at `overlay`'s vehicle.
    pub fn camera(&self, kind: CameraKind, view: ExternalView, overlay: &Overlay) -> Camera {
        let (p, q, nose) = overlay
            .vehicle
            .as_ref()
            .map_or((self.terrain.centre, glam::DQuat::IDENTITY, 0.0), |v| {
                (v.position_ned_m, v.world_from_body, 0.5 * v.spec.length_m)
            });
        let mode = match kind {
            CameraKind::External => CameraMode::External(view),
            CameraKind::Follow => CameraMode::Follow(view),
            CameraKind::Cockpit => CameraMode::Cockpit,
        };
        Camera::new(mode, self.terrain.centre, self.terrain.size_m, p, q, nose)
    }

    /// Draws `overlay` from `camera` into a `width` × `height` picture.
    pub fn render(
        &self,
        overlay: &Overlay,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Picture, RenderError> {
        let target = overlay
            .vehicle
            .as_ref()
            .map_or(self.terrain.centre, |v| v.position_ned_m);
        let dist = match camera.fov_y_rad > 50f64.to_radians() {
            // The cockpit: lines sized for what lies a few lengths ahead.
            true => 8.0,
            false => camera
                .eye
                .distance(target)
                .max(camera.eye.distance(self.terrain.centre) * 0.3),
        };
        let mut style = Style::for_view(dist, self.terrain.size_m, self.terrain.contour_m);
        let mut o = overlay.clone();
        if camera.fov_y_rad > 50f64.to_radians() {
            // From the nose: the beams and the trail start at the eye; leave them out, and
            // keep the path ahead thin.
            o.sonar_beams.clear();
            o.trail.clear();
            o.hide_near = Some((camera.eye, 1.5));
            style.line_radius_m = 0.01;
        }
        o.obstacles.extend(self.obstacles.iter().cloned());
        let mesh = overlay_mesh(&o, &style);
        self.renderer
            .render(camera, &style, &mesh, &self.water, width, height)
    }
}
