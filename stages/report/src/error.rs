//! Why a report could not be produced, naming the file at fault.

use std::path::PathBuf;

use stage_api::{StageError, TableError};

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Table(#[from] TableError),
    #[error("{path}: {reason}")]
    Polars { path: PathBuf, reason: String },
    #[error("{path}: {reason}")]
    Json { path: PathBuf, reason: String },
    #[error("{path}: drawing failed: {reason}")]
    Draw { path: PathBuf, reason: String },
    /// An input that does not hold what the requested table or figure needs.
    #[error("{0}")]
    Input(String),
}

impl ReportError {
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ReportError::Io { path: path.into(), source }
    }
}

impl From<ReportError> for StageError {
    fn from(e: ReportError) -> Self {
        match e {
            ReportError::Io { path, source } => StageError::Io { path, source },
            ReportError::Table(t) => StageError::Table(t),
            ReportError::Input(reason) => StageError::Input { slot: "evaluations".into(), reason },
            other => StageError::Failed(other.to_string()),
        }
    }
}
