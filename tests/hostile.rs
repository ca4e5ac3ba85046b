//! Hostile inputs at the command line, by class (the README's Reliability section lists the
//! classes and every limit). Random fuzzing (tests/fuzz_cli.rs and the world's fuzzers) rarely
//! builds these: they come from the meaning of a value, the kind of file, the size of the
//! input, or a failure of the outside world. Each case states its outcome, a one-line error
//! that names the input and the limit, or a correct bounded run, and runs under a time and
//! memory bound of its own (`bounded`), so a regression that hangs or blows up fails its case.
//! The Python module's cases are in app/python/tests/test_hostile.py; the window's session
//! that the step guard stops, in app/ui/tests/app.rs.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{dynasim, text};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynasim-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The bounds a case runs under.
#[derive(Clone, Copy)]
struct Bounds {
    /// Wall time (s): past it the case is killed and fails as a hang.
    time_s: u32,
    /// Address space (GiB).
    memory_gib: u32,
    /// Largest file the process may write (KiB), if bounded.
    file_kib: Option<u64>,
}

const BOUNDS: Bounds = Bounds {
    time_s: 60,
    memory_gib: 4,
    file_kib: None,
};

/// Runs `dynasim ARGS` under `b` (bash's `ulimit -v` and `-f`, coreutils' `timeout`), with no
/// display and no user vehicles. A case that runs past its time fails here, naming it.
fn bounded(args: &[&str], b: Bounds) -> Output {
    let mut limits = format!("ulimit -v {}", u64::from(b.memory_gib) << 20);
    if let Some(kib) = b.file_kib {
        limits.push_str(&format!(" && ulimit -f {kib}"));
    }
    let out = Command::new("bash")
        .arg("-c")
        .arg(format!("{limits} && exec timeout {} \"$@\"", b.time_s))
        .arg("bash")
        .arg(env!("CARGO_BIN_EXE_dynasim"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("DYNASIM_VEHICLE_PATH")
        .output()
        .expect("bash runs");
    assert_ne!(
        out.status.code(),
        Some(124),
        "{args:?} hung: no end within {} s",
        b.time_s
    );
    out
}

/// `out` failed with exactly one line on stderr, an `error:` holding every one of `parts`,
/// and no panic or signal. Returns the line.
fn one_line_error(out: &Output, parts: &[&str]) -> String {
    let e = text(&out.stderr);
    assert!(out.status.code().is_some(), "killed by a signal: {e}");
    assert!(!out.status.success(), "succeeded: {e}");
    assert!(!e.contains("panicked"), "{e}");
    let lines: Vec<&str> = e.lines().filter(|l| !l.starts_with("adapter ")).collect();
    assert_eq!(lines.len(), 1, "one line: {e}");
    for p in parts {
        assert!(lines[0].contains(p), "{p:?} not in {e}");
    }
    assert!(lines[0].starts_with("error: "), "{e}");
    lines[0].to_string()
}

fn write(name: &str, body: &str) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const STUDY: &str = "name = \"hostile\"\nvehicle = \"remus100\"\nseed = 1\nruns_per_cell = 1\n\
                     refresh_s = [0.1]\nplatform_speed_kn = [1.0]\nradius_m = [inf]\n[start]\n\
                     x_m = -110.0\ny_m = 20.0\nz_m = -20.0\n[plan]\narrival_speed_mps = 0.5\n";

// ── Not a regular file, or huge ────────────────────────────────────────────────────────

/// Hostile inputs of the "not a regular file" and "huge" classes, as the command line meets
/// them: a device that reads zeros for ever, a FIFO nobody writes to (opening it would block),
/// a directory, a link to a device, a 3 GB sparse file. Each is refused at once with one line
/// naming the file and what it is (or its size and the limit), never read. Each run is bounded
/// by `timeout 20` so a regression that blocks fails instead of hanging the suite.
#[test]
fn inputs_that_are_not_regular_files_or_are_huge_are_refused_at_once_naming_them() {
    let dir = tmp("hostile-files");
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("scenario.fifo");
    let _ = std::fs::remove_file(&fifo);
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let link = dir.join("zero.toml");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    let sparse = dir.join("sparse.toml");
    std::fs::File::create(&sparse)
        .unwrap()
        .set_len(3 << 30)
        .unwrap();
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, String, &str)> = vec![
        (
            vec!["run".into(), "/dev/zero".into()],
            "/dev/zero".into(),
            "a character device",
        ),
        (vec!["check".into(), s(&fifo)], s(&fifo), "a FIFO"),
        (vec!["run".into(), s(&dir)], s(&dir), "a directory"),
        (
            vec!["render".into(), s(&link)],
            s(&link),
            "a character device",
        ),
        (
            vec!["check".into(), s(&sparse)],
            s(&sparse),
            "3221225472 bytes (3 GiB) is more than the 33554432 bytes (32 MiB)",
        ),
        (
            vec!["sweep".into(), "/dev/zero".into()],
            "/dev/zero".into(),
            "a character device",
        ),
        (vec!["path-report".into(), s(&fifo)], s(&fifo), "a FIFO"),
    ];
    for (args, file, what) in cases {
        let out = Command::new("timeout")
            .arg("20")
            .arg(env!("CARGO_BIN_EXE_dynasim"))
            .args(&args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .expect("runs");
        let e = text(&out.stderr);
        assert_ne!(out.status.code(), Some(124), "{args:?} hung");
        assert!(!out.status.success(), "{args:?} succeeded");
        assert_eq!(e.lines().count(), 1, "{args:?}: one line: {e}");
        assert!(
            e.contains(&format!("{file}: cannot read: ")) && e.contains(what),
            "{args:?}: {e}"
        );
    }
    let _ = std::fs::remove_file(&sparse);
    let _ = std::fs::remove_file(&fifo);
}

/// Outputs never replace inputs: `--csv`, `--rerun save` and `render --out` naming the
/// scenario file (by another spelling, through a link, too) are refused before anything is
/// written, naming the flag and the file, and the scenario is left as it was.
#[test]
fn an_output_that_would_replace_the_scenario_is_refused_and_the_file_kept() {
    let scenario = tmp("keep-me.toml");
    let original = "vehicle = \"nps-auv-iii\"\nduration_s = 2.0\n";
    std::fs::write(&scenario, original).unwrap();
    let link = tmp("keep-me-link.toml");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&scenario, &link).unwrap();
    let s = scenario.to_str().unwrap();
    let dotted = format!(
        "{}/./{}",
        scenario.parent().unwrap().display(),
        scenario.file_name().unwrap().to_str().unwrap()
    );
    for (args, flag) in [
        (vec!["run", s, "--csv", &dotted], "--csv"),
        (vec!["run", s, "--csv", link.to_str().unwrap()], "--csv"),
        (vec!["run", s, "--rerun", "save", s], "--rerun save"),
        (vec!["render", s, "--out", s], "--out"),
    ] {
        let out = dynasim(&args);
        let e = text(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(
            e.contains(flag) && e.contains("that is the scenario file this run reads"),
            "{args:?}: {e}"
        );
        assert_eq!(
            std::fs::read_to_string(&scenario).unwrap(),
            original,
            "{args:?}"
        );
    }
    let _ = std::fs::remove_file(&link);
}

/// A stream with no receiver says so: `--rerun connect` to a port nothing listens on ends
/// in an error naming the address (it used to exit 0 reporting the frames as sent).
#[test]
fn a_rerun_stream_to_nobody_is_an_error_not_a_success() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("rerun+http://127.0.0.1:{port}/proxy");
    let out = Command::new("timeout")
        .arg("120")
        .arg(env!("CARGO_BIN_EXE_dynasim"))
        .args(["run", "--rerun", "connect", &addr])
        .env_remove("DYNASIM_VEHICLE_PATH")
        .output()
        .expect("runs");
    let e = text(&out.stderr);
    assert_ne!(out.status.code(), Some(124), "hung");
    assert!(!out.status.success(), "{e}");
    assert!(
        e.contains("the recording is incomplete") && e.contains(&format!("127.0.0.1:{port}")),
        "{e}"
    );
}

// ── Numbers without an upper bound ─────────────────────────────────────────────────────

/// Every length, spacing and speed of a recovery plan has a limit, checked before a point is
/// laid: the planner integrates its path every centimetre, and a turn radius of 1e308 m asked
/// for more memory than any machine has (the process aborted).
#[test]
fn a_plan_beyond_the_planners_limits_is_refused_before_it_allocates() {
    for (edit, field, limit) in [
        (
            "turn_radius_m = 1e308",
            "plan.turn_radius_m",
            "limit of 2000 m",
        ),
        ("slowdown_m = 1e9", "plan.slowdown_m", "limit of 2000 m"),
        (
            "spacing_m = 1e-300",
            "plan.spacing_m",
            "finer than the planner's step of 0.01 m",
        ),
        ("final_leg_m = 1e7", "plan.final_leg_m", "limit of 2000 m"),
    ] {
        let study = write("plan.toml", &format!("{STUDY}{edit}\n"));
        let out_dir = tmp("plan-out");
        let check: &[&str] = &["check", s(&study)];
        let sweep: &[&str] = &["sweep", s(&study), "--out", s(&out_dir)];
        for args in [check, sweep] {
            one_line_error(&bounded(args, BOUNDS), &[s(&study), field, limit]);
        }
    }
}

/// `run --frames` writes at most 100 000 pictures: `--every 1ms` of an hour's run asked for
/// 3.6 million PNGs (and the disk with them); refused before the run, naming the flag.
#[test]
fn a_frame_sequence_past_its_limit_is_refused_before_the_run() {
    let dir = tmp("frames");
    let out = bounded(
        &[
            "run",
            "assets/scenarios/one-hour.toml",
            "--frames",
            s(&dir),
            "--every",
            "1ms",
        ],
        BOUNDS,
    );
    one_line_error(
        &out,
        &[
            "--every 1ms",
            "3600001 pictures, more than the limit of 100000",
        ],
    );
    assert!(!dir.exists() || std::fs::read_dir(&dir).unwrap().next().is_none());
}

/// Counts have limits a user can read: 10 001 waypoints, 1 001 obstacles.
#[test]
fn counts_past_their_limits_are_refused_naming_the_count_and_the_limit() {
    let mut wps = String::from(
        "vehicle = \"remus100\"\nduration_s = 10.0\n[initial]\nz_m = 5.0\n[mission]\n\
         kind = \"waypoints\"\nlaw = \"los\"\nspeed_mps = 1.5\n",
    );
    for i in 0..10_001 {
        wps.push_str(&format!(
            "[[mission.waypoints]]\nx_m = {i}.0\ny_m = 0.0\nz_m = 5.0\n"
        ));
    }
    let f = write("waypoints.toml", &wps);
    one_line_error(
        &bounded(&["check", s(&f)], BOUNDS),
        &[
            "mission.waypoints",
            "10001 waypoints, more than the limit of 10000",
        ],
    );
    let mut obstacles = String::from("vehicle = \"remus100\"\nduration_s = 10.0\n");
    for i in 0..1_001 {
        obstacles.push_str(&format!(
            "[[obstacles]]\nshape = \"sphere\"\ncentre_ned_m = [{}.0, 500.0, 10.0]\nradius_m = 1.0\n",
            3 * i
        ));
    }
    let f = write("obstacles.toml", &obstacles);
    one_line_error(
        &bounded(&["check", s(&f)], BOUNDS),
        &["obstacles", "1001 obstacles, more than the limit of 1000"],
    );
}

// ── Allocation failure ─────────────────────────────────────────────────────────────────

/// The largest picture the command line takes, under a 4 GiB address space: a picture or a
/// one-line error saying the memory ran short, never an abort (an allocation that failed
/// aborted the process).
#[test]
fn the_largest_picture_under_a_memory_bound_is_drawn_or_refused_never_an_abort() {
    let png = tmp("huge.png");
    let out = bounded(
        &["render", "--size", "8192x8192", "--out", s(&png)],
        Bounds {
            time_s: 300,
            ..BOUNDS
        },
    );
    if out.status.success() {
        let img = image::open(&png).unwrap();
        assert_eq!((img.width(), img.height()), (8192, 8192));
    } else {
        one_line_error(&out, &["8192×8192 picture", "ask for a smaller --size"]);
    }
}

/// A grid of 2400 × 2400 cells (within the 25 000 000-cell cap) is drawn: its mesh is taken
/// from every k-th row and column to stay within the GPU's buffer limit (the whole grid's
/// vertex buffer passed the 256 MiB limit and wgpu panicked).
#[test]
fn a_grid_of_millions_of_cells_is_drawn_within_the_gpus_buffer_limit() {
    let n = 2400;
    let mut grid =
        format!("ncols {n}\nnrows {n}\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n");
    for r in 0..n {
        let row: Vec<String> = (0..n)
            .map(|c| format!("{:.1}", -20.0 - ((r + c) % 97) as f64 * 0.1))
            .collect();
        grid.push_str(&row.join(" "));
        grid.push('\n');
    }
    let asc = write("big-grid.asc", &grid);
    let scenario = write(
        "big-grid.toml",
        &format!(
            "vehicle = \"remus100\"\nterrain = \"{}\"\nduration_s = 1.0\n",
            s(&asc)
        ),
    );
    let png = tmp("big-grid.png");
    let out = bounded(
        &[
            "render",
            s(&scenario),
            "--size",
            "320x180",
            "--out",
            s(&png),
        ],
        Bounds {
            time_s: 300,
            ..BOUNDS
        },
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let img = image::open(&png).unwrap().to_rgba8();
    // The floor fills much of the picture: not one flat colour.
    let first = *img.get_pixel(160, 120);
    let varied = img.pixels().filter(|p| **p != first).count();
    assert!(varied > 320 * 180 / 10, "{varied} pixels differ");
    let _ = std::fs::remove_file(&asc);
}

// ── Failed writes and dead peers ───────────────────────────────────────────────────────

/// A file-size limit (`ulimit -f`) reached while the CSV log is written: an error naming the
/// file and the cause, and the file cut back to its last complete row (SIGXFSZ killed the
/// process with a row cut in half).
#[test]
fn a_csv_log_that_hits_a_file_size_limit_ends_at_its_last_complete_row() {
    let csv = tmp("limited.csv");
    let out = bounded(
        &["run", "assets/scenarios/one-hour.toml", "--csv", s(&csv)],
        Bounds {
            file_kib: Some(200),
            ..BOUNDS
        },
    );
    one_line_error(
        &out,
        &[
            s(&csv),
            "File too large",
            "it ends at its last complete row",
        ],
    );
    let body = std::fs::read_to_string(&csv).unwrap();
    assert!(body.ends_with('\n'));
    let width = body.lines().next().unwrap().split(',').count();
    assert!(body.lines().count() > 100);
    assert!(body.lines().all(|l| l.split(',').count() == width));
}

/// A recording whose writes fail (a file-size limit, a full device) ends in an error naming
/// the file, at once: the run hung for ever in the final flush.
#[test]
fn a_rerun_recording_whose_writes_fail_is_an_error_naming_the_file() {
    let rrd = tmp("limited.rrd");
    let out = bounded(
        &["run", "--rerun", "save", s(&rrd)],
        Bounds {
            file_kib: Some(200),
            ..BOUNDS
        },
    );
    one_line_error(
        &out,
        &[s(&rrd), "cannot write the recording", "File too large"],
    );
    one_line_error(
        &bounded(&["run", "--rerun", "save", "/dev/full"], BOUNDS),
        &["/dev/full", "No space left on device"],
    );
}

/// Outputs that cannot be written: a picture to a full device, a sweep into a directory that
/// cannot be made. Each is an error naming the file and the cause; the sweep's comes before
/// its runs (it came after all of them).
#[test]
fn outputs_that_cannot_be_written_are_errors_naming_them() {
    one_line_error(
        &bounded(&["render", "--out", "/dev/full"], BOUNDS),
        &["/dev/full", "No space left on device"],
    );
    let file = write("not-a-dir", "a file\n");
    let out = bounded(
        &[
            "sweep",
            "assets/studies/recovery-matrix.toml",
            "--out",
            s(&file.join("sub")),
        ],
        Bounds {
            time_s: 20,
            ..BOUNDS
        },
    );
    one_line_error(&out, &[s(&file.join("sub")), "cannot create"]);
}

// ── Names that break formats ───────────────────────────────────────────────────────────

/// A name that becomes a CSV column (a sonar's), or is shown on a line (a vehicle's, a
/// study's), is refused when it would break its format: a comma or a newline would split the
/// CSV header and shift every column, `=` would start a spreadsheet formula. Control
/// characters echoed in any error are shown escaped, never sent to the terminal.
#[test]
fn names_that_would_break_a_format_are_refused_and_shown_escaped() {
    for name in ["a,b\\nc", "=HYPERLINK(1)", "two words", ""] {
        let f = write(
            "sonar-name.toml",
            &format!(
                "vehicle = \"remus100\"\nduration_s = 1.0\n[[sensors.sonar]]\nname = \"{name}\"\n"
            ),
        );
        let e = one_line_error(
            &bounded(&["run", s(&f)], BOUNDS),
            &[
                "sensors.sonar[0].name",
                "expected 1 to 32 letters, digits and `_` `-`",
            ],
        );
        assert!(!e.contains('\u{1b}'));
    }
    let f = write(
        "escape.toml",
        "vehicle = \"nps\\u001b[2J\\u0007\"\nduration_s = 1.0\n",
    );
    let e = one_line_error(&bounded(&["check", s(&f)], BOUNDS), &["\\u{1b}[2J\\u{7}"]);
    assert!(!e.contains('\u{1b}') && !e.contains('\u{7}'), "{e:?}");
    let study = write(
        "title.toml",
        &STUDY.replace("name = \"hostile\"", "name = \"line one\\nline two\""),
    );
    one_line_error(
        &bounded(&["check", s(&study)], BOUNDS),
        &["name", "no control characters"],
    );
}

// ── Physics that a start can break ─────────────────────────────────────────────────────

/// A start inside an obstacle (a 10 km box round the start) is refused: the contact response
/// threw the hull out through the nearest face, 5 km in one step.
#[test]
fn a_start_inside_an_obstacle_is_refused() {
    let f = write(
        "inside.toml",
        "vehicle = \"remus100\"\nduration_s = 5.0\n[initial]\nz_m = 5.0\n[[obstacles]]\n\
         shape = \"box\"\ncentre_ned_m = [0.0, 0.0, 0.0]\nsize_m = [10000.0, 10000.0, 10000.0]\n",
    );
    one_line_error(
        &bounded(&["run", s(&f)], BOUNDS),
        &[
            "obstacles[0]",
            "the vehicle starts inside it",
            "a box 10000 x 10000 x 10000 m",
        ],
    );
    // Just clear of a sphere is a start like any other.
    let f = write(
        "beside.toml",
        "vehicle = \"remus100\"\nduration_s = 1.0\n[initial]\nz_m = 5.0\n[[obstacles]]\n\
         shape = \"sphere\"\ncentre_ned_m = [0.0, 3.0, 5.0]\nradius_m = 2.0\n",
    );
    let out = bounded(&["run", s(&f)], BOUNDS);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

// ── Inputs that lie ────────────────────────────────────────────────────────────────────

/// `sweep merge` checks every row against the study: a shard of another study with the
/// first study's study.toml copied in, and a row edited to a success with a NaN error, are
/// refused naming the file and line (the merge accepted both; the cell's mean became NaN).
#[test]
fn a_merge_refuses_shards_that_lie() {
    let study = write(
        "merge-study.toml",
        &STUDY.replace("runs_per_cell = 1", "runs_per_cell = 4"),
    );
    let other = write(
        "merge-other.toml",
        &STUDY
            .replace("runs_per_cell = 1", "runs_per_cell = 4")
            .replace("seed = 1", "seed = 2"),
    );
    let (a, b, c) = (tmp("shard-a"), tmp("shard-b"), tmp("shard-c"));
    for (file, shard, dir) in [
        (&study, "1/2", &a),
        (&study, "2/2", &b),
        (&other, "2/2", &c),
    ] {
        let out = dynasim(&["sweep", s(file), "--shard", shard, "--out", s(dir)]);
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    // Honest shards merge.
    let out = dynasim(&["sweep", "merge", s(&a), s(&b), "--out", s(&tmp("merged"))]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // Another study's shard dressed as this one's.
    std::fs::copy(a.join("study.toml"), c.join("study.toml")).unwrap();
    let runs_c = c.join("runs.csv");
    one_line_error(
        &bounded(
            &["sweep", "merge", s(&a), s(&c), "--out", s(&tmp("m2"))],
            BOUNDS,
        ),
        &[
            &format!("{}:2:", s(&runs_c)),
            "not this study's run 1",
            "seed",
        ],
    );
    // A row edited by hand: a success whose error is NaN.
    let runs_b = b.join("runs.csv");
    let body = std::fs::read_to_string(&runs_b).unwrap();
    let mut lines: Vec<String> = body.lines().map(str::to_string).collect();
    let mut cells: Vec<String> = lines[1].split(',').map(str::to_string).collect();
    cells[11] = "true".into();
    cells[12] = "NaN".into();
    cells[18] = String::new();
    lines[1] = cells.join(",");
    std::fs::write(&runs_b, lines.join("\n") + "\n").unwrap();
    one_line_error(
        &bounded(
            &["sweep", "merge", s(&a), s(&b), "--out", s(&tmp("m3"))],
            BOUNDS,
        ),
        &[
            &format!("{}:2:", s(&runs_b)),
            "a success without finite errors",
        ],
    );
}
