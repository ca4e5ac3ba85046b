//! Skips that show and are counted. A test that cannot run on this machine (no graphics
//! adapter, no virtual display) calls [`skip`] and returns. On CI (`CI=true`) a skip is a
//! failure. Elsewhere [`skip`] writes `SKIPPED: <test binary>::<test>: <reason>` straight to
//! the process's stderr, past the test harness's capture (`eprintln!` in a passing test is
//! hidden), so plain `cargo test` shows it, and appends the same line to the skip log: the
//! file `DYNASIM_SKIP_LOG` names, or `skipped-tests.log` in Cargo's temporary directory for
//! tests (`target/tmp/`, kept across runs). `.ci/run` points `DYNASIM_SKIP_LOG` at a fresh
//! file, reports how many tests skipped, and fails if any did.
//!
//! Shared by the root package's tests (`tests/common/mod.rs`) and dynasim-ui's
//! (`app/ui/tests/common/mod.rs`, through `#[path]`).
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::io::Write;
use std::path::{Path, PathBuf};

/// How every skip line starts.
pub const SKIP_PREFIX: &str = "SKIPPED: ";

/// Whether this is CI (`CI=true`), where nothing may be skipped for want of a tool.
pub fn on_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// Where skips are logged.
pub fn skip_log() -> PathBuf {
    std::env::var_os("DYNASIM_SKIP_LOG").map_or_else(
        || Path::new(env!("CARGO_TARGET_TMPDIR")).join("skipped-tests.log"),
        PathBuf::from,
    )
}

/// The running test's name, `binary::test` (libtest names each test's thread after it).
pub fn test_name() -> String {
    let binary = env!("CARGO_CRATE_NAME");
    match std::thread::current().name() {
        Some(t) if t != "main" => format!("{binary}::{t}"),
        _ => format!("{binary}::(unnamed test)"),
    }
}

/// The skip line for `test` and `reason` (whitespace runs, newlines included, made one space).
pub fn skip_line(test: &str, reason: &str) -> String {
    let reason = reason.split_whitespace().collect::<Vec<_>>().join(" ");
    format!("{SKIP_PREFIX}{test}: {reason}\n")
}

/// Records that the running test cannot run here because of `reason`; the caller then
/// returns. Panics on CI, and when the skip cannot be logged.
pub fn skip(reason: &str) {
    let line = skip_line(&test_name(), reason);
    assert!(!on_ci(), "CI=true and this test cannot run here: {line}");
    // One write of a whole line: whole lines in the log even with tests in parallel (the file
    // is opened for appending).
    let _ = std::io::stderr().write_all(line.as_bytes());
    let log = skip_log();
    if let Some(dir) = log.parent().filter(|d| !d.as_os_str().is_empty()) {
        let _ = std::fs::create_dir_all(dir);
    }
    let logged = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log)
        .and_then(|mut f| f.write_all(line.as_bytes()));
    if let Err(e) = logged {
        panic!(
            "{}: cannot log the skip ({e}): {}",
            log.display(),
            line.trim_end()
        );
    }
}
