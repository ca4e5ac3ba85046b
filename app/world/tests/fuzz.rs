//! Fuzzed inputs: scenario files (the examples, a recording and a plan as the panels write
//! them), vehicle files (the built-ins and a tuned file as Save File writes it), ESRI ASCII
//! grids and GeoTIFF grids, each mutated by structure-aware edits (`mutate`) and loaded the way
//! the CLI loads them. Every case must end in a valid run (a short one, with every number of
//! the state finite) or a one-line error that names the file; a panic fails the test with the
//! smallest input proptest finds.
//!
//! A CI-sized number of cases by default; `DYNASIM_FUZZ_CASES=1000000 cargo test -p
//! dynasim-world --test fuzz -- --nocapture` runs the long mode and prints cases per format
//! (`DYNASIM_FUZZ_THREADS=N` spreads each format's cases over N threads).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod mutate;

use dynasim_sim::catalog::builtin_text;
use dynasim_sim::environment::Water;
use dynasim_sim::scenario::CommandSpec;
use dynasim_sim::tuning::Tuning;
use dynasim_sim::{Scenario, Simulation, VehicleModel};
use dynasim_world::{prepare, ElevationGrid, Terrain, WorldRun};
use mutate::{apply, dictionary, edit, fuzz, words, Edit};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

/// How a stop by the step's guard is marked among the outcomes: it names the simulated time,
/// the step and the first bad quantity rather than the file, and counts as refused.
const GUARD: &str = "stopped by the guard: ";

/// Physics steps a valid scenario is run for (the inputs, not the dynamics, are under test
/// here; the soak runs scenarios to their end).
const STEPS: u64 = 30;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A scratch file of fuzz thread `t` (`name` gives its extension, which the loaders look at).
fn scratch(t: usize, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynasim-fuzz-{}-{t}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// What the outcome's error must name: the file, or (a guard stop) the guard's mark.
fn named(outcome: &Result<(), String>, file: &'static str) -> &'static str {
    match outcome {
        Err(e) if e.starts_with(GUARD) => GUARD,
        _ => file,
    }
}

fn leak(v: Vec<String>) -> &'static [String] {
    Box::leak(v.into_boxed_slice())
}

/// The scenario seeds: every example and a recording (plans as the Mission Planner saves them
/// are fuzzed by dynasim-ui's `fuzz_plan`).
fn scenario_seeds() -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(root().join("assets/scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    out.sort();
    // A recording as the Recorder writes it: the session, then the operator's changes.
    let session = Scenario::load(&root().join("assets/scenarios/session.toml")).unwrap();
    let changes = vec![
        CommandSpec {
            rpm: Some(700.0),
            ..CommandSpec::at(0.5)
        },
        CommandSpec {
            rudder_deg: Some(-12.0),
            auto_depth: Some(true),
            ..CommandSpec::at(1.0)
        },
        CommandSpec {
            coefficients: [("hydro.N.\"u*r\"".to_string(), -0.01)].into(),
            ..CommandSpec::at(1.5)
        },
        CommandSpec {
            mission_start: Some(dynasim_sim::mission::MissionSpec::pattern(
                dynasim_sim::mission::MissionKind::Box,
                1.0,
                0.5,
            )),
            ..CommandSpec::at(2.0)
        },
        CommandSpec {
            neutral: true,
            ..CommandSpec::at(3.0)
        },
    ];
    out.push(dynasim_sim::recording::recording_text(&session, &changes, 4.0).unwrap());
    out
}

/// What a scenario file ends in: a short run with a finite state, or the error.
fn scenario_outcome(path: &Path) -> Result<(), String> {
    let mut s = Scenario::load(path).map_err(|e| e.to_string())?;
    let terrain = prepare(&mut s).map_err(|e| e.to_string())?;
    let mut w = WorldRun::new(&s, terrain);
    let steps = STEPS.min((s.spec.duration_s / s.spec.dt_s) as u64);
    for _ in 0..steps {
        // A valid file flown into numbers beyond the possible is stopped by the step's guard
        // with a one-line error naming the time, the step and the quantity.
        w.step().map_err(|e| format!("{GUARD}{e}"))?;
    }
    let st = &w.run.sim.state;
    let finite = st.position_ned_m.is_finite()
        && st.nu.iter().all(|x| x.is_finite())
        && st.world_from_body.is_finite();
    if finite {
        Ok(())
    } else {
        // A valid file flown into numbers that are not: a failure of the program, not of the
        // input (the step's guard must turn it into an error naming the file).
        Err(format!("NaN in the state after {steps} steps: {st:?}"))
    }
}

#[test]
fn fuzzed_scenario_files_end_in_a_run_or_a_one_line_error() {
    let seeds = leak(scenario_seeds());
    let seed_refs: Vec<&str> = seeds.iter().map(String::as_str).collect();
    let lines = dictionary(&seed_refs);
    let words = words(
        &seed_refs,
        &[
            "pool",
            "harbor",
            "bay",
            "nps-auv",
            "nps-auv-iii",
            "remus100",
            "box",
            "snake",
            "figure8",
            "rays",
            "waypoints",
            "los",
            "ilos",
            "course-los",
            "spatial-tracking",
            "cross-track",
            "dubins",
            "clothoid",
            "chsi",
            "spline",
            "b-spline",
            "kinematic",
            "dynamic",
            "jammed",
            "hardover",
            "reduced",
            "failed",
            "rudder",
            "main",
            "sphere",
            "cylinder",
            "box",
            "none.asc",
            "../x.toml",
            "",
        ],
    );
    let strategy = (
        0..seeds.len(),
        proptest::collection::vec(edit(lines, words), 1..6),
    );
    let t = fuzz("scenario", 1, 200, strategy, |thread, (i, edits), tally| {
        let path = scratch(thread, "scenario.toml");
        let bytes = apply(&seeds[i], &edits);
        std::fs::write(&path, &bytes).unwrap();
        let outcome = scenario_outcome(&path);
        if let Err(e) = &outcome {
            prop_assert!(
                !e.starts_with("NaN in the state"),
                "{e}\n--- the input:\n{}",
                String::from_utf8_lossy(&bytes)
            );
        }
        tally.check(&outcome, named(&outcome, "scenario.toml"))
    });
    assert!(
        t.accepted > t.cases / 20 && t.refused > t.cases / 20,
        "the edits must reach both sides: {t:?}"
    );
}

/// The vehicle seeds: the built-ins and a tuned file as Save File writes it.
fn vehicle_seeds() -> Vec<String> {
    let mut out: Vec<String> = ["nps-auv", "nps-auv-iii", "remus100"]
        .iter()
        .map(|n| builtin_text(n).unwrap().to_string())
        .collect();
    let mut t = Tuning::from_text(
        Path::new("nps-auv-iii.toml"),
        builtin_text("nps-auv-iii").unwrap(),
        Water::default(),
    )
    .unwrap();
    t.set("hydro.N.\"u*r\"", -0.01).unwrap();
    t.set("added_mass.derivatives.Zwdot", -0.09).unwrap();
    out.push(t.to_toml("tuned by the fuzz test"));
    out
}

/// What a vehicle file ends in: a model whose matrices are finite, flown for a few steps with
/// screws and fins over, or the error.
fn vehicle_outcome(path: &Path) -> Result<(), String> {
    let model = VehicleModel::load(path, Water::default()).map_err(|e| e.to_string())?;
    let matrices = [model.m_rb, model.m_inv];
    if !matrices.iter().flatten().flatten().all(|x| x.is_finite()) {
        return Err(format!(
            "accepted with a mass matrix that is not finite: {matrices:?}"
        ));
    }
    let mut sim = Simulation::new(
        model,
        Default::default(),
        dynasim_sim::environment::Current::none(),
        dynasim_sim::Mode::Dynamic,
        0.01,
    );
    sim.state.nu[0] = 1.0;
    for g in ["main", "rudder", "stern_plane"] {
        sim.command_group(g, if g == "main" { 1000.0 } else { 0.3 });
    }
    for _ in 0..STEPS {
        sim.step().map_err(|e| format!("{GUARD}{e}"))?;
    }
    Ok(())
}

#[test]
fn fuzzed_vehicle_files_end_in_a_model_or_a_one_line_error() {
    let seeds = leak(vehicle_seeds());
    let seed_refs: Vec<&str> = seeds.iter().map(String::as_str).collect();
    let lines = dictionary(&seed_refs);
    let words = words(
        &seed_refs,
        &["prime", "dimensional", "", "u*u*u", "eps", "rudder"],
    );
    let strategy = (
        0..seeds.len(),
        proptest::collection::vec(edit(lines, words), 1..6),
    );
    let t = fuzz("vehicle", 2, 200, strategy, |thread, (i, edits), tally| {
        let path = scratch(thread, "vehicle.toml");
        std::fs::write(&path, apply(&seeds[i], &edits)).unwrap();
        let outcome = vehicle_outcome(&path);
        if let Err(e) = &outcome {
            prop_assert!(!e.starts_with("accepted with"), "{e}");
        }
        tally.check(&outcome, named(&outcome, "vehicle.toml"))
    });
    assert!(
        t.accepted > t.cases / 20 && t.refused > t.cases / 20,
        "the edits must reach both sides: {t:?}"
    );
}

/// A small grid: a basin 40 m deep with a shelf, 12 × 9 cells of 25 m.
fn small_grid() -> ElevationGrid {
    let (ncols, nrows) = (12, 9);
    ElevationGrid {
        ncols,
        nrows,
        cell_m: 25.0,
        x0_m: 1000.0,
        y0_m: -500.0,
        elevation_m: (0..ncols * nrows)
            .map(|k| {
                let (i, j) = ((k % ncols) as f64, (k / ncols) as f64);
                -40.0 + 3.0 * i + 1.5 * (j - 4.0).abs()
            })
            .collect(),
    }
}

/// What a terrain file ends in: a terrain with its default start in the water, or the error.
fn terrain_outcome(path: &Path) -> Result<(), String> {
    let t = Terrain::load(&path.to_string_lossy()).map_err(|e| e.to_string())?;
    let start = t.default_start();
    if !(start.position_ned_m.is_finite() && start.yaw_deg.is_finite()) {
        return Err(format!(
            "accepted with a start that is not finite: {start:?}"
        ));
    }
    Ok(())
}

#[test]
fn fuzzed_esri_ascii_grids_end_in_a_terrain_or_a_one_line_error() {
    let seed_path = scratch(usize::MAX, "grid.asc");
    dynasim_world::esri::write(&seed_path, &small_grid()).unwrap();
    let seed = std::fs::read_to_string(&seed_path).unwrap();
    let header: Vec<String> = seed.lines().take(6).map(str::to_string).collect();
    let mut extra = header.clone();
    extra.extend(
        [
            "NODATA_value -9999",
            "xllcenter 0",
            "yllcenter 0",
            "-9999 -9999 -9999",
            "1 2 3 x",
        ]
        .map(str::to_string),
    );
    let lines = leak(extra);
    let words = leak(vec![String::new()]);
    let strategy = proptest::collection::vec(edit(lines, words), 1..5);
    fuzz("esri-ascii", 3, 300, strategy, |thread, edits, tally| {
        let path = scratch(thread, "grid.asc");
        std::fs::write(&path, apply(&seed, &edits)).unwrap();
        let outcome = terrain_outcome(&path);
        if let Err(e) = &outcome {
            prop_assert!(!e.starts_with("accepted with"), "{e}");
        }
        tally.check(&outcome, "grid.asc")
    });
}

/// Edits of a binary file: a byte, a 32-bit word set to an awkward value (counts, offsets and
/// sizes in a TIFF are such words), bytes cut off the end.
#[derive(Debug, Clone)]
enum BinEdit {
    Byte(usize, u8),
    Word(usize, u32),
    Cut(usize),
}

fn bin_edit() -> impl Strategy<Value = BinEdit> {
    let k = any::<usize>();
    let awkward = proptest::sample::select(vec![
        0u32,
        1,
        2,
        0xFFFF,
        0x1_0000,
        0x7FFF_FFFF,
        0xFFFF_FFFF,
        1_000_000,
        100_000_000,
    ]);
    prop_oneof![
        3 => (k, any::<u8>()).prop_map(|(k, b)| BinEdit::Byte(k, b)),
        3 => (k, prop_oneof![awkward, any::<u32>()]).prop_map(|(k, w)| BinEdit::Word(k, w)),
        1 => k.prop_map(BinEdit::Cut),
    ]
}

fn bin_apply(seed: &[u8], edits: &[BinEdit]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for e in edits {
        let n = b.len().max(1);
        match *e {
            BinEdit::Byte(k, v) if !b.is_empty() => b[k % n] = v,
            BinEdit::Word(k, w) if b.len() >= 4 => {
                // Mostly in the header and the tag directory, where the words that matter are.
                let at = if k % 2 == 0 {
                    k % 64.min(b.len() - 3)
                } else {
                    k % (b.len() - 3)
                };
                b[at..at + 4].copy_from_slice(&w.to_le_bytes());
            }
            BinEdit::Cut(k) => b.truncate(k % n),
            _ => {}
        }
    }
    b
}

#[test]
fn fuzzed_geotiff_grids_end_in_a_terrain_or_a_one_line_error() {
    let seed_path = scratch(usize::MAX, "grid.tif");
    dynasim_world::geotiff::write(&seed_path, &small_grid()).unwrap();
    let seed = std::fs::read(&seed_path).unwrap();
    let strategy = proptest::collection::vec(bin_edit(), 1..5);
    fuzz("geotiff", 4, 300, strategy, |thread, edits, tally| {
        let path = scratch(thread, "grid.tif");
        std::fs::write(&path, bin_apply(&seed, &edits)).unwrap();
        let outcome = terrain_outcome(&path);
        if let Err(e) = &outcome {
            prop_assert!(!e.starts_with("accepted with"), "{e}");
        }
        tally.check(&outcome, "grid.tif")
    });
}

#[test]
fn the_mutations_keep_most_inputs_well_formed() {
    // The edits are meant to reach validation, not only the parser: a number edit of a seed
    // changes one number and keeps the rest.
    let text = "a = 1\nb = \"x\" # 2\nc = [3, -4.5e2]\n";
    let out = apply(text, &[Edit::Number(2, "nan".into())]);
    assert_eq!(
        String::from_utf8(out).unwrap(),
        "a = 1\nb = \"x\" # 2\nc = [3, nan]\n"
    );
    let out = apply(text, &[Edit::Word(0, "y".into())]);
    assert_eq!(
        String::from_utf8(out).unwrap(),
        "a = 1\nb = \"y\" # 2\nc = [3, -4.5e2]\n"
    );
}
