//! What an evaluation asks of a dynamics model, as a trait: the trained networks and the physics
//! baseline answer it alike, and the metrics are tested with exact stand-ins.

use crate::state::State;

/// A point cloud as the model takes it.
pub type Cloud = Vec<[f32; 3]>;

/// Which family of model is being evaluated; it decides which evaluations apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DynamicsKind {
    /// Recurrent module (RNN, GRU, LSTM): every evaluation.
    Recurrent,
    /// Memory-less MLP module: rolled out like the recurrent models.
    Mlp,
    /// Regresses the rest pose directly: only the final-state evaluation.
    NoRnn,
}

impl DynamicsKind {
    /// Whether the model predicts step by step (and so has single, multi and per-step errors).
    pub fn steps(self) -> bool {
        !matches!(self, DynamicsKind::NoRnn)
    }
}

/// A teacher-forced pass: for every trajectory, the expected next state after each of its
/// transitions, and the log-likelihood of the whole trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct TeacherForced {
    /// Per trajectory, per step t in 0..T: true state t plus the predicted mean change (SI).
    pub means: Vec<Vec<State>>,
    /// Per trajectory: Σ over the T steps and 6 dims of log N(Δ_true; μ, σ²), in the model's
    /// units. For the trained networks these are the normalised units the original computed it
    /// in: its anomaly rule "real if the summed NLL of the 25 transitions is below −200" reads
    /// `log_likelihood > 200`.
    pub log_likelihood: Vec<f64>,
}

/// A model failure, with the model's own message.
#[derive(Debug, thiserror::Error)]
#[error("model: {0}")]
pub struct DynamicsError(pub String);

/// The calls the evaluation makes. Batches are slices of equal length (one cloud per trajectory).
pub trait Dynamics {
    fn kind(&self) -> DynamicsKind;
    /// The model's input cloud for an object's canonical cloud at a per-axis scale.
    fn prepare_cloud(&self, canonical: &[[f32; 3]], scale: [f64; 3]) -> Cloud;
    /// The most likely trajectory from each initial state: `steps + 1` states, the first being
    /// the initial state.
    fn rollout_mean(&self, clouds: &[Cloud], initial: &[State], steps: usize) -> Result<Vec<Vec<State>>, DynamicsError>;
    /// Sampled trajectories, `[trajectory][sample][frame]`, `steps + 1` frames each.
    fn rollout_sample(
        &self,
        clouds: &[Cloud],
        initial: &[State],
        steps: usize,
        samples: usize,
        seed: u64,
    ) -> Result<Vec<Vec<Vec<State>>>, DynamicsError>;
    /// The true state fed at every step.
    fn teacher_forced(&self, clouds: &[Cloud], trajectories: &[Vec<State>]) -> Result<TeacherForced, DynamicsError>;
    /// The rest pose `[x, z, total yaw]` predicted directly (no-RNN baseline only).
    fn predict_final(&self, clouds: &[Cloud], initial: &[State]) -> Result<Vec<[f64; 3]>, DynamicsError>;
}
