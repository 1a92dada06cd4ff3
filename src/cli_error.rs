//! What a command can fail with, each kind with its exit code: 2 for bad usage or a bad manifest
//! (nothing run), 1 for a failure while doing the work.

use std::path::PathBuf;

use crate::commands::AxisError;
use crate::manifest::expectations::CellRefError;
use crate::manifest::plan::TargetError;
use crate::manifest::ManifestError;
use crate::provenance::RecordError;
use crate::registry::tools::ToolError;
use crate::slurm::commands::SlurmError;
use crate::store::lock::LockError;

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad usage: exit 2, nothing run.
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    /// Targets that name no stage: exit 2.
    #[error(transparent)]
    Target(#[from] TargetError),
    /// A `--sweep` that is not `KEY=V1,V2,…`: exit 2.
    #[error(transparent)]
    Axis(#[from] AxisError),
    /// A `--cell` that is not `STAGE ROW COLUMN`: exit 2.
    #[error("--cell")]
    Cell(#[from] CellRefError),
    /// A stage or a check failed: exit 1.
    #[error("{0}")]
    Failed(String),
    /// The store could not be locked (or another run holds it and waiting was refused): exit 1.
    #[error(transparent)]
    Lock(#[from] LockError),
    /// A Slurm command failed: exit 1.
    #[error(transparent)]
    Slurm(#[from] SlurmError),
    /// A stage's job could not be submitted (the jobs submitted before it are cancelled): exit 1.
    #[error("submitting `{stage}`")]
    Submit {
        stage: String,
        #[source]
        source: SlurmError,
    },
    /// The provenance record to check against cannot be read: exit 1.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// A file or folder the command needs cannot be read, written or removed; `what` says which
    /// and what for: exit 1.
    #[error("{what}")]
    Io {
        what: String,
        #[source]
        source: std::io::Error,
    },
    /// The trained model in an artifact folder cannot be loaded: exit 1.
    #[error("{}", dir.display())]
    ModelUnreadable {
        dir: PathBuf,
        #[source]
        source: ToolError,
    },
    /// The dataset in an artifact folder cannot be read: exit 1.
    #[error("{}", dir.display())]
    DatasetUnreadable {
        dir: PathBuf,
        #[source]
        source: ToolError,
    },
    /// A loaded model failed to roll out or score: exit 1.
    #[error(transparent)]
    Model(ToolError),
    /// A benchmark failed while it ran: exit 1.
    #[error(transparent)]
    Bench(ToolError),
}

impl CliError {
    /// `.map_err(CliError::io("cannot write x"))`: an I/O failure with what it was doing.
    pub fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> CliError {
        let what = what.into();
        move |source| CliError::Io { what, source }
    }

    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) | CliError::Manifest(_) | CliError::Target(_) | CliError::Axis(_) | CliError::Cell(_) => 2,
            CliError::Failed(_)
            | CliError::Lock(_)
            | CliError::Slurm(_)
            | CliError::Submit { .. }
            | CliError::Record(_)
            | CliError::Io { .. }
            | CliError::ModelUnreadable { .. }
            | CliError::DatasetUnreadable { .. }
            | CliError::Model(_)
            | CliError::Bench(_) => 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error_chain::chain;

    #[test]
    fn usage_mistakes_exit_2_and_failures_exit_1_with_their_causes() {
        let cell = crate::manifest::expectations::parse_cell("a b").unwrap_err();
        let e = CliError::from(cell);
        assert_eq!((e.exit_code(), chain(&e)), (2, "--cell: cell `a b` must be written `STAGE ROW COLUMN`".to_string()));
        let e = CliError::from(AxisError::Syntax { spec: "a".into() });
        assert_eq!(e.exit_code(), 2);
        let e = CliError::io("cannot write reports/")(std::io::Error::other("disk full"));
        assert_eq!((e.exit_code(), chain(&e)), (1, "cannot write reports/: disk full".to_string()));
        let e = CliError::Submit { stage: "train/a".into(), source: SlurmError::NotInstalled { program: "sbatch".into() } };
        assert_eq!(e.exit_code(), 1);
        assert!(chain(&e).starts_with("submitting `train/a`: `sbatch` is not on PATH"), "{}", chain(&e));
    }
}
