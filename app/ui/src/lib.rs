//! dynasim's operator console: DYNASIM's panels (seed 000 App. C) in egui. The main menu
//! opens the Velocities, Frames, Sonar and Control panels, sets Cockpit View and AUV Center,
//! chooses the terrain, resets and exits; the five view dials sit with it.
//!
//! The console draws from what it was shown (`Console::observe`) and answers with
//! [`Action`]s; [`apply`] carries out those that concern the run (fins, rpm, missions, holds,
//! sonars); the host (the window) handles the rest (terrain, reset, exit). Nothing here knows
//! of windows or GPUs: the panels are tested with egui_kittest.

pub mod chart;
pub mod control;
pub mod sonar;
pub mod velocities;
pub mod view;

use control::{rpm_actuator, ControlPanel, FinBar, Hold};
use dynasim_sim::holds::{HoldChange, HoldChanges};
use dynasim_sim::mission::{MissionKind, MissionSpec};
use dynasim_world::WorldRun;
use sonar::SonarPanel;
use velocities::VelocitiesPanel;
use view::ViewDials;

/// What the operator asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// A fin bar moved (rad).
    Fin {
        /// Which bar.
        bar: FinBar,
        /// Where to (rad).
        rad: f64,
    },
    /// An RPM bar moved.
    Rpm {
        /// Which of the six.
        bar: usize,
        /// Where to (rpm).
        rpm: f64,
    },
    /// Box, Snake or Figure 8.
    Mission(MissionKind),
    /// Back to manual control (the mission stops; its last commands stay).
    Manual,
    /// Every fin and rpm to zero.
    Neutral,
    /// An Auto box switched.
    Hold {
        /// Which.
        hold: Hold,
        /// On or off.
        on: bool,
    },
    /// A sonar switched on or off.
    Sonar {
        /// Which (scenario order).
        index: usize,
        /// On or off.
        on: bool,
    },
    /// Another terrain: `pool`, `harbor` or `bay` (the host rebuilds the run).
    Terrain(&'static str),
    /// Back to the start (the host rebuilds the run; the view dials stay).
    Reset,
    /// End the program.
    Exit,
}

/// Which panels are open.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Open {
    /// Velocities panel.
    pub velocities: bool,
    /// Frames panel.
    pub frames: bool,
    /// Sonar panel.
    pub sonar: bool,
    /// Control Panel.
    pub control: bool,
}

/// The Frames panel (§D): time between frames and frames per second, as strip charts.
#[derive(Debug, Clone)]
pub struct FramesPanel {
    /// Seconds between frames.
    pub delta: chart::Strip,
    /// Frames per second.
    pub rate: chart::Strip,
    wall_s: f64,
}

impl FramesPanel {
    fn new() -> FramesPanel {
        FramesPanel {
            delta: chart::Strip::new(10.0),
            rate: chart::Strip::new(10.0),
            wall_s: 0.0,
        }
    }

    /// Takes the wall time of the last frame (s).
    pub fn frame(&mut self, dt_s: f64) {
        self.wall_s += dt_s;
        self.delta.push(self.wall_s, dt_s);
        if dt_s > 0.0 {
            self.rate.push(self.wall_s, 1.0 / dt_s);
        }
    }

    fn ui(&self, ui: &mut egui::Ui) {
        let size = egui::Vec2::new(220.0, 40.0);
        let ms = self.delta.latest().unwrap_or(0.0) * 1e3;
        ui.label(format!("Delta Time {ms:.1} ms"));
        self.delta.show(ui, size, egui::Color32::BLACK);
        let fps = self.rate.latest().unwrap_or(0.0);
        ui.label(format!("Frame rate {fps:.1} /s"));
        self.rate.show(ui, size, egui::Color32::BLACK);
    }
}

/// The whole console.
#[derive(Debug, Clone)]
pub struct Console {
    /// Which panels are open.
    pub open: Open,
    /// The Control Panel.
    pub control: ControlPanel,
    /// The Velocities panel.
    pub velocities: VelocitiesPanel,
    /// The Sonar panel.
    pub sonar: SonarPanel,
    /// The Frames panel.
    pub frames: FramesPanel,
    /// The view dials.
    pub view: ViewDials,
    /// The terrain shown as chosen.
    pub terrain: &'static str,
    /// The simulated time last shown (s).
    pub time_s: f64,
}

/// The terrains on the menu.
pub const TERRAINS: [(&str, &str); 3] = [("pool", "Pool"), ("harbor", "Harbor"), ("bay", "Bay")];

impl Console {
    /// The console for `w`, on `terrain`, the view `distance_m` from what it looks at.
    pub fn new(w: &WorldRun, terrain: &'static str, distance_m: f64) -> Console {
        let mut control = ControlPanel::for_vehicle(&w.run.sim.model);
        control.follow(&w.run);
        Console {
            open: Open::default(),
            control,
            velocities: VelocitiesPanel::new(30.0),
            sonar: SonarPanel::new(60.0),
            frames: FramesPanel::new(),
            view: ViewDials::dynasim(distance_m),
            terrain,
            time_s: 0.0,
        }
    }

    /// Takes note of the run (once a displayed frame): the charts, readouts, and the bars
    /// while something else than the operator moves them.
    pub fn observe(&mut self, w: &WorldRun) {
        let run = &w.run;
        let sim = &run.sim;
        let t = sim.time_s();
        self.time_s = t;
        self.velocities
            .observe(t, &sim.state.nu, &sim.step_acceleration());
        if self.open.sonar {
            let nav = run.nav_state();
            let speed = nav.velocity_ned_mps.length();
            self.sonar.observe(t, &w.sensors, speed, nav.euler_rad.2);
        }
        if run.mission.is_some() || run.holds.any() || self.control.flying {
            self.control.follow(run);
        }
    }

    /// Draws the menu, the dials and the open panels; returns what the operator did.
    pub fn show(&mut self, ctx: &egui::Context, w: &WorldRun) -> Vec<Action> {
        let mut out = Vec::new();
        egui::Window::new("Main menu")
            .default_pos([8.0, 8.0])
            .resizable(false)
            .show(ctx, |ui| {
                ui.label(format!("t = {:.1} s", self.time_s));
                let was_sonar = self.open.sonar;
                ui.checkbox(&mut self.open.velocities, "Velocities");
                ui.checkbox(&mut self.open.frames, "Frames");
                ui.checkbox(&mut self.open.sonar, "Sonar");
                ui.checkbox(&mut self.open.control, "Control Panel");
                if was_sonar && !self.open.sonar {
                    self.sonar.clear();
                }
                ui.separator();
                ui.horizontal(|ui| {
                    for (name, label) in TERRAINS {
                        if ui.radio(self.terrain == name, label).clicked() && self.terrain != name {
                            self.terrain = name;
                            out.push(Action::Terrain(name));
                        }
                    }
                });
                ui.separator();
                self.view.ui(ui);
                ui.separator();
                ui.horizontal(|ui| {
                    if ui.button("Reset").clicked() {
                        out.push(Action::Reset);
                    }
                    if ui.button("Exit").clicked() {
                        out.push(Action::Exit);
                    }
                });
            });
        let mut open = self.open;
        egui::Window::new("Control Panel")
            .open(&mut open.control)
            .show(ctx, |ui| out.extend(self.control.ui(ui)));
        egui::Window::new("Velocities")
            .open(&mut open.velocities)
            .show(ctx, |ui| self.velocities.ui(ui));
        egui::Window::new("Sonar")
            .open(&mut open.sonar)
            .show(ctx, |ui| out.extend(self.sonar.ui(ui, &w.sensors)));
        egui::Window::new("Frames")
            .open(&mut open.frames)
            .show(ctx, |ui| self.frames.ui(ui));
        if self.open.sonar && !open.sonar {
            self.sonar.clear();
        }
        self.open = open;
        out
    }
}

/// Carries out `action` on the run; `Ok(false)` for what only the host can do (terrain,
/// reset, exit), an error naming what could not be done.
pub fn apply(action: &Action, w: &mut WorldRun) -> Result<bool, String> {
    let run = &mut w.run;
    match *action {
        Action::Fin { bar, rad } => {
            if let Some(g) = bar.group(&run.sim.model) {
                run.sim.command_group(g, rad);
            }
        }
        Action::Rpm { bar, rpm } => {
            if let Some(i) = rpm_actuator(&run.sim.model, bar) {
                run.sim.actuators.command(i, rpm);
            }
        }
        Action::Mission(kind) => {
            let spec = pattern(kind, w)?;
            w.run
                .start_mission(&spec, std::path::Path::new("control panel"))
                .map_err(|e| e.to_string())?;
        }
        Action::Manual => run.stop_mission(),
        Action::Neutral => {
            run.stop_mission();
            run.switch_holds(&HoldChanges {
                depth: Some(HoldChange::Off),
                course: Some(HoldChange::Off),
                speed: Some(HoldChange::Off),
                hover: Some(false),
            });
            for i in 0..run.sim.actuators.actuators.len() {
                run.sim.actuators.command(i, 0.0);
            }
        }
        Action::Hold { hold, on } => {
            let change = Some(if on {
                HoldChange::Current
            } else {
                HoldChange::Off
            });
            let mut c = HoldChanges::default();
            match hold {
                Hold::Depth => c.depth = change,
                Hold::Course => c.course = change,
                Hold::Speed => c.speed = change,
            }
            run.switch_holds(&c);
        }
        Action::Sonar { index, on } => {
            let s = w
                .sensors
                .spec
                .sonar
                .get_mut(index)
                .ok_or_else(|| format!("no sonar {index}"))?;
            s.enabled = on;
        }
        Action::Terrain(_) | Action::Reset | Action::Exit => return Ok(false),
    }
    Ok(true)
}

/// The preprogrammed pattern `kind`, flown at the vehicle's present depth and speed (at least
/// 0.3 m/s) with spatial tracking.
fn pattern(kind: MissionKind, w: &WorldRun) -> Result<MissionSpec, String> {
    let name = match kind {
        MissionKind::Box => "box",
        MissionKind::Snake => "snake",
        MissionKind::Figure8 => "figure8",
        other => return Err(format!("{other:?} is not a preprogrammed pattern")),
    };
    let nav = w.run.nav_state();
    let speed = nav.velocity_rel_body_mps.x.max(0.3);
    let depth = nav.position_ned_m.z.max(0.3);
    toml::from_str(&format!(
        "kind = \"{name}\"\nspeed_mps = {speed}\ndepth_m = {depth}\n"
    ))
    .map_err(|e| format!("{name}: {e}"))
}
