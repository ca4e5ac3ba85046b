//! The Mission Planner (Magrino 1991, App. C §I and §L list the Mission Planner and Execute
//! Mission as never finished; this builds them): a top view of the terrain on which a click
//! adds a waypoint, a drag moves one and a right click deletes it; each waypoint's depth and
//! speed are editable; the guidance law and the path generator are chosen from lists; the
//! generated path is drawn as it changes, with the path report's figures (length, peak
//! curvature against the vehicle's limit, curvature jumps). Execute Mission flies the plan
//! from where the vehicle is; Save writes it as a scenario file.
//!
//! The top view is north up, east to the right, one metre as long on both axes; the mouse
//! wheel zooms about the pointer and a middle drag pans, so a region of the harbor or the bay
//! can be planned in.

use crate::action::Action;
use dynasim_sim::guidance::generate::{generate, report, PathReport, SampledPath};
use dynasim_sim::mission::{
    LawName, MissionKind, MissionSpec, PathMethodName, PathSpec, WaypointSpec, PATTERN_S0_M,
};
use dynasim_world::Terrain;
use egui::{Color32, Pos2, Rect, Sense, Stroke, Ui, Vec2};
use glam::DVec3;
use std::path::Path;

/// The laws on the list, with their labels.
pub const LAWS: [(LawName, &str); 6] = [
    (LawName::Los, "LOS"),
    (LawName::Ilos, "Integral LOS"),
    (LawName::IlosBorhaug, "Integral LOS (Børhaug)"),
    (LawName::CourseLos, "Course-control LOS"),
    (LawName::SpatialTracking, "Spatial tracking"),
    (LawName::CrossTrack, "Cross-track"),
];

/// The path generators on the list, with their labels.
pub const METHODS: [(PathMethodName, &str); 7] = [
    (PathMethodName::Straight, "Straight legs"),
    (PathMethodName::Dubins, "Dubins"),
    (PathMethodName::Clothoid, "Clothoids"),
    (PathMethodName::Chsi, "CHSI"),
    (PathMethodName::MonotoneChsi, "Monotone CHSI"),
    (PathMethodName::NaturalSpline, "Natural spline"),
    (PathMethodName::BSpline, "B-spline"),
];

/// A waypoint within this many points of the pointer is under it.
const PICK_POINTS: f32 = 9.0;
/// The top view's size (points).
const VIEW: Vec2 = Vec2::new(440.0, 360.0);

/// What the planner needs to know of the session.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// The terrain (None: open water round the vehicle).
    pub terrain: Option<&'a Terrain>,
    /// The area to show at first: north min/max, east min/max (m).
    pub extent: (f64, f64, f64, f64),
    /// Where the vehicle is (m, NED), and its heading (rad).
    pub vehicle_ned_m: DVec3,
    /// Its heading (rad).
    pub heading_rad: f64,
    /// Its full-rudder curvature (1/m), if its file gives one.
    pub curvature_limit_per_m: Option<f64>,
    /// Its length (m).
    pub length_m: f64,
}

/// The top view's mapping between world and screen: north up, east right, uniform scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopView {
    /// The world point at the middle of the view (north, east, m).
    pub centre_ne_m: (f64, f64),
    /// Points per metre.
    pub scale: f64,
    /// The view's rectangle on screen.
    pub rect: Rect,
}

impl TopView {
    /// A view of `extent` (north min/max, east min/max) fitted into `rect`.
    pub fn fit(extent: (f64, f64, f64, f64), rect: Rect) -> TopView {
        let (n0, n1, e0, e1) = extent;
        let scale = (f64::from(rect.width()) / (e1 - e0).max(1e-6))
            .min(f64::from(rect.height()) / (n1 - n0).max(1e-6))
            * 0.95;
        TopView {
            centre_ne_m: (0.5 * (n0 + n1), 0.5 * (e0 + e1)),
            scale,
            rect,
        }
    }

    /// Where the world point (north, east) is on screen.
    pub fn to_screen(&self, north_m: f64, east_m: f64) -> Pos2 {
        let c = self.rect.center();
        Pos2::new(
            c.x + ((east_m - self.centre_ne_m.1) * self.scale) as f32,
            c.y - ((north_m - self.centre_ne_m.0) * self.scale) as f32,
        )
    }

    /// The world point (north, east) under the screen point `p`.
    pub fn to_world(&self, p: Pos2) -> (f64, f64) {
        let c = self.rect.center();
        (
            self.centre_ne_m.0 - f64::from(p.y - c.y) / self.scale,
            self.centre_ne_m.1 + f64::from(p.x - c.x) / self.scale,
        )
    }

    /// Zooms by `factor` keeping the world point under `p` where it is.
    pub fn zoom_about(&mut self, p: Pos2, factor: f64) {
        let before = self.to_world(p);
        self.scale = (self.scale * factor).clamp(1e-4, 1e4);
        let after = self.to_world(p);
        self.centre_ne_m.0 += before.0 - after.0;
        self.centre_ne_m.1 += before.1 - after.1;
    }
}

/// The generated path of the plan and its report.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The samples.
    pub path: SampledPath,
    /// Lekkas & Fossen's criteria.
    pub report: PathReport,
}

/// The planner's state.
#[derive(Debug, Clone)]
pub struct PlannerPanel {
    /// The waypoints, in order (m, NED; depth is z; speed m/s).
    pub waypoints: Vec<WaypointSpec>,
    /// Guidance law.
    pub law: LawName,
    /// Path generator.
    pub method: PathMethodName,
    /// LOS lookahead (m).
    pub lookahead_m: f64,
    /// Spatial tracking's forerunner distance (m).
    pub s0_m: f64,
    /// Where Save writes.
    pub save_path: String,
    /// The top view, once drawn.
    pub view: Option<TopView>,
    /// The generated path, or why there is none.
    pub generated: Option<Result<Generated, String>>,
    /// The waypoint being dragged.
    dragging: Option<usize>,
    /// What `generated` was made from.
    made_from: Option<(Vec<WaypointSpec>, PathMethodName)>,
    /// The top view's picture of the terrain, once made.
    picture: Option<Picture>,
}

/// The terrain's picture on the GPU, as egui holds it.
#[derive(Clone)]
struct Picture(egui::TextureHandle);

impl std::fmt::Debug for Picture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Picture")
    }
}

impl Default for PlannerPanel {
    fn default() -> Self {
        PlannerPanel {
            waypoints: Vec::new(),
            law: LawName::Los,
            method: PathMethodName::Straight,
            lookahead_m: 3.0,
            s0_m: PATTERN_S0_M,
            save_path: "mission-plan.toml".into(),
            view: None,
            generated: None,
            dragging: None,
            made_from: None,
            picture: None,
        }
    }
}

impl PlannerPanel {
    /// The planner for a vehicle `length_m` long: lookahead two lengths.
    pub fn for_vehicle(length_m: f64) -> PlannerPanel {
        PlannerPanel {
            lookahead_m: (2.0 * length_m).max(1.0),
            ..PlannerPanel::default()
        }
    }

    /// Forgets the top view (another terrain).
    pub fn new_terrain(&mut self) {
        self.view = None;
        self.picture = None;
        self.waypoints.clear();
        self.generated = None;
        self.made_from = None;
    }

    /// The plan as a mission flown from where the vehicle is.
    pub fn mission(&self) -> MissionSpec {
        let mut m = MissionSpec::new(
            MissionKind::Waypoints,
            self.waypoints
                .first()
                .and_then(|w| w.speed_mps)
                .unwrap_or(0.5),
        );
        m.law = self.law;
        m.waypoints = self.waypoints.clone();
        m.path = Some(PathSpec::new(self.method));
        match self.law {
            LawName::SpatialTracking => m.s0_m = Some(self.s0_m),
            LawName::CrossTrack => {}
            _ => m.lookahead_m = Some(self.lookahead_m),
        }
        m
    }

    /// Adds a waypoint at (north, east), at the depth and speed of the last one (or `depth_m`
    /// and 0.5 m/s).
    pub fn add(&mut self, north_m: f64, east_m: f64, depth_m: f64) {
        let (z, v) = self
            .waypoints
            .last()
            .map_or((depth_m, Some(0.5)), |w| (w.z_m, w.speed_mps));
        self.waypoints.push(WaypointSpec {
            x_m: north_m,
            y_m: east_m,
            z_m: z,
            speed_mps: v,
        });
    }

    /// The waypoint under the screen point `p`, if any.
    fn pick(&self, view: &TopView, p: Pos2) -> Option<usize> {
        self.waypoints
            .iter()
            .enumerate()
            .map(|(i, w)| (i, view.to_screen(w.x_m, w.y_m).distance(p)))
            .filter(|(_, d)| *d <= PICK_POINTS)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// Generates the path again if the plan changed.
    fn regenerate(&mut self, cx: &Context<'_>) {
        let key = (self.waypoints.clone(), self.method);
        if self.made_from.as_ref() == Some(&key) {
            return;
        }
        self.made_from = Some(key);
        let mut points = vec![cx.vehicle_ned_m];
        points.extend(
            self.waypoints
                .iter()
                .map(|w| DVec3::new(w.x_m, w.y_m, w.z_m)),
        );
        if self.waypoints.is_empty() {
            self.generated = None;
            return;
        }
        let limit = cx
            .curvature_limit_per_m
            .unwrap_or(1.0 / cx.length_m.max(0.1));
        let spec = PathSpec::new(self.method);
        let result = spec
            .method(Path::new("mission planner"), limit)
            .map_err(|e| e.to_string())
            .and_then(|method| {
                let chord: f64 = points.windows(2).map(|p| p[0].distance(p[1])).sum();
                let spacing = (chord / 2000.0).max(spec.spacing_m);
                let path = generate(&points, &method, spacing).map_err(|e| e.to_string())?;
                let report = report(&points, &method, &path, cx.curvature_limit_per_m);
                Ok(Generated { path, report })
            });
        self.generated = Some(result);
    }

    /// Draws the planner; the actions it asks for (Execute, Save).
    pub fn ui(&mut self, ui: &mut Ui, cx: &Context<'_>) -> Vec<Action> {
        let mut out = Vec::new();
        self.regenerate(cx);
        ui.horizontal_top(|ui| {
            self.top_view(ui, cx);
            ui.vertical(|ui| out.extend(self.side(ui, cx)));
        });
        out
    }

    /// The top view: terrain, vehicle, waypoints, path; clicks and drags.
    fn top_view(&mut self, ui: &mut Ui, cx: &Context<'_>) {
        let (response, painter) = ui.allocate_painter(VIEW, Sense::click_and_drag());
        let rect = response.rect;
        let mut view = match self.view {
            Some(v) => TopView { rect, ..v },
            None => TopView::fit(cx.extent, rect),
        };
        painter.rect_filled(rect, 0.0, Color32::from_rgb(30, 45, 60));
        self.draw_terrain(ui, &painter, &view, cx);
        let pointer = response.hover_pos();
        // Interaction: zoom, pan, add, move, delete.
        if let Some(p) = pointer {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                view.zoom_about(p, (f64::from(scroll) * 0.003).exp());
            }
        }
        if response.dragged_by(egui::PointerButton::Middle) {
            let d = response.drag_delta();
            view.centre_ne_m.0 += f64::from(d.y) / view.scale;
            view.centre_ne_m.1 -= f64::from(d.x) / view.scale;
        }
        if response.drag_started_by(egui::PointerButton::Primary) {
            // The waypoint where the press began (the pointer has moved on a little since).
            self.dragging = ui
                .input(|i| i.pointer.press_origin())
                .and_then(|p| self.pick(&view, p));
        }
        if let (Some(i), Some(p)) = (self.dragging, response.interact_pointer_pos()) {
            if response.dragged_by(egui::PointerButton::Primary) {
                let (n, e) = view.to_world(p);
                if let Some(w) = self.waypoints.get_mut(i) {
                    w.x_m = n;
                    w.y_m = e;
                }
            }
        }
        if response.drag_stopped() {
            self.dragging = None;
        }
        if response.clicked() {
            if let Some(p) = response.interact_pointer_pos() {
                if self.pick(&view, p).is_none() {
                    let (n, e) = view.to_world(p);
                    self.add(n, e, cx.vehicle_ned_m.z.max(0.3));
                }
            }
        }
        if response.secondary_clicked() {
            if let Some(i) = response
                .interact_pointer_pos()
                .and_then(|p| self.pick(&view, p))
            {
                self.waypoints.remove(i);
            }
        }
        self.draw_plan(&painter, &view, cx);
        if let Some(p) = pointer {
            let (n, e) = view.to_world(p);
            painter.text(
                rect.left_bottom() + egui::vec2(4.0, -4.0),
                egui::Align2::LEFT_BOTTOM,
                format!("N {n:.1} m  E {e:.1} m"),
                egui::FontId::monospace(11.0),
                Color32::WHITE,
            );
        }
        self.view = Some(view);
    }

    /// The terrain under the plan: the pool's outline and halves, or the grid's depths.
    fn draw_terrain(&mut self, ui: &Ui, painter: &egui::Painter, view: &TopView, cx: &Context<'_>) {
        let (n0, n1, e0, e1) = cx.extent;
        let corner_a = view.to_screen(n1, e0);
        let corner_b = view.to_screen(n0, e1);
        let area = Rect::from_two_pos(corner_a, corner_b);
        match cx.terrain {
            Some(t @ Terrain::Grid(_)) => {
                let texture = self.picture.get_or_insert_with(|| {
                    Picture(ui.ctx().load_texture(
                        "planner-terrain",
                        depth_picture(t, cx.extent),
                        egui::TextureOptions::LINEAR,
                    ))
                });
                painter.image(
                    texture.0.id(),
                    area,
                    Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                    Color32::WHITE,
                );
            }
            Some(t @ Terrain::Pool(_)) => {
                // Shallow half lighter, deep half darker (the floor depth at each end).
                let mid_e = 0.5 * (e0 + e1);
                for (a, b) in [(e0, mid_e), (mid_e, e1)] {
                    let d = t.depth_at_ned(0.5 * (n0 + n1), 0.5 * (a + b));
                    let shade = (200.0 - 50.0 * d).clamp(60.0, 200.0) as u8;
                    painter.rect_filled(
                        Rect::from_two_pos(view.to_screen(n1, a), view.to_screen(n0, b)),
                        0.0,
                        Color32::from_rgb(shade / 3, shade / 2 + 40, shade),
                    );
                }
                painter.rect_stroke(
                    area,
                    0.0,
                    Stroke::new(2.0, Color32::WHITE),
                    egui::StrokeKind::Inside,
                );
            }
            None => {
                painter.rect_stroke(
                    area,
                    0.0,
                    Stroke::new(1.0, Color32::GRAY),
                    egui::StrokeKind::Inside,
                );
            }
        }
    }

    /// The vehicle, the waypoints and the generated path.
    fn draw_plan(&self, painter: &egui::Painter, view: &TopView, cx: &Context<'_>) {
        let v = view.to_screen(cx.vehicle_ned_m.x, cx.vehicle_ned_m.y);
        let (s, c) = cx.heading_rad.sin_cos();
        let nose = v + Vec2::new(s as f32, -c as f32) * 12.0;
        painter.circle_filled(v, 5.0, Color32::from_rgb(255, 140, 0));
        painter.line_segment([v, nose], Stroke::new(2.0, Color32::from_rgb(255, 140, 0)));
        if let Some(Ok(g)) = &self.generated {
            let pts: Vec<Pos2> = g
                .path
                .points
                .iter()
                .map(|p| view.to_screen(p.x, p.y))
                .collect();
            let color = if g.report.exceeds_limit {
                Color32::from_rgb(255, 70, 70)
            } else {
                Color32::from_rgb(230, 40, 160)
            };
            painter.add(egui::Shape::line(pts, Stroke::new(2.0, color)));
        }
        for (i, w) in self.waypoints.iter().enumerate() {
            let p = view.to_screen(w.x_m, w.y_m);
            painter.circle(p, 6.0, Color32::WHITE, Stroke::new(1.0, Color32::BLACK));
            painter.text(
                p + Vec2::new(8.0, -8.0),
                egui::Align2::LEFT_BOTTOM,
                format!("{}", i + 1),
                egui::FontId::proportional(12.0),
                Color32::WHITE,
            );
        }
    }

    /// The lists, the waypoint table, the report and the buttons.
    fn side(&mut self, ui: &mut Ui, cx: &Context<'_>) -> Vec<Action> {
        let mut out = Vec::new();
        egui::ComboBox::from_label("Law")
            .selected_text(label_of(&LAWS, self.law))
            .show_ui(ui, |ui| {
                for (law, label) in LAWS {
                    ui.selectable_value(&mut self.law, law, label);
                }
            })
            .response
            .on_hover_text("The guidance law that flies the plan: LOS and its integral and course-control forms, Kanayama's spatial tracking or cross-track guidance.");
        egui::ComboBox::from_label("Path")
            .selected_text(label_of(&METHODS, self.method))
            .show_ui(ui, |ui| {
                for (m, label) in METHODS {
                    ui.selectable_value(&mut self.method, m, label);
                }
            })
            .response
            .on_hover_text("How the path joins the waypoints: straight legs, Dubins (arcs and lines), clothoids, CHSI or monotone CHSI, a natural cubic spline or a B-spline.");
        match self.law {
            LawName::SpatialTracking => {
                ui.add(egui::Slider::new(&mut self.s0_m, 0.5..=50.0).text("s0 (m)"))
                    .on_hover_text("Spatial tracking's forerunner distance s0 (m): the forerunner the vehicle steers for runs this far along the path ahead of its image point (the nearest point); shorter turns onto the path harder.");
            }
            LawName::CrossTrack => {}
            _ => {
                ui.add(egui::Slider::new(&mut self.lookahead_m, 0.5..=100.0).text("Lookahead (m)"))
                    .on_hover_text("The LOS lookahead distance (m) along the path: shorter turns onto the path harder, longer more gently.");
            }
        }
        ui.separator();
        let mut delete = None;
        egui::Grid::new("waypoints").striped(true).show(ui, |ui| {
            ui.strong("#");
            ui.strong("N (m)");
            ui.strong("E (m)");
            ui.strong("Depth (m)");
            ui.strong("Speed (m/s)");
            ui.end_row();
            for (i, w) in self.waypoints.iter_mut().enumerate() {
                let row = ui.label(format!("{}", i + 1));
                ui.label(format!("{:.1}", w.x_m));
                ui.label(format!("{:.1}", w.y_m));
                ui.add(
                    egui::DragValue::new(&mut w.z_m)
                        .speed(0.05)
                        .range(0.0..=5000.0),
                )
                .labelled_by(row.id)
                .on_hover_text("This waypoint's depth (m, below the surface): drag or type.");
                let mut v = w.speed_mps.unwrap_or(0.5);
                if ui
                    .add(egui::DragValue::new(&mut v).speed(0.01).range(0.05..=10.0))
                    .labelled_by(row.id)
                    .on_hover_text("Speed on the leg to this waypoint (m/s): drag or type.")
                    .changed()
                {
                    w.speed_mps = Some(v);
                }
                if ui
                    .small_button("x")
                    .on_hover_text("delete this waypoint")
                    .clicked()
                {
                    delete = Some(i);
                }
                ui.end_row();
            }
        });
        if let Some(i) = delete {
            self.waypoints.remove(i);
        }
        if self.waypoints.is_empty() {
            ui.label("Click the top view to add waypoints; drag to move, right-click to delete.");
        }
        ui.separator();
        self.report_ui(ui, cx);
        ui.separator();
        ui.horizontal(|ui| {
            let ready = matches!(self.generated, Some(Ok(_)));
            if ui
                .add_enabled(ready, egui::Button::new("Execute"))
                .on_hover_text("Fly the plan from where the vehicle is now.")
                .clicked()
            {
                out.push(Action::Plan(Box::new(self.mission())));
            }
            if ui
                .button("Clear")
                .on_hover_text("Delete every waypoint and start the plan again.")
                .clicked()
            {
                self.waypoints.clear();
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("Scenario file");
            ui.text_edit_singleline(&mut self.save_path)
                .labelled_by(l.id)
                .on_hover_text("Where Save writes the plan as a scenario file (a path).");
            if ui
                .add_enabled(!self.waypoints.is_empty(), egui::Button::new("Save"))
                .on_hover_text("Write the plan as a scenario file that `dynasim run` accepts.")
                .clicked()
            {
                out.push(Action::SavePlan {
                    mission: Box::new(self.mission()),
                    path: self.save_path.clone().into(),
                });
            }
        });
        out
    }

    /// The path report's figures.
    fn report_ui(&self, ui: &mut Ui, cx: &Context<'_>) {
        match &self.generated {
            None => {}
            Some(Err(e)) => {
                ui.colored_label(Color32::from_rgb(230, 60, 60), format!("No path: {e}"));
            }
            Some(Ok(g)) => {
                let r = &g.report;
                ui.label(format!("Length {:.1} m", r.length_m));
                let peak = format!("Peak curvature {:.4} 1/m", r.max_curvature_per_m);
                match cx.curvature_limit_per_m {
                    Some(limit) if r.exceeds_limit => {
                        ui.colored_label(
                            Color32::from_rgb(230, 60, 60),
                            format!("{peak}: above the vehicle's {limit:.4} 1/m"),
                        );
                    }
                    Some(limit) => {
                        ui.label(format!("{peak} (vehicle's limit {limit:.4})"));
                    }
                    None => {
                        ui.label(peak);
                    }
                }
                // A kink (no G1) the vehicle cannot fly exactly; a curvature jump (G1, no G2)
                // asks for a sudden rudder.
                let kinks: Vec<_> = r.joints.iter().filter(|j| !j.g1).collect();
                let jumps: Vec<_> = r.joints.iter().filter(|j| j.g1 && !j.g2).collect();
                let worst_kink = kinks.iter().map(|j| j.kink_deg).fold(0.0_f64, f64::max);
                let worst_jump = jumps
                    .iter()
                    .map(|j| j.curvature_jump_per_m.abs())
                    .fold(0.0_f64, f64::max);
                ui.label(format!(
                    "Joints {}: {} kinks (largest {worst_kink:.1}°), {} curvature jumps (largest {worst_jump:.4} 1/m)",
                    r.joints.len(),
                    kinks.len(),
                    jumps.len()
                ));
            }
        }
    }
}

fn label_of<T: PartialEq + Copy>(list: &[(T, &'static str)], v: T) -> &'static str {
    list.iter().find(|(x, _)| *x == v).map_or("?", |(_, l)| *l)
}

/// A picture of the grid's depths over `extent` (north up): land tan, water darker blue with
/// depth.
fn depth_picture(t: &Terrain, extent: (f64, f64, f64, f64)) -> egui::ColorImage {
    let (n0, n1, e0, e1) = extent;
    let w = 256usize;
    let h = ((n1 - n0) / (e1 - e0) * w as f64)
        .round()
        .clamp(16.0, 512.0) as usize;
    let mut deepest = 1.0_f64;
    let depths: Vec<f64> = (0..h)
        .flat_map(|r| {
            let n = n1 - (r as f64 + 0.5) / h as f64 * (n1 - n0);
            (0..w).map(move |c| (n, e0 + (c as f64 + 0.5) / w as f64 * (e1 - e0)))
        })
        .map(|(n, e)| t.depth_at_ned(n, e))
        .inspect(|d| deepest = deepest.max(*d))
        .collect();
    let pixels = depths
        .iter()
        .map(|&d| {
            if d <= 0.0 {
                Color32::from_rgb(170, 150, 110)
            } else {
                let f = (d / deepest).sqrt();
                Color32::from_rgb(
                    (40.0 * (1.0 - f)) as u8,
                    (150.0 - 110.0 * f) as u8,
                    (210.0 - 120.0 * f) as u8,
                )
            }
        })
        .collect();
    egui::ColorImage::new([w, h], pixels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_top_view_maps_world_and_screen_both_ways_north_up() {
        let rect = Rect::from_min_size(Pos2::new(100.0, 50.0), Vec2::new(400.0, 200.0));
        let v = TopView::fit((0.0, 10.0, 0.0, 40.0), rect);
        let centre = v.to_screen(5.0, 20.0);
        assert!((centre - rect.center()).length() < 1e-3);
        let north = v.to_screen(10.0, 20.0);
        assert!(north.y < centre.y, "north is up");
        let east = v.to_screen(5.0, 40.0);
        assert!(east.x > centre.x, "east is right");
        let (n, e) = v.to_world(Pos2::new(321.0, 77.0));
        let back = v.to_screen(n, e);
        assert!((back - Pos2::new(321.0, 77.0)).length() < 1e-3);
        // One metre as long on both axes.
        let dn = v.to_screen(6.0, 20.0).y - centre.y;
        let de = v.to_screen(5.0, 21.0).x - centre.x;
        assert!((dn.abs() - de.abs()).abs() < 1e-3);
    }

    #[test]
    fn zooming_keeps_the_point_under_the_pointer() {
        let rect = Rect::from_min_size(Pos2::ZERO, Vec2::new(400.0, 300.0));
        let mut v = TopView::fit((0.0, 100.0, 0.0, 100.0), rect);
        let p = Pos2::new(80.0, 220.0);
        let before = v.to_world(p);
        v.zoom_about(p, 3.0);
        let after = v.to_world(p);
        assert!((before.0 - after.0).abs() < 1e-9 && (before.1 - after.1).abs() < 1e-9);
    }

    #[test]
    fn the_plan_is_a_waypoint_mission_with_the_chosen_law_and_path() {
        let mut p = PlannerPanel::for_vehicle(2.36);
        p.add(3.0, 4.0, 1.2);
        p.add(10.0, 20.0, 9.9);
        p.law = LawName::SpatialTracking;
        p.method = PathMethodName::Dubins;
        let m = p.mission();
        assert_eq!(m.kind, MissionKind::Waypoints);
        assert_eq!(m.law, LawName::SpatialTracking);
        assert_eq!(m.s0_m, Some(PATTERN_S0_M));
        assert_eq!(m.path.map(|p| p.method), Some(PathMethodName::Dubins));
        assert_eq!(m.waypoints.len(), 2);
        assert_eq!(
            m.waypoints[1].z_m, 1.2,
            "a new waypoint takes the last one's depth"
        );
        assert!(m.leg_from_start(), "flown from where the vehicle is");
    }
}
