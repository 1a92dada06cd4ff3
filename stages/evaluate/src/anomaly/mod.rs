//! Telling real from perturbed trajectories by the likelihood a model assigns them.

pub mod classify;
pub mod params;
pub mod roc;
pub mod stage;
