//! `pipeline bench`: speed benchmarks that print a table.

use std::path::Path;

use crate::cli::BenchCommand;
use crate::store::Store;
use crate::CliError;

pub fn bench(_manifest: &Path, _store: &Store, cmd: BenchCommand) -> Result<(), CliError> {
    match cmd {
        BenchCommand::Simulate { .. } | BenchCommand::Train { .. } => {
            Err(CliError::Usage("this benchmark is not part of this build yet".into()))
        }
    }
}
