//! The operations every front end of dynasim shares: the CLI (`dynasim`), the window and the
//! Python module call these, as rerun's CLI, SDK and Python bindings share one SDK. [`headless`]
//! runs a scenario to its end (CSV log, events, the summary), [`render_cmd`] draws pictures
//! offscreen (sizes, cameras, times), [`sweep`] flies a recovery study's matrix and writes its
//! tables and plots (shards and their merge), [`figures`] the sources' figures, [`manoeuvres`]
//! the ITTC manoeuvres of a vehicle, [`linearize`] its linear model and loop margins, [`compare`] a measured run against the model, [`path_report`] judges a mission's path, [`plot`] and
//! [`recovery_view`] draw charts and recovery pictures, [`streaming`] sends a run to rerun. Their
//! options are types that cannot hold a bad value ([`render_cmd::Size`], [`sweep::Shard`],
//! [`streaming::StreamOptions`]): the command line parses into them, Python builds them.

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

pub mod batch;
pub mod check;
pub mod compare;
pub mod figures;
pub mod headless;
pub mod identify;
pub mod linearize;
pub mod manoeuvres;
pub mod path_report;
pub mod plot;
pub mod recovery_view;
pub mod render_cmd;
pub mod streaming;
pub mod sweep;

/// The embedded default scenario, run by `dynasim run` without a file.
pub const DEFAULT_SCENARIO: &str = include_str!("../../../assets/scenarios/default.toml");
