//! The console's operations as `[[commands]]` entries and the Recorder's scenario files
//! (Magrino 1991, App. C §B): each command acts at the step it is timed at, through the same
//! function as the live control; a recording's header reads back as the session's scenario
//! and its numbers read back exactly; bad command fields are named.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::scenario_error;

use dynasim_sim::catalog::builtin_text;
use dynasim_sim::holds::{HoldChange, HoldChanges};
use dynasim_sim::mission::{MissionKind, MissionSpec};
use dynasim_sim::recording::{header_spec, recording_text};
use dynasim_sim::scenario::CommandSpec;
use dynasim_sim::steps::due_step;
use dynasim_sim::{Mode, Scenario, ScenarioRun};
use std::path::{Path, PathBuf};

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios")
}

fn load(text: &str) -> Scenario {
    Scenario::from_toml(Path::new("test.toml"), text).unwrap_or_else(|e| panic!("{e}"))
}

/// Everything a run's future depends on, bit for bit.
fn fingerprint(r: &ScenarioRun) -> String {
    let commands: Vec<f64> = r
        .sim
        .actuators
        .actuators
        .iter()
        .map(|a| a.command)
        .collect();
    format!(
        "{:?} {:?} {:?} {:?} {:?} {:?} {}",
        r.sim.state,
        r.sim.actuators.values(),
        commands,
        r.sim.mode,
        r.holds,
        r.mission.as_ref().map(|m| m.output),
        r.sim.step_index()
    )
}

const POOL_RUN: &str = r#"
vehicle = "nps-auv-iii"
duration_s = 8.0
seed = 3
[initial]
x_m = 9.2
y_m = 10.0
z_m = 1.0
yaw_deg = 90.0
u_mps = 0.4
rpm = 400.0
[[commands]]
at_s = 0.5
auto_depth = true
"#;

/// Each console operation made live before the step at 2.0 s runs as the same operation
/// timed `at_s = 2.0` in the file does: the two runs stay identical bit for bit.
#[test]
fn a_command_at_a_steps_time_does_what_the_live_control_did_then() {
    type Live = fn(&mut ScenarioRun);
    let pattern = MissionSpec::pattern(MissionKind::Box, 0.4, 1.0);
    let cases: Vec<(&str, String, Live)> = vec![
        ("neutral", "neutral = true".into(), |r| r.neutral()),
        (
            "mode",
            "mode = \"kinematic\"".into(),
            |r| assert!(r.set_mode(Mode::Kinematic)),
        ),
        (
            "mission_start",
            "mission_start = { kind = \"box\", law = \"spatial-tracking\", speed_mps = 0.4, depth_m = 1.0, s0_m = 4.0 }".into(),
            |r| {
                let spec = MissionSpec::pattern(MissionKind::Box, 0.4, 1.0);
                r.start_mission(&spec, Path::new("panel")).unwrap();
            },
        ),
        (
            "fins",
            "fins_deg = { rudder_stern_top = 7.3, rudder_stern_bottom = 7.3 }".into(),
            |r| assert!(r.sim.command_group("stern_rudder", 7.3f64.to_radians())),
        ),
        (
            "rpms",
            "rpms = { screw_port = 650.0 }".into(),
            |r| {
                let i = r.sim.model.actuator_index("screw_port").unwrap();
                r.sim.actuators.command(i, 650.0);
            },
        ),
        (
            "auto_course",
            "auto_course = true".into(),
            |r| {
                r.switch_holds(&HoldChanges {
                    course: Some(HoldChange::Current),
                    ..HoldChanges::default()
                })
            },
        ),
    ];
    assert_eq!(
        pattern,
        toml::from_str::<MissionSpec>(
            "kind = \"box\"\nlaw = \"spatial-tracking\"\nspeed_mps = 0.4\ndepth_m = 1.0\ns0_m = 4.0\n"
        )
        .unwrap(),
        "the table above is MissionSpec::pattern"
    );
    for (name, fields, live) in cases {
        let scheduled = load(&format!("{POOL_RUN}[[commands]]\nat_s = 2.0\n{fields}\n"));
        let mut a = ScenarioRun::new(&scheduled);
        let mut b = ScenarioRun::new(&load(POOL_RUN));
        while !a.finished() {
            if b.sim.step_index() == 200 {
                live(&mut b);
            }
            a.step().unwrap();
            b.step().unwrap();
            assert_eq!(
                fingerprint(&a),
                fingerprint(&b),
                "{name} at step {}",
                a.sim.step_index()
            );
        }
        // And the operation did something.
        let untouched = {
            let mut c = ScenarioRun::new(&load(POOL_RUN));
            while !c.finished() {
                c.step().unwrap();
            }
            fingerprint(&c)
        };
        assert_ne!(fingerprint(&a), untouched, "{name} changes the run");
    }
}

/// The example in `CommandSpec`'s documentation is a valid schedule.
#[test]
fn the_documented_console_commands_load_and_act() {
    let s = load(
        r#"
vehicle = "nps-auv-iii"
duration_s = 100.0
[[commands]]
at_s = 12.5
fins_deg = { rudder_stern_top = -10.0, rudder_stern_bottom = -10.0 }
rpms = { screw_port = 600.0 }
sonars = { "1" = false }
[[commands]]
at_s = 20.0
mission_start = { kind = "box", law = "spatial-tracking", speed_mps = 0.3, depth_m = 1.0, s0_m = 4.0 }
[[commands]]
at_s = 80.0
neutral = true
mode = "kinematic"
"#,
    );
    let mut r = ScenarioRun::new(&s);
    while r.sim.time_s() < 20.005 {
        r.step().unwrap();
    }
    assert_eq!(r.take_sonar_switches(), vec![(0, false)]);
    assert!(r.mission.is_some(), "the box flies from 20 s");
    while !r.finished() {
        r.step().unwrap();
    }
    assert!(r.mission.is_none() && r.sim.mode == Mode::Kinematic);
    assert!(r.sim.actuators.actuators.iter().all(|a| a.command == 0.0));
}

#[test]
fn a_command_acts_at_the_first_step_within_half_a_step_after_it() {
    let dt = 0.01;
    for (at_s, step) in [(0.0, 0), (0.03, 3), (0.0349, 3), (0.0351, 4), (2.003, 200)] {
        assert_eq!(due_step(at_s, dt), step, "{at_s}");
        let s = load(&format!(
            "vehicle = \"nps-auv-iii\"\nduration_s = 3.0\n[[commands]]\nat_s = {at_s:?}\nrpm = 100.0\n"
        ));
        let mut r = ScenarioRun::new(&s);
        while r.sim.step_index() < step {
            r.step().unwrap();
            assert_eq!(
                r.commanded("main"),
                Some(0.0),
                "{at_s}: not before step {step}"
            );
        }
        r.step().unwrap();
        assert_eq!(r.commanded("main"), Some(100.0), "{at_s}: at step {step}");
    }
    // A step's own time falls on that step, however far into the run.
    for k in (0..2_000_000u64).step_by(997) {
        assert_eq!(due_step(k as f64 * dt, dt), k);
        assert_eq!(due_step(k as f64 * 0.001, 0.001), k);
    }
}

#[test]
fn a_sonar_switch_is_handed_to_the_world_at_its_step() {
    let s = load(&format!(
        "{POOL_RUN}[[sensors.sonar]]\nname = \"fwd\"\n[[sensors.sonar]]\nname = \"aft\"\n\
         [[commands]]\nat_s = 1.0\nsonars = {{ aft = false, fwd = true }}\n"
    ));
    let mut r = ScenarioRun::new(&s);
    while r.sim.step_index() < 100 {
        r.step().unwrap();
        assert!(r.take_sonar_switches().is_empty());
    }
    r.step().unwrap();
    assert_eq!(r.take_sonar_switches(), vec![(1, false), (0, true)]);
    assert!(r.take_sonar_switches().is_empty());
}

/// A fin command while a hold holds leaves the hold's autopilot alone, as the fin bar does
/// live (the schedule used to reset it with every command).
#[test]
fn a_manual_command_under_a_hold_does_not_reset_the_hold() {
    let with = load(&format!(
        "{POOL_RUN}[[commands]]\nat_s = 3.0\nstern_plane_deg = 5.0\n"
    ));
    let (mut a, mut b) = (ScenarioRun::new(&with), ScenarioRun::new(&load(POOL_RUN)));
    while !a.finished() {
        if b.sim.step_index() == 300 {
            assert!(b.sim.command_group("stern_plane", 5f64.to_radians()));
        }
        a.step().unwrap();
        b.step().unwrap();
    }
    assert_eq!(fingerprint(&a), fingerprint(&b));
}

#[test]
fn every_shipped_scenario_reads_back_from_its_recording() {
    let mut n = 0;
    for entry in std::fs::read_dir(scenarios_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let s = Scenario::load(&path).unwrap();
        let end = s.spec.duration_s;
        let text = recording_text(&s, &[], end).unwrap();
        let back = Scenario::from_toml(Path::new("recording.toml"), &text)
            .unwrap_or_else(|e| panic!("{}: {e}\n{text}", path.display()));
        let mut expected = header_spec(&s);
        let dt = s.spec.dt_s;
        let last = due_step(end, dt);
        expected.commands = s
            .spec
            .commands
            .iter()
            .filter(|c| due_step(c.at_s, dt) < last)
            .map(|c| CommandSpec {
                at_s: due_step(c.at_s, dt) as f64 * dt,
                ..c.clone()
            })
            .collect();
        expected.casualties = s
            .spec
            .casualties
            .iter()
            .filter(|c| due_step(c.at_s, dt) < last)
            .cloned()
            .collect();
        expected
            .casualties
            .sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        assert_eq!(back.spec, expected, "{}", path.display());
        n += 1;
    }
    assert!(n >= 5, "the shipped scenarios: {n}");
}

#[test]
fn numbers_read_back_exactly() {
    let s = load(POOL_RUN);
    let awkward = [
        0.1 + 0.2,
        1e-7,
        -0.0,
        1.0 / 3.0,
        f64::MIN_POSITIVE,
        5e-324,
        1e300,
        -123456.789e10,
    ];
    let mut changes = Vec::new();
    for (k, v) in awkward.iter().enumerate() {
        let mut c = CommandSpec::fin_group(&s.model, "rudder", *v, k as f64 * 0.5).unwrap();
        c.rpms.insert("screw_port".into(), -v);
        c.depth_m = Some(v.abs());
        changes.push(c);
    }
    let mut spec = MissionSpec::pattern(MissionKind::Figure8, 0.1 + 0.2, 1.0 / 3.0);
    spec.s0_m = Some(2.0f64.sqrt());
    changes.push(CommandSpec {
        mission_start: Some(spec),
        ..CommandSpec::at(4.0)
    });
    let text = recording_text(&s, &changes, 8.0).unwrap();
    let back: dynasim_sim::scenario::ScenarioSpec = toml::from_str(&text).unwrap();
    let bits = |c: &CommandSpec| {
        let mut v: Vec<u64> = c.fins_deg.values().map(|x| x.to_bits()).collect();
        v.extend(c.rpms.values().map(|x| x.to_bits()));
        v.extend(c.depth_m.map(f64::to_bits));
        v
    };
    // The scenario's own command at 0.5 s comes after the change made live at 0.5 s.
    let ours: Vec<&CommandSpec> = back
        .commands
        .iter()
        .filter(|c| c.auto_depth.is_none())
        .collect();
    assert_eq!(ours.len(), changes.len());
    for (got, want) in ours.iter().zip(&changes) {
        assert_eq!(got.at_s.to_bits(), want.at_s.to_bits());
        assert_eq!(bits(got), bits(want));
        assert_eq!(got.mission_start, want.mission_start);
    }
    assert_eq!(back.commands[1].at_s, 0.5);
    assert_eq!(back.commands[2].auto_depth, Some(true), "{text}");
}

/// The vehicle file without its `[kinematic]` table, at `dir/boat.toml`.
fn vehicle_without_kinematics(dir: &Path) {
    let text = builtin_text("nps-auv-iii").unwrap();
    let start = text.find("\n[kinematic]\n").unwrap();
    let end = start + 1 + text[start + 1..].find("\n[").unwrap();
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(
        dir.join("boat.toml"),
        format!("{}{}", &text[..start], &text[end..]),
    )
    .unwrap();
}

#[test]
fn bad_console_commands_are_named_by_file_command_and_field() {
    const OK: &str =
        "vehicle = \"nps-auv-iii\"\nduration_s = 10.0\n[[commands]]\nat_s = 0.0\nrpm = 300.0\n";
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\nmission_start = {{ kind = \"box\", speed_mps = -1.0 }}\n"
    ));
    assert!(
        e.contains("commands[1].mission_start.speed_mps: expected a number > 0, got -1"),
        "{e}"
    );
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\nmission_start = {{ kind = \"waypoints\", speed_mps = 0.5 }}\n"
    ));
    assert!(e.contains("commands[1].mission_start"), "{e}");
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\nmission_start = {{ kind = \"box\", speed_mps = 0.5 }}\nmission_stop = true\n"
    ));
    assert!(
        e.contains("commands[1].mission_stop: contradicts mission_start"),
        "{e}"
    );
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\nmission_start = {{ kind = \"box\", speed_mps = 0.5 }}\nauto_depth = true\n"
    ));
    assert!(
        e.contains("commands[1].mission_start: a mission ends every hold"),
        "{e}"
    );
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\nsonars = {{ \"7\" = true }}\n"
    ));
    assert!(
        e.contains("commands[1].sonars.7: no sonar named `7` (known: 1, 2, 3, 4, 5)"),
        "{e}"
    );
    let e = scenario_error(&format!(
        "{OK}[[commands]]\nat_s = 1.0\nmission_start = {{ kind = \"box\", sped_mps = 0.5 }}\n"
    ));
    assert!(
        e.starts_with("bad.toml:8:") && e.contains("unknown field `sped_mps`"),
        "{e}"
    );
    let e = scenario_error(&format!("{OK}[[commands]]\nat_s = 1.0\nmode = \"hydro\"\n"));
    assert!(
        e.starts_with("bad.toml:8:") && e.contains("kinematic"),
        "{e}"
    );

    // Kinematic mode needs the vehicle's kinematic calibration.
    let dir = std::env::temp_dir().join(format!("dynasim-no-kinematic-{}", std::process::id()));
    vehicle_without_kinematics(&dir);
    let path = dir.join("bad.toml");
    let text = "vehicle = \"boat.toml\"\nduration_s = 10.0\n[[commands]]\nat_s = 0.0\nmode = \"dynamic\"\n[[commands]]\nat_s = 1.0\nmode = \"kinematic\"\n";
    let e = Scenario::from_toml(&path, text).unwrap_err().to_string();
    assert!(
        e.starts_with(&path.display().to_string())
            && e.contains("commands[1].mode: vehicle `nps-auv-iii` has no kinematic calibration"),
        "{e}"
    );
    let ok = text.replace("\"kinematic\"", "\"dynamic\"");
    let s = Scenario::from_toml(&path, &ok).unwrap();
    let mut r = ScenarioRun::new(&s);
    assert!(!r.set_mode(Mode::Kinematic), "refused live too");
    assert_eq!(r.sim.mode, Mode::Dynamic);
    let _ = std::fs::remove_dir_all(&dir);
}
