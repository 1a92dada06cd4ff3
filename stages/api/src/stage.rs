//! The trait every stage kind implements; the runner knows stages only through it.

use std::path::PathBuf;

use crate::{normalize_params, ParamError, Params, StageContext, StageError};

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
    fn params(&self, raw: &serde_json::Map<String, serde_json::Value>) -> Result<serde_json::Value, ParamError>;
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

/// A stage kind written against its own parameter type. Every kind implements this; `Stage`, the
/// erased form the runner holds, follows from it, so the type a stage's parameters are
/// normalised and fingerprinted with is the type it runs with.
pub trait TypedStage: Sync {
    /// The kind, as written before the `/` of a stage name in the manifest.
    const KIND: &'static str;
    /// One sentence for `--help` and `pipeline dag`.
    const ABOUT: &'static str;
    /// The inputs the kind takes.
    const INPUTS: &'static [InputSlot];
    /// Whether the outputs depend on the compute device (`Stage::uses_device`).
    const USES_DEVICE: bool = false;
    /// The parameters: defaults, validation and documentation in one type.
    type Params: Params;
    /// Threads the stage keeps busy with these parameters (`Stage::threads`).
    fn threads_for(&self, _params: &Self::Params, available: usize) -> usize {
        available.min(1)
    }
    /// Files or folders outside the store it reads (`Stage::external_inputs`).
    fn external_inputs_for(&self, _params: &Self::Params) -> Vec<PathBuf> {
        Vec::new()
    }
    /// Produces the outputs in `ctx.out_dir` (`Stage::run`).
    fn produce(&self, ctx: &StageContext, params: &Self::Params) -> Result<(), StageError>;
}

impl<T: TypedStage> Stage for T {
    fn kind(&self) -> &'static str {
        T::KIND
    }
    fn about(&self) -> &'static str {
        T::ABOUT
    }
    fn inputs(&self) -> &'static [InputSlot] {
        T::INPUTS
    }
    fn params(&self, raw: &serde_json::Map<String, serde_json::Value>) -> Result<serde_json::Value, ParamError> {
        normalize_params::<T::Params>(raw)
    }
    fn threads(&self, params: &serde_json::Value, available: usize) -> usize {
        // The runner passes only what `params` returned, which always reads back.
        match serde_json::from_value::<T::Params>(params.clone()) {
            Ok(p) => self.threads_for(&p, available),
            Err(_) => available.min(1),
        }
    }
    fn uses_device(&self) -> bool {
        T::USES_DEVICE
    }
    fn external_inputs(&self, params: &serde_json::Value) -> Vec<PathBuf> {
        match serde_json::from_value::<T::Params>(params.clone()) {
            Ok(p) => self.external_inputs_for(&p),
            Err(_) => Vec::new(),
        }
    }
    fn run(&self, ctx: &StageContext) -> Result<(), StageError> {
        let params: T::Params = ctx.typed_params()?;
        self.produce(ctx, &params)
    }
}
