//! The `train` stage kind: trains one model on a dataset artifact.

use stage_api::{InputSlot, StageContext, StageError, TypedStage};

use crate::params::TrainParams;
use crate::train::train;

pub struct TrainStage;

static INPUTS: [InputSlot; 2] = [
    InputSlot {
        name: "data",
        many: false,
        kinds: &["simulate", "combine"],
        about: "the dataset: its train split is trained on, its val split validated on",
    },
    InputSlot {
        name: "physics",
        many: true,
        kinds: &["baseline"],
        about: "with `physics_prior: true`, the one fitted physics baseline the hybrid corrects (none otherwise)",
    },
];

impl TypedStage for TrainStage {
    const USES_DEVICE: bool = true;
    const KIND: &'static str = "train";
    const ABOUT: &'static str = "Trains a PointNet + recurrent Gaussian dynamics model (or a baseline) on a dataset";
    const INPUTS: &'static [InputSlot] = &INPUTS;
    type Params = TrainParams;
    fn threads_for(&self, _params: &Self::Params, _available: usize) -> usize {
        // One thread each, so that two trainings run side by side: measured on the default
        // widths at 256 points, a step takes 81 ms on two threads and 93–96 ms on one while
        // another training runs beside it (1.7x the throughput; GRU 1.9x). The result is the
        // same at any thread count.
        1
    }
    fn produce(&self, ctx: &StageContext, p: &TrainParams) -> Result<(), StageError> {
        train(ctx, p, None).map(|_| ())
    }
}
