//! A scenario's `[platform]`: the recovery platform moving through the world with its cage, a
//! collider the vehicle meets in the platform's own frame.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::recovery::platform::ZONE_NAMES;
use dynasim_sim::Scenario;
use dynasim_world::collision::Surface;
use dynasim_world::{prepare, WorldRun};
use glam::DVec3;
use std::path::Path;

/// The REMUS 100 flying a line north at 50 m into the cage of a platform moving north at
/// `kn`, from 20 m behind it.
fn into_the_cage(kn: f64, extra: &str) -> WorldRun {
    let text = format!(
        "vehicle = \"remus100\"\nduration_s = 60.0\n[initial]\nx_m = -20.0\nz_m = 50.0\n\
         u_mps = 1.2\nrpm = 1200\n[mission]\nkind = \"waypoints\"\nlaw = \"los\"\n\
         speed_mps = 1.2\nlookahead_m = 5.0\n[[mission.waypoints]]\nx_m = 0.0\ny_m = 0.0\n\
         z_m = 50.0\n[[mission.waypoints]]\nx_m = 200.0\ny_m = 0.0\nz_m = 50.0\n\
         [platform]\nspeed_kn = {kn}\ndepth_m = 50.0\n{extra}"
    );
    let mut s = Scenario::from_toml(Path::new("platform.toml"), &text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    WorldRun::new(&s, terrain)
}

/// The hull box's corners and edge midpoints in the body frame.
fn hull_points(half: DVec3) -> Vec<DVec3> {
    let mut out = Vec::new();
    for x in [-1.0, 0.0, 1.0] {
        for y in [-1.0, 0.0, 1.0] {
            for z in [-1.0, 0.0, 1.0] {
                out.push(half * DVec3::new(x, y, z));
            }
        }
    }
    out
}

#[test]
fn the_vehicle_enters_the_moving_cage_strikes_its_front_and_is_carried_with_it() {
    for kn in [0.0, 1.0] {
        let mut w = into_the_cage(kn, "");
        let pw = w.platform.as_ref().unwrap();
        let (platform, zones) = (pw.platform, pw.cage.zones());
        let half = w.hull_half_m;
        let front = zones[4].min_m.x;
        let mut deepest = 0.0f64;
        let mut relative_ke: Vec<(f64, f64)> = Vec::new();
        while !w.finished() {
            let t = w.run.sim.time_s();
            w.step().unwrap();
            let s = &w.run.sim.state;
            let pose = platform.pose(w.run.sim.time_s());
            // How far any hull point is past the cage's front (the vehicle is inside the cage,
            // its walls all round it).
            for p in hull_points(half) {
                let r = pose.to_platform(s.position_ned_m + s.world_from_body * p);
                if r.x > front && r.y.abs() < 0.5 && r.z.abs() < 0.5 {
                    deepest = deepest.max(r.x - front);
                }
            }
            let v = pose.relative_velocity(
                s.position_ned_m,
                s.world_from_body * DVec3::new(s.nu[0], s.nu[1], s.nu[2]),
            );
            relative_ke.push((t, v.length_squared()));
        }
        let c: Vec<_> = w.contacts().collect();
        assert!(!c.is_empty(), "{kn} kn: no contact");
        assert_eq!(c[0].contact.surface, Surface::Platform(4), "{kn} kn: {c:?}");
        assert_eq!(c[0].contact.surface.to_string(), "platform-cage-front");
        assert!(deepest <= 0.02, "{kn} kn: {deepest} m through the front");
        // At the strike, the speed relative to the platform drops (no energy from the wall):
        // over the step that ends at the contact's time (each entry is the speed after the
        // step that starts at its time).
        let dt = w.run.sim.dt_s;
        let k = relative_ke
            .iter()
            .position(|(t, _)| *t >= c[0].t_s - dt - 1e-9)
            .unwrap();
        assert!(
            relative_ke[k].1 < relative_ke[k.saturating_sub(1)].1,
            "{kn} kn: relative speed² {} -> {}",
            relative_ke[k.saturating_sub(1)].1,
            relative_ke[k].1
        );
        // Pressed against the front, it moves with the platform.
        let s = &w.run.sim.state;
        let u = (s.world_from_body * DVec3::new(s.nu[0], s.nu[1], s.nu[2])).x;
        assert!(
            (u - kn * 1852.0 / 3600.0).abs() < 0.05,
            "{kn} kn: north speed at the end {u}"
        );
    }
}

#[test]
fn a_bad_platform_table_names_the_field() {
    for (extra, expected) in [
        (
            "radius_m = 5.0\n",
            "platform.toml: platform.radius_m: 5: expected 20 m",
        ),
        (
            "cage_width_m = 0.0\n",
            "platform.toml: platform.cage_width_m: expected 0.05..=50 m",
        ),
        ("colour = 1\n", "unknown field `colour`"),
    ] {
        let text = format!(
            "vehicle = \"remus100\"\nduration_s = 1.0\n[platform]\ndepth_m = 50.0\n{extra}"
        );
        let e = Scenario::from_toml(Path::new("platform.toml"), &text)
            .unwrap_err()
            .to_string();
        assert!(e.contains(expected), "{expected}: {e}");
    }
    assert_eq!(ZONE_NAMES[4], "cage-front");
    // A start inside the hull above the cage is a start inside a wall.
    let text = "vehicle = \"remus100\"\nduration_s = 1.0\n[initial]\nx_m = -5.0\nz_m = 47.0\n\
                [platform]\ndepth_m = 50.0\n";
    let e = Scenario::from_toml(Path::new("platform.toml"), text)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(
            "platform.toml: platform: the vehicle starts inside the platform's platform hull"
        ),
        "{e}"
    );
}

#[test]
fn a_forward_sonar_sees_the_moving_cage_where_it_is_at_the_ping() {
    let sonar = "[sensors]\n[[sensors.sonar]]\nname = \"ahead\"\nmax_range_m = 60.0\n\
                 noise_sigma_m = 0.0\nrate_hz = 10.0\n";
    for kn in [0.0, 1.0] {
        let mut w = into_the_cage(kn, &format!("\n{sonar}"));
        let pw = w.platform.as_ref().unwrap();
        let (platform, zones) = (pw.platform, pw.cage.zones());
        let (mut echoes, mut pings, mut last_ping) = (0, 0, f64::NEG_INFINITY);
        for _ in 0..1500 {
            w.step().unwrap();
            let r = &w.sensors.readings.sonars[0];
            if r.at_s <= last_ping {
                continue;
            }
            last_ping = r.at_s;
            pings += 1;
            // The single ray sees the 1 m cage only while the pitching vehicle aims it there.
            let Some(hit) = r.hit_ned_m else { continue };
            // Every echo lies on the cage (its inside: the floor, the walls, the front), where
            // the platform was at the ping.
            let at = platform.pose(r.at_s).to_platform(hit);
            assert!(
                zones.iter().any(|z| z.contains(at, 1e-6)) && at.x > -3.0,
                "{kn} kn: the echo at {at} is on no zone"
            );
            let range = r.range_m.unwrap();
            assert!(range > 0.0 && range < 25.0, "{kn} kn: {range} m");
            echoes += 1;
        }
        assert!(
            pings >= 140 && echoes >= 20,
            "{kn} kn: {echoes} echoes of {pings} pings"
        );
    }
    // The same sonar without the platform hears nothing in open water.
    let text = format!(
        "vehicle = \"remus100\"\nduration_s = 5.0\n[initial]\nx_m = -20.0\nz_m = 50.0\n{sonar}"
    );
    let mut s = Scenario::from_toml(Path::new("open.toml"), &text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, terrain);
    for _ in 0..100 {
        w.step().unwrap();
    }
    assert_eq!(w.sensors.readings.sonars[0].range_m, None);
}

/// The scenario's `[recovery]`: the study's approach planned at `at_s` from where the bow is,
/// flown into the moving cage, judged at the recovery point, then held against the cage's
/// front and carried with it.
#[test]
fn a_scenarios_recovery_arrives_within_the_bounds_and_stays_in_the_cage() {
    let w = flown_recovery("");
    let log: Vec<String> = w.events.iter().map(ToString::to_string).collect();
    let started = log
        .iter()
        .position(|e| e.contains("recovery: approach planned"));
    let arrived = log.iter().position(|e| e.contains("within the bounds"));
    assert!(
        matches!((started, arrived), (Some(a), Some(b)) if a < b),
        "{log:#?}"
    );
    let arrival = arrival_of(&w);
    assert!(
        arrival.success && arrival.position_error_m() < 0.1,
        "{arrival:?}"
    );
    // At the end: inside the cage, its bow at the front, moving with the platform.
    let pw = w.platform.as_ref().unwrap();
    let pose = pw.platform.pose(w.run.sim.time_s());
    let st = &w.run.sim.state;
    let bow =
        pose.to_platform(st.position_ned_m + st.world_from_body * DVec3::new(0.665, 0.0, 0.0));
    let front = pw.cage.zones()[4].min_m.x;
    assert!(
        bow.x > front - 0.3 && bow.y.abs() < 0.5 && bow.z.abs() < 0.5,
        "bow at {bow}"
    );
    let v = st.world_from_body * DVec3::new(st.nu[0], st.nu[1], st.nu[2]);
    assert!(pose.relative_velocity(st.position_ned_m, v).length() < 0.05);
    // Held in the cage, the approach has no path errors (the CSV's recovery cells are empty).
    assert!(w.run.approach.as_ref().unwrap().last.is_none());
}

#[test]
fn a_recovery_is_checked_when_the_scenario_is_read() {
    let base = "vehicle = \"remus100\"\nduration_s = 100.0\n[initial]\nx_m = -150.0\nz_m = 50.0\n";
    let platform = "[platform]\nspeed_kn = 1.0\ndepth_m = 50.0\n";
    for (extra, expect) in [
        ("[recovery]\n", "recovery: an approach needs a [platform]"),
        (
            &format!("{platform}[recovery]\nat_s = 200.0\n") as &str,
            "recovery.at_s: expected",
        ),
        (
            &format!("{platform}[recovery]\nlost_m = -1.0\n"),
            "recovery.lost_m: expected a number > 0",
        ),
        (
            &format!("{platform}[recovery.control]\nperiod_s = 0.0\n"),
            "recovery.control.period_s",
        ),
        (
            &format!("{platform}[recovery]\nhurry = true\n"),
            "unknown field `hurry`",
        ),
    ] {
        let e = Scenario::from_toml(Path::new("r.toml"), &format!("{base}{extra}"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(expect), "{extra}: {e}");
    }
}

#[test]
fn the_approach_ends_the_mission_it_interrupts() {
    let text = "vehicle = \"remus100\"\nduration_s = 20.0\n[initial]\nx_m = -150.0\nz_m = 55.0\n\
                u_mps = 1.2\nrpm = 1200\n[mission]\nkind = \"waypoints\"\nlaw = \"los\"\n\
                speed_mps = 1.2\nlookahead_m = 5.0\n[[mission.waypoints]]\nx_m = -150.0\n\
                y_m = 0.0\nz_m = 55.0\n[[mission.waypoints]]\nx_m = -150.0\ny_m = 200.0\n\
                z_m = 55.0\n[platform]\nspeed_kn = 1.0\ndepth_m = 50.0\n[recovery]\nat_s = 5.0\n";
    let mut s = Scenario::from_toml(Path::new("interrupt.toml"), text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, terrain);
    while w.run.sim.time_s() < 4.9 {
        w.step().unwrap();
        assert!(w.run.mission.is_some() && !w.run.approach.as_ref().unwrap().flying());
    }
    while !w.finished() {
        w.step().unwrap();
    }
    assert!(w.run.mission.is_none() && w.run.approach.as_ref().unwrap().flying());
}

#[test]
fn a_mission_started_during_the_approach_takes_the_vehicle() {
    let text = "vehicle = \"remus100\"\nduration_s = 20.0\n[initial]\nx_m = -150.0\nz_m = 55.0\n\
                u_mps = 1.2\nrpm = 1200\n[platform]\nspeed_kn = 1.0\ndepth_m = 50.0\n\
                [recovery]\nat_s = 0.0\n[[commands]]\nat_s = 10.0\nmission_start = { kind = \"waypoints\", \
                law = \"los\", speed_mps = 1.2, lookahead_m = 5.0, waypoints = [{ x_m = -150.0, y_m = 0.0, \
                z_m = 55.0 }, { x_m = -150.0, y_m = 200.0, z_m = 55.0 }] }\n";
    let mut s = Scenario::from_toml(Path::new("handover.toml"), text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, terrain);
    while !w.finished() {
        w.step().unwrap();
        let t = w.run.sim.time_s();
        let flying = w.run.approach.as_ref().unwrap().flying();
        // The command acts on the step that starts at 10 s.
        assert_eq!(flying, t < 10.005, "t = {t}");
    }
    assert!(w.run.mission.is_some());
    assert!(w.events.iter().any(|e| e
        .to_string()
        .contains("a mission or a hold took the vehicle")));
}

/// `platform-recovery.toml` with `extra` tables at its end, run to its end.
fn flown_recovery(extra: &str) -> WorldRun {
    let text = std::fs::read_to_string("../../assets/scenarios/platform-recovery.toml").unwrap()
        + "\n"
        + extra;
    let mut s = Scenario::from_toml(Path::new("platform-recovery.toml"), &text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, terrain);
    while !w.finished() {
        w.step().unwrap();
    }
    w
}

/// The arrival `w`'s approach logged.
fn arrival_of(w: &WorldRun) -> dynasim_sim::recovery::fly::Outcome {
    w.events
        .iter()
        .find_map(|e| match e {
            dynasim_world::run::WorldEvent::Recovery {
                event: dynasim_sim::recovery::approach::ApproachEvent::Arrived(o),
                ..
            } => Some(o.clone()),
            _ => None,
        })
        .expect("an arrival")
}

#[test]
fn the_approach_flies_on_the_scenarios_navigation() {
    let truth = arrival_of(&flown_recovery(""));
    // The study's reset rule (its IMU and USBL figures, fixes every 0.5 s): another arrival,
    // still within the bounds, as in the study at this refresh.
    let reset = "[navigation]\nfilter = \"reset\"\n[navigation.usbl]\nrefresh_s = 0.5\n";
    let noisy = arrival_of(&flown_recovery(reset));
    assert!(noisy.success, "{noisy:?}");
    assert!((noisy.position_error_h_m - truth.position_error_h_m).abs() > 0.01);
    // Perfect sensors: the estimate is the truth but for the integration's rounding.
    let perfect = arrival_of(&flown_recovery(
        "[navigation]\nfilter = \"reset\"\n[navigation.imu]\naccel_bias_mg = 0.0\n\
         gyro_bias_degph = 0.0\naccel_noise_mg_per_rthz = 0.0\ngyro_arw_deg_per_rth = 0.0\n\
         [navigation.usbl]\nmin_error_m = 0.0001\n[navigation.reset]\nattitude_deg = 0.0\n",
    ));
    assert!((perfect.position_error_m() - truth.position_error_m()).abs() < 0.01);
    // The Kalman filter with a scenario's defaults: fixes every second from the platform's
    // transceiver (their error growing with range, late by the travel time), the depth sensor
    // and a compass. The approach flies on the estimate the run has kept from its start.
    let ekf = flown_recovery(
        "[navigation]\n[navigation.usbl]\nrefresh_s = 1.0\n[navigation.depth]\n[navigation.compass]\n",
    );
    let on_ekf = arrival_of(&ekf);
    assert!(on_ekf.success, "{on_ekf:?}");
    assert!((on_ekf.position_error_h_m - truth.position_error_h_m).abs() > 0.01);
    let n = ekf
        .run
        .navigation
        .as_ref()
        .expect("the scenario's navigation");
    assert!(n.innovations.usbl.is_some());
    let platform = ekf.platform.as_ref().expect("a platform").platform;
    let at = n.usbl_transceiver_ned_m.expect("the transceiver moves");
    let t = ekf.run.sim.time_s();
    assert!((at - platform.pose(t).origin_ned_m).length() < 1e-9, "{at}");
    // One definition: the scenario's table, with the field named in its errors.
    let text = "vehicle = \"remus100\"\nduration_s = 100.0\n[initial]\nx_m = -150.0\nz_m = 50.0\n\
         [platform]\nspeed_kn = 1.0\ndepth_m = 50.0\n[recovery]\n";
    let e = Scenario::from_toml(
        Path::new("r.toml"),
        &format!(
            "{text}[navigation]\nfilter = \"reset\"\n[navigation.imu]\naccel_bias_mg = -1.0\n"
        ),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("navigation.imu.accel_bias_mg"), "{e}");
    // The old place is gone, and says so.
    let e = Scenario::from_toml(
        Path::new("r.toml"),
        &format!("{text}[recovery.navigation]\naccel_bias_mg = 1.0\n"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown field `navigation`"), "{e}");
}

#[test]
fn a_recovery_start_command_starts_the_approach_then() {
    let text = std::fs::read_to_string("../../assets/scenarios/platform-recovery.toml")
        .unwrap()
        .replace("at_s = 0.0 ", "at_s = 400.0 ")
        .replace(
            "duration_s = 400.0",
            "duration_s = 400.0\n[[commands]]\nat_s = 3.0\nrecovery_start = true",
        );
    let mut s = Scenario::from_toml(Path::new("start.toml"), &text).unwrap();
    let terrain = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, terrain);
    while w.run.sim.time_s() < 10.0 {
        w.step().unwrap();
        let t = w.run.sim.time_s();
        assert_eq!(
            w.run.approach.as_ref().unwrap().flying(),
            t > 3.005,
            "t = {t}"
        );
    }
    let e = Scenario::from_toml(
        Path::new("r.toml"),
        "vehicle = \"remus100\"\nduration_s = 10.0\n[[commands]]\nat_s = 1.0\nrecovery_start = true\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(
            "commands[0].recovery_start: the scenario has no [platform] to be recovered into"
        ),
        "{e}"
    );
}
