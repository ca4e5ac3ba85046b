//! The App's status line, and the mouse and keys it takes.

use super::{App, NOTICE_S, ORBIT_DEG_PER_POINT};
use crate::console::TERRAINS;
use crate::control::FinBar;
use crate::script::{Operation, Press, Setting};
use glam::DVec3;

impl App {
    /// The line at the bottom: time, warp and real-time factor, frame rate, terrain,
    /// vehicle, mission leg, the last event.
    pub(super) fn status_line(&mut self, ui: &mut egui::Ui) {
        let line = self.status_text();
        let notice = self
            .notice
            .as_ref()
            .filter(|n| n.at.elapsed().as_secs_f64() < NOTICE_S)
            .cloned();
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.label(egui::RichText::new(line).monospace());
                if let Some(n) = notice {
                    let color = if n.error {
                        egui::Color32::from_rgb(230, 60, 60)
                    } else {
                        egui::Color32::from_rgb(240, 190, 60)
                    };
                    ui.separator();
                    ui.colored_label(color, n.text);
                }
            });
        });
    }

    /// The status line's fixed part.
    pub fn status_text(&self) -> String {
        let run = &self.world.run;
        let mut parts = vec![format!("t = {:.2} s", run.sim.time_s())];
        let warp = self.clock.warp;
        if let Some(f) = run.sim.fault() {
            // The step guard stopped the run: it stays so until Reset.
            parts.push(format!("STOPPED (Reset starts again): {f}"));
            return parts.join("  │  ");
        }
        let mut w = if self.clock.paused {
            "PAUSED".to_string()
        } else {
            format!("{warp}×")
        };
        if let Some(rtf) = self.clock.real_time_factor().filter(|_| !self.clock.paused) {
            w.push_str(&format!(" (real time ×{rtf:.2})"));
            if rtf < 0.95 * warp {
                w.push_str(": this machine cannot keep up");
            }
        }
        parts.push(w);
        if self.frame_wall_s > 0.0 {
            parts.push(format!("{:4.0} fps", 1.0 / self.frame_wall_s));
        }
        let terrain = TERRAINS
            .iter()
            .find(|(n, _)| *n == self.console.terrain)
            .map_or_else(
                || {
                    self.start
                        .scenario
                        .spec
                        .terrain
                        .clone()
                        .unwrap_or("open water".into())
                },
                |(_, l)| l.to_string(),
            );
        parts.push(terrain);
        parts.push(run.sim.model.spec.name.clone());
        if run.sim.mode == dynasim_sim::Mode::Kinematic {
            parts.push("kinematic".into());
        }
        match &run.mission {
            Some(m) => {
                let f = &m.mission.follower;
                parts.push(format!("leg {}/{}", f.active() + 1, f.segments.len()));
            }
            None if run.approach.as_ref().is_some_and(|a| a.flying()) => {
                parts.push("recovery".into())
            }
            None if run.holds.any() => parts.push("holds".into()),
            None => parts.push("manual".into()),
        }
        if self.world.avoider.as_ref().is_some_and(|a| a.avoiding()) {
            parts.push("avoiding".into());
        }
        if !self.render_note.is_empty() {
            parts.push(self.render_note.clone());
        }
        parts.join("  │  ")
    }

    /// The mouse in the 3-D view (the area no panel covers): left-drag orbits (azimuth and
    /// inclination dials), right- or middle-drag pans, the wheel zooms (the distance dials),
    /// a double click puts the pan back.
    pub(super) fn mouse(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let r = egui::CentralPanel::no_frame()
            .show(ui, |ui| {
                ui.allocate_rect(ui.max_rect(), egui::Sense::click_and_drag())
            })
            .inner;
        let view = &mut self.console.view;
        if view.cockpit {
            return;
        }
        let d = r.drag_delta();
        if r.dragged_by(egui::PointerButton::Primary) {
            view.azimuth_deg = wrap_deg(view.azimuth_deg + f64::from(d.x) * ORBIT_DEG_PER_POINT);
            view.inclination_deg =
                (view.inclination_deg + f64::from(d.y) * ORBIT_DEG_PER_POINT).clamp(-89.0, 89.0);
        }
        if r.dragged_by(egui::PointerButton::Secondary) || r.dragged_by(egui::PointerButton::Middle)
        {
            // The point looked at moves with the pointer: a drag across the whole view moves
            // it about the width of what the view shows at that distance.
            let (_, camera) = self.view();
            let per_point = 2.0 * (0.5 * camera.fov_y_rad).tan() * self.console.view.distance_m()
                / f64::from(r.rect.height().max(1.0));
            let right = camera.forward.cross(camera.up).normalize_or_zero();
            self.pan_ned_m += (-right * f64::from(d.x) + camera.up * f64::from(d.y)) * per_point;
        }
        if r.double_clicked() {
            self.pan_ned_m = DVec3::ZERO;
        }
        if r.hovered() {
            let (scroll, zoom) = ctx.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let factor = (-f64::from(scroll) * 0.003).exp() / f64::from(zoom);
            if factor != 1.0 {
                let view = &mut self.console.view;
                view.set_distance(view.distance_m() * factor);
            }
        }
    }

    /// The keys (F1 shows them): pause, single step, warp, fin and rpm nudges, screenshot,
    /// panels.
    pub(super) fn keys(&mut self, ctx: &egui::Context) {
        use egui::Key;
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let focused = ctx.memory(|m| m.focused().is_some());
        let pressed = |k: Key| ctx.input(|i| i.key_pressed(k));
        if pressed(Key::Space) {
            let paused = !self.clock.paused;
            self.clock.set_paused(paused);
        }
        if pressed(Key::Period) {
            self.single_step();
        }
        if pressed(Key::Plus) || pressed(Key::Equals) {
            self.clock.step_warp(true);
        }
        if pressed(Key::Minus) {
            self.clock.step_warp(false);
        }
        if pressed(Key::Num1) {
            self.clock.set_warp(1.0);
        }
        if !focused {
            let fin = |app: &App, bar: FinBar| app.console.control.fins[bar as usize].value;
            let nudges = [
                (Key::ArrowLeft, FinBar::UpperRudder, 2.0),
                (Key::ArrowRight, FinBar::UpperRudder, -2.0),
                (Key::ArrowUp, FinBar::PortPlane, -2.0),
                (Key::ArrowDown, FinBar::PortPlane, 2.0),
            ];
            for (key, bar, by) in nudges {
                if pressed(key) {
                    let v = fin(self, bar) + by;
                    for a in self.console.control.set_pair(bar, v) {
                        self.act(a);
                    }
                }
            }
        }
        for (key, by) in [(Key::PageUp, 50.0), (Key::PageDown, -50.0)] {
            if pressed(key) {
                let v = self.console.control.rpm[0].value + by;
                self.perform(Operation::Set(Setting::Rpm(0), v));
            }
        }
        if pressed(Key::N) {
            self.perform(Operation::Press(Press::Neutral));
        }
        if pressed(Key::C) {
            self.console.view.cockpit = !self.console.view.cockpit;
        }
        if pressed(Key::A) {
            self.console.view.auv_center = !self.console.view.auv_center;
        }
        if pressed(Key::F12) {
            self.ask_screenshot();
        }
        if pressed(Key::Escape) {
            self.console.open = crate::console::Open::default();
            self.console.sonar.clear();
        }
        if pressed(Key::F1) || pressed(Key::H) {
            self.console.open.help = !self.console.open.help;
        }
    }
}

/// `deg` wrapped into −180…180.
fn wrap_deg(deg: f64) -> f64 {
    (deg + 180.0).rem_euclid(360.0) - 180.0
}
