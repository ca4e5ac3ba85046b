//! The live session ([`App`]) driven as the window drives it, through egui_kittest: terrain
//! switch, Reset, Exit, the dials and the mouse moving the camera, Cockpit View and AUV
//! Center, a bar deflecting a fin, the time warp, pause and single step, scripts, and the
//! determinism of a scripted session whatever the frame rate.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_scene::Camera;
use dynasim_sim::Scenario;
use dynasim_ui::{App, Script, Start};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use glam::DVec3;
use std::path::Path;

/// The embedded window session: the NPS AUV III at rest at the pool's default start.
fn session() -> Start {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/session.toml");
    Start::prepare(Scenario::load(&path).unwrap()).unwrap()
}

fn harness(app: App) -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::Vec2::new(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut App| app.ui(ui), app);
    h.run();
    h
}

fn camera(h: &Harness<'_, App>) -> Camera {
    h.state().view().1
}

/// A point of the 3-D view that no panel covers.
const OPEN_VIEW: egui::Pos2 = egui::pos2(300.0, 300.0);

fn position(h: &Harness<'_, App>) -> DVec3 {
    h.state().world.run.sim.state.position_ned_m
}

#[test]
fn a_terrain_button_rebuilds_the_world_at_its_default_start() {
    let mut h = harness(App::new(session()));
    let pool_start = position(&h);
    h.state_mut().advance(0.5);
    h.get_by_label("Harbor").click();
    h.run();
    let app = h.state();
    assert_eq!(app.console.terrain, "harbor");
    assert_eq!(
        app.scenery_generation, 1,
        "the window re-uploads the scenery"
    );
    assert_eq!(app.time_s(), 0.0);
    let t = app.world.terrain.as_ref().expect("a terrain");
    let start = t.default_start().position_ned_m;
    assert_eq!(position(&h), start, "at the harbor's default start");
    assert!(start.distance(pool_start) > 10.0, "not the pool's start");
    // The harbor is far bigger than the pool: the camera stands back further.
    assert!(h.state().console.view.distance_m() > 100.0);
}

#[test]
fn reset_puts_the_vehicle_and_bars_back_and_keeps_the_dials() {
    let mut h = harness(App::new(session()));
    let start = position(&h);
    h.get_by_role_and_label(Role::CheckBox, "Control Panel")
        .click();
    h.run();
    h.get_by_role_and_label(Role::Slider, "L. M. RPM")
        .set_value_accesskit(800.0);
    h.run();
    h.get_by_role_and_label(Role::Slider, "Azimuth")
        .set_value_accesskit(30.0);
    h.run();
    for _ in 0..50 {
        h.state_mut().advance(0.1);
    }
    assert!(position(&h).distance(start) > 0.1, "the screws drove it");
    h.get_by_label("Reset").click();
    h.run();
    let app = h.state();
    assert_eq!(app.time_s(), 0.0);
    assert_eq!(position(&h), start);
    assert_eq!(app.console.control.rpm[0].value, 0.0, "the bars are back");
    assert!(app
        .world
        .run
        .sim
        .actuators
        .actuators
        .iter()
        .all(|a| a.command == 0.0));
    assert_eq!(app.console.view.azimuth_deg, 30.0, "the dials stay");
    assert!(app.console.open.control, "the open panels stay");
}

#[test]
fn exit_ends_the_session() {
    let mut h = harness(App::new(session()));
    assert!(!h.state().exit);
    h.get_by_label("Exit").click();
    h.run();
    assert!(h.state().exit);
}

#[test]
fn the_dials_and_the_mouse_turn_and_zoom_the_camera() {
    let mut h = harness(App::new(session()));
    let before = camera(&h);
    h.get_by_role_and_label(Role::Slider, "Azimuth")
        .set_value_accesskit(40.0);
    h.run();
    let turned = camera(&h);
    let bearing = turned.forward.y.atan2(turned.forward.x).to_degrees();
    assert!(
        (bearing - 40.0).abs() < 1e-6,
        "looks towards 40°: {bearing}"
    );
    assert!(before.forward.distance(turned.forward) > 0.1);

    // A drag across the open view orbits: the azimuth dial follows the mouse.
    h.drag_at(OPEN_VIEW);
    h.run();
    h.hover_at(OPEN_VIEW + egui::vec2(100.0, 0.0));
    h.run();
    h.drop_at(OPEN_VIEW + egui::vec2(100.0, 0.0));
    h.run();
    let az = h.state().console.view.azimuth_deg;
    assert!(
        (az - 70.0).abs() < 1.0,
        "100 points of drag at 0.3°/point: {az}"
    );
    assert_ne!(camera(&h).forward, turned.forward);

    // The wheel zooms: both distance dials move.
    let d0 = h.state().console.view.distance_m();
    h.hover_at(OPEN_VIEW);
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 100.0),
        modifiers: egui::Modifiers::NONE,
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
    });
    h.run();
    let d1 = h.state().console.view.distance_m();
    assert!(d1 < 0.9 * d0, "wheel up zooms in: {d0} → {d1}");
    let eye_to_target = |c: &Camera| {
        let centre = h.state().scenery.terrain.centre;
        c.eye.distance(centre)
    };
    assert!((eye_to_target(&camera(&h)) - d1).abs() < 1e-6);
}

#[test]
fn cockpit_view_and_auv_center_switch_cameras() {
    let mut h = harness(App::new(session()));
    h.state_mut().advance(0.1);
    h.get_by_label("Cockpit View").click();
    h.run();
    let c = camera(&h);
    let app = h.state();
    let s = &app.world.run.sim.state;
    let nose = s.position_ned_m
        + s.world_from_body * DVec3::new(0.5 * app.world.run.sim.model.spec.length_m, 0.0, 0.0);
    assert!(c.eye.distance(nose) < 0.05, "the eye at the nose");
    assert!(
        c.forward.dot(s.world_from_body * DVec3::X) > 0.999,
        "looking ahead"
    );
    h.get_by_label("Cockpit View").click();
    h.get_by_label("AUV Center").click();
    h.run();
    let c = camera(&h);
    let to_vehicle = (position(&h) - c.eye).normalize();
    assert!(
        c.forward.dot(to_vehicle) > 0.9999,
        "the vehicle in the middle"
    );
    assert!(!h.state().console.view.cockpit);
}

#[test]
fn a_bar_drag_deflects_the_fin() {
    let mut h = harness(App::new(session()));
    h.get_by_role_and_label(Role::CheckBox, "Control Panel")
        .click();
    h.run();
    h.get_by_role_and_label(Role::Slider, "Upper rudders")
        .set_value_accesskit(20.0);
    h.run();
    for _ in 0..20 {
        h.state_mut().advance(0.1);
    }
    let app = h.state();
    let m = &app.world.run.sim.model;
    for &i in m.group("stern_rudder").unwrap() {
        let a = &app.world.run.sim.actuators.actuators[i];
        assert!(
            (a.actual.to_degrees() - 20.0).abs() < 0.1,
            "{}",
            a.actual.to_degrees()
        );
    }
}

#[test]
fn the_warp_sets_the_simulated_time_a_frame_runs_and_pause_stops_it() {
    let mut h = harness(App::new(session()));
    assert_eq!(h.state_mut().advance(0.1), 10, "1×: 0.1 s a frame of 0.1 s");
    h.key_press(egui::Key::Plus);
    h.run();
    assert_eq!(h.state().clock.warp, 2.0);
    h.state_mut().clock.set_warp(10.0);
    assert_eq!(h.state_mut().advance(0.1), 100, "10×: 1 s a frame");
    h.key_press(egui::Key::Space);
    h.run();
    assert!(h.state().clock.paused);
    let t = h.state().time_s();
    assert_eq!(h.state_mut().advance(0.1), 0);
    assert_eq!(h.state().time_s(), t, "paused");
    h.key_press(egui::Key::Period);
    h.run();
    assert_eq!(h.state().world.run.sim.step_index(), 111, "one step");
    assert!(h.state().status_text().contains("PAUSED"));
}

#[test]
fn the_arrow_keys_nudge_the_rudders_and_planes() {
    let mut h = harness(App::new(session()));
    h.key_press(egui::Key::ArrowLeft);
    h.run();
    h.key_press(egui::Key::ArrowLeft);
    h.run();
    h.key_press(egui::Key::ArrowDown);
    h.run();
    let c = &h.state().console.control;
    assert_eq!(c.fins[1].value, 4.0, "stern rudders 4° to port");
    assert_eq!(c.fins[0].value, 4.0, "bow rudders paired");
    assert_eq!(c.fins[3].value, 2.0, "stern planes 2°, nose down");
}

const SCRIPT: &str = "\
[[action]]
at_s = 0.5
set = \"L. M. RPM\"
value = 700.0
[[action]]
at_s = 3.0
set = \"Upper rudders\"
value = 25.0
[[action]]
at_s = 6.0
check = \"Sonar\"
on = true
[[action]]
at_s = 8.0
press = \"Box\"
";

fn scripted() -> App {
    let mut app = App::new(session());
    app.script = Some(Script::from_toml(Path::new("test.toml"), SCRIPT).unwrap());
    app.exit_after_s = Some(20.0);
    app
}

#[test]
fn a_script_drives_the_session_in_simulated_time_and_ends_it() {
    let mut app = scripted();
    while !app.exit {
        app.advance(1.0 / 30.0);
    }
    assert!(
        (app.time_s() - 20.0).abs() < 1e-9,
        "ended at 20 s: {}",
        app.time_s()
    );
    assert!(app.console.open.sonar);
    assert!(app.world.run.mission.is_some(), "flying the box");
    assert!(app.script.as_ref().unwrap().done());
}

#[test]
fn a_scripted_session_is_the_same_whatever_the_frame_rate() {
    let run = |wall_dt: f64| {
        let mut app = scripted();
        app.clock.budget_s = f64::INFINITY;
        while !app.exit {
            app.advance(wall_dt);
        }
        let s = &app.world.run.sim.state;
        (
            app.world.run.sim.step_index(),
            s.position_ned_m.to_array(),
            s.nu,
        )
    };
    let a = run(1.0 / 60.0);
    let b = run(0.07);
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1, "bit for bit");
    assert_eq!(a.2, b.2);
}

#[test]
fn the_status_line_names_time_warp_terrain_vehicle_and_leg() {
    let mut app = scripted();
    while app.time_s() < 10.0 {
        app.advance(0.1);
    }
    let s = app.status_text();
    for part in ["t = 10.00 s", "1×", "Pool", "nps-auv-iii", "leg 1/"] {
        assert!(s.contains(part), "{part:?} missing from {s:?}");
    }
}

/// A model that diverges (hull drag `X u|u|` tuned positive, as a recording of a
/// Coefficients-panel edit replays it) stops the live run at its last good state: the status
/// line says why until Reset, no step runs after it, the window goes on drawing.
#[test]
fn the_step_guard_stops_the_live_run_and_the_status_line_says_why() {
    let text = "vehicle = \"nps-auv-iii\"\nterrain = \"pool\"\nduration_s = 30.0\n[initial]\nz_m = 1.0\n\
                u_mps = 1.0\n[[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.X.\"u*|u|\"' = 0.05 }\n";
    let s = Scenario::from_toml(Path::new("diverging.toml"), text).unwrap();
    let mut h = harness(App::new(Start::prepare(s).unwrap()));
    h.state_mut().clock.set_warp(10.0);
    for _ in 0..100 {
        h.state_mut().advance(0.05);
        h.run();
        if h.state().world.run.sim.fault().is_some() {
            break;
        }
    }
    let app = h.state();
    let fault = app
        .world
        .run
        .sim
        .fault()
        .expect("the guard stopped the run")
        .clone();
    assert!(fault.to_string().contains("body velocity u_mps"), "{fault}");
    let status = app.status_text();
    assert!(
        status.contains(&format!("STOPPED (Reset starts again): {fault}")),
        "{status}"
    );
    let notice = app.notice.as_ref().expect("a notice");
    assert!(
        notice.error && notice.text.starts_with("run stopped: t = "),
        "{}",
        notice.text
    );
    assert!(app.clock.paused);
    assert!(app.world.run.sim.state.nu[0].is_finite());
    let steps = app.world.run.sim.step_index();
    h.state_mut().clock.set_paused(false);
    assert_eq!(h.state_mut().advance(0.05), 0, "no step after the fault");
    h.state_mut().clock.set_paused(true);
    h.state_mut().single_step();
    h.run();
    assert_eq!(h.state().world.run.sim.step_index(), steps);
    h.state_mut().reset();
    h.run();
    assert!(
        h.state().world.run.sim.fault().is_none(),
        "Reset starts again"
    );
    assert_eq!(h.state().time_s(), 0.0);
}

/// Sessions that cannot end (hostile inputs): a session given an end (`--exit-after`, an
/// unattended run) whose run the step guard stops ends there, though its simulated time
/// never reaches the end (it used to stay open for ever, paused at the fault).
#[test]
fn a_session_given_an_end_ends_when_the_step_guard_stops_its_run() {
    let text = "vehicle = \"nps-auv-iii\"\nterrain = \"pool\"\nduration_s = 30.0\n[initial]\nz_m = 1.0\n\
                u_mps = 1.0\n[[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.X.\"u*|u|\"' = 0.05 }\n";
    let s = Scenario::from_toml(Path::new("diverging.toml"), text).unwrap();
    let mut app = App::new(Start::prepare(s).unwrap());
    app.exit_after_s = Some(25.0);
    app.clock.set_warp(50.0);
    let mut frames = 0;
    while !app.exit && frames < 10_000 {
        app.advance(0.05);
        frames += 1;
    }
    assert!(app.exit, "the session ended ({frames} frames)");
    let fault = app.world.run.sim.fault().expect("stopped by the guard");
    assert!(app.time_s() < 25.0, "before its end: {}", app.time_s());
    assert!(fault.to_string().contains("body velocity u_mps"), "{fault}");
    // Without an end the stopped session waits for Reset, as before.
    let s = Scenario::from_toml(Path::new("diverging.toml"), text).unwrap();
    let mut open = App::new(Start::prepare(s).unwrap());
    open.clock.set_warp(50.0);
    for _ in 0..2_000 {
        open.advance(0.05);
    }
    assert!(open.world.run.sim.fault().is_some() && !open.exit);
}

/// The example scenario `name` (its text edited by `edit`) in a session with the Control Panel
/// open, a second in: its path, its text and the harness.
fn platform_session(
    name: &str,
    edit: impl Fn(String) -> String,
) -> (std::path::PathBuf, String, Harness<'static, App>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenarios")
        .join(name);
    let text = edit(std::fs::read_to_string(&path).unwrap());
    let s = Scenario::from_toml(&path, &text).unwrap();
    let mut h = harness(App::new(Start::prepare(s).unwrap()));
    h.get_by_role_and_label(Role::CheckBox, "Control Panel")
        .click();
    h.run();
    for _ in 0..20 {
        h.state_mut().advance(0.05);
        h.run();
    }
    (path, text, h)
}

/// The Control Panel's Recover button, shown for a scenario with a `[recovery]`: the approach
/// starts when pressed (not at its `at_s`), the status line says so, and the press is kept for
/// a recording as a `recovery_start` command.
#[test]
fn the_recover_button_starts_the_scenarios_approach_now() {
    let (_, _, mut h) = platform_session("platform-recovery.toml", |t| {
        t.replace("at_s = 0.0 ", "at_s = 400.0 ")
    });
    assert!(!h.state().world.run.approach.as_ref().unwrap().flying());
    h.get_by_label("Recover").click();
    h.run();
    for _ in 0..4 {
        h.state_mut().advance(0.05);
        h.run();
    }
    let app = h.state();
    assert!(app.world.run.approach.as_ref().unwrap().flying());
    assert!(
        app.status_text().contains("recovery"),
        "{}",
        app.status_text()
    );
    assert!(app.changes.iter().any(|c| c.recovery_start));
    assert!(app
        .world
        .events
        .iter()
        .any(|e| e.to_string().contains("recovery: approach planned")));
    // The bars follow the approach; Manual takes the vehicle back.
    assert!(app.console.control.flying);
    h.get_by_label("Manual").click();
    h.run();
    h.state_mut().advance(0.05);
    h.run();
    let app = h.state();
    assert!(!app.world.run.approach.as_ref().unwrap().flying());
    assert!(app.world.events.iter().any(|e| e
        .to_string()
        .contains("ended: the operator (Manual or Neutral) took the vehicle")));
}

/// A scenario with a `[platform]` and no `[recovery]` has the Recover button too: pressed, the
/// study's planner and controllers fly the default approach from where the vehicle is, into
/// the moving cage, and the press is kept as a `recovery_start` command that replays it.
#[test]
fn the_recover_button_flies_the_default_approach_on_a_platform_only_scenario() {
    let (path, text, mut h) = platform_session("platform-cage.toml", |t| t);
    assert!(!text.contains("[recovery]"));
    let waiting = h
        .state()
        .world
        .run
        .approach
        .as_ref()
        .expect("an approach on request");
    assert!(!waiting.flying(), "it waits for the button");
    h.get_by_label("Recover").click();
    h.run();
    for _ in 0..20 {
        h.state_mut().advance(0.25);
        h.run();
    }
    let app = h.state();
    assert!(app.world.run.approach.as_ref().unwrap().flying());
    assert!(app.changes.iter().any(|c| c.recovery_start));
    assert!(app
        .world
        .events
        .iter()
        .any(|e| e.to_string().contains("recovery: approach planned")));
    // The press replays: the scenario with the recorded command starts the same approach.
    let mut replay = App::new(
        Start::prepare(
            Scenario::from_toml(
                &path,
                &format!(
                    "{text}\n[[commands]]\nat_s = {}\nrecovery_start = true\n",
                    app.changes.iter().find(|c| c.recovery_start).unwrap().at_s
                ),
            )
            .unwrap(),
        )
        .unwrap(),
    );
    for _ in 0..30 {
        replay.advance(0.25);
    }
    assert!(replay.world.run.approach.as_ref().unwrap().flying());
}

/// Without a `[platform]` there is no Recover button.
#[test]
fn no_recover_button_without_a_platform() {
    let mut h = harness(App::new(session()));
    h.get_by_role_and_label(Role::CheckBox, "Control Panel")
        .click();
    h.run();
    assert!(h.query_by_label("Recover").is_none());
}
