//! Scenarios end to end in the simulation crate: casualties, the current, determinism.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::csv_log::CsvLog;
use dynasim_sim::{Scenario, ScenarioRun};
use std::path::Path;

fn load(text: &str) -> Scenario {
    Scenario::from_toml(Path::new("test.toml"), text).unwrap_or_else(|e| panic!("{e}"))
}

fn run_to_end(s: &Scenario) -> ScenarioRun {
    let mut r = ScenarioRun::new(s);
    while !r.finished() {
        r.step().unwrap();
    }
    r
}

fn csv(s: &Scenario, every: u64) -> Vec<u8> {
    let mut r = ScenarioRun::new(s);
    let mut rec = CsvLog::new(Vec::new(), &r).unwrap();
    loop {
        if r.sim.step_index() % every == 0 {
            rec.record(&r).unwrap();
        }
        if r.finished() {
            break;
        }
        r.step().unwrap();
    }
    rec.into_inner()
}

const STRAIGHT: &str = r#"
vehicle = "nps-auv-iii"
duration_s = 60.0
[initial]
u_mps = 0.6
rpm = 600.0
"#;

fn yaw_after(text: &str) -> f64 {
    let r = run_to_end(&load(text));
    r.sim.euler_rad().2
}

#[test]
fn jammed_rudder_turns_the_vehicle_despite_a_zero_command() {
    let straight = yaw_after(STRAIGHT);
    assert!(
        straight.abs() < 1e-6,
        "no casualty: straight, yaw {straight}"
    );
    let jam = format!("{STRAIGHT}\n[[casualties]]\nat_s = 5.0\nactuator = \"rudder_stern_top\"\nkind = \"jammed\"\nangle_deg = 15.0\n");
    let s = load(&jam);
    let r = run_to_end(&s);
    let i = s.model.actuator_index("rudder_stern_top").unwrap();
    assert!((r.sim.actuators.actuators[i].actual - 15f64.to_radians()).abs() < 1e-12);
    // One stern rudder at +15°: a port turn (yaw decreasing).
    assert!(r.sim.state.nu[5] < -0.01, "yaw rate {}", r.sim.state.nu[5]);
}

#[test]
fn hardover_jams_every_member_of_a_group_at_its_limit() {
    let text = format!("{STRAIGHT}\n[[commands]]\nat_s = 0.0\nrudder_deg = -10.0\n[[casualties]]\nat_s = 1.0\nactuator = \"rudder\"\nkind = \"hardover\"\nside = 1\n");
    let s = load(&text);
    let r = run_to_end(&s);
    for &i in s.model.group("rudder").unwrap() {
        assert_eq!(r.sim.actuators.actuators[i].actual, 40f64.to_radians());
    }
    assert!(
        r.sim.state.nu[5] < -0.1,
        "hard to port: yaw rate {}",
        r.sim.state.nu[5]
    );
}

#[test]
fn reduced_rudders_turn_wider() {
    let turn = format!("{STRAIGHT}\n[[commands]]\nat_s = 0.0\nrudder_deg = 20.0\n");
    let full = run_to_end(&load(&turn)).sim.state.nu[5];
    let half = run_to_end(&load(&format!(
        "{turn}\n[[casualties]]\nactuator = \"rudder\"\nkind = \"reduced\"\neffectiveness = 0.5\n"
    )))
    .sim
    .state
    .nu[5];
    assert!(
        half < 0.0 && full < half,
        "full {full} vs half-effective {half}"
    );
    assert!(half.abs() < 0.75 * full.abs());
}

#[test]
fn failed_screws_stop_and_the_vehicle_coasts_down() {
    let text =
        format!("{STRAIGHT}\n[[casualties]]\nat_s = 0.0\nactuator = \"main\"\nkind = \"failed\"\n");
    let s = load(&text);
    let r = run_to_end(&s);
    for &i in s.model.group("main").unwrap() {
        assert_eq!(r.sim.actuators.actuators[i].actual, 0.0);
    }
    // Quadratic drag alone: u(t) = u0 / (1 + k u0 t), a third of the cruise speed after 60 s.
    assert!(
        r.sim.state.nu[0] < 0.25,
        "coasting speed after 60 s: {}",
        r.sim.state.nu[0]
    );
    assert!(r.sim.state.nu[0] > 0.0);
}

#[test]
fn current_drifts_a_passive_vehicle_at_the_currents_velocity() {
    // Starting with the water: no relative motion, so it moves exactly with the current.
    let text = r#"
vehicle = "nps-auv"
duration_s = 100.0
[initial]
yaw_deg = 30.0
u_mps = 0.4330127018922193
v_mps = 0.25
[current]
speed_mps = 0.5
direction_deg = 60.0
"#;
    let r = run_to_end(&load(text));
    let p = r.sim.state.position_ned_m;
    let expect = glam::DVec3::new(
        0.5 * 60f64.to_radians().cos(),
        0.5 * 60f64.to_radians().sin(),
        0.0,
    ) * 100.0;
    assert!(
        (p - expect).length() < 1e-6,
        "drifted to {p}, expected {expect}"
    );

    // Starting at rest over ground: drag accelerates it to the current's speed.
    let text = r#"
vehicle = "remus100"
duration_s = 600.0
[current]
speed_mps = 0.3
direction_deg = 90.0
"#;
    let mut s = load(text);
    s.model.buoyancy_n = s.model.weight_n;
    let r = run_to_end(&s);
    let world_v = r.sim.state.world_from_body
        * glam::DVec3::new(r.sim.state.nu[0], r.sim.state.nu[1], r.sim.state.nu[2]);
    assert!(
        (world_v.y - 0.3).abs() < 0.02 && world_v.x.abs() < 0.02,
        "velocity over ground {world_v}"
    );
}

#[test]
fn same_scenario_and_seed_give_bit_identical_csv() {
    let text = r#"
vehicle = "remus100"
duration_s = 120.0
seed = 42
[initial]
z_m = 10.0
u_mps = 1.5
rpm = 1500.0
[current]
speed_mps = 0.3
direction_deg = 45.0
speed_sigma_mps = 0.05
direction_sigma_deg = 10.0
time_constant_s = 20.0
[[commands]]
at_s = 10.0
rudder_deg = 8.0
stern_plane_deg = -3.0
"#;
    let s = load(text);
    let a = csv(&s, 10);
    let b = csv(&load(text), 10);
    assert_eq!(a, b);
    let other = csv(&load(&text.replace("seed = 42", "seed = 43")), 10);
    assert_ne!(a, other, "the seed drives the current");
    let header = String::from_utf8_lossy(&a)
        .lines()
        .next()
        .unwrap()
        .to_string();
    assert!(header.starts_with(
        "t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,u_mps,v_mps,w_mps,p_radps,q_radps,r_radps,"
    ));
    assert_eq!(String::from_utf8_lossy(&a).lines().count(), 1 + 1201);
}

#[test]
fn commands_keep_unnamed_fields_and_apply_at_their_time() {
    let text = r#"
vehicle = "nps-auv-iii"
duration_s = 10.0
[[commands]]
at_s = 0.0
rudder_deg = 10.0
rpm = 300.0
[[commands]]
at_s = 5.0
rpm = 500.0
[[commands]]
at_s = 5.0
fins_deg = { rudder_bow_top = -5.0 }
rpms = { thruster_lateral_fwd = 200.0 }
"#;
    let s = load(text);
    let mut r = ScenarioRun::new(&s);
    let idx = |n: &str| s.model.actuator_index(n).unwrap();
    while r.sim.time_s() < 4.999 {
        r.step().unwrap();
    }
    assert_eq!(r.sim.actuators.actuators[idx("screw_port")].command, 300.0);
    r.step().unwrap();
    let a = &r.sim.actuators.actuators;
    assert_eq!(a[idx("screw_port")].command, 500.0);
    assert_eq!(
        a[idx("rudder_stern_top")].command,
        10f64.to_radians(),
        "rudder kept"
    );
    assert_eq!(a[idx("rudder_bow_top")].command, -5f64.to_radians());
    assert_eq!(a[idx("thruster_lateral_fwd")].command, 200.0);
}

#[test]
fn every_recorded_row_is_on_disk_before_the_next_step() {
    // A crash after any record() leaves a file that ends at a complete row.
    let s = load(STRAIGHT);
    let path = std::env::temp_dir().join(format!("dynasim-rec-{}.csv", std::process::id()));
    let mut r = ScenarioRun::new(&s);
    let mut rec = CsvLog::new(std::fs::File::create(&path).unwrap(), &r).unwrap();
    for k in 1..=25u64 {
        rec.record(&r).unwrap();
        for _ in 0..10 {
            r.step().unwrap();
        }
        let on_disk = std::fs::read_to_string(&path).unwrap();
        assert!(on_disk.ends_with('\n'));
        assert_eq!(
            on_disk.lines().count() as u64,
            1 + k,
            "header plus {k} rows on disk"
        );
    }
    drop(rec);
    let _ = std::fs::remove_file(&path);
}

/// DYNASIM's manual controls and mission buttons on a run that goes on without end: a rudder
/// command turns the vehicle, the Box button flies the box from where the vehicle is, Stop
/// leaves the last commands in force, and a bad mission is refused with its field named.
#[test]
fn live_controls_steer_start_and_stop_a_mission() {
    let s = load(
        "vehicle = \"nps-auv-iii\"\nduration_s = 1.0\n[initial]\nx_m = 9.2\ny_m = 4.0\nz_m = 0.8\n\
         yaw_deg = 90.0\nu_mps = 0.6\nrpm = 600.0\n",
    );
    let mut r = ScenarioRun::new(&s);
    r.run_endlessly();
    let steps = |r: &mut ScenarioRun, n: usize| {
        for _ in 0..n {
            assert!(!r.finished(), "an endless run never finishes");
            r.step().unwrap();
        }
    };
    // Manual: full starboard rudder (positive turns to port in this convention: Magrino 1991).
    let limit = r.sim.model.actuators[r.sim.model.group("rudder").unwrap()[0]].limit;
    assert!(r.sim.command_group("rudder", limit));
    assert_eq!(r.commanded("rudder"), Some(limit));
    assert!(!r.sim.command_group("no-such-group", 1.0));
    assert_eq!(r.commanded("no-such-group"), None);
    let yaw0 = r.sim.euler_rad().2;
    steps(&mut r, 500);
    let turned = r.sim.euler_rad().2 - yaw0;
    assert!(
        turned.abs() > 0.3,
        "the rudder turns the vehicle: {turned} rad in 5 s"
    );
    // The Box button: the mission takes over the fins from here.
    let spec: dynasim_sim::mission::MissionSpec = toml::from_str(
        "kind = \"box\"\nlaw = \"spatial-tracking\"\nspeed_mps = 0.6\ndepth_m = 0.8\ns0_m = 4.0",
    )
    .unwrap();
    r.start_mission(&spec, Path::new("panel")).unwrap();
    let mut cross_m = Vec::new();
    for _ in 0..24 {
        steps(&mut r, 500);
        let m = r.mission.as_ref().expect("flying the box");
        cross_m.push(m.last.expect("guidance ran").errors.cross_m.abs());
    }
    // It starts off the box, heading wrong after the turn, and settles on it.
    let (early, late) = cross_m.split_at(16);
    let worst = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    assert!(
        worst(early) > 3.0,
        "the box starts away from the vehicle: {early:?}"
    );
    assert!(worst(late) < 1.5, "on the box after 80 s: {late:?}");
    // Stop: the mission ends and its last commands stay.
    let rudder = r.commanded("rudder").unwrap();
    r.stop_mission();
    steps(&mut r, 10);
    assert!(r.mission.is_none());
    assert_eq!(r.commanded("rudder"), Some(rudder));
    // A mission that cannot be flown says which field is wrong.
    let bad = dynasim_sim::mission::MissionSpec {
        speed_mps: f64::NAN,
        ..spec
    };
    let e = r
        .start_mission(&bad, Path::new("panel"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("mission.speed_mps"), "{e}");
}

/// A mission started (and stopped) by commands: every CSV row is as wide as the header, the
/// guidance cells empty while no mission flies (they were left out, and the rows were ragged).
#[test]
fn a_mission_started_by_a_command_keeps_every_row_as_wide_as_the_header() {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 5.0\n[initial]\nz_m = 1.0\n\
                [[commands]]\nat_s = 1.0\nmission_start = { kind = \"box\", law = \"spatial-tracking\", \
                speed_mps = 0.3, depth_m = 1.0, s0_m = 4.0 }\n\
                [[commands]]\nat_s = 3.0\nmission_stop = true\n";
    let s = dynasim_sim::Scenario::from_toml(std::path::Path::new("started.toml"), text).unwrap();
    let mut run = dynasim_sim::ScenarioRun::new(&s);
    let mut csv = dynasim_sim::csv_log::CsvLog::new(Vec::new(), &run).unwrap();
    let mut flown = 0;
    while !run.finished() {
        csv.record(&run).unwrap();
        flown += usize::from(run.mission.is_some());
        run.step().unwrap();
    }
    assert!(flown > 100, "the mission flew {flown} steps");
    let text = String::from_utf8(csv.into_inner()).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.contains("cross_track_m"));
    let width = header.split(',').count();
    let mut empty = 0;
    for (k, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), width, "row {k}");
        empty += usize::from(cells[width - 1].is_empty());
    }
    assert!(empty > 100, "{empty} rows without a mission");
}
