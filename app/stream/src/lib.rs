//! dynasim's rerun stream: a run's poses, fins, screws, velocities, guidance errors, paths,
//! sonar and events sent to rerun's native or web viewer, or saved to an `.rrd` file.
//!
//! Entity paths (NED world frame, SI units but for fin angles in degrees):
//!
//! | path | what |
//! |---|---|
//! | `world` | view coordinates (forward = north, right = east, down) |
//! | `world/terrain`, `world/obstacles` | meshes, once |
//! | `world/vehicle` | the pose (Transform3D) every frame; its hull and screws (Mesh3D) once |
//! | `world/vehicle/fins/<name>` | each fin's plate, turned by its deflection every frame |
//! | `world/path`, `world/waypoints` | the reference path and its waypoints, once (again when the avoider changes it) |
//! | `world/emergency` | the avoider's emergency waypoints while it flies them |
//! | `world/trail` | the travelled trail, every 5 s of simulated time |
//! | `world/guidance/image_point`, `los_point`, `forerunner` | the law's internal points |
//! | `world/sonar/<name>` | each sonar's beam, to its echo or its range |
//! | `world/contacts` | where collisions happened |
//! | `plots/fins/<name>` | actual and commanded deflection (deg) |
//! | `plots/rpm/<name>` | actual and commanded rpm |
//! | `plots/velocity/linear`, `angular` | u, v, w (m/s); p, q, r (rad/s): DYNASIM's Velocities panel |
//! | `plots/acceleration/linear`, `angular` | their rates |
//! | `plots/errors` | along-track, cross-track, vertical-track error (m) |
//! | `plots/sonar/<name>` | each sonar's range (m) |
//! | `log` | collisions, avoider actions, the mission's leg changes (TextLog) |
//!
//! Timelines: `sim_time` (simulated seconds) and `tick` (physics steps). Frames are decimated
//! to `hz` per simulated second and sent as columns in batches (4096 frames, or half a second
//! of wall time, whichever comes first), so a run much faster than real time does not flood
//! the viewer.

use dynasim_render::mesh::Mesh;
use dynasim_render::scene::{
    fin_plate, overlay_mesh, sample_segment, terrain_mesh, vehicle_mesh, Overlay, Style,
    VehicleView,
};
use dynasim_sim::guidance::path::Segment;
use dynasim_sim::vehicle::ActuatorKind;
use dynasim_world::run::{WorldEvent, WorldRun};
use glam::{DQuat, DVec3};
use rerun::{RecordingStream, TimeColumn};

/// Where the stream goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Sink {
    /// An `.rrd` file.
    Save(std::path::PathBuf),
    /// rerun's web viewer served from this process (HTTP on `web_port`, gRPC on `grpc_port`),
    /// bound to `bind`.
    Serve {
        /// Address to bind both servers to.
        bind: String,
        /// HTTP port of the web viewer.
        web_port: u16,
        /// gRPC port of the data.
        grpc_port: u16,
    },
    /// A running viewer's gRPC address (`rerun+http://127.0.0.1:9876/proxy` if none).
    Connect(Option<String>),
    /// Start the native viewer (`rerun` on the PATH) and stream to it.
    Spawn,
}

/// Why the stream could not start.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// rerun refused the sink.
    #[error("rerun: {0}")]
    Rerun(#[from] rerun::RecordingStreamError),
    /// The web viewer's HTTP server would not start.
    #[error("rerun web viewer: {0}")]
    WebViewer(String),
    /// No native viewer.
    #[error(
        "--rerun spawn: {0}; install the viewer (`cargo install rerun-cli --locked --version 0.36.3` or `pip install rerun-sdk==0.36.3`) or use --rerun serve / save"
    )]
    Spawn(String),
    /// A batch could not be serialised.
    #[error("rerun serialisation: {0}")]
    Serialize(#[from] rerun::SerializationError),
}

/// One entity's rows, buffered until the next flush.
struct Track {
    path: String,
    times_s: Vec<f64>,
    ticks: Vec<i64>,
    payload: Payload,
}

enum Payload {
    /// `width` scalars a row.
    Scalars { width: usize, values: Vec<f64> },
    /// A pose a row.
    Pose {
        translations: Vec<[f32; 3]>,
        quaternions: Vec<[f32; 4]>,
    },
    /// A rotation about a fixed axis a row.
    Turn {
        axis: [f32; 3],
        angles_rad: Vec<f32>,
    },
    /// A two-point line a row.
    Beam { strips: Vec<[[f32; 3]; 2]> },
    /// A point a row.
    Point { points: Vec<[f32; 3]> },
}

impl Track {
    fn new(path: impl Into<String>, payload: Payload) -> Track {
        Track {
            path: path.into(),
            times_s: Vec::new(),
            ticks: Vec::new(),
            payload,
        }
    }

    fn stamp(&mut self, t_s: f64, tick: i64) {
        self.times_s.push(t_s);
        self.ticks.push(tick);
    }

    fn rows(&self) -> usize {
        self.times_s.len()
    }

    fn flush(&mut self, rec: &RecordingStream) -> Result<(), StreamError> {
        let n = self.rows();
        if n == 0 {
            return Ok(());
        }
        let times = [
            TimeColumn::new_duration_secs("sim_time", self.times_s.drain(..)),
            TimeColumn::new_sequence("tick", self.ticks.drain(..)),
        ];
        let ones = || std::iter::repeat_n(1, n);
        match &mut self.payload {
            Payload::Scalars { width, values } => {
                let cols = rerun::Scalars::new(values.drain(..))
                    .columns(std::iter::repeat_n(*width, n))?;
                rec.send_columns(self.path.as_str(), times, cols)?;
            }
            Payload::Pose {
                translations,
                quaternions,
            } => {
                let cols = rerun::Transform3D::update_fields()
                    .with_many_translation(translations.drain(..))
                    .with_many_quaternion(quaternions.drain(..).map(rerun::Quaternion::from_xyzw))
                    .columns(ones())?;
                rec.send_columns(self.path.as_str(), times, cols)?;
            }
            Payload::Turn { axis, angles_rad } => {
                let a = *axis;
                let cols =
                    rerun::Transform3D::update_fields()
                        .with_many_rotation_axis_angle(angles_rad.drain(..).map(|r| {
                            rerun::RotationAxisAngle::new(a, rerun::Angle::from_radians(r))
                        }))
                        .columns(ones())?;
                rec.send_columns(self.path.as_str(), times, cols)?;
            }
            Payload::Beam { strips } => {
                let cols = rerun::LineStrips3D::update_fields()
                    .with_strips(strips.drain(..).map(|s| s.to_vec()))
                    .columns(ones())?;
                rec.send_columns(self.path.as_str(), times, cols)?;
            }
            Payload::Point { points } => {
                let cols = rerun::Points3D::update_fields()
                    .with_positions(points.drain(..))
                    .columns(ones())?;
                rec.send_columns(self.path.as_str(), times, cols)?;
            }
        }
        Ok(())
    }
}

fn f3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

/// sRGB bytes of a linear colour.
fn srgb8(c: [f32; 4]) -> rerun::Color {
    let enc = |x: f32| {
        let x = x.clamp(0.0, 1.0);
        let s = if x <= 0.003_130_8 {
            12.92 * x
        } else {
            1.055 * x.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    };
    rerun::Color::from_unmultiplied_rgba(enc(c[0]), enc(c[1]), enc(c[2]), 255)
}

fn mesh3d(m: &Mesh) -> rerun::Mesh3D {
    rerun::Mesh3D::new(m.vertices.iter().map(|v| v.position))
        .with_vertex_normals(m.vertices.iter().map(|v| v.normal))
        .with_vertex_colors(m.vertices.iter().map(|v| srgb8(v.color)))
        .with_triangle_indices(
            m.indices
                .chunks_exact(3)
                .map(|t| rerun::TriangleIndices::from([t[0], t[1], t[2]])),
        )
}

/// Frames buffered before they are sent.
const BATCH_ROWS: usize = 4096;
/// Trail spacing in the stream (s of simulated time) and its most points.
const TRAIL_EVERY_S: f64 = 5.0;
const TRAIL_MAX_POINTS: usize = 1000;

/// A run being streamed.
pub struct RerunStream {
    rec: RecordingStream,
    /// The web viewer's URL, for `Sink::Serve`.
    pub url: Option<String>,
    _web: Option<re_web_viewer_server::WebViewerServer>,
    every_s: f64,
    next_s: f64,
    next_trail_s: f64,
    trail: Vec<DVec3>,
    tracks: Vec<Track>,
    fins: Vec<usize>,
    props: Vec<usize>,
    pose: usize,
    fin_turns: usize,
    fin_plots: usize,
    rpm_plots: usize,
    velocity: usize,
    acceleration: usize,
    errors: Option<usize>,
    guidance: Option<usize>,
    sonar_beams: usize,
    sonar_plots: usize,
    logged_events: usize,
    path_shown: Vec<Segment>,
    emergency_shown: Vec<DVec3>,
    last_leg: Option<usize>,
    last_flush: std::time::Instant,
    /// Frames logged so far.
    pub frames: u64,
}

impl std::fmt::Debug for RerunStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RerunStream")
            .field("url", &self.url)
            .field("frames", &self.frames)
            .finish()
    }
}

impl RerunStream {
    /// Opens `sink` and logs what never changes: `w`'s terrain, the obstacles, the vehicle's
    /// meshes, the default layout. `hz`: frames per simulated second.
    pub fn new(
        sink: &Sink,
        w: &WorldRun,
        obstacles: &[dynasim_sim::obstacle::ObstacleSpec],
        hz: f64,
    ) -> Result<RerunStream, StreamError> {
        let builder = rerun::RecordingStreamBuilder::new("dynasim");
        let mut web = None;
        let mut url = None;
        let rec = match sink {
            Sink::Save(p) => builder.save(p)?,
            Sink::Connect(addr) => match addr {
                Some(a) => builder.connect_grpc_opts(a.clone())?,
                None => builder.connect_grpc()?,
            },
            Sink::Spawn => builder
                .spawn()
                .map_err(|e| StreamError::Spawn(e.to_string()))?,
            Sink::Serve {
                bind,
                web_port,
                grpc_port,
            } => {
                let rec = builder.serve_grpc_opts(
                    bind,
                    *grpc_port,
                    rerun::ServerOptions {
                        memory_limit: rerun::MemoryLimit::from_fraction_of_total(0.25),
                        ..Default::default()
                    },
                )?;
                let host = if bind == "0.0.0.0" { "127.0.0.1" } else { bind };
                let config = rerun::web_viewer::WebViewerConfig {
                    bind_ip: bind.clone(),
                    web_port: re_web_viewer_server::WebViewerServerPort(*web_port),
                    connect_to: vec![format!("rerun+http://{host}:{grpc_port}/proxy")],
                    open_browser: false,
                    ..Default::default()
                };
                let server = rerun::serve_web_viewer(config)
                    .map_err(|e| StreamError::WebViewer(e.to_string()))?;
                let enc = format!("rerun%2Bhttp%3A%2F%2F{host}%3A{grpc_port}%2Fproxy");
                url = Some(format!("http://{host}:{web_port}/?url={enc}"));
                web = Some(server);
                rec
            }
        };
        let sim = &w.run.sim;
        let model = &sim.model;
        let fins: Vec<usize> = (0..model.actuators.len())
            .filter(|&i| model.actuators[i].kind == ActuatorKind::Fin)
            .collect();
        let props: Vec<usize> = (0..model.actuators.len())
            .filter(|&i| model.actuators[i].kind == ActuatorKind::Propeller)
            .collect();
        let pose = 0;
        let mut tracks = vec![Track::new(
            "world/vehicle",
            Payload::Pose {
                translations: Vec::new(),
                quaternions: Vec::new(),
            },
        )];
        let fin_turns = tracks.len();
        for f in &model.spec.fins {
            let axis = DVec3::from_array(f.span_axis).normalize_or_zero();
            tracks.push(Track::new(
                format!("world/vehicle/fins/{}", f.name),
                Payload::Turn {
                    axis: f3(axis),
                    angles_rad: Vec::new(),
                },
            ));
        }
        let scalars = |width| Payload::Scalars {
            width,
            values: Vec::new(),
        };
        let fin_plots = tracks.len();
        for &i in &fins {
            tracks.push(Track::new(
                format!("plots/fins/{}", model.actuators[i].name),
                scalars(2),
            ));
        }
        let rpm_plots = tracks.len();
        for &i in &props {
            tracks.push(Track::new(
                format!("plots/rpm/{}", model.actuators[i].name),
                scalars(2),
            ));
        }
        let velocity = tracks.len();
        tracks.push(Track::new("plots/velocity/linear", scalars(3)));
        tracks.push(Track::new("plots/velocity/angular", scalars(3)));
        let acceleration = tracks.len();
        tracks.push(Track::new("plots/acceleration/linear", scalars(3)));
        tracks.push(Track::new("plots/acceleration/angular", scalars(3)));
        let (errors, guidance) = if w.run.mission.is_some() {
            let e = tracks.len();
            tracks.push(Track::new("plots/errors", scalars(3)));
            let g = tracks.len();
            for name in ["image_point", "los_point", "forerunner"] {
                tracks.push(Track::new(
                    format!("world/guidance/{name}"),
                    Payload::Point { points: Vec::new() },
                ));
            }
            (Some(e), Some(g))
        } else {
            (None, None)
        };
        let sonar_beams = tracks.len();
        for s in &w.sensors.spec.sonar {
            tracks.push(Track::new(
                format!("world/sonar/{}", s.name),
                Payload::Beam { strips: Vec::new() },
            ));
        }
        let sonar_plots = tracks.len();
        for s in &w.sensors.spec.sonar {
            tracks.push(Track::new(format!("plots/sonar/{}", s.name), scalars(1)));
        }
        let mut stream = RerunStream {
            rec,
            url,
            _web: web,
            every_s: 1.0 / hz,
            next_s: 0.0,
            next_trail_s: 0.0,
            trail: Vec::new(),
            tracks,
            fins,
            props,
            pose,
            fin_turns,
            fin_plots,
            rpm_plots,
            velocity,
            acceleration,
            errors,
            guidance,
            sonar_beams,
            sonar_plots,
            logged_events: 0,
            path_shown: Vec::new(),
            emergency_shown: Vec::new(),
            last_leg: None,
            last_flush: std::time::Instant::now(),
            frames: 0,
        };
        stream.log_static(w, obstacles)?;
        Ok(stream)
    }

    fn log_static(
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
        // Series names and colours.
        let pair = |a: &str, b: &str| rerun::SeriesLines::new().with_names([a, b]);
        let model = &w.run.sim.model;
        for &i in &self.fins {
            let p = format!("plots/fins/{}", model.actuators[i].name);
            rec.log_static(p.as_str(), &pair("actual (deg)", "command (deg)"))?;
        }
        for &i in &self.props {
            let p = format!("plots/rpm/{}", model.actuators[i].name);
            rec.log_static(p.as_str(), &pair("actual (rpm)", "command (rpm)"))?;
        }
        let triple = |a: &str, b: &str, c: &str| rerun::SeriesLines::new().with_names([a, b, c]);
        rec.log_static(
            "plots/velocity/linear",
            &triple("u (m/s)", "v (m/s)", "w (m/s)"),
        )?;
        rec.log_static(
            "plots/velocity/angular",
            &triple("p (rad/s)", "q (rad/s)", "r (rad/s)"),
        )?;
        rec.log_static(
            "plots/acceleration/linear",
            &triple("du/dt (m/s²)", "dv/dt (m/s²)", "dw/dt (m/s²)"),
        )?;
        rec.log_static(
            "plots/acceleration/angular",
            &triple("dp/dt (rad/s²)", "dq/dt (rad/s²)", "dr/dt (rad/s²)"),
        )?;
        if self.errors.is_some() {
            rec.log_static(
                "plots/errors",
                &triple("along-track (m)", "cross-track (m)", "vertical (m)"),
            )?;
        }
        self.send_layout()?;
        Ok(())
    }

    /// The default layout: the 3-D view beside the time series.
    fn send_layout(&self) -> Result<(), StreamError> {
        use rerun::blueprint::{Blueprint, Horizontal, Spatial3DView, TimeSeriesView, Vertical};
        let plots = Vertical::new([
            TimeSeriesView::new("Fins").with_origin("plots/fins").into(),
            TimeSeriesView::new("RPM").with_origin("plots/rpm").into(),
            TimeSeriesView::new("Velocities")
                .with_origin("plots/velocity")
                .into(),
            TimeSeriesView::new("Guidance errors")
                .with_origin("plots/errors")
                .into(),
        ]);
        let layout = Horizontal::new([
            Spatial3DView::new("World").with_origin("world").into(),
            plots.into(),
        ])
        .with_column_shares([0.6, 0.4]);
        Blueprint::new(layout).send(
            &self.rec,
            rerun::blueprint::BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )?;
        Ok(())
    }

    /// Takes note of the run after a step; logs a frame when one is due.
    pub fn observe(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        self.log_events(w)?;
        let sim = &w.run.sim;
        let t = sim.time_s();
        if t + 0.5 * sim.dt_s < self.next_s {
            return Ok(());
        }
        self.next_s += self.every_s;
        self.frame(w)?;
        // In batches (cheap for a run far faster than real time), but at least twice a second
        // of wall time (a live viewer keeps up with a paced run).
        if self.tracks[self.pose].rows() >= BATCH_ROWS
            || self.last_flush.elapsed() >= std::time::Duration::from_millis(500)
        {
            self.flush()?;
        }
        Ok(())
    }

    fn frame(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        let sim = &w.run.sim;
        let (t, tick) = (sim.time_s(), sim.step_index() as i64);
        let s = &sim.state;
        self.frames += 1;
        let stamp = |tr: &mut Track| tr.stamp(t, tick);
        {
            let tr = &mut self.tracks[self.pose];
            stamp(tr);
            if let Payload::Pose {
                translations,
                quaternions,
            } = &mut tr.payload
            {
                translations.push(f3(s.position_ned_m));
                quaternions.push(s.world_from_body.as_quat().to_array());
            }
        }
        for (k, &i) in self.fins.iter().enumerate() {
            let a = &sim.actuators.actuators[i];
            let tr = &mut self.tracks[self.fin_turns + k];
            stamp(tr);
            if let Payload::Turn { angles_rad, .. } = &mut tr.payload {
                angles_rad.push(a.actual as f32);
            }
            let cmd = a.command.clamp(-a.spec.limit, a.spec.limit);
            push(
                &mut self.tracks[self.fin_plots + k],
                t,
                tick,
                &[a.actual.to_degrees(), cmd.to_degrees()],
            );
        }
        for (k, &i) in self.props.iter().enumerate() {
            let a = &sim.actuators.actuators[i];
            let cmd = a.command.clamp(-a.spec.limit, a.spec.limit);
            push(
                &mut self.tracks[self.rpm_plots + k],
                t,
                tick,
                &[a.actual, cmd],
            );
        }
        push(&mut self.tracks[self.velocity], t, tick, &s.nu[..3]);
        push(&mut self.tracks[self.velocity + 1], t, tick, &s.nu[3..]);
        let acc = sim.acceleration();
        push(&mut self.tracks[self.acceleration], t, tick, &acc[..3]);
        push(&mut self.tracks[self.acceleration + 1], t, tick, &acc[3..]);
        if let (Some(e), Some(g), Some(m)) = (self.errors, self.guidance, &w.run.mission) {
            if let Some(out) = m.last {
                let er = out.errors;
                push(
                    &mut self.tracks[e],
                    t,
                    tick,
                    &[er.along_m, er.cross_m, er.vertical_m],
                );
                let pts = [
                    Some(er.closest_ned_m),
                    out.los_point_ned_m,
                    out.forerunner_ned_m,
                ];
                for (k, p) in pts.into_iter().enumerate() {
                    if let Some(p) = p {
                        let tr = &mut self.tracks[g + k];
                        stamp(tr);
                        if let Payload::Point { points } = &mut tr.payload {
                            points.push(f3(p));
                        }
                    }
                }
            }
        }
        for (k, (spec, r)) in w
            .sensors
            .spec
            .sonar
            .iter()
            .zip(&w.sensors.readings.sonars)
            .enumerate()
        {
            if !spec.enabled || r.at_s < 0.0 {
                continue;
            }
            let (o, d) = r.axis_ned;
            let end = r.hit_ned_m.unwrap_or(o + d * spec.max_range_m);
            let tr = &mut self.tracks[self.sonar_beams + k];
            stamp(tr);
            if let Payload::Beam { strips } = &mut tr.payload {
                strips.push([f3(o), f3(end)]);
            }
            if let Some(range) = r.range_m {
                push(&mut self.tracks[self.sonar_plots + k], t, tick, &[range]);
            }
        }
        self.paths(w, t, tick)?;
        Ok(())
    }

    /// The path (when it changes), the emergency waypoints, the trail.
    fn paths(&mut self, w: &WorldRun, t: f64, tick: i64) -> Result<(), StreamError> {
        let rec = &self.rec;
        rec.set_duration_secs("sim_time", t);
        rec.set_time_sequence("tick", tick);
        if let Some(m) = &w.run.mission {
            let avoiding = w.avoider.as_ref().is_some_and(|a| a.avoiding());
            let leg = m.mission.follower.active();
            if !avoiding && self.last_leg != Some(leg) {
                let end = m
                    .mission
                    .follower
                    .active_segment()
                    .point_at(m.mission.follower.active_segment().length_m().min(1e9));
                rec.log(
                    "log",
                    &rerun::TextLog::new(format!(
                        "t = {t:.2} s: leg {leg} of {}, towards ({:.2}, {:.2}, {:.2}) m NED",
                        m.mission.follower.segments.len(),
                        end.x,
                        end.y,
                        end.z
                    ))
                    .with_level(rerun::TextLogLevel::INFO),
                )?;
                self.last_leg = Some(leg);
            }
            let reference = w
                .avoider
                .as_ref()
                .and_then(|a| a.reference_segments())
                .unwrap_or(&m.mission.follower.segments);
            if reference != self.path_shown.as_slice() {
                let strips: Vec<Vec<[f32; 3]>> = reference
                    .iter()
                    .map(|s| sample_segment(s, 0.25).into_iter().map(f3).collect())
                    .collect();
                rec.log(
                    "world/path",
                    &rerun::LineStrips3D::new(strips)
                        .with_colors([rerun::Color::from_rgb(230, 40, 160)]),
                )?;
                let wps: Vec<[f32; 3]> = reference
                    .iter()
                    .filter_map(|s| match s {
                        Segment::Line { from, .. } => Some(f3(*from)),
                        _ => None,
                    })
                    .collect();
                rec.log(
                    "world/waypoints",
                    &rerun::Points3D::new(wps).with_colors([rerun::Color::WHITE]),
                )?;
                self.path_shown = reference.to_vec();
            }
            let emergency = w
                .avoider
                .as_ref()
                .map(|a| a.waypoints_ned_m.clone())
                .unwrap_or_default();
            if emergency != self.emergency_shown {
                if emergency.is_empty() {
                    rec.log("world/emergency", &rerun::Clear::recursive())?;
                } else {
                    rec.log(
                        "world/emergency",
                        &rerun::LineStrips3D::new([emergency.iter().copied().map(f3)])
                            .with_colors([rerun::Color::from_rgb(60, 230, 90)]),
                    )?;
                }
                self.emergency_shown = emergency;
            }
        }
        let p = w.run.sim.state.position_ned_m;
        if t + 1e-9 >= self.next_trail_s {
            self.next_trail_s += TRAIL_EVERY_S;
            self.trail.push(p);
            if self.trail.len() > TRAIL_MAX_POINTS {
                // Keep every other point: the trail stays bounded over any run.
                self.trail = self.trail.iter().copied().step_by(2).collect();
            }
            let mut pts: Vec<[f32; 3]> = self.trail.iter().copied().map(f3).collect();
            pts.push(f3(p));
            rec.log(
                "world/trail",
                &rerun::LineStrips3D::new([pts])
                    .with_colors([rerun::Color::from_rgb(255, 200, 30)]),
            )?;
        }
        Ok(())
    }

    /// Contacts and avoider actions as text (and contact points), as they happen.
    fn log_events(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        if w.events.len() == self.logged_events {
            return Ok(());
        }
        for e in &w.events[self.logged_events..] {
            let (t, level) = match e {
                WorldEvent::Contact(c) => (c.t_s, rerun::TextLogLevel::WARN),
                WorldEvent::Avoider { t_s, .. } => (*t_s, rerun::TextLogLevel::INFO),
            };
            self.rec.set_duration_secs("sim_time", t);
            self.rec
                .set_time_sequence("tick", w.run.sim.step_index() as i64);
            self.rec
                .log("log", &rerun::TextLog::new(e.to_string()).with_level(level))?;
        }
        self.logged_events = w.events.len();
        let contacts: Vec<[f32; 3]> = w.contacts().map(|c| f3(c.contact.position_ned_m)).collect();
        if !contacts.is_empty() {
            self.rec.log(
                "world/contacts",
                &rerun::Points3D::new(contacts)
                    .with_colors([rerun::Color::from_rgb(255, 30, 30)])
                    .with_radii([0.1]),
            )?;
        }
        Ok(())
    }

    /// Sends what is buffered.
    pub fn flush(&mut self) -> Result<(), StreamError> {
        self.last_flush = std::time::Instant::now();
        for t in &mut self.tracks {
            t.flush(&self.rec)?;
        }
        Ok(())
    }

    /// Sends the rest and waits until the sink has it (the file is complete). For
    /// `Sink::Serve` the servers stay up as long as the returned value lives.
    pub fn finish(mut self) -> Result<Option<Served>, StreamError> {
        self.flush()?;
        let _ = self.rec.flush_blocking();
        match self._web.take() {
            Some(web) => Ok(Some(Served {
                _rec: self.rec.clone(),
                _web: web,
            })),
            None => {
                self.rec.disconnect();
                Ok(None)
            }
        }
    }
}

/// The web viewer and gRPC servers of a finished `Sink::Serve` stream, up while this lives.
pub struct Served {
    _rec: RecordingStream,
    _web: re_web_viewer_server::WebViewerServer,
}

fn push(tr: &mut Track, t: f64, tick: i64, v: &[f64]) {
    tr.stamp(t, tick);
    if let Payload::Scalars { values, .. } = &mut tr.payload {
        values.extend_from_slice(v);
    }
}
