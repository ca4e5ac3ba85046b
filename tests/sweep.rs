//! `dynasim sweep` end to end: the files it writes, results independent of threads and shards,
//! `sweep merge` giving exactly what one unsharded sweep writes, and clear errors.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{dynasim, text};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("dynasim-sweep-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small study: 2 refresh intervals × 2 speeds × 2 radii × 3 runs from starts close behind
/// the platform (seconds of simulated time each).
const SMALL: &str = "name = \"small\"\nvehicle = \"remus100\"\nseed = 5\nruns_per_cell = 3\n\
refresh_s = [0.1, 2.0]\nplatform_speed_kn = [1.0, 2.0]\nradius_m = [500.0, inf]\n\
[start]\nx_m = [-45.0, -35.0]\ny_m = [-5.0, 5.0]\nz_m = [-3.0, 3.0]\nyaw_deg = [-10.0, 10.0]\n";

fn small_study(d: &Path) -> PathBuf {
    let p = d.join("small.toml");
    std::fs::write(&p, SMALL).unwrap();
    p
}

fn sweep(study: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "sweep",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = dynasim(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    text(&o.stdout)
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_sweep_writes_one_row_per_run_a_summary_per_cell_and_plots() {
    let d = dir("files");
    let out = d.join("out");
    let said = sweep(&small_study(&d), &out, &[]);
    assert!(said.contains("24 runs in"), "{said}");
    assert!(
        said.contains("runs/s") && said.contains("ms per run"),
        "{said}"
    );
    let runs = String::from_utf8(read(&out.join("runs.csv"))).unwrap();
    let mut lines = runs.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "refresh_s",
        "platform_speed_kn",
        "radius_m",
        "run",
        "seed",
        "success",
        "position_error_m",
        "position_error_h_m",
        "position_error_v_m",
        "bearing_error_yaw_deg",
        "bearing_error_pitch_deg",
        "failure",
    ] {
        assert!(header.contains(&col), "no column {col}: {header:?}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 24);
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    assert!(
        rows.iter().any(|r| r[col("radius_m")] == "inf"),
        "straight is inf"
    );
    // Every run at 0.1 s succeeds and says so; its errors are numbers within the bounds.
    for r in rows.iter().filter(|r| r[col("refresh_s")] == "0.1") {
        assert_eq!(r[col("success")], "true", "{r:?}");
        let e: f64 = r[col("position_error_m")].parse().unwrap();
        assert!(e.is_finite() && e <= 0.4, "{r:?}");
        assert_eq!(r[col("failure")], "", "{r:?}");
    }
    // Seeds differ run to run.
    let seeds: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[col("seed")]).collect();
    assert_eq!(seeds.len(), 24);
    // runs.parquet holds the same rows, typed: every number equal to the CSV's.
    let file = std::fs::File::open(out.join("runs.parquet")).unwrap();
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap();
    let batches: Vec<_> = reader.map(|b| b.unwrap()).collect();
    assert_eq!(batches.iter().map(|b| b.num_rows()).sum::<usize>(), 24);
    let b = &batches[0];
    assert_eq!(b.num_columns(), header.len());
    let pe = b
        .column_by_name("position_error_m")
        .unwrap()
        .as_any()
        .downcast_ref::<arrow_array::Float64Array>()
        .unwrap();
    let ok = b
        .column_by_name("success")
        .unwrap()
        .as_any()
        .downcast_ref::<arrow_array::BooleanArray>()
        .unwrap();
    for (i, r) in rows.iter().enumerate().take(b.num_rows()) {
        let csv: f64 = r[col("position_error_m")].parse().unwrap();
        assert!(
            csv.to_bits() == pe.value(i).to_bits(),
            "row {i}: {csv} vs {}",
            pe.value(i)
        );
        assert_eq!(ok.value(i).to_string(), r[col("success")]);
    }
    let cells = String::from_utf8(read(&out.join("cells.csv"))).unwrap();
    assert_eq!(cells.lines().count(), 1 + 8, "{cells}");
    assert!(cells.lines().next().unwrap().contains("success_rate"));
    for png in [
        "errors-along-path-position.png",
        "errors-along-path-bearing.png",
        "final-position-errors-by-speed.png",
        "final-bearing-errors-by-refresh.png",
        "final-position-errors-by-radius.png",
    ] {
        let img = image::open(out.join(png)).unwrap_or_else(|e| panic!("{png}: {e}"));
        assert_eq!((img.width(), img.height()), (900, 500));
    }
}

/// The same study on one thread and on two writes the same bytes; three shards merged write
/// exactly what the unsharded sweep wrote, plots included.
#[test]
fn threads_and_shards_change_nothing_and_a_merge_is_the_unsharded_sweep() {
    let d = dir("shards");
    let study = small_study(&d);
    let whole = d.join("whole");
    sweep(&study, &whole, &["--threads", "2"]);
    let one = d.join("one");
    sweep(&study, &one, &["--threads", "1"]);
    assert_eq!(read(&whole.join("runs.csv")), read(&one.join("runs.csv")));
    let shards: Vec<PathBuf> = (1..=3).map(|k| d.join(format!("shard{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        let said = sweep(&study, s, &["--shard", &format!("{}/3", k + 1)]);
        assert!(said.contains("8 runs in"), "{said}");
        assert!(!s.join("cells.csv").exists(), "a shard writes no summary");
    }
    let merged = d.join("merged");
    let mut args = vec!["sweep", "merge"];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = dynasim(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&whole)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.len() >= 8, "{names:?}");
    for name in &names {
        assert_eq!(
            read(&whole.join(name)),
            read(&merged.join(name)),
            "{name} differs between the unsharded sweep and the merge"
        );
    }
    // A merge missing a shard, or given one twice, says which run.
    let o = dynasim(&[
        "sweep",
        "merge",
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        d.join("partial").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("missing"), "{}", text(&o.stderr));
    let o = dynasim(&[
        "sweep",
        "merge",
        shards[0].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        shards[2].to_str().unwrap(),
        "--out",
        d.join("twice").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("twice"), "{}", text(&o.stderr));
}

#[test]
fn bad_sweep_input_is_one_clear_line() {
    let d = dir("bad");
    let study = small_study(&d);
    let s = study.to_str().unwrap();
    for (args, expected) in [
        (
            vec!["sweep", s, "--shard", "4/3"],
            "--shard `4/3`: expected 1 ≤ K ≤ N",
        ),
        (vec!["sweep", s, "--shard", "2"], "expected K/N"),
        (
            vec!["sweep", s, "--threads", "0"],
            "--threads 0: expected 1 to 256 worker threads",
        ),
        (
            vec!["sweep", s, "--threads", "100000"],
            "--threads 100000: expected 1 to 256 worker threads",
        ),
        (vec!["sweep"], "give a study file"),
        (vec!["sweep", "no-such.toml"], "no-such.toml: cannot read"),
    ] {
        let o = dynasim(&args);
        assert!(!o.status.success(), "{args:?}");
        let e = text(&o.stderr);
        assert!(e.contains(expected), "{args:?}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
    }
    let bad = d.join("bad.toml");
    for (body, expected) in [
        (
            SMALL.replace("runs_per_cell = 3", "runs_per_cell = 0"),
            "bad.toml: runs_per_cell: expected at least 1",
        ),
        (
            SMALL.replace("radius_m = [500.0, inf]", "radius_m = [5.0]"),
            "bad.toml: radius_m[0]: 5: expected 20 m to 1000 km, or inf",
        ),
        (
            SMALL.replace("refresh_s = [0.1, 2.0]", "refresh_s = [-1.0]"),
            "bad.toml: refresh_s[0]",
        ),
        (
            SMALL.replace("vehicle = \"remus100\"", "vehicle = \"nope\""),
            "no vehicle named `nope`",
        ),
        (
            format!("{SMALL}[plan]\nturn_radius_m = 3.0\n"),
            "plan.turn_radius_m: 3 m is tighter than the vehicle's turning radius",
        ),
        (format!("{SMALL}bogus = 1\n"), "unknown field `bogus`"),
        (
            SMALL.replace("z_m = [-3.0, 3.0]", "z_m = [-80.0, 3.0]"),
            "start.z_m: -80 m puts the start above the water",
        ),
    ] {
        std::fs::write(&bad, body).unwrap();
        let o = dynasim(&[
            "sweep",
            bad.to_str().unwrap(),
            "--out",
            d.join("x").to_str().unwrap(),
        ]);
        assert!(!o.status.success());
        let e = text(&o.stderr);
        assert!(e.contains(expected), "{expected}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
    }
}

/// The first run in the renderer: near the cage as the bow enters it, the vehicle (the REMUS
/// 100's yellow hull), the planned path (magenta) and the flown trail (orange, under the path
/// where they coincide) are in the picture, and the cage's frame round them.
#[test]
fn the_first_run_is_drawn_entering_the_cage() {
    let d = dir("picture");
    let study = d.join("one.toml");
    std::fs::write(
        &study,
        SMALL
            .replace("runs_per_cell = 3", "runs_per_cell = 1")
            .replace("refresh_s = [0.1, 2.0]", "refresh_s = [0.1]")
            .replace(
                "platform_speed_kn = [1.0, 2.0]",
                "platform_speed_kn = [1.0]",
            )
            .replace("radius_m = [500.0, inf]", "radius_m = [inf]"),
    )
    .unwrap();
    let out = d.join("out");
    let said = sweep(&study, &out, &[]);
    if let Some(line) = said.lines().find(|l| l.starts_with("pictures  not drawn")) {
        common::skip(line);
        return;
    }
    let img = image::open(out.join("run0-arrival.png")).unwrap().to_rgb8();
    let (mut hull, mut path, mut trail, mut cage) = (0, 0, 0, 0);
    for p in img.pixels() {
        let [r, g, b] = p.0.map(i32::from);
        if r > 200 && g > 140 && b < 90 {
            trail += 1;
        } else if (100..200).contains(&r)
            && (80..170).contains(&g)
            && b < 70
            && r >= g
            && r - g < 50
        {
            hull += 1;
        }
        if r > 150 && g < 80 && b > 100 {
            path += 1;
        }
        if r > 90 && g < 80 && b < 60 && r > 2 * g {
            cage += 1;
        }
    }
    println!("hull {hull}, path {path}, trail {trail}, cage {cage}");
    assert!(hull > 300, "no vehicle: hull {hull}");
    assert!(path > 300, "no planned path: {path}");
    // The trail lies under the path where the vehicle tracked it closely: some of it shows.
    assert!(trail > 50, "no trail: {trail}");
    assert!(cage > 20_000, "no cage: {cage}");
}

/// `sweep --rerun FILE.rrd` saves the first run: rerun's decoder reads it back whole, with the
/// platform's frame moving at every frame and the cage's zones and the plan under it once.
#[test]
fn the_first_run_is_saved_for_rerun_with_the_platform_frame_and_its_cage() {
    use dynasim_stream::rerun::{log::Chunk, log::LogMsg, StoreKind};
    let d = dir("rerun");
    let rrd = d.join("run0.rrd");
    let said = sweep(
        &small_study(&d),
        &d.join("out"),
        &["--rerun", rrd.to_str().unwrap()],
    );
    assert!(said.contains("rerun     run 0 ("), "{said}");
    let reader = std::io::BufReader::new(std::fs::File::open(&rrd).unwrap());
    let mut rows_by_entity = std::collections::BTreeMap::<String, (usize, bool)>::new();
    for msg in re_log_encoding::DecoderApp::decode_lazy(reader) {
        if let LogMsg::ArrowMsg(store, arrow) = msg.unwrap() {
            if store.kind() != StoreKind::Recording {
                continue;
            }
            let c = Chunk::from_arrow_msg(&arrow).unwrap();
            let e = rows_by_entity
                .entry(c.entity_path().to_string())
                .or_default();
            e.0 += c.num_rows();
            e.1 |= c.is_static();
        }
    }
    let rows = |p: &str| rows_by_entity.get(p).map_or(0, |e| e.0);
    for p in ["/world/platform/zones", "/world/platform/plan"] {
        assert!(
            rows_by_entity.get(p).is_some_and(|e| e.1),
            "{p} static: {rows_by_entity:?}"
        );
    }
    let frames = rows("/world/platform");
    assert!(frames > 100, "platform frames: {rows_by_entity:?}");
    assert!(
        rows("/world/vehicle") > frames,
        "vehicle pose every frame and its mesh"
    );
    assert!(rows("/plots/position_error") >= frames);
}

/// `path-report` on a study file reports its first run's plan: its stages and its curvature
/// within the vehicle's limit.
#[test]
fn path_report_reports_a_study_plan() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = dynasim(&[
        "path-report",
        root.join("assets/studies/recovery-reference.toml")
            .to_str()
            .unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let s = text(&o.stdout);
    assert!(s.contains("from (-110.0, 20.0, -20.0) m"), "{s}");
    assert!(s.contains("stages    1: 0.0 m"), "{s}");
    assert!(s.contains("3: 10.0 m to the recovery point"), "{s}");
    assert!(
        s.contains("(within)") && s.contains("G2: continuous"),
        "{s}"
    );
    assert!(s.contains("0.50 m/s at arrival"), "{s}");
}

/// `dynasim check` knows a study file: what it holds, and how many of its starts can be planned.
#[test]
fn check_reads_a_study_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = dynasim(&[
        "check",
        root.join("assets/studies/recovery-matrix.toml")
            .to_str()
            .unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let s = text(&o.stdout);
    assert!(s.contains("ok: recovery study"), "{s}");
    assert!(s.contains("63 cells x 30 runs = 1890 runs"), "{s}");
}
