//! `dynasim` binary: parses the command line and reports errors on one line.

use clap::Parser;

fn main() -> std::process::ExitCode {
    // Before any thread starts (setting the environment later could race with a reader): no
    // `error:` line from a graphics probe where there is nothing to probe (a server).
    if let Some((key, value)) = dynasim_render::quiet_instance_env() {
        std::env::set_var(key, value);
    }
    let cli = dynasim::cli::Cli::parse();
    match dynasim::cli::execute(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
