//! What the App tests share: a harness round the whole App, and the edit the tuning tests make.
#![allow(clippy::unwrap_used, dead_code)]

use dynasim_ui::App;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

// Skips that show and are counted, shared with the root package's tests.
#[path = "../../../../tests/common/skip.rs"]
mod skip;
#[allow(unused_imports)]
pub use skip::{on_ci, skip};

/// Why egui_kittest cannot render here, if it cannot: its wgpu renderer started once, as its
/// snapshots start it (its own choice of adapter). `Harness::render` panics rather than
/// returning an error when there is no adapter, hence the probe.
pub fn no_adapter() -> Option<String> {
    static WHY: std::sync::OnceLock<Option<String>> = std::sync::OnceLock::new();
    WHY.get_or_init(|| {
        std::panic::catch_unwind(|| drop(egui_kittest::wgpu::WgpuTestRenderer::new()))
            .err()
            .map(|p| {
                p.downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| (*s).to_string()))
                    .unwrap_or_else(|| "wgpu did not start".into())
            })
    })
    .clone()
}

/// Skips (a skip that shows and is counted, [`skip`]) and returns `true` when egui_kittest
/// cannot render here.
pub fn skip_without_adapter() -> bool {
    match no_adapter() {
        Some(why) => {
            skip(&format!("no wgpu adapter: {why}"));
            true
        }
        None => false,
    }
}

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
    // Measured, put in its place by the layout, then drawn there.
    for _ in 0..4 {
        h.run();
    }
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
