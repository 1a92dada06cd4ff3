//! PointNet + recurrent Gaussian dynamics model of sliding rigid objects and its baselines,
//! trained with candle: the `train` stage, and the trained-model API used by evaluation.
//!
//! A `train` artifact holds `weights.safetensors` (every tensor by name, batch-norm running
//! statistics included), `model.json` (architecture, normalisation constants, training summary),
//! `loss.parquet` (step, loss, val_loss, lr) and `loss.svg` / `loss.png`.
//!
//! Losses are in normalised units (states divided by the max-based constants of `Normaliser`):
//! the Gaussian NLL of the state changes, summed over the window's steps and the 6 dimensions and
//! averaged over windows; for `no_rnn`, the squared error of the normalised rest-pose change
//! [Δx, Δz, Δyaw], summed over the 3 dimensions and averaged over simulations.
//!
//! Processes that train should call `tune_process()` first thing in `main`.

pub mod bench;
pub mod cells;
pub mod checkpoint;
pub mod config;
pub mod data;
pub mod device;
pub mod encoder;
pub mod error;
pub mod floor;
pub mod gaussian;
#[cfg(test)]
mod gradcheck;
pub mod heading;
pub mod history;
pub mod init;
pub mod layers;
pub mod losses;
pub mod mlp;
pub mod model_file;
pub mod network;
pub mod normalise;
pub mod objective;
pub mod ops;
pub mod optim;
pub mod param_store;
pub mod params;
#[cfg(test)]
mod plain_graph;
pub mod plot;
pub mod prior;
pub mod process;
pub mod schedule;
pub mod stage;
pub mod train;
pub mod trained;

pub use bench::bench_train;
pub use error::ModelError;
pub use params::{TrainParams, Variant};
pub use process::tune_process;
pub use stage::TrainStage;
pub use stage_api::rollout_rules::{PoseIntegration, RestRule};
pub use trained::{DynamicsKind, State, TeacherForced, TrainedModel};
