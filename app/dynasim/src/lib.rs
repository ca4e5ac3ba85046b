//! The `dynasim` application: command-line entry points over the simulation core (headless
//! runs, file checks, vehicle listing). The interactive window, renderer and rerun stream
//! build on the same calls.

pub mod cli;
pub mod figures;
pub mod headless;
pub mod path_report;
pub mod plot;
pub mod render_cmd;

/// The embedded default scenario, run by `dynasim run` without a file.
pub const DEFAULT_SCENARIO: &str = include_str!("../../../assets/scenarios/default.toml");
