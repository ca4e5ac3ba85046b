//! `cargo run` and `cargo test` share one build: every crate that both compile gets the same
//! features in both, so after either command the other compiles only the workspace's own
//! crates. The test build's dev-dependencies (criterion, proptest, egui_kittest) would switch
//! on more features of some shared crates (serde's `alloc`, getrandom's `std`, ...), which
//! rebuilds those crates and everything above them (rerun, wgpu, egui) a second time; the root
//! package's feature pins in `Cargo.toml` prevent it. This test compares what cargo resolves
//! for the two builds and names any crate whose features differ, with the pin to add.
//!
//! It asks cargo about the workspace's default members only: what the README's two commands
//! build, and so all that a newcomer's registry holds after them (the Python module's crate,
//! not a default member, needs pyo3, which neither command downloads). `--offline` keeps the
//! test from fetching anything itself.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// Package (name and version) → the feature sets cargo resolves for it (one per unit kind:
/// a crate built for both the target and the host may appear twice).
fn features(edges: &str) -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["tree", "--offline", "--locked", "--prefix", "none"])
        .args(["-e", edges, "-f", "{p}|{f}"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let line = line.trim_end_matches(" (*)");
        let Some((package, features)) = line.split_once('|') else {
            continue;
        };
        // `name vX.Y.Z (path)` for workspace crates, `name vX.Y.Z (proc-macro)`: keep name and version.
        let package: String = package.split(' ').take(2).collect::<Vec<_>>().join(" ");
        map.entry(package).or_default().insert(features.to_string());
    }
    map
}

/// The crates that the two builds both compile with features that differ.
fn differing(
    run: &BTreeMap<String, BTreeSet<String>>,
    test: &BTreeMap<String, BTreeSet<String>>,
    exact: bool,
) -> Vec<String> {
    run.iter()
        .filter_map(|(package, in_run)| {
            let in_test = test.get(package)?;
            let same = match exact {
                true => in_run == in_test,
                // A crate the test build also compiles for a second unit kind (say for the
                // host, for a proc macro of a dev-dependency) keeps the run build's unit.
                false => in_run.is_subset(in_test),
            };
            (!same).then(|| format!("{package}: run {in_run:?}, test {in_test:?}"))
        })
        .collect()
}

#[test]
fn run_and_test_builds_give_shared_crates_the_same_features() {
    // Crates built for the target (no build scripts, no proc macros): one unit each, which
    // must have the same features in both builds.
    let run = features("normal,no-proc-macro");
    let test = features("normal,dev,no-proc-macro");
    assert!(run.len() > 100, "cargo tree listed {} crates", run.len());
    let mut differ = differing(&run, &test, true);
    // Everything, build scripts and proc macros (host units) included: no unit of the run
    // build may change in the test build.
    differ.extend(differing(
        &features("normal,build"),
        &features("normal,build,dev"),
        false,
    ));
    assert!(
        differ.is_empty(),
        "these crates would be built twice (once for `cargo run`, again for `cargo test`); \
         pin the test build's features on the root package's dependencies:\n{}",
        differ.join("\n")
    );
}
