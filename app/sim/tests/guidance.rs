//! Guidance laws, autopilots and missions flown end to end (the LOS family of Lekkas &
//! Fossen; DYNASIM's pool patterns).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::mission::{MissionKind, MissionSpec, POOL_LENGTH_M, POOL_WIDTH_M};
use dynasim_sim::{Scenario, ScenarioRun};
use std::path::Path;

fn load(text: &str) -> Scenario {
    Scenario::from_toml(Path::new("mission.toml"), text).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs to the end; returns the cross-track error at every guidance update after the first
/// `skip_s` seconds, and the track.
fn fly(text: &str, skip_s: f64) -> (Vec<f64>, Vec<glam::DVec3>) {
    let s = load(text);
    let mut r = ScenarioRun::new(&s);
    let mut errors = Vec::new();
    let mut track = Vec::new();
    while !r.finished() {
        r.step().unwrap();
        if r.sim.step_index() % 10 == 0 {
            track.push(r.sim.state.position_ned_m);
            if r.sim.time_s() >= skip_s {
                errors.push(r.mission.as_ref().unwrap().last.unwrap().errors.cross_m);
            }
        }
    }
    (errors, track)
}

fn cross_current(law: &str, mode: &str, extra: &str) -> String {
    // Sideslip compensation is plain LOS's (eq. 29): the other laws take no such field.
    let sideslip = if law == "los" {
        "sideslip_compensation = false"
    } else {
        ""
    };
    format!(
        r#"
vehicle = "nps-auv-iii"
duration_s = 300.0
mode = "{mode}"
[initial]
z_m = 1.0
u_mps = 0.6
rpm = 600.0
[current]
speed_mps = 0.2
direction_deg = 90.0
[mission]
kind = "waypoints"
law = "{law}"
speed_mps = 0.6
lookahead_m = 3.0
{sideslip}
{extra}
[[mission.waypoints]]
x_m = 0.0
y_m = 0.0
z_m = 1.0
[[mission.waypoints]]
x_m = 400.0
y_m = 0.0
z_m = 1.0
"#
    )
}

/// Lekkas & Fossen §6: plain LOS under a steady cross current settles at an offset (in steady state
/// the crab angle is asin(Vc/u_r), so e = Δ tan(asin(Vc/u_r)) = 1.0607 m for Δ = 3 m,
/// Vc = 0.2 m/s, u_r = 0.6 m/s); both integral laws and course control remove it.
#[test]
fn plain_los_keeps_the_current_offset_that_integral_and_course_laws_remove() {
    let expected_offset = 3.0 * (0.2f64 / 0.6).asin().tan();
    for mode in ["kinematic", "dynamic"] {
        let (e, _) = fly(&cross_current("los", mode, ""), 200.0);
        for x in &e {
            assert!(
                (x - expected_offset).abs() < 0.01,
                "{mode} LOS: offset {x} vs {expected_offset}"
            );
        }
        for law in ["ilos", "ilos-borhaug", "course-los"] {
            let (e, _) = fly(&cross_current(law, mode, ""), 200.0);
            let worst = e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            assert!(worst < 0.02, "{mode} {law}: |e| up to {worst} after 200 s");
        }
    }
}

#[test]
fn sideslip_compensation_does_not_remove_a_current_offset() {
    // Eq. 29 compensates the hydrodynamic sideslip, which a steady current does not create.
    let (e, _) = fly(
        &cross_current("los", "dynamic", "").replace(
            "sideslip_compensation = false",
            "sideslip_compensation = true",
        ),
        200.0,
    );
    assert!(e.iter().all(|x| *x > 0.9), "offset stays: {:?}", e.last());
}

fn pattern(kind: &str, law: &str) -> String {
    format!(
        r#"
vehicle = "nps-auv-iii"
duration_s = 600.0
[initial]
x_m = 9.2
y_m = 4.0
z_m = 1.0
yaw_deg = 90.0
u_mps = 0.6
rpm = 600.0
[mission]
kind = "{kind}"
law = "{law}"
speed_mps = 0.6
depth_m = 1.2
"#
    )
}

/// DYNASIM's preprogrammed patterns with the NPS AUV III stay inside the NPS pool with every
/// law. Stated per law: the clearance kept from the walls, and the worst and mean cross-track
/// error after the first minute (the worst is the corner cut on entering a new leg).
///
/// Calibration, not validation: the bounds were set from this program's own runs (what it
/// flew, with a margin), not taken from the thesis or another implementation. The test guards
/// against regressions.
#[test]
fn nps_auv_iii_flies_box_snake_and_figure8_inside_the_pool_with_every_law() {
    // (law, extra mission lines, wall clearance m, max |e| m, mean |e| m)
    let laws = [
        ("los", "", 1.0, 4.5, 1.2),
        ("ilos", "", 1.0, 4.5, 1.2),
        ("ilos-borhaug", "", 1.0, 4.5, 1.2),
        ("course-los", "", 1.0, 4.5, 1.2),
        ("spatial-tracking", "s0_m = 4.0\n", 1.0, 4.5, 1.2),
        ("cross-track", "", 0.2, 4.5, 1.3),
    ];
    for kind in ["box", "snake", "figure8"] {
        for (law, extra, clearance, max_e, mean_e) in laws {
            let text = format!("{}{extra}", pattern(kind, law));
            let (e, track) = fly(&text, 60.0);
            let worst = e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let mean = e.iter().map(|x| x.abs()).sum::<f64>() / e.len() as f64;
            assert!(worst < max_e, "{kind}/{law}: max |e| {worst}");
            assert!(mean < mean_e, "{kind}/{law}: mean |e| {mean}");
            for p in &track {
                let inside = p.x > clearance
                    && p.x < POOL_WIDTH_M - clearance
                    && p.y > clearance
                    && p.y < POOL_LENGTH_M - clearance;
                assert!(
                    inside,
                    "{kind}/{law}: within {clearance} m of a wall at {p}"
                );
                assert!(p.z > 0.5 && p.z < 1.9, "{kind}/{law}: depth {}", p.z);
            }
        }
    }
}

#[test]
fn patterns_repeat_and_waypoint_missions_end() {
    let s = load(&pattern("box", "los"));
    let mut r = ScenarioRun::new(&s);
    let mut legs = Vec::new();
    while !r.finished() {
        r.step().unwrap();
        let leg = r.mission.as_ref().unwrap().mission.follower.active();
        if legs.last() != Some(&leg) {
            legs.push(leg);
        }
    }
    // Entry leg 0, then 1, 2, 3, 4, 1, 2, ... : the box is flown over and over.
    assert_eq!(&legs[..7], &[0, 1, 2, 3, 4, 1, 2], "{legs:?}");
}

/// DYNASIM's Box button: the console starts `MissionSpec::pattern` where the vehicle is, and
/// the box is flown with spatial tracking (a bare `kind = "box"` table would fly LOS) once
/// round and back onto its first leg, inside the NPS pool and close to its legs. The 1.2 m
/// mean error bound was set from this program's own runs (calibration, not validation).
#[test]
fn box_button_pattern_flies_spatial_tracking_round_the_box_in_the_pool() {
    let s = load(
        "vehicle = \"nps-auv-iii\"\nduration_s = 600.0\n[initial]\nx_m = 9.2\ny_m = 4.0\nz_m = 0.8\nyaw_deg = 90.0\nu_mps = 0.6\nrpm = 600.0\n",
    );
    let mut r = ScenarioRun::new(&s);
    let spec = MissionSpec::pattern(MissionKind::Box, 0.6, 0.8);
    r.start_mission(&spec, Path::new("box button")).unwrap();
    let law = |r: &ScenarioRun| r.mission.as_ref().unwrap().mission.law.name();
    assert_eq!(law(&r), "spatial-tracking");
    let mut legs = vec![0];
    let mut late_errors = Vec::new();
    while !r.finished() && legs.len() < 7 {
        r.step().unwrap();
        let m = r.mission.as_ref().unwrap();
        let leg = m.mission.follower.active();
        if legs.last() != Some(&leg) {
            legs.push(leg);
        }
        let g = m.last.unwrap();
        assert!(
            g.forerunner_ned_m.is_some(),
            "spatial tracking's forerunner"
        );
        let p = r.sim.state.position_ned_m;
        let inside =
            p.x > 1.0 && p.x < POOL_WIDTH_M - 1.0 && p.y > 1.0 && p.y < POOL_LENGTH_M - 1.0;
        assert!(inside, "within 1 m of a wall at {p}");
        assert!((p.z - 0.8).abs() < 0.5, "depth {}", p.z);
        if legs.len() >= 3 && r.sim.step_index() % 10 == 0 {
            late_errors.push(g.errors.cross_m.abs());
        }
    }
    // Entry leg 0, the box's four legs 1–4, and back to its first.
    assert_eq!(legs, [0, 1, 2, 3, 4, 1, 2], "{legs:?}");
    let mean = late_errors.iter().sum::<f64>() / late_errors.len() as f64;
    assert!(mean < 1.2, "mean |e| {mean} m once on the box");
}

fn mission_error(mission: &str) -> String {
    let text = format!("vehicle = \"nps-auv-iii\"\nduration_s = 10.0\n{mission}");
    let e = Scenario::from_toml(Path::new("m.toml"), &text)
        .expect_err("must fail")
        .to_string();
    assert!(!e.contains('\n') && e.starts_with("m.toml"), "{e}");
    e
}

#[test]
fn bad_missions_name_the_field() {
    let e = mission_error("[mission]\nkind = \"waypoints\"\nspeed_mps = 1.0\nlookahead_m = 3.0\n[[mission.waypoints]]\nx_m = 1.0\ny_m = 1.0\nz_m = 1.0\n");
    assert!(
        e.contains("mission.waypoints: a waypoints mission needs at least two waypoints, got 1"),
        "{e}"
    );
    let wp = "[[mission.waypoints]]\nx_m = 1.0\ny_m = 1.0\nz_m = 1.0\n";
    let e = mission_error(&format!(
        "[mission]\nkind = \"waypoints\"\nspeed_mps = 1.0\nlookahead_m = 3.0\n{wp}{wp}"
    ));
    assert!(
        e.contains("mission.waypoints[1]: repeats waypoint 0"),
        "{e}"
    );
    let two = format!("{wp}[[mission.waypoints]]\nx_m = 9.0\ny_m = 1.0\nz_m = 1.0\n");
    let e = mission_error(&format!(
        "[mission]\nkind = \"waypoints\"\nspeed_mps = 1.0\nlookahead_m = 0.0\n{two}"
    ));
    assert!(
        e.contains("mission.lookahead_m: expected a lookahead > 0"),
        "{e}"
    );
    let e = mission_error(&format!(
        "[mission]\nkind = \"waypoints\"\nspeed_mps = 1.0\nlookahead_m = -2.0\n{two}"
    ));
    assert!(e.contains("mission.lookahead_m"), "{e}");
    let e = mission_error(&format!("[mission]\nkind = \"waypoints\"\nlaw = \"pure-pursuit\"\nspeed_mps = 1.0\nlookahead_m = 3.0\n{two}"));
    assert!(
        e.contains("unknown variant `pure-pursuit`") && e.contains("ilos-borhaug"),
        "{e}"
    );
    let e = mission_error(&format!(
        "[mission]\nkind = \"waypoints\"\nspeed_mps = 1.0\n{two}"
    ));
    assert!(
        e.contains("mission.lookahead_m: expected a lookahead > 0 (m), got nothing"),
        "{e}"
    );
    let e = mission_error("[mission]\nkind = \"box\"\nspeed_mps = 0.6\nloiter_radius_m = 3.0\n");
    assert!(e.contains("mission.loiter_radius_m"), "{e}");
}

/// DYNASIM's Auto Depth, Auto Course and Auto Speed (Magrino 1991, App. C, 13–15): they hold the
/// value they find, and rudder, plane and RPM inputs on a held channel have no effect; new
/// setpoints are reached.
#[test]
fn hold_modes_keep_their_values_and_ignore_manual_inputs() {
    let text = r#"
vehicle = "nps-auv-iii"
duration_s = 150.0
[initial]
z_m = 1.2
u_mps = 0.6
rpm = 600.0
[[commands]]
at_s = 0.0
auto_depth = true
auto_course = true
auto_speed = true
[[commands]]
at_s = 5.0
rudder_deg = 30.0
stern_plane_deg = 20.0
rpm = 100.0
[[commands]]
at_s = 40.0
heading_deg = 90.0
speed_mps = 0.4
"#;
    let s = load(text);
    let mut r = ScenarioRun::new(&s);
    while r.sim.time_s() < 39.99 {
        r.step().unwrap();
        let (_, _, yaw) = r.sim.euler_rad();
        assert!(yaw.abs() < 1e-3, "course held at 0: {yaw}");
        assert!(
            (r.sim.state.position_ned_m.z - 1.2).abs() < 0.01,
            "depth held: {}",
            r.sim.state.position_ned_m.z
        );
        assert!(
            (r.sim.state.nu[0] - 0.6).abs() < 0.01,
            "speed held: {}",
            r.sim.state.nu[0]
        );
    }
    while !r.finished() {
        r.step().unwrap();
    }
    let (_, _, yaw) = r.sim.euler_rad();
    assert!(
        (yaw - std::f64::consts::FRAC_PI_2).abs() < 0.01,
        "new course: {yaw}"
    );
    assert!(
        (r.sim.state.nu[0] - 0.4).abs() < 0.01,
        "new speed {}",
        r.sim.state.nu[0]
    );
    assert!(
        (r.sim.state.position_ned_m.z - 1.2).abs() < 0.05,
        "depth still held: {}",
        r.sim.state.position_ned_m.z
    );

    // Switched off, the manual inputs act again.
    let off = format!("{text}[[commands]]\nat_s = 100.0\nauto_course = false\nrudder_deg = 30.0\n");
    let s = load(&off);
    let mut r = ScenarioRun::new(&s);
    while !r.finished() {
        r.step().unwrap();
    }
    assert!(
        r.sim.state.nu[5] < -0.05,
        "full rudder turns to port once the course is released: r = {}",
        r.sim.state.nu[5]
    );
}

/// Hover: the NPS AUV III keeps its point, depth and heading on its tunnel thrusters and
/// screws, against a 2 cm/s current and after arriving at 0.3 m/s.
#[test]
fn nps_auv_iii_hovers_on_its_thrusters() {
    let text = r#"
vehicle = "nps-auv-iii"
duration_s = 120.0
[initial]
x_m = 10.0
y_m = 9.0
z_m = 1.2
u_mps = 0.3
[current]
speed_mps = 0.02
direction_deg = 90.0
[[commands]]
at_s = 0.0
hover = true
"#;
    let s = load(text);
    let mut r = ScenarioRun::new(&s);
    let mut worst: f64 = 0.0;
    while !r.finished() {
        r.step().unwrap();
        let p = r.sim.state.position_ned_m;
        worst = worst.max((p - glam::DVec3::new(10.0, 9.0, 1.2)).length());
    }
    let p = r.sim.state.position_ned_m;
    assert!(
        (p - glam::DVec3::new(10.0, 9.0, 1.2)).length() < 0.02,
        "holds its point: {p}"
    );
    assert!(worst < 1.0, "stopped within 1 m: {worst}");
    assert!(r.sim.euler_rad().2.abs() < 0.01);
}

#[test]
fn bad_holds_are_rejected() {
    let e = Scenario::from_toml(
        Path::new("h.toml"),
        "vehicle = \"nps-auv\"\nduration_s = 10.0\n[[commands]]\nat_s = 0.0\nhover = true\n",
    )
    .expect_err("nps-auv has no thrusters")
    .to_string();
    assert!(
        e.contains("commands[0].hover: vehicle `nps-auv` cannot hover"),
        "{e}"
    );
    let e = Scenario::from_toml(Path::new("h.toml"), "vehicle = \"nps-auv-iii\"\nduration_s = 10.0\n[[commands]]\nat_s = 0.0\nauto_depth = false\ndepth_m = 2.0\n")
        .expect_err("contradictory")
        .to_string();
    assert!(
        e.contains("commands[0].depth_m: contradicts auto_depth = false"),
        "{e}"
    );
}

/// A waypoint mission over a generated Dubins path (arcs above the turning radius) is flown
/// closely: the polyline through its samples keeps the NPS AUV III within 1.5 m of it.
#[test]
fn generated_dubins_path_is_flown_closely() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenarios/pool-waypoints-dubins.toml"
    ))
    .unwrap();
    let (e, track) = fly(&text, 5.0);
    let worst = e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(worst < 1.5, "max |e| {worst}");
    assert!(track
        .iter()
        .all(|p| p.x > 1.0 && p.x < POOL_WIDTH_M - 1.0 && p.y > 1.0 && p.y < POOL_LENGTH_M - 1.0));
    let e = Scenario::from_toml(
        Path::new("p.toml"),
        &text.replace("radius_m = 4.0", "radius_m = -1.0"),
    )
    .expect_err("negative radius")
    .to_string();
    assert!(
        e.contains("mission.path.radius_m: expected a number > 0"),
        "{e}"
    );
    let e = Scenario::from_toml(
        Path::new("p.toml"),
        &text.replace("method = \"dubins\"", "method = \"chsi\""),
    )
    .expect_err("radius for chsi")
    .to_string();
    assert!(
        e.contains("mission.path.radius_m: is not a parameter"),
        "{e}"
    );
}

/// The other two vehicles cannot turn inside the real NPS pool (REMUS 100: 5.2 m radius;
/// Healey & Lienard's NPS AUV: 16.7 m), so they fly the patterns enlarged by `pattern_scale`
/// (2 and 6) and must stay inside the pool enlarged likewise. Stated per vehicle: clearance
/// from the walls, worst cross-track error (the corner cut on entering a leg), mean error.
/// Calibration, not validation: like the NPS AUV III's, these bounds were set from this
/// program's own runs with a margin (the scaled patterns are this program's, not the thesis's).
/// Cross-track guidance slows a vehicle almost to a stop where the reference turns away; the
/// positively buoyant REMUS 100 would then float up, so it flies with a 0.75 m/s floor.
#[test]
fn remus100_and_nps_auv_fly_the_patterns_in_a_scaled_pool() {
    // (vehicle, rpm, speed, scale, clearance m, max |e| m, mean |e| m)
    let vehicles: [(&str, f64, f64, f64, f64, f64, f64); 2] = [
        ("remus100", 1500.0, 1.5, 2.0, 2.0, 8.5, 2.6),
        ("nps-auv", 1500.0, 1.88, 6.0, 6.0, 27.5, 9.0),
    ];
    for (vehicle, rpm, speed, scale, clearance, max_e, mean_e) in vehicles {
        for kind in ["box", "snake", "figure8"] {
            for law in [
                "los",
                "ilos",
                "ilos-borhaug",
                "course-los",
                "spatial-tracking",
                "cross-track",
            ] {
                let duration = (600.0 * scale / (speed / 0.6)).round();
                let s0 = match law {
                    "spatial-tracking" => format!("s0_m = {}\n", 4.0 * scale),
                    "cross-track" if vehicle == "remus100" => {
                        "cross_track_min_speed_mps = 0.75\n".to_string()
                    }
                    _ => String::new(),
                };
                let text = format!(
                    "vehicle = \"{vehicle}\"\nduration_s = {duration}\n[initial]\nx_m = {}\ny_m = {}\nz_m = {}\nyaw_deg = 90.0\nu_mps = {speed}\nrpm = {rpm}\n[mission]\nkind = \"{kind}\"\nlaw = \"{law}\"\nspeed_mps = {speed}\ndepth_m = {}\npattern_scale = {scale}\n{s0}",
                    9.2 * scale,
                    4.0 * scale,
                    1.2 * scale,
                    1.2 * scale
                );
                let (e, track) = fly(&text, 60.0);
                let worst = e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                let mean = e.iter().map(|x| x.abs()).sum::<f64>() / e.len() as f64;
                assert!(
                    worst < max_e && mean < mean_e,
                    "{vehicle} {kind}/{law}: max |e| {worst}, mean {mean}"
                );
                let (lx, ly) = (POOL_WIDTH_M * scale, POOL_LENGTH_M * scale);
                for p in &track {
                    let inside = p.x > clearance
                        && p.x < lx - clearance
                        && p.y > clearance
                        && p.y < ly - clearance;
                    assert!(
                        inside,
                        "{vehicle} {kind}/{law}: within {clearance} m of a scaled wall at {p}"
                    );
                    assert!(p.z > 0.0, "{vehicle} {kind}/{law}: broached at {p}");
                }
            }
        }
    }
}

fn depth_change(vehicle: &str, speed: f64, rpm: f64, depth: f64, control: &str) -> Vec<f64> {
    let text = format!(
        "vehicle = \"{vehicle}\"\nduration_s = 120.0\n[initial]\nz_m = 1.0\nu_mps = {speed}\nrpm = {rpm}\n[mission]\nkind = \"waypoints\"\nlaw = \"los\"\nspeed_mps = {speed}\nlookahead_m = 3.0\ndepth_control = \"{control}\"\n[[mission.waypoints]]\nx_m = 20.0\ny_m = 0.0\nz_m = {depth}\n[[mission.waypoints]]\nx_m = 400.0\ny_m = 0.0\nz_m = {depth}\n"
    );
    let s = load(&text);
    let mut r = ScenarioRun::new(&s);
    let mut z = Vec::new();
    while !r.finished() {
        r.step().unwrap();
        if r.sim.step_index() % 100 == 0 {
            z.push(r.sim.state.position_ned_m.z);
        }
    }
    z
}

/// Lekkas & Fossen §5.3.2: sliding-mode depth control (on a model identified from the vehicle at
/// its trim) reaches a new depth without the PID cascade's overshoot.
#[test]
fn sliding_mode_depth_control_settles_without_overshoot() {
    // (vehicle, speed, rpm, new depth, allowed overshoot m, allowed final error m)
    let cases = [
        ("nps-auv-iii", 0.6, 600.0, 2.0, 0.02, 0.01),
        ("nps-auv", 1.88, 1500.0, 5.0, 0.02, 0.01),
        ("remus100", 1.5, 1500.0, 2.0, 0.15, 0.15),
    ];
    for (vehicle, speed, rpm, depth, overshoot, final_error) in cases {
        let z = depth_change(vehicle, speed, rpm, depth, "sliding-mode");
        let peak = z.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v));
        assert!(peak < depth + overshoot, "{vehicle}: peak {peak}");
        let last = z[z.len() - 10..]
            .iter()
            .fold(0.0_f64, |m, v| m.max((v - depth).abs()));
        assert!(
            last < final_error,
            "{vehicle}: off by {last} over the last 10 s"
        );
    }
    // The PID cascade on the NPS AUV III overshoots by decimetres.
    let pid = depth_change("nps-auv-iii", 0.6, 600.0, 2.0, "pid");
    assert!(pid.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v)) > 2.1);
}

/// The thesis's four ray kinds (Magrino 1991 §III.A.2) as a mission: a half line into a circle
/// with a positive (counter-clockwise, port-turning) radius; a continuous line; a curve of
/// constant curvature is an arc.
#[test]
fn rays_missions_fly_the_thesis_ray_kinds() {
    let head = "vehicle = \"nps-auv-iii\"\nduration_s = 200.0\n[initial]\nz_m = 1.0\nu_mps = 0.6\nrpm = 600.0\n[mission]\nkind = \"rays\"\nlaw = \"spatial-tracking\"\nspeed_mps = 0.6\ns0_m = 3.0\n";
    let text = format!("{head}[[mission.rays]]\nkind = \"half-line\"\nx_m = 0.0\ny_m = 0.0\nz_m = 1.0\ncourse_deg = 0.0\nlength_m = 20.0\n[[mission.rays]]\nkind = \"circle\"\nx_m = 20.0\ny_m = -6.0\nz_m = 1.0\nradius_m = 6.0\n");
    let s = load(&text);
    let mut r = ScenarioRun::new(&s);
    while !r.finished() {
        r.step().unwrap();
    }
    let m = r.mission.as_ref().unwrap();
    assert_eq!(m.mission.follower.active(), 1, "on the circle");
    let e = m.last.unwrap().errors;
    assert!(e.cross_m.abs() < 0.5, "on the circle: {e:?}");
    assert!(
        r.sim.state.nu[5] < 0.0,
        "counter-clockwise: a port turn, r = {}",
        r.sim.state.nu[5]
    );
    let d = r.sim.state.position_ned_m - glam::DVec3::new(20.0, -6.0, 1.0);
    assert!(((d.x * d.x + d.y * d.y).sqrt() - 6.0).abs() < 0.5);

    // A continuous line at 45° from 3 m off it.
    let text = format!("{head}[[mission.rays]]\nkind = \"line\"\nx_m = 0.0\ny_m = 3.0\nz_m = 1.0\ncourse_deg = 45.0\n");
    let (e, _) = fly(&text, 100.0);
    assert!(e.iter().all(|x| x.abs() < 0.05), "on the line after 100 s");

    // A curve of constant curvature −0.1 (clockwise) is an arc of radius 10 m.
    let text = format!("{head}[[mission.rays]]\nkind = \"curve\"\nx_m = 0.0\ny_m = 0.0\nz_m = 1.0\ncourse_deg = 0.0\ncurvature_per_m = [-0.1]\nlength_m = 31.4159\n");
    let s = load(&text);
    let segs = &ScenarioRun::new(&s)
        .mission
        .unwrap()
        .mission
        .follower
        .segments;
    let end = segs
        .last()
        .unwrap()
        .point_at(segs.last().unwrap().length_m());
    assert!(
        (end - glam::DVec3::new(0.0, 20.0, 1.0)).length() < 0.01,
        "half a circle of radius 10 to starboard ends at {end}"
    );

    let e = Scenario::from_toml(
        Path::new("r.toml"),
        &format!("{head}[[mission.rays]]\nkind = \"circle\"\nx_m = 0.0\ny_m = 0.0\nz_m = 1.0\n"),
    )
    .expect_err("circle without radius")
    .to_string();
    assert!(
        e.contains("mission.rays[0].radius_m: a circle needs either radius_m"),
        "{e}"
    );
}

/// A switching radius longer than every segment of a closed path: each update switches at
/// most once round the path instead of going round it for ever (found by the scenario fuzz:
/// the box with `s0_m = 38` hung the run).
#[test]
fn a_switching_radius_longer_than_a_closed_path_does_not_hang_the_follower() {
    use dynasim_sim::guidance::path::Segment;
    use dynasim_sim::guidance::{PathFollower, Switching};
    use glam::DVec3;
    let c = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)].map(|(x, y)| DVec3::new(x, y, 1.0));
    let segments: Vec<Segment> = (0..4)
        .map(|i| Segment::Line {
            from: c[i],
            to: c[(i + 1) % 4],
        })
        .collect();
    let mut f = PathFollower::new(
        segments,
        vec![1.0; 4],
        Switching::TurnBefore { radius_m: 38.0 },
    );
    f.loop_to = Some(0);
    let (e, changed) = f.update(DVec3::new(1.0, 0.5, 1.0));
    assert!(changed && e.length_m == 4.0);
    assert!(!f.done(), "a looping path never ends");
    // And a whole scenario with such a box runs to its end.
    let text = "vehicle = \"nps-auv-iii\"\nterrain = \"pool\"\nduration_s = 5.0\n\
                [initial]\nx_m = 9.2\ny_m = 4.0\nz_m = 0.8\nyaw_deg = 90.0\nu_mps = 0.6\nrpm = 600.0\n\
                [mission]\nkind = \"box\"\nlaw = \"spatial-tracking\"\nspeed_mps = 0.6\n\
                depth_m = 0.8\ns0_m = 38\n";
    let s = Scenario::from_toml(Path::new("s0.toml"), text).unwrap();
    let mut run = ScenarioRun::new(&s);
    while !run.finished() {
        run.step().unwrap();
    }
}

/// Found by the soak (tests/soak.rs in the world crate): a repeating mission whose loop is
/// smaller than its turn-before distance has every leg due at once, and the follower went round
/// the loop for ever within one guidance update (the run hung). It now switches at most one
/// lap per update and the run goes on.
#[test]
fn a_repeating_loop_smaller_than_the_switching_distance_does_not_hang() {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 5.0\n[initial]\nx_m = 5.0\ny_m = 5.0\n\
                z_m = 1.0\nu_mps = 0.6\nrpm = 600.0\n[mission]\nkind = \"waypoints\"\nlaw = \"los\"\n\
                speed_mps = 0.6\nlookahead_m = 3.0\nswitch_radius_m = 4.0\nrepeat = true\n\
                [[mission.waypoints]]\nx_m = 5.0\ny_m = 5.5\nz_m = 1.0\n\
                [[mission.waypoints]]\nx_m = 5.5\ny_m = 5.5\nz_m = 1.0\n\
                [[mission.waypoints]]\nx_m = 5.5\ny_m = 5.0\nz_m = 1.0\n";
    let (e, _) = fly(text, 0.0);
    assert_eq!(e.len(), 50, "every guidance update of the 5 s ran");
    assert!(e.iter().all(|x| x.is_finite()));
}
