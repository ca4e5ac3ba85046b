//! The Mission Planner driven with the mouse through egui_kittest: a click lands a waypoint at
//! the world point under it, a drag moves it, a right click deletes it; Execute Mission flies
//! the plan from where the vehicle is; Save writes a scenario that runs headless.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::mission::{LawName, MissionKind};
use dynasim_sim::Scenario;
use dynasim_ui::planner::TopView;
use dynasim_ui::{App, Start};
use dynasim_world::{prepare, WorldRun};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use std::path::Path;

fn app() -> App {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/session.toml");
    App::new(Start::prepare(Scenario::load(&path).unwrap()).unwrap())
}

fn harness() -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::Vec2::new(1400.0, 900.0))
        .build_ui_state(|ui, app: &mut App| app.ui(ui), app());
    h.run();
    h.get_by_role_and_label(Role::CheckBox, "Mission Planner")
        .click();
    // The window is measured, then put in its place (the layout), then drawn there.
    for _ in 0..4 {
        h.run();
    }
    h
}

fn view(h: &Harness<'_, App>) -> TopView {
    h.state()
        .console
        .planner
        .view
        .expect("the top view is drawn")
}

fn press(h: &Harness<'_, App>, p: egui::Pos2, button: egui::PointerButton, pressed: bool) {
    h.event(egui::Event::PointerButton {
        pos: p,
        button,
        pressed,
        modifiers: egui::Modifiers::NONE,
    });
}

fn click(h: &mut Harness<'_, App>, p: egui::Pos2, button: egui::PointerButton) {
    h.hover_at(p);
    h.run();
    press(h, p, button, true);
    h.run();
    press(h, p, button, false);
    h.run();
}

/// Clicks the top view where the world point (north, east) is.
fn click_world(h: &mut Harness<'_, App>, north_m: f64, east_m: f64) {
    let p = view(h).to_screen(north_m, east_m);
    click(h, p, egui::PointerButton::Primary);
}

#[test]
fn a_click_lands_a_waypoint_where_the_view_shows_that_point() {
    let mut h = harness();
    let v = view(&h);
    // The pool's middle, by the view's own projection, and an arbitrary pixel.
    click_world(&mut h, 9.2, 17.92);
    let p = v.rect.left_top() + egui::vec2(61.0, 97.0);
    click(&mut h, p, egui::PointerButton::Primary);
    let w = &h.state().console.planner.waypoints;
    assert_eq!(w.len(), 2);
    assert!(
        (w[0].x_m - 9.2).abs() < 0.1 && (w[0].y_m - 17.92).abs() < 0.1,
        "{:?}",
        w[0]
    );
    let (n, e) = v.to_world(p);
    assert!((w[1].x_m - n).abs() < 1e-9 && (w[1].y_m - e).abs() < 1e-9);
    // North is up and east is right: the pixel left of and above the middle is west and north.
    assert!(w[1].y_m < 17.92 && w[1].x_m > 9.2);
    let depth = h.state().world.run.sim.state.position_ned_m.z;
    assert!((w[0].z_m - depth).abs() < 1e-9, "at the vehicle's depth");
}

#[test]
fn a_drag_moves_a_waypoint_and_a_right_click_deletes_it() {
    let mut h = harness();
    click_world(&mut h, 5.0, 10.0);
    click_world(&mut h, 12.0, 25.0);
    let v = view(&h);
    let from = v.to_screen(5.0, 10.0);
    let to = v.to_screen(8.0, 14.0);
    h.hover_at(from);
    h.run();
    press(&h, from, egui::PointerButton::Primary, true);
    h.run();
    for k in 1..=5 {
        h.hover_at(from + (to - from) * (k as f32 / 5.0));
        h.run();
    }
    press(&h, to, egui::PointerButton::Primary, false);
    h.run();
    let w = h.state().console.planner.waypoints.clone();
    assert_eq!(w.len(), 2, "moved, not added");
    assert!(
        (w[0].x_m - 8.0).abs() < 0.1 && (w[0].y_m - 14.0).abs() < 0.1,
        "{:?}",
        w[0]
    );
    click(
        &mut h,
        v.to_screen(12.0, 25.0),
        egui::PointerButton::Secondary,
    );
    let w = &h.state().console.planner.waypoints;
    assert_eq!(w.len(), 1);
    assert!((w[0].x_m - 8.0).abs() < 0.1);
}

#[test]
fn execute_mission_flies_the_plan_from_where_the_vehicle_is() {
    let mut h = harness();
    let start = h.state().world.run.sim.state.position_ned_m;
    click_world(&mut h, start.x, start.y + 8.0);
    click_world(&mut h, start.x - 4.0, start.y + 14.0);
    h.get_by_label("Execute Mission").click();
    h.run();
    let m = h
        .state()
        .world
        .run
        .mission
        .as_ref()
        .expect("flying the plan");
    assert_eq!(
        m.mission.follower.segments.len(),
        2,
        "two legs, the first from the vehicle"
    );
    for _ in 0..300 {
        h.state_mut().advance(0.1);
    }
    let p = h.state().world.run.sim.state.position_ned_m;
    let first = glam::DVec3::new(start.x, start.y + 8.0, start.z);
    assert!(
        p.distance(first) < start.distance(first) - 2.0,
        "on its way to the first waypoint: {p:?}"
    );
}

#[test]
fn a_saved_plan_runs_headless() {
    let mut h = harness();
    let start = h.state().world.run.sim.state.position_ned_m;
    click_world(&mut h, start.x + 3.0, start.y + 6.0);
    click_world(&mut h, start.x, start.y + 12.0);
    h.state_mut().console.planner.law = LawName::SpatialTracking;
    let file = std::env::temp_dir().join(format!("dynasim-plan-{}.toml", std::process::id()));
    h.state_mut().console.planner.save_path = file.to_string_lossy().into_owned();
    h.run();
    h.get_by_label("Save").click();
    h.run();
    let mut s = Scenario::load(&file).unwrap();
    let _ = std::fs::remove_file(&file);
    let m = s.spec.mission.clone().unwrap();
    assert_eq!(m.kind, MissionKind::Waypoints);
    assert_eq!(m.law, LawName::SpatialTracking);
    assert_eq!(m.waypoints.len(), 2);
    assert_eq!(
        s.initial_state.position_ned_m, start,
        "from where the vehicle was"
    );
    let terrain = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, terrain);
    for _ in 0..2000 {
        w.step().unwrap();
    }
    let f = &w.run.mission.as_ref().unwrap().mission.follower;
    assert!(f.active() >= 1 || f.done(), "the first leg was flown");
}
