//! What the App tests share: a harness round the whole App, and the edit the tuning tests make.
#![allow(clippy::unwrap_used, dead_code)]

use dynasim_ui::App;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

/// The App in a harness of `width` × `height` points, run once.
pub fn harness(app: App, width: f32, height: f32) -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::Vec2::new(width, height))
        .build_ui_state(|ui, app: &mut App| app.ui(ui), app);
    h.run();
    h
}

/// The key of the yaw damping coefficient the tuning tests edit.
pub const N_UR: &str = "hydro.N.\"u*r\"";

/// Opens the Coefficients panel at Yaw and drags the `u*r` slider to twice its base value, as
/// the operator would; returns the base value.
pub fn double_yaw_damping(h: &mut Harness<'_, App>) -> f64 {
    h.get_by_role_and_label(Role::CheckBox, "Coefficients")
        .click();
    h.run();
    h.get_by_label("Yaw").click();
    h.run();
    let base = h
        .state()
        .tuned
        .as_ref()
        .unwrap()
        .tuning
        .get(N_UR)
        .unwrap()
        .base;
    h.get_by_role_and_label(Role::Slider, "u*r")
        .set_value_accesskit(2.0 * base);
    h.run();
    base
}
