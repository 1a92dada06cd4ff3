//! `model.json`: what is needed besides the weights to rebuild and use a trained network.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use candle_core::Tensor;

use serde::{Deserialize, Serialize};

use crate::config::ModelConfig;
use crate::normalise::Normaliser;
use crate::params::TrainParams;
use crate::ModelError;

pub const WEIGHTS: &str = "weights.safetensors";
pub const MODEL_JSON: &str = "model.json";
pub const LOSS_PARQUET: &str = "loss.parquet";
pub const FORMAT: u32 = 1;
/// The one `__metadata__` key of `weights.safetensors` (one key, because safetensors writes its
/// metadata map in hash order): the format, architecture and normaliser as JSON, so the weights
/// file alone says how to rebuild and feed the network.
pub const WEIGHTS_METADATA: &str = "pipeline.model";

/// What `weights.safetensors` carries besides the tensors.
#[derive(Serialize)]
struct WeightsMetadata<'a> {
    format: u32,
    /// The train stage and the fingerprint it was published under.
    stage: &'a str,
    fingerprint: &'a str,
    config: &'a ModelConfig,
    normaliser: &'a Normaliser,
}

/// Writes tensors as safetensors, sorted by name, with `metadata` as its one metadata entry, in
/// one write (readable like every other artifact file; safetensors' own writer leaves its
/// temporary file's 0600 mode).
pub fn write_tensors(path: &Path, tensors: &BTreeMap<String, Tensor>, metadata: Option<(&str, String)>) -> Result<(), ModelError> {
    let info = metadata.map(|(k, v)| HashMap::from([(k.to_string(), v)]));
    let bytes = safetensors::serialize(tensors.iter().map(|(k, v)| (k.as_str(), v)), info).map_err(|e| ModelError::io(path, e))?;
    std::fs::write(path, bytes).map_err(|e| ModelError::io(path, e))
}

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
    /// The train stage that wrote it, and its artifact's fingerprint.
    #[serde(default)]
    pub stage: String,
    #[serde(default)]
    pub fingerprint: String,
}

impl ModelFile {
    pub fn read(dir: &Path) -> Result<ModelFile, ModelError> {
        let path = dir.join(MODEL_JSON);
        let text = std::fs::read_to_string(&path).map_err(|e| ModelError::io(&path, e))?;
        let m: ModelFile = serde_json::from_str(&text).map_err(|e| ModelError::Format { path: path.clone(), reason: e.to_string() })?;
        if m.format != FORMAT {
            return Err(ModelError::Format { path, reason: format!("format {} (this build reads {FORMAT})", m.format) });
        }
        Ok(m)
    }

    /// Writes `weights.safetensors`, the model's description in its metadata.
    pub fn write_weights(&self, dir: &Path, tensors: &BTreeMap<String, Tensor>) -> Result<(), ModelError> {
        let meta = WeightsMetadata {
            format: self.format,
            stage: &self.stage,
            fingerprint: &self.fingerprint,
            config: &self.config,
            normaliser: &self.normaliser,
        };
        let json = serde_json::to_string(&meta).expect("the model's description serialises");
        write_tensors(&dir.join(WEIGHTS), tensors, Some((WEIGHTS_METADATA, json)))
    }

    pub fn write(&self, dir: &Path) -> Result<(), ModelError> {
        let path = dir.join(MODEL_JSON);
        let text = serde_json::to_string_pretty(self).expect("model file serialises");
        std::fs::write(&path, text + "\n").map_err(|e| ModelError::io(&path, e))
    }
}
