//! `model.json`: what is needed besides the weights to rebuild and use a trained network.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::config::ModelConfig;
use crate::normalise::Normaliser;
use crate::params::TrainParams;
use crate::ModelError;

pub const WEIGHTS: &str = "weights.safetensors";
pub const MODEL_JSON: &str = "model.json";
pub const LOSS_PARQUET: &str = "loss.parquet";
pub const FORMAT: u32 = 1;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    pub format: u32,
    pub config: ModelConfig,
    pub normaliser: Normaliser,
    /// Transitions per training window.
    pub window: usize,
    pub steps: usize,
    pub trainable_parameters: usize,
    pub train_simulations: usize,
    pub val_simulations: usize,
    /// Loss of the last step (mean over the batch of the summed NLL, or MSE for `no_rnn`).
    pub final_loss: f64,
    pub final_val_loss: Option<f64>,
    /// What the loss is: `gaussian_nll` or `mse` (no_rnn).
    pub loss: String,
    pub params: TrainParams,
}

impl ModelFile {
    pub fn read(dir: &Path) -> Result<ModelFile, ModelError> {
        let path = dir.join(MODEL_JSON);
        let text = std::fs::read_to_string(&path).map_err(|e| ModelError::io(&path, e))?;
        let m: ModelFile =
            serde_json::from_str(&text).map_err(|e| ModelError::Format { path: path.clone(), reason: e.to_string() })?;
        if m.format != FORMAT {
            return Err(ModelError::Format { path, reason: format!("format {} (this build reads {FORMAT})", m.format) });
        }
        Ok(m)
    }

    pub fn write(&self, dir: &Path) -> Result<(), ModelError> {
        let path = dir.join(MODEL_JSON);
        let text = serde_json::to_string_pretty(self).expect("model file serialises");
        std::fs::write(&path, text + "\n").map_err(|e| ModelError::io(&path, e))
    }
}
