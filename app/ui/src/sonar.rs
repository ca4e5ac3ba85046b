//! DYNASIM's Sonar panel (Magrino 1991, App. C §H): the five sonar boxes, each sonar's range,
//! the speed and heading dials and the Floor and Depth bar graphs (each with its value above
//! it; [`crate::instruments`]), and the bottom contour (the floor in blue, the vehicle's depth
//! in red) drawn while the panel is open and cleared when it closes.

use crate::chart::Strip;
use crate::Action;
use dynasim_sim::sensors::Sensors;
use egui::{pos2, Color32, Rect, Sense, Shape, Stroke, Ui, Vec2};

/// The panel's readouts and its contour.
#[derive(Debug, Clone)]
pub struct SonarPanel {
    /// Speed over ground (m/s).
    pub speed_mps: f64,
    /// Heading (deg, 0–360).
    pub heading_deg: f64,
    /// Depth of the floor under the vehicle (m), if the altimeter sees it.
    pub floor_m: Option<f64>,
    /// Depth of the vehicle (m), as the depth sensor reads it.
    pub depth_m: f64,
    /// Each sonar's latest range (m), if it has an echo.
    pub ranges_m: Vec<Option<f64>>,
    /// Floor depth history (m).
    pub floor: Strip,
    /// Vehicle depth history (m).
    pub depth: Strip,
    /// The bar graphs' depth at their bottom (m): 8 ft in the pool, as the manual's.
    pub bar_scale_m: f64,
    /// The speed dial's full scale (m/s).
    pub full_scale_mps: f64,
}

/// The manual's floor bar bottoms out at 8 ft.
pub const POOL_BAR_SCALE_M: f64 = 8.0 * 0.3048;

impl SonarPanel {
    /// The panel with `span_s` seconds of contour.
    pub fn new(span_s: f64) -> SonarPanel {
        SonarPanel {
            speed_mps: 0.0,
            heading_deg: 0.0,
            floor_m: None,
            depth_m: 0.0,
            ranges_m: Vec::new(),
            floor: Strip::new(span_s),
            depth: Strip::new(span_s),
            bar_scale_m: POOL_BAR_SCALE_M,
            full_scale_mps: 3.0,
        }
    }

    /// Takes the sensors' readings at `t_s`, the speed and the heading.
    pub fn observe(&mut self, t_s: f64, sensors: &Sensors, speed_mps: f64, heading_rad: f64) {
        let r = &sensors.readings;
        self.speed_mps = speed_mps;
        self.heading_deg = heading_rad.to_degrees().rem_euclid(360.0);
        self.floor_m = r.floor_depth_m;
        self.depth_m = r.depth_m;
        self.ranges_m = r.sonars.iter().map(|s| s.range_m).collect();
        if let Some(f) = r.floor_depth_m {
            self.floor.push(t_s, f);
        }
        self.depth.push(t_s, r.depth_m);
    }

    /// Forgets the contour (the panel was closed).
    pub fn clear(&mut self) {
        self.floor.clear();
        self.depth.clear();
    }

    /// Draws the panel; switching a sonar on or off comes back as an action.
    pub fn ui(&mut self, ui: &mut Ui, sensors: &Sensors) -> Vec<Action> {
        let mut out = Vec::new();
        ui.horizontal(|ui| {
            for (index, s) in sensors.spec.sonar.iter().enumerate() {
                let mut on = s.enabled;
                let hover = format!(
                    "Sonar {} on or off: it looks {}° from the nose (positive to starboard), {}° up, out to {} m, {} pings a second; off, it reads no range and the avoider does not hear it.",
                    s.name, s.bearing_deg, s.elevation_deg, s.max_range_m, s.rate_hz
                );
                if ui
                    .checkbox(&mut on, s.name.as_str())
                    .on_hover_text(hover)
                    .changed()
                {
                    out.push(Action::Sonar { index, on });
                }
            }
        });
        ui.horizontal(|ui| {
            for (s, r) in sensors.spec.sonar.iter().zip(&self.ranges_m) {
                let text = r.map_or("—".to_string(), |r| format!("{r:.2} m"));
                ui.label(format!("{}: {text}", s.name));
            }
        });
        ui.horizontal(|ui| {
            use crate::instruments::{depth_bar, heading_dial, speed_dial};
            speed_dial(ui, self.speed_mps, self.full_scale_mps, SPEED_HELP);
            heading_dial(ui, self.heading_deg, HEADING_HELP);
            depth_bar(ui, self.floor_m, self.bar_scale_m, true, FLOOR_HELP);
            depth_bar(ui, Some(self.depth_m), self.bar_scale_m, false, DEPTH_HELP);
        });
        self.contour(
            ui,
            Vec2::new(ui.available_width().clamp(160.0, 320.0), 70.0),
        );
        out
    }

    /// The bottom contour: depth down the chart, the floor blue and the vehicle red, on one
    /// scale from the surface to the deepest floor seen.
    fn contour(&self, ui: &mut Ui, size: Vec2) {
        let (response, painter) = ui.allocate_painter(size, Sense::hover());
        let rect = response.rect;
        response.on_hover_text(CONTOUR_HELP);
        painter.rect_filled(rect, 2.0, Color32::from_gray(245));
        let deepest = self.floor.scale(0.0).max(self.depth.scale(0.0)).max(0.5) * 1.1;
        let Some(now) = self.depth.samples().last().map(|s| s.0) else {
            return;
        };
        let span = self.depth.span_s;
        let line = |s: &Strip, colour: Color32| {
            let pts: Vec<_> = s
                .samples()
                .map(|(t, d)| at(rect, now, span, deepest, t, d))
                .collect();
            if pts.len() >= 2 {
                painter.add(Shape::line(pts, Stroke::new(1.5, colour)));
            }
        };
        line(&self.floor, Color32::from_rgb(30, 80, 230));
        line(&self.depth, Color32::from_rgb(220, 30, 30));
    }
}

const SPEED_HELP: &str = "Speed over ground (m/s), the value above the dial; 0 to full scale \
    clockwise from the lower left.";
const HEADING_HELP: &str =
    "Heading (deg, 0 to 360, north up, clockwise), the value above the dial.";
const FLOOR_HELP: &str = "Depth of the floor under the vehicle (m) as the altimeter sees it: the \
    ground rises from the bar's bottom as a solid fill to the floor; the bar bottoms out at its \
    scale (8 ft in the pool, as the manual's).";
const DEPTH_HELP: &str =
    "Depth of the vehicle (m), as its depth sensor reads it, filled down from \
    the surface on the floor bar's scale.";
const CONTOUR_HELP: &str = "The bottom contour: the floor (blue) and the vehicle's depth (red) \
    over the last minute, the surface at the top; drawn while this panel is open.";

/// Where depth `d` at `t` goes: the surface at the top, `deepest` at the bottom.
fn at(rect: Rect, now: f64, span_s: f64, deepest: f64, t: f64, d: f64) -> egui::Pos2 {
    let x = rect.right() - ((now - t) / span_s) as f32 * rect.width();
    let y = rect.top() + (d / deepest) as f32 * rect.height();
    pos2(x, y)
}
