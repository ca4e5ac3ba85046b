//! Snapshots of the Coefficients, Recorder and Mission Planner panels (the main menu beside
//! them), against `tests/snapshots/*.png` (rendered with wgpu; no pixel may be off). On a
//! machine without an adapter each is a skip that shows and is counted (`.ci/run` fails on
//! it), and on CI a failure. `UPDATE_SNAPSHOTS=1` rewrites them; look at every one.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use dynasim_sim::Scenario;
use dynasim_ui::{App, Start};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use std::path::Path;

fn harness(app: App) -> Harness<'static, App> {
    common::harness(app, 1400.0, 1000.0)
}

fn pool() -> App {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/session.toml");
    App::new(Start::prepare(Scenario::load(&path).unwrap()).unwrap())
}

/// Renders and compares, or says why not.
fn snapshot(h: &mut Harness<'_, App>, name: &str) {
    if common::skip_without_adapter() {
        return;
    }
    h.remove_cursor();
    h.run();
    h.snapshot(name);
}

#[test]
fn coefficients_panel_snapshot() {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 600.0\n[initial]\nz_m = 5.0\n";
    let app = App::new(
        Start::prepare(Scenario::from_toml(Path::new("open.toml"), text).unwrap()).unwrap(),
    );
    let mut h = harness(app);
    common::double_yaw_damping(&mut h);
    let t = h.state_mut().tuned.as_mut().unwrap();
    t.base.wait();
    t.edited.wait();
    h.run();
    snapshot(&mut h, "coefficients");
}

#[test]
fn recorder_panel_snapshot() {
    let mut h = harness(pool());
    h.get_by_role_and_label(Role::CheckBox, "Recorder").click();
    for _ in 0..4 {
        h.run();
    }
    snapshot(&mut h, "recorder");
}

#[test]
fn mission_planner_snapshot() {
    let mut h = harness(pool());
    h.get_by_role_and_label(Role::CheckBox, "Mission Planner")
        .click();
    // Measured, put in its place by the layout, then drawn there.
    for _ in 0..4 {
        h.run();
    }
    let v = h.state().console.planner.view.unwrap();
    for (n, e) in [(4.0, 8.0), (14.0, 12.0), (14.0, 28.0), (4.0, 30.0)] {
        let p = v.to_screen(n, e);
        h.hover_at(p);
        h.run();
        for pressed in [true, false] {
            h.event(egui::Event::PointerButton {
                pos: p,
                button: egui::PointerButton::Primary,
                pressed,
                modifiers: egui::Modifiers::NONE,
            });
            h.run();
        }
    }
    assert_eq!(h.state().console.planner.waypoints.len(), 4);
    snapshot(&mut h, "mission-planner");
}
