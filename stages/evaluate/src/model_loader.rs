//! Loads the model of a `train` artifact (when the crate is built with it) or the physics
//! baseline of a `baseline` artifact.

use std::path::Path;

use stage_api::StageError;

use crate::dynamics::Dynamics;

/// `integrate_pose`: `Some(on)` overrides how a trained step model gets its pose (the physics
/// baseline integrates its own).
#[cfg(feature = "model")]
pub fn load(dir: &Path, device: &str, integrate_pose: Option<bool>) -> Result<Box<dyn Dynamics>, StageError> {
    if crate::physics::is_baseline(dir) {
        return crate::physics::load(dir);
    }
    crate::trained::load(dir, device, integrate_pose)
}

#[cfg(not(feature = "model"))]
pub fn load(dir: &Path, _device: &str, _integrate_pose: Option<bool>) -> Result<Box<dyn Dynamics>, StageError> {
    if crate::physics::is_baseline(dir) {
        return crate::physics::load(dir);
    }
    Err(StageError::failed(format!(
        "cannot load the model in {}: stage-evaluate was built without its `model` feature",
        dir.display()
    )))
}
