//! What never changes during a run (the view coordinates, the terrain, the obstacles, the
//! vehicle's meshes), and a restart of the session along the same timelines.

#[allow(unused_imports)]
use super::*;

impl RerunStream {
    /// The session started again (a reset, another terrain): `w` is the new run at its start,
    /// among `obstacles`. The timelines go on one second after the last frame; what belonged
    /// to the old run (trail, path, waypoints, guidance points, contacts) is cleared there,
    /// and the scene is logged anew.
    pub fn restart(
        &mut self,
        w: &WorldRun,
        obstacles: &[dynasim_sim::obstacle::ObstacleSpec],
    ) -> Result<(), StreamError> {
        self.flush()?;
        let sim = &w.run.sim;
        self.offset = (
            self.last.0 + 1.0 - sim.time_s(),
            self.last.1 + (1.0 / sim.dt_s).round() as i64 - sim.step_index() as i64,
        );
        let (t, tick) = (
            sim.time_s() + self.offset.0,
            sim.step_index() as i64 + self.offset.1,
        );
        self.rec.set_duration_secs("sim_time", t);
        self.rec.set_time_sequence("tick", tick);
        for path in [
            "world/trail",
            "world/path",
            "world/waypoints",
            "world/emergency",
            "world/guidance",
            "world/contacts",
        ] {
            self.rec.log(path, &rerun::Clear::recursive())?;
        }
        self.rec.log(
            "log",
            &rerun::TextLog::new("the session started again (reset or another terrain)")
                .with_level(rerun::TextLogLevel::INFO),
        )?;
        self.next_s = t;
        self.next_trail_s = t;
        self.trail.clear();
        self.trail_at = None;
        self.trail_piece += 1;
        self.path_shown.clear();
        self.approach_plan_shown = false;
        self.emergency_shown.clear();
        self.last_leg = None;
        self.logged_events = 0;
        self.log_scene(w, obstacles)?;
        self.reconfigure(w)
    }

    /// What never changes during a run: the view coordinates, the terrain, the obstacles, the
    /// vehicle's meshes.
    pub(crate) fn log_scene(
        &mut self,
        w: &WorldRun,
        obstacles: &[dynasim_sim::obstacle::ObstacleSpec],
    ) -> Result<(), StreamError> {
        let rec = &self.rec;
        rec.log_static("world", &rerun::ViewCoordinates::FRD())?;
        let start = w.run.sim.state.position_ned_m;
        let t = terrain_mesh(w.terrain.as_ref(), start, 200.0, false);
        if !t.mesh.indices.is_empty() {
            rec.log_static("world/terrain", &mesh3d(&t.mesh))?;
        }
        if !obstacles.is_empty() {
            let o = Overlay {
                obstacles: obstacles.to_vec(),
                ..Overlay::default()
            };
            let style = Style::for_view(10.0, t.size_m, 0.0);
            rec.log_static("world/obstacles", &mesh3d(&overlay_mesh(&o, &style)))?;
        }
        // The recovery platform's cage and zones, in its frame (which moves every frame).
        if let Some(pw) = &w.platform {
            let o = Overlay {
                obstacles: pw
                    .cage
                    .zones()
                    .iter()
                    .map(|z| dynasim_sim::obstacle::ObstacleSpec::Box {
                        centre_ned_m: (0.5 * (z.min_m + z.max_m)).to_array(),
                        size_m: (z.max_m - z.min_m).to_array(),
                        yaw_deg: 0.0,
                    })
                    .collect(),
                ..Overlay::default()
            };
            let style = Style::for_view(10.0, t.size_m, 0.0);
            rec.log_static("world/platform/zones", &mesh3d(&overlay_mesh(&o, &style)))?;
        }
        // The vehicle in its own frame: hull and screws, then each fin about its hinge.
        let spec = &w.run.sim.model.spec;
        let mut bare = spec.clone();
        bare.fins.clear();
        let mut body = Mesh::default();
        vehicle_mesh(
            &mut body,
            &VehicleView {
                spec: bare,
                position_ned_m: DVec3::ZERO,
                world_from_body: DQuat::IDENTITY,
                fin_rad: Vec::new(),
                shaft_rad: Vec::new(),
            },
        );
        rec.log_static("world/vehicle", &mesh3d(&body))?;
        if w.run.navigation.is_some() {
            // The estimate: the hull again, in the window's violet.
            let (r, g, b) = dynasim_scene::scene::ESTIMATE_RGB;
            let mut ghost = body.clone();
            for v in &mut ghost.vertices {
                v.color = dynasim_scene::mesh::srgb(r, g, b);
            }
            rec.log_static("world/estimate", &mesh3d(&ghost))?;
            // Its position's 3σ ellipsoid (centre, size and axes every frame), as a wire cage.
            rec.log_static(
                "world/estimate_3sigma",
                &rerun::Ellipsoids3D::update_fields()
                    .with_colors([rerun::Color::from_rgb(r, g, b)])
                    .with_fill_mode(rerun::FillMode::MajorWireframe)
                    .with_line_radii([0.02]),
            )?;
        }
        for (i, f) in spec.fins.iter().enumerate() {
            let hinge = DVec3::from_array(f.position_m);
            let mut m = Mesh::default();
            fin_plate(&mut m, spec, i, 0.0, -hinge, DQuat::IDENTITY);
            let path = format!("world/vehicle/fins/{}", f.name);
            rec.log_static(path.as_str(), &mesh3d(&m))?;
            rec.log_static(
                path.as_str(),
                &rerun::Transform3D::update_fields().with_translation(f3(hinge)),
            )?;
        }
        Ok(())
    }
}
