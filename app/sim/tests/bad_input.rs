//! Bad scenario and vehicle files: each gives a one-line error naming the file, the field (or
//! line) and what was expected.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::scenario_error;

use dynasim_sim::catalog::builtin_text;
use dynasim_sim::environment::Water;
use dynasim_sim::{Scenario, VehicleModel};
use std::path::Path;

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

/// A waypoint mission flown by `law`, with `extra` lines in its table.
fn law_mission(law: &str, extra: &str) -> String {
    let needs = match law {
        "spatial-tracking" if !extra.starts_with("s0_m") => "s0_m = 3.0\n",
        "spatial-tracking" | "cross-track" => "",
        _ if extra.starts_with("lookahead_m") || extra.starts_with("lookahead_min_m") => "",
        _ => "lookahead_m = 3.0\n",
    };
    format!(
        "vehicle = \"nps-auv-iii\"\nduration_s = 10.0\n[mission]\nkind = \"waypoints\"\n\
         law = \"{law}\"\nspeed_mps = 0.6\n{needs}{extra}\n\
         [[mission.waypoints]]\nx_m = 10.0\ny_m = 0.0\nz_m = 1.0\n\
         [[mission.waypoints]]\nx_m = 20.0\ny_m = 0.0\nz_m = 1.0\n"
    )
}

/// Every law-specific `[mission]` field given to a law that does not use it is an error naming
/// the field and the laws that use it (before, `ilos_ki` and the rest were silently ignored).
#[test]
fn a_field_of_another_guidance_law_is_named_with_the_laws_that_use_it() {
    let cases = [
        ("ilos_ki = 0.05", "los", "is used by law \"ilos\" only"),
        (
            "ilos_limit = 0.5",
            "ilos-borhaug",
            "is used by law \"ilos\" only",
        ),
        (
            "borhaug_kappa = 0.3",
            "ilos",
            "is used by law \"ilos-borhaug\" only",
        ),
        (
            "sideslip_compensation = false",
            "course-los",
            "is used by law \"los\" only",
        ),
        (
            "s0_m = 4.0",
            "los",
            "is used by law \"spatial-tracking\" only",
        ),
        (
            "curvature_limit_per_m = 0.3",
            "cross-track",
            "is used by law \"spatial-tracking\" only",
        ),
        (
            "curvature_rate_limit_per_m_s = 0.6",
            "ilos",
            "is used by law \"spatial-tracking\" only",
        ),
        (
            "limiters = false",
            "los",
            "is used by law \"spatial-tracking\" only",
        ),
        (
            "cross_track_gains = [1.0, 5.07, 0.75]",
            "spatial-tracking",
            "is used by law \"cross-track\" only",
        ),
        (
            "cross_track_min_speed_mps = 0.1",
            "los",
            "is used by law \"cross-track\" only",
        ),
        (
            "lookahead_m = 3.0",
            "spatial-tracking",
            "is used by law \"los\", \"ilos\", \"ilos-borhaug\" or \"course-los\" only",
        ),
        (
            "lookahead_min_m = 1.0\nlookahead_max_m = 4.0\nlookahead_gamma_per_m2 = 0.1",
            "cross-track",
            "is used by law \"los\", \"ilos\", \"ilos-borhaug\" or \"course-los\" only",
        ),
        (
            "vertical = \"los\"\nvertical_lookahead_m = 2.0",
            "spatial-tracking",
            "is used by law \"los\", \"ilos\", \"ilos-borhaug\" or \"course-los\" only",
        ),
        (
            "aoa_compensation = false",
            "cross-track",
            "is used by law \"los\", \"ilos\", \"ilos-borhaug\" or \"course-los\" only",
        ),
    ];
    for (line, law, expected) in cases {
        let field = line.split(' ').next().unwrap();
        let e = scenario_error(&law_mission(law, line));
        assert!(
            e.contains(&format!(
                "mission.{field}: {expected}; law \"{law}\" does not use it"
            )),
            "{line} with {law}: {e}"
        );
        // The same field with a law that uses it is accepted (the angle-of-attack switch
        // with the vertical LOS it belongs to).
        let user = expected.split('"').nth(1).unwrap();
        let ok_line = match field {
            "aoa_compensation" => format!("vertical = \"los\"\nvertical_lookahead_m = 2.0\n{line}"),
            _ => line.to_string(),
        };
        Scenario::from_toml(Path::new("ok.toml"), &law_mission(user, &ok_line))
            .unwrap_or_else(|e| panic!("{line} with {user}: {e}"));
    }
    // The same holds for a mission started by a command, named by the command's field.
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\nmission_start = {{ kind = \"box\", speed_mps = 0.4, depth_m = 1.0, ilos_ki = 0.05 }}\n"
    ));
    assert!(
        e.contains("commands[0].mission_start.ilos_ki: is used by law \"ilos\" only"),
        "{e}"
    );
}

/// A mission of `kind` at 0.6 m/s with `extra` lines in its table (and the waypoints or rays
/// the kind needs).
fn kind_mission(kind: &str, extra: &str) -> String {
    let body = match kind {
        "waypoints" => {
            "[[mission.waypoints]]\nx_m = 10.0\ny_m = 0.0\nz_m = 1.0\n\
                        [[mission.waypoints]]\nx_m = 20.0\ny_m = 0.0\nz_m = 1.0\n"
        }
        "rays" => {
            "[[mission.rays]]\nkind = \"half-line\"\nx_m = 10.0\ny_m = 0.0\nz_m = 1.0\n\
                   course_deg = 0.0\nlength_m = 20.0\n"
        }
        _ => "",
    };
    format!(
        "vehicle = \"nps-auv-iii\"\nduration_s = 10.0\nterrain = \"pool\"\n[mission]\n\
         kind = \"{kind}\"\nspeed_mps = 0.6\nlookahead_m = 3.0\n{extra}\n{body}"
    )
}

/// Every kind-specific `[mission]` field given to a kind that does not use it is an error
/// naming the field and the kinds that use it (before, `path`, `leg_from_start` and `repeat`
/// on a pattern or rays, `pattern_scale` off a pattern and `loiter_clockwise` without a loiter
/// were silently ignored).
#[test]
fn a_field_of_another_mission_kind_is_named_with_the_kinds_that_use_it() {
    let waypoints_only = "is used by a \"waypoints\" mission only";
    let patterns_only = "is used by a \"box\" or \"snake\" or \"figure8\" mission only";
    let cases = [
        (
            "path = { method = \"clothoid\" }",
            "box",
            waypoints_only,
            "waypoints",
        ),
        (
            "leg_from_start = false",
            "snake",
            waypoints_only,
            "waypoints",
        ),
        ("leg_from_start = true", "rays", waypoints_only, "waypoints"),
        ("repeat = true", "figure8", waypoints_only, "waypoints"),
        ("repeat = false", "rays", waypoints_only, "waypoints"),
        ("loiter_radius_m = 5.0", "rays", waypoints_only, "waypoints"),
        ("pattern_scale = 2.0", "waypoints", patterns_only, "box"),
        ("pattern_scale = 2.0", "rays", patterns_only, "snake"),
        ("depth_m = 1.0", "rays", patterns_only, "figure8"),
    ];
    for (line, kind, expected, user) in cases {
        let field = line.split(' ').next().unwrap();
        let e = scenario_error(&kind_mission(kind, line));
        assert!(
            e.contains(&format!(
                "mission.{field}: {expected}; a \"{kind}\" mission does not use it"
            )),
            "{line} on {kind}: {e}"
        );
        Scenario::from_toml(Path::new("ok.toml"), &kind_mission(user, line))
            .unwrap_or_else(|e| panic!("{line} on {user}: {e}"));
    }
    // Which way to loiter needs a loiter.
    let e = scenario_error(&kind_mission("waypoints", "loiter_clockwise = false"));
    assert!(
        e.contains("mission.loiter_clockwise: says which way to loiter, but no loiter_radius_m"),
        "{e}"
    );
    Scenario::from_toml(
        Path::new("ok.toml"),
        &kind_mission(
            "waypoints",
            "loiter_radius_m = 5.0\nloiter_clockwise = false",
        ),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // The pattern's and the waypoints' own reasons stay.
    let e = scenario_error(&kind_mission("box", "loiter_radius_m = 5.0"));
    assert!(
        e.contains("a repeating pattern has no end to loiter at"),
        "{e}"
    );
    let e = scenario_error(&kind_mission("waypoints", "depth_m = 1.0"));
    assert!(e.contains("gives the depth of each waypoint"), "{e}");
}

/// The vertical LOS fields need vertical LOS; γ needs the time-varying lookahead.
#[test]
fn fields_of_an_unused_part_of_a_law_are_named() {
    for line in ["vertical_lookahead_m = 2.0", "aoa_compensation = true"] {
        let e = scenario_error(&law_mission("los", line));
        let field = line.split(' ').next().unwrap();
        assert!(
            e.contains(&format!(
                "mission.{field}: is used by vertical LOS only; give vertical = \"los\""
            )),
            "{e}"
        );
    }
    let e = scenario_error(&law_mission("ilos", "lookahead_gamma_per_m2 = 0.1"));
    assert!(
        e.contains("mission.lookahead_gamma_per_m2: is used by the time-varying lookahead only"),
        "{e}"
    );
    let e = scenario_error(&law_mission(
        "ilos",
        "lookahead_min_m = 1.0\nlookahead_max_m = 4.0",
    ));
    assert!(
        e.contains("mission.lookahead_gamma_per_m2: the time-varying lookahead needs"),
        "{e}"
    );
    Scenario::from_toml(
        Path::new("ok.toml"),
        &law_mission(
            "los",
            "vertical = \"los\"\nvertical_lookahead_m = 2.0\naoa_compensation = false",
        ),
    )
    .unwrap();
}

/// A Dubins path needs horizontal legs: from the origin (where the scenario is checked when
/// it gives no start) the first leg slopes, but from (9.2, 17.92, 1.145), the NPS pool's
/// default start, the first waypoint lies straight below. Moving the start checks the mission
/// again: before, the run flew with no mission at all.
#[test]
fn a_mission_that_does_not_fit_from_a_moved_start_is_an_error() {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 10.0\n[mission]\nkind = \"waypoints\"\n\
                law = \"los\"\nspeed_mps = 0.6\nlookahead_m = 2.0\n[mission.path]\nmethod = \"dubins\"\n\
                radius_m = 4.0\n[[mission.waypoints]]\nx_m = 9.2\ny_m = 17.92\nz_m = 2.0\n\
                [[mission.waypoints]]\nx_m = 9.2\ny_m = 28.0\nz_m = 2.0\n";
    let mut s = Scenario::from_toml(Path::new("pool.toml"), text).unwrap();
    let pool_start = glam::DVec3::new(9.2, 17.92, 1.145);
    let e = s.start_at(pool_start, 90.0).unwrap_err().to_string();
    assert!(!e.contains('\n'), "{e}");
    assert!(
        e.starts_with("pool.toml: mission.path:")
            && e.contains("(flown from (9.20, 17.92, 1.15) m NED, the terrain's default start"),
        "{e}"
    );
    assert_eq!(
        s.initial_state.position_ned_m,
        glam::DVec3::ZERO,
        "left where it was"
    );
    // The same mission started by a command is checked from the new start too.
    let cmd = text
        .replace(
            "[mission]",
            "[[commands]]\nat_s = 1.0\n[commands.mission_start]",
        )
        .replace("[mission.path]", "[commands.mission_start.path]")
        .replace(
            "[[mission.waypoints]]",
            "[[commands.mission_start.waypoints]]",
        );
    let mut s = Scenario::from_toml(Path::new("pool.toml"), &cmd).unwrap();
    let e = s.start_at(pool_start, 90.0).unwrap_err().to_string();
    assert!(e.contains("commands[0].mission_start.path:"), "{e}");
    // A start it fits from is taken.
    let mut s = Scenario::from_toml(Path::new("pool.toml"), text).unwrap();
    s.start_at(glam::DVec3::new(9.2, 4.0, 1.0), 90.0).unwrap();
    assert_eq!(
        s.initial_state.position_ned_m,
        glam::DVec3::new(9.2, 4.0, 1.0)
    );
}

/// A start faster than the step guard allows is refused when the file is read, not at the
/// first step.
#[test]
fn an_initial_velocity_beyond_the_step_guard_is_named() {
    let e = scenario_error(&format!("{OK}[initial]\nu_mps = 60.0\n"));
    assert!(
        e.contains("initial.u_mps: 60 m/s is beyond the step guard's bound of ±50 m/s"),
        "{e}"
    );
    let e = scenario_error(&format!("{OK}[initial]\nr_degps = -1200.0\n"));
    assert!(
        e.contains("initial.r_degps: -1200 deg/s is beyond the step guard's bound of ±1146 deg/s"),
        "{e}"
    );
}

/// The step-count limit: 1e9 steps is the most a scenario may take.
#[test]
fn a_run_of_more_steps_than_the_limit_is_refused_with_the_count() {
    let e = scenario_error("vehicle = \"nps-auv\"\nduration_s = 20000000.0\n");
    assert!(
        e.contains(
            "duration_s: 20000000 s at dt_s = 0.01 s is 2.000e9 steps, above the limit of 1e9"
        ),
        "{e}"
    );
    Scenario::from_toml(
        Path::new("ok.toml"),
        "vehicle = \"nps-auv\"\nduration_s = 10000000.0\n",
    )
    .unwrap();
}

/// Extreme but finite (issue: hostile inputs): a start with the screws faster than they can
/// turn is refused with the limit, not accepted and logged at 1e308 rpm.
#[test]
fn an_initial_rpm_beyond_the_screws_limit_is_refused_naming_it() {
    for rpm in ["1e308", "-1e6"] {
        let e = scenario_error(&format!("{OK}[initial]\nrpm = {rpm}\n"));
        assert!(
            e.contains("initial.rpm: ") && e.contains("beyond the main screws' limit of ±"),
            "{e}"
        );
    }
    // Within the limit it starts.
    let text = format!("{OK}[initial]\nrpm = 1000.0\n");
    assert!(dynasim_sim::Scenario::from_toml(std::path::Path::new("ok.toml"), &text).is_ok());
}

/// Estimates that are wrong (hostile inputs): cells holding denormal numbers print as about
/// 320 characters each, 16 times the estimate's 20 bytes a cell, so a log the estimate let
/// through wrote many times its limit. The log is bounded by the bytes it writes: the row that
/// would pass the limit is refused, and what was written ends at the row before.
#[test]
fn the_csv_log_is_bounded_by_what_it_writes_not_by_its_estimate() {
    use dynasim_sim::csv_log::CsvLog;
    use dynasim_sim::scenario_run::ScenarioRun;
    let text = "vehicle = \"nps-auv\"\nduration_s = 10.0\n[initial]\nx_m = 5e-324\n\
                y_m = -5e-324\nroll_deg = 5e-324\nyaw_deg = 5e-324\nv_mps = 5e-324\n\
                w_mps = -5e-324\np_degps = 5e-324\nq_degps = 5e-324\nr_degps = 5e-324\n";
    let s = Scenario::from_toml(Path::new("denormal.toml"), text).unwrap();
    let mut run = ScenarioRun::new(&s);
    const LIMIT: u64 = 20_000;
    let mut csv = CsvLog::new(Vec::new(), &run).unwrap().with_limit(LIMIT);
    let header = csv.bytes();
    let refused = loop {
        match csv.record(&run) {
            Ok(()) => run.step().unwrap(),
            Err(e) => break e,
        }
        assert!(csv.rows() < 10_000, "never refused");
    };
    assert_eq!(
        refused.kind(),
        std::io::ErrorKind::FileTooLarge,
        "{refused}"
    );
    assert!(
        refused.to_string().contains("limit of 20000 bytes"),
        "{refused}"
    );
    let written = csv.bytes();
    let rows = csv.rows();
    let out = csv.into_inner();
    assert_eq!(out.len() as u64, written);
    assert!(written <= LIMIT && out.ends_with(b"\n"));
    // The denormal cells are long: the rows are far longer than 20 bytes a cell.
    let columns = dynasim_sim::csv_log::columns(&run).len() as u64;
    // The denormal cells are long: the first row alone passes the estimate's 20 bytes a cell.
    let first_row = out.split(|&b| b == b'\n').nth(1).unwrap().len() as u64;
    assert!(
        first_row > 20 * columns,
        "{first_row} bytes against {} estimated",
        20 * columns
    );
    assert!(rows > 1 && written - header >= rows * 100);
}

/// `[navigation]`: every sensor's fields checked, each error naming the dotted field and what
/// was expected.
#[test]
fn bad_navigation_fields_are_named() {
    let base = "vehicle = \"remus100\"\nduration_s = 10.0\n";
    for (table, expected) in [
        (
            "[navigation.usbl]\nrefresh_s = 0.0\n",
            "navigation.usbl.refresh_s: expected 0.01..=3600 s, got 0",
        ),
        (
            "[navigation.dvl]\nmin_altitude_m = 50.0\nmax_altitude_m = 10.0\n",
            "navigation.dvl.max_altitude_m: expected 50..=6000 m, got 10",
        ),
        (
            "[navigation.imu]\naccel_bias_mg = -1.0\n",
            "navigation.imu.accel_bias_mg: expected 0..=100 mg, got -1",
        ),
        (
            "[navigation.usbl]\nmax_range_m = 20000.0\n",
            "navigation.usbl.max_range_m: a fix from 20000 m arrives 40.0 s late",
        ),
        (
            "[navigation.compass]\nnoise_deg = nan\n",
            "navigation.compass.noise_deg",
        ),
        (
            "[navigation.gps]\nrate_hz = 1e9\n",
            "navigation.gps.rate_hz",
        ),
        ("[navigation]\nfilter = \"ukf\"\n", "unknown variant `ukf`"),
        ("[navigation.imu]\nbias = 1.0\n", "unknown field `bias`"),
    ] {
        let e = scenario_error(&format!("{base}{table}"));
        assert!(e.contains(expected), "{table}: {e}");
    }
}

/// A study's `[navigation]` is a scenario's table: the realistic USBL's fields need the
/// Kalman filter, the refresh and the transceiver are the study's, it has no terrain; a
/// scenario asks for a `[recovery]` before the reset rule, the reset table for the rule.
#[test]
fn a_study_and_a_scenario_share_the_navigation_table_and_its_rules() {
    use dynasim_sim::recovery::study::Study;
    let text =
        "name = \"s\"\nvehicle = \"remus100\"\nseed = 1\nruns_per_cell = 1\nrefresh_s = [1.0]\n\
                platform_speed_kn = [1.0]\nradius_m = [inf]\n[navigation]\n";
    let study_error = |extra: &str| {
        Study::from_toml(Path::new("s.toml"), &format!("{text}{extra}"))
            .unwrap_err()
            .to_string()
    };
    for (extra, expected) in [
        (
            "[navigation.usbl]\nlatency = true\n",
            "navigation.usbl.latency",
        ),
        (
            "[navigation.usbl]\nrange_fraction = 0.01\n",
            "need filter = \"ekf\"",
        ),
        (
            "filter = \"ekf\"\n[navigation.usbl]\nrefresh_s = 2.0\n",
            "refresh_s list sets it",
        ),
        (
            "filter = \"ekf\"\n[navigation.usbl]\ntransceiver_ned_m = [0.0, 0.0, 0.0]\n",
            "rides on the platform",
        ),
        (
            "filter = \"ekf\"\n[navigation.terrain_matching]\n",
            "no terrain",
        ),
        ("[navigation.dvl]\n", "the IMU and the USBL's fixes only"),
        (
            "filter = \"ekf\"\n[navigation.reset]\n",
            "it needs filter = \"reset\"",
        ),
        (
            "[navigation.reset]\nattitude_deg = -1.0\n",
            "navigation.reset.attitude_deg",
        ),
        (
            "[navigation.usbl]\nlatency = 3\n",
            "navigation.usbl.latency: invalid type",
        ),
    ] {
        let e = study_error(extra);
        assert!(e.contains(expected), "{extra}: {e}");
    }
    // The realistic USBL and any other sensor on the Kalman filter; the study's figures
    // where left out.
    let ok = Study::from_toml(
        Path::new("s.toml"),
        &format!(
            "{text}filter = \"ekf\"\n[navigation.usbl]\nlatency = true\nrange_fraction = 0.002\n\
             [navigation.dvl]\n[navigation.depth]\n"
        ),
    )
    .unwrap();
    let n = ok.spec.navigation;
    let u = n.usbl.unwrap();
    assert!(u.latency && u.range_fraction == 0.002);
    assert_eq!(
        u.min_error_m, 0.01,
        "the study's figure, not a scenario's 0.05 m"
    );
    assert!(n.dvl.is_some() && n.depth.is_some() && n.reset.is_none());
    // A scenario: the reset rule needs a [recovery]; its table needs the rule.
    let base = "vehicle = \"remus100\"\nduration_s = 10.0\n[navigation]\n";
    let e = scenario_error(&format!("{base}filter = \"reset\"\n"));
    assert!(
        e.contains("navigation.filter") && e.contains("[recovery]"),
        "{e}"
    );
    let e = scenario_error(&format!("{base}[navigation.reset]\n"));
    assert!(e.contains("navigation.reset"), "{e}");
}
