//! Fuzzed measured runs (`dynasim compare`'s logs): dynasim's own CSV and a foreign one with
//! its map, mutated by structure-aware edits (cells replaced by awkward numbers, rows dropped,
//! doubled, moved or taken from the other log, header names swapped, bytes changed, the file
//! cut short), read as `dynasim compare` reads them and, when accepted, replayed. Every case
//! ends in a comparison with finite figures (or a replay the step guard stopped, said so) or
//! a one-line error naming the log or the map; never a panic or a hang.
//!
//! `DYNASIM_FUZZ_CASES=1000000 cargo test -p dynasim-sim --test fuzz_log -- --nocapture` is
//! the long mode.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

#[path = "../../world/tests/mutate/mod.rs"]
mod mutate;

use dynasim_sim::compare::log::{wanted, Log, LogMap};
use dynasim_sim::compare::table::read_csv_from;
use dynasim_sim::compare::{compare, Start};
use dynasim_sim::csv_log::CsvLog;
use dynasim_sim::scenario_run::ScenarioRun;
use dynasim_sim::Scenario;
use mutate::{apply, dictionary, edit, fuzz, words};
use std::path::Path;

/// A short run of the NPS AUV with a rudder and a plane step, logged at 10 Hz.
fn own_log() -> (Scenario, String) {
    let s = Scenario::from_toml(
        Path::new("fuzz.toml"),
        "vehicle = \"nps-auv\"\nduration_s = 4.0\ndt_s = 0.02\n[initial]\nz_m = 10.0\nu_mps = 1.5\n\
         rpm = 1200.0\n[[commands]]\nat_s = 1.0\nrudder_deg = 10.0\nstern_plane_deg = -3.0\n",
    )
    .unwrap();
    let mut run = ScenarioRun::new(&s);
    let mut log = CsvLog::new(Vec::new(), &run).unwrap();
    loop {
        if run.sim.step_index() % 5 == 0 {
            log.record(&run).unwrap();
        }
        if run.finished() {
            break;
        }
        run.step().unwrap();
    }
    (s, String::from_utf8(log.into_inner()).unwrap())
}

const MAP: &str = r#"time = { column = "time_ms", unit = "ms" }
frame = "enu"
max_gap_s = 0.5
[columns]
x_m = { column = "east", unit = "m" }
y_m = { column = "north", unit = "m" }
z_m = { column = "up", unit = "ft" }
yaw_rad = { column = "heading", unit = "deg", scale = -1.0, offset = 90.0 }
u_mps = { column = "speed", unit = "kn" }
[initial]
roll_rad = { value = 0.0, unit = "deg" }
pitch_rad = { value = 0.0, unit = "deg" }
v_mps = { value = 0.0, unit = "m/s" }
w_mps = { value = 0.0, unit = "m/s" }
p_radps = { value = 0.0, unit = "rad/s" }
q_radps = { value = 0.0, unit = "rad/s" }
r_radps = { value = 0.0, unit = "deg/s" }
[actuators]
"group:rudder" = { column = "rudder", unit = "deg" }
screw = { column = "rpm", unit = "rps", scale = 0.016666666666666666 }
[fixed]
"group:stern_plane" = { value = 0.0, unit = "deg" }
"group:bow_plane" = { value = 0.0, unit = "rad" }
"#;

/// A foreign log for [`MAP`].
fn foreign_log() -> String {
    let mut out = String::from("time_ms,east,north,up,heading,speed,rudder,rpm\n");
    for k in 0..40 {
        let t = f64::from(k) * 0.1;
        let rudder = if t >= 1.0 { 10.0 } else { 0.0 };
        out.push_str(&format!(
            "{},{},{},{},90,{},{rudder},1200\n",
            t * 1000.0,
            0.0,
            1.5 * t,
            -10.0 / 0.3048,
            1.5 * 3600.0 / 1852.0
        ));
    }
    out
}

#[test]
fn fuzzed_logs_and_maps_end_in_a_comparison_or_a_one_line_error() {
    let (s, own) = own_log();
    let seeds: &'static [String] =
        Box::leak(vec![own, foreign_log(), MAP.to_string()].into_boxed_slice());
    let refs: Vec<&str> = seeds.iter().map(String::as_str).collect();
    let lines = dictionary(&refs);
    let mut names: Vec<String> = wanted(&s.model, None);
    names.extend(
        [
            "time_ms",
            "east",
            "heading",
            "group:rudder",
            "screw",
            "deg",
            "kn",
            "furlong",
        ]
        .map(String::from),
    );
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let words = words(&refs, &names);
    let strategy = (
        0..2usize,
        proptest::collection::vec(edit(lines, words), 0..4),
        proptest::collection::vec(edit(lines, words), 0..3),
    );
    let tally = fuzz(
        "measured log",
        17,
        300,
        strategy,
        |_, (which, log_edits, map_edits), tally| {
            let log_text = apply(&seeds[which], &log_edits);
            let map_text = apply(&seeds[2], &map_edits);
            let log_path = Path::new(if which == 0 { "own.csv" } else { "foreign.csv" });
            let map_path = Path::new("fuzzed-map.toml");
            let outcome = (|| -> Result<(), String> {
                let map: Option<LogMap> = if which == 0 {
                    None
                } else {
                    let text = String::from_utf8(map_text)
                        .map_err(|_| format!("{}: not UTF-8", map_path.display()))?;
                    Some(
                        dynasim_sim::error::parse_toml(map_path, &text)
                            .map_err(|e| e.to_string())?,
                    )
                };
                let cols = read_csv_from(
                    log_path,
                    log_text.as_slice(),
                    &wanted(&s.model, map.as_ref()),
                )
                .map_err(|e| e.to_string())?;
                let log = Log::build(&cols, &s.model, map.as_ref(), Some(map_path))
                    .map_err(|e| e.to_string())?;
                let start = Start::FromLog {
                    dt_s: 0.02,
                    mode: s.spec.mode,
                };
                let c = compare(&s.model, &log, start)
                    .map_err(|e| format!("{}: {e}", log_path.display()))?;
                assert!(c.rows >= 1 && c.rows <= log.rows(), "{c:?}");
                for ch in &c.channels {
                    let finite = ch.rms.is_finite() && ch.max_abs.is_finite();
                    assert!(finite || c.stopped.is_some(), "{ch:?}");
                }
                if let Some(why) = &c.stopped {
                    assert!(!why.contains('\n'), "{why}");
                }
                Ok(())
            })();
            // An error names the log or the map.
            let named = match &outcome {
                Err(e) if e.contains("fuzzed-map.toml") => "fuzzed-map.toml",
                _ => log_path.to_str().unwrap(),
            };
            tally.check(&outcome, named)
        },
    );
    assert!(
        tally.accepted > 0 && tally.refused > 0,
        "{} accepted, {} refused",
        tally.accepted,
        tally.refused
    );
}
