//! Measured runs against the model (`dynasim compare`): dynasim's own CSV replayed with its
//! scenario gives the run back bit for bit; a tuned model's figures equal a direct
//! computation; a foreign log through a map (other names, units, frame, sign, timing) gives
//! the same replay; bad logs and maps get errors naming the file, the line and the column.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use dynasim_sim::compare::log::{wanted, Log, LogMap, CHANNELS};
use dynasim_sim::compare::table::{read_csv, read_csv_from};
use dynasim_sim::compare::{compare, Comparison, Start};
use dynasim_sim::csv_log::CsvLog;
use dynasim_sim::environment::Water;
use dynasim_sim::scenario_run::ScenarioRun;
use dynasim_sim::tuning::Tuning;
use dynasim_sim::{Scenario, VehicleModel};
use std::path::Path;

/// The NPS AUV flying a waypoint mission (two legs, a turn) in a current that varies (a seeded Gauss–Markov part).
const MISSION: &str = r#"
vehicle = "nps-auv"
duration_s = 60.0
dt_s = 0.02
seed = 7
[initial]
z_m = 10.0
u_mps = 1.5
rpm = 1200.0
[current]
speed_mps = 0.2
direction_deg = 60.0
speed_sigma_mps = 0.05
direction_sigma_deg = 10.0
time_constant_s = 20.0
[mission]
kind = "waypoints"
law = "los"
speed_mps = 1.5
lookahead_m = 10.0
[[mission.waypoints]]
x_m = 0.0
y_m = 0.0
z_m = 10.0
[[mission.waypoints]]
x_m = 40.0
y_m = 0.0
z_m = 12.0
[[mission.waypoints]]
x_m = 40.0
y_m = 40.0
z_m = 10.0
"#;

/// The REMUS 100 with open-loop commands only: rudder and plane steps (the same in any run of
/// it, whatever the vehicle's coefficients).
const OPEN_LOOP: &str = r#"
vehicle = "remus100"
duration_s = 40.0
dt_s = 0.02
[initial]
z_m = 10.0
u_mps = 1.4
rpm = 1400.0
[[commands]]
at_s = 2.0
rudder_deg = 8.0
[[commands]]
at_s = 12.0
rudder_deg = -8.0
stern_plane_deg = 4.0
[[commands]]
at_s = 25.0
rudder_deg = 0.0
stern_plane_deg = -2.0
"#;

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml(Path::new("test.toml"), text).unwrap()
}

/// The scenario run to its end, its CSV logged every `every` steps.
fn logged(s: &Scenario, every: u64) -> String {
    let mut run = ScenarioRun::new(s);
    let mut log = CsvLog::new(Vec::new(), &run).unwrap();
    loop {
        if run.sim.step_index() % every == 0 {
            log.record(&run).unwrap();
        }
        if run.finished() {
            break;
        }
        run.step().unwrap();
    }
    String::from_utf8(log.into_inner()).unwrap()
}

fn own_log(text: &str, model: &VehicleModel) -> Log {
    let cols = read_csv_from(Path::new("run.csv"), text.as_bytes(), &wanted(model, None)).unwrap();
    Log::build(&cols, model, None, None).unwrap()
}

/// The column `name` of a CSV text.
fn column(text: &str, name: &str) -> Vec<f64> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn our_own_log_replayed_with_its_scenario_is_the_run_bit_for_bit() {
    let s = scenario(MISSION);
    let text = logged(&s, 1);
    let log = own_log(&text, &s.model);
    let start = Start::Simulation(Box::new(ScenarioRun::initial_simulation(&s)));
    let c = compare(&s.model, &log, start).unwrap();
    assert_eq!(c.rows, log.rows());
    assert_eq!(c.stopped, None);
    assert_eq!(c.channels.len(), 12);
    for ch in &c.channels {
        assert_eq!((ch.rms, ch.max_abs), (0.0, 0.0), "{ch:?}");
    }
    // The box turned and the current moved it: the channels were not trivially zero.
    let yaw = c.channel("yaw_rad").unwrap();
    assert!(yaw.measured_spread > 0.5, "{yaw:?}");
    // From the log's first row instead (its attitude rebuilt from Euler angles, the current
    // held from each row): the same run to rounding.
    let from_log = compare(
        &s.model,
        &log,
        Start::FromLog {
            dt_s: s.spec.dt_s,
            mode: s.spec.mode,
        },
    )
    .unwrap();
    for ch in &from_log.channels {
        assert!(ch.max_abs < 1e-6, "{ch:?}");
    }
    // Logged every tenth step, the commands between rows are the next row's: close, not
    // exact.
    let sparse = own_log(&logged(&s, 10), &s.model);
    let start = Start::Simulation(Box::new(ScenarioRun::initial_simulation(&s)));
    let c = compare(&s.model, &sparse, start).unwrap();
    assert_eq!(c.rows, sparse.rows());
    let x = c.channel("x_m").unwrap();
    assert!(x.max_abs < 0.5, "{x:?}");
}

/// The RMS and worst difference of `name` between two CSV texts, computed directly.
fn direct(a: &str, b: &str, name: &str) -> (f64, f64) {
    let (x, y) = (column(a, name), column(b, name));
    let angle = name.ends_with("_rad");
    let d: Vec<f64> = x
        .iter()
        .zip(&y)
        .map(|(p, q)| {
            let d = q - p;
            if angle {
                (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
            } else {
                d
            }
        })
        .collect();
    let rms = (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt();
    (rms, d.iter().fold(0.0, |m: f64, v| m.max(v.abs())))
}

#[test]
fn a_tuned_vehicles_figures_equal_a_direct_computation() {
    let s = scenario(OPEN_LOOP);
    let base = logged(&s, 1);
    // The same commands flown by the REMUS 100 with its yaw damping halved: the "measured"
    // run the tuned model is compared with is the base one.
    let key = "hydro.N.\"u*r\"";
    let text = dynasim_sim::catalog::builtin_text("remus100").unwrap();
    let mut t = Tuning::from_text(Path::new("remus100.toml"), text, Water::default()).unwrap();
    let halved = 0.5 * t.get(key).unwrap().base;
    let tuned_model = t.set(key, halved).unwrap();
    let mut tuned = s.clone();
    tuned.model = tuned_model.clone();
    let tuned_text = logged(&tuned, 1);
    let log = own_log(&base, &s.model);
    let start = Start::Simulation(Box::new(ScenarioRun::initial_simulation(&s)));
    let c = compare(&tuned_model, &log, start).unwrap();
    let mut differs = 0;
    for ch in &c.channels {
        let (rms, max) = direct(&base, &tuned_text, ch.name);
        assert!(
            (ch.rms - rms).abs() <= 1e-12 * rms.max(1e-300)
                && (ch.max_abs - max).abs() <= 1e-12 * max.max(1e-300),
            "{}: {} {} against {rms} {max}",
            ch.name,
            ch.rms,
            ch.max_abs
        );
        if rms > 0.0 {
            differs += 1;
        }
    }
    // Yaw damping halved changes the turn: heading, sway, yaw rate and the track at least.
    assert!(differs >= 4, "{:?}", c.channels);
    let yaw = c.channel("yaw_rad").unwrap();
    assert!(yaw.rms > 0.01, "{yaw:?}");
}

/// `text` (our CSV) as a foreign logger might write it: ENU and FLU, degrees, milliseconds,
/// knots for surge, other names, the rudder's sign reversed, each command logged when it was
/// sent (the row before dynasim logs it), the stern planes not logged (held at their trim).
fn foreign(text: &str) -> String {
    let get = |n: &str| column(text, n);
    let (t, x, y, z) = (get("t_s"), get("x_m"), get("y_m"), get("z_m"));
    let (roll, pitch, yaw) = (get("roll_rad"), get("pitch_rad"), get("yaw_rad"));
    let (u, v, w) = (get("u_mps"), get("v_mps"), get("w_mps"));
    let (p, q, r) = (get("p_radps"), get("q_radps"), get("r_radps"));
    let rudder = get("fin_rudder_top_cmd_rad");
    let rpm = get("screw_cmd_rpm");
    let mut out = String::from(
        "time_ms,east,north,up,roll_deg,pitch_deg,heading_enu_deg,speed_kn,sway_flu,heave_flu,p_dps,q_dps,r_dps,rudder_cmd_deg,rpm\n",
    );
    let n = t.len();
    for k in 0..n {
        let next = (k + 1).min(n - 1);
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            t[k] * 1000.0,
            y[k],
            x[k],
            -z[k],
            roll[k].to_degrees(),
            -pitch[k].to_degrees(),
            (std::f64::consts::FRAC_PI_2 - yaw[k]).to_degrees(),
            u[k] * 3600.0 / 1852.0,
            -v[k],
            -w[k],
            p[k].to_degrees(),
            -q[k].to_degrees(),
            -r[k].to_degrees(),
            -rudder[next].to_degrees(),
            rpm[next],
        ));
    }
    out
}

const MAP: &str = r#"
time = { column = "time_ms", unit = "ms" }
frame = "enu"
commands = "held-from"
[columns]
x_m = { column = "east", unit = "m" }
y_m = { column = "north", unit = "m" }
z_m = { column = "up", unit = "m" }
roll_rad = { column = "roll_deg", unit = "deg" }
pitch_rad = { column = "pitch_deg", unit = "deg" }
yaw_rad = { column = "heading_enu_deg", unit = "deg" }
u_mps = { column = "speed_kn", unit = "kn" }
v_mps = { column = "sway_flu", unit = "m/s" }
w_mps = { column = "heave_flu", unit = "m/s" }
p_radps = { column = "p_dps", unit = "deg/s" }
q_radps = { column = "q_dps", unit = "deg/s" }
r_radps = { column = "r_dps", unit = "deg/s" }
[actuators]
"group:rudder" = { column = "rudder_cmd_deg", unit = "deg", scale = -1.0 }
screw = { column = "rpm", unit = "rpm" }
[fixed]
"group:stern_plane" = { value = 0.0, unit = "deg" }
"#;

fn map(text: &str) -> LogMap {
    dynasim_sim::error::parse_toml(Path::new("map.toml"), text).unwrap()
}

#[test]
fn a_foreign_log_through_a_map_replays_as_our_own() {
    // Rudder steps only: the stern planes stay at 0 (the map holds them there).
    let s = scenario(
        &OPEN_LOOP
            .replace("stern_plane_deg = 4.0\n", "")
            .replace("stern_plane_deg = -2.0\n", ""),
    );
    let ours = logged(&s, 1);
    let theirs = foreign(&ours);
    let m = map(MAP);
    let cols = read_csv_from(
        Path::new("theirs.csv"),
        theirs.as_bytes(),
        &wanted(&s.model, Some(&m)),
    )
    .unwrap();
    let log = Log::build(&cols, &s.model, Some(&m), Some(Path::new("map.toml"))).unwrap();
    let reference = own_log(&ours, &s.model);
    for k in 0..12 {
        let (a, b) = (
            log.channels[k].as_ref().unwrap(),
            reference.channels[k].as_ref().unwrap(),
        );
        for (x, y) in a.iter().zip(b) {
            let d = if (3..6).contains(&k) {
                dynasim_sim::math::wrap_pi(x - y)
            } else {
                x - y
            };
            assert!(d.abs() < 1e-9, "{}: {x} against {y}", CHANNELS[k].0);
        }
    }
    let start = Start::FromLog {
        dt_s: s.spec.dt_s,
        mode: s.spec.mode,
    };
    let c: Comparison = compare(&s.model, &log, start).unwrap();
    for ch in &c.channels {
        assert!(ch.max_abs < 1e-6, "{ch:?}");
    }
    let yaw = c.channel("yaw_rad").unwrap();
    assert!(yaw.measured_spread > 0.3, "{yaw:?}");
}

/// The error for `csv` (a log of the NPS AUV) read through `map_text` (or as our own).
fn error(csv: &str, map_text: Option<&str>) -> String {
    let model = common::vehicle("nps-auv");
    let m = map_text.map(map);
    let r = read_csv_from(
        Path::new("bad.csv"),
        csv.as_bytes(),
        &wanted(&model, m.as_ref()),
    )
    .and_then(|cols| Log::build(&cols, &model, m.as_ref(), Some(Path::new("map.toml"))));
    let e = r.expect_err("refused").to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    e
}

const SMALL_MAP: &str = r#"
time = { column = "t", unit = "s" }
[columns]
x_m = { column = "x", unit = "m" }
yaw_rad = { column = "hdg", unit = "deg" }
[initial]
y_m = { value = 0.0, unit = "m" }
z_m = { value = 5.0, unit = "m" }
roll_rad = { value = 0.0, unit = "rad" }
pitch_rad = { value = 0.0, unit = "rad" }
u_mps = { value = 1.5, unit = "m/s" }
v_mps = { value = 0.0, unit = "m/s" }
w_mps = { value = 0.0, unit = "m/s" }
p_radps = { value = 0.0, unit = "rad/s" }
q_radps = { value = 0.0, unit = "rad/s" }
r_radps = { value = 0.0, unit = "rad/s" }
[actuators]
"group:rudder" = { column = "rud", unit = "deg" }
"group:main" = { column = "rpm", unit = "rpm" }
[fixed]
"group:stern_plane" = { value = 0.0, unit = "deg" }
"group:bow_plane" = { value = 0.0, unit = "deg" }
"#;

#[test]
fn bad_logs_and_maps_are_refused_naming_the_line_and_the_column() {
    let good = "t,x,hdg,rud,rpm\n0,0,0,0,1000\n0.1,0.15,0,0,1000\n0.2,0.3,0,1,1000\n";
    let model = common::vehicle("nps-auv");
    // The good one reads.
    let m = map(SMALL_MAP);
    let cols = read_csv_from(
        Path::new("ok.csv"),
        good.as_bytes(),
        &wanted(&model, Some(&m)),
    )
    .unwrap();
    Log::build(&cols, &model, Some(&m), None).unwrap();
    let with = |row: &str| format!("t,x,hdg,rud,rpm\n0,0,0,0,1000\n{row}\n0.3,0.45,0,1,1000\n");
    for (csv, map_text, needles) in [
        // A missing column: named, with what the header has.
        (
            "t,x,rud,rpm\n0,0,0,1000\n0.1,0.1,0,1000\n",
            Some(SMALL_MAP),
            vec!["column `hdg`", "no such column", "t, x, rud, rpm"],
        ),
        // Time out of order, and a repeated time.
        (
            &*with("0.05,0.1,0,0,1000").replace("0.3,", "0.04,"),
            Some(SMALL_MAP),
            vec!["bad.csv:4", "column `t`", "not after"],
        ),
        (
            &*with("0,0.1,0,0,1000"),
            Some(SMALL_MAP),
            vec!["bad.csv:3", "column `t`", "not after"],
        ),
        // A gap.
        (
            "t,x,hdg,rud,rpm\n0,0,0,0,1\n0.1,0,0,0,1\n0.2,0,0,0,1\n9.0,0,0,0,1\n",
            Some(SMALL_MAP),
            vec!["bad.csv:5", "a gap of 8.800 s"],
        ),
        // NaN, infinite, empty and non-numeric cells.
        (
            &*with("0.1,NaN,0,0,1000"),
            Some(SMALL_MAP),
            vec!["bad.csv:3", "column `x`", "not a number"],
        ),
        (
            &*with("0.1,0.1,inf,0,1000"),
            Some(SMALL_MAP),
            vec!["bad.csv:3", "column `hdg`", "infinite"],
        ),
        (
            &*with("0.1,0.1,0,,1000"),
            Some(SMALL_MAP),
            vec!["bad.csv:3", "column `rud`", "empty"],
        ),
        (
            &*with("0.1,0.1,0,abc,1000"),
            Some(SMALL_MAP),
            vec!["bad.csv:3", "column `rud`", "`abc` is not a number"],
        ),
        // Extreme but finite: beyond any vehicle, in a cell and in the map.
        (
            &*with("0.1,1e300,0,0,1000"),
            Some(SMALL_MAP),
            vec![
                "bad.csv:3",
                "column `x`",
                "1e300 m is 1e300 m in SI",
                "at most 1e8 m",
            ],
        ),
        (
            good,
            Some(&*SMALL_MAP.replace("u_mps = { value = 1.5,", "u_mps = { value = 1e9,")),
            vec!["initial.u_mps.value", "at most 1e3 m/s"],
        ),
        // A short row.
        (
            &*with("0.1,0.1,0,0"),
            Some(SMALL_MAP),
            vec!["line 3", "4 cells, the header 5"],
        ),
        // Empty, header only, one row.
        ("", Some(SMALL_MAP), vec!["header", "empty"]),
        (
            "t,x,hdg,rud,rpm\n0,0,0,0,1000\n",
            Some(SMALL_MAP),
            vec!["1 row(s)", "at least two"],
        ),
        // A blank line inside.
        (
            "t,x,hdg,rud,rpm\n0,0,0,0,1\n\n0.2,0,0,0,1\n",
            Some(SMALL_MAP),
            vec!["line 3", "blank line"],
        ),
        // Units the map does not name.
        (
            good,
            Some(&*SMALL_MAP.replace(
                "unit = \"deg\" }\n\"group:main\"",
                "unit = \"grad\" }\n\"group:main\"",
            )),
            vec![
                "map.toml",
                "actuators.group:rudder.unit",
                "`grad`",
                "rad, deg",
            ],
        ),
        (
            good,
            Some(&*SMALL_MAP.replace(
                "{ column = \"t\", unit = \"s\" }",
                "{ column = \"t\", unit = \"fortnight\" }",
            )),
            vec!["time.unit", "s, ms, us"],
        ),
        // A channel dynasim does not know; an actuator the vehicle does not have; one not given.
        (
            good,
            Some(&*SMALL_MAP.replace(
                "[initial]",
                "[columns.heading]\ncolumn = \"hdg\"\nunit = \"deg\"\n[initial]",
            )),
            vec!["columns.heading", "x_m, y_m"],
        ),
        (
            good,
            Some(&*SMALL_MAP.replace("\"group:bow_plane\"", "\"thruster\"")),
            vec!["fixed.thruster", "no actuator or group", "group:rudder"],
        ),
        (
            good,
            Some(&*SMALL_MAP.replace(
                "\"group:bow_plane\" = { value = 0.0, unit = \"deg\" }\n",
                "",
            )),
            vec!["actuators", "no command for", "bow_plane"],
        ),
        // A state neither logged nor given.
        (
            good,
            Some(&*SMALL_MAP.replace("u_mps = { value = 1.5, unit = \"m/s\" }\n", "")),
            vec!["initial", "no u_mps"],
        ),
        // Our own CSV from another vehicle.
        (
            "t_s,x_m\n0,0\n0.1,0\n",
            None,
            vec!["column `y_m`", "no such column"],
        ),
    ] {
        let e = error(csv, map_text);
        for n in needles {
            assert!(e.contains(n), "{n:?} in {e}");
        }
    }
    // A log that says it spans 23 days in three rows: refused before a step is taken.
    let m = map(SMALL_MAP);
    let long = "t,x,hdg,rud,rpm\n0,0,0,0,1000\n1e6,0,0,0,1000\n2e6,0,0,0,1000\n";
    let cols = read_csv_from(
        Path::new("long.csv"),
        long.as_bytes(),
        &wanted(&model, Some(&m)),
    )
    .unwrap();
    let log = Log::build(&cols, &model, Some(&m), None).unwrap();
    let e = compare(
        &model,
        &log,
        Start::FromLog {
            dt_s: 0.02,
            mode: dynasim_sim::scenario::Mode::Dynamic,
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("2000000 s over 3 rows") && e.contains("1.000e8 physics steps"),
        "{e}"
    );
    // Not a regular file, not text.
    let dir = std::env::temp_dir().join(format!("dynasim-compare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let e = read_csv(&dir, &["t".into()]).unwrap_err().to_string();
    assert!(e.contains("a directory, not a regular file"), "{e}");
    let bin = dir.join("log.csv");
    std::fs::write(&bin, b"t,x\n0,\xff\n").unwrap();
    let e = read_csv(&bin, &["t".into()]).unwrap_err().to_string();
    assert!(e.contains("not UTF-8") && e.contains("byte 6"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
