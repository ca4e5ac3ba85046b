//! DYNASIM's five view dials above the main menu (Magrino 1991, App. C §O–R): Inclination, Azimuth,
//! Near and Far Distance, Twist, with Cockpit View and AUV Center. Distances in metres here
//! (the manual's 7–400 ft and 0–2000 ft); Reset leaves the dials alone, as in DYNASIM.

use crate::help;
use dynasim_scene::{CameraMode, ExternalView};
use egui::{Slider, Ui};

/// Feet to metres.
const FT: f64 = 0.3048;
/// The near dial's range (ft).
const NEAR_FT: (f64, f64) = (7.0, 400.0);
/// The far dial's top (ft).
const FAR_FT: f64 = 2000.0;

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
        let mut d = ViewDials {
            inclination_deg: 17.2,
            azimuth_deg: -51.6,
            near_m: 0.0,
            far_m: 0.0,
            twist_deg: 0.0,
            cockpit: false,
            auv_center: false,
        };
        d.set_distance(distance_m);
        d
    }

    /// The distance from the camera to what it looks at (m): the two dials together.
    pub fn distance_m(&self) -> f64 {
        self.near_m + self.far_m
    }

    /// Turns the two distance dials to `distance_m` together: the near dial takes what it can
    /// (7–400 ft), the far dial the rest (up to 2000 ft).
    pub fn set_distance(&mut self, distance_m: f64) {
        self.near_m = distance_m.clamp(NEAR_FT.0 * FT, NEAR_FT.1 * FT);
        self.far_m = (distance_m - self.near_m).clamp(0.0, FAR_FT * FT);
    }

    /// The external view these dials set.
    pub fn external(&self) -> ExternalView {
        ExternalView {
            inclination_deg: self.inclination_deg,
            azimuth_deg: self.azimuth_deg,
            near_m: self.near_m,
            far_m: self.far_m,
            twist_deg: self.twist_deg,
            aim_body_x_m: 0.0,
        }
    }

    /// The camera the dials and the two boxes choose.
    pub fn mode(&self) -> CameraMode {
        match (self.cockpit, self.auv_center) {
            (true, _) => CameraMode::Cockpit,
            (false, true) => CameraMode::Follow(self.external()),
            (false, false) => CameraMode::External(self.external()),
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
                .on_hover_text(help::dial(text))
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
            NEAR_FT.0 * FT..=NEAR_FT.1 * FT,
            "Near Distance",
            " m",
        );
        dial(ui, &mut self.far_m, 0.0..=FAR_FT * FT, "Far Distance", " m");
        dial(ui, &mut self.twist_deg, -180.0..=180.0, "Twist", "°");
        ui.horizontal(|ui| {
            changed |= ui
                .checkbox(&mut self.cockpit, "Cockpit View")
                .on_hover_text(help::dial("Cockpit View"))
                .changed();
            changed |= ui
                .checkbox(&mut self.auv_center, "AUV Center")
                .on_hover_text(help::dial("AUV Center"))
                .changed();
        });
        changed
    }
}
