//! What the App does for the Recorder, the Coefficients panel and the Mission Planner's Save:
//! recording the session as a scenario file and playing one back, tuning the vehicle's
//! coefficients live (with the ghost of the base vehicle and the manoeuvre figures), and writing
//! a planned mission.

use super::{App, Start};
use crate::action::{apply, Action, HostAction};
use crate::coefficients::Tuned;
use crate::recorder::RecorderMode;
use dynasim_scene::Tracker;
use dynasim_sim::manoeuvres::FigureRequest;
use dynasim_sim::mission::MissionSpec;
use dynasim_sim::recording::{recording_text, RecordingWriter};
use dynasim_sim::scenario::CommandSpec;
use dynasim_sim::tuning::Tuning;
use dynasim_sim::vehicle::groups;
use dynasim_sim::{Scenario, VehicleModel};
use dynasim_world::WorldRun;
use std::collections::BTreeMap;
use std::path::Path;

/// The base vehicle flying the same commands as the tuned one, from the same start.
#[derive(Debug)]
pub struct Ghost {
    /// Its run.
    pub world: WorldRun,
    /// Its trail.
    pub tracker: Tracker,
}

impl App {
    /// A change the operator made to the run: kept for a recording (and written if one is
    /// being made), and made on the ghost too.
    pub(super) fn changed(&mut self, action: &Action, command: CommandSpec) {
        if let Some(g) = self.ghost.as_mut() {
            // The same command: a mission is the one the tuned vehicle started, flown from
            // where the ghost is.
            let same = match (action, &command.mission_start) {
                (Action::Mission(_), Some(spec)) => Action::Plan(Box::new(spec.clone())),
                _ => action.clone(),
            };
            let _ = apply(&same, &mut g.world);
        }
        self.keep(command);
    }

    /// Keeps `command` for a recording (and writes it if one is being made).
    fn keep(&mut self, command: CommandSpec) {
        if let Some(r) = self.recorder.as_mut() {
            if let Err(e) = r.record(&command) {
                self.recorder = None;
                self.recorder_panel.mode = RecorderMode::Off;
                self.say(format!("recording stopped: {e}"), true);
            }
        }
        self.changes.push(command);
    }

    /// A step of the ghost beside the run's.
    pub(super) fn step_ghost(&mut self) {
        if let Some(g) = self.ghost.as_mut() {
            if let Err(e) = g.world.step() {
                self.ghost = None;
                self.say(format!("the base vehicle's ghost stopped: {e}"), true);
                return;
            }
            g.tracker.observe(&g.world);
        }
    }

    /// Carries out what only the host can do.
    pub(super) fn host(&mut self, action: HostAction) {
        match action {
            HostAction::Record(path) => self.record(&path),
            HostAction::Play(path) => self.play(&path),
            HostAction::RecorderOff => self.recorder_off(),
            HostAction::PlaySpeed(v) => {
                if self.playing.is_some() {
                    self.clock.set_paused(v <= 0.0);
                    if v > 0.0 {
                        self.clock.set_warp(v);
                    }
                }
            }
            HostAction::Coefficient { key, value } => {
                self.tune(|t| t.set(&key, value));
            }
            HostAction::ResetCoefficient(key) => self.tune(|t| t.reset(&key)),
            HostAction::ResetTable(table) => self.tune(|t| t.reset_table(table)),
            HostAction::SaveVehicle(path) => self.save_vehicle(&path),
            HostAction::ReadVehicle(path) => self.read_vehicle(&path),
            HostAction::FitToLog => self.fit_to_log(),
        }
    }

    /// Fit to log: the changed coefficients estimated from the session's log in the
    /// background (from the file's values); [`App::poll_figures`] sets them when done.
    fn fit_to_log(&mut self) {
        let (Some(r), Some(fitter)) = (&self.reference, self.fitter.clone()) else {
            self.say(
                "Fit to log: no log read into the session (dynasim window --log)".into(),
                true,
            );
            return;
        };
        let log = r.log.clone();
        let s = &self.start.scenario;
        let dt_s = s.spec.dt_s;
        let base = match Tuning::of_vehicle(&s.vehicle_source, &s.model.spec.name, s.model.water) {
            Ok(b) => b,
            Err(e) => return self.say(format!("Fit to log: {e}"), true),
        };
        let Some(t) = self.tuned.as_mut() else {
            return;
        };
        let keys: Vec<String> = t.tuning.changed().map(|c| c.key.clone()).collect();
        let Some(fit) = t.fit.as_mut() else {
            return;
        };
        if keys.is_empty() {
            return self.say(
                "Fit to log: change the coefficients to estimate first".into(),
                true,
            );
        }
        fit.identified = None;
        fit.identifying = Some(std::thread::spawn(move || {
            fitter.fit(&base, &log, &keys, dt_s)
        }));
        self.say("Fit to log: estimating from the log…".into(), false);
    }

    /// Record: the session since its start and every change from now on, to `path`.
    pub(super) fn record(&mut self, path: &Path) {
        if self.playing.is_some() {
            self.recorder_panel.mode = RecorderMode::Play;
            self.say("stop the playback (Off) before recording".into(), true);
            return;
        }
        if let Some(base) = self.read_base().map(Path::to_path_buf) {
            self.recorder_panel.mode = RecorderMode::Off;
            self.say(
                format!(
                    "cannot record: the vehicle was replaced by {} (Read File), which a recording \
                     of this session cannot name; Reset, or start a session with that vehicle",
                    base.display()
                ),
                true,
            );
            return;
        }
        let t = self.time_s();
        match RecordingWriter::create(path, &self.start.scenario, &self.changes, t) {
            Ok(w) => {
                self.recorder = Some(w);
                self.say(format!("recording to {}", path.display()), false);
            }
            Err(e) => {
                self.recorder_panel.mode = RecorderMode::Off;
                self.say(format!("cannot record: {e}"), true);
            }
        }
    }

    /// Off: the recording finished (the file complete), or the playback stopped (the session
    /// goes on live from where it is).
    pub(super) fn recorder_off(&mut self) {
        let t = self.time_s();
        if let Some(w) = self.recorder.take() {
            match w.finish(t) {
                Ok(p) => self.say(
                    format!(
                        "recording saved: {} ({} changes, {t:.2} s)",
                        p.display(),
                        self.changes.len()
                    ),
                    false,
                ),
                Err(e) => self.say(format!("recording: {e}"), true),
            }
        }
        if self.playing.take().is_some() {
            self.world.run.clear_schedule();
            self.clock.set_paused(false);
            self.clock.set_warp(1.0);
        }
        self.recorder_panel.mode = RecorderMode::Off;
    }

    /// Play `path` (a recording or any scenario with commands) from its start, at the panel's
    /// speed.
    fn play(&mut self, path: &Path) {
        if self.recorder.is_some() {
            self.recorder_off();
        }
        let session = Scenario::load(path)
            .map_err(|e| e.to_string())
            .and_then(Start::prepare);
        match session {
            Ok(s) => {
                self.start_session(s);
                self.playing = Some(path.to_path_buf());
                self.recorder_panel.mode = RecorderMode::Play;
                let v = self.recorder_panel.speed;
                self.clock.set_paused(v <= 0.0);
                if v > 0.0 {
                    self.clock.set_warp(v);
                }
                self.say(format!("playing {}", path.display()), false);
            }
            Err(e) => {
                self.recorder_panel.mode = RecorderMode::Off;
                self.say(format!("cannot play: {e}"), true);
            }
        }
    }

    /// What the Recorder panel shows under its buttons.
    pub(super) fn recorder_status(&self) -> String {
        if let Some(w) = &self.recorder {
            format!(
                "recording to {}: {} changes",
                w.path().display(),
                self.changes.len()
            )
        } else if let Some(p) = &self.playing {
            format!("playing {} at t = {:.1} s", p.display(), self.time_s())
        } else {
            String::new()
        }
    }

    /// The tuning of the session's vehicle, made from its file on first use.
    pub(super) fn tuned(&mut self) -> Result<&mut Tuned, String> {
        if self.tuned.is_none() {
            let s = &self.start.scenario;
            let tuning = Tuning::of_vehicle(&s.vehicle_source, &s.model.spec.name, s.model.water)
                .map_err(|e| e.to_string())?;
            let request = figure_request(tuning.model(), &self.world);
            self.tuned = Some(Tuned::new(tuning, request));
            self.start_fit();
        }
        self.tuned.as_mut().ok_or_else(|| "no tuning".to_string())
    }

    /// With a measured run and a tuning: the base model's fit to it starts (and the edited
    /// model's, if edited).
    pub(super) fn start_fit(&mut self) {
        let (Some(r), Some(t)) = (&self.reference, self.tuned.as_mut()) else {
            return;
        };
        let s = &self.start.scenario;
        let mut fit = crate::coefficients::LogFit {
            log: std::sync::Arc::new(r.log.clone()),
            label: r.path.file_name().map_or_else(
                || r.path.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            ),
            dt_s: s.spec.dt_s,
            mode: s.spec.mode,
            base: Default::default(),
            edited: Default::default(),
            can_identify: self.fitter.is_some(),
            identifying: None,
            identified: None,
        };
        let base = Tuning::of_vehicle(&s.vehicle_source, &s.model.spec.name, s.model.water)
            .map(|b| b.model().clone());
        match base {
            Ok(m) => fit.start(false, m),
            Err(e) => fit.base.result = Some(Err(e.to_string())),
        }
        if t.edited() {
            fit.start(true, t.tuning.model().clone());
        }
        t.fit = Some(fit);
    }

    /// An edit of the coefficients: the run takes the new model at its next step (and the
    /// ghost of the base vehicle appears); a refused edit leaves everything as it was.
    fn tune(
        &mut self,
        edit: impl FnOnce(&mut Tuning) -> Result<VehicleModel, dynasim_sim::InputError>,
    ) {
        let before = self.tuned().map(|t| values(&t.tuning));
        let result = self
            .tuned()
            .and_then(|t| edit(&mut t.tuning).map_err(|e| e.to_string()));
        let model = match result {
            Ok(m) => m,
            Err(e) => {
                self.tuning_error = Some(e.clone());
                self.say(e, true);
                return;
            }
        };
        self.tuning_error = None;
        if let Err(e) = self.world.run.sim.set_model(model.clone()) {
            self.say(format!("the tuned model cannot be flown: {e}"), true);
            return;
        }
        let mut edits = BTreeMap::new();
        if let Some(t) = self.tuned.as_mut() {
            let request = t.request;
            if let Some(fit) = t.fit.as_mut() {
                fit.start(true, model.clone());
            }
            t.edited.start(model, request);
            let before = before.unwrap_or_default();
            edits = values(&t.tuning);
            edits.retain(|k, v| before.get(k) != Some(v));
        }
        if self.ghost.is_none() {
            self.show_ghost();
        }
        // For a recording (the ghost keeps the base coefficients).
        if !edits.is_empty() && self.read_base().is_none() {
            let t = self.time_s();
            self.keep(CommandSpec {
                coefficients: edits,
                ..CommandSpec::at(t)
            });
        }
    }

    /// The vehicle file Read File took as the base, when it is not the session's own.
    fn read_base(&self) -> Option<&Path> {
        let s = &self.start.scenario;
        let own = dynasim_sim::catalog::source_path(&s.vehicle_source, &s.model.spec.name);
        let t = self.tuned.as_ref()?;
        (t.tuning.path() != own).then(|| t.tuning.path())
    }

    /// Builds the ghost; one that cannot be built is said on the status line (the tuned
    /// vehicle flies on without it).
    fn show_ghost(&mut self) {
        match self.make_ghost() {
            Ok(g) => self.ghost = Some(g),
            Err(e) => {
                self.ghost = None;
                self.say(format!("no ghost of the base vehicle: {e}"), true);
            }
        }
    }

    /// The base vehicle at the session's start, brought to now by the same changes.
    fn make_ghost(&mut self) -> Result<Ghost, String> {
        let t = self.time_s();
        // The same commands without the coefficient edits.
        let changes: Vec<CommandSpec> = self
            .changes
            .iter()
            .filter(|c| c.coefficients.is_empty())
            .cloned()
            .collect();
        let text = recording_text(&self.start.scenario, &changes, t).map_err(|e| e.to_string())?;
        let scenario =
            Scenario::from_toml(&self.start.scenario.path, &text).map_err(|e| e.to_string())?;
        let s = Start::prepare(scenario)?;
        let mut world = WorldRun::new(&s.scenario, s.terrain);
        if self.read_base().is_some() {
            // The base is the file Read File took.
            let tuned = self.tuned.as_ref().ok_or("no tuning")?;
            let base = tuned.tuning.base_model().map_err(|e| e.to_string())?;
            world
                .run
                .sim
                .set_model(base)
                .map_err(|e| format!("the base vehicle cannot be flown: {e}"))?;
        }
        world.run.run_endlessly();
        let mut tracker = Tracker::new(0.2);
        tracker.observe(&world);
        while world.run.sim.step_index() < self.world.run.sim.step_index() {
            world
                .step()
                .map_err(|e| format!("the base vehicle's run stopped: {e}"))?;
            tracker.observe(&world);
        }
        Ok(Ghost { world, tracker })
    }

    /// The ghost anew at the session's start, if the vehicle is tuned (after a reset).
    pub(super) fn restart_tuning(&mut self) {
        self.ghost = None;
        let tuned = self
            .tuned
            .as_ref()
            .filter(|t| t.edited())
            .map(|t| t.tuning.model().clone());
        if let Some(model) = tuned {
            if self.world.run.sim.set_model(model).is_ok() {
                self.show_ghost();
                // The session starts again tuned: so does a recording of it.
                if self.read_base().is_none() {
                    let edits = self
                        .tuned
                        .as_ref()
                        .map(|t| {
                            t.tuning
                                .changed()
                                .map(|c| (c.key.clone(), c.current))
                                .collect()
                        })
                        .unwrap_or_default();
                    self.changes.push(CommandSpec {
                        coefficients: edits,
                        ..CommandSpec::at(0.0)
                    });
                }
            }
        }
    }

    /// Save File: the tuned vehicle as a complete vehicle file.
    fn save_vehicle(&mut self, path: &Path) {
        let t = self.time_s();
        let text = match self.tuned() {
            Ok(tuned) => tuned
                .tuning
                .to_toml(&format!("tuned in dynasim at t = {t:.2} s of a session")),
            Err(e) => {
                self.say(e, true);
                return;
            }
        };
        match std::fs::write(path, text) {
            Ok(()) => self.say(format!("vehicle saved to {}", path.display()), false),
            Err(e) => self.say(format!("{}: cannot write: {e}", path.display()), true),
        }
    }

    /// Read File: `path` as the new base; the run flies it from its next step.
    fn read_vehicle(&mut self, path: &Path) {
        if self.recorder.is_some() {
            // A recording names the session's vehicle: it ends before another is taken.
            self.recorder_off();
        }
        let water = self.world.run.sim.model.water;
        let tuning = match Tuning::read(path, water) {
            Ok(t) => t,
            Err(e) => {
                self.tuning_error = Some(e.to_string());
                self.say(e.to_string(), true);
                return;
            }
        };
        let model = tuning.model().clone();
        if let Err(e) = self.world.run.sim.set_model(model) {
            self.say(
                format!("{}: cannot be flown in this session: {e}", path.display()),
                true,
            );
            return;
        }
        let request = figure_request(tuning.model(), &self.world);
        self.tuned = Some(Tuned::new(tuning, request));
        self.tuning_error = None;
        self.ghost = None;
        self.say(format!("{} read as the base", path.display()), false);
    }

    /// Takes the figures computed in the background.
    pub(super) fn poll_figures(&mut self) {
        if let Some(t) = self.tuned.as_mut() {
            t.base.poll();
            t.edited.poll();
            if let Some(f) = t.fit.as_mut() {
                f.poll();
            }
        }
        let done = self
            .tuned
            .as_ref()
            .and_then(|t| t.fit.as_ref())
            .and_then(|f| f.identifying.as_ref())
            .is_some_and(std::thread::JoinHandle::is_finished);
        if done {
            self.take_identified();
        }
    }

    /// Takes a finished Fit to log (waiting for it) and sets its estimates as edits.
    pub fn take_identified(&mut self) {
        let Some(handle) = self
            .tuned
            .as_mut()
            .and_then(|t| t.fit.as_mut())
            .and_then(|f| f.identifying.take())
        else {
            return;
        };
        let result = handle
            .join()
            .unwrap_or_else(|_| Err("the estimation failed".into()));
        match &result {
            Ok(estimates) => {
                for (key, value, _) in estimates.clone() {
                    self.tune(|t| t.set(&key, value));
                }
                self.say(
                    format!(
                        "Fit to log: {} coefficients set to their estimates",
                        estimates.len()
                    ),
                    false,
                );
            }
            Err(e) => self.say(format!("Fit to log: {e}"), true),
        }
        if let Some(f) = self.tuned.as_mut().and_then(|t| t.fit.as_mut()) {
            f.identified = Some(result);
        }
    }

    /// Writes `mission` as a scenario file at `path`: the session's scenario with the vehicle
    /// starting where it is now, flying `mission`.
    pub fn save_plan(&mut self, mission: MissionSpec, path: &Path) {
        match crate::plan_file::scenario_text(&self.start.scenario, &self.world, mission).and_then(
            |text| {
                std::fs::write(path, text)
                    .map_err(|e| format!("{}: cannot write: {e}", path.display()))
            },
        ) {
            Ok(()) => self.say(format!("plan saved to {}", path.display()), false),
            Err(e) => self.say(e, true),
        }
    }
}

/// Every coefficient's present value, by key.
fn values(t: &Tuning) -> BTreeMap<String, f64> {
    t.coefficients()
        .map(|c| (c.key.clone(), c.current))
        .collect()
}

/// The manoeuvres the figures are of: the rudder at 20° (the ITTC angle; less if that is beyond
/// its travel) at the main screws' present rpm, or at 1500 rpm (their limit if lower) when they
/// stand.
fn figure_request(model: &VehicleModel, w: &WorldRun) -> FigureRequest {
    let group = |name: &str| model.group(name).and_then(|g| g.first()).copied();
    let rudder = group(groups::RUDDER)
        .or_else(|| group("stern_rudder"))
        .map_or(20.0, |i| model.actuators[i].limit.to_degrees().min(20.0));
    let rpm = group(groups::MAIN).map_or(1000.0, |i| {
        let now = w.run.sim.actuators.actuators[i].command;
        if now.abs() > 1.0 {
            now
        } else {
            model.actuators[i].limit.min(1500.0)
        }
    });
    FigureRequest::new(rudder, rpm)
}
