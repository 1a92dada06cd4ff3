//! Loads the model of a `train` artifact (when the crate is built with it) or the physics
//! baseline of a `baseline` artifact.

use std::path::Path;

use stage_api::dynamics::Dynamics;
use stage_api::{PoseIntegration, RestRule, StageError};

/// What evaluation may change in how a trained step model rolls out (`None` = as trained; the
/// physics baseline integrates its own pose and stops by its own friction).
#[derive(Debug, Clone, Copy, Default)]
pub struct Overrides {
    pub integrate_pose: Option<PoseIntegration>,
    pub rest_rule: Option<RestRule>,
}

#[cfg(feature = "model")]
pub fn load(dir: &Path, device: &str, overrides: &Overrides) -> Result<Box<dyn Dynamics>, StageError> {
    if crate::physics::is_baseline(dir) {
        return crate::physics::load(dir);
    }
    crate::trained::load(dir, device, overrides)
}

#[cfg(not(feature = "model"))]
pub fn load(dir: &Path, _device: &str, _overrides: &Overrides) -> Result<Box<dyn Dynamics>, StageError> {
    if crate::physics::is_baseline(dir) {
        return crate::physics::load(dir);
    }
    Err(StageError::failed(format!("cannot load the model in {}: stage-evaluate was built without its `model` feature", dir.display())))
}
