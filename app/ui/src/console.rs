//! The whole console: the main menu and the panels it opens, placed as DYNASIM placed them.

use crate::action::Action;
use crate::control::ControlPanel;
use crate::planner::{Context, PlannerPanel};
use crate::sonar::SonarPanel;
use crate::velocities::VelocitiesPanel;
use crate::view::ViewDials;
use crate::{chart, help};
use dynasim_sim::Mode;
use dynasim_world::WorldRun;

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
    /// The help panel (keys and mouse).
    pub help: bool,
    /// The Mission Planner.
    pub planner: bool,
    /// The Recorder.
    pub recorder: bool,
    /// The Coefficients panel.
    pub coefficients: bool,
}

/// Height of the status line at the bottom of the window (points), which no panel covers.
pub const STATUS_LINE_H: f32 = 26.0;

/// Where the panels may go: the window less the status line.
pub fn work_area(ctx: &egui::Context) -> egui::Rect {
    let r = ctx.content_rect();
    r.with_max_y(r.max.y - STATUS_LINE_H)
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
    /// The Dynamics box: the full model (true) or kinematic mode.
    pub dynamic: bool,
    /// The Mission Planner.
    pub planner: PlannerPanel,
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
            dynamic: w.run.sim.mode == Mode::Dynamic,
            planner: PlannerPanel::for_vehicle(w.run.sim.model.spec.length_m),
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
        if run.mission.is_some()
            || run.holds.any()
            || run.approach.as_ref().is_some_and(|a| a.flying())
            || self.control.flying
        {
            self.control.follow(run);
        }
        self.dynamic = sim.mode == Mode::Dynamic;
    }

    /// Draws the menu, the dials and the open panels where the manual puts them (Magrino
    /// 1991, App. C: Velocities upper left, Frames bottom left, Sonar upper right, the dials and
    /// the Control Panel above the main menu); returns what the operator did.
    pub fn show(&mut self, ctx: &egui::Context, w: &WorldRun) -> Vec<Action> {
        let mut out = Vec::new();
        if ctx.global_style().visuals.window_shadow != egui::Shadow::NONE {
            // Flat panels, as DYNASIM's were: no shadows (which on a software rasterizer cost
            // a fifth of a frame).
            ctx.all_styles_mut(|s| {
                s.visuals.window_shadow = egui::Shadow::NONE;
                s.visuals.popup_shadow = egui::Shadow::NONE;
            });
        }
        let screen = ctx.content_rect();
        let gap = 8.0;
        let bottom_right = screen.right_bottom() - egui::vec2(gap, 34.0);
        let area = work_area(ctx);
        // The main menu with the five dials above it, in the bottom right corner.
        let menu = egui::Window::new("Main menu")
            .constrain_to(area)
            .pivot(egui::Align2::RIGHT_BOTTOM)
            .default_pos(bottom_right)
            .resizable(false)
            .show(ctx, |ui| {
                self.view.ui(ui);
                ui.separator();
                out.extend(self.menu(ui));
            });
        let menu_left = menu.map_or(bottom_right.x - 340.0, |m| m.response.rect.left());
        let mut open = self.open;
        // The Control Panel beside the main menu, on its left.
        egui::Window::new("Control Panel")
            .constrain_to(area)
            .open(&mut open.control)
            .pivot(egui::Align2::RIGHT_BOTTOM)
            .default_pos(egui::pos2(menu_left - gap, bottom_right.y))
            .show(ctx, |ui| out.extend(self.control.ui(ui)));
        egui::Window::new("Velocities")
            .constrain_to(area)
            .open(&mut open.velocities)
            .default_pos(screen.left_top() + egui::vec2(gap, gap))
            .show(ctx, |ui| self.velocities.ui(ui));
        egui::Window::new("Sonar")
            .constrain_to(area)
            .open(&mut open.sonar)
            .pivot(egui::Align2::RIGHT_TOP)
            .default_pos(screen.right_top() + egui::vec2(-gap, gap))
            .show(ctx, |ui| out.extend(self.sonar.ui(ui, &w.sensors)));
        egui::Window::new("Frames")
            .constrain_to(area)
            .open(&mut open.frames)
            .pivot(egui::Align2::LEFT_BOTTOM)
            .default_pos(screen.left_bottom() + egui::vec2(gap, -34.0))
            .show(ctx, |ui| self.frames.ui(ui));
        egui::Window::new("Help")
            .constrain_to(area)
            .open(&mut open.help)
            .default_pos(screen.center() - egui::vec2(200.0, 150.0))
            .show(ctx, help_ui);
        let cx = planner_context(w);
        egui::Window::new("Mission Planner")
            .constrain_to(area)
            .open(&mut open.planner)
            .default_pos(screen.center() - egui::vec2(400.0, 250.0))
            .show(ctx, |ui| out.extend(self.planner.ui(ui, &cx)));
        if self.open.sonar && !open.sonar {
            self.sonar.clear();
        }
        self.open = open;
        out
    }

    /// The main menu's contents.
    fn menu(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut out = Vec::new();
        ui.label(format!("t = {:.1} s", self.time_s));
        let was_sonar = self.open.sonar;
        for (on, label) in [
            (&mut self.open.velocities, "Velocities"),
            (&mut self.open.frames, "Frames"),
            (&mut self.open.sonar, "Sonar"),
            (&mut self.open.control, "Control Panel"),
            (&mut self.open.recorder, "Recorder"),
            (&mut self.open.coefficients, "Coefficients"),
            (&mut self.open.planner, "Mission Planner"),
            (&mut self.open.help, "Help"),
        ] {
            ui.checkbox(on, label).on_hover_text(help::menu(label));
        }
        if was_sonar && !self.open.sonar {
            self.sonar.clear();
        }
        if ui
            .checkbox(&mut self.dynamic, "Dynamics")
            .on_hover_text(help::menu("Dynamics"))
            .changed()
        {
            out.push(Action::Dynamics(self.dynamic));
        }
        ui.separator();
        ui.horizontal(|ui| {
            for (name, label) in TERRAINS {
                if ui
                    .radio(self.terrain == name, label)
                    .on_hover_text(help::menu(label))
                    .clicked()
                    && self.terrain != name
                {
                    self.terrain = name;
                    out.push(Action::Terrain(name));
                }
            }
        });
        ui.separator();
        let planned = !self.planner.waypoints.is_empty();
        if ui
            .add_enabled(planned, egui::Button::new("Execute Mission"))
            .on_hover_text(help::menu("Execute Mission"))
            .on_disabled_hover_text(help::menu("Execute Mission"))
            .clicked()
        {
            out.push(Action::Plan(Box::new(self.planner.mission())));
        }
        ui.horizontal(|ui| {
            if ui
                .button("Reset")
                .on_hover_text(help::menu("Reset"))
                .clicked()
            {
                out.push(Action::Reset);
            }
            if ui
                .button("Exit")
                .on_hover_text(help::menu("Exit"))
                .clicked()
            {
                out.push(Action::Exit);
            }
        });
        out
    }
}

/// The help panel: the keys and the mouse.
fn help_ui(ui: &mut egui::Ui) {
    ui.label("Rest the pointer on any control to see what it does.");
    ui.separator();
    egui::Grid::new("keys")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            for (key, what) in help::KEYS {
                ui.strong(key);
                ui.label(what);
                ui.end_row();
            }
        });
}

/// What the Mission Planner needs of the run: the terrain, its extent, the vehicle.
fn planner_context(w: &WorldRun) -> Context<'_> {
    let sim = &w.run.sim;
    let p = sim.state.position_ned_m;
    let extent = match &w.terrain {
        Some(dynasim_world::Terrain::Pool(_)) => (
            0.0,
            dynasim_sim::mission::POOL_WIDTH_M,
            0.0,
            dynasim_sim::mission::POOL_LENGTH_M,
        ),
        Some(dynasim_world::Terrain::Grid(g)) => {
            (g.y0_m, g.y0_m + g.height_m(), g.x0_m, g.x0_m + g.width_m())
        }
        None => (p.x - 100.0, p.x + 100.0, p.y - 100.0, p.y + 100.0),
    };
    Context {
        terrain: w.terrain.as_ref(),
        extent,
        vehicle_ned_m: p,
        heading_rad: sim.euler_rad().2,
        curvature_limit_per_m: sim
            .model
            .kinematic
            .map(|k| k.curvature_per_m_at_full_rudder),
        length_m: sim.model.spec.length_m,
    }
}
