//! The `dynasim` command line end to end: runs, CSV contract, checks, errors, vehicles.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{dynasim, text};
use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynasim-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn run_without_a_file_runs_the_embedded_default_and_says_what_it_did() {
    let out = dynasim(&["run"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(s.contains("vehicle   nps-auv-iii"), "{s}");
    assert!(s.contains("6000 steps, 60.0 s simulated"), "{s}");
}

/// `dynasim` alone where there is no display (the README's first command on a server): one
/// line says so, the window's own session (the NPS AUV III in the NPS pool) runs headless with
/// DYNASIM's box flown from the start, and a PNG of its last frame, with the box's path and the
/// trail in it, is written where the last line says. Nothing on stderr starts with `error`
/// (no Wayland probe complaining that XDG_RUNTIME_DIR is unset, as on a server it is).
#[test]
fn no_arguments_without_a_display_flies_the_sessions_box_headless_with_a_picture() {
    let dir = tmp("first-command");
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("DYNASIM_VEHICLE_PATH")
        .env("TMPDIR", &dir)
        .output()
        .expect("runs");
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.trim_start().to_lowercase().starts_with("error"))
        .collect();
    assert!(
        errors.is_empty(),
        "a run that succeeds says no error: {errors:?}"
    );
    let s = text(&out.stdout);
    let first = s.lines().next().unwrap_or("");
    assert!(
        first.starts_with(
            "no display: neither DISPLAY nor WAYLAND_DISPLAY is set: running the window's session headless"
        ),
        "{first}"
    );
    for part in [
        "scenario  <embedded session, Box pressed at 0 s>",
        "vehicle   nps-auv-iii",
        "15000 steps, 150.0 s simulated",
        "world     pool; 0 collisions",
    ] {
        assert!(s.contains(part), "{part:?} missing from\n{s}");
    }
    let picture = s
        .lines()
        .find_map(|l| l.strip_prefix("picture   "))
        .expect("a picture line");
    match picture.strip_suffix(" (the last frame)") {
        Some(path) => {
            assert!(path.starts_with(dir.to_str().unwrap()), "{path}");
            let img = image::open(path).unwrap().to_rgba8();
            assert_eq!((img.width(), img.height()), (1280, 720));
            // The path is drawn magenta (230, 40, 160), the trail amber (255, 200, 30); seen
            // through the pool's water they come out about (190, 110, 170) and (195, 180, 135),
            // where the water, tiles, deck and grass are grey, blue or green.
            let count = |f: &dyn Fn(i32, i32, i32) -> bool| {
                img.pixels()
                    .filter(|p| f(p.0[0].into(), p.0[1].into(), p.0[2].into()))
                    .count()
            };
            let path_px = count(&|r, g, b| r > g + 40 && b > g + 20);
            let trail_px = count(&|r, g, b| r > g && g > b + 30 && r > b + 45);
            assert!(
                path_px > 2000,
                "the box's path is in the picture: {path_px} pixels"
            );
            assert!(
                trail_px > 1000,
                "the trail is in the picture: {trail_px} pixels"
            );
        }
        None => assert!(
            !adapter_or_skip(picture),
            "no picture although there is an adapter: {picture}"
        ),
    }
}

/// `dynasim window` where there is no display: one line naming what is missing, what to
/// install and the headless commands that still work; a failure status.
#[test]
fn window_without_a_display_says_what_to_install_and_what_still_works() {
    let out = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .arg("window")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("runs");
    assert!(!out.status.success());
    let e = text(&out.stderr);
    assert_eq!(e.lines().count(), 1, "{e}");
    for part in ["no display", "mesa-vulkan-drivers", "xvfb", "dynasim run"] {
        assert!(e.contains(part), "{part:?} missing from {e}");
    }
}

/// `dynasim window --msaa 3`: refused as the command line is parsed, before the window (or
/// the no-display check) is reached, naming the flag, the value and what it takes.
#[test]
fn window_msaa_other_than_1_or_4_is_refused_naming_the_flag_and_the_value() {
    let out = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .args(["window", "--msaa", "3"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("DYNASIM_VEHICLE_PATH")
        .output()
        .expect("runs");
    assert!(!out.status.success());
    let e = text(&out.stderr);
    for part in ["--msaa", "'3'", "expected 1 or 4"] {
        assert!(e.contains(part), "{part:?} missing from {e}");
    }
    assert!(!e.contains("no display"), "{e}");
}

#[test]
fn run_writes_the_csv_contract_at_the_log_rate() {
    let scenario = tmp("contract.toml");
    std::fs::write(
        &scenario,
        r#"vehicle = "nps-auv"
duration_s = 20.0
dt_s = 0.01
[initial]
u_mps = 2.0
rpm = 1000.0
[current]
speed_mps = 0.0
direction_deg = 0.0
[[commands]]
at_s = 0.0
rudder_deg = 10.0
stern_plane_deg = 0.0
bow_plane_deg = 0.0
rpm = 1000.0
"#,
    )
    .unwrap();
    let csv = tmp("contract.csv");
    let out = dynasim(&[
        "run",
        scenario.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--log-hz",
        "5",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let body = std::fs::read_to_string(&csv).unwrap();
    let mut lines = body.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,u_mps,v_mps,w_mps,p_radps,q_radps,r_radps,fin_rudder_rad,"), "{header}");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 101, "5 Hz for 20 s plus t = 0");
    // Empty cells are quantities that have no value now (no sonar echo in open water).
    let cells: Vec<&str> = rows[100].split(',').collect();
    let last: Vec<f64> = cells
        .iter()
        .map(|v| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.parse().unwrap()
            }
        })
        .collect();
    assert!(
        header.ends_with(",contact_surface,contact_normal_speed_mps,sonar_1_m,sonar_2_m,sonar_3_m,sonar_4_m,sonar_5_m,altitude_m,depth_sensor_m,floor_depth_m,avoiding"),
        "{header}"
    );
    assert!(last[..13].iter().all(|v| v.is_finite()));
    assert_eq!(last[0], 20.0);
    assert!(
        last[12] < 0.0,
        "positive rudder turns to port: r = {}",
        last[12]
    );
    assert_eq!(last.len(), header.split(',').count());

    // Twice: bit-identical.
    let csv2 = tmp("contract2.csv");
    let out = dynasim(&[
        "run",
        scenario.to_str().unwrap(),
        "--csv",
        csv2.to_str().unwrap(),
        "--log-hz",
        "5",
    ]);
    assert!(out.status.success());
    assert_eq!(std::fs::read(&csv).unwrap(), std::fs::read(&csv2).unwrap());
}

#[test]
fn check_accepts_good_files_and_reports_bad_ones_on_one_line() {
    let out = dynasim(&[
        "check",
        "assets/vehicles/nps-auv-iii.toml",
        "assets/vehicles/remus100.toml",
        "assets/scenarios/default.toml",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(
        text(&out.stdout)
            .lines()
            .filter(|l| l.contains(": ok: "))
            .count(),
        3
    );

    let bad = tmp("bad.toml");
    std::fs::write(
        &bad,
        "vehicle = \"nps-auv\"\nduration_s = 10.0\ndt_s = 0.0\n",
    )
    .unwrap();
    let out = dynasim(&["check", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("bad.toml: dt_s: expected a number > 0, got 0"),
        "{err}"
    );

    std::fs::write(&bad, "vehicle = \"nps-auv\"\nduration_s = [10.0\n").unwrap();
    let out = dynasim(&["run", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("bad.toml:2:"), "{err}");
}

#[test]
fn vehicles_lists_the_builtins_and_a_users_own_file() {
    let out = dynasim(&["vehicles"]);
    assert!(out.status.success());
    let s = text(&out.stdout);
    for name in ["nps-auv-iii", "nps-auv", "remus100"] {
        assert!(
            s.lines().any(|l| l.starts_with(name)),
            "{name} missing: {s}"
        );
    }

    let dir = tmp("vehicles");
    std::fs::create_dir_all(&dir).unwrap();
    let mine = std::fs::read_to_string("assets/vehicles/remus100.toml")
        .unwrap()
        .replace("name = \"remus100\"", "name = \"my-remus\"");
    std::fs::write(dir.join("my-remus.toml"), mine).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .arg("vehicles")
        .env("DYNASIM_VEHICLE_PATH", &dir)
        .output()
        .unwrap();
    let s = text(&out.stdout);
    assert!(
        s.lines()
            .any(|l| l.starts_with("my-remus") && l.contains("user")),
        "{s}"
    );

    let scenario = tmp("mine.toml");
    std::fs::write(&scenario, "vehicle = \"my-remus\"\nduration_s = 1.0\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .args(["run", scenario.to_str().unwrap()])
        .env("DYNASIM_VEHICLE_PATH", &dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("my-remus"));
}

#[test]
fn figures_writes_every_source_figure_as_a_png() {
    let dir = tmp("figures");
    let out = dynasim(&["figures", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let listed = text(&out.stdout);
    for name in [
        "fig5-4",
        "fig5-5",
        "fig5-11",
        "fig5-12",
        "fig5-13",
        "fig5-14",
        "fig5-15",
        "fig5-16",
        "fig6-1",
        "fig6-2",
        "fig6-3",
        "fig6-4",
        "fig6-5",
        "lekkas_fossen_fig9",
        "lekkas_fossen_fig10",
    ] {
        let line = listed
            .lines()
            .find(|l| l.contains(name))
            .unwrap_or_else(|| panic!("{name} missing: {listed}"));
        let path = line.split(": ").next().unwrap();
        let bytes = std::fs::read(path).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 20_000,
            "{path}: {} bytes",
            bytes.len()
        );
    }
}

#[test]
fn path_report_judges_the_mission_path_and_compares_generators() {
    let out = dynasim(&[
        "path-report",
        "assets/scenarios/pool-waypoints-dubins.toml",
        "--all",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(s.contains("path: Dubins, turning radius 4 m"), "{s}");
    assert!(
        s.contains("path: straight legs") && s.contains("G1 no"),
        "{s}"
    );
    assert!(
        s.contains("path: natural cubic spline") && s.contains("control: global"),
        "{s}"
    );
    assert!(
        s.contains("precision: approximating"),
        "the B-spline approximates: {s}"
    );
    let out = dynasim(&["path-report", "assets/scenarios/default.toml"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("mission: the scenario has no mission"));
}

/// Whether an adapter exists; its absence is a skip, logged and counted ([`common::skip`]), and
/// on CI (`CI=true`) a failure.
fn adapter_or_skip(stderr: &str) -> bool {
    if stderr.contains("no graphics adapter") {
        common::skip(stderr);
        return false;
    }
    true
}

#[test]
fn render_writes_a_png_of_the_size_asked_and_names_the_adapter() {
    let png = tmp("render.png");
    let out = dynasim(&[
        "render",
        "assets/scenarios/pool-box.toml",
        "--at",
        "5s",
        "--size",
        "320x180",
        "--camera",
        "follow",
        "--out",
        png.to_str().unwrap(),
    ]);
    let err = text(&out.stderr);
    if !adapter_or_skip(&err) {
        return;
    }
    assert!(out.status.success(), "{err}");
    assert!(err.contains("adapter "), "the adapter is printed: {err}");
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (320, 180));
    // Bad camera and view strings are one-line errors.
    let out = dynasim(&[
        "render",
        "--camera",
        "drone",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("expected external, cockpit or follow"));
    let out = dynasim(&["render", "--view", "zoom=3", "--out", png.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("unknown key `zoom`"));
}

#[test]
fn run_frames_writes_a_png_every_interval() {
    let dir = tmp("frames");
    let _ = std::fs::remove_dir_all(&dir);
    let scenario = tmp("short-box.toml");
    std::fs::write(
        &scenario,
        std::fs::read_to_string("assets/scenarios/pool-box.toml")
            .unwrap()
            .replace("duration_s = 300.0", "duration_s = 2.0"),
    )
    .unwrap();
    let out = dynasim(&[
        "run",
        scenario.to_str().unwrap(),
        "--frames",
        dir.to_str().unwrap(),
        "--every",
        "0.5s",
        "--size",
        "160x90",
    ]);
    if !adapter_or_skip(&text(&out.stderr)) {
        return;
    }
    assert!(out.status.success(), "{}", text(&out.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // t = 0, 0.5, 1, 1.5, 2.
    assert_eq!(names.len(), 5, "{names:?}");
    assert_eq!(names[0], "frame_00000.png");
}

#[test]
fn rerun_save_writes_a_recording_and_bad_rerun_modes_say_why() {
    let rrd = tmp("run.rrd");
    let out = dynasim(&["run", "--rerun", "save", rrd.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("frames at 30 Hz"));
    assert!(std::fs::metadata(&rrd).unwrap().len() > 10_000);
    let out = dynasim(&["run", "--rerun", "stream"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("expected save FILE.rrd, serve, connect [ADDR] or spawn"));
    let out = dynasim(&["run", "--rerun", "save"]);
    assert!(!out.status.success());
    assert!(text(&out.stderr).contains("give the file"));
    // No native viewer on the PATH: a clear error naming how to get one.
    let out = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .args(["run", "--rerun", "spawn"])
        .env("PATH", tmp("empty-path"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = text(&out.stderr);
    assert!(
        e.contains("--rerun spawn") && e.contains("rerun-cli"),
        "{e}"
    );
}

#[test]
fn manoeuvres_prints_the_ittc_figures_as_json_and_a_set_coefficient_changes_them() {
    let out = dynasim(&["manoeuvres", "nps-auv", "--rpm", "1500", "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let base: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let tc = &base["turning_circle"];
    for key in [
        "rudder_deg",
        "rpm",
        "advance_m",
        "transfer_m",
        "tactical_diameter_m",
        "steady_diameter_m",
        "steady_speed_mps",
    ] {
        assert!(tc[key].is_number(), "turning_circle.{key} in {tc}");
    }
    // MSS's npsauv.m at 20° and 1500 rpm: tactical diameter 33.06 m (within 2 %).
    let d = tc["tactical_diameter_m"].as_f64().unwrap();
    assert!((d / 33.06 - 1.0).abs() < 0.02, "{d}");
    assert!(base["zigzag"]["overshoots_deg"]
        .as_array()
        .is_some_and(|o| !o.is_empty()));
    assert!(
        base["dive"]["depth_at_60s_m"].is_number() && base["dive"]["pitch_at_60s_deg"].is_number()
    );
    // Twice the yaw damping: a wider circle.
    let out = dynasim(&[
        "manoeuvres",
        "nps-auv",
        "--rpm",
        "1500",
        "--json",
        "--set",
        "hydro.N.u*r=-0.032",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let tuned: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let d2 = tuned["turning_circle"]["tactical_diameter_m"]
        .as_f64()
        .unwrap();
    assert!(d2 > 1.1 * d, "{d} -> {d2}");
    let out = dynasim(&["manoeuvres", "nps-auv", "--set", "hydro.N.zz=1"]);
    assert!(!out.status.success());
    let e = text(&out.stderr);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("hydro.N.zz") && e.contains("--keys"), "{e}");
}

/// `dynasim linearize`: the text report names the trim, the modes, the stability criteria and
/// each loop's margins; `--json` holds A and B with their names and the same margins; a
/// coefficient edit that removes the yaw damping shows as directional instability and an
/// unstable sway–yaw mode; `--bode` writes one two-panel PNG a loop; bad arguments get one line.
#[test]
fn linearize_reports_the_linear_model_its_modes_and_the_loop_margins() {
    let out = dynasim(&["linearize", "nps-auv", "--speed", "1.5"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report = text(&out.stdout);
    for needle in [
        "vehicle   nps-auv",
        "trim      1.500 m/s",
        "sway–yaw",
        "heave–pitch",
        "straight-line stable",
        "closed loop stable",
        "heading  gain crossover",
        "depth    gain crossover",
        "A = ∂ẋ/∂x, x = [u v w p q r roll pitch yaw depth]",
    ] {
        assert!(report.contains(needle), "{needle:?} in\n{report}");
    }
    let out = dynasim(&["linearize", "nps-auv", "--speed", "1.5", "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let lin = &js["linear"];
    let a = lin["a"].as_array().unwrap();
    assert_eq!(a.len(), 10);
    assert!(a.iter().all(|r| r.as_array().unwrap().len() == 10));
    let inputs: Vec<&str> = lin["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["name"].as_str().unwrap())
        .collect();
    assert!(
        inputs.contains(&"group:rudder") && inputs.contains(&"group:stern_plane"),
        "{inputs:?}"
    );
    assert!(lin["b"]
        .as_array()
        .unwrap()
        .iter()
        .all(|r| r.as_array().unwrap().len() == inputs.len()));
    // ∂ẏaw/∂r = 1/cos θ at the trim: the kinematics are in A.
    let pitch = lin["point"]["pitch_rad"].as_f64().unwrap();
    let yaw_r = a[8][5].as_f64().unwrap();
    assert!((yaw_r * pitch.cos() - 1.0).abs() < 1e-6, "{yaw_r}");
    // The text's depth margin is the JSON's.
    let loops = js["closed_loop"]["loops"].as_array().unwrap();
    let depth = loops.iter().find(|l| l["name"] == "depth").unwrap();
    let gm = depth["gain_margin"].as_f64().unwrap();
    assert!(report.contains(&format!("{gm:.2} (")), "{gm} in\n{report}");
    // Yaw damping removed: turns away from a disturbance.
    let out = dynasim(&[
        "linearize",
        "nps-auv",
        "--speed",
        "1.5",
        "--set",
        "hydro.N.u*r=0.016",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let edited = text(&out.stdout);
    assert!(edited.contains("NOT straight-line stable"), "{edited}");
    assert!(
        edited
            .lines()
            .any(|l| l.contains("sway–yaw") && l.ends_with("UNSTABLE")),
        "{edited}"
    );
    // The depth PID's gains raised past the depth margin: the closed loop goes unstable.
    let raised: Vec<String> = ["depth_kp", "depth_ki", "depth_kd"]
        .iter()
        .map(|k| format!("{k}={}", 1.5 * gm * js["gains"][k].as_f64().unwrap()))
        .collect();
    let mut args = vec!["linearize", "nps-auv", "--speed", "1.5", "--json"];
    for g in &raised {
        args.extend(["--gain", g.as_str()]);
    }
    let out = dynasim(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(js["gain_changes"][0], raised[0].as_str());
    assert_eq!(js["closed_loop"]["stable"], false, "{raised:?}");
    // Bode plots.
    let dir = tmp("bode");
    let _ = std::fs::remove_dir_all(&dir);
    let out = dynasim(&[
        "linearize",
        "remus100",
        "--speed",
        "1.5",
        "--bode",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    for name in ["heading", "planes", "depth", "speed"] {
        let png = dir.join(format!("bode-{name}.png"));
        let img = image::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert_eq!((img.width(), img.height()), (900, 900));
        assert!(text(&out.stdout).contains(&png.display().to_string()));
    }
    // Bad arguments: one line naming what was wrong.
    for (args, needle) in [
        (vec!["linearize", "nps-auv", "--speed", "0"], "above 0 m/s"),
        (
            vec!["linearize", "nps-auv", "--speed", "40"],
            "does not trim at 40 m/s",
        ),
        (
            vec![
                "linearize",
                "nps-auv",
                "--speed",
                "1.5",
                "--gain",
                "heading_kq=1",
            ],
            "heading_kd",
        ),
        (
            vec![
                "linearize",
                "nps-auv",
                "--speed",
                "1.5",
                "--gain",
                "heading_kd=inf",
            ],
            "finite",
        ),
        (
            vec![
                "linearize",
                "nps-auv",
                "--speed",
                "1.5",
                "--set",
                "hydro.N.zz=1",
            ],
            "hydro.N.zz",
        ),
        (
            vec!["linearize", "no-such-vehicle", "--speed", "1.5"],
            "no-such-vehicle",
        ),
    ] {
        let out = dynasim(&args);
        assert!(!out.status.success(), "{args:?}");
        let e = text(&out.stderr);
        assert_eq!(e.trim_end().lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: {needle:?} in {e}");
    }
}

/// `dynasim compare`: a scenario's own CSV, logged every step, replayed with the scenario is
/// the run bit for bit (the text says so, the JSON's figures are all 0); on the vehicle alone
/// with its yaw damping halved it differs, with overlay plots; bad arguments and bad logs get
/// one line naming what was wrong.
#[test]
fn compare_replays_a_log_on_the_model_and_says_how_far_apart_they_are() {
    let scenario = tmp("compare.toml");
    std::fs::write(
        &scenario,
        "vehicle = \"nps-auv\"\nduration_s = 30.0\ndt_s = 0.02\nseed = 3\n[initial]\nz_m = 10.0\n\
         u_mps = 1.5\nrpm = 1200.0\n[current]\nspeed_mps = 0.2\ndirection_deg = 45.0\n\
         speed_sigma_mps = 0.05\ndirection_sigma_deg = 10.0\ntime_constant_s = 20.0\n\
         [[commands]]\nat_s = 2.0\nrudder_deg = 10.0\n[[commands]]\nat_s = 15.0\nrudder_deg = -5.0\n\
         stern_plane_deg = 3.0\n",
    )
    .unwrap();
    let log = tmp("compare.csv");
    let (s, l) = (scenario.to_str().unwrap(), log.to_str().unwrap());
    let out = dynasim(&["run", s, "--csv", l, "--log-hz", "50"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = dynasim(&["compare", l, s]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report = text(&out.stdout);
    assert!(report.contains("from the scenario's start"), "{report}");
    assert!(report.contains("identical every channel"), "{report}");
    let out = dynasim(&["compare", l, s, "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let channels = js["comparison"]["channels"].as_array().unwrap();
    assert_eq!(channels.len(), 12);
    assert!(
        channels
            .iter()
            .all(|c| c["rms"] == 0.0 && c["max_abs"] == 0.0),
        "{channels:?}"
    );
    assert_eq!(js["comparison"]["rows"], 1501);
    // The vehicle alone, its yaw damping halved: the turn differs.
    let dir = tmp("compare-plots");
    let _ = std::fs::remove_dir_all(&dir);
    let out = dynasim(&[
        "compare",
        l,
        "--vehicle",
        "nps-auv",
        "--dt",
        "0.02",
        "--set",
        "hydro.N.u*r=-0.008",
        "--json",
        "--plots",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(js["start"], "the log's first row");
    let yaw = js["comparison"]["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "yaw_rad")
        .unwrap();
    assert!(yaw["rms"].as_f64().unwrap() > 0.05, "{yaw}");
    for name in ["track", "position", "attitude", "velocity", "rates"] {
        let png = dir.join(format!("compare-{name}.png"));
        image::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
    }
    // The same log as Parquet (numbers of several widths): the same replay. A null cell is
    // named by its row and column.
    let parquet = |name: &str, null_at: Option<usize>| {
        use arrow_array::{ArrayRef, Float32Array, Float64Array, RecordBatch};
        use std::sync::Arc;
        let csv = std::fs::read_to_string(&log).unwrap();
        let mut lines = csv.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        let cols: Vec<(String, ArrayRef)> = header
            .iter()
            .enumerate()
            .filter(|(k, _)| rows.iter().all(|r| !r[*k].is_empty()))
            .map(|(k, h)| {
                let v: Vec<Option<f64>> = rows
                    .iter()
                    .enumerate()
                    .map(|(j, r)| {
                        (null_at != Some(j) || h != "u_mps").then(|| r[k].parse().unwrap())
                    })
                    .collect();
                // The current as 32-bit floats: a foreign writer's choice.
                let a: ArrayRef = if h.starts_with("current_") {
                    Arc::new(
                        v.iter()
                            .map(|x| x.map(|x| x as f32))
                            .collect::<Float32Array>(),
                    )
                } else {
                    Arc::new(v.into_iter().collect::<Float64Array>())
                };
                (h.clone(), a)
            })
            .collect();
        let batch = RecordBatch::try_from_iter(cols).unwrap();
        let path = tmp(name);
        let mut w = parquet::arrow::ArrowWriter::try_new(
            std::fs::File::create(&path).unwrap(),
            batch.schema(),
            None,
        )
        .unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
        path
    };
    let pq = parquet("compare.parquet", None);
    let out = dynasim(&["compare", pq.to_str().unwrap(), s, "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let x = &js["comparison"]["channels"][0];
    assert_eq!(
        (x["name"].as_str(), x["rms"].as_f64()),
        (Some("x_m"), Some(0.0)),
        "{js}"
    );
    // Bad input: one line each.
    let null = parquet("compare-null.parquet", Some(7));
    let bad = tmp("compare-bad.csv");
    let mut t = std::fs::read_to_string(&log).unwrap();
    let third = t.lines().take(3).map(str::len).sum::<usize>() + 3;
    t.insert_str(third, "nan");
    let cut = t[third..].find(',').unwrap() + third;
    t.replace_range(third + 3..cut, "");
    std::fs::write(&bad, &t).unwrap();
    let fake = tmp("compare-fake.parquet");
    std::fs::copy(&log, &fake).unwrap();
    let map = tmp("compare-map.toml");
    std::fs::write(&map, "time = { column = \"t_s\", unit = \"fortnight\" }\n").unwrap();
    let m = map.to_str().unwrap();
    for (args, needles) in [
        (vec!["compare", l], vec!["give the scenario", "--vehicle"]),
        (
            vec!["compare", bad.to_str().unwrap(), s],
            vec!["compare-bad.csv:4", "column `t_s`", "not a number"],
        ),
        (
            vec!["compare", l, "--vehicle", "remus100"],
            vec!["column `fin_rudder_top_rad`", "no such column"],
        ),
        (
            vec!["compare", l, "--vehicle", "nps-auv", "--map", m],
            vec!["compare-map.toml", "time.unit", "`fortnight`"],
        ),
        (
            vec!["compare", l, "--vehicle", "nps-auv", "--dt", "0"],
            vec!["--dt", "above 0"],
        ),
        (
            vec!["compare", "/no/such.csv", s],
            vec!["/no/such.csv", "cannot read"],
        ),
        (
            vec!["compare", fake.to_str().unwrap(), s],
            vec!["compare-fake.parquet", "not a readable Parquet file"],
        ),
        (
            vec!["compare", null.to_str().unwrap(), s],
            vec!["compare-null.parquet", "row 8, column `u_mps`", "null"],
        ),
    ] {
        let out = dynasim(&args);
        assert!(!out.status.success(), "{args:?}");
        let e = text(&out.stderr);
        assert_eq!(e.trim_end().lines().count(), 1, "{args:?}: {e}");
        for n in needles {
            assert!(e.contains(n), "{args:?}: {n:?} in {e}");
        }
    }
}

/// `dynasim identify`: a turn flown with half the NPS AUV's yaw damping, logged without noise,
/// gives the coefficient back exactly from the file's value (the output error started from the
/// equation error's estimate, which alone is within 2 %); one turn cannot separate the yaw
/// damping from the rudder's moment, and the report says so; `--out` writes a vehicle file
/// that `dynasim check` accepts, the estimate in place with its comment; a key the vehicle
/// does not have is one line.
#[test]
fn identify_recovers_a_coefficient_and_flags_what_the_manoeuvre_cannot_separate() {
    let scenario = tmp("identify.toml");
    std::fs::write(
        &scenario,
        "vehicle = \"nps-auv\"\nduration_s = 60.0\ndt_s = 0.02\n[initial]\nz_m = 10.0\nu_mps = 1.5\n\
         rpm = 1200.0\n[[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.N.\"u*r\"' = -0.008 }\n\
         [[commands]]\nat_s = 5.0\nrudder_deg = 10.0\n",
    )
    .unwrap();
    let log = tmp("identify.csv");
    let (s, l) = (scenario.to_str().unwrap(), log.to_str().unwrap());
    let out = dynasim(&["run", s, "--csv", l, "--log-hz", "10"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let fitted = tmp("identify-fitted.toml");
    let f = fitted.to_str().unwrap();
    let args = [
        "identify",
        l,
        "--vehicle",
        "nps-auv",
        "--dt",
        "0.02",
        "--fit",
        "hydro.N.\"u*r\"",
        "--fit",
        "hydro.N.\"u*u*rudder\"",
        "--out",
        f,
    ];
    let out = dynasim(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report = text(&out.stdout);
    assert!(
        report.contains("NOT SEPARABLE hydro.N.\"u*r\" and hydro.N.\"u*u*rudder\""),
        "{report}"
    );
    let mut json_args = args.to_vec();
    json_args.truncate(json_args.len() - 2);
    json_args.push("--json");
    let out = dynasim(&json_args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let e = &js["estimates"][0];
    assert_eq!(e["key"], "hydro.N.\"u*r\"");
    assert!(
        (e["value"].as_f64().unwrap() / -0.008 - 1.0).abs() < 1e-9,
        "{e}"
    );
    assert!(
        js["inseparable"][0]["correlation"].as_f64().unwrap().abs() > 0.9,
        "{js}"
    );
    let written = std::fs::read_to_string(&fitted).unwrap();
    assert!(
        written.contains("fitted by dynasim identify from"),
        "{written}"
    );
    let out = dynasim(&["check", f]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // A "measured" log (--noise): the state columns carry seeded noise of the stated size,
    // the same every time, every other column as the run's; identify still finds the yaw
    // damping inside its interval.
    let noisy = tmp("identify-noisy.csv");
    let n = noisy.to_str().unwrap();
    let mut runs = Vec::new();
    for _ in 0..2 {
        let out = dynasim(&["run", s, "--csv", n, "--log-hz", "10", "--noise"]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        runs.push(std::fs::read(&noisy).unwrap());
    }
    assert_eq!(runs[0], runs[1], "the same noise for the same seed");
    let (clean, measured) = (
        std::fs::read_to_string(&log).unwrap(),
        std::fs::read_to_string(&noisy).unwrap(),
    );
    let cells = |t: &str| -> Vec<Vec<String>> {
        t.lines()
            .skip(1)
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let (c, m) = (cells(&clean), cells(&measured));
    assert_eq!(c.len(), m.len());
    let sigma = [
        0.05, 0.05, 0.05, 0.0035, 0.0035, 0.0035, 0.01, 0.01, 0.01, 0.0035, 0.0035, 0.0035,
    ];
    for (k, s) in sigma.iter().enumerate() {
        let d: Vec<f64> = c
            .iter()
            .zip(&m)
            .map(|(a, b)| b[k + 1].parse::<f64>().unwrap() - a[k + 1].parse::<f64>().unwrap())
            .collect();
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        assert!(
            (rms / s - 1.0).abs() < 0.1,
            "column {}: noise {rms} against {s}",
            k + 1
        );
    }
    for (a, b) in c.iter().zip(&m) {
        assert_eq!(a[0], b[0]);
        assert_eq!(a[13..], b[13..]);
    }
    let out = dynasim(&[
        "identify",
        n,
        "--vehicle",
        "nps-auv",
        "--dt",
        "0.02",
        "--fit",
        "hydro.N.\"u*r\"",
        "--json",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (lo, hi) = (
        js["estimates"][0]["interval_95"][0].as_f64().unwrap(),
        js["estimates"][0]["interval_95"][1].as_f64().unwrap(),
    );
    assert!(lo <= -0.008 && -0.008 <= hi, "{js}");
    let out = dynasim(&["run", s, "--noise"]);
    assert!(!out.status.success(), "--noise without --csv");
    let out = dynasim(&["identify", l, "--vehicle", "nps-auv", "--fit", "hydro.N.zz"]);
    assert!(!out.status.success());
    let e = text(&out.stderr);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains("hydro.N.zz") && e.contains("--keys"), "{e}");
}

/// A scenario whose model diverges: the NPS AUV III with its hull drag `X u|u|` tuned
/// positive, as a Coefficients-panel edit in a recording does it.
const DIVERGING: &str =
    "vehicle = \"nps-auv-iii\"\nduration_s = 30.0\n[initial]\nz_m = 2.0\nu_mps = 1.0\n\
                         [[commands]]\nat_s = 0.0\ncoefficients = { 'hydro.X.\"u*|u|\"' = 0.05 }\n";

/// The step guard stops a diverging run: a non-zero status, one line naming the time, the step
/// and the quantity, a CSV of whole rows of finite numbers up to the last good step, and the
/// rerun recording finished.
#[test]
fn run_stops_a_diverging_model_with_a_whole_csv_and_a_failure_status() {
    let scenario = tmp("diverging.toml");
    std::fs::write(&scenario, DIVERGING).unwrap();
    let (csv, rrd) = (tmp("diverging.csv"), tmp("diverging.rrd"));
    let out = dynasim(&[
        "run",
        scenario.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--log-hz",
        "100",
        "--rerun",
        "save",
        rrd.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: t = 1.34 s (step 134): body velocity u_mps = ")
            && err.contains("after the step, beyond the step guard's bound of ±50 m/s; the run stopped: its last good state is t = 1.33 s (step 133)")
            && err.contains("diverging.csv ends at its last row before it (134 rows, the last at t = 1.33 s)"),
        "{err}"
    );
    let log = std::fs::read_to_string(&csv).unwrap();
    assert!(log.ends_with('\n'), "whole lines");
    let mut lines = log.lines();
    let width = lines.next().unwrap().split(',').count();
    let mut rows = 0;
    let mut last_t = String::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), width, "{line}");
        for c in cells.iter().filter(|c| !c.is_empty()) {
            assert!(c.parse::<f64>().unwrap().is_finite(), "{line}");
        }
        last_t = cells[0].to_string();
        rows += 1;
    }
    assert_eq!((rows, last_t.as_str()), (134, "1.33"));
    let s = text(&out.stdout);
    assert!(
        s.contains("rerun     41 frames at 30 Hz, up to the failure"),
        "{s}"
    );
    assert!(std::fs::metadata(&rrd).unwrap().len() > 5_000);
}

/// A mission that fits from the origin but not from the terrain's default start (a Dubins
/// path whose first leg would be vertical) is caught by `check` and `run`, naming the field
/// and the start.
#[test]
fn a_mission_that_does_not_fit_from_the_terrains_default_start_is_an_error() {
    let scenario = tmp("pool-dubins-vertical.toml");
    std::fs::write(
        &scenario,
        "vehicle = \"nps-auv-iii\"\nterrain = \"pool\"\nduration_s = 10.0\n[mission]\nkind = \"waypoints\"\n\
         law = \"los\"\nspeed_mps = 0.6\nlookahead_m = 2.0\n[mission.path]\nmethod = \"dubins\"\n\
         radius_m = 4.0\n[[mission.waypoints]]\nx_m = 9.2\ny_m = 17.92\nz_m = 2.0\n\
         [[mission.waypoints]]\nx_m = 9.2\ny_m = 28.0\nz_m = 2.0\n",
    )
    .unwrap();
    for cmd in ["check", "run"] {
        let out = dynasim(&[cmd, scenario.to_str().unwrap()]);
        assert!(!out.status.success(), "{cmd}");
        let err = text(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("pool-dubins-vertical.toml: mission.path:")
                && err
                    .contains("(flown from (9.20, 17.92, 1.15) m NED, the terrain's default start"),
            "{cmd}: {err}"
        );
    }
}

/// Logs that would be absurdly large are refused before anything is written, with the
/// estimate and the limit in the message.
#[test]
fn a_csv_or_recording_above_its_size_limit_is_refused_with_the_estimate() {
    let scenario = tmp("long.toml");
    std::fs::write(&scenario, "vehicle = \"nps-auv\"\nduration_s = 2000000.0\n").unwrap();
    let csv = tmp("long.csv");
    let out = dynasim(&[
        "run",
        scenario.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--log-hz",
        "100",
    ]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("long.csv: the CSV log would be about ")
            && err.contains("(200000001 rows of ")
            && err.contains("duration_s = 2000000 at 100 rows a second), above the limit of 2 GB"),
        "{err}"
    );
    assert!(!csv.exists(), "nothing written");
    let rrd = tmp("long.rrd");
    let out = dynasim(&[
        "run",
        scenario.to_str().unwrap(),
        "--rerun",
        "save",
        rrd.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("long.rrd: the rerun recording would be about 60.0 GB (60000001 frames")
            && err.contains("above the limit of 2 GB; lower --rerun-hz or duration_s"),
        "{err}"
    );
    assert!(!rrd.exists(), "nothing written");
}

/// A reader that goes away (`dynasim vehicles | head -1`) ends the program quietly with
/// status 141, as SIGPIPE would: no panic message.
#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_dynasim"))
        .arg("vehicles")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let e = text(&out.stderr);
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(out.status.code(), Some(141), "{e}");
}
