//! The `dynasim` application: the interactive window ([`window`], [`session`]) and the
//! command-line entry points over the simulation core (headless runs, offscreen pictures, file
//! checks, vehicle listing, path reports, figures, recovery sweeps). [`sweep`]: `dynasim sweep`,
//! a recovery study's matrix flown on every core into CSV, Parquet and plots, sharded and merged.

/// `println!` for the command line: when the reader has gone (`dynasim vehicles | head -1`),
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

/// Writes to standard output; a closed pipe ends the program quietly, any other failure to
/// write ends it with the reason on standard error.
pub fn write_stdout(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(141);
        }
        eprintln!("error: writing to standard output: {e}");
        std::process::exit(1);
    }
}

pub mod cli;
pub mod rerun_args;
pub mod session;
pub mod window;

// The operations every front end shares live in `dynasim-ops` (app/ops); the CLI, the window
// and the tests reach them under the names they had here.
pub use dynasim_ops::{
    check, figures, headless, manoeuvres, path_report, plot, recovery_view, render_cmd, sweep,
    DEFAULT_SCENARIO,
};
