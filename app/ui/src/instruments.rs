//! The Sonar panel's instruments as the manual draws them (Magrino 1991, App. C §H): a speed
//! dial and a heading dial, each with its precise value above it, and the Floor and Depth bar
//! graphs with their values above them. Drawn with egui's painter; the geometry (where a
//! needle points, how far a bar fills) is in functions of its own so that what moves a needle
//! is tested apart from the pixels.

use egui::{pos2, vec2, Align2, Color32, FontId, Pos2, Rect, Response, Sense, Stroke, Ui, Vec2};
use std::f32::consts::PI;

/// The speed dial's sweep: from 225° (lower left, zero) clockwise through the top to −45°
/// (lower right, full scale), as a car's speedometer.
const SWEEP_RAD: f32 = 1.5 * PI;

/// Where the speed needle points for `speed_mps` on a dial of `full_scale_mps`: radians
/// clockwise from straight up (−135° at zero, +135° at full scale, pinned at the ends).
pub fn speed_needle_rad(speed_mps: f64, full_scale_mps: f64) -> f32 {
    let f = (speed_mps / full_scale_mps.max(1e-9)).clamp(0.0, 1.0) as f32;
    -SWEEP_RAD / 2.0 + f * SWEEP_RAD
}

/// Where the heading needle points: radians clockwise from north (up), 0 to 2π.
pub fn heading_needle_rad(heading_deg: f64) -> f32 {
    (heading_deg.rem_euclid(360.0) as f32).to_radians()
}

/// A bar graph's fill: the fraction of the bar from its top (the surface) down to `depth_m`
/// on a bar `scale_m` deep (0 to 1, pinned at the bottom).
pub fn bar_fraction(depth_m: f64, scale_m: f64) -> f32 {
    (depth_m / scale_m.max(1e-9)).clamp(0.0, 1.0) as f32
}

/// The point at angle `rad` clockwise from up, `r` from `c`.
fn polar(c: Pos2, r: f32, rad: f32) -> Pos2 {
    c + vec2(rad.sin(), -rad.cos()) * r
}

const DIAL: f32 = 64.0;
const FACE: Color32 = Color32::from_gray(245);
const INK: Color32 = Color32::from_gray(20);
/// The Depth bar's fill.
pub const DEPTH_FILL: Color32 = Color32::from_rgb(220, 60, 40);
/// The Floor bar's ground (the manual's solid fill).
pub const GROUND_FILL: Color32 = Color32::from_rgb(110, 80, 50);
/// The bars' height (points).
pub const BAR_H: f32 = DIAL - 4.0;

/// The needles' colour.
pub const NEEDLE: Color32 = Color32::from_rgb(210, 30, 30);

/// The value above an instrument and the space for it; the instrument's rectangle.
fn with_value(ui: &mut Ui, value: &str, size: Vec2, help: &str) -> (Response, Rect) {
    let (response, painter) = ui.allocate_painter(size + vec2(0.0, 18.0), Sense::hover());
    let r = response.rect;
    painter.text(
        pos2(r.center().x, r.top()),
        Align2::CENTER_TOP,
        value,
        FontId::proportional(13.0),
        ui.visuals().text_color(),
    );
    let body = Rect::from_min_size(pos2(r.left(), r.top() + 18.0), size);
    (response.on_hover_text(help), body)
}

/// The speed dial: 0 to `full_scale_mps`, a tick every 0.5 m/s, the value above.
pub fn speed_dial(ui: &mut Ui, speed_mps: f64, full_scale_mps: f64, help: &str) -> Response {
    let (response, body) = with_value(ui, &format!("{speed_mps:.2} m/s"), Vec2::splat(DIAL), help);
    let p = ui.painter_at(body);
    let c = body.center();
    let r = DIAL / 2.0 - 2.0;
    p.circle(c, r, FACE, Stroke::new(1.0, INK));
    let ticks = (full_scale_mps / 0.5).round() as usize;
    for k in 0..=ticks {
        let a = speed_needle_rad(k as f64 * 0.5, full_scale_mps);
        let long = k % 2 == 0;
        p.line_segment(
            [
                polar(c, r, a),
                polar(c, if long { r - 7.0 } else { r - 4.0 }, a),
            ],
            Stroke::new(1.0, INK),
        );
    }
    let a = speed_needle_rad(speed_mps, full_scale_mps);
    p.line_segment([c, polar(c, r - 5.0, a)], Stroke::new(2.0, NEEDLE));
    p.circle_filled(c, 2.5, INK);
    response
}

/// The heading dial: a compass card with north up, the needle on the heading, the value above.
pub fn heading_dial(ui: &mut Ui, heading_deg: f64, help: &str) -> Response {
    let shown = heading_deg.rem_euclid(360.0);
    let (response, body) = with_value(ui, &format!("{shown:.1}°"), Vec2::splat(DIAL), help);
    let p = ui.painter_at(body);
    let c = body.center();
    let r = DIAL / 2.0 - 2.0;
    p.circle(c, r, FACE, Stroke::new(1.0, INK));
    for k in 0..12 {
        let a = (k as f32 * 30.0).to_radians();
        let len = if k % 3 == 0 { 6.0 } else { 3.0 };
        p.line_segment(
            [polar(c, r, a), polar(c, r - len, a)],
            Stroke::new(1.0, INK),
        );
    }
    for (k, name) in ["N", "E", "S", "W"].into_iter().enumerate() {
        let a = (k as f32 * 90.0).to_radians();
        p.text(
            polar(c, r - 12.0, a),
            Align2::CENTER_CENTER,
            name,
            FontId::proportional(9.0),
            INK,
        );
    }
    let a = heading_needle_rad(heading_deg);
    p.line_segment(
        [polar(c, -(r - 14.0), a), polar(c, r - 5.0, a)],
        Stroke::new(2.0, NEEDLE),
    );
    p.circle_filled(c, 2.5, INK);
    response
}

/// A bar graph from the surface (top) to `scale_m` (bottom). `floor`: the floor's bar, the
/// ground from the bar's bottom up to the floor drawn as a solid fill (the manual's "solid
/// fill"), the water above it; otherwise the vehicle's depth, filled from the surface down.
pub fn depth_bar(
    ui: &mut Ui,
    depth_m: Option<f64>,
    scale_m: f64,
    floor: bool,
    help: &str,
) -> Response {
    let value = depth_m.map_or("—".to_string(), |d| format!("{d:.2} m"));
    let (response, body) = with_value(ui, &value, vec2(46.0, DIAL), help);
    let p = ui.painter_at(body);
    let bar = Rect::from_center_size(body.center(), vec2(18.0, BAR_H));
    p.rect_filled(bar, 0.0, FACE);
    if let Some(d) = depth_m {
        let y = bar.top() + bar_fraction(d, scale_m) * bar.height();
        if floor {
            let water = Rect::from_min_max(bar.min, pos2(bar.right(), y));
            p.rect_filled(water, 0.0, Color32::from_rgb(120, 190, 230));
            let ground = Rect::from_min_max(pos2(bar.left(), y), bar.max);
            p.rect_filled(ground, 0.0, GROUND_FILL);
        } else {
            let fill = Rect::from_min_max(bar.min, pos2(bar.right(), y));
            p.rect_filled(fill, 0.0, DEPTH_FILL);
        }
    }
    p.rect_stroke(bar, 0.0, Stroke::new(1.0, INK), egui::StrokeKind::Outside);
    // The scale at the bottom.
    p.text(
        pos2(bar.right() + 3.0, bar.bottom()),
        Align2::LEFT_BOTTOM,
        format!("{scale_m:.1}"),
        FontId::proportional(9.0),
        ui.visuals().weak_text_color(),
    );
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_moves_the_needle_and_the_bar() {
        assert_eq!(speed_needle_rad(0.0, 3.0), -0.75 * PI);
        assert_eq!(speed_needle_rad(3.0, 3.0), 0.75 * PI);
        assert!(
            (speed_needle_rad(1.5, 3.0)).abs() < 1e-6,
            "half scale: straight up"
        );
        assert!(speed_needle_rad(1.0, 3.0) < speed_needle_rad(1.1, 3.0));
        assert_eq!(
            speed_needle_rad(9.0, 3.0),
            speed_needle_rad(3.0, 3.0),
            "pinned"
        );
        assert_eq!(heading_needle_rad(90.0), PI / 2.0);
        assert!((heading_needle_rad(-90.0) - 1.5 * PI).abs() < 1e-6);
        assert_eq!(bar_fraction(1.22, 2.44), 0.5);
        assert_eq!(bar_fraction(5.0, 2.44), 1.0, "bottoms out");
        assert_eq!(bar_fraction(-0.1, 2.44), 0.0);
    }
}
