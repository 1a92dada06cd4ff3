//! Why a simulation dataset could not be produced.

use stage_api::{ParamError, StageError, TableError};

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The shapes input is malformed (names the table and object).
    #[error("shapes input: {0}")]
    Shapes(String),
    /// The object cannot be simulated upright on the plane.
    #[error("object `{object}` cannot stand upright: {reason}")]
    CannotStand { object: String, reason: String },
    /// Several objects cannot (listed with their reasons).
    #[error("objects cannot stand upright: {0}")]
    CannotStandMany(String),
    /// The horizontal ray toward the centre of mass never met the surface.
    #[error("object `{object}`: no surface point found at the height of its centre of mass after {tries} rays")]
    NoImpulsePoint { object: String, tries: u32 },
    /// Every attempt of one simulation was discarded.
    #[error("simulation {index} (object `{object}`): discarded {attempts} times in a row (fell over {fell}, never at rest {stuck}); raise `max_redraws` or check the object")]
    TooManyRedraws { index: u64, object: String, attempts: u32, fell: u32, stuck: u32 },
    #[error("{path}: {reason}")]
    Io { path: std::path::PathBuf, reason: String },
    #[error("plot: {0}")]
    Plot(String),
    #[error("datasets input: {0}")]
    Datasets(String),
}

impl SimError {
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        SimError::Io { path: path.into(), reason: e.to_string() }
    }
}

impl From<SimError> for StageError {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Table(t) => StageError::Table(t),
            SimError::Params(p) => StageError::Params(p),
            SimError::Shapes(reason) => StageError::Input { slot: "shapes".into(), reason },
            SimError::Datasets(reason) => StageError::Input { slot: "datasets".into(), reason },
            SimError::Io { path, reason } => StageError::io(path, std::io::Error::other(reason)),
            other => StageError::Failed(other.to_string()),
        }
    }
}
