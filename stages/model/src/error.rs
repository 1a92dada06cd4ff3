//! Errors of the model library (loading, running and saving a trained model).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error(transparent)]
    Candle(#[from] candle_core::Error),
    #[error("{path}: {reason}")]
    Io { path: PathBuf, reason: String },
    #[error("{path}: malformed model description: {reason}")]
    Format { path: PathBuf, reason: String },
    #[error("device `{0}` is not available: {1}")]
    Device(String, String),
    #[error("invalid input: {0}")]
    Input(String),
    #[error("this operation needs a {needed} model, but the model is {actual}")]
    WrongKind { needed: &'static str, actual: &'static str },
}

impl ModelError {
    pub fn io(path: impl Into<PathBuf>, e: impl std::fmt::Display) -> Self {
        ModelError::Io { path: path.into(), reason: e.to_string() }
    }
}

impl From<ModelError> for stage_api::StageError {
    fn from(e: ModelError) -> Self {
        stage_api::StageError::failed(e.to_string())
    }
}

pub type Result<T, E = ModelError> = std::result::Result<T, E>;
