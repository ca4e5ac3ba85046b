//! The `dynasim` application: the interactive window ([`window`], [`session`]) and the
//! command-line entry points over the simulation core (headless runs, offscreen pictures, file
//! checks, vehicle listing, path reports, figures, recovery sweeps). [`sweep`]: `dynasim sweep`,
//! a recovery study's matrix flown on every core into CSV, Parquet and plots, sharded and merged.

/// `println!` for the command line (as `dynasim-ops` has it, over its [`write_stdout`]): when the reader has gone (`dynasim vehicles | head -1`),
/// the program ends quietly (status 141, as a SIGPIPE would end it) instead of panicking.
macro_rules! println {
    () => {
        $crate::write_stdout(format_args!("\n"))
    };
    ($($t:tt)*) => {
        $crate::write_stdout(format_args!("{}\n", format_args!($($t)*)))
    };
}

/// `print!` likewise.
macro_rules! print {
    ($($t:tt)*) => {
        $crate::write_stdout(format_args!($($t)*))
    };
}

pub use dynasim_ops::write_stdout;

pub mod cli;
mod painter;
pub mod rerun_args;
pub mod session;
pub mod window;

// The operations every front end shares live in `dynasim-ops` (app/ops); the CLI, the window
// and the tests reach them under the names they had here.
pub use dynasim_ops::{
    check, compare, figures, headless, identify, linearize, manoeuvres, path_report, plot,
    recovery_view, render_cmd, sweep, DEFAULT_SCENARIO,
};
