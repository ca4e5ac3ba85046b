//! The Recorder (Magrino 1991, App. C §B): a live session written as a scenario file that
//! `dynasim run` replays bit for bit. DYNASIM's "recording" held "the initial vehicle state
//! followed by times, RPMs and fin deflection whenever a change of RPM or deflection
//! occurred"; ours holds the session's whole scenario (vehicle, terrain, start, seed, sensors,
//! obstacles, current, mission, casualties) and then every operator change as a
//! `[[commands]]` entry ([`CommandSpec`]) at the simulated time it was made.
//!
//! # File layout
//!
//! ```toml
//! # A dynasim recording ...             (comment lines)
//! duration_s = 12.5                     (padded to a fixed width, rewritten in place)
//! vehicle = "nps-auv-iii"               (the session's scenario, as ScenarioSpec serializes,
//! terrain = "pool"                       without its [[commands]] and [[casualties]]; file
//! ...                                    references absolute)
//! ...
//! [[commands]]                          (one entry per change, appended as it happens)
//! at_s = 2.0
//! fins_deg = { rudder_stern_top = 5.0, rudder_stern_bottom = 5.0 }
//! ```
//!
//! TOML wants the top-level keys before the first table, so `duration_s` cannot follow the
//! commands. It is written first, padded to [`DURATION_WIDTH`] characters, and rewritten in
//! place (a seek and a 24-byte write) before each change that goes past it, then the change is
//! appended whole; so the file is a valid scenario after every write, and a session that ends
//! abruptly leaves one that replays up to its last change (or its last [`RecordingWriter::mark`]).
//! [`RecordingWriter::finish`] writes the session's end time.
//!
//! Every number is written as Rust's shortest text that reads back to the same f64 (the toml
//! serializer's `{}`; `{:?}` for the duration), never rounded.
//!
//! # Timing
//!
//! A change made live between steps, before the step that starts at `t = k · dt`, is written
//! with `at_s = k · dt` (the run's [`crate::Simulation::time_s`]), and the replay carries it out
//! at the start of step `k` ([`crate::steps::is_due`]) through the same function
//! ([`crate::ScenarioRun::apply`] calls the live controls). The session's own scheduled
//! `[[commands]]` are interleaved where they acted: each written at the time of the step that
//! took it, after the operator's changes made before that step (the live app applies those
//! first), so file order is the order things happened. Its `[[casualties]]` are written once
//! they have struck (a casualty timed after `duration_s` would not load). Scheduled commands
//! and casualties that had not acted when the recording ends are left out: the session never
//! saw them.
//!
//! # Cost
//!
//! A change is one `toml` serialization of a small table and one or two `write` calls on an
//! unbuffered file (no `fsync` until [`RecordingWriter::finish`]): microseconds, as cheap as
//! a CSV row, so it runs on the session's thread; a thread would add a channel and a join for
//! nothing, and would lose what it had not written when the session crashes.

use crate::scenario::{CasualtySpec, CommandSpec, Scenario, ScenarioSpec};
use crate::sensors::SensorsSpec;
use crate::steps::due_step;
use crate::vehicle::{ActuatorKind, VehicleModel};
use serde::Serialize;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Width of the `duration_s` value in the header (characters): room for any positive f64 in
/// Rust's `{:?}` text, so the value can be rewritten in place.
pub const DURATION_WIDTH: usize = 24;

/// Why a recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// Creating or writing the file failed.
    #[error("{}: cannot write the recording: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The scenario or a change does not fit TOML (a seed above 2^63 − 1, say).
    #[error("the recording cannot be written as TOML: {0}")]
    Toml(#[from] toml::ser::Error),
    /// The header came out without its `duration_s` line, or the duration does not fit its
    /// place.
    #[error("the recording's header: {0}")]
    Header(String),
    /// A change before the previous one, or at no valid time.
    #[error("a change at {at_s} s after one at {last_s} s: changes are recorded in time order, at times >= 0")]
    OutOfOrder {
        /// The change's time (s).
        at_s: f64,
        /// The previous change's time (s).
        last_s: f64,
    },
}

/// The recording of a session that started from `scenario`, with `changes` (the operator's,
/// in time order) made up to `end_s`, as the text of a scenario file: what
/// [`RecordingWriter::create`] followed by [`RecordingWriter::finish`] writes.
pub fn recording_text(
    scenario: &Scenario,
    changes: &[CommandSpec],
    end_s: f64,
) -> Result<String, RecordingError> {
    let (mut text, mut layout, at) = render(scenario, changes, end_s)?;
    layout.set_duration(end_s);
    patch_duration(&mut text, at, layout.duration_s)?;
    Ok(text)
}

/// The session's scenario as the recording's header writes it: without its `[[commands]]` and
/// `[[casualties]]` (they are written among the changes, once they have acted), and with its
/// vehicle and terrain files, if any, as absolute paths, so the recording replays from any
/// directory.
pub fn header_spec(scenario: &Scenario) -> ScenarioSpec {
    let mut spec = scenario.spec.clone();
    spec.commands.clear();
    spec.casualties.clear();
    let base = scenario.path.parent().unwrap_or(Path::new("."));
    let absolute = |name: &str| {
        let p = base.join(name);
        std::path::absolute(&p)
            .unwrap_or(p)
            .to_string_lossy()
            .into_owned()
    };
    // The catalog's rule for a vehicle given as a file rather than a name.
    let v = &spec.vehicle;
    if v.ends_with(".toml") || v.contains('/') || v.contains(std::path::MAIN_SEPARATOR) {
        spec.vehicle = absolute(v);
    }
    if let Some(t) = spec.terrain.clone() {
        if !matches!(t.as_str(), "pool" | "harbor" | "bay") {
            spec.terrain = Some(absolute(&t));
        }
    }
    spec
}

/// Writes a session's recording as it goes: the header when created, then each change as it
/// is made, each written whole.
#[derive(Debug)]
pub struct RecordingWriter {
    path: PathBuf,
    file: File,
    layout: Layout,
    /// Byte offset of the `duration_s` value.
    duration_at: u64,
    written_duration_s: f64,
    chunk: String,
}

impl RecordingWriter {
    /// Creates (or truncates) `path` and writes the recording of the session that started from
    /// `scenario` so far: its header, the `earlier` changes (every change since the session's
    /// start or last reset, when Record is pressed mid-session; empty at the start) and the
    /// scheduled commands that acted before `now_s`, the session's time.
    pub fn create(
        path: &Path,
        scenario: &Scenario,
        earlier: &[CommandSpec],
        now_s: f64,
    ) -> Result<RecordingWriter, RecordingError> {
        let (text, layout, at) = render(scenario, earlier, now_s)?;
        let io = |source| RecordingError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut file = File::create(path).map_err(io)?;
        file.write_all(text.as_bytes()).map_err(io)?;
        Ok(RecordingWriter {
            path: path.to_path_buf(),
            file,
            written_duration_s: layout.duration_s,
            layout,
            duration_at: at as u64,
            chunk: String::with_capacity(512),
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends one change, made live at `change.at_s` (the time of the step it acts before),
    /// after the scheduled commands that acted before that step. After an error the file
    /// lacks what failed: end the recording (what is in it still replays).
    pub fn record(&mut self, change: &CommandSpec) -> Result<(), RecordingError> {
        self.chunk.clear();
        self.layout.change(&mut self.chunk, change)?;
        self.write_out()
    }

    /// Moves the recording on to the session's time `now_s` (the scheduled commands that acted
    /// before it, and `duration_s`), so a session that ends abruptly replays up to here. Cheap
    /// (nothing when nothing changed; else a 24-byte write): call it every frame or every
    /// simulated second.
    pub fn mark(&mut self, now_s: f64) -> Result<(), RecordingError> {
        self.chunk.clear();
        self.layout.until(&mut self.chunk, now_s)?;
        self.write_out()
    }

    /// Ends the recording at the session's time `end_s` (steps taken · dt) and syncs it to
    /// disk; returns the file.
    pub fn finish(mut self, end_s: f64) -> Result<PathBuf, RecordingError> {
        self.chunk.clear();
        self.layout.until(&mut self.chunk, end_s)?;
        self.layout.set_duration(end_s);
        self.write_out()?;
        self.file.sync_data().map_err(|source| RecordingError::Io {
            path: self.path.clone(),
            source,
        })?;
        Ok(self.path)
    }

    /// The duration first if it changed, then the chunk at the end: the file stays valid
    /// between the two writes.
    fn write_out(&mut self) -> Result<(), RecordingError> {
        let path = &self.path;
        let io = |source| RecordingError::Io {
            path: path.clone(),
            source,
        };
        if self.layout.duration_s != self.written_duration_s {
            let value = duration_value(self.layout.duration_s)?;
            self.file
                .seek(SeekFrom::Start(self.duration_at))
                .map_err(io)?;
            self.file.write_all(value.as_bytes()).map_err(io)?;
            self.written_duration_s = self.layout.duration_s;
            self.file.seek(SeekFrom::End(0)).map_err(io)?;
        }
        if !self.chunk.is_empty() {
            self.file.write_all(self.chunk.as_bytes()).map_err(io)?;
        }
        Ok(())
    }
}

/// The header, the `changes` and the scheduled commands before `now_s`; the layout to go on
/// with and the byte offset of the duration's value.
fn render(
    scenario: &Scenario,
    changes: &[CommandSpec],
    now_s: f64,
) -> Result<(String, Layout, usize), RecordingError> {
    let (mut text, at) = header_text(&header_spec(scenario))?;
    let dt_s = scenario.spec.dt_s;
    let mut casualties = scenario.spec.casualties.clone();
    casualties.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
    let mut layout = Layout {
        dt_s,
        scheduled: scenario.spec.commands.clone(),
        next: 0,
        casualties,
        next_casualty: 0,
        last_at_s: 0.0,
        floor_s: dt_s,
        // Provisional: a scenario runs at least one step.
        duration_s: dt_s,
    };
    for c in changes {
        layout.change(&mut text, c)?;
    }
    layout.until(&mut text, now_s)?;
    patch_duration(&mut text, at, layout.duration_s)?;
    Ok((text, layout, at))
}

const HEADER_COMMENT: &str = "\
# A dynasim recording (the Recorder of Magrino 1991, App. C §B): the session's scenario, then
# every operator change as a [[commands]] entry at the simulated time it was made, in the
# order things happened. `dynasim run` on this file replays the session bit for bit.
# duration_s is rewritten in place as the session goes on.
";

/// The header text and the byte offset of its `duration_s` value (a placeholder).
fn header_text(spec: &ScenarioSpec) -> Result<(String, usize), RecordingError> {
    let body = toml::to_string(spec)?;
    let mut text = String::with_capacity(HEADER_COMMENT.len() + body.len() + 64);
    text.push_str(HEADER_COMMENT);
    let key = "duration_s = ";
    let mut at = None;
    let mut top_level = true;
    for line in body.lines() {
        top_level &= !line.starts_with('[');
        if at.is_none() && top_level && line.starts_with(key) {
            text.push_str(key);
            at = Some(text.len());
            text.push_str(&" ".repeat(DURATION_WIDTH));
        } else {
            text.push_str(line);
        }
        text.push('\n');
    }
    // A required top-level key of the spec: the serializer always writes it.
    let at = at.ok_or_else(|| RecordingError::Header("no top-level duration_s".into()))?;
    Ok((text, at))
}

/// `d` as `{:?}` text padded to [`DURATION_WIDTH`].
fn duration_value(d: f64) -> Result<String, RecordingError> {
    let v = format!("{d:?}");
    if v.len() > DURATION_WIDTH {
        return Err(RecordingError::Header(format!(
            "duration {v} is wider than {DURATION_WIDTH} characters"
        )));
    }
    Ok(format!("{v:<DURATION_WIDTH$}"))
}

fn patch_duration(text: &mut String, at: usize, d: f64) -> Result<(), RecordingError> {
    text.replace_range(at..at + DURATION_WIDTH, &duration_value(d)?);
    Ok(())
}

/// Where the recording stands: the scheduled commands still to write, the last time written,
/// the duration.
#[derive(Debug)]
struct Layout {
    dt_s: f64,
    scheduled: Vec<CommandSpec>,
    next: usize,
    /// The session's casualties in the order the run takes them.
    casualties: Vec<CasualtySpec>,
    next_casualty: usize,
    last_at_s: f64,
    /// The latest time in the file (commands and casualties), under which the duration must
    /// not go.
    floor_s: f64,
    duration_s: f64,
}

impl Layout {
    /// `c` at the time of the step it acts at, after the scheduled commands of earlier steps.
    fn change(&mut self, out: &mut String, c: &CommandSpec) -> Result<(), RecordingError> {
        self.check_time(c.at_s)?;
        let step = due_step(c.at_s, self.dt_s);
        self.scheduled_before(out, step)?;
        self.push(out, c, step)
    }

    /// The scheduled commands that acted before `now_s`; the duration up to it.
    fn until(&mut self, out: &mut String, now_s: f64) -> Result<(), RecordingError> {
        self.check_time(now_s)?;
        self.scheduled_before(out, due_step(now_s, self.dt_s))?;
        self.duration_s = self.duration_s.max(now_s);
        Ok(())
    }

    /// `t_s` is finite and not before what was written last.
    fn check_time(&self, t_s: f64) -> Result<(), RecordingError> {
        if t_s.is_finite() && t_s >= self.last_at_s {
            return Ok(());
        }
        Err(RecordingError::OutOfOrder {
            at_s: t_s,
            last_s: self.last_at_s,
        })
    }

    /// The end: `end_s`, but never before anything written nor under one step.
    fn set_duration(&mut self, end_s: f64) {
        self.duration_s = end_s.max(self.floor_s);
    }

    /// The scheduled commands and the casualties that acted at steps before `step`, in the
    /// order they acted (a step's commands before its casualties, as the run takes them).
    fn scheduled_before(&mut self, out: &mut String, step: u64) -> Result<(), RecordingError> {
        loop {
            let dt = self.dt_s;
            let command = self.scheduled.get(self.next).map(|c| due_step(c.at_s, dt));
            let casualty = self
                .casualties
                .get(self.next_casualty)
                .map(|c| due_step(c.at_s, dt));
            match (command, casualty) {
                (Some(k), c) if k < step && c.is_none_or(|c| k <= c) => {
                    let s = self.scheduled[self.next].clone();
                    self.next += 1;
                    self.push(out, &s, k)?;
                }
                (_, Some(k)) if k < step => {
                    #[derive(Serialize)]
                    struct Entry<'a> {
                        casualties: [&'a CasualtySpec; 1],
                    }
                    let c = &self.casualties[self.next_casualty];
                    self.next_casualty += 1;
                    out.push('\n');
                    out.push_str(&toml::to_string(&Entry { casualties: [c] })?);
                    self.floor_s = self.floor_s.max(c.at_s);
                    self.duration_s = self.duration_s.max(c.at_s);
                }
                _ => return Ok(()),
            }
        }
    }

    /// Appends `c` as one `[[commands]]` entry, timed at step `step`'s start.
    fn push(&mut self, out: &mut String, c: &CommandSpec, step: u64) -> Result<(), RecordingError> {
        #[derive(Serialize)]
        struct Entry<'a> {
            commands: [&'a CommandSpec; 1],
        }
        let at_s = step as f64 * self.dt_s;
        let timed = CommandSpec { at_s, ..c.clone() };
        out.push('\n');
        out.push_str(&toml::to_string(&Entry { commands: [&timed] })?);
        self.last_at_s = at_s;
        self.floor_s = self.floor_s.max(at_s);
        self.duration_s = self.duration_s.max(at_s);
        Ok(())
    }
}

/// Constructors for the changes the console records.
impl CommandSpec {
    /// An entry at `at_s` that changes nothing yet: fill in what changes, e.g.
    /// `CommandSpec { neutral: true, ..CommandSpec::at(t) }`.
    pub fn at(at_s: f64) -> CommandSpec {
        CommandSpec {
            at_s,
            ..CommandSpec::default()
        }
    }

    /// Every fin of `model`'s group `group` to `deg` (a fin bar moved; the run is commanded
    /// `deg.to_radians()`), by name; `None` if the vehicle has no such group of fins.
    pub fn fin_group(
        model: &VehicleModel,
        group: &str,
        deg: f64,
        at_s: f64,
    ) -> Option<CommandSpec> {
        let members = model.group(group)?;
        let mut c = CommandSpec::at(at_s);
        for &i in members {
            let a = model.actuators.get(i)?;
            if a.kind != ActuatorKind::Fin {
                return None;
            }
            c.fins_deg.insert(a.name.clone(), deg);
        }
        Some(c)
    }

    /// Propeller or thruster `index` (an actuator index of `model`) to `rpm` (an RPM bar
    /// moved); `None` if that actuator is no propeller.
    pub fn propeller(
        model: &VehicleModel,
        index: usize,
        rpm: f64,
        at_s: f64,
    ) -> Option<CommandSpec> {
        let a = model.actuators.get(index)?;
        if a.kind != ActuatorKind::Propeller {
            return None;
        }
        let mut c = CommandSpec::at(at_s);
        c.rpms.insert(a.name.clone(), rpm);
        Some(c)
    }

    /// Sonar `index` (the order of `sensors.sonar`) switched `on` or off, by name; `None` if
    /// there is no such sonar.
    pub fn sonar(sensors: &SensorsSpec, index: usize, on: bool, at_s: f64) -> Option<CommandSpec> {
        let s = sensors.sonar.get(index)?;
        let mut c = CommandSpec::at(at_s);
        c.sonars.insert(s.name.clone(), on);
        Some(c)
    }
}
