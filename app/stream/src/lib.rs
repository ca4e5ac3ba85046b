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
use file_sink::CheckedFileSink;
pub use file_sink::MAX_RRD_BYTES;
use glam::{DQuat, DVec3};
use layout::Layout;
use rerun::RecordingStream;
use worker::{Batch, Strip, Worker};

mod blueprint;
mod columns;
mod file_sink;
mod frame;
mod layout;
pub mod recovery;
pub mod rerun;
mod scene;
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
    /// The `.rrd` file could not be created or written (the message names it).
    #[error("rerun: {0}")]
    Save(String),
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
    /// The `.rrd` being written, for `Sink::Save`.
    file: Option<CheckedFileSink>,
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
        let mut file = None;
        let rec = match sink {
            Sink::Save(p) => {
                let sink = CheckedFileSink::create(p).map_err(StreamError::Save)?;
                let rec = builder.buffered()?;
                rec.set_sink(Box::new(sink.clone()));
                file = Some(sink);
                rec
            }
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
            file,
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
            // A write that failed ends the run now, not after it has flown to its end.
            if let Some(failed) = self.file.as_ref().and_then(CheckedFileSink::failure) {
                return Err(StreamError::Save(failed));
            }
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
        if let Some(file) = &self.file {
            file.finish().map_err(StreamError::Flush)?;
        }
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
        if self.flush().is_ok() && self.worker.finish().is_ok() {
            // The file closed with its footer: readable up to the last frame.
            if let Some(file) = &self.file {
                if self.rec.flush_blocking().is_ok() {
                    let _ = file.finish();
                }
            }
        }
    }
}

/// The web viewer and gRPC servers of a finished `Sink::Serve` stream, up while this lives.
pub struct Served {
    _rec: RecordingStream,
    _web: re_web_viewer_server::WebViewerServer,
}
