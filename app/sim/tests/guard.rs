//! The step guard: a non-finite or impossible value stops the run with an error naming the
//! simulated time, the step and the first quantity that went bad, and the simulation stays at
//! its last good state.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::vehicle;
use dynasim_sim::csv_log::CsvLog;
use dynasim_sim::guard::Phase;
use dynasim_sim::{Scenario, ScenarioRun, Simulation};
use std::path::Path;

/// The NPS AUV III at pool speed with a little rudder.
fn cruising() -> Simulation {
    common::underway(vehicle("nps-auv-iii"), 0.6, 600.0, 0.2)
}

/// A state set to NaN from outside the step is named as it was found, and the run is stopped
/// for good: every later step returns the same error and changes nothing.
#[test]
fn a_nan_state_is_named_with_the_step_and_the_last_good_state() {
    let mut sim = cruising();
    for _ in 0..10 {
        sim.step().unwrap();
    }
    sim.state.nu[2] = f64::NAN;
    let e = sim.step().unwrap_err();
    assert_eq!(
        e.to_string(),
        "t = 0.11 s (step 11): body velocity w_mps = NaN at the step's start (the state was \
         set so before the step); the run stopped: its last good state is t = 0.10 s (step 10)"
    );
    assert_eq!(sim.step_index(), 10, "no step taken");
    let actuators = sim.actuators.clone();
    // (NaN is not equal to itself: compare the messages.)
    let again = sim.step().unwrap_err();
    assert_eq!(again.to_string(), e.to_string(), "the same error again");
    assert_eq!(sim.actuators, actuators, "and nothing moved");
    assert_eq!(sim.fault().map(ToString::to_string), Some(e.to_string()));
}

/// A NaN command (a broken autopilot, a bad script) is named by the CSV column of the
/// actuator, and neither the state nor the actuators move.
#[test]
fn a_nan_command_is_named_by_its_actuator_column() {
    let mut sim = cruising();
    sim.step().unwrap();
    let (state, actuals): (_, Vec<f64>) = (
        sim.state,
        sim.actuators.actuators.iter().map(|a| a.actual).collect(),
    );
    let name = sim.model.actuators[0].name.clone();
    sim.actuators.command(0, f64::NAN);
    let e = sim.step().unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "t = 0.02 s (step 2): actuator command fin_{name}_cmd_rad = NaN at the step;"
        )),
        "{e}"
    );
    assert_eq!(sim.state, state);
    let after: Vec<f64> = sim.actuators.actuators.iter().map(|a| a.actual).collect();
    assert_eq!(after, actuals, "the actuators are put back");
}

/// A real input that diverges: the NPS AUV III's hull drag `X u|u|` tuned positive (a
/// Coefficients-panel edit, as a recording replays it) accelerates the vehicle without bound.
/// The guard stops it at its speed bound with every logged row whole and finite.
#[test]
fn a_model_tuned_to_diverge_stops_at_the_speed_bound_with_a_whole_finite_log() {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 30.0\n[initial]\nz_m = 2.0\nu_mps = 1.0\n\
                [[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.X.\"u*|u|\"' = 0.05 }\n";
    let s = Scenario::from_toml(Path::new("diverge.toml"), text).unwrap();
    let mut run = ScenarioRun::new(&s);
    let mut csv = CsvLog::new(Vec::new(), &run).unwrap();
    let e = loop {
        csv.record(&run).unwrap();
        if let Err(e) = run.step() {
            break e;
        }
        assert!(
            !run.finished(),
            "the tuned model must diverge within the run"
        );
    };
    let text = e.to_string();
    println!("{text}");
    assert!(
        text.contains("body velocity u_mps = ")
            && text.contains(" m/s after the step, beyond the step guard's bound of ±50 m/s;"),
        "{text}"
    );
    assert!(e.value > 50.0 && e.value.is_finite(), "{text}");
    assert_eq!(e.step, run.sim.step_index() + 1);
    assert!(run.sim.state.nu[0] <= 50.0, "kept the last good state");
    let out = String::from_utf8(csv.into_inner()).unwrap();
    assert!(out.ends_with('\n'));
    let mut lines = out.lines();
    let width = lines.next().unwrap().split(',').count();
    let mut last_t = -1.0;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), width, "a whole row: {line}");
        // Every number finite (the guidance cells are empty: no mission flies).
        for c in cells.iter().filter(|c| !c.is_empty()) {
            let v: f64 = c.parse().unwrap();
            assert!(v.is_finite(), "{line}");
        }
        last_t = cells[0].parse().unwrap();
    }
    assert!(last_t >= 0.0 && last_t < e.t_s, "{last_t} before {}", e.t_s);
}

/// A scenario whose fields were edited by hand after it was validated, so that its mission no
/// longer builds from where it starts, is refused at the first step rather than flown without
/// its mission (the scenario's own path, `Scenario::start_at`, rejects it when it moves).
#[test]
fn a_run_whose_mission_cannot_be_built_refuses_to_step() {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 10.0\n[mission]\nkind = \"waypoints\"\n\
                law = \"los\"\nspeed_mps = 0.6\nlookahead_m = 2.0\n[mission.path]\nmethod = \"dubins\"\n\
                radius_m = 4.0\n[[mission.waypoints]]\nx_m = 9.2\ny_m = 17.92\nz_m = 2.0\n\
                [[mission.waypoints]]\nx_m = 9.2\ny_m = 28.0\nz_m = 2.0\n";
    let mut s = Scenario::from_toml(Path::new("edited.toml"), text).unwrap();
    ScenarioRun::new(&s).step().unwrap();
    s.initial_state.position_ned_m = glam::DVec3::new(9.2, 17.92, 1.145);
    let mut run = ScenarioRun::new(&s);
    let e = run.step().unwrap_err().to_string();
    assert!(
        e.starts_with(
            "t = 0.00 s (step 0): the mission cannot be built: edited.toml: mission.path:"
        ) && e.ends_with("when the run was set up; the run does not step"),
        "{e}"
    );
    assert_eq!(run.sim.step_index(), 0);
}

/// The world checks the state it makes after a contact the same way: a bad one is named with
/// the phase, refused, and stops the run.
#[test]
fn a_bad_state_after_a_contact_is_refused_and_named() {
    let mut sim = cruising();
    for _ in 0..5 {
        sim.step().unwrap();
    }
    let mut candidate = sim.state;
    sim.guard_state(&candidate, Phase::AfterContact).unwrap();
    candidate.position_ned_m.x = f64::NAN;
    let e = sim
        .guard_state(&candidate, Phase::AfterContact)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("t = 0.05 s (step 5): position x_m = NaN after the contact was resolved;"),
        "{e}"
    );
    assert!(sim.state.position_ned_m.x.is_finite(), "not kept");
    assert_eq!(sim.step().unwrap_err().to_string(), e, "the run is over");
}
