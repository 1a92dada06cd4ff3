//! `pipeline`: the command-line entry point. Parses arguments, runs one command, prints the whole
//! error chain and exits with the code its kind of error gives.

mod cli;
mod cli_error;
mod commands;
mod console;
mod error_chain;
mod fingerprint;
mod headline;
mod manifest;
#[cfg(any(test, feature = "probe"))]
mod probe;
mod progress;
mod provenance;
mod publish_reports;
mod registry;
mod regular_file;
mod resolve;
mod scheduler;
mod slurm;
mod stats;
mod store;

use std::process::ExitCode;

use clap::Parser;

pub use cli_error::CliError;

fn main() -> ExitCode {
    // Output piped into `head` and the like: end quietly when the reader goes away, as other
    // command-line tools do, instead of panicking on the failed write.
    #[cfg(unix)]
    // SAFETY: restores the default disposition of one signal before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Allocator and thread-pool settings for the model stages; first, before any thread exists.
    registry::tools::tune_process();
    let cli = cli::Cli::parse();
    match commands::dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", error_chain::chain(&e));
            ExitCode::from(e.exit_code())
        }
    }
}
