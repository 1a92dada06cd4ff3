//! Checkpoints in the stage's checkpoint folder: the network's tensors and Adam's moments in one
//! safetensors file, the loss history in a Parquet file (exact values, so a resumed run's curve
//! equals an uninterrupted one), and the step and Adam's update count in a JSON file that is
//! renamed into place last, so a crash leaves the previous checkpoint intact. One that cannot be
//! read is set aside beside the folder, kept for inspection, and the training starts over.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use candle_core::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::history::{self, LossRow};
use crate::ModelError;

const STATE_JSON: &str = "checkpoint.json";

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Updates done.
    pub step: usize,
    pub adam_t: u64,
    #[serde(skip)]
    pub history: Vec<LossRow>,
    /// The training parameters: a checkpoint of other parameters is ignored.
    pub params: serde_json::Value,
    pub tensors_file: String,
    pub history_file: String,
}

fn io(path: &Path, e: impl std::fmt::Display) -> ModelError {
    ModelError::io(path, e)
}

pub fn save(dir: &Path, ck: &Checkpoint, tensors: &BTreeMap<String, Tensor>) -> Result<(), ModelError> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let file = format!("checkpoint-{}.safetensors", ck.step);
    let tmp = dir.join(format!("{file}.tmp"));
    crate::model_file::write_tensors(&tmp, tensors, None)?;
    std::fs::rename(&tmp, dir.join(&file)).map_err(|e| io(&tmp, e))?;
    let hist = format!("checkpoint-{}.history.parquet", ck.step);
    let tmp = dir.join(format!("{hist}.tmp"));
    history::write_parquet(&ck.history, &tmp).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, dir.join(&hist)).map_err(|e| io(&tmp, e))?;
    let ck = Checkpoint { tensors_file: file.clone(), history_file: hist.clone(), ..ck.clone() };
    let json_tmp = dir.join(format!("{STATE_JSON}.tmp"));
    std::fs::write(&json_tmp, serde_json::to_string(&ck).expect("checkpoint serialises")).map_err(|e| io(&json_tmp, e))?;
    std::fs::rename(&json_tmp, dir.join(STATE_JSON)).map_err(|e| io(&json_tmp, e))?;
    // Older tensor files are no longer referenced.
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if name.starts_with("checkpoint-") && name != file && name != hist {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    Ok(())
}

/// Where an unreadable checkpoint folder is kept: beside it, so the runner's clean-up of the
/// folder once the stage is published leaves it for inspection.
pub fn set_aside_path(dir: &Path) -> std::path::PathBuf {
    let mut name = dir.file_name().unwrap_or_default().to_os_string();
    name.push(".set-aside");
    dir.with_file_name(name)
}

/// Moves the checkpoint folder to its set-aside path (replacing an older one there) and leaves
/// an empty folder in its place; returns where it went.
pub fn set_aside(dir: &Path) -> Result<std::path::PathBuf, ModelError> {
    let aside = set_aside_path(dir);
    if aside.exists() {
        std::fs::remove_dir_all(&aside).map_err(|e| io(&aside, e))?;
    }
    std::fs::rename(dir, &aside).map_err(|e| io(dir, e))?;
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    Ok(aside)
}

/// A checkpoint's record and its tensors by name (weights and optimiser moments).
pub type Loaded = (Checkpoint, HashMap<String, Tensor>);

/// The checkpoint in `dir` if there is one written with `params`.
pub fn load(dir: &Path, params: &serde_json::Value) -> Result<Option<Loaded>, ModelError> {
    let path = dir.join(STATE_JSON);
    let Ok(text) = std::fs::read_to_string(&path) else { return Ok(None) };
    let mut ck: Checkpoint = serde_json::from_str(&text).map_err(|e| ModelError::Format { path: path.clone(), reason: e.to_string() })?;
    if &ck.params != params {
        return Ok(None);
    }
    let tensors_path = dir.join(&ck.tensors_file);
    let tensors = candle_core::safetensors::load(&tensors_path, &Device::Cpu).map_err(|e| io(&tensors_path, e))?;
    let hist = dir.join(&ck.history_file);
    ck.history = history::read_parquet(&hist).map_err(|e| io(&hist, e))?;
    Ok(Some((ck, tensors)))
}
