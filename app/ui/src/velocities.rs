//! DYNASIM's Velocities panel (Magrino 1991, App. C §A): six strip charts, surge, sway, heave,
//! roll, pitch, yaw, each the history of that acceleration (black) over a red zero line, the
//! acceleration above it and the velocity below.

use crate::chart::Strip;
use egui::{Color32, Ui, Vec2};

/// The six degrees of freedom, their units at the display edge and the factor from SI.
const DOFS: [(&str, &str, f64); 6] = [
    ("Surge", "m/s", 1.0),
    ("Sway", "m/s", 1.0),
    ("Heave", "m/s", 1.0),
    ("Roll", "deg/s", 57.295_779_513_082_32),
    ("Pitch", "deg/s", 57.295_779_513_082_32),
    ("Yaw", "deg/s", 57.295_779_513_082_32),
];

/// The panel's charts and latest values.
#[derive(Debug, Clone)]
pub struct VelocitiesPanel {
    /// Acceleration histories (display units: m/s², deg/s²).
    pub charts: [Strip; 6],
    /// Latest body velocities (display units).
    pub velocity: [f64; 6],
    /// Latest accelerations (display units).
    pub acceleration: [f64; 6],
    /// A measured run's accelerations over the same span (display units), drawn in magenta
    /// under the run's: `None` without a log in the session.
    pub reference: Option<[Strip; 6]>,
}

/// The colour of a measured run's traces (the 3-D view's track colour).
pub const REFERENCE_INK: Color32 = Color32::from_rgb(235, 60, 200);

impl VelocitiesPanel {
    /// Charts of the last `span_s` seconds.
    pub fn new(span_s: f64) -> VelocitiesPanel {
        VelocitiesPanel {
            charts: std::array::from_fn(|_| Strip::new(span_s)),
            velocity: [0.0; 6],
            acceleration: [0.0; 6],
            reference: None,
        }
    }

    /// Takes a measured run's accelerations (SI) at `t_s`, where it has them.
    pub fn observe_reference(&mut self, t_s: f64, acc: &[Option<f64>; 6]) {
        let span = self.charts[0].span_s;
        let strips = self
            .reference
            .get_or_insert_with(|| std::array::from_fn(|_| Strip::new(span)));
        for (k, &(_, _, to_display)) in DOFS.iter().enumerate() {
            // Beyond the log's end the trace stops (NaN is not drawn).
            strips[k].push(t_s, acc[k].map_or(f64::NAN, |a| a * to_display));
        }
    }

    /// Takes the body velocities `nu` and accelerations `acc` (SI) at `t_s`.
    pub fn observe(&mut self, t_s: f64, nu: &[f64; 6], acc: &[f64; 6]) {
        for (k, &(_, _, to_display)) in DOFS.iter().enumerate() {
            self.velocity[k] = nu[k] * to_display;
            self.acceleration[k] = acc[k] * to_display;
            self.charts[k].push(t_s, self.acceleration[k]);
        }
    }

    /// The readouts as the panel prints them: `(name, acceleration, velocity)`.
    pub fn readouts(&self) -> [(String, String, String); 6] {
        std::array::from_fn(|k| {
            let (name, unit, _) = DOFS[k];
            (
                name.to_string(),
                format!("{:+.3} {unit}²", self.acceleration[k]),
                format!("{:+.3} {unit}", self.velocity[k]),
            )
        })
    }

    /// Draws the six charts, one above the other.
    pub fn ui(&self, ui: &mut Ui) {
        let width = ui.available_width().clamp(160.0, 320.0);
        for (k, (name, acc, vel)) in self.readouts().into_iter().enumerate() {
            ui.horizontal(|ui| {
                ui.strong(name);
                ui.label(format!("accel. {acc}"));
            });
            let under = self.reference.as_ref().map(|r| (&r[k], REFERENCE_INK));
            self.charts[k].show_over(ui, Vec2::new(width, 36.0), Color32::BLACK, under);
            ui.label(format!("vel. {vel}"));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_read_in_degrees_and_charts_hold_accelerations() {
        let mut p = VelocitiesPanel::new(30.0);
        p.observe(
            1.0,
            &[1.5, 0.0, 0.1, 0.0, 0.0, 0.1],
            &[0.2, 0.0, 0.0, 0.0, 0.0, -0.01],
        );
        let r = p.readouts();
        assert_eq!(r[0].2, "+1.500 m/s");
        assert_eq!(r[5].2, "+5.730 deg/s");
        assert_eq!(r[5].1, "-0.573 deg/s²");
        assert_eq!(p.charts[0].latest(), Some(0.2));
    }
}
