//! The trait every stage kind implements; the runner knows stages only through it.

use crate::{ParamError, StageContext, StageError};

/// One named input of a stage kind, filled in the manifest with other stages' names.
#[derive(Debug, Clone, Copy)]
pub struct InputSlot {
    pub name: &'static str,
    /// Whether the slot takes a list of stages (e.g. the datasets a combined dataset unites).
    pub many: bool,
    /// The stage kinds whose outputs this slot accepts.
    pub kinds: &'static [&'static str],
    pub about: &'static str,
}

/// A kind of stage (`shapes`, `simulate`, `train`, ...).
pub trait Stage: Sync {
    /// The kind, as written before the `/` of a stage name in the manifest.
    fn kind(&self) -> &'static str;
    /// One sentence for `--help` and `pipeline dag`.
    fn about(&self) -> &'static str;
    /// The inputs the kind takes.
    fn inputs(&self) -> &'static [InputSlot];
    /// Validates raw parameters (defaults not yet applied) and returns the complete, canonical
    /// parameter record: every field, defaults filled in. This record is what gets fingerprinted,
    /// so restating a default does not change it. Usually `normalize_params::<P>(raw)`.
    fn params(&self, raw: &serde_json::Map<String, serde_json::Value>)
        -> Result<serde_json::Value, ParamError>;
    /// How many threads the stage keeps busy with these (normalised) parameters; the scheduler
    /// never runs more threads at once than `-j` allows.
    fn threads(&self, _params: &serde_json::Value, available: usize) -> usize {
        available.min(1)
    }
    /// Whether the outputs depend on the compute device (`--device`), which then joins the
    /// fingerprint: model stages, whose floating-point results differ between devices.
    fn uses_device(&self) -> bool {
        false
    }
    /// Files or folders outside the store whose contents the stage reads (e.g. a folder of meshes),
    /// relative paths being relative to the manifest's folder. Their contents are fingerprinted.
    fn external_inputs(&self, _params: &serde_json::Value) -> Vec<std::path::PathBuf> {
        Vec::new()
    }
    /// Produces the outputs in `ctx.out_dir`. Must be deterministic given the parameters, seed and
    /// input contents.
    fn run(&self, ctx: &StageContext) -> Result<(), StageError>;
}
