//! Scenarios run in their world: terrain by name with its default start, obstacles, contacts
//! in the log and the CSV, sensors, and the obstacle avoider taking the box round a pillar.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use dynasim_sim::avoider::AvoiderEvent;
use dynasim_sim::csv_log::CsvLog;
use dynasim_sim::mission::MissionKind;
use dynasim_sim::Scenario;
use dynasim_world::collision::Surface;
use dynasim_world::run::WorldEvent;
use dynasim_world::{prepare, WorldRun};
use glam::DVec3;
use std::path::Path;

fn load(text: &str) -> (Scenario, Option<dynasim_world::Terrain>) {
    let mut s = Scenario::from_toml(Path::new("test.toml"), text).unwrap();
    let t = prepare(&mut s).unwrap();
    (s, t)
}

fn obstacle_scenario(avoider: bool) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/pool-obstacle.toml"),
    )
    .unwrap();
    if avoider {
        text
    } else {
        text.replace("[avoider]", "")
    }
}

/// Distance from the hull's centre line to the pillar's axis, less the pillar's radius (m).
fn pillar_gap_m(p: DVec3) -> f64 {
    ((p.x - 4.0).powi(2) + (p.y - 18.0).powi(2)).sqrt() - 0.4
}

#[test]
fn the_avoider_takes_the_box_round_a_pillar_and_rejoins_the_leg() {
    let (s, t) = load(&obstacle_scenario(true));
    let mut w = WorldRun::new(&s, t);
    let segments = w
        .run
        .mission
        .as_ref()
        .unwrap()
        .mission
        .follower
        .segments
        .clone();
    let mut min_gap = f64::INFINITY;
    let mut rejoined_at = None;
    let mut back_on_leg = None;
    while w.run.sim.time_s() < 60.0 {
        w.step().unwrap();
        let p = w.run.sim.state.position_ned_m;
        min_gap = min_gap.min(pillar_gap_m(p));
        if rejoined_at.is_none() {
            rejoined_at = w.events.iter().find_map(|e| match e {
                WorldEvent::Avoider {
                    event: AvoiderEvent::Rejoined { at_ned_m },
                    ..
                } => Some(*at_ned_m),
                _ => None,
            });
        } else if back_on_leg.is_none() && (p.x - 4.0).abs() < 0.25 {
            back_on_leg = Some(p);
        }
    }
    assert_eq!(w.contacts().count(), 0, "no collision: {:?}", w.events);
    let started = w.events.iter().find_map(|e| match e {
        WorldEvent::Avoider {
            t_s,
            event: AvoiderEvent::Started { echo_ned_m, side },
        } => Some((*t_s, *echo_ned_m, *side)),
        _ => None,
    });
    let (t0, echo, side) = started.expect("the avoider saw the pillar");
    // The echo is the pillar's near face (y = 17.6) on the leg (x = 4).
    assert!(
        (echo.y - 17.6).abs() < 0.1 && (echo.x - 4.0).abs() < 0.3,
        "{echo}"
    );
    assert!(t0 < 10.0, "seen in time: {t0}");
    assert_eq!(side, -1.0, "to port, into the pool, away from the wall");
    // The hull (half beam 0.2 m) kept more than a metre of water from the pillar.
    assert!(min_gap > 1.2, "closest approach {min_gap} m");
    let r = rejoined_at.expect("rejoined");
    assert!(
        r.y > 19.0 && r.y < 31.84,
        "rejoined past the pillar on the leg: {r}"
    );
    let b = back_on_leg.expect("back within 0.25 m of the leg");
    assert!(b.y < 31.84, "before the leg's end: {b}");
    // The reference path is the box again.
    let m = w.run.mission.as_ref().unwrap();
    assert_eq!(m.mission.follower.segments, segments);
    assert!(!w.avoider.as_ref().unwrap().avoiding());
}

#[test]
fn without_the_avoider_the_box_runs_into_the_pillar() {
    let (s, t) = load(&obstacle_scenario(false));
    let mut w = WorldRun::new(&s, t);
    while w.run.sim.time_s() < 40.0 {
        w.step().unwrap();
        // The hull never passes into the pillar.
        assert!(pillar_gap_m(w.run.sim.state.position_ned_m) > -0.05);
    }
    let c = w.contacts().next().expect("a collision");
    assert_eq!(c.contact.surface, Surface::Obstacle(0));
    assert!(c.contact.normal_speed_mps > 0.3, "{c}");
    // Nose on: the contact normal points back along the leg.
    assert!(c.contact.normal_ned.y < -0.9, "{c}");
}

#[test]
fn a_collision_is_in_the_csv_row_after_it() {
    let (s, t) = load(&obstacle_scenario(false));
    let mut w = WorldRun::new(&s, t);
    let mut rec = CsvLog::with_columns(Vec::new(), &w.run, &w.csv_columns()).unwrap();
    while w.run.sim.time_s() < 40.0 {
        if w.run.sim.step_index() % 10 == 0 {
            let cells = w.csv_cells();
            rec.record_with(&w.run, &cells).unwrap();
        }
        w.step().unwrap();
    }
    let text = String::from_utf8(rec.into_inner()).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (surface, speed, sonar1) = (
        col("contact_surface"),
        col("contact_normal_speed_mps"),
        col("sonar_1_m"),
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.iter().all(|r| r.len() == header.len()));
    let hits: Vec<&Vec<&str>> = rows.iter().filter(|r| !r[surface].is_empty()).collect();
    assert_eq!(hits.len(), w.contacts().count(), "one row per collision");
    assert_eq!(hits[0][surface], "obstacle-0");
    let v: f64 = hits[0][speed].parse().unwrap();
    assert!(v > 0.3);
    // The forward sonar saw the pillar close in.
    let first: f64 = rows[0][sonar1].parse().unwrap();
    assert!(
        (first - 13.6).abs() < 0.2,
        "pillar 13.6 m ahead at the start: {first}"
    );
}

#[test]
fn a_terrain_without_a_position_gives_its_default_start() {
    let (s, t) = load(
        "vehicle = \"nps-auv-iii\"\nduration_s = 1.0\nterrain = \"pool\"\n[initial]\nu_mps = 0.5\n",
    );
    let p = s.initial_state.position_ned_m;
    assert_eq!((p.x, p.y), (9.2, 17.92));
    assert!((p.z - 1.145).abs() < 1e-9, "mid-depth: {p}");
    let (_, _, yaw) = dynasim_sim::math::euler_zyx_from_quat(s.initial_state.world_from_body);
    assert!((yaw.to_degrees() - 90.0).abs() < 1e-9, "along the length");
    let w = WorldRun::new(&s, t);
    // The altimeter reads the floor below (σ 2 cm), the depth sensor the depth (σ 1 cm).
    let r = &w.sensors.readings;
    assert!((r.altitude_m.unwrap() - 1.145).abs() < 0.1);
    assert!((r.floor_depth_m.unwrap() - 2.29).abs() < 0.1);
    assert!((r.depth_m - 1.145).abs() < 0.05);

    // A given heading is kept; a given position wins over the default.
    let (s, _) = load("vehicle = \"nps-auv-iii\"\nduration_s = 1.0\nterrain = \"harbor\"\n[initial]\nyaw_deg = 10.0\n");
    let (_, _, yaw) = dynasim_sim::math::euler_zyx_from_quat(s.initial_state.world_from_body);
    assert!((yaw.to_degrees() - 10.0).abs() < 1e-9);
    assert!(
        s.initial_state.position_ned_m.z > 1.0,
        "in the harbor's water"
    );
    let (s, _) = load(
        "vehicle = \"nps-auv-iii\"\nduration_s = 1.0\nterrain = \"bay\"\n[initial]\nx_m = 5.0\n",
    );
    assert_eq!(s.initial_state.position_ned_m, DVec3::new(5.0, 0.0, 0.0));
}

#[test]
fn bad_world_input_names_file_and_field() {
    let err = |text: &str| -> String {
        let mut s = match Scenario::from_toml(Path::new("bad.toml"), text) {
            Ok(s) => s,
            Err(e) => return e.to_string(),
        };
        prepare(&mut s).unwrap_err().to_string()
    };
    let base = "vehicle = \"nps-auv-iii\"\nduration_s = 1.0\n";
    let e = err(&format!("{base}terrain = \"no-such-grid.asc\"\n"));
    assert!(
        e.contains("no-such-grid.asc") && e.contains("cannot read"),
        "{e}"
    );
    let e = err(&format!(
        "{base}[[obstacles]]\nshape = \"sphere\"\ncentre_ned_m = [0.0, 0.0, 1.0]\nradius_m = -1.0\n"
    ));
    assert!(
        e.contains("bad.toml") && e.contains("obstacles[0].radius_m"),
        "{e}"
    );
    // Found by the scenario fuzz: a pillar 1e300 m across made rapier's contact query panic.
    let e = err(&format!(
        "{base}[[obstacles]]\nshape = \"cylinder\"\ncentre_ned_m = [4.0, 18.0, 1.0]\nradius_m = 1e300\nheight_m = 2.5\n"
    ));
    assert!(
        e.contains("obstacles[0].radius_m: expected 0.001..=10000 m, got 1e300"),
        "{e}"
    );
    let e = err(&format!(
        "{base}[[obstacles]]\nshape = \"cone\"\ncentre_ned_m = [0.0, 0.0, 1.0]\n"
    ));
    assert!(e.contains("bad.toml:4") && e.contains("cone"), "{e}");
    let e = err(&format!(
        "{base}[[obstacles]]\nshape = \"box\"\ncentre_ned_m = [0.0, 0.0, 1.0]\nsize_m = [1.0, 1.0, 1.0]\nradius_m = 2.0\n"
    ));
    assert!(e.contains("radius_m"), "unknown field named: {e}");
    let e = err(&format!("{base}[avoider]\n"));
    assert!(e.contains("avoider") && e.contains("mission"), "{e}");
    let e = err(&format!(
        "{base}[[sensors.sonar]]\nname = \"a\"\nelevation_deg = 100.0\n"
    ));
    assert!(e.contains("sensors.sonar[0].elevation_deg"), "{e}");
}

#[test]
fn world_runs_are_deterministic() {
    let run = || {
        let (s, t) = load(&obstacle_scenario(true));
        let mut w = WorldRun::new(&s, t);
        while w.run.sim.time_s() < 20.0 {
            w.step().unwrap();
        }
        (
            w.run.sim.state,
            w.sensors.readings.clone(),
            w.events.clone(),
        )
    };
    assert_eq!(run(), run());
}

/// A `[[commands]] mission_start` is checked from the start when the scenario loads; one that
/// cannot be built from where the vehicle is when it comes due (here: its generated path from
/// the vehicle, 20 m further away, would take more samples than allowed) is refused with an
/// event naming the command and the reason, and the run goes on without a mission.
#[test]
fn a_mission_start_that_cannot_be_built_when_due_is_an_event_not_silence() {
    let text = "vehicle = \"nps-auv-iii\"\nduration_s = 30.0\n\
                [initial]\nz_m = 2.0\nyaw_deg = 180.0\nu_mps = 1.0\nrpm = 1000.0\n\
                [[commands]]\nat_s = 20.0\n\
                mission_start = { kind = \"waypoints\", law = \"los\", speed_mps = 1.0, lookahead_m = 5.0, \
                path = { method = \"dubins\", radius_m = 5.0, spacing_m = 1.2e-4 }, \
                waypoints = [{ x_m = 100.0, y_m = 0.0, z_m = 2.0 }, { x_m = 110.0, y_m = 0.0, z_m = 2.0 }] }\n";
    let (s, t) = load(text);
    let mut w = WorldRun::new(&s, t);
    while !w.finished() {
        w.step().unwrap();
    }
    let refused: Vec<String> = w
        .events
        .iter()
        .filter(|e| matches!(e, WorldEvent::CommandRefused(_)))
        .map(|e| e.to_string())
        .collect();
    assert_eq!(refused.len(), 1, "{:?}", w.events);
    let e = &refused[0];
    assert!(
        e.starts_with("t = 20.00 s: [[commands]] mission_start refused"),
        "{e}"
    );
    assert!(e.contains("samples"), "the reason is named: {e}");
    assert!(w.run.mission.is_none(), "no mission flies");
    assert!(w.run.sim.state.position_ned_m.x < -25.0, "the run went on");
}

/// DYNASIM's Box and Snake pressed in the window's session (the NPS pool's default start:
/// mid-pool, mid-depth, heading along the length) join the pattern where it is nearest, at a
/// depth clear of the shallow end's floor, and fly it for 400 s (a lap and more) without
/// touching a wall or the floor: pressed at rest (0.3 m/s) and after 20 s at 600 rpm. Joined
/// at a fixed first corner the box asked for a 160° turn 4 m from a wall and struck it; at
/// the start's depth (1.145 m) it grazed the floor of the shallow end. (The figure-8 from the
/// pool's centre, where its two circles meet, is not yet flown clear: which circle to join
/// there depends on the heading.)
#[test]
fn box_and_snake_pressed_in_the_pool_session_keep_off_the_walls_and_floor() {
    let session = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/session.toml"),
    )
    .unwrap()
    .replace("duration_s = 600.0", "duration_s = 420.0");
    let (s, t) = load(&session);
    for kind in [MissionKind::Box, MissionKind::Snake] {
        for wait_s in [0.0, 20.0] {
            let mut w = WorldRun::new(&s, t.clone());
            if wait_s > 0.0 {
                w.run.sim.command_group("main", 600.0);
                while w.run.sim.time_s() < wait_s {
                    w.step().unwrap();
                }
            }
            let spec = dynasim_world::patterns::pattern_here(&w, kind);
            let depth = spec.depth_m.unwrap();
            assert!(depth < 0.8 && depth > 0.6, "{kind:?}: depth {depth}");
            w.run.start_mission(&spec, Path::new("panel")).unwrap();
            while !w.finished() {
                w.step().unwrap();
            }
            assert!(w.run.mission.is_some(), "{kind:?} still flying");
            let contacts: Vec<String> = w.contacts().map(|c| c.to_string()).collect();
            assert!(
                contacts.is_empty(),
                "{kind:?} pressed after {wait_s} s: {contacts:?}"
            );
        }
    }
}

/// The Box, Snake and Figure 8 buttons outside the pool: enlarged to the vehicle's turning
/// circle (REMUS 100: 6 m at full rudder, ×1.8; Healey & Lienard's NPS AUV: 20 m, ×6) and put
/// where the whole pattern has water under it, then flown for a while without touching
/// anything for three minutes. In the pool the NPS AUV III's patterns are the pool's, as before; in open water
/// they are centred on the vehicle.
#[test]
fn patterns_are_sized_to_the_vehicle_and_put_in_free_water() {
    use dynasim_world::patterns::{pattern_here, pattern_scale_for, PATTERN_FLOOR_CLEARANCE_M};
    // Cruising (the guidance tests' speeds and rpm), as an operator presses the buttons.
    for (vehicle, terrain, rpm, speed, turn_m) in [
        ("remus100", "harbor", 1500.0, 1.5, 6.0),
        ("nps-auv", "bay", 1500.0, 1.88, 20.0),
    ] {
        let text = format!(
            "vehicle = \"{vehicle}\"\nterrain = \"{terrain}\"\nduration_s = 185.0\n\
             [initial]\nrpm = {rpm}\nu_mps = {speed}\n"
        );
        let (s, t) = load(&text);
        for kind in [MissionKind::Box, MissionKind::Snake, MissionKind::Figure8] {
            let mut w = WorldRun::new(&s, t.clone());
            while w.run.sim.time_s() < 5.0 {
                w.step().unwrap();
            }
            let spec = pattern_here(&w, kind);
            let scale = spec.pattern_scale.expect("scaled");
            assert!(
                (scale - pattern_scale_for(turn_m)).abs() < 1e-12,
                "{vehicle}: {scale}"
            );
            assert!(
                scale > 1.5,
                "{vehicle}: the pool's patterns are too tight for it"
            );
            let depth = spec.depth_m.unwrap();
            let terrain = w.terrain.clone().unwrap();
            for seg in spec.pattern_path(depth) {
                for k in 0..=40 {
                    let p = seg.point_at(seg.length_m() * f64::from(k) / 40.0);
                    let floor = terrain.depth_at_ned(p.x, p.y);
                    assert!(
                        floor >= depth + w.hull_half_m.z + PATTERN_FLOOR_CLEARANCE_M - 1e-9,
                        "{vehicle} {kind:?}: floor {floor:.2} m under ({:.1}, {:.1})",
                        p.x,
                        p.y
                    );
                }
            }
            w.run.start_mission(&spec, Path::new("panel")).unwrap();
            while !w.finished() {
                w.step().unwrap();
            }
            let contacts: Vec<String> = w.contacts().map(|c| c.to_string()).collect();
            assert!(contacts.is_empty(), "{vehicle} {kind:?}: {contacts:?}");
        }
    }
    // The pool keeps the pool's patterns.
    let session = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/session.toml"),
    )
    .unwrap();
    let (s, t) = load(&session);
    let w = WorldRun::new(&s, t);
    let spec = pattern_here(&w, MissionKind::Box);
    assert_eq!((spec.pattern_scale, spec.pattern_origin_m), (None, None));
    // Open water: centred on the vehicle.
    let (s, t) = load("vehicle = \"remus100\"\nduration_s = 10.0\n[initial]\nx_m = 100.0\ny_m = -50.0\nz_m = 5.0\n");
    let w = WorldRun::new(&s, t);
    let spec = pattern_here(&w, MissionKind::Figure8);
    let scale = spec.pattern_scale.unwrap();
    let o = spec.pattern_origin_m.unwrap();
    let centre = [o[0] + 9.2 * scale, o[1] + 17.92 * scale];
    assert!(
        (centre[0] - 100.0).abs() < 1e-9 && (centre[1] + 50.0).abs() < 1e-9,
        "{centre:?}"
    );
}

/// Every number a run shows: the vehicle's state and time, the sensors' readings, the
/// contacts and events so far.
fn fingerprint(w: &WorldRun) -> String {
    format!(
        "{:?} {} {:?} {} {:?} {:?}",
        w.run.sim.state,
        w.run.sim.time_s(),
        w.sensors.readings,
        w.contact_steps,
        w.events,
        w.run.mission.as_ref().map(|m| &m.last)
    )
}

#[test]
fn a_restored_snapshot_steps_on_exactly_as_the_run_did() {
    // The avoider round the pillar (sonars, the avoider's state, the mission) and, without
    // it, the run into the pillar (contacts): snapshots before each's eventful part.
    for avoider in [true, false] {
        let (s, t) = load(&obstacle_scenario(avoider));
        let mut w = WorldRun::new(&s, t);
        for _ in 0..1500 {
            w.step().unwrap();
        }
        let snap = w.snapshot();
        let mut first = Vec::new();
        for k in 0..6000 {
            if w.step().is_err() {
                break;
            }
            if k % 500 == 0 {
                first.push(fingerprint(&w));
            }
        }
        assert!(
            !w.events.is_empty(),
            "something happened (avoider {avoider})"
        );
        w.restore(&snap);
        assert_eq!(w.run.sim.time_s(), snap.t_s());
        let mut again = Vec::new();
        for k in 0..6000 {
            if w.step().is_err() {
                break;
            }
            if k % 500 == 0 {
                again.push(fingerprint(&w));
            }
        }
        assert_eq!(first, again, "avoider {avoider}");
    }
}
