//! The trained model of a `train` artifact behind the `Dynamics` trait.

use std::path::Path;

use stage_api::dynamics::{Cloud, Dynamics, DynamicsError, DynamicsKind, TeacherForced};
use stage_api::StageError;
use stage_model::TrainedModel;

use crate::model_loader::Overrides;
use crate::state::State;

/// Loads the model of a train artifact folder onto `device`.
pub fn load(dir: &Path, device: &str, overrides: &Overrides) -> Result<Box<dyn Dynamics>, StageError> {
    let mut model = TrainedModel::load(dir, device)
        .map_err(|e| StageError::Input { slot: "model".into(), reason: format!("{}: {e}", dir.display()) })?;
    if let Some(how) = overrides.integrate_pose {
        model.set_integrate_pose(how).map_err(|e| StageError::Input { slot: "model".into(), reason: format!("{}: {e}", dir.display()) })?;
    }
    if let Some(rule) = overrides.rest_rule {
        model.set_rest_rule(Some(rule));
    }
    Ok(Box::new(Trained(model)))
}

struct Trained(TrainedModel);

fn err(e: impl std::fmt::Display) -> DynamicsError {
    DynamicsError(e.to_string())
}

impl Dynamics for Trained {
    fn kind(&self) -> DynamicsKind {
        self.0.kind()
    }

    fn prepare_cloud(&self, canonical: &[[f32; 3]], scale: [f64; 3]) -> Cloud {
        self.0.prepare_cloud(canonical, scale)
    }

    fn rollout_mean(&self, clouds: &[Cloud], initial: &[State], steps: usize) -> Result<Vec<Vec<State>>, DynamicsError> {
        self.0.rollout_mean(clouds, initial, steps).map_err(err)
    }

    fn rollout_sample(
        &self,
        clouds: &[Cloud],
        initial: &[State],
        steps: usize,
        samples: usize,
        seed: u64,
    ) -> Result<Vec<Vec<Vec<State>>>, DynamicsError> {
        self.0.rollout_sample(clouds, initial, steps, samples, seed).map_err(err)
    }

    fn teacher_forced(&self, clouds: &[Cloud], trajectories: &[Vec<State>]) -> Result<TeacherForced, DynamicsError> {
        self.0.teacher_forced(clouds, trajectories).map_err(err)
    }

    fn predict_final(&self, clouds: &[Cloud], initial: &[State]) -> Result<Vec<[f64; 3]>, DynamicsError> {
        self.0.predict_final(clouds, initial).map_err(err)
    }
}
