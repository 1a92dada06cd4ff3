//! What the runner hands a running stage: its parameters, seed, inputs, output folder, threads,
//! progress bar and log.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::StageError;

/// Receives the stage's log lines (printed above the progress display, and kept in `stage.log`).
pub type LogSink = Arc<dyn Fn(&str) + Send + Sync>;

pub struct StageContext {
    /// Full stage name, e.g. `train/cylinders-lstm3`.
    pub name: String,
    /// Normalised parameters (what `Stage::params` returned).
    pub params: serde_json::Value,
    /// Seed of this stage, derived from the manifest seed and the stage name.
    pub seed: u64,
    /// The fingerprint the outputs are published under (code, parameters, inputs): stages that
    /// write self-describing files record it, so a copied file still names its origin.
    pub fingerprint: String,
    /// Input slot → artifact folders of the stages named there, in manifest order.
    pub inputs: BTreeMap<String, Vec<PathBuf>>,
    /// Empty folder to write outputs into; published atomically when `run` returns Ok.
    pub out_dir: PathBuf,
    /// Folder that survives a crash of this same stage (same fingerprint): for checkpoints.
    /// Deleted once the stage has been published.
    pub checkpoint_dir: PathBuf,
    /// Threads the stage may use (a rayon pool of this size is installed around `run`).
    pub threads: usize,
    /// The stage's own progress bar (hidden when output is not a terminal).
    pub progress: indicatif::ProgressBar,
    /// Compute device for model stages (`cpu`, or `cuda:N` in builds with the `cuda` feature).
    pub device: String,
    /// Folder of the manifest: relative paths in parameters are relative to it.
    pub manifest_dir: PathBuf,
    pub log_sink: LogSink,
}

impl StageContext {
    /// Parameters deserialised into the stage's typed struct.
    pub fn typed_params<P: serde::de::DeserializeOwned>(&self) -> Result<P, StageError> {
        serde_json::from_value(self.params.clone()).map_err(|e| StageError::failed(format!("parameters do not fit their type: {e}")))
    }

    /// The single artifact folder of an input slot.
    pub fn input(&self, slot: &str) -> Result<&Path, StageError> {
        match self.inputs.get(slot).map(Vec::as_slice) {
            Some([one]) => Ok(one),
            Some(many) => Err(StageError::Input { slot: slot.into(), reason: format!("expected one stage, got {}", many.len()) }),
            None => Err(StageError::Input { slot: slot.into(), reason: "not given".into() }),
        }
    }

    /// All artifact folders of an input slot (empty if the slot is not given).
    pub fn inputs_of(&self, slot: &str) -> &[PathBuf] {
        self.inputs.get(slot).map(Vec::as_slice).unwrap_or(&[])
    }

    /// A path inside the output folder.
    pub fn out(&self, rel: &str) -> PathBuf {
        self.out_dir.join(rel)
    }

    /// Logs one line (printed above the progress bars and kept with the stage's outputs).
    pub fn log(&self, line: impl AsRef<str>) {
        (self.log_sink)(line.as_ref());
    }

    /// A context for tests and benchmarks: logs to stderr, hidden progress bar.
    pub fn for_test(name: &str, params: serde_json::Value, out_dir: PathBuf) -> Self {
        StageContext {
            name: name.into(),
            params,
            seed: 7,
            fingerprint: "test".into(),
            inputs: BTreeMap::new(),
            checkpoint_dir: out_dir.join(".checkpoint"),
            out_dir,
            threads: 1,
            progress: indicatif::ProgressBar::hidden(),
            device: "cpu".into(),
            manifest_dir: PathBuf::from("."),
            log_sink: Arc::new(|l| eprintln!("{l}")),
        }
    }
}
