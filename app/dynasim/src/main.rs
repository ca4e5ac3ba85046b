//! `dynasim` binary: parses the command line and reports errors on one line.

use clap::Parser;

fn main() -> std::process::ExitCode {
    // Before any thread starts (setting the environment later could race with a reader): no
    // `error:` line from a graphics probe where there is nothing to probe (a server).
    if let Some((key, value)) = dynasim_render::quiet_instance_env() {
        std::env::set_var(key, value);
    }
    ignore_file_size_signal();
    let cli = dynasim::cli::Cli::parse();
    match dynasim::cli::execute(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", dynasim_sim::error::one_line(&format!("{e:#}")));
            std::process::ExitCode::FAILURE
        }
    }
}

/// A write past the process's file-size limit (`ulimit -f`) raises SIGXFSZ, whose default
/// action kills the process with nothing said and the CSV or recording cut mid-record. Ignored
/// (as CPython ignores it), the write fails with EFBIG instead, and the run ends in an error
/// naming the file, its output whole up to its last complete record.
#[allow(unsafe_code)]
fn ignore_file_size_signal() {
    // SAFETY: called first in main, before any thread starts; SIG_IGN installs no handler
    // code, so nothing can run in signal context.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}
