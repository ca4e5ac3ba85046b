//! Fuzzed recovery study files: the shipped studies mutated by structure-aware edits, read as
//! `dynasim sweep` reads them and, when accepted, one run flown for up to 20 simulated
//! seconds. Every case ends in an outcome with finite numbers (or NaN errors for a run that
//! did not arrive) or a one-line error naming the file; never a panic or a hang.
//!
//! `DYNASIM_FUZZ_CASES=1000000 cargo test -p dynasim-sim --test fuzz_study -- --nocapture` is
//! the long mode.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

#[path = "../../world/tests/mutate/mod.rs"]
mod mutate;

use dynasim_sim::recovery::fly;
use dynasim_sim::recovery::study::Study;
use mutate::{apply, dictionary, edit, fuzz, threads, words};
use std::path::Path;

#[test]
fn fuzzed_study_files_end_in_a_run_or_a_one_line_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/studies");
    let mut seeds: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    seeds.sort();
    assert!(seeds.len() >= 5, "{} study files", seeds.len());
    let seeds: &'static [String] = Box::leak(seeds.into_boxed_slice());
    let refs: Vec<&str> = seeds.iter().map(String::as_str).collect();
    let lines = dictionary(&refs);
    let words = words(
        &refs,
        &[
            "inf",
            "-inf",
            "nan",
            "nps-auv",
            "nps-auv-iii",
            "[control.yaw]",
            "[navigation]",
        ],
    );
    let path = |thread: usize| {
        std::env::temp_dir().join(format!(
            "dynasim-fuzz-study-{}-{thread}.toml",
            std::process::id()
        ))
    };
    let strategy = (
        0..seeds.len(),
        proptest::collection::vec(edit(lines, words), 1..5),
    );
    fuzz(
        "study file",
        13,
        200,
        strategy,
        |thread, (i, edits), tally| {
            let path = path(thread);
            std::fs::write(&path, apply(&seeds[i], &edits)).unwrap();
            let outcome = Study::read(&path).map_err(|e| e.to_string()).map(|mut s| {
                // One run, cut to 20 s so that a case costs milliseconds.
                s.spec.max_time_s = s.spec.max_time_s.min(20.0);
                let id = s.runs()[0];
                let o = fly(&s.setup(&id), id.seed, None);
                for v in [
                    o.position_error_h_m,
                    o.position_error_v_m,
                    o.bearing_error_yaw_deg,
                    o.bearing_error_pitch_deg,
                ] {
                    assert!(v.is_finite() || (v.is_nan() && !o.success), "{o:?}");
                }
                if let Some(f) = &o.failure {
                    assert!(f.time_s.is_finite() && !f.message.contains('\n'), "{f:?}");
                }
            });
            tally.check(&outcome, "dynasim-fuzz-study")
        },
    );
    for thread in 0..threads() as usize {
        let _ = std::fs::remove_file(path(thread));
    }
}
