//! Parameters of the `anomaly` stage.

use serde::{Deserialize, Serialize};
use stage_api::params::check_range;
use stage_api::{ParamError, Params};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AnomalyParams {
    /// Frames from frame 0 whose transitions are scored (a shorter trajectory is padded with its
    /// rest state). The original code scored 26 frames (25 transitions).
    pub window: usize,
    /// Real and fake trajectories scored per class and split (validation and test), the lowest
    /// sim_ids first; the report classified 4000 trajectories in all.
    pub max_per_class: usize,
    /// Trajectories per model call.
    pub batch: usize,
}

impl Default for AnomalyParams {
    fn default() -> Self {
        AnomalyParams { window: 26, max_per_class: 2000, batch: 64 }
    }
}

impl Params for AnomalyParams {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("window", self.window, 2, 1000)?;
        check_range("max_per_class", self.max_per_class, 1, 1_000_000)?;
        check_range("batch", self.batch, 1, 4096)
    }
}
