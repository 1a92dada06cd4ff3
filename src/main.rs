//! `pipeline`: the command-line entry point. Parses arguments, runs one command, prints the whole
//! error chain and maps it to an exit code in one place.

mod cli;
mod commands;
mod console;
mod error_chain;
mod fingerprint;
mod manifest;
mod probe;
mod progress;
mod provenance;
mod publish_reports;
mod registry;
mod resolve;
mod scheduler;
mod slurm;
mod stats;
mod store;

use std::process::ExitCode;

use clap::Parser;

/// What can go wrong, by exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad usage or a bad manifest: exit 2, nothing run.
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Manifest(#[from] manifest::ManifestError),
    /// A stage or a check failed: exit 1.
    #[error("{0}")]
    Failed(String),
    /// The store could not be locked (or another run holds it and waiting was refused): exit 1.
    #[error(transparent)]
    Lock(#[from] store::lock::LockError),
    /// A Slurm command failed: exit 1.
    #[error(transparent)]
    Slurm(#[from] slurm::commands::SlurmError),
}

fn main() -> ExitCode {
    // Output piped into `head` and the like: end quietly when the reader goes away, as other
    // command-line tools do, instead of panicking on the failed write.
    #[cfg(unix)]
    // SAFETY: restores the default disposition of one signal before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Allocator and thread-pool settings for the model stages; first, before any thread exists.
    stage_model::tune_process();
    let cli = cli::Cli::parse();
    match commands::dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", error_chain::chain(&e));
            match e {
                CliError::Failed(_) | CliError::Lock(_) | CliError::Slurm(_) => ExitCode::from(1),
                CliError::Usage(_) | CliError::Manifest(_) => ExitCode::from(2),
            }
        }
    }
}
