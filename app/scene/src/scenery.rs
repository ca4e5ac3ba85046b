//! A terrain's static scenery (its mesh and the water surface, built once) and how a frame of
//! it is seen: DYNASIM's start-up dials for it, the camera for each of DYNASIM's views, and the
//! per-frame mesh sized for the camera's distance. The offscreen renderer, the window and the
//! tests all frame a scene through here.

use crate::camera::{Camera, CameraMode, ExternalView};
use crate::mesh::{srgb, Material, Mesh};
use crate::scene::{
    obstacles_mesh, overlay_mesh, terrain_mesh, translucent_mesh, Overlay, Style, TerrainMesh,
};
use crate::CameraKind;
use dynasim_sim::obstacle::ObstacleSpec;
use dynasim_world::Terrain;
use glam::{DQuat, DVec3};

/// The cockpit camera's field of view is wider than this; lines and beams are drawn for it.
const COCKPIT_FOV_MIN_RAD: f64 = 0.8726646259971648; // 50°

/// One frame's meshes.
#[derive(Debug, Clone)]
pub struct FrameMeshes {
    /// Line sizes and the water's look for the camera's distance.
    pub style: Style,
    /// Drawn first, with depth.
    pub opaque: Mesh,
    /// Drawn after the opaque meshes and the sky, blended (the ghost).
    pub translucent: Mesh,
}

/// A terrain's meshes, built once.
pub struct Scenery {
    /// Floor, walls or heightfield, and the framing figures (centre, size).
    pub terrain: TerrainMesh,
    /// The water surface and the sides of the water column (translucent).
    pub water: Mesh,
    /// The scenario's obstacles, drawn in every frame.
    pub obstacles: Vec<ObstacleSpec>,
}

/// The cosine of the angle within which a camera's line of sight counts as aimed at the
/// vehicle (3°).
const AIMED_COS: f64 = 0.998_6;

impl std::fmt::Debug for Scenery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scenery")
            .field("size_m", &self.terrain.size_m)
            .field("centre", &self.terrain.centre)
            .finish()
    }
}

impl Scenery {
    /// The scenery of `terrain` (open water round `start` when `None`).
    pub fn new(terrain: Option<&Terrain>, start: DVec3) -> Scenery {
        let t = terrain_mesh(terrain, start, 200.0, true);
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
        Scenery {
            terrain: t,
            water,
            obstacles: Vec::new(),
        }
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
        let mode = match kind {
            CameraKind::External => CameraMode::External(view),
            CameraKind::Follow => CameraMode::Follow(view),
            CameraKind::Cockpit => CameraMode::Cockpit,
        };
        self.camera_for(mode, DVec3::ZERO, overlay)
    }

    /// The camera for `mode`, the point it looks at moved by `shift_ned_m` (the window's pan),
    /// looking at `overlay`'s vehicle.
    pub fn camera_for(&self, mode: CameraMode, shift_ned_m: DVec3, overlay: &Overlay) -> Camera {
        let (p, q, nose) = overlay
            .vehicle
            .as_ref()
            .map_or((self.terrain.centre, DQuat::IDENTITY, 0.0), |v| {
                (v.position_ned_m, v.world_from_body, 0.5 * v.spec.length_m)
            });
        let mut camera = Camera::new(
            mode,
            self.terrain.centre + shift_ned_m,
            self.terrain.size_m,
            p,
            q,
            nose,
        );
        if let CameraMode::Follow(_) = mode {
            camera.eye += shift_ned_m;
        }
        camera
    }

    /// What one frame draws seen from `camera`: the style (line sizes for the camera's
    /// distance, the water's attenuation), the overlay's opaque mesh with the obstacles, and
    /// its translucent mesh (the ghost).
    pub fn frame(&self, overlay: &Overlay, camera: &Camera) -> FrameMeshes {
        let target = overlay
            .vehicle
            .as_ref()
            .map_or(self.terrain.centre, |v| v.position_ned_m);
        let cockpit = camera.fov_y_rad > COCKPIT_FOV_MIN_RAD;
        // A camera that looks straight at the vehicle (follow) frames the vehicle, not the
        // terrain: in the bay, 15 km from its centre, the terrain's term made lines 10 m thick
        // round a vehicle seen from 12 m, and the picture was all path.
        let aims_at_vehicle = (target - camera.eye)
            .normalize_or_zero()
            .dot(camera.forward)
            > AIMED_COS;
        let dist = match (cockpit, self.terrain.open_water || aims_at_vehicle) {
            // The cockpit: lines sized for what lies a few lengths ahead.
            (true, _) => 8.0,
            // Open water frames nothing but the vehicle: its patch of surface round the start
            // is no reason to thicken lines once the vehicle has left it behind.
            (false, true) => camera.eye.distance(target),
            (false, false) => camera
                .eye
                .distance(target)
                .max(camera.eye.distance(self.terrain.centre) * 0.3),
        };
        let mut style = Style::for_view(dist, self.terrain.size_m, self.terrain.contour_m);
        let mut mesh = if cockpit {
            // From the nose: the beams and the trail start at the eye; leave them out, and
            // keep the path ahead thin.
            style.line_radius_m = 0.01;
            let o = Overlay {
                sonar_beams: Vec::new(),
                trail: Vec::new(),
                hide_near: Some((camera.eye, 1.5)),
                ..overlay.clone()
            };
            overlay_mesh(&o, &style)
        } else {
            overlay_mesh(overlay, &style)
        };
        obstacles_mesh(&mut mesh, &self.obstacles);
        FrameMeshes {
            style,
            opaque: mesh,
            translucent: translucent_mesh(overlay),
        }
    }
}
