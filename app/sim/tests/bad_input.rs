//! Bad scenario and vehicle files: each gives a one-line error naming the file, the field (or
//! line) and what was expected.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::catalog::builtin_text;
use dynasim_sim::environment::Water;
use dynasim_sim::{Scenario, VehicleModel};
use std::path::Path;

fn scenario_error(text: &str) -> String {
    let e = Scenario::from_toml(Path::new("bad.toml"), text)
        .expect_err("must be rejected")
        .to_string();
    assert!(!e.contains('\n'), "one line: {e}");
    assert!(e.starts_with("bad.toml"), "names the file: {e}");
    e
}

fn vehicle_error(edit: impl Fn(&str) -> String) -> String {
    let text = edit(builtin_text("nps-auv-iii").unwrap());
    let e = VehicleModel::from_toml(Path::new("boat.toml"), &text, Water::default())
        .expect_err("must be rejected")
        .to_string();
    assert!(!e.contains('\n'), "one line: {e}");
    assert!(e.starts_with("boat.toml"), "names the file: {e}");
    e
}

const OK: &str = "vehicle = \"nps-auv\"\nduration_s = 10.0\n";

#[test]
fn the_good_scenario_is_accepted() {
    Scenario::from_toml(Path::new("ok.toml"), OK).unwrap();
}

#[test]
fn unknown_field_is_named_with_its_line() {
    let e = scenario_error("vehicle = \"nps-auv\"\nduration_s = 10.0\n[initial]\nspeed = 2.0\n");
    assert!(e.starts_with("bad.toml:4:1: unknown field `speed`"), "{e}");
    assert!(e.contains("u_mps"), "lists what is expected: {e}");
}

#[test]
fn wrong_type_is_named() {
    let e = scenario_error("vehicle = \"nps-auv\"\nduration_s = \"long\"\n");
    assert!(
        e.contains("bad.toml:2:") && e.contains("invalid type") && e.contains("f64"),
        "{e}"
    );
}

#[test]
fn non_positive_dt_is_rejected() {
    for dt in ["0.0", "-0.01"] {
        let e = scenario_error(&format!("{OK}dt_s = {dt}\n"));
        assert!(e.contains("dt_s: expected a number > 0"), "{e}");
    }
}

#[test]
fn nan_is_rejected_wherever_it_appears() {
    let e = scenario_error(&format!("{OK}[initial]\nu_mps = nan\n"));
    assert!(
        e.contains("initial.u_mps: expected a finite number, got NaN"),
        "{e}"
    );
    let e = scenario_error(&format!("{OK}[[commands]]\nat_s = 1.0\nrudder_deg = inf\n"));
    assert!(
        e.contains("commands[0].rudder_deg: expected a finite number"),
        "{e}"
    );
}

#[test]
fn missing_vehicle_lists_the_known_ones() {
    let e = scenario_error("vehicle = \"nps-auv-iv\"\nduration_s = 10.0\n");
    assert!(
        e.contains("no vehicle named `nps-auv-iv`") && e.contains("remus100"),
        "{e}"
    );
    let e = scenario_error("vehicle = \"no/such/file.toml\"\nduration_s = 10.0\n");
    assert!(e.contains("vehicle: no vehicle file at"), "{e}");
    let e = scenario_error("duration_s = 10.0\n");
    assert!(e.contains("missing field `vehicle`"), "{e}");
}

#[test]
fn contradictory_schedules_are_rejected() {
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 5.0\n[[commands]]\nat_s = 2.0\n"
    ));
    assert!(
        e.contains("commands[1].at_s: commands must be in time order"),
        "{e}"
    );
    let e = scenario_error(&format!("{OK}[[commands]]\nat_s = 50.0\n"));
    assert!(e.contains("after the end of the run"), "{e}");
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\nlateral_rpm = 100.0\n"
    ));
    assert!(
        e.contains("commands[0].lateral_rpm: vehicle `nps-auv` has no `lateral` actuator group"),
        "{e}"
    );
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\nfins_deg = {{ rudder_top = 3.0 }}\n"
    ));
    assert!(e.contains("commands[0].fins_deg.rudder_top: vehicle `nps-auv` has no fin named `rudder_top` (known: rudder, stern_plane"), "{e}");
}

#[test]
fn bad_casualties_are_rejected() {
    let e = scenario_error(&format!(
        "{OK}[[casualties]]\nactuator = \"rudder\"\nkind = \"jammed\"\nangle_deg = 30.0\n"
    ));
    assert!(
        e.contains("casualties[0].angle_deg: 30 deg is beyond the fin's limit of 20"),
        "{e}"
    );
    let e = scenario_error(&format!(
        "{OK}[[casualties]]\nactuator = \"rudder\"\nkind = \"reduced\"\neffectiveness = 1.5\n"
    ));
    assert!(
        e.contains("casualties[0].effectiveness: expected 0..=1"),
        "{e}"
    );
    let e = scenario_error(&format!(
        "{OK}[[casualties]]\nactuator = \"keel\"\nkind = \"failed\"\n"
    ));
    assert!(
        e.contains("casualties[0].actuator: `keel` is neither an actuator nor a group"),
        "{e}"
    );
    let e = scenario_error(&format!(
        "{OK}[[casualties]]\nactuator = \"rudder\"\nkind = \"melted\"\n"
    ));
    assert!(e.contains("unknown variant `melted`"), "{e}");
}

#[test]
fn varying_current_needs_its_time_constant() {
    let e = scenario_error(&format!(
        "{OK}[current]\nspeed_mps = 0.2\ndirection_deg = 0.0\nspeed_sigma_mps = 0.1\n"
    ));
    assert!(e.contains("current.time_constant_s"), "{e}");
    let e = scenario_error(&format!(
        "{OK}[current]\nspeed_mps = -0.2\ndirection_deg = 0.0\n"
    ));
    assert!(
        e.contains("current.speed_mps: expected a number >= 0"),
        "{e}"
    );
}

#[test]
fn negative_mass_is_rejected() {
    let e = vehicle_error(|t| t.replace("mass_kg = 175.54", "mass_kg = -175.54"));
    assert!(
        e.contains("boat.toml: mass.mass_kg: expected a number > 0, got -175.54"),
        "{e}"
    );
}

#[test]
fn misspelt_coefficient_table_field_is_rejected() {
    let e = vehicle_error(|t| t.replace("ixx_kgm2 = 3.36", "ixxx_kgm2 = 3.36"));
    assert!(e.contains("unknown field `ixxx_kgm2`"), "{e}");
}

#[test]
fn unknown_hydro_factor_and_added_mass_name_are_named() {
    let e = vehicle_error(|t| t.replace("\"u*v\" = -3.6415e-02", "\"u*vv\" = -3.6415e-02"));
    assert!(e.contains("hydro.Y.\"u*vv\": unknown factor `vv`"), "{e}");
    let e = vehicle_error(|t| t.replace("Xudot", "Xudott"));
    assert!(
        e.contains("added_mass.derivatives.Xudott: expected a name like Xudot"),
        "{e}"
    );
}

#[test]
fn prime_terms_must_be_of_degree_two() {
    let e = vehicle_error(|t| t.replace("\"u*v\" = -3.6415e-02", "\"u*u*v\" = -3.6415e-02"));
    assert!(e.contains("must be of degree 2 in velocity"), "{e}");
}

#[test]
fn strip_lists_must_match_the_stations() {
    let e = vehicle_error(|t| {
        t.replace(
            "height_m = 0.254\nwidth_m",
            "height_m = [0.254, 0.2]\nwidth_m",
        )
    });
    assert!(e.contains("crossflow.height_m: expected 10 values"), "{e}");
}

#[test]
fn group_naming_a_missing_actuator_is_rejected() {
    let e = vehicle_error(|t| {
        t.replace(
            "main = [\"screw_port\", \"screw_stbd\"]",
            "main = [\"screw_port\", \"screw_centre\"]",
        )
    });
    assert!(
        e.contains("groups.main: `screw_centre` is not an actuator"),
        "{e}"
    );
}

#[test]
fn zero_direction_vector_is_rejected() {
    let e = vehicle_error(|t| t.replacen("axis = [1.0, 0.0, 0.0]", "axis = [0.0, 0.0, 0.0]", 1));
    assert!(
        e.contains("propellers[0].axis: expected a non-zero direction vector"),
        "{e}"
    );
}

/// An added-mass pair that breaks the symmetry of M_RB + M_A is named with both halves.
#[test]
fn asymmetric_added_mass_is_rejected() {
    let e = vehicle_error(|t| t.replace("Nvdot = 4.3698e-04", "Nvdot = 5.0e-04"));
    assert!(
        e.contains("boat.toml: added_mass.derivatives: Yrdot and Nvdot must be equal (the mass matrix M_RB + M_A must be symmetric)"),
        "{e}"
    );
}

/// A centre of gravity a metre below the origin puts m·zG² = 175 kg·m² against an Ixx of
/// 3.36 kg·m²: the rigid body's inertia about its centre of gravity is no longer positive, and
/// M_RB + M_A is not positive definite although every diagonal entry is.
#[test]
fn mass_matrix_that_is_not_positive_definite_is_rejected() {
    let e = vehicle_error(|t| t.replace("cg_m = [0.0, 0.0, 0.0254]", "cg_m = [0.0, 0.0, 1.0]"));
    assert!(
        e.contains("boat.toml: added_mass: the mass matrix M_RB + M_A is not positive definite (Cholesky pivot 3 is"),
        "{e}"
    );
    // A positive Xudot is caught by the diagonal check, with its own message.
    let e = vehicle_error(|t| t.replace("Xudot = -2.7676e-03", "Xudot = 1.0"));
    assert!(
        e.contains("added_mass.derivatives: diagonal 0 of M_RB + M_A is"),
        "{e}"
    );
}

#[test]
fn coefficient_edits_in_commands_name_the_coefficient_and_the_reason() {
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\ncoefficients = {{ 'hydro.N.\"u*q\"' = 0.1 }}\n"
    ));
    assert!(
        e.contains("commands[0].coefficients.hydro.N.\"u*q\"") && e.contains("--keys"),
        "{e}"
    );
    // Added mass that makes the mass matrix lose positive definiteness.
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\ncoefficients = {{ 'added_mass.derivatives.Zwdot' = 1000.0 }}\n"
    ));
    assert!(
        e.contains("commands[0].coefficients.added_mass.derivatives.Zwdot: 1000 refused"),
        "{e}"
    );
}
