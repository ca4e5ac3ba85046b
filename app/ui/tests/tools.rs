//! The Recorder and the Coefficients panel driven through the App: a recorded session replays
//! headless to the same CSV, byte for byte; Play at 2× covers twice the simulated time a
//! frame; a coefficient slider changes the running vehicle's turning circle by what the
//! manoeuvre figures predict; an edit that breaks the mass matrix is refused while the session
//! runs on; Save File / Read File round-trip exactly; the ghost flies the base vehicle on the
//! same commands.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use dynasim_sim::csv_log::CsvLog;
use dynasim_sim::manoeuvres::fit_circle;
use dynasim_sim::tuning::CoefficientTable;
use dynasim_sim::{Scenario, VehicleModel};
use dynasim_ui::script::{Operation, Press, Setting, Toggle};
use dynasim_ui::{Action, App, HostAction, Start};
use dynasim_world::{prepare, WorldRun};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("dynasim-tools-{}-{name}", std::process::id()))
}

fn pool() -> App {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/session.toml");
    App::new(Start::prepare(Scenario::load(&path).unwrap()).unwrap())
}

/// The NPS AUV III in open water, 5 m down, at rest.
fn open_water() -> App {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 600.0\n[initial]\nz_m = 5.0\n";
    App::new(Start::prepare(Scenario::from_toml(Path::new("open.toml"), text).unwrap()).unwrap())
}

/// A CSV row of `w` (as `dynasim run --csv --log-hz 100` writes them).
fn row(csv: &mut CsvLog<Vec<u8>>, w: &mut WorldRun) {
    let cells = w.csv_cells();
    csv.record_with(&w.run, &cells).unwrap();
}

fn csv_for(w: &WorldRun) -> CsvLog<Vec<u8>> {
    CsvLog::with_columns(Vec::new(), &w.run, &w.csv_columns()).unwrap()
}

#[test]
fn a_recorded_session_replays_headless_to_the_same_csv_byte_for_byte() {
    let file = tmp("recording.toml");
    let mut app = pool();
    let mut live = csv_for(&app.world);
    let ops: Vec<(u64, Operation)> = vec![
        (10, Operation::Set(Setting::Rpm(0), 650.0)),
        // Coefficient edits before and while recording: both in the recording.
        (30, Operation::Tune(common::N_UR.into(), -0.009)),
        (
            800,
            Operation::Tune("added_mass.derivatives.Zwdot".into(), -0.095),
        ),
        (
            150,
            Operation::Set(Setting::Fin(dynasim_ui::control::FinBar::UpperRudder), 12.5),
        ),
        (
            300,
            Operation::Check(Toggle::Hold(dynasim_ui::control::Hold::Depth), true),
        ),
        (420, Operation::Check(Toggle::Sonar(1), false)),
        (
            600,
            Operation::Press(Press::Mission(dynasim_sim::mission::MissionKind::Box)),
        ),
        // A push while the box flies: recorded, and replayed as the same force.
        (1000, Operation::Press(Press::Push(Some(1)))),
        (1500, Operation::Press(Press::Manual)),
        (1700, Operation::Check(Toggle::Dynamics, false)),
        (1800, Operation::Check(Toggle::Dynamics, true)),
        (1900, Operation::Press(Press::Neutral)),
    ];
    let steps = 2200;
    row(&mut live, &mut app.world);
    for k in 1..=steps {
        // One step a frame; what the operator does comes between two steps.
        assert_eq!(app.advance(0.01), 1);
        row(&mut live, &mut app.world);
        if k == 50 {
            // Record pressed after the session began: the recording holds it from its start.
            app.act(Action::Host(HostAction::Record(file.clone())));
            assert!(app.recorder.is_some(), "{:?}", app.notice);
        }
        for (_, op) in ops.iter().filter(|(at, _)| *at == k) {
            app.perform(op.clone());
            assert!(app.tuning_error.is_none(), "{:?}", app.tuning_error);
        }
        if k == 1200 {
            app.act(Action::Host(HostAction::ResetCoefficient(
                common::N_UR.into(),
            )));
        }
    }
    assert_eq!(
        app.changes
            .iter()
            .filter(|c| !c.coefficients.is_empty())
            .count(),
        3,
        "two edits and a reset, kept for the recording"
    );
    assert!(app.world.run.mission.is_none());
    app.act(Action::Host(HostAction::RecorderOff));
    assert!(app.recorder.is_none());

    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("Zwdot"), "{text}");
    let mut s = Scenario::load(&file).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let mut replay = WorldRun::new(&s, terrain);
    let mut headless = csv_for(&replay);
    row(&mut headless, &mut replay);
    for _ in 0..steps {
        replay.step().unwrap();
        row(&mut headless, &mut replay);
    }
    let (a, b) = (live.into_inner(), headless.into_inner());
    let _ = std::fs::remove_file(&file);
    assert!(a.len() > 100_000, "{} bytes", a.len());
    assert!(a == b, "the replay differs from the live session");
}

#[test]
fn play_at_two_times_covers_twice_the_simulated_time_a_frame() {
    let file = tmp("play.toml");
    let mut app = pool();
    app.act(Action::Host(HostAction::Record(file.clone())));
    app.perform(Operation::Set(Setting::Rpm(0), 500.0));
    for _ in 0..100 {
        app.advance(0.05);
    }
    app.act(Action::Host(HostAction::RecorderOff));
    app.recorder_panel.speed = 2.0;
    app.act(Action::Host(HostAction::Play(file.clone())));
    assert_eq!(app.playing.as_deref(), Some(file.as_path()));
    assert_eq!(app.time_s(), 0.0, "from its start");
    assert_eq!(app.advance(0.05), 10, "2× of 0.05 s at 0.01 s steps");
    app.act(Action::Host(HostAction::PlaySpeed(0.0)));
    assert_eq!(app.advance(0.05), 0, "speed 0 pauses");
    app.act(Action::Host(HostAction::PlaySpeed(5.0)));
    assert_eq!(app.advance(0.05), 25);
    // The recorded command acts in the playback.
    for _ in 0..20 {
        app.advance(0.05);
    }
    let m = app.world.run.sim.model.group("main").unwrap()[0];
    assert_eq!(app.world.run.sim.actuators.actuators[m].command, 500.0);
    let _ = std::fs::remove_file(&file);
}

/// The Control Panel's Push: the force set beside it acts on the body for the time set, then
/// stops; the press is kept as a `push` command.
#[test]
fn the_push_button_pushes_the_vehicle_for_the_time_set() {
    let mut app = open_water();
    app.console.open.control = true;
    let mut h = harness(app);
    h.get_by_role_and_label(Role::SpinButton, "Push amount")
        .set_value_accesskit(80.0);
    h.run();
    h.get_by_role_and_label(Role::SpinButton, "Push seconds")
        .set_value_accesskit(1.5);
    h.run();
    h.get_by_label("Push").click();
    h.run();
    let start = h.state().world.run.sim.state.position_ned_m;
    for _ in 0..10 {
        h.state_mut().advance(0.1);
    }
    let app = h.state();
    let sway = app.world.run.sim.state.nu[1];
    assert!(sway > 0.02, "pushed to starboard: v = {sway} m/s");
    assert!(app.world.run.sim.push.is_some(), "still acting at 1 s");
    let c = app.changes.iter().find_map(|c| c.push).expect("recorded");
    assert_eq!((c.sway_n, c.surge_n, c.for_s), (80.0, 0.0, 1.5));
    for _ in 0..10 {
        h.state_mut().advance(0.1);
    }
    let app = h.state();
    assert!(app.world.run.sim.push.is_none(), "over after 1.5 s");
    let moved = app.world.run.sim.state.position_ned_m - start;
    assert!(moved.y > 0.02 && moved.y > 5.0 * moved.x.abs(), "{moved:?}");
}

#[test]
fn the_recorders_speed_bar_plays_from_a_pause_to_below_a_quarter() {
    let file = tmp("play-slow.toml");
    let mut app = pool();
    app.act(Action::Host(HostAction::Record(file.clone())));
    for _ in 0..40 {
        app.advance(0.05);
    }
    app.act(Action::Host(HostAction::RecorderOff));
    app.act(Action::Host(HostAction::Play(file.clone())));
    app.console.open.recorder = true;
    let mut h = harness(app);
    let speed = |h: &mut Harness<'_, App>, v: f64| {
        h.get_by_role_and_label(Role::Slider, "Speed")
            .set_value_accesskit(v);
        h.run();
    };
    speed(&mut h, 0.0);
    assert_eq!(h.state_mut().advance(0.1), 0, "0× pauses the playback");
    speed(&mut h, 0.1);
    // A tenth of real time: 0.1 s of wall time is one 0.01 s step (a quarter would be two).
    assert_eq!(h.state_mut().advance(0.1), 1);
    assert_eq!(h.state_mut().advance(0.1), 1);
    speed(&mut h, 5.0);
    assert_eq!(h.state_mut().advance(0.1), 50);
    let _ = std::fs::remove_file(&file);
}

fn harness(app: App) -> Harness<'static, App> {
    common::harness(app, 1500.0, 1000.0)
}

/// Steady turning radius of a trail (m): the circle through its last points.
fn radius(trail: &[glam::DVec3]) -> f64 {
    let pts: Vec<(f64, f64, f64)> = trail[trail.len() - 100..]
        .iter()
        .map(|p| (p.x, p.y, 0.0))
        .collect();
    fit_circle(&pts)
}

#[test]
fn a_coefficient_slider_changes_the_turning_circle_as_the_figures_predict() {
    let mut h = harness(open_water());
    let base = common::double_yaw_damping(&mut h);
    let app = h.state_mut();
    let tuned = app.tuned.as_mut().unwrap();
    assert_eq!(
        tuned.tuning.get("hydro.N.\"u*r\"").unwrap().current,
        2.0 * base
    );
    assert!(app.ghost.is_some(), "the base vehicle flies beside");
    // The turn the figures are of, flown by both.
    let req = tuned.request;
    app.perform(Operation::Set(Setting::Rpm(0), req.rpm));
    app.perform(Operation::Set(
        Setting::Fin(dynasim_ui::control::FinBar::UpperRudder),
        req.rudder_deg,
    ));
    for _ in 0..1500 {
        app.advance(0.1);
    }
    let tuned = app.tuned.as_mut().unwrap();
    tuned.base.wait();
    tuned.edited.wait();
    let d = |f: &Option<Result<dynasim_sim::manoeuvres::StandardFigures, String>>| {
        f.as_ref()
            .unwrap()
            .as_ref()
            .unwrap()
            .turning_circle
            .steady_diameter_m
            .unwrap()
    };
    let (base_d, edited_d) = (d(&tuned.base.result), d(&tuned.edited.result));
    assert!(
        edited_d < 0.95 * base_d || edited_d > 1.05 * base_d,
        "the edit matters: {base_d} vs {edited_d}"
    );
    let flown = radius(&app.tracker.trail);
    let ghost = radius(&app.ghost.as_ref().unwrap().tracker.trail);
    assert!(
        (2.0 * ghost / base_d - 1.0).abs() < 0.03,
        "base: flown {} vs figures {base_d}",
        2.0 * ghost
    );
    assert!(
        (2.0 * flown / edited_d - 1.0).abs() < 0.03,
        "tuned: flown {} vs figures {edited_d}",
        2.0 * flown
    );
}

#[test]
fn an_edit_that_breaks_the_mass_matrix_is_refused_and_the_session_runs_on() {
    let mut app = open_water();
    app.perform(Operation::Set(Setting::Rpm(0), 600.0));
    app.advance(0.5);
    let model = app.world.run.sim.model.clone();
    app.act(Action::Host(HostAction::Coefficient {
        key: "added_mass.derivatives.Xudot".into(),
        value: 1.0e3,
    }));
    let e = app.tuning_error.clone().expect("refused");
    assert!(e.contains("Xudot") && e.contains("refused"), "{e}");
    assert!(
        app.world.run.sim.model == model,
        "the last good model flies on"
    );
    assert!(app.ghost.is_none(), "nothing was tuned");
    let t = app.time_s();
    app.advance(0.5);
    assert!(app.time_s() > t);
    let c = app
        .tuned
        .as_ref()
        .unwrap()
        .tuning
        .get("added_mass.derivatives.Xudot")
        .unwrap();
    assert_eq!(c.current, c.base);
}

#[test]
fn save_file_writes_a_vehicle_that_reads_back_bit_identical_and_read_file_takes_it() {
    let file = tmp("tuned.toml");
    let mut app = open_water();
    app.act(Action::Host(HostAction::Coefficient {
        key: "hydro.N.\"u*r\"".into(),
        value: -0.0123456789,
    }));
    app.act(Action::Host(HostAction::Coefficient {
        key: "added_mass.derivatives.Xudot".into(),
        value: -1.0e-3 / 3.0,
    }));
    assert!(app.tuning_error.is_none(), "{:?}", app.tuning_error);
    app.act(Action::Host(HostAction::SaveVehicle(file.clone())));
    let water = app.world.run.sim.model.water;
    let read = VehicleModel::load(&file, water).unwrap();
    assert!(
        read == app.world.run.sim.model,
        "bit-identical coefficients"
    );
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("tuned from"), "the changed lines say so");
    app.act(Action::Host(HostAction::ReadVehicle(file.clone())));
    let tuned = app.tuned.as_ref().unwrap();
    assert!(
        tuned.tuning.changed().next().is_none(),
        "the file is the new base"
    );
    assert!(*tuned.tuning.model() == read);
    assert!(tuned.tuning.table(CoefficientTable::AddedMass).count() > 0);
    let _ = std::fs::remove_file(&file);
}

#[test]
fn the_ghost_flies_the_base_vehicle_on_the_same_commands() {
    let mut app = open_water();
    app.perform(Operation::Set(Setting::Rpm(0), 700.0));
    for _ in 0..30 {
        app.advance(0.1);
    }
    app.act(Action::Host(HostAction::Coefficient {
        key: "hydro.N.\"u*r\"".into(),
        value: -0.02,
    }));
    app.perform(Operation::Set(
        Setting::Fin(dynasim_ui::control::FinBar::UpperRudder),
        15.0,
    ));
    for _ in 0..200 {
        app.advance(0.1);
    }
    // The recorded changes flown headless: with the coefficient edit, the tuned vehicle;
    // without it, the base.
    let headless = |changes: &[dynasim_sim::scenario::CommandSpec]| {
        let text =
            dynasim_sim::recording::recording_text(&app.start.scenario, changes, app.time_s())
                .unwrap();
        let mut s = Scenario::from_toml(Path::new("ghost.toml"), &text).unwrap();
        let terrain = prepare(&mut s).unwrap();
        let mut w = WorldRun::new(&s, terrain);
        while w.run.sim.step_index() < app.world.run.sim.step_index() {
            w.step().unwrap();
        }
        w
    };
    let tuned_again = headless(&app.changes);
    assert_eq!(
        tuned_again.run.sim.state.position_ned_m, app.world.run.sim.state.position_ned_m,
        "the recording flies the tuned vehicle"
    );
    let untuned: Vec<_> = app
        .changes
        .iter()
        .filter(|c| c.coefficients.is_empty())
        .cloned()
        .collect();
    let base = headless(&untuned);
    let ghost = &app.ghost.as_ref().unwrap().world.run.sim.state;
    assert_eq!(
        ghost.position_ned_m, base.run.sim.state.position_ned_m,
        "on the base trajectory"
    );
    assert_eq!(ghost.nu, base.run.sim.state.nu);
    let tuned = app.world.run.sim.state.position_ned_m;
    assert!(
        tuned.distance(ghost.position_ned_m) > 0.5,
        "the tuned vehicle went its own way"
    );
}

#[test]
fn a_terrain_switch_saves_the_recording_and_goes_on_recording_on_the_new_terrain() {
    let file = tmp("switch.toml");
    let next = file.with_file_name(format!(
        "{}-harbor.toml",
        file.file_stem().unwrap().to_string_lossy()
    ));
    let mut app = pool();
    app.act(Action::Host(HostAction::Record(file.clone())));
    app.perform(Operation::Set(Setting::Rpm(0), 600.0));
    for _ in 0..10 {
        app.advance(0.1);
    }
    app.perform(Operation::Press(Press::Terrain("harbor")));
    assert!(app.recorder.is_some(), "{:?}", app.notice);
    app.perform(Operation::Set(Setting::Rpm(0), 900.0));
    for _ in 0..10 {
        app.advance(0.1);
    }
    app.act(Action::Host(HostAction::RecorderOff));
    let first = Scenario::load(&file).unwrap();
    let second = Scenario::load(&next).unwrap();
    let _ = (std::fs::remove_file(&file), std::fs::remove_file(&next));
    assert_eq!(first.spec.terrain.as_deref(), Some("pool"));
    assert_eq!(second.spec.terrain.as_deref(), Some("harbor"));
    // What each file holds: the screws' commands made on its terrain.
    let rpms = |s: &Scenario| -> Vec<f64> {
        s.spec
            .commands
            .iter()
            .flat_map(|c| c.rpms.values().copied().chain(c.rpm))
            .collect()
    };
    let (a, b) = (rpms(&first), rpms(&second));
    assert!(!a.is_empty() && a.iter().all(|&v| v == 600.0), "{a:?}");
    assert!(!b.is_empty() && b.iter().all(|&v| v == 900.0), "{b:?}");
}

/// A ghost that cannot be built is said on the status line, not left out in silence: here the
/// session's terrain grid was removed after the session started, so the base vehicle's run
/// (which prepares the session's world anew) cannot load it. The tuned vehicle flies on.
#[test]
fn a_ghost_that_cannot_be_built_says_why() {
    let grid = tmp("ghost-grid.asc");
    let mut text = String::from("ncols 20\nnrows 20\nxllcorner 0\nyllcorner 0\ncellsize 10\n");
    for _ in 0..20 {
        text.push_str(&"-30 ".repeat(20));
        text.push('\n');
    }
    std::fs::write(&grid, text).unwrap();
    let scenario = format!(
        "vehicle = \"nps-auv-iii\"\nterrain = \"{}\"\nduration_s = 600.0\n\
         [initial]\nx_m = 100.0\ny_m = 100.0\nz_m = 10.0\n",
        grid.display()
    );
    let s = Scenario::from_toml(Path::new("grid.toml"), &scenario).unwrap();
    let mut app = App::new(Start::prepare(s).unwrap());
    app.advance(0.5);
    std::fs::remove_file(&grid).unwrap();
    app.act(Action::Host(HostAction::Coefficient {
        key: "hydro.N.\"u*r\"".into(),
        value: -0.02,
    }));
    assert!(app.ghost.is_none());
    let notice = app.notice.as_ref().expect("a notice");
    assert!(notice.error, "{notice:?}");
    assert!(
        notice.text.starts_with("no ghost of the base vehicle: "),
        "{}",
        notice.text
    );
    assert!(
        notice.text.contains("ghost-grid.asc"),
        "names the file: {}",
        notice.text
    );
    let before = app.world.run.sim.time_s();
    app.advance(0.5);
    assert!(app.world.run.sim.time_s() > before, "the session goes on");
}

/// A measured run read into the session: the Coefficients panel fits the base and the edited
/// model to it, and dragging the yaw damping toward the value the run was flown with brings
/// the edited fit down to the model's rounding (from tens of metres); the Velocities panel
/// carries the run's accelerations beside the session's; the 3-D view gets its track.
#[test]
fn tuning_toward_a_measured_run_shows_the_fit_closing_in() {
    let session =
        "vehicle = \"nps-auv-iii\"\nduration_s = 600.0\ndt_s = 0.02\n[initial]\nz_m = 5.0\n\
                   u_mps = 0.8\nrpm = 800.0\n[[commands]]\nat_s = 2.0\nrudder_deg = 15.0\n";
    let s = Scenario::from_toml(Path::new("open.toml"), session).unwrap();
    let base = dynasim_sim::tuning::Tuning::of_vehicle(
        &s.vehicle_source,
        &s.model.spec.name,
        s.model.water,
    )
    .unwrap()
    .get(common::N_UR)
    .unwrap()
    .base;
    // The "measured" run: the same commands, the yaw damping doubled, 60 s logged every step.
    let measured_text = session
        .replace("duration_s = 600.0", "duration_s = 60.0")
        .replace(
            "[[commands]]\nat_s = 2.0",
            &format!(
            "[[commands]]\nat_s = 0.0\ncoefficients = {{ '{}' = {} }}\n[[commands]]\nat_s = 2.0",
            common::N_UR,
            2.0 * base
        ),
        );
    let mut m = Scenario::from_toml(Path::new("measured.toml"), &measured_text).unwrap();
    let terrain = prepare(&mut m).unwrap();
    let mut w = WorldRun::new(&m, terrain);
    let mut csv = csv_for(&w);
    row(&mut csv, &mut w);
    while !w.finished() {
        w.step().unwrap();
        row(&mut csv, &mut w);
    }
    let text = String::from_utf8(csv.into_inner()).unwrap();
    let wanted = dynasim_sim::compare::log::wanted(&s.model, None);
    let cols = dynasim_sim::compare::table::read_csv_from(
        Path::new("measured.csv"),
        text.as_bytes(),
        &wanted,
    )
    .unwrap();
    let log = dynasim_sim::compare::log::Log::build(&cols, &s.model, None, None).unwrap();

    let mut app = App::new(Start::prepare(s).unwrap());
    app.set_reference(PathBuf::from("measured.csv"), log);
    let trail = app.view().0.reference_trail;
    assert_eq!(trail.len(), 3001);
    let mut h = harness(app);
    // The panel opened: the base model's fit starts; the slider dragged to the run's value.
    let doubled = common::double_yaw_damping(&mut h);
    assert_eq!(doubled, base);
    let app = h.state_mut();
    let fit = app
        .tuned
        .as_mut()
        .unwrap()
        .fit
        .as_mut()
        .expect("a fit with a log read in");
    fit.wait();
    let b = fit.base.result.clone().unwrap().unwrap();
    let e = fit.edited.result.clone().unwrap().unwrap();
    assert!(b.position_rms_m > 1.0 && b.heading_rms_deg > 5.0, "{b:?}");
    assert!(e.position_rms_m < 1e-3 && e.heading_rms_deg < 1e-3, "{e:?}");
    // Shown in the panel.
    h.run();
    let _ = h.get_by_label(
        "Fit to measured.csv (its commands replayed from its first row; smaller is closer)",
    );
    let _ = h.get_by_label(&format!("{:.3}", b.position_rms_m));
    // The edited model's four figures: zero to the panel's three decimals.
    assert_eq!(h.query_all_by_label("0.000").count(), 4);
    // The Velocities panel carries the run's accelerations once the session runs.
    let app = h.state_mut();
    for _ in 0..30 {
        app.advance(0.1);
    }
    let r = app
        .console
        .velocities
        .reference
        .as_ref()
        .expect("the log's traces");
    assert!(r[5].samples().filter(|s| s.1.is_finite()).count() > 10);
}

/// Fit to log: with a log and an estimator in the session, the button takes the changed
/// coefficients, the estimator's values are set as edits (the run flies them, the fit shows
/// them), and the panel lists each estimate with its interval.
#[test]
fn fit_to_log_sets_the_changed_coefficients_to_the_estimators_values() {
    struct Known(f64);
    impl dynasim_ui::reference::Fitter for Known {
        fn fit(
            &self,
            _base: &dynasim_sim::tuning::Tuning,
            log: &dynasim_sim::compare::log::Log,
            keys: &[String],
            _dt_s: f64,
        ) -> Result<Vec<dynasim_ui::reference::Estimate>, String> {
            assert!(log.rows() > 100);
            Ok(keys.iter().map(|k| (k.clone(), self.0, 1e-5)).collect())
        }
    }
    let session =
        "vehicle = \"nps-auv-iii\"\nduration_s = 600.0\ndt_s = 0.02\n[initial]\nz_m = 5.0\n\
                   u_mps = 0.8\nrpm = 800.0\n[[commands]]\nat_s = 2.0\nrudder_deg = 15.0\n";
    let s = Scenario::from_toml(Path::new("open.toml"), session).unwrap();
    let mut w = WorldRun::new(&s, None);
    let mut csv = csv_for(&w);
    row(&mut csv, &mut w);
    for _ in 0..1500 {
        w.step().unwrap();
        row(&mut csv, &mut w);
    }
    let text = String::from_utf8(csv.into_inner()).unwrap();
    let wanted = dynasim_sim::compare::log::wanted(&s.model, None);
    let cols =
        dynasim_sim::compare::table::read_csv_from(Path::new("run.csv"), text.as_bytes(), &wanted)
            .unwrap();
    let log = dynasim_sim::compare::log::Log::build(&cols, &s.model, None, None).unwrap();
    let mut app = App::new(Start::prepare(s).unwrap());
    let estimate = -0.0123;
    app.fitter = Some(std::sync::Arc::new(Known(estimate)));
    app.set_reference(PathBuf::from("run.csv"), log);
    let mut h = harness(app);
    common::double_yaw_damping(&mut h);
    h.get_by_label("Fit to log").click();
    h.run();
    h.state_mut().take_identified();
    h.run();
    let app = h.state_mut();
    let t = app.tuned.as_ref().unwrap();
    assert_eq!(t.tuning.get(common::N_UR).unwrap().current, estimate);
    let fit = t.fit.as_ref().unwrap();
    assert!(matches!(&fit.identified, Some(Ok(e)) if e.len() == 1 && e[0].1 == estimate));
    let _ = h.get_by_label(&format!(
        "fitted {} = {estimate:.6e} ± {:.3e} (95 %)",
        common::N_UR,
        1.96e-5
    ));
}
