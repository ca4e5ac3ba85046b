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
//! | `world/trail/<k>` | the travelled trail, a point every simulated second, sent with each batch, in pieces of 100 points |
//! | `world/guidance/image_point`, `los_point`, `forerunner` | the law's internal points |
//! | `world/vehicle/sonar` | the beams of the sonars switched on (body frame), labelled, each to the echo of its last ping or to its range |
//! | `world/contacts` | where collisions happened |
//! | `world/platform`, `world/platform/zones`, `world/platform/plan` | a recovery platform's pose every frame; its cage and zones once, in its frame; a `[recovery]` approach's plan in its frame once planned |
//! | `plots/fins/<name>` | actual and commanded deflection (deg) |
//! | `plots/rpm/<name>` | actual and commanded rpm |
//! | `plots/velocity` | u, v, w (m/s), p, q, r (rad/s): DYNASIM's Velocities panel |
//! | `plots/acceleration` | their rates over the last physics step |
//! | `plots/errors` | along-track, cross-track, vertical-track error (m) |
//! | `plots/sonar/<name>` | each sonar's range (m) |
//! | `log` | collisions, avoider actions, the mission's leg changes (TextLog) |
//!
//! Timelines: `sim_time` (simulated seconds) and `tick` (physics steps). Frames are decimated
//! to `hz` per simulated second and sent as columns in batches (4096 frames, or half a second
//! of wall time, whichever comes first), so a run much faster than real time does not flood
//! the viewer. A row equal to the entity's previous one is not repeated (a settled fin, a
//! constant rpm, a sonar between pings): plots still get the last frame of each hold, so the
//! lines drawn are those of every frame, and the viewer's latest-at lookup gives every other
//! entity its value at any time.

use columns::{Feed, Frames, Kind, Track};
use dynasim_scene::mesh::Mesh;
use dynasim_scene::scene::{
    fin_plate, overlay_mesh, sample_segment, terrain_mesh, vehicle_mesh, Overlay, Style,
    VehicleView,
};
use dynasim_sim::guidance::path::Segment;
use dynasim_sim::sensors::beam_axis_body;
use dynasim_sim::vehicle::ActuatorKind;
use dynasim_world::run::{WorldEvent, WorldRun};
use glam::{DQuat, DVec3};
use rerun::RecordingStream;
use worker::{Batch, Strip, Worker};

mod blueprint;
mod columns;
pub mod recovery;
pub mod rerun;
mod worker;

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
    /// The thread sending the columns failed.
    #[error("rerun stream worker: {0}")]
    Worker(String),
    /// The sink did not take everything at the end (a write failed, the viewer went away).
    #[error("rerun: the recording is incomplete: {0}")]
    Flush(String),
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
/// Trail spacing in the stream (s of simulated time) and the points of a piece of it.
const TRAIL_POINT_EVERY_S: f64 = 1.0;
const TRAIL_PIECE_POINTS: usize = 100;

/// A run being streamed.
pub struct RerunStream {
    rec: RecordingStream,
    worker: Worker,
    /// The web viewer's URL, for `Sink::Serve`.
    pub url: Option<String>,
    _web: Option<re_web_viewer_server::WebViewerServer>,
    every_s: f64,
    next_s: f64,
    next_trail_s: f64,
    /// When the trail last grew, if it has not been sent since.
    trail_at: Option<(f64, i64)>,
    /// Whole lines for the next batch.
    strips: Vec<Strip>,
    /// The trail's latest piece.
    trail: Vec<DVec3>,
    trail_piece: usize,
    /// Frames since the last flush, as the worker's feed reads them.
    pending: Frames,
    /// What each frame sends, for the run as it is now configured.
    layout: Layout,
    logged_events: usize,
    path_shown: Vec<Segment>,
    /// Whether the recovery approach's plan has been sent (`world/platform/plan`).
    approach_plan_shown: bool,
    emergency_shown: Vec<DVec3>,
    last_leg: Option<usize>,
    last_flush: std::time::Instant,
    /// `frames` at the last flush.
    flushed_frames: u64,
    /// Frames logged so far.
    pub frames: u64,
    /// Added to the run's simulated time (s) and step count on the stream's timelines: after
    /// a restart of the session they go on from where they were.
    offset: (f64, i64),
    /// The timelines' time and tick at the last frame.
    last: (f64, i64),
}

impl std::fmt::Debug for RerunStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RerunStream")
            .field("url", &self.url)
            .field("frames", &self.frames)
            .finish()
    }
}

/// What each frame sends for a run as it is configured: the actuators and sonars behind the
/// entities fed every frame ([`Layout::of`] also gives the worker's [`Feed`] of them).
#[derive(Debug)]
struct Layout {
    /// Values a frame.
    width: usize,
    /// The fins' actuator indices.
    fins: Vec<usize>,
    /// The propellers' actuator indices.
    props: Vec<usize>,
    /// Whether there are guidance errors and points (a mission).
    guided: bool,
    /// The sonars switched on (their beams go in one entity).
    sonars_on: Vec<usize>,
    /// Their mounts and axes in the body frame.
    beams_body: Vec<(DVec3, DVec3)>,
    /// Whether the run has a recovery platform (its pose is fed every frame).
    platform: bool,
}

impl Layout {
    fn of(w: &WorldRun) -> (Layout, Feed) {
        let sim = &w.run.sim;
        let model = &sim.model;
        let fins: Vec<usize> = (0..model.actuators.len())
            .filter(|&i| model.actuators[i].kind == ActuatorKind::Fin)
            .collect();
        let props: Vec<usize> = (0..model.actuators.len())
            .filter(|&i| model.actuators[i].kind == ActuatorKind::Propeller)
            .collect();
        // The entities fed every frame, in the order `frame` writes their values.
        let mut tracks = vec![Track::new("world/vehicle", Kind::Pose, 7)];
        for f in &model.spec.fins {
            let axis = DVec3::from_array(f.span_axis).normalize_or_zero();
            tracks.push(Track::new(
                format!("world/vehicle/fins/{}", f.name),
                Kind::Turn { axis: f3(axis) },
                1,
            ));
        }
        for &i in &fins {
            let path = format!("plots/fins/{}", model.actuators[i].name);
            tracks.push(Track::scalars(path, 2));
        }
        for &i in &props {
            let path = format!("plots/rpm/{}", model.actuators[i].name);
            tracks.push(Track::scalars(path, 2));
        }
        tracks.push(Track::scalars("plots/velocity", 6));
        tracks.push(Track::scalars("plots/acceleration", 6));
        let guided = w.run.mission.is_some();
        if guided {
            tracks.push(Track::scalars("plots/errors", 3));
            for name in ["image_point", "los_point", "forerunner"] {
                tracks.push(Track::new(format!("world/guidance/{name}"), Kind::Point, 3));
            }
        }
        let sonars_on: Vec<usize> = (0..w.sensors.spec.sonar.len())
            .filter(|&k| w.sensors.spec.sonar[k].enabled)
            .collect();
        if !sonars_on.is_empty() {
            tracks.push(Track::new(
                "world/vehicle/sonar",
                Kind::Beams,
                6 * sonars_on.len(),
            ));
        }
        for s in &w.sensors.spec.sonar {
            tracks.push(Track::scalars(format!("plots/sonar/{}", s.name), 1));
        }
        let platform = w.platform.is_some();
        if platform {
            tracks.push(Track::new("world/platform", Kind::Pose, 7));
        }
        let feed = Feed { tracks };
        let beams_body = sonars_on
            .iter()
            .map(|&k| {
                let s = &w.sensors.spec.sonar[k];
                let axis = beam_axis_body(s.bearing_deg.to_radians(), s.elevation_deg.to_radians());
                (
                    s.position_body_m.map_or(DVec3::ZERO, DVec3::from_array),
                    axis,
                )
            })
            .collect();
        let layout = Layout {
            width: feed.width(),
            fins,
            props,
            guided,
            sonars_on,
            beams_body,
            platform,
        };
        (layout, feed)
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
        let (layout, feed) = Layout::of(w);
        let mut stream = RerunStream {
            worker: Worker::start(rec.clone(), feed)?,
            rec,
            url,
            _web: web,
            every_s: 1.0 / hz,
            next_s: 0.0,
            next_trail_s: 0.0,
            trail_at: None,
            strips: Vec::new(),
            trail: Vec::new(),
            trail_piece: 0,
            pending: Frames::default(),
            layout,
            logged_events: 0,
            path_shown: Vec::new(),
            approach_plan_shown: false,
            emergency_shown: Vec::new(),
            last_leg: None,
            last_flush: std::time::Instant::now(),
            flushed_frames: 0,
            frames: 0,
            offset: (0.0, 0),
            last: (0.0, 0),
        };
        stream.log_scene(w, obstacles)?;
        stream.log_names(w)?;
        stream.send_layout()?;
        Ok(stream)
    }

    /// The run's configuration changed (a mission started or stopped, a sonar was switched):
    /// what is sent each frame is laid out anew, from the next frame on.
    fn reconfigure(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        self.flush()?;
        self.worker.finish()?;
        let (layout, feed) = Layout::of(w);
        self.worker = Worker::start(self.rec.clone(), feed)?;
        self.pending = Frames::default();
        self.layout = layout;
        self.log_names(w)
    }

    /// Whether `w` has what the present layout was made for.
    fn laid_out_for(&self, w: &WorldRun) -> bool {
        let mut on = w
            .sensors
            .spec
            .sonar
            .iter()
            .enumerate()
            .filter(|(_, s)| s.enabled)
            .map(|(k, _)| k);
        self.layout.guided == w.run.mission.is_some()
            && on.by_ref().eq(self.layout.sonars_on.iter().copied())
    }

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
    fn log_scene(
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

    /// The names of the plotted series and of the sonar beams, for the present layout.
    fn log_names(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        let rec = &self.rec;
        let pair = |a: &str, b: &str| rerun::SeriesLines::new().with_names([a, b]);
        let model = &w.run.sim.model;
        for &i in &self.layout.fins {
            let p = format!("plots/fins/{}", model.actuators[i].name);
            rec.log_static(p.as_str(), &pair("actual (deg)", "command (deg)"))?;
        }
        for &i in &self.layout.props {
            let p = format!("plots/rpm/{}", model.actuators[i].name);
            rec.log_static(p.as_str(), &pair("actual (rpm)", "command (rpm)"))?;
        }
        let triple = |a: &str, b: &str, c: &str| rerun::SeriesLines::new().with_names([a, b, c]);
        rec.log_static(
            "plots/velocity",
            &rerun::SeriesLines::new().with_names([
                "u (m/s)",
                "v (m/s)",
                "w (m/s)",
                "p (rad/s)",
                "q (rad/s)",
                "r (rad/s)",
            ]),
        )?;
        rec.log_static(
            "plots/acceleration",
            &rerun::SeriesLines::new().with_names([
                "du/dt (m/s²)",
                "dv/dt (m/s²)",
                "dw/dt (m/s²)",
                "dp/dt (rad/s²)",
                "dq/dt (rad/s²)",
                "dr/dt (rad/s²)",
            ]),
        )?;
        if !self.layout.sonars_on.is_empty() {
            let names = self
                .layout
                .sonars_on
                .iter()
                .map(|&k| rerun::Text::from(format!("sonar {}", w.sensors.spec.sonar[k].name)));
            rec.log_static(
                "world/vehicle/sonar",
                &rerun::LineStrips3D::update_fields()
                    .with_labels(names)
                    .with_colors([rerun::Color::from_rgb(80, 220, 255)]),
            )?;
        }
        if self.layout.guided {
            rec.log_static(
                "plots/errors",
                &triple("along-track (m)", "cross-track (m)", "vertical (m)"),
            )?;
        }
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
        // Simulated seconds as the timeline the viewer opens on (not the tick counter).
        let blueprint = Blueprint::new(layout)
            .with_time_panel(rerun::blueprint::TimePanel::new().with_timeline("sim_time"));
        let mut msgs = blueprint::messages(&blueprint)?;
        blueprint::whole_run_in_plots(&mut msgs.0, "sim_time")?;
        self.rec.send_blueprint(msgs.0, msgs.1);
        Ok(())
    }

    /// Takes note of the run after a step; logs a frame when one is due.
    pub fn observe(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        if !self.laid_out_for(w) {
            self.reconfigure(w)?;
        }
        self.log_events(w)?;
        let sim = &w.run.sim;
        let t = sim.time_s() + self.offset.0;
        if t + 0.5 * sim.dt_s < self.next_s {
            return Ok(());
        }
        self.next_s += self.every_s;
        self.frame(w)?;
        // In batches (cheap for a run far faster than real time), but at least twice a second
        // of wall time (a live viewer keeps up with a paced run).
        let pending = self.frames - self.flushed_frames;
        if pending >= BATCH_ROWS as u64
            || (pending % 8 == 0
                && self.last_flush.elapsed() >= std::time::Duration::from_millis(500))
        {
            self.flush()?;
        }
        Ok(())
    }

    /// Copies a frame's numbers for the worker, in the feed's order (see `new`).
    fn frame(&mut self, w: &WorldRun) -> Result<(), StreamError> {
        let sim = &w.run.sim;
        let (t, tick) = (
            sim.time_s() + self.offset.0,
            sim.step_index() as i64 + self.offset.1,
        );
        self.last = (t, tick);
        let s = &sim.state;
        self.frames += 1;
        let f = &mut self.pending;
        f.times_s.push(t);
        f.ticks.push(tick);
        let v = &mut f.values;
        let start = v.len();
        let (p, q) = (s.position_ned_m, s.world_from_body);
        v.extend_from_slice(&[p.x, p.y, p.z, q.x, q.y, q.z, q.w]);
        let acts = &sim.actuators.actuators;
        v.extend(self.layout.fins.iter().map(|&i| acts[i].actual));
        let limited = |i: usize| {
            let a = &acts[i];
            (a.actual, a.command.clamp(-a.spec.limit, a.spec.limit))
        };
        for &i in &self.layout.fins {
            let (actual, cmd) = limited(i);
            v.extend_from_slice(&[actual.to_degrees(), cmd.to_degrees()]);
        }
        for &i in &self.layout.props {
            let (actual, cmd) = limited(i);
            v.extend_from_slice(&[actual, cmd]);
        }
        v.extend_from_slice(&s.nu);
        v.extend_from_slice(&sim.step_acceleration());
        if self.layout.guided {
            // Errors, then the image point, LOS point and forerunner; NaN where absent.
            let out = w.run.mission.as_ref().and_then(|m| m.last);
            let nan3 = [f64::NAN; 3];
            let pt = |p: Option<DVec3>| p.map_or(nan3, |p| p.to_array());
            let e = out.map(|o| o.errors);
            v.extend_from_slice(&e.map_or(nan3, |e| [e.along_m, e.cross_m, e.vertical_m]));
            v.extend_from_slice(&pt(e.map(|e| e.closest_ned_m)));
            v.extend_from_slice(&pt(out.and_then(|o| o.los_point_ned_m)));
            v.extend_from_slice(&pt(out.and_then(|o| o.forerunner_ned_m)));
        }
        // Each beam in the body frame, from its mount along its axis to the echo of its last
        // ping or to its range (so that it changes only when an echo does), once every sonar
        // switched on has pinged.
        let sonar = &w.sensors;
        if !self.layout.sonars_on.is_empty() {
            let pinged = self
                .layout
                .sonars_on
                .iter()
                .all(|&k| sonar.readings.sonars[k].at_s >= 0.0);
            for (&k, &(o, axis)) in self.layout.sonars_on.iter().zip(&self.layout.beams_body) {
                let (spec, r) = (&sonar.spec.sonar[k], &sonar.readings.sonars[k]);
                let reach = r
                    .hit_ned_m
                    .map_or(spec.max_range_m, |h| h.distance(r.axis_ned.0));
                let end = o + axis * reach;
                if pinged {
                    v.extend_from_slice(&[o.x, o.y, o.z, end.x, end.y, end.z]);
                } else {
                    v.extend_from_slice(&[f64::NAN; 6]);
                }
            }
        }
        v.extend(
            sonar
                .readings
                .sonars
                .iter()
                .map(|r| r.range_m.unwrap_or(f64::NAN)),
        );
        if let (true, Some(pw)) = (self.layout.platform, &w.platform) {
            // The platform's frame: where its recovery point is and how it is turned.
            let pose = pw.platform.pose(sim.time_s());
            let q = pose.world_from_platform();
            let o = pose.origin_ned_m;
            v.extend_from_slice(&[o.x, o.y, o.z, q.x, q.y, q.z, q.w]);
        }
        debug_assert_eq!(v.len() - start, self.layout.width, "a frame's values");
        self.paths(w, t, tick)?;
        Ok(())
    }

    /// The path (when it changes), the emergency waypoints, the trail.
    fn paths(&mut self, w: &WorldRun, t: f64, tick: i64) -> Result<(), StreamError> {
        let rec = &self.rec;
        // Logged at the frame's time (set only when something is logged: it costs).
        let mut timed = false;
        let mut at_frame = || {
            if !timed {
                rec.set_duration_secs("sim_time", t);
                rec.set_time_sequence("tick", tick);
                timed = true;
            }
        };
        // The recovery approach's plan, once it is planned: fixed in the platform's frame, so
        // under `world/platform` it moves with it.
        if let Some(plan) = w.run.approach.as_ref().and_then(|a| a.plan()) {
            if !self.approach_plan_shown {
                at_frame();
                rec.log(
                    "world/platform/plan",
                    &rerun::LineStrips3D::new([plan.points.iter().map(|p| f3(p.position_m))])
                        .with_colors([rerun::Color::from_rgb(230, 40, 160)]),
                )?;
                self.approach_plan_shown = true;
            }
        }
        if let Some(m) = &w.run.mission {
            let avoiding = w.avoider.as_ref().is_some_and(|a| a.avoiding());
            let leg = m.mission.follower.active();
            if !avoiding && self.last_leg != Some(leg) {
                let end = m
                    .mission
                    .follower
                    .active_segment()
                    .point_at(m.mission.follower.active_segment().length_m().min(1e9));
                at_frame();
                rec.log(
                    "log",
                    &rerun::TextLog::new(format!(
                        "t = {:.2} s: leg {leg} of {}, towards ({:.2}, {:.2}, {:.2}) m NED",
                        w.run.sim.time_s(),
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
                at_frame();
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
            let emergency: &[DVec3] = w
                .avoider
                .as_ref()
                .map_or(&[], |a| a.waypoints_ned_m.as_slice());
            if emergency != self.emergency_shown.as_slice() {
                at_frame();
                if emergency.is_empty() {
                    rec.log("world/emergency", &rerun::Clear::recursive())?;
                } else {
                    rec.log(
                        "world/emergency",
                        &rerun::LineStrips3D::new([emergency.iter().copied().map(f3)])
                            .with_colors([rerun::Color::from_rgb(60, 230, 90)]),
                    )?;
                }
                self.emergency_shown = emergency.to_vec();
            }
        }
        if t + 1e-9 >= self.next_trail_s {
            while self.next_trail_s <= t + 1e-9 {
                self.next_trail_s += TRAIL_POINT_EVERY_S;
            }
            self.trail.push(w.run.sim.state.position_ned_m);
            self.trail_at = Some((t, tick));
            if self.trail.len() > TRAIL_PIECE_POINTS {
                // In pieces, so that what is sent at each flush stays short: a full piece is
                // sent once more and never again, and the next starts where it ended.
                if let Some(piece) = self.trail_strip() {
                    self.strips.push(piece);
                }
                let end = self.trail[self.trail.len() - 1];
                self.trail.clear();
                self.trail.push(end);
                self.trail_piece += 1;
            }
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
                WorldEvent::CommandRefused(c) => (c.t_s, rerun::TextLogLevel::WARN),
                WorldEvent::Avoider { t_s, .. } | WorldEvent::Recovery { t_s, .. } => {
                    (*t_s, rerun::TextLogLevel::INFO)
                }
            };
            self.rec.set_duration_secs("sim_time", t + self.offset.0);
            self.rec
                .set_time_sequence("tick", w.run.sim.step_index() as i64 + self.offset.1);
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

    /// The trail's latest piece, if it grew since it was last sent.
    fn trail_strip(&mut self) -> Option<Strip> {
        let (t_s, tick) = self.trail_at.take()?;
        Some(Strip {
            path: format!("world/trail/{:04}", self.trail_piece),
            t_s,
            tick,
            points: self.trail.iter().copied().map(f3).collect(),
            color: rerun::Color::from_rgb(255, 200, 30),
        })
    }

    /// Hands what is buffered to the worker, which sends it.
    pub fn flush(&mut self) -> Result<(), StreamError> {
        self.last_flush = std::time::Instant::now();
        self.flushed_frames = self.frames;
        let mut strips = std::mem::take(&mut self.strips);
        strips.extend(self.trail_strip());
        if self.pending.len() == 0 && strips.is_empty() {
            return Ok(());
        }
        let next = self
            .worker
            .spare()
            .unwrap_or_else(|| self.pending.empty_like());
        let frames = std::mem::replace(&mut self.pending, next);
        self.worker.hand_over(Batch { frames, strips })
    }

    /// Sends the rest and waits until the sink has it (the file is complete); an error when
    /// the sink could not take it all (a failed write, a viewer gone). For `Sink::Serve` the
    /// servers stay up as long as the returned value lives.
    pub fn finish(mut self) -> Result<Option<Served>, StreamError> {
        self.flush()?;
        self.worker.finish()?;
        self.rec
            .flush_blocking()
            .map_err(|e| StreamError::Flush(e.to_string()))?;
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

impl Drop for RerunStream {
    /// A stream dropped without `finish` (a run that stopped on an error) still sends what it
    /// has buffered: the recording keeps everything up to the last frame.
    fn drop(&mut self) {
        if self.flush().is_ok() {
            let _ = self.worker.finish();
        }
    }
}

/// The web viewer and gRPC servers of a finished `Sink::Serve` stream, up while this lives.
pub struct Served {
    _rec: RecordingStream,
    _web: re_web_viewer_server::WebViewerServer,
}
