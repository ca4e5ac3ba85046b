//! Fuzzed operator scripts (the `--script` files of the window): the test session's script
//! mutated by structure-aware edits, read as the window reads it and, when accepted, carried
//! out on a session for a few simulated seconds. Every case ends in a session that ran (with
//! every number of the state finite) or a one-line error naming the file; never a panic.
//!
//! `DYNASIM_FUZZ_CASES=1000000 cargo test -p dynasim-ui --test fuzz_script -- --nocapture` is
//! the long mode.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

#[path = "../../world/tests/mutate/mod.rs"]
mod mutate;

use dynasim_sim::Scenario;
use dynasim_ui::script::Script;
use dynasim_ui::{App, Start};
use mutate::{apply, dictionary, edit, fuzz, threads, words};
use std::path::Path;

#[test]
fn fuzzed_operator_scripts_end_in_a_session_or_a_one_line_error() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let seed = std::fs::read_to_string(root.join("tests/data/window-session.toml")).unwrap();
    let extra = "[[action]]\nat_s = 1.0\ntune = 'hydro.N.\"u*r\"'\nvalue = -0.01\n\
                 [[action]]\nat_s = 1.5\ncheck = \"Mission Planner\"\non = true\n\
                 [[action]]\nat_s = 2.0\npress = \"Harbor\"\n\
                 [[action]]\nat_s = 2.5\nset = \"Warp\"\nvalue = 4.0\n";
    let seeds: &'static [String] =
        Box::leak(vec![seed.clone(), format!("{seed}{extra}")].into_boxed_slice());
    let refs: Vec<&str> = seeds.iter().map(String::as_str).collect();
    let lines = dictionary(&refs);
    let words = words(
        &refs,
        &[
            "Box",
            "Snake",
            "Figure 8",
            "Manual",
            "Neutral",
            "Reset",
            "Exit",
            "Pool",
            "Bay",
            "Screenshot",
            "Sonar 5",
            "Sonar 6",
            "Pause",
            "Inclination",
            "Twist",
            "R. V. RPM",
            "Port planes",
            "Recorder",
            "Coefficients",
            "mass.mass_kg",
            "added_mass.derivatives.Xudot",
        ],
    );
    let session =
        Start::prepare(Scenario::load(&root.join("assets/scenarios/session.toml")).unwrap())
            .unwrap();
    let path = |thread: usize| {
        std::env::temp_dir().join(format!(
            "dynasim-fuzz-script-{}-{thread}.toml",
            std::process::id()
        ))
    };
    let strategy = (
        0..seeds.len(),
        proptest::collection::vec(edit(lines, words), 1..5),
    );
    fuzz(
        "operator script",
        7,
        100,
        strategy,
        |thread, (i, edits), tally| {
            let path = path(thread);
            std::fs::write(&path, apply(&seeds[i], &edits)).unwrap();
            let outcome = Script::load(&path).map(|script| {
                // Carried out on a session, a frame of 0.1 s at a time, up to 4 s.
                let mut app = App::new(session.clone());
                app.script = Some(script);
                for _ in 0..40 {
                    app.advance(0.1);
                    if app.exit {
                        break;
                    }
                }
                let st = &app.world.run.sim.state;
                assert!(
                    st.position_ned_m.is_finite() && st.nu.iter().all(|x| x.is_finite()),
                    "{st:?}"
                );
            });
            tally.check(&outcome, "dynasim-fuzz-script")
        },
    );
    for thread in 0..threads() as usize {
        let _ = std::fs::remove_file(path(thread));
    }
}
