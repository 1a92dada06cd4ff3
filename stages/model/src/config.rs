//! The architecture of a network, as stored in `model.json` and needed to rebuild it.

use serde::{Deserialize, Serialize};

use crate::params::{TrainParams, Variant};
use crate::prior::{PhysicsPrior, PRIOR_DIMS};
use stage_api::rollout_rules::{PoseIntegration, RestRule};

/// Inputs per step besides the shape feature: normalised [vx, vz, omega].
pub const VEL_DIMS: usize = 3;
/// State dimensions: [vx, vz, omega, x, z, yaw].
pub const STATE_DIMS: usize = 6;
/// Outputs of the no-RNN baseline: rest [x, z, yaw] relative to the initial state.
pub const FINAL_DIMS: usize = 3;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelConfig {
    pub variant: Variant,
    /// Stacked cells or FC layers.
    pub layers: usize,
    pub hidden: usize,
    /// Points per cloud at inference.
    pub points: usize,
    pub encoder: Vec<usize>,
    pub head: Vec<usize>,
    /// Batch-norm epsilon (TensorFlow/PointNet: 1e-3).
    pub bn_eps: f64,
    /// Initialise the output layer's bias Xavier-random (the original) instead of at zero.
    #[serde(default)]
    pub xavier_output_bias: bool,
    /// Recurrent models: steps run on the first input before the first prediction, their outputs
    /// discarded (`TrainParams::warmup`); 0 = the report's zero initial state.
    #[serde(default)]
    pub warmup: usize,
    /// Trajectories are learnt and predicted in their canonical heading frame (`heading.rs`).
    #[serde(default)]
    pub heading_frame: bool,
    /// Step models: where the rollout's pose comes from (`TrainParams::integrate_pose`).
    #[serde(default)]
    pub integrate_pose: PoseIntegration,
    /// Step models: the rule that brings a rollout to rest (`TrainParams::rest_rule`).
    #[serde(default)]
    pub rest_rule: Option<RestRule>,
    /// Hybrid models: the physics whose one-frame step the network corrects
    /// (`TrainParams::physics_prior`); none for a purely learned model.
    #[serde(default)]
    pub physics_prior: Option<PhysicsPrior>,
}

impl ModelConfig {
    pub fn from_params(p: &TrainParams) -> Self {
        ModelConfig {
            variant: p.model,
            layers: p.layers(),
            hidden: p.hidden,
            points: p.points,
            encoder: p.encoder.clone(),
            head: p.head.clone(),
            bn_eps: 1e-3,
            xavier_output_bias: p.xavier_output_bias,
            warmup: if p.model.is_recurrent() { p.warmup } else { 0 },
            heading_frame: p.heading_frame,
            integrate_pose: p.integrate_pose,
            rest_rule: p.rest_rule,
            physics_prior: None,
        }
    }
    /// Size of the shape feature.
    pub fn shape_dims(&self) -> usize {
        *self.head.last().expect("validated: head is not empty")
    }
    /// Per-step inputs besides the shape feature: the velocities, then a hybrid's physics change.
    pub fn motion_inputs(&self) -> usize {
        VEL_DIMS + if self.physics_prior.is_some() { PRIOR_DIMS } else { 0 }
    }
    /// Per-step input size: the motion inputs plus the shape feature.
    pub fn step_input(&self) -> usize {
        self.motion_inputs() + self.shape_dims()
    }
}
