//! The `train` stage kind: trains one model on a dataset artifact.

use stage_api::{normalize_params, InputSlot, ParamError, Stage, StageContext, StageError};

use crate::params::TrainParams;
use crate::train::train;

pub struct TrainStage;

static INPUTS: [InputSlot; 1] = [InputSlot {
    name: "data",
    many: false,
    kinds: &["simulate", "combine"],
    about: "the dataset: its train split is trained on, its val split validated on",
}];

impl Stage for TrainStage {
    fn uses_device(&self) -> bool {
        true
    }
    fn kind(&self) -> &'static str {
        "train"
    }
    fn about(&self) -> &'static str {
        "Trains a PointNet + recurrent Gaussian dynamics model (or a baseline) on a dataset"
    }
    fn inputs(&self) -> &'static [InputSlot] {
        &INPUTS
    }
    fn params(&self, raw: &serde_json::Map<String, serde_json::Value>) -> Result<serde_json::Value, ParamError> {
        normalize_params::<TrainParams>(raw)
    }
    fn threads(&self, _params: &serde_json::Value, _available: usize) -> usize {
        // One thread each, so that two trainings run side by side: measured on the default
        // widths at 256 points, a step takes 81 ms on two threads and 93–96 ms on one while
        // another training runs beside it (1.7x the throughput; GRU 1.9x). The result is the
        // same at any thread count.
        1
    }
    fn run(&self, ctx: &StageContext) -> Result<(), StageError> {
        let p: TrainParams = ctx.typed_params()?;
        train(ctx, &p, None).map(|_| ())
    }
}
