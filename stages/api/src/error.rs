//! The error a stage returns when it cannot produce its outputs.

use std::path::PathBuf;

/// Why a stage failed. The runner prints the whole chain and publishes nothing.
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    #[error("input `{slot}` is missing or malformed: {reason}")]
    Input { slot: String, reason: String },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    #[error("invalid parameters: {0}")]
    Params(#[from] crate::params::ParamError),
    /// A numerical failure, e.g. a non-finite training loss; the message names the step.
    #[error("{0}")]
    Numerical(String),
    /// Anything else, with a sentence that says what went wrong and where.
    #[error("{0}")]
    Failed(String),
}

impl StageError {
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        StageError::Io { path: path.into(), source }
    }
    pub fn failed(msg: impl Into<String>) -> Self {
        StageError::Failed(msg.into())
    }
}
