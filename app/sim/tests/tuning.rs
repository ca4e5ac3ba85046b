//! Live tuning end to end: a tuned model swapped into a running simulation without a jump, and
//! the standard manoeuvre figures of a tuned model.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::{compile, rel, spec, vehicle};
use dynasim_sim::catalog::builtin_text;
use dynasim_sim::environment::Water;
use dynasim_sim::manoeuvres::{standard_figures, FigureRequest, FiguresJob};
use dynasim_sim::simulation::ModelSwapError;
use dynasim_sim::tuning::Tuning;
use dynasim_sim::{Simulation, VehicleModel};
use std::path::Path;

fn tuning(name: &str) -> Tuning {
    Tuning::from_text(
        Path::new(name),
        builtin_text(name).unwrap(),
        Water::default(),
    )
    .unwrap()
}

/// NPS AUV III at pool speed with full rudder and some stern plane: every degree of freedom
/// moves.
fn turning(model: VehicleModel) -> Simulation {
    let mut sim = common::underway(model, 0.6, 600.0, 0.6);
    sim.command_group("stern_plane", 0.1);
    sim
}

/// Runs 400 steps, calling `swap` before step 200; the state and actuators after every step.
fn run(model: VehicleModel, swap: Option<VehicleModel>) -> Vec<String> {
    let mut sim = turning(model);
    let mut swap = swap;
    let mut out = Vec::new();
    for k in 0..400 {
        if k == 200 {
            if let Some(m) = swap.take() {
                let (state, actuators) = (sim.state, sim.actuators.clone());
                sim.set_model(m).unwrap();
                assert_eq!(sim.state, state, "no jump in the state");
                assert_eq!(sim.actuators, actuators, "no jump in the actuators");
            }
        }
        sim.step().unwrap();
        out.push(format!("{:?} {:?}", sim.state, sim.actuators));
    }
    out
}

#[test]
fn swapping_in_an_identical_model_changes_nothing_bit_for_bit() {
    let base = vehicle("nps-auv-iii");
    let plain = run(base.clone(), None);
    let same = tuning("nps-auv-iii").model().clone();
    assert_eq!(run(base, Some(same)), plain);
}

#[test]
fn swapping_in_a_tuned_model_changes_the_motion_from_the_next_step_only() {
    let base = vehicle("nps-auv-iii");
    let plain = run(base.clone(), None);
    let mut t = tuning("nps-auv-iii");
    let yvdot = t.get("added_mass.derivatives.Yvdot").unwrap().base;
    let tuned = t.set("added_mass.derivatives.Yvdot", 1.5 * yvdot).unwrap();
    let swapped = run(base, Some(tuned));
    assert_eq!(swapped[..200], plain[..200], "identical up to the swap");
    for k in 200..400 {
        assert_ne!(swapped[k], plain[k], "step {k} feels the new added mass");
    }
}

#[test]
fn a_model_with_other_actuators_is_refused_and_the_old_one_kept() {
    let mut sim = turning(vehicle("nps-auv-iii"));
    let before = sim.model.clone();
    assert_eq!(
        sim.set_model(vehicle("nps-auv")),
        Err(ModelSwapError::ActuatorCount { old: 14, new: 5 })
    );
    let mut s = spec("nps-auv-iii");
    s.fins[1].name = "rudder_bow_lower".into();
    for m in s.groups.values_mut().flatten() {
        if m == "rudder_bow_bottom" {
            *m = "rudder_bow_lower".into();
        }
    }
    let e = sim.set_model(compile(s)).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("actuator 1 is rudder_bow_bottom (Fin) in the running vehicle model but rudder_bow_lower (Fin)"),
        "{e}"
    );
    assert_eq!(sim.model, before);
}

/// The standard figures of Healey & Lienard's NPS AUV, flown from its trim, against MSS's turning
/// circle at 20° and 1500 rpm (tests/data/mss_npsauv) within the 2 % of `mss_npsauv.rs`, and its
/// 20/20 zig-zag overshoots within the 5 % used there.
#[test]
fn nps_auv_standard_figures_match_the_mss_turning_circle_and_zigzag() {
    let r: toml::Table = toml::from_str(include_str!(
        "../../../tests/data/mss_npsauv/reference.toml"
    ))
    .unwrap();
    let get = |section: &str, key: &str| r[section][key].as_float().unwrap();
    let f = standard_figures(&vehicle("nps-auv"), 20.0, 1500.0).unwrap();
    let tc = &f.turning_circle;
    for (name, ours, theirs) in [
        (
            "advance",
            tc.advance_m,
            get("turn_rudder_20deg", "advance_m"),
        ),
        (
            "transfer",
            tc.transfer_m,
            get("turn_rudder_20deg", "transfer_m"),
        ),
        (
            "tactical diameter",
            tc.tactical_diameter_m,
            get("turn_rudder_20deg", "tactical_diameter_m"),
        ),
        (
            "steady diameter",
            tc.steady_diameter_m,
            2.0 * get("turn_rudder_20deg", "radius_fit_m"),
        ),
        (
            "steady speed",
            tc.steady_speed_mps,
            get("turn_rudder_20deg", "speed_mps"),
        ),
    ] {
        let ours = ours.unwrap_or_else(|| panic!("{name} reached"));
        assert!(
            rel(ours, theirs) < 0.02,
            "{name}: ours {ours} vs MSS {theirs}"
        );
    }
    assert!(f.zigzag.overshoots_deg.len() >= 2, "{:?}", f.zigzag);
    for (i, key) in ["overshoot1_deg", "overshoot2_deg"].iter().enumerate() {
        let (ours, theirs) = (f.zigzag.overshoots_deg[i], get("zigzag_20_20", key));
        assert!(
            rel(ours, theirs) < 0.05,
            "{key}: ours {ours} vs MSS {theirs}"
        );
    }
    // The dive against MSS with its heave sign mended (our equations have the physical signs),
    // to the 0.5 % of `mss_npsauv.rs`'s dives although ours starts from the trim and MSS's
    // from u alone.
    let c: toml::Table = toml::from_str(include_str!(
        "../../../tests/data/mss_npsauv/reference_corrected.toml"
    ))
    .unwrap();
    let getc = |key: &str| c["dive_stern_5deg"][key].as_float().unwrap();
    let d = &f.dive;
    assert!(rel(d.depth_at_60s_m, getc("z_m_at_60s")) < 0.005, "{d:?}");
    assert!(
        rel(d.pitch_at_60s_deg, getc("pitch_deg_at_60s")) < 0.005,
        "{d:?}"
    );
}

/// A larger rudder derivative Ndr (Healey & Lienard's yaw moment per rudder angle) tightens the
/// turn: the tuned figures, computed in the background, show a smaller tactical diameter.
#[test]
fn a_stronger_rudder_derivative_tightens_the_turning_circle() {
    let mut t = tuning("nps-auv");
    let base = standard_figures(t.model(), 10.0, 1500.0).unwrap();
    let key = "hydro.N.\"u*u*rudder\"";
    let ndr = t.get(key).unwrap().base;
    let tuned = t.set(key, 1.5 * ndr).unwrap();
    let job = FiguresJob::spawn(tuned.clone(), FigureRequest::new(10.0, 1500.0));
    let f = job.wait().unwrap();
    assert_eq!(
        f,
        standard_figures(&tuned, 10.0, 1500.0).unwrap(),
        "deterministic"
    );
    let (d0, d1) = (
        base.turning_circle.tactical_diameter_m.unwrap(),
        f.turning_circle.tactical_diameter_m.unwrap(),
    );
    assert!(d1 < 0.8 * d0, "tactical diameter {d0} → {d1}");
    assert!(
        f.turning_circle.steady_diameter_m.unwrap()
            < base.turning_circle.steady_diameter_m.unwrap()
    );
}

#[test]
fn without_rudder_there_is_no_turn_and_no_zigzag() {
    let f = standard_figures(&vehicle("nps-auv"), 0.0, 1500.0).unwrap();
    let tc = &f.turning_circle;
    assert_eq!(
        (tc.advance_m, tc.tactical_diameter_m, tc.steady_diameter_m),
        (None, None, None)
    );
    // Steady straight on at the trimmed speed (MSS: 1.88495 m/s at 1500 rpm).
    assert!(rel(tc.steady_speed_mps.unwrap(), 1.88495) < 1e-3, "{tc:?}");
    assert!(f.zigzag.overshoots_deg.is_empty());
}

/// A scenario's `coefficients` command flies the tuned model from its step on: the same run as
/// swapping the model in by hand at that step.
#[test]
fn a_coefficients_command_swaps_the_model_at_its_step() {
    let text = "vehicle = \"nps-auv\"\nduration_s = 6.0\n[initial]\nu_mps = 1.5\nrpm = 700.0\n\
                [[commands]]\nat_s = 0.0\nrudder_deg = 20.0\n\
                [[commands]]\nat_s = 3.0\ncoefficients = { 'hydro.N.\"u*r\"' = -0.02 }\n";
    let s = dynasim_sim::Scenario::from_toml(Path::new("tuned.toml"), text).unwrap();
    let mut run = dynasim_sim::ScenarioRun::new(&s);
    run.run_endlessly();
    let mut t = tuning("nps-auv");
    let tuned = t.set("hydro.N.\"u*r\"", -0.02).unwrap();
    let plain = dynasim_sim::Scenario::from_toml(
        Path::new("plain.toml"),
        &text[..text.find("[[commands]]\nat_s = 3.0").unwrap()],
    )
    .unwrap();
    let mut by_hand = dynasim_sim::ScenarioRun::new(&plain);
    by_hand.run_endlessly();
    for k in 0..600 {
        if k == 300 {
            by_hand.sim.set_model(tuned.clone()).unwrap();
            assert_eq!(run.sim.state, by_hand.sim.state, "the same run up to 3 s");
        }
        run.step().unwrap();
        by_hand.step().unwrap();
    }
    assert_eq!(run.sim.state, by_hand.sim.state);
    assert_eq!(run.sim.model.spec, tuned.spec);
}

/// A turning circle at fixed planes says when it did not stay level: the REMUS 100 (7 N light,
/// its trim's planes holding it only in straight flight) spirals down as it turns, which the
/// figures report as a depth change, a sink rate and a pitch; with the depth autopilot holding
/// the planes it stays within the level tolerance and turns faster through the water.
#[test]
fn a_turning_circle_reports_its_depth_change_and_holds_depth_when_asked() {
    use dynasim_sim::manoeuvres::{standard_figures_for, LEVEL_TOLERANCE_M};
    let model = vehicle("remus100");
    let fixed = standard_figures_for(&model, &FigureRequest::new(20.0, 1500.0)).unwrap();
    let tc = &fixed.turning_circle;
    assert!(!tc.level() && !tc.depth_held, "{tc:?}");
    assert!(
        tc.depth_change_m > 5.0 && tc.depth_rate_mps > 0.05,
        "{tc:?}"
    );
    assert!(tc.pitch_deg < -5.0, "nose down as it sinks: {tc:?}");
    let held = standard_figures_for(
        &model,
        &FigureRequest {
            hold_depth: true,
            ..FigureRequest::new(20.0, 1500.0)
        },
    )
    .unwrap();
    let th = &held.turning_circle;
    assert!(th.level() && th.depth_held, "{th:?}");
    assert!(th.depth_change_m.abs() < LEVEL_TOLERANCE_M / 2.0, "{th:?}");
    assert!(th.depth_rate_mps.abs() < 0.01, "{th:?}");
    // The same turn in the horizontal, within a tenth of its diameter.
    let (d_fixed, d_held) = (tc.steady_diameter_m.unwrap(), th.steady_diameter_m.unwrap());
    assert!(
        (d_fixed - d_held).abs() < 0.1 * d_fixed,
        "{d_fixed} vs {d_held}"
    );
    // A vehicle without an autopilot cannot hold depth, and says so.
    let mut bare = model.clone();
    bare.spec.autopilot = None;
    let e = standard_figures_for(
        &bare,
        &FigureRequest {
            hold_depth: true,
            ..FigureRequest::new(20.0, 1500.0)
        },
    )
    .unwrap_err();
    assert!(e.contains("no [autopilot]"), "{e}");
}
