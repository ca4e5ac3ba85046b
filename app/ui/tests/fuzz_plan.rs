//! Fuzzed Mission Planner files: plans written as Save writes them (the session's scenario
//! with the vehicle starting where it is and the planned mission), mutated by structure-aware
//! edits, read as `dynasim run` reads them and flown for a few hundred steps in their world.
//! Every case ends in a run with a finite state or a one-line error naming the file; never a
//! panic.
//!
//! `DYNASIM_FUZZ_CASES=1000000 cargo test -p dynasim-ui --test fuzz_plan -- --nocapture` is the
//! long mode.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

#[path = "../../world/tests/mutate/mod.rs"]
mod mutate;

use dynasim_sim::mission::{MissionKind, MissionSpec, WaypointSpec};
use dynasim_sim::Scenario;
use dynasim_ui::plan_file::scenario_text;
use dynasim_world::{prepare, WorldRun};
use mutate::{apply, dictionary, edit, fuzz, threads, words};
use std::path::Path;

/// Plans as Save writes them: a box, and waypoints flown by LOS, from the session a few
/// seconds in (so the start is a moving vehicle, not the file's start).
fn seeds() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut scenario = Scenario::load(&root.join("assets/scenarios/session.toml")).unwrap();
    let terrain = prepare(&mut scenario).unwrap();
    let mut w = WorldRun::new(&scenario, terrain);
    w.run.sim.start_group_at("main", 600.0);
    for _ in 0..300 {
        w.step().unwrap();
    }
    let mut waypoints = MissionSpec::new(MissionKind::Waypoints, 0.6);
    waypoints.lookahead_m = Some(3.0);
    for (x, y) in [(8.0, 6.0), (14.0, 14.0), (8.0, 24.0)] {
        waypoints.waypoints.push(WaypointSpec {
            x_m: x,
            y_m: y,
            z_m: 1.2,
            speed_mps: None,
        });
    }
    [MissionSpec::pattern(MissionKind::Box, 0.6, 1.0), waypoints]
        .into_iter()
        .map(|m| scenario_text(&scenario, &w, m).unwrap())
        .collect()
}

/// A plan file read and flown: the error, or a finite state after 300 steps.
fn outcome(path: &Path) -> Result<(), String> {
    let mut s = Scenario::load(path).map_err(|e| e.to_string())?;
    let terrain = prepare(&mut s).map_err(|e| e.to_string())?;
    let mut w = WorldRun::new(&s, terrain);
    let steps = 300.min((s.spec.duration_s / s.spec.dt_s) as u64);
    for _ in 0..steps {
        w.step().map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let st = &w.run.sim.state;
    if st.position_ned_m.is_finite() && st.nu.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!("NaN in the state after {steps} steps: {st:?}"))
    }
}

#[test]
fn fuzzed_plan_files_end_in_a_run_or_a_one_line_error() {
    let seeds: &'static [String] = Box::leak(seeds().into_boxed_slice());
    let refs: Vec<&str> = seeds.iter().map(String::as_str).collect();
    // The seeds are good plans: each runs.
    for (i, s) in seeds.iter().enumerate() {
        let p =
            std::env::temp_dir().join(format!("dynasim-plan-seed-{}-{i}.toml", std::process::id()));
        std::fs::write(&p, s).unwrap();
        outcome(&p).unwrap_or_else(|e| panic!("seed {i}: {e}\n{s}"));
        let _ = std::fs::remove_file(&p);
    }
    let lines = dictionary(&refs);
    let words = words(
        &refs,
        &[
            "box",
            "snake",
            "figure8",
            "waypoints",
            "rays",
            "los",
            "ilos",
        ],
    );
    let path = |thread: usize| {
        std::env::temp_dir().join(format!(
            "dynasim-fuzz-plan-{}-{thread}.toml",
            std::process::id()
        ))
    };
    let strategy = (
        0..seeds.len(),
        proptest::collection::vec(edit(lines, words), 1..5),
    );
    fuzz(
        "plan file",
        11,
        100,
        strategy,
        |thread, (i, edits), tally| {
            let path = path(thread);
            std::fs::write(&path, apply(&seeds[i], &edits)).unwrap();
            tally.check(&outcome(&path), "dynasim-fuzz-plan")
        },
    );
    for thread in 0..threads() as usize {
        let _ = std::fs::remove_file(path(thread));
    }
}
