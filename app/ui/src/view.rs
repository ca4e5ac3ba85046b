//! DYNASIM's five view dials above the main menu (seed 000 App. C §O–R): Inclination, Azimuth,
//! Near and Far Distance, Twist, with Cockpit View and AUV Center. Distances in metres here
//! (the manual's 7–400 ft and 0–2000 ft); Reset leaves the dials alone, as in DYNASIM.

use egui::{Slider, Ui};

/// Feet to metres.
const FT: f64 = 0.3048;

/// The dials and the two view boxes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewDials {
    /// Inclination (deg, ±180; 17.2 at start-up).
    pub inclination_deg: f64,
    /// Azimuth (deg, ±180; −51.6 at start-up).
    pub azimuth_deg: f64,
    /// Near Distance, the fine dial (m; 7–400 ft).
    pub near_m: f64,
    /// Far Distance, the coarse dial (m; 0–2000 ft).
    pub far_m: f64,
    /// Twist (deg, ±180).
    pub twist_deg: f64,
    /// Cockpit View: from the vehicle's nose.
    pub cockpit: bool,
    /// AUV Center: the camera keeps the vehicle in the middle.
    pub auv_center: bool,
}

impl ViewDials {
    /// DYNASIM's start-up dials, the distance dials set to `distance_m` between them.
    pub fn dynasim(distance_m: f64) -> ViewDials {
        let near = distance_m.clamp(7.0 * FT, 400.0 * FT);
        ViewDials {
            inclination_deg: 17.2,
            azimuth_deg: -51.6,
            near_m: near,
            far_m: (distance_m - near).clamp(0.0, 2000.0 * FT),
            twist_deg: 0.0,
            cockpit: false,
            auv_center: false,
        }
    }

    /// Draws the dials; true if any moved.
    pub fn ui(&mut self, ui: &mut Ui) -> bool {
        let mut changed = false;
        let external = !self.cockpit;
        let mut dial = |ui: &mut Ui,
                        v: &mut f64,
                        range: std::ops::RangeInclusive<f64>,
                        text: &str,
                        unit: &str| {
            changed |= ui
                .add_enabled(
                    external,
                    Slider::new(v, range)
                        .fixed_decimals(1)
                        .suffix(unit)
                        .text(text),
                )
                .changed();
        };
        dial(
            ui,
            &mut self.inclination_deg,
            -180.0..=180.0,
            "Inclination",
            "°",
        );
        dial(ui, &mut self.azimuth_deg, -180.0..=180.0, "Azimuth", "°");
        dial(
            ui,
            &mut self.near_m,
            7.0 * FT..=400.0 * FT,
            "Near Distance",
            " m",
        );
        dial(ui, &mut self.far_m, 0.0..=2000.0 * FT, "Far Distance", " m");
        dial(ui, &mut self.twist_deg, -180.0..=180.0, "Twist", "°");
        changed |= ui.checkbox(&mut self.cockpit, "Cockpit View").changed();
        changed |= ui.checkbox(&mut self.auv_center, "AUV Center").changed();
        changed
    }
}
