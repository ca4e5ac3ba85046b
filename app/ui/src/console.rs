//! The whole console: the main menu and the panels it opens, placed as DYNASIM placed them.

use crate::action::Action;
use crate::control::ControlPanel;
use crate::layout::{placed, Layout, Slot, MENU_TITLE};
use crate::planner::{Context, PlannerPanel};
use crate::sonar::SonarPanel;
use crate::velocities::VelocitiesPanel;
use crate::view::ViewDials;
use crate::{chart, help};
use dynasim_sim::Mode;
use dynasim_world::WorldRun;

/// The panels the main menu opens (Magrino 1991, App. C), in the menu's order. Each one's
/// label (the menu box, the window title and a script's name for it) and hover help come from
/// here, and [`Open::flag`] has a box for each, so a new panel is a variant, its two texts, its
/// field in [`Open`] and its window in [`Console::show`] (or the App's, for the Recorder and
/// the Coefficients): the compiler points at each place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Panel {
    /// The six velocities and accelerations as strip charts.
    Velocities,
    /// Frame times.
    Frames,
    /// The sonars and the bottom contour.
    Sonar,
    /// Fins, screws, missions and holds.
    Control,
    /// Recording and playback.
    Recorder,
    /// Live tuning of the vehicle's coefficients.
    Coefficients,
    /// The Mission Planner.
    Planner,
    /// The keys and the mouse.
    Help,
}

impl Panel {
    /// Every panel, in the main menu's order.
    pub const ALL: [Panel; 8] = [
        Panel::Velocities,
        Panel::Frames,
        Panel::Sonar,
        Panel::Control,
        Panel::Recorder,
        Panel::Coefficients,
        Panel::Planner,
        Panel::Help,
    ];

    /// The menu box's label, the window's title and the name scripts use.
    pub fn label(self) -> &'static str {
        match self {
            Panel::Velocities => "Velocities",
            Panel::Frames => "Frames",
            Panel::Sonar => "Sonar",
            Panel::Control => "Control Panel",
            Panel::Recorder => "Recorder",
            Panel::Coefficients => "Coefficients",
            Panel::Planner => "Mission Planner",
            Panel::Help => "Help",
        }
    }

    /// The menu box's hover help.
    pub fn help(self) -> &'static str {
        match self {
            Panel::Velocities => "The six body velocities and their accelerations as strip charts (upper left).",
            Panel::Frames => "Time between drawn frames and the frame rate, as strip charts.",
            Panel::Sonar => "The five sonars, their ranges, speed and heading, floor and depth, and the bottom contour (upper right).",
            Panel::Control => "Rudders, planes, the six RPM bars, the preprogrammed missions and the Auto boxes.",
            Panel::Recorder => "Record the session as a scenario file that replays it bit for bit, or play one back (bottom left).",
            Panel::Coefficients => "Tune the vehicle's added mass, hydrodynamic derivatives, mass properties and actuator constants live, with the base vehicle as a ghost and the manoeuvre figures of both (bottom left).",
            Panel::Planner => "Plan a waypoint mission on a top view of the terrain: click adds a waypoint, drag moves it, right-click deletes it.",
            Panel::Help => "The keys and the mouse in the 3-D view.",
        }
    }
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
    /// The help panel (keys and mouse).
    pub help: bool,
    /// The Mission Planner.
    pub planner: bool,
    /// The Recorder.
    pub recorder: bool,
    /// The Coefficients panel.
    pub coefficients: bool,
}

impl Open {
    /// The box that says whether `panel` is open.
    pub fn flag(&mut self, panel: Panel) -> &mut bool {
        match panel {
            Panel::Velocities => &mut self.velocities,
            Panel::Frames => &mut self.frames,
            Panel::Sonar => &mut self.sonar,
            Panel::Control => &mut self.control,
            Panel::Recorder => &mut self.recorder,
            Panel::Coefficients => &mut self.coefficients,
            Panel::Planner => &mut self.planner,
            Panel::Help => &mut self.help,
        }
    }

    /// Whether `panel` is open.
    pub fn is(mut self, panel: Panel) -> bool {
        *self.flag(panel)
    }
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
    /// Where the windows open.
    pub layout: Layout,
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
            sonar: SonarPanel {
                bar_scale_m: bar_scale_m(w),
                ..SonarPanel::new(60.0)
            },
            frames: FramesPanel::new(),
            view: ViewDials::dynasim(distance_m),
            terrain,
            time_s: 0.0,
            dynamic: w.run.sim.mode == Mode::Dynamic,
            planner: PlannerPanel::for_vehicle(w.run.sim.model.spec.length_m),
            layout: Layout::default(),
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
            || self.control.refollow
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
        let area = work_area(ctx);
        let mut slots = vec![Slot::Menu];
        slots.extend(
            Panel::ALL
                .into_iter()
                .filter(|&p| self.open.is(p))
                .map(Slot::Panel),
        );
        self.layout.begin(ctx, &slots);
        let window = |title: &'static str| egui::Window::new(title).constrain_to(area);
        // The main menu with the five dials at its top, in the bottom right corner.
        let menu = window(MENU_TITLE).resizable(false);
        placed(menu, &mut self.layout, ctx, Slot::Menu).show(ctx, |ui| {
            ui.spacing_mut().item_spacing.y = 2.0;
            self.view.ui(ui);
            ui.separator();
            out.extend(self.menu(ui));
        });
        let mut open = self.open;
        let win = window(Panel::Control.label())
            .open(&mut open.control)
            .resizable(false);
        placed(win, &mut self.layout, ctx, Slot::Panel(Panel::Control))
            .show(ctx, |ui| out.extend(self.control.ui(ui)));
        let win = window(Panel::Velocities.label()).open(&mut open.velocities);
        placed(win, &mut self.layout, ctx, Slot::Panel(Panel::Velocities))
            .show(ctx, |ui| self.velocities.ui(ui));
        let win = window(Panel::Sonar.label())
            .open(&mut open.sonar)
            .resizable(false);
        placed(win, &mut self.layout, ctx, Slot::Panel(Panel::Sonar))
            .show(ctx, |ui| out.extend(self.sonar.ui(ui, &w.sensors)));
        let win = window(Panel::Frames.label()).open(&mut open.frames);
        placed(win, &mut self.layout, ctx, Slot::Panel(Panel::Frames))
            .show(ctx, |ui| self.frames.ui(ui));
        let win = window(Panel::Help.label()).open(&mut open.help);
        placed(win, &mut self.layout, ctx, Slot::Panel(Panel::Help)).show(ctx, help_ui);
        let cx = planner_context(w);
        let win = window(Panel::Planner.label()).open(&mut open.planner);
        placed(win, &mut self.layout, ctx, Slot::Panel(Panel::Planner))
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
        let was_sonar = self.open.sonar;
        egui::Grid::new("panels").num_columns(2).show(ui, |ui| {
            for (k, panel) in Panel::ALL.into_iter().enumerate() {
                ui.checkbox(self.open.flag(panel), panel.label())
                    .on_hover_text(panel.help());
                if k % 2 == 1 {
                    ui.end_row();
                }
            }
        });
        if was_sonar && !self.open.sonar {
            self.sonar.clear();
        }
        ui.horizontal(|ui| {
            if ui
                .checkbox(&mut self.dynamic, "Dynamics")
                .on_hover_text(help::menu("Dynamics"))
                .changed()
            {
                out.push(Action::Dynamics(self.dynamic));
            }
            ui.label(format!("t = {:.1} s", self.time_s))
                .on_hover_text(help::menu("Time"));
        });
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
        ui.horizontal(|ui| {
            if ui
                .add_enabled(planned, egui::Button::new("Execute Mission"))
                .on_hover_text(help::menu("Execute Mission"))
                .on_disabled_hover_text(help::menu("Execute Mission"))
                .clicked()
            {
                out.push(Action::Plan(Box::new(self.planner.mission())));
            }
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

/// The Sonar panel's bar graphs' scale for `w`'s terrain (m): 8 ft in the pool, as the
/// manual's; elsewhere the terrain's deepest floor, rounded up to a whole metre.
fn bar_scale_m(w: &WorldRun) -> f64 {
    match &w.terrain {
        Some(dynasim_world::Terrain::Grid(g)) => {
            let (lowest, _) = g.range_m();
            if lowest.is_finite() {
                (-lowest).max(1.0).ceil()
            } else {
                crate::sonar::POOL_BAR_SCALE_M
            }
        }
        _ => crate::sonar::POOL_BAR_SCALE_M,
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_panel_has_its_own_label_help_and_box() {
        let mut open = Open::default();
        for (k, p) in Panel::ALL.into_iter().enumerate() {
            assert!(!p.label().is_empty() && p.help().len() > 20, "{p:?}");
            let others = &Panel::ALL[k + 1..];
            assert!(
                others.iter().all(|q| q.label() != p.label()),
                "{p:?}'s label is unique"
            );
            *open.flag(p) = true;
            assert!(open.is(p));
            assert_eq!(
                Panel::ALL.iter().filter(|&&q| open.is(q)).count(),
                k + 1,
                "{p:?} has a box of its own"
            );
        }
    }
}
