//! The Recorder (Magrino 1991, App. C §B): a session driven live through the console's
//! controls, recorded as it goes, replays headless to the same CSV log byte for byte; a
//! recording cut short (a crash) replays up to its last change.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use dynasim_sim::csv_log::CsvLog;
use dynasim_sim::holds::{HoldChange, HoldChanges};
use dynasim_sim::mission::{MissionKind, MissionSpec};
use dynasim_sim::recording::RecordingWriter;
use dynasim_sim::scenario::CommandSpec;
use dynasim_sim::steps::is_due;
use dynasim_sim::{Mode, Scenario};
use dynasim_world::{prepare, WorldRun};
use std::path::{Path, PathBuf};

/// The session's scenario: a vehicle file beside it (a relative path the recording must
/// resolve), the pool, a seeded varying current, a pillar, a casualty and a scheduled command.
const SESSION: &str = r#"
vehicle = "boat.toml"
terrain = "pool"
duration_s = 600.0
dt_s = 0.01
seed = 7
[initial]
u_mps = 0.3
rpm = 300.0
[current]
speed_mps = 0.02
direction_deg = 30.0
speed_sigma_mps = 0.01
direction_sigma_deg = 10.0
time_constant_s = 5.0
[[obstacles]]
shape = "cylinder"
centre_ned_m = [9.2, 26.0, 1.0]
radius_m = 0.5
height_m = 2.5
[[commands]]
at_s = 2.003
rudder_deg = 10.0
[[casualties]]
at_s = 31.0
actuator = "rudder_bow_top"
kind = "reduced"
effectiveness = 0.5
"#;

/// What the operator does, as the console would.
#[derive(Debug, Clone, Copy)]
enum Op {
    /// A fin bar (its group) to degrees.
    Fin(&'static str, f64),
    /// An RPM bar (its actuator) to rpm.
    Rpm(&'static str, f64),
    /// Box, Snake or Figure 8 from where the vehicle is.
    Pattern(MissionKind),
    /// Manual.
    Manual,
    /// Neutral.
    Neutral,
    /// An Auto box: 0 depth, 1 course, 2 speed.
    Hold(u8, bool),
    /// Hover.
    Hover(bool),
    /// The Dynamics box.
    Dynamics(bool),
    /// A sonar box.
    Sonar(usize, bool),
}

/// The session: (time, operation), in time order.
const OPS: [(f64, Op); 22] = [
    (1.0, Op::Rpm("screw_port", 500.0)),
    (1.0, Op::Rpm("screw_stbd", 500.0)),
    // The scheduled rudder_deg = 10 of 2.003 s acts at the same step, after this.
    (2.0, Op::Fin("stern_rudder", 7.3)),
    (3.5, Op::Hold(0, true)),
    // Just before a ping (every 0.1 s, taken at the end of the step): it must miss it.
    (4.99, Op::Sonar(0, false)),
    (6.0, Op::Dynamics(false)),
    (7.0, Op::Fin("bow_plane", -4.1)),
    (9.0, Op::Dynamics(true)),
    (10.0, Op::Pattern(MissionKind::Box)),
    (25.0, Op::Manual),
    (26.0, Op::Hold(1, true)),
    (26.0, Op::Hold(2, true)),
    // A manual input while the holds hold: it must not reset their autopilot.
    (30.0, Op::Fin("stern_plane", -5.0)),
    (32.0, Op::Hold(0, false)),
    (35.0, Op::Neutral),
    (35.99, Op::Sonar(0, true)),
    (36.0, Op::Rpm("screw_port", 400.0)),
    (36.0, Op::Rpm("screw_stbd", 400.0)),
    (38.0, Op::Fin("rudder", 20.0)),
    (40.0, Op::Hover(true)),
    (44.0, Op::Hover(false)),
    (44.5, Op::Pattern(MissionKind::Figure8)),
];

/// The session's length in steps.
const END_STEP: u64 = 4600;

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dynasim-recording-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("session")).unwrap();
    std::fs::create_dir_all(d.join("records")).unwrap();
    d
}

/// The session's scenario, written to `dir/session/` with its vehicle file beside it.
fn session(dir: &Path) -> (Scenario, Option<dynasim_world::Terrain>) {
    let vehicle = dynasim_sim::catalog::builtin_text("nps-auv-iii").unwrap();
    std::fs::write(dir.join("session/boat.toml"), vehicle).unwrap();
    let path = dir.join("session/session.toml");
    std::fs::write(&path, SESSION).unwrap();
    let mut s = Scenario::load(&path).unwrap();
    let t = prepare(&mut s).unwrap();
    (s, t)
}

/// Carries out `op` at time `t` through the live controls, as the console does, and returns
/// the change it records.
fn perform(w: &mut WorldRun, op: Op, t: f64) -> CommandSpec {
    let run = &mut w.run;
    let mut c = CommandSpec::at(t);
    match op {
        Op::Fin(group, deg) => {
            assert!(run.sim.command_group(group, deg.to_radians()));
            c = CommandSpec::fin_group(&run.sim.model, group, deg, t).unwrap();
        }
        Op::Rpm(name, rpm) => {
            let i = run.sim.model.actuator_index(name).unwrap();
            run.sim.actuators.command(i, rpm);
            c = CommandSpec::propeller(&run.sim.model, i, rpm, t).unwrap();
        }
        Op::Pattern(kind) => {
            let nav = run.nav_state();
            let spec = MissionSpec::pattern(
                kind,
                nav.velocity_rel_body_mps.x.max(0.3),
                nav.position_ned_m.z.max(0.3),
            );
            run.start_mission(&spec, Path::new("control panel"))
                .unwrap();
            c.mission_start = Some(spec);
        }
        Op::Manual => {
            run.stop_mission();
            c.mission_stop = true;
        }
        Op::Neutral => {
            run.neutral();
            c.neutral = true;
        }
        Op::Hold(which, on) => {
            let change = Some(if on {
                HoldChange::Current
            } else {
                HoldChange::Off
            });
            let mut h = HoldChanges::default();
            match which {
                0 => (h.depth, c.auto_depth) = (change, Some(on)),
                1 => (h.course, c.auto_course) = (change, Some(on)),
                _ => (h.speed, c.auto_speed) = (change, Some(on)),
            }
            run.switch_holds(&h);
        }
        Op::Hover(on) => {
            run.switch_holds(&HoldChanges {
                hover: Some(on),
                ..HoldChanges::default()
            });
            c.hover = Some(on);
        }
        Op::Dynamics(dynamic) => {
            let mode = if dynamic {
                Mode::Dynamic
            } else {
                Mode::Kinematic
            };
            assert!(run.set_mode(mode));
            c.mode = Some(mode);
        }
        Op::Sonar(index, on) => {
            assert!(w.sensors.switch_sonar(index, on));
            c = CommandSpec::sonar(&w.sensors.spec, index, on, t).unwrap();
        }
    }
    c
}

/// A CSV log of every step, as `dynasim run` writes it.
fn csv_for(w: &WorldRun) -> CsvLog<Vec<u8>> {
    CsvLog::with_columns(Vec::new(), &w.run, &w.csv_columns()).unwrap()
}

/// What a live session left: its CSV log, its events, the recording, and a copy of the
/// recording as it stood after each change (what a crash right then would leave).
struct Live {
    csv: Vec<u8>,
    events: Vec<String>,
    recording: PathBuf,
    after_each_change: Vec<(f64, Vec<u8>)>,
}

/// The session driven step by step as the window drives it: each step's row is logged, then
/// the operator's changes due are made (between steps) and recorded, then the step runs.
fn live_session(dir: &Path) -> Live {
    let (s, terrain) = session(dir);
    let dt = s.spec.dt_s;
    let mut w = WorldRun::new(&s, terrain);
    w.run.run_endlessly();
    let mut csv = csv_for(&w);
    let recording = dir.join("records/recording.toml");
    let mut writer = RecordingWriter::create(&recording, &s, &[], 0.0).unwrap();
    let mut ops = OPS.iter().peekable();
    let mut after_each_change = Vec::new();
    loop {
        let cells = w.csv_cells();
        csv.record_with(&w.run, &cells).unwrap();
        let k = w.run.sim.step_index();
        if k == END_STEP {
            break;
        }
        let t = w.run.sim.time_s();
        while let Some(&(_, op)) = ops.next_if(|(at, _)| is_due(*at, t, dt)) {
            let change = perform(&mut w, op, t);
            writer.record(&change).unwrap();
            let now = std::fs::read(&recording).unwrap();
            let text = String::from_utf8(now.clone()).unwrap();
            Scenario::from_toml(&recording, &text)
                .unwrap_or_else(|e| panic!("valid after the change at {t} s: {e}"));
            after_each_change.push((t, now));
        }
        w.step().unwrap();
        if k % 100 == 0 {
            writer.mark(w.run.sim.time_s()).unwrap();
        }
    }
    assert!(ops.next().is_none(), "every operation was made");
    writer.finish(w.run.sim.time_s()).unwrap();
    Live {
        csv: csv.into_inner(),
        events: w.events.iter().map(ToString::to_string).collect(),
        recording,
        after_each_change,
    }
}

/// `dynasim run` on a recording: its CSV log (every step) and events.
fn replay(path: &Path) -> (Vec<u8>, Vec<String>) {
    let mut s = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let t = prepare(&mut s).unwrap();
    let mut w = WorldRun::new(&s, t);
    let mut csv = csv_for(&w);
    loop {
        let cells = w.csv_cells();
        csv.record_with(&w.run, &cells).unwrap();
        if w.finished() {
            break;
        }
        w.step().unwrap();
    }
    let events = w.events.iter().map(ToString::to_string).collect();
    (csv.into_inner(), events)
}

/// The first `n` lines of `csv` (the header and `n − 1` rows).
fn first_lines(csv: &[u8], n: usize) -> &[u8] {
    let end = csv
        .iter()
        .enumerate()
        .filter(|(_, &b)| b == b'\n')
        .nth(n - 1)
        .map_or(csv.len(), |(i, _)| i + 1);
    &csv[..end]
}

fn lines(csv: &[u8]) -> usize {
    csv.iter().filter(|&&b| b == b'\n').count()
}

/// The first line where two logs differ, for the failure message.
fn first_difference(a: &[u8], b: &[u8]) -> String {
    let (a, b) = (String::from_utf8_lossy(a), String::from_utf8_lossy(b));
    for (i, (x, y)) in a.lines().zip(b.lines()).enumerate() {
        if x != y {
            return format!("line {}:\n live:   {x}\n replay: {y}", i + 1);
        }
    }
    format!("lengths {} and {}", a.len(), b.len())
}

#[test]
fn a_live_session_replays_bit_for_bit_from_its_recording() {
    let dir = scratch("replay");
    let live = live_session(&dir);
    let text = std::fs::read_to_string(&live.recording).unwrap();
    assert_eq!(
        text.lines().filter(|l| *l == "[[commands]]").count(),
        OPS.len() + 1,
        "every change and the scheduled command: {text}"
    );
    assert_eq!(
        text.lines().filter(|l| *l == "[[casualties]]").count(),
        1,
        "the casualty: {text}"
    );
    assert!(
        text.contains("duration_s = 46.0 "),
        "the session's end: {text}"
    );
    assert!(
        text.contains("boat.toml\"") && !text.contains("vehicle = \"boat.toml\""),
        "the vehicle file by an absolute path: {text}"
    );
    let (csv, events) = replay(&live.recording);
    assert_eq!(lines(&csv), END_STEP as usize + 2, "header and every step");
    assert!(
        csv == live.csv,
        "the replay's log differs from the live one at {}",
        first_difference(&live.csv, &csv)
    );
    assert_eq!(events, live.events);
    // The session did what it says: the sonar went blank and came back, the mission flew.
    let log = String::from_utf8(csv).unwrap();
    let header: Vec<&str> = log.lines().next().unwrap().split(',').collect();
    let sonar = header.iter().position(|c| *c == "sonar_1_m").unwrap();
    let cell = |t_s: f64| -> String {
        let row = (t_s / 0.01).round() as usize + 1;
        let line = log.lines().nth(row).unwrap();
        line.split(',').nth(sonar).unwrap().to_string()
    };
    assert!(!cell(4.99).is_empty() && cell(5.0).is_empty() && cell(35.99).is_empty());
    assert!(!cell(36.0).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_recording_cut_short_replays_up_to_its_last_change() {
    let dir = scratch("cut");
    let live = live_session(&dir);
    // As a crash right after a change leaves it: valid, ending at that change.
    for &(t, ref bytes) in live.after_each_change.iter().step_by(4) {
        let path = dir.join(format!("records/crash-{t}.toml"));
        std::fs::write(&path, bytes).unwrap();
        let (csv, _) = replay(&path);
        let rows = (t / 0.01).round() as usize + 1;
        assert_eq!(lines(&csv), rows + 1, "replays to {t} s");
        let expected = first_lines(&live.csv, rows + 1);
        assert!(
            csv == expected,
            "cut at {t} s: {}",
            first_difference(expected, &csv)
        );
    }
    // The finished file cut after its first ten commands: it still loads, and replays the
    // session exactly up to the eleventh.
    let text = std::fs::read_to_string(&live.recording).unwrap();
    let cut_at = text.match_indices("\n[[commands]]").nth(10).unwrap().0;
    let path = dir.join("records/cut.toml");
    std::fs::write(&path, &text[..cut_at + 1]).unwrap();
    let (csv, _) = replay(&path);
    let next: f64 = text[cut_at..]
        .lines()
        .find_map(|l| l.strip_prefix("at_s = "))
        .unwrap()
        .parse()
        .unwrap();
    let rows = (next / 0.01).round() as usize + 1;
    let expected = first_lines(&live.csv, rows + 1);
    assert!(
        first_lines(&csv, rows + 1) == expected,
        "up to {next} s: {}",
        first_difference(expected, first_lines(&csv, rows + 1))
    );
    assert!(
        csv != live.csv,
        "without the later changes the run goes another way"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
