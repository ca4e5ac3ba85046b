//! The live session ([`App`]): one value owns the run, the console, the camera, the clock, the
//! operator's script and whatever observes the run (the rerun stream). The window feeds it
//! egui's input and wall time and draws what it says; the tests drive the same value with
//! egui_kittest. Nothing a user can do in the window is out of the tests' reach.
//!
//! A frame: [`App::advance`] runs the physics steps wall time × warp owes (a scripted action
//! is carried out at the first step at or after its time), then [`App::ui`] draws the console,
//! the status line and the help, takes the mouse in the 3-D view and the keys, and carries out
//! what the operator did; [`App::view`] says what the 3-D view shows and from where.

mod input;
mod tools;

pub use tools::Ghost;

use crate::action::{apply, Action, Applied, HostAction};
use crate::clock::Clock;
use crate::coefficients::{CoefficientsPanel, Tuned};
use crate::console::{Console, Panel, TERRAINS};
use crate::control::Hold;
use crate::recorder::RecorderPanel;
use crate::script::{Dial, Operation, Press, Script, Setting, Toggle};
use dynasim_scene::scene::Overlay;
use dynasim_scene::{overlay, Camera, CameraKind, Scenery, Tracker};
use dynasim_sim::obstacle::ObstacleSpec;
use dynasim_sim::recording::RecordingWriter;
use dynasim_sim::scenario::CommandSpec;
use dynasim_sim::Scenario;
use dynasim_world::{prepare, Terrain, WorldRun};
use glam::DVec3;
use std::path::PathBuf;
use std::time::Instant;

/// Something that follows the run step by step (the rerun stream).
pub trait Observer {
    /// After every physics step.
    fn observe(&mut self, w: &WorldRun) -> Result<(), String>;
    /// The session started again (Reset, another terrain): `w` is the new run at its start,
    /// among `obstacles`.
    fn restart(&mut self, w: &WorldRun, obstacles: &[ObstacleSpec]) -> Result<(), String>;
    /// The session ends: send what is buffered.
    fn finish(&mut self) -> Result<(), String>;
}

/// Where a session starts: a scenario prepared in its terrain (the window, a reset, a played
/// recording, a terrain switch and the ghost each start from one).
#[derive(Debug, Clone)]
pub struct Start {
    /// The scenario, prepared ([`dynasim_world::prepare`]): the start pose is resolved.
    pub scenario: Scenario,
    /// Its terrain.
    pub terrain: Option<Terrain>,
}

impl Start {
    /// Prepares `scenario` in its terrain.
    pub fn prepare(mut scenario: Scenario) -> Result<Start, String> {
        let terrain = prepare(&mut scenario).map_err(|e| e.to_string())?;
        Ok(Start { scenario, terrain })
    }
}

/// A message on the status line: its text, whether it is an error, and when it was shown.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    /// What happened.
    pub text: String,
    /// An error (red) rather than an event.
    pub error: bool,
    /// When it was shown (wall clock).
    pub at: Instant,
}

/// The panels sample the run this often (s of simulated time), so that what they show does not
/// depend on the frame rate.
pub const PANEL_SAMPLE_S: f64 = 0.05;

/// How long a notice stays on the status line (s).
pub(crate) const NOTICE_S: f64 = 8.0;
/// Degrees of orbit per point of mouse drag.
pub(crate) const ORBIT_DEG_PER_POINT: f64 = 0.3;

/// The live session.
pub struct App {
    /// What Reset returns to: the scenario and terrain the session (or the last terrain
    /// switch) started from.
    pub start: Start,
    /// The run.
    pub world: WorldRun,
    /// The console's panels.
    pub console: Console,
    /// The terrain's scenery and framing (the window uploads its meshes when
    /// [`App::scenery_generation`] changes).
    pub scenery: Scenery,
    /// Counts scenery rebuilds (terrain switches).
    pub scenery_generation: u64,
    /// Trail and shaft angles for the 3-D view.
    pub tracker: Tracker,
    /// Pause, warp, steps per frame.
    pub clock: Clock,
    /// How far the mouse has moved the point the external camera looks at (m, NED).
    pub pan_ned_m: DVec3,
    /// The operator's script, if one plays.
    pub script: Option<Script>,
    /// End the session at this simulated time (s); a run the step guard stops ends the
    /// session there (its time would never reach this).
    pub exit_after_s: Option<f64>,
    /// Whether the session is to end (Exit, the script's end time, a closed window).
    pub exit: bool,
    /// A screenshot asked for (F12, or a script): the window writes it and clears this.
    pub screenshot: Option<PathBuf>,
    /// What the window says of its drawing (adapter, multisampling), for the status line.
    pub render_note: String,
    /// The last event or error, for the status line.
    pub notice: Option<Notice>,
    /// Physics steps the last frame ran.
    pub steps_last_frame: u64,
    /// The last frame's wall time (s).
    pub frame_wall_s: f64,
    /// Every change the operator made to the run since the session's start or last reset,
    /// as the scenario commands that make it (what a recording holds).
    pub changes: Vec<CommandSpec>,
    /// The recording being written.
    pub recorder: Option<RecordingWriter>,
    /// The file being played back.
    pub playing: Option<PathBuf>,
    /// The Recorder panel.
    pub recorder_panel: RecorderPanel,
    /// The vehicle's coefficients, once the Coefficients panel has been opened.
    pub tuned: Option<Tuned>,
    /// Why the last coefficient edit was refused.
    pub tuning_error: Option<String>,
    /// The Coefficients panel.
    pub coefficients_panel: CoefficientsPanel,
    /// The base vehicle flying beside the tuned one.
    pub ghost: Option<Ghost>,
    /// A measured run read into the session (`dynasim window --log`).
    pub reference: Option<crate::reference::Reference>,
    /// What estimates coefficients from it (the Coefficients panel's Fit to log), given by the
    /// host.
    pub fitter: Option<std::sync::Arc<dyn crate::reference::Fitter>>,
    observer: Option<Box<dyn Observer>>,
    events_seen: usize,
    screenshots: u32,
    /// When the panels next sample the run (s).
    next_sample_s: f64,
}

impl std::fmt::Debug for App {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("App")
            .field("t_s", &self.world.run.sim.time_s())
            .field("terrain", &self.console.terrain)
            .field("clock", &self.clock)
            .field("exit", &self.exit)
            .finish()
    }
}

/// The console's name for a scenario's terrain (`""` for a grid file or open water).
fn terrain_name(s: &Scenario) -> &'static str {
    let name = s.spec.terrain.as_deref().unwrap_or("");
    TERRAINS
        .iter()
        .map(|(n, _)| *n)
        .find(|n| *n == name)
        .unwrap_or("")
}

impl App {
    /// A session starting from `start`.
    pub fn new(start: Start) -> App {
        let world = App::world(&start);
        let mut scenery = Scenery::new(
            start.terrain.as_ref(),
            start.scenario.initial_state.position_ned_m,
        );
        scenery.obstacles = start.scenario.spec.obstacles.clone();
        let length_m = start.scenario.model.spec.length_m;
        let distance = scenery
            .default_view(CameraKind::External, length_m)
            .distance_m();
        let console = Console::new(&world, terrain_name(&start.scenario), distance);
        let mut tracker = Tracker::new(0.2);
        tracker.observe(&world);
        App {
            clock: Clock::new(start.scenario.spec.dt_s),
            start,
            world,
            console,
            scenery,
            scenery_generation: 0,
            tracker,
            pan_ned_m: DVec3::ZERO,
            script: None,
            exit_after_s: None,
            exit: false,
            screenshot: None,
            render_note: String::new(),
            notice: None,
            steps_last_frame: 0,
            frame_wall_s: 0.0,
            changes: Vec::new(),
            recorder: None,
            playing: None,
            recorder_panel: RecorderPanel::default(),
            tuned: None,
            tuning_error: None,
            coefficients_panel: CoefficientsPanel::default(),
            ghost: None,
            reference: None,
            fitter: None,
            observer: None,
            events_seen: 0,
            screenshots: 0,
            next_sample_s: PANEL_SAMPLE_S,
        }
    }

    /// The run of `start`, without end.
    fn world(start: &Start) -> WorldRun {
        let mut w = WorldRun::new(&start.scenario, start.terrain.clone());
        w.run.run_endlessly();
        w
    }

    /// Follows the run with `observer` from now on.
    pub fn set_observer(&mut self, observer: Box<dyn Observer>) {
        self.observer = Some(observer);
    }

    /// Ends the observer (the stream sends what it buffered).
    pub fn finish(&mut self) -> Result<(), String> {
        if self.recorder.is_some() {
            self.recorder_off();
        }
        match self.observer.take() {
            Some(mut o) => o.finish(),
            None => Ok(()),
        }
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.world.run.sim.time_s()
    }

    /// Runs the physics steps a frame `wall_dt_s` after the last owes (none while paused, nor
    /// once the step guard has stopped the run), within the clock's wall budget; returns how
    /// many ran.
    pub fn advance(&mut self, wall_dt_s: f64) -> u64 {
        let owed = self.clock.owed_steps(wall_dt_s);
        let started = Instant::now();
        let mut done = 0;
        while done < owed && !self.exit && self.world.run.sim.fault().is_none() {
            self.step_once();
            done += 1;
            if done % 16 == 0 && started.elapsed().as_secs_f64() > self.clock.budget_s {
                break;
            }
        }
        self.clock.stepped(wall_dt_s, done, owed);
        if let Some(r) = self.recorder.as_mut() {
            let t = self.world.run.sim.time_s();
            if let Err(e) = r.mark(t) {
                self.recorder = None;
                self.say(format!("recording stopped: {e}"), true);
            }
        }
        self.poll_figures();
        self.steps_last_frame = done;
        self.frame_wall_s = wall_dt_s;
        self.console.frames.frame(wall_dt_s);
        done
    }

    /// One physics step, with the script's actions due before it.
    fn step_once(&mut self) {
        while let Some(op) = self.script.as_mut().and_then(|s| {
            let (t, dt) = (self.world.run.sim.time_s(), self.world.run.sim.dt_s);
            s.due(t, dt)
        }) {
            self.perform(op);
            if self.exit {
                return;
            }
        }
        if let Some(end) = self.exit_after_s {
            if self.time_s() + 0.5 * self.world.run.sim.dt_s >= end {
                self.exit = true;
                return;
            }
        }
        if let Err(e) = self.world.step() {
            // The step guard refused the step: the run stops at its last good state, shown
            // on the status line until Reset.
            self.clock.set_paused(true);
            self.say(format!("run stopped: {e}"), true);
            // A session told when to end (`--exit-after`: nobody at the controls to press
            // Reset) ends now: its simulated time will not reach the end it was given.
            if self.exit_after_s.is_some() {
                self.exit = true;
            }
            return;
        }
        self.tracker.observe(&self.world);
        self.step_ghost();
        let sim = &self.world.run.sim;
        if sim.time_s() + 0.5 * sim.dt_s >= self.next_sample_s {
            self.console.observe(&self.world);
            if let Some(r) = &self.reference {
                let t = sim.time_s();
                self.console
                    .velocities
                    .observe_reference(t, &r.accelerations_at(t));
            }
            self.next_sample_s += PANEL_SAMPLE_S;
        }
        if let Some(o) = self.observer.as_mut() {
            if let Err(e) = o.observe(&self.world) {
                self.observer = None;
                self.say(format!("rerun stream stopped: {e}"), true);
            }
        }
        if self.world.events.len() > self.events_seen {
            if let Some(e) = self.world.events.last() {
                let text = e.to_string();
                self.say(text, false);
            }
            self.events_seen = self.world.events.len();
        }
    }

    /// One physics step while paused (the `.` key).
    pub fn single_step(&mut self) {
        if self.clock.paused {
            self.step_once();
            self.console.observe(&self.world);
        }
    }

    /// Reads a measured run into the session: its track drawn in magenta beside the trail,
    /// its accelerations on the Velocities charts, its fit in the Coefficients panel.
    pub fn set_reference(&mut self, path: PathBuf, log: dynasim_sim::compare::log::Log) {
        let r = crate::reference::Reference::new(path, log);
        let t = &r.log.t_s;
        let text = format!(
            "log {} read: {} rows over {:.1} s; its track and accelerations in magenta",
            r.path.display(),
            r.log.rows(),
            t[t.len() - 1] - t[0]
        );
        self.reference = Some(r);
        self.start_fit();
        self.say(text, false);
    }

    /// Shows `text` on the status line.
    pub fn say(&mut self, text: String, error: bool) {
        self.notice = Some(Notice {
            text,
            error,
            at: Instant::now(),
        });
    }

    /// Carries out a console action: on the run, or here (terrain, reset, exit).
    pub fn act(&mut self, action: Action) {
        match apply(&action, &mut self.world) {
            Ok(Applied::Run(command)) => self.changed(&action, *command),
            Ok(Applied::Host) => match action {
                Action::Terrain(name) => self.switch_terrain(name),
                Action::Reset => self.reset(),
                Action::Exit => self.exit = true,
                Action::SavePlan { mission, path } => self.save_plan(*mission, &path),
                Action::Host(h) => self.host(h),
                _ => {}
            },
            Err(e) => {
                self.say(e, true);
                // The box shows what the run does, not what was asked.
                self.console.dynamic = self.world.run.sim.mode == dynasim_sim::Mode::Dynamic;
            }
        }
    }

    /// Carries out an operator's operation (from a script) through the console's state and
    /// actions, as the click it stands for would.
    pub fn perform(&mut self, op: Operation) {
        match op {
            Operation::Press(p) => match p {
                Press::Mission(kind) => self.act(Action::Mission(kind)),
                Press::Manual => self.act(Action::Manual),
                Press::Recover => self.act(Action::Recover),
                Press::Push(axis) => {
                    if let Some(k) = axis {
                        self.console.control.push_axis = k;
                    }
                    let a = self.console.control.push();
                    self.act(a);
                }
                Press::Neutral => {
                    let a = self.console.control.neutral();
                    self.act(a);
                }
                Press::Reset => self.act(Action::Reset),
                Press::Exit => self.act(Action::Exit),
                Press::Terrain(name) => {
                    self.console.terrain = name;
                    self.act(Action::Terrain(name));
                }
                Press::Screenshot => self.ask_screenshot(),
                Press::FitToLog => self.host(HostAction::FitToLog),
                Press::FinSet(set) => {
                    if self.console.control.has_bow || set == crate::control::FinSet::Stern {
                        self.console.control.choose_set(set);
                        self.console.control.follow(&self.world.run);
                    } else {
                        self.say(
                            format!(
                                "{}: {} has no bow fins",
                                set.label(),
                                self.world.run.sim.model.spec.name
                            ),
                            true,
                        );
                    }
                }
            },
            Operation::Check(t, on) => self.check(t, on),
            Operation::Set(s, v) => match s {
                Setting::Fin(bar) => {
                    for a in self.console.control.set_fin(bar, v) {
                        self.act(a);
                    }
                }
                Setting::Rpm(k) => {
                    for a in self.console.control.set_rpm(k, v) {
                        self.act(a);
                    }
                }
                Setting::Dial(d) => {
                    let view = &mut self.console.view;
                    match d {
                        Dial::Inclination => view.inclination_deg = v.clamp(-180.0, 180.0),
                        Dial::Azimuth => view.azimuth_deg = v.clamp(-180.0, 180.0),
                        Dial::Twist => view.twist_deg = v.clamp(-180.0, 180.0),
                        Dial::Near => {
                            let far = view.far_m;
                            view.set_distance(v);
                            view.far_m = far;
                        }
                        Dial::Far => view.far_m = v.max(0.0),
                        Dial::Distance => view.set_distance(v),
                    }
                }
                Setting::Warp => self.clock.set_warp(v),
                Setting::PushAmount => {
                    let max = crate::control::MAX_PANEL_PUSH;
                    self.console.control.push_amount = v.clamp(-max, max);
                }
                Setting::PushSeconds => self.console.control.push_for_s = v.clamp(0.01, 600.0),
            },
            Operation::Tune(key, value) => self.host(HostAction::Coefficient { key, value }),
        }
    }

    /// Ticks or unticks a box.
    fn check(&mut self, t: Toggle, on: bool) {
        let c = &mut self.console;
        let action = match t {
            Toggle::Panel(panel) => {
                if panel == Panel::Sonar && c.open.sonar && !on {
                    c.sonar.clear();
                }
                *c.open.flag(panel) = on;
                None
            }
            Toggle::Dynamics => {
                c.dynamic = on;
                Some(Action::Dynamics(on))
            }
            Toggle::CockpitView => {
                c.view.cockpit = on;
                None
            }
            Toggle::AuvCenter => {
                c.view.auv_center = on;
                None
            }
            Toggle::SepRuds => {
                c.control.sep_ruds = on;
                None
            }
            Toggle::SepPlanes => {
                c.control.sep_planes = on;
                None
            }
            Toggle::SepRpm => {
                c.control.sep_rpm = on;
                None
            }
            Toggle::Hold(hold) => {
                match hold {
                    Hold::Depth => c.control.auto_depth = on,
                    Hold::Course => c.control.auto_course = on,
                    Hold::Speed => c.control.auto_speed = on,
                }
                Some(Action::Hold { hold, on })
            }
            Toggle::Sonar(index) => Some(Action::Sonar { index, on }),
            Toggle::Pause => {
                self.clock.set_paused(on);
                None
            }
        };
        if let Some(a) = action {
            self.act(a);
        }
    }

    /// Asks the window for a screenshot, named by the simulated time.
    pub fn ask_screenshot(&mut self) {
        self.screenshots += 1;
        self.screenshot = Some(PathBuf::from(format!(
            "dynasim-{:08.2}s-{}.png",
            self.time_s(),
            self.screenshots
        )));
    }

    /// Back to the start: the run, the panels and the speeds; the dials, the open panels,
    /// the warp and the pan stay.
    pub fn reset(&mut self) {
        if self.recorder.is_some() {
            self.recorder_off();
        }
        self.changes.clear();
        self.world = App::world(&self.start);
        let (view, open, terrain) = (self.console.view, self.console.open, self.console.terrain);
        self.console = Console::new(&self.world, terrain, view.distance_m());
        self.console.view = view;
        self.console.open = open;
        self.tracker = Tracker::new(0.2);
        self.tracker.observe(&self.world);
        self.events_seen = 0;
        self.next_sample_s = PANEL_SAMPLE_S;
        self.restart_tuning();
        self.restart_observer();
    }

    /// The world rebuilt on terrain `name` ("pool", "harbor", "bay") at its default start
    /// pose, with the session's vehicle, step, seed and sensors (the scenario's mission,
    /// commands and obstacles belong to its own terrain and are left behind).
    pub fn switch_terrain(&mut self, name: &'static str) {
        let mut spec = self.start.scenario.spec.clone();
        spec.terrain = Some(name.to_string());
        spec.initial.x_m = None;
        spec.initial.y_m = None;
        spec.initial.z_m = None;
        spec.initial.yaw_deg = None;
        spec.mission = None;
        spec.commands.clear();
        spec.obstacles.clear();
        spec.avoider = None;
        let session = Scenario::from_spec(&self.start.scenario.path, spec)
            .map_err(|e| e.to_string())
            .and_then(Start::prepare);
        let session = match session {
            Ok(s) => s,
            Err(e) => {
                self.say(format!("cannot switch to {name}: {e}"), true);
                self.console.terrain = terrain_name(&self.start.scenario);
                return;
            }
        };
        self.playing = None;
        // A recording holds one terrain: it is saved, and the recording goes on in a new file
        // from the new terrain's start.
        let recording = self.recorder.as_ref().map(|r| r.path().to_path_buf());
        self.start_session(session);
        self.console.terrain = name;
        if let Some(old) = recording {
            let saved = self
                .notice
                .as_ref()
                .map(|n| n.text.clone())
                .unwrap_or_default();
            let stem = old
                .file_stem()
                .map_or("recording".into(), |s| s.to_string_lossy());
            let next = old.with_file_name(format!("{stem}-{name}.toml"));
            self.record(&next);
            if self.recorder.is_some() {
                self.recorder_panel.mode = crate::recorder::RecorderMode::Record;
                self.say(
                    format!("{saved}; on {name}, recording to {}", next.display()),
                    false,
                );
            }
        }
    }

    /// The session anew from `session` (another terrain, a playback): its scenery, the dials
    /// at the terrain's distance, the run at its start.
    pub(crate) fn start_session(&mut self, session: Start) {
        let same_terrain = self.start.scenario.spec.terrain == session.scenario.spec.terrain;
        self.start = session;
        if !same_terrain {
            self.scenery = Scenery::new(
                self.start.terrain.as_ref(),
                self.start.scenario.initial_state.position_ned_m,
            );
            self.scenery_generation += 1;
            self.pan_ned_m = DVec3::ZERO;
            self.console.planner.new_terrain();
        }
        self.scenery.obstacles = self.start.scenario.spec.obstacles.clone();
        let d = self
            .scenery
            .default_view(
                CameraKind::External,
                self.start.scenario.model.spec.length_m,
            )
            .distance_m();
        self.reset();
        self.console.terrain = terrain_name(&self.start.scenario);
        if !same_terrain {
            self.console.view.set_distance(d);
        }
    }

    fn restart_observer(&mut self) {
        let obstacles = self.start.scenario.spec.obstacles.clone();
        if let Some(o) = self.observer.as_mut() {
            if let Err(e) = o.restart(&self.world, &obstacles) {
                self.observer = None;
                self.say(format!("rerun stream stopped: {e}"), true);
            }
        }
    }

    /// What the 3-D view shows, and the camera the dials, the boxes and the pan choose.
    pub fn view(&self) -> (Overlay, Camera) {
        let mut o = overlay(&self.world, &self.tracker);
        if let Some(g) = &self.ghost {
            let go = overlay(&g.world, &g.tracker);
            o.ghost = go.vehicle.map(|v| (v, go.trail));
        }
        if let Some(r) = &self.reference {
            o.reference_trail = r.trail.clone();
        }
        let camera = self
            .scenery
            .camera_for(self.console.view.mode(), self.pan_ned_m, &o);
        (o, camera)
    }

    /// Draws the console, the status line and the help; takes the mouse in the 3-D view and
    /// the keys; carries out what the operator did.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();

        self.status_line(ui);
        self.mouse(ui);
        self.keys(&ctx);
        let mut actions = self.console.show(&ctx, &self.world);
        actions.extend(self.tool_windows(&ctx));
        for a in actions {
            self.act(a);
        }
    }

    /// The Recorder and the Coefficients panels (bottom left, as the manual places them).
    fn tool_windows(&mut self, ctx: &egui::Context) -> Vec<Action> {
        use crate::layout::{placed, Slot};
        let mut out = Vec::new();
        let area = crate::console::work_area(ctx);
        let mut open = self.console.open;
        let status = self.recorder_status();
        let layout = &mut self.console.layout;
        let win = egui::Window::new(Panel::Recorder.label())
            .constrain_to(area)
            .open(&mut open.recorder)
            .resizable(false);
        placed(win, layout, ctx, Slot::Panel(Panel::Recorder))
            .show(ctx, |ui| out.extend(self.recorder_panel.ui(ui, &status)));
        if open.coefficients {
            if let Err(e) = self.tuned() {
                self.say(format!("Coefficients: {e}"), true);
                open.coefficients = false;
            }
        }
        let error = self.tuning_error.clone();
        if let Some(tuned) = self.tuned.as_ref() {
            let panel = &mut self.coefficients_panel;
            let win = egui::Window::new(Panel::Coefficients.label())
                .constrain_to(area)
                .open(&mut open.coefficients);
            placed(
                win,
                &mut self.console.layout,
                ctx,
                Slot::Panel(Panel::Coefficients),
            )
            .show(ctx, |ui| {
                if let Some(e) = &error {
                    ui.colored_label(egui::Color32::from_rgb(230, 60, 60), e);
                }
                out.extend(panel.ui(ui, tuned));
            });
        }
        self.console.open = open;
        out
    }
}
