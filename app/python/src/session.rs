//! `run_columns` (a whole run, its log as columns) and `Session` (a run stepped from Python).

use crate::convert::f64_bytes;
use crate::errors::{self, OrPy};
use crate::scenario::PyScenario;
use dynasim_ops::headless::{log_every_steps, log_hz, run_with, RunOptions, RunSummary};
use dynasim_ops::streaming::{StreamOptions, Streamer};
use dynasim_render::SceneRenderer;
use dynasim_scene::{CameraKind, Tracker};
use dynasim_sim::mission::MissionSpec;
use dynasim_sim::vehicle::ActuatorKind;
use dynasim_stream::{RerunStream, Sink};
use dynasim_world::WorldRun;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

/// The most memory `run_columns` may take for its columns (bytes, estimated before it starts at
/// 8 bytes a cell, every column a run can have counted).
const COLUMNS_LIMIT_BYTES: f64 = 4e9;

/// The log of a run as columns: the CSV's columns in its order, `contact_surface` as text and
/// every other column as f64 (NaN where the CSV's cell is empty).
struct ColumnLog {
    names: Vec<String>,
    /// Where `contact_surface` stands among `names`.
    surface_at: usize,
    numeric: Vec<Vec<f64>>,
    surface: Vec<Option<String>>,
    scratch: Vec<Option<f64>>,
}

/// A run whose columns would not fit in memory (the message says by how much), refused
/// before its first step.
#[derive(Debug)]
struct TooBig(String);

impl std::fmt::Display for TooBig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for TooBig {}

/// The index of the text column among the CSV's columns.
fn surface_index(w: &WorldRun) -> usize {
    dynasim_sim::csv_log::columns(&w.run).len()
}

/// Every column's name, as the CSV's header has them.
fn column_names(w: &WorldRun) -> Vec<String> {
    let mut names = dynasim_sim::csv_log::columns(&w.run);
    names.extend(w.csv_columns());
    names
}

/// One row's cells: the numeric ones in column order (the text column left out) into `out`,
/// and the contact's surface. Takes the contact latched since the last row, as the CSV does.
fn row(w: &mut WorldRun, out: &mut Vec<Option<f64>>) -> Option<String> {
    out.clear();
    dynasim_sim::csv_log::values(&w.run, out);
    let contact = w.take_row_contact();
    out.push(contact.map(|c| c.contact.normal_speed_mps));
    w.world_values(out);
    contact.map(|c| c.contact.surface.to_string())
}

impl ColumnLog {
    /// The log of `w` at a row every `every` steps, refused if its columns would pass
    /// [`COLUMNS_LIMIT_BYTES`] (8 bytes a cell), as the CLI refuses a CSV past its limit.
    fn new(w: &WorldRun, every: u64) -> Result<ColumnLog, TooBig> {
        let names = column_names(w);
        let (rows, _) = dynasim_ops::headless::csv_estimate(w.run.total_steps, every, names.len());
        let bytes = rows as f64 * names.len() as f64 * 8.0;
        if bytes > COLUMNS_LIMIT_BYTES {
            return Err(TooBig(format!(
                "the run's columns would take about {:.1} GB ({rows} rows of {} columns), above \
                 the limit of {:.0} GB: lower log_hz or duration_s, or step a Session and keep \
                 what you need",
                bytes / 1e9,
                names.len(),
                COLUMNS_LIMIT_BYTES / 1e9
            )));
        }
        Ok(ColumnLog {
            surface_at: surface_index(w),
            numeric: vec![Vec::new(); names.len() - 1],
            names,
            surface: Vec::new(),
            scratch: Vec::with_capacity(64),
        })
    }

    fn record(&mut self, w: &mut WorldRun) {
        let surface = row(w, &mut self.scratch);
        for (col, v) in self.numeric.iter_mut().zip(&self.scratch) {
            col.push(v.unwrap_or(f64::NAN));
        }
        self.surface.push(surface);
    }
}

/// The stream `rerun` (an `.rrd` file) asks for, its rate checked and, unless `endless` (a
/// session with no length to check against), its size, as the CLI checks them.
fn stream_options(
    py: Python<'_>,
    s: &dynasim_sim::Scenario,
    rerun: Option<PathBuf>,
    rerun_hz: f64,
    endless: bool,
) -> PyResult<StreamOptions> {
    let options = StreamOptions::new(rerun.map(Sink::Save), rerun_hz).map_err(|e| {
        let message = e.to_string().replacen("--rerun-hz: ", "", 1);
        errors::argument(py, "rerun_hz", message)
    })?;
    if !endless {
        options
            .check_size(s)
            .map_err(|e| errors::argument(py, "rerun", e.to_string()))?;
    }
    Ok(options)
}

/// A rerun recording that failed (a file it could not write).
fn stream_error(e: dynasim_stream::StreamError) -> PyErr {
    errors::DynasimError::new_err(format!("rerun: {e}"))
}

/// A command's value, finite (`name` names it in the error).
fn finite(py: Python<'_>, name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(errors::argument(
            py,
            name,
            format!("expected a finite command, got {value}"),
        ))
    }
}

/// The summary as a dict.
fn summary_dict<'py>(py: Python<'py>, s: &RunSummary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", s.steps)?;
    d.set_item("sim_time_s", s.sim_time_s)?;
    d.set_item("wall_s", s.wall_s)?;
    d.set_item("rows", s.rows)?;
    d.set_item("distance_m", s.distance_m)?;
    d.set_item("max_depth_m", s.max_depth_m)?;
    d.set_item("final_position_ned_m", s.final_position_m.to_vec())?;
    d.set_item("final_attitude_deg", s.final_attitude_deg.to_vec())?;
    d.set_item("final_speed_mps", s.final_speed_mps)?;
    d.set_item("contacts", s.contacts)?;
    Ok(d)
}

/// Runs a scenario to its end as `dynasim run --csv` does, and returns its log as columns:
/// `{"columns": [...], "surface_index": i, "numeric": [bytes, ...], "surface": [...],
/// "summary": {...}, "events": [...]}`.
///
/// `rerun`: also save the run for rerun's viewer to this `.rrd` file at `rerun_hz` frames a
/// simulated second, as `dynasim run --rerun save FILE` does.
#[pyfunction]
#[pyo3(signature = (scenario, log_hz = None, rerun = None, rerun_hz = 30.0))]
pub fn run_columns<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    log_hz: Option<f64>,
    rerun: Option<PathBuf>,
    rerun_hz: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let (s, terrain) = scenario.prepared(py)?;
    let options = stream_options(py, &s, rerun, rerun_hz, false)?;
    let hz = self::log_hz(log_hz, &s, "log_hz")
        .map_err(|e| errors::argument(py, "log_hz", e.to_string().replacen("log_hz: ", "", 1)))?;
    let every = log_every_steps(hz, s.spec.dt_s);
    let opts = RunOptions {
        csv: None,
        log_hz: hz,
        realtime: false,
        log_events: false,
        noise_seed: None,
    };
    let mut log: Option<ColumnLog> = None;
    let mut streamer = Streamer::new(options, &s.spec.obstacles);
    let result = errors::interruptible(py, |cancel| -> anyhow::Result<RunSummary> {
        let r = run_with(&s, terrain, &opts, &mut |w| {
            if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                anyhow::bail!("interrupted");
            }
            let l = match log.as_mut() {
                Some(l) => l,
                None => log.insert(ColumnLog::new(w, every)?),
            };
            if w.run.sim.step_index() % every == 0 {
                l.record(w);
            }
            streamer.observe(w)?;
            Ok(())
        });
        // What was streamed, up to a failure too, is written and the file closed.
        let finished = streamer.finish();
        let summary = r?;
        finished?;
        Ok(summary)
    })?;
    let summary = result.map_err(|e| match e.downcast_ref::<TooBig>() {
        Some(t) => errors::argument(py, "log_hz", t.0.clone()),
        None => errors::any(py, &e),
    })?;
    let Some(log) = log else {
        return Err(errors::DynasimError::new_err("the run never started"));
    };
    columns_dict(py, &log, &summary)
}

/// The log and summary of a run as `run_columns` returns them.
fn columns_dict<'py>(
    py: Python<'py>,
    log: &ColumnLog,
    summary: &RunSummary,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("columns", &log.names)?;
    d.set_item("surface_index", log.surface_at)?;
    let numeric = PyList::empty(py);
    for col in &log.numeric {
        numeric.append(f64_bytes(py, col)?)?;
    }
    d.set_item("numeric", numeric)?;
    d.set_item("surface", &log.surface)?;
    let sd = summary_dict(py, summary)?;
    sd.set_item("rows", log.surface.len())?;
    d.set_item("summary", sd)?;
    d.set_item("events", &summary.events)?;
    Ok(d)
}

/// A session's run at one instant (`Session.get_state()`); `Session.set_state` puts a session
/// of the same scenario back to it, and it steps on from there exactly as it did the first
/// time.
#[pyclass(module = "dynasim._dynasim", frozen)]
pub struct SessionState {
    snapshot: dynasim_world::WorldSnapshot,
    spec: dynasim_sim::scenario::ScenarioSpec,
}

#[pymethods]
impl SessionState {
    /// Simulated time of the state (s).
    #[getter]
    fn t_s(&self) -> f64 {
        self.snapshot.t_s()
    }

    fn __repr__(&self) -> String {
        format!("<dynasim.SessionState at t = {} s>", self.snapshot.t_s())
    }
}

/// Steps between two looks for a pending signal (Ctrl-C) in `Session.step`: a few
/// milliseconds of stepping, so an interrupt is answered at once and the look costs nothing.
const STEPS_BETWEEN_SIGNAL_CHECKS: u64 = 2_000;

/// A scenario run stepped from Python: commands, missions, state, sensors, contacts, pictures.
#[pyclass(module = "dynasim._dynasim")]
pub struct Session {
    world: WorldRun,
    tracker: Tracker,
    renderer: Option<SceneRenderer>,
    scenario: dynasim_sim::Scenario,
    endless: bool,
    scratch: Vec<Option<f64>>,
    /// The `.rrd` being written, if asked for (behind a lock only so that the session is
    /// `Sync`: it is reached through `&mut self`).
    stream: Option<Mutex<RerunStream>>,
    /// The rows recorded as it steps (`record=True`), every `.1` steps, and the run's
    /// distance and deepest point so far, for `to_run`.
    record: Option<Recording>,
}

/// What a recording session keeps for `Session.to_run`: the CSV's rows as `dynasim.run`
/// gathers them, at the same steps.
struct Recording {
    log: ColumnLog,
    every: u64,
    distance_m: f64,
    max_depth_m: f64,
    last_ned_m: [f64; 3],
}

impl Recording {
    /// After a step (and at time 0): the row, when one is due, and the track.
    fn observe(&mut self, w: &mut WorldRun) {
        if w.run.sim.step_index() % self.every == 0 {
            self.log.record(w);
        }
        let p = w.run.sim.state.position_ned_m.to_array();
        // |p - last| as `dynasim run`'s summary takes it (glam's length: (x² + y²) + z²).
        let [dx, dy, dz] = [0, 1, 2].map(|i| p[i] - self.last_ned_m[i]);
        self.distance_m += (dx * dx + dy * dy + dz * dz).sqrt();
        self.last_ned_m = p;
        self.max_depth_m = self.max_depth_m.max(p[2]);
    }
}

/// Numbers of a run's state in `state_numbers` (and first in `Session.state_vector`).
pub(crate) const STATE_WIDTH: usize = 17;

/// A run's state as [`STATE_WIDTH`] numbers, appended to `out`: t_s, x, y, z (m, NED), roll,
/// pitch, yaw (rad), the quaternion w, x, y, z (world from body), u, v, w (m/s), p, q, r
/// (rad/s, body).
pub(crate) fn state_numbers(w: &WorldRun, out: &mut Vec<f64>) {
    let sim = &w.run.sim;
    let s = &sim.state;
    let (roll, pitch, yaw) = sim.euler_rad();
    let q = s.world_from_body;
    let p = s.position_ned_m;
    out.extend_from_slice(&[
        sim.time_s(),
        p.x,
        p.y,
        p.z,
        roll,
        pitch,
        yaw,
        q.w,
        q.x,
        q.y,
        q.z,
    ]);
    out.extend_from_slice(&s.nu);
}

/// The members of `model`'s actuator group `name`, or an error naming the groups it has.
pub(crate) fn group_members(
    py: Python<'_>,
    model: &dynasim_sim::VehicleModel,
    name: &str,
) -> PyResult<Vec<usize>> {
    model.group(name).map(<[usize]>::to_vec).ok_or_else(|| {
        let known: Vec<&str> = model.groups.iter().map(|(n, _)| n.as_str()).collect();
        errors::argument(
            py,
            name,
            format!(
                "vehicle {} has no actuator group `{name}` (it has {})",
                model.spec.name,
                known.join(", ")
            ),
        )
    })
}

/// Each of `model`'s actuators: (name, "fin" or "propeller", limit in rad or rpm).
pub(crate) fn actuator_list(model: &dynasim_sim::VehicleModel) -> Vec<(String, &'static str, f64)> {
    model
        .actuators
        .iter()
        .map(|a| {
            let kind = match a.kind {
                ActuatorKind::Fin => "fin",
                ActuatorKind::Propeller => "propeller",
            };
            (a.name.clone(), kind, a.limit)
        })
        .collect()
}

impl Session {
    fn group(&self, py: Python<'_>, name: &str) -> PyResult<Vec<usize>> {
        group_members(py, &self.world.run.sim.model, name)
    }
}

#[pymethods]
impl Session {
    /// Sets `scenario` up in its world at time 0. `endless`: step past `duration_s` (an
    /// interactive session, an environment), else stepping stops at the end. `rerun`: save
    /// the session for rerun's viewer to this `.rrd` file at `rerun_hz` frames a simulated
    /// second as it steps (closed by `close_rerun`, or when the session goes).
    ///
    /// `record`: keep the CSV's rows (at `log_hz`, the scenario's rate by default) as it
    /// steps, for `to_run()`; not with `endless` (the rows would have no end).
    #[new]
    #[pyo3(signature = (scenario, endless = false, rerun = None, rerun_hz = 30.0, record = false, log_hz = None))]
    fn new(
        py: Python<'_>,
        scenario: &PyScenario,
        endless: bool,
        rerun: Option<PathBuf>,
        rerun_hz: f64,
        record: bool,
        log_hz: Option<f64>,
    ) -> PyResult<Session> {
        if record && endless {
            return Err(errors::argument(
                py,
                "record",
                "an endless session has no end to record to: record a session of the scenario's \
                 duration, or keep rows from row() as it steps",
            ));
        }
        let (s, terrain) = scenario.prepared(py)?;
        let options = stream_options(py, &s, rerun, rerun_hz, endless)?;
        let mut world = py.detach(|| WorldRun::new(&s, terrain));
        if endless {
            world.run.run_endlessly();
        }
        let record = if record {
            let hz = self::log_hz(log_hz, &s, "log_hz").map_err(|e| {
                errors::argument(py, "log_hz", e.to_string().replacen("log_hz: ", "", 1))
            })?;
            let every = log_every_steps(hz, s.spec.dt_s);
            let log =
                ColumnLog::new(&world, every).map_err(|t| errors::argument(py, "log_hz", t.0))?;
            let p = world.run.sim.state.position_ned_m.to_array();
            let mut r = Recording {
                log,
                every,
                distance_m: 0.0,
                max_depth_m: p[2],
                last_ned_m: p,
            };
            r.observe(&mut world);
            Some(r)
        } else {
            None
        };
        let mut tracker = Tracker::new(0.2);
        tracker.observe(&world);
        let stream = match options.sink() {
            Some(sink) => {
                let mut st = RerunStream::new(sink, &world, &s.spec.obstacles, options.rate_hz())
                    .map_err(stream_error)?;
                st.observe(&world).map_err(stream_error)?;
                Some(Mutex::new(st))
            }
            None => None,
        };
        Ok(Session {
            world,
            tracker,
            renderer: None,
            scenario: s,
            endless,
            scratch: Vec::with_capacity(64),
            stream,
            record,
        })
    }

    /// What a recording session (`record=True`) has stepped, as `run_columns` gives a whole
    /// run: the CSV's columns at the same steps, the summary, the events.
    fn to_run<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let Some(r) = &self.record else {
            return Err(errors::argument(
                py,
                "record",
                "the session was not made with record=True, so it kept no rows",
            ));
        };
        let w = &self.world;
        let sim = &w.run.sim;
        let (roll, pitch, yaw) = sim.euler_rad();
        let st = &sim.state;
        let summary = RunSummary {
            steps: sim.step_index(),
            sim_time_s: sim.time_s(),
            wall_s: 0.0,
            rows: r.log.surface.len() as u64,
            distance_m: r.distance_m,
            max_depth_m: r.max_depth_m,
            final_position_m: st.position_ned_m.to_array(),
            final_attitude_deg: [roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()],
            final_speed_mps: (st.nu[0] * st.nu[0] + st.nu[1] * st.nu[1] + st.nu[2] * st.nu[2])
                .sqrt(),
            contacts: w.contacts().count(),
            events: w.events.iter().map(|e| e.to_string()).collect(),
        };
        columns_dict(py, &r.log, &summary)
    }

    /// Writes what the rerun recording holds and closes its file; stepping on streams no more.
    /// Returns the frames it holds (None without a recording).
    fn close_rerun(&mut self, py: Python<'_>) -> PyResult<Option<u64>> {
        let Some(st) = self.stream.take() else {
            return Ok(None);
        };
        let st = st.into_inner().unwrap_or_else(PoisonError::into_inner);
        let frames = st.frames;
        py.detach(|| st.finish()).map_err(stream_error)?;
        Ok(Some(frames))
    }

    /// Takes up to `n` steps (fewer at the scenario's end, unless endless) with the GIL
    /// released; returns the steps taken. A step the guard refuses raises `SimulationError`.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<u64> {
        let (world, tracker, stream, record) = (
            &mut self.world,
            &mut self.tracker,
            &mut self.stream,
            &mut self.record,
        );
        let mut taken = 0;
        // In blocks, the GIL taken back between them to look for Ctrl-C (KeyboardInterrupt):
        // `step(2**62)` of an endless session is interrupted like any long Python call, at a
        // step boundary, the steps taken so far kept.
        while taken < n && !world.finished() {
            let block = (n - taken).min(STEPS_BETWEEN_SIGNAL_CHECKS);
            taken += py
                .detach(|| -> anyhow::Result<u64> {
                    let mut done = 0;
                    while done < block && !world.finished() {
                        world.step()?;
                        tracker.observe(world);
                        if let Some(r) = record.as_mut() {
                            r.observe(world);
                        }
                        if let Some(st) = stream.as_mut() {
                            st.get_mut()
                                .unwrap_or_else(PoisonError::into_inner)
                                .observe(world)?;
                        }
                        done += 1;
                    }
                    Ok(done)
                })
                .or_py(py)?;
            py.check_signals()?;
        }
        Ok(taken)
    }

    /// The run as it is now: every part of its state (vehicle, actuators, current, schedule,
    /// mission, holds, navigation, sensors, contacts and events so far).
    fn get_state(&self) -> SessionState {
        SessionState {
            snapshot: self.world.snapshot(),
            spec: self.scenario.spec.clone(),
        }
    }

    /// Puts the run back to `state` (from `get_state()` of a session of the same scenario);
    /// the trail drawn by `render` is not rewound. Refused while a rerun recording is open
    /// (its time would run backwards).
    fn set_state(&mut self, py: Python<'_>, state: &SessionState) -> PyResult<()> {
        if state.spec != self.scenario.spec {
            return Err(errors::argument(
                py,
                "state",
                "the state is of a session of another scenario",
            ));
        }
        if self.stream.is_some() {
            return Err(errors::argument(
                py,
                "state",
                "a rerun recording is open: close_rerun() first (its time would run backwards)",
            ));
        }
        self.world.restore(&state.snapshot);
        Ok(())
    }

    /// Simulated time (s).
    #[getter]
    fn t_s(&self) -> f64 {
        self.world.run.sim.time_s()
    }

    /// Steps taken.
    #[getter]
    fn step_index(&self) -> u64 {
        self.world.run.sim.step_index()
    }

    /// Physics step (s).
    #[getter]
    fn dt_s(&self) -> f64 {
        self.world.run.sim.dt_s
    }

    /// Whether the scenario's duration has been run (never for an endless session).
    #[getter]
    fn finished(&self) -> bool {
        self.world.finished()
    }

    /// Whether it steps past the scenario's duration.
    #[getter]
    fn endless(&self) -> bool {
        self.endless
    }

    /// The state as a flat list: t_s, x, y, z (m, NED), roll, pitch, yaw (rad), the
    /// quaternion w, x, y, z (world from body), u, v, w (m/s), p, q, r (rad/s, body), then
    /// each actuator's actual value and command (rad or rpm), in the vehicle file's order.
    fn state_vector(&self) -> Vec<f64> {
        let sim = &self.world.run.sim;
        let mut v = Vec::with_capacity(STATE_WIDTH + 2 * sim.actuators.actuators.len());
        state_numbers(&self.world, &mut v);
        for a in &sim.actuators.actuators {
            v.push(a.actual);
            v.push(a.command.clamp(-a.spec.limit, a.spec.limit));
        }
        v
    }

    /// Each actuator: (name, "fin" or "propeller", limit in rad or rpm).
    fn actuators(&self) -> Vec<(String, &'static str, f64)> {
        actuator_list(&self.world.run.sim.model)
    }

    /// The vehicle's actuator groups: name -> actuator names.
    fn groups(&self) -> Vec<(String, Vec<String>)> {
        let m = &self.world.run.sim.model;
        m.groups
            .iter()
            .map(|(n, g)| {
                (
                    n.clone(),
                    g.iter().map(|&i| m.actuators[i].name.clone()).collect(),
                )
            })
            .collect()
    }

    /// Commands every member of group `name` (rad or rpm; saturated at the limits as the
    /// actuators saturate). A mission in flight takes the fins and screws back at its next
    /// update.
    fn command_group(&mut self, py: Python<'_>, name: &str, value: f64) -> PyResult<()> {
        let value = finite(py, name, value)?;
        let g = self.group(py, name)?;
        self.world.run.sim.actuators.command_all(&g, value);
        Ok(())
    }

    /// Switches one of DYNASIM's holds (the Control Panel's Auto Depth, Course, Speed):
    /// `kind` "depth" (m), "course" (rad) or "speed" (m/s, through the water); `value` holds
    /// it there, `current` holds what the vehicle has now, neither switches it off.
    #[pyo3(signature = (kind, value = None, current = false))]
    fn hold(
        &mut self,
        py: Python<'_>,
        kind: &str,
        value: Option<f64>,
        current: bool,
    ) -> PyResult<()> {
        use dynasim_sim::holds::{HoldChange, HoldChanges};
        if !self.world.run.can_hold() {
            return Err(errors::argument(
                py,
                kind,
                format!(
                    "vehicle {} has no [autopilot] table, so it has no holds",
                    self.world.run.sim.model.spec.name
                ),
            ));
        }
        let change = match (value, current) {
            (Some(_), true) => {
                return Err(errors::argument(
                    py,
                    kind,
                    "give a value or current=True, not both",
                ))
            }
            (Some(v), false) => HoldChange::Value(finite(py, kind, v)?),
            (None, true) => HoldChange::Current,
            (None, false) => HoldChange::Off,
        };
        let mut c = HoldChanges::default();
        match kind {
            "depth" => c.depth = Some(change),
            "course" => c.course = Some(change),
            "speed" => c.speed = Some(change),
            other => {
                return Err(errors::argument(
                    py,
                    "kind",
                    format!("no hold `{other}`: expected depth, course or speed"),
                ))
            }
        }
        self.world.run.switch_holds(&c);
        Ok(())
    }

    /// Which holds are on: (depth m, course rad, speed m/s), None where off.
    fn holds(&self) -> (Option<f64>, Option<f64>, Option<f64>) {
        let h = &self.world.run.holds;
        (h.depth_m, h.heading_rad, h.speed_mps)
    }

    /// Commands one actuator by its name in the vehicle file (rad or rpm).
    fn command_actuator(&mut self, py: Python<'_>, name: &str, value: f64) -> PyResult<()> {
        let value = finite(py, name, value)?;
        let model = &self.world.run.sim.model;
        let Some(i) = model.actuator_index(name) else {
            let known: Vec<&str> = model.actuators.iter().map(|a| a.name.as_str()).collect();
            return Err(errors::argument(
                py,
                name,
                format!(
                    "no actuator `{name}` (the vehicle has {})",
                    known.join(", ")
                ),
            ));
        };
        self.world.run.sim.actuators.command(i, value);
        Ok(())
    }

    /// Starts flying a mission (a dict of the `[mission]` table) from where the vehicle is
    /// now; any mission before it ends.
    fn start_mission(&mut self, py: Python<'_>, mission: &Bound<'_, PyDict>) -> PyResult<()> {
        let path = Path::new("<mission from Python>");
        let value = crate::convert::to_toml(py, mission.as_any(), "mission")?;
        let spec: MissionSpec = value.try_into().map_err(|e: toml::de::Error| {
            errors::input_at(
                py,
                format!("{}: mission: {}", path.display(), e.message().trim()),
                Some(&path.display().to_string()),
                Some("mission"),
                None,
                None,
            )
        })?;
        self.world.run.start_mission(&spec, path).or_py(py)
    }

    /// Stops the mission; the actuators keep their last commands.
    fn stop_mission(&mut self) {
        self.world.run.stop_mission();
    }

    /// Whether a mission is being flown.
    #[getter]
    fn mission_active(&self) -> bool {
        self.world.run.mission.is_some()
    }

    /// The navigation estimate (a scenario with `[navigation]`; None without): position (m,
    /// NED), velocity over ground (m/s, NED), roll, pitch, yaw (rad), the 1σ of position (m,
    /// NED) and the distance from the truth (m), as the CSV's nav_* columns have them.
    fn estimate<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(n) = &self.world.run.navigation else {
            return Ok(None);
        };
        let f = &n.filter;
        let d = PyDict::new(py);
        d.set_item("position_ned_m", f.position_ned_m.to_array())?;
        d.set_item("velocity_ned_mps", f.velocity_ned_mps.to_array())?;
        let (roll, pitch, yaw) = f.euler_rad();
        d.set_item("attitude_rad", [roll, pitch, yaw])?;
        d.set_item("sigma_ned_m", [f.sigma(0), f.sigma(1), f.sigma(2)])?;
        let truth = self.world.run.sim.state.position_ned_m;
        d.set_item("error_m", (truth - f.position_ned_m).length())?;
        Ok(Some(d))
    }

    /// The sensors' latest readings: sonar ranges by name (None without an echo), altitude,
    /// measured depth and floor depth (m).
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.world.sensors;
        let d = PyDict::new(py);
        let sonars = PyDict::new(py);
        for (spec, r) in s.spec.sonar.iter().zip(&s.readings.sonars) {
            sonars.set_item(&spec.name, r.range_m)?;
        }
        d.set_item("sonar_m", sonars)?;
        d.set_item("altitude_m", s.readings.altitude_m)?;
        d.set_item("depth_m", s.readings.depth_m)?;
        d.set_item("floor_depth_m", s.readings.floor_depth_m)?;
        Ok(d)
    }

    /// Every collision so far: (t_s, surface, position NED (m), normal NED, speed into it
    /// (m/s)).
    #[allow(clippy::type_complexity)]
    fn contacts(&self) -> Vec<(f64, String, [f64; 3], [f64; 3], f64)> {
        self.world
            .contacts()
            .map(|c| {
                (
                    c.t_s,
                    c.contact.surface.to_string(),
                    c.contact.position_ned_m.to_array(),
                    c.contact.normal_ned.to_array(),
                    c.contact.normal_speed_mps,
                )
            })
            .collect()
    }

    /// Steps that ended in contact with something.
    #[getter]
    fn contact_steps(&self) -> u64 {
        self.world.contact_steps
    }

    /// Every world event so far, as the CLI logs it.
    fn events(&self) -> Vec<String> {
        self.world.events.iter().map(ToString::to_string).collect()
    }

    /// The CSV's column names for this run.
    fn columns(&self) -> Vec<String> {
        column_names(&self.world)
    }

    /// Index of `contact_surface` (the one text column) among [`Session::columns`].
    fn surface_index(&self) -> usize {
        surface_index(&self.world)
    }

    /// The CSV's row for now: the numeric cells (NaN where empty) and the contact's surface.
    /// Like the CSV, a row takes the strongest contact since the last row.
    fn row(&mut self) -> (Vec<f64>, Option<String>) {
        let surface = row(&mut self.world, &mut self.scratch);
        (
            self.scratch.iter().map(|v| v.unwrap_or(f64::NAN)).collect(),
            surface,
        )
    }

    /// A picture of now from the offscreen renderer: (RGBA bytes, width, height). `camera`:
    /// external, cockpit or follow; `view`: dials such as "incl=17.2,az=-51.6,dist=40".
    #[pyo3(signature = (width = 640, height = 360, camera = "follow", view = None))]
    fn render(
        &mut self,
        py: Python<'_>,
        width: u32,
        height: u32,
        camera: &str,
        view: Option<String>,
    ) -> PyResult<(Vec<u8>, u32, u32)> {
        let camera: CameraKind = dynasim_ops::render_cmd::parse_camera(camera).or_py(py)?;
        let size = crate::convert::picture_size(py, width, height)?;
        let shot = dynasim_ops::render_cmd::Shot { camera, view, size };
        let (scenario, world, tracker, renderer) = (
            &self.scenario,
            &self.world,
            &self.tracker,
            &mut self.renderer,
        );
        let picture = py
            .detach(|| -> anyhow::Result<_> {
                let r = match renderer {
                    Some(r) => r,
                    None => renderer.insert(dynasim_ops::render_cmd::scene_renderer(
                        scenario,
                        world.terrain.as_ref(),
                    )?),
                };
                dynasim_ops::render_cmd::picture(r, world, tracker, &shot)
            })
            .or_py(py)?;
        let (w, h) = picture.dimensions();
        Ok((picture.into_raw(), w, h))
    }

    /// The guidance of the mission's last update, if one is being flown: errors (m) and
    /// commands, as the CSV's guidance columns name them.
    fn guidance<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(m) = &self.world.run.mission else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("active_leg", m.mission.follower.active())?;
        if let Some(g) = m.last {
            d.set_item("along_track_m", g.errors.along_m)?;
            d.set_item("cross_track_m", g.errors.cross_m)?;
            d.set_item("vertical_track_m", g.errors.vertical_m)?;
            d.set_item("heading_cmd_rad", g.heading_rad)?;
            d.set_item("pitch_cmd_rad", g.pitch_rad)?;
            d.set_item("depth_cmd_m", g.depth_m)?;
            d.set_item("curvature_cmd_per_m", g.curvature_per_m)?;
        }
        Ok(Some(d))
    }
}

impl Drop for Session {
    /// A recording still open is written and closed (its last complete record survives
    /// anything worse).
    fn drop(&mut self) {
        if let Some(st) = self.stream.take() {
            let _ = st
                .into_inner()
                .unwrap_or_else(PoisonError::into_inner)
                .finish();
        }
    }
}
