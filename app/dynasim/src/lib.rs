//! The `dynasim` application: the interactive window ([`window`], [`session`]) and the
//! command-line entry points over the simulation core (headless runs, offscreen pictures, file
//! checks, vehicle listing, path reports, figures, recovery sweeps).

pub mod cli;
pub mod figures;
pub mod headless;
pub mod manoeuvres;
pub mod path_report;
pub mod plot;
pub mod recovery_view;
pub mod render_cmd;
pub mod session;
pub mod sweep;
pub mod window;

/// The embedded default scenario, run by `dynasim run` without a file.
pub const DEFAULT_SCENARIO: &str = include_str!("../../../assets/scenarios/default.toml");
