//! Rigid objects pushed once on a horizontal plane and left to slide and spin to rest, simulated
//! with rapier3d and recorded to Parquet: the `simulate` stage (one dataset from a shapes
//! artifact) and the `combine` stage (datasets concatenated).

pub mod bench;
pub mod combine;
pub mod dataset;
pub mod error;
pub mod footprint;
pub mod friction;
pub mod geometry;
pub mod impulse;
pub mod meshes;
pub mod object;
pub mod params;
pub mod perturb;
pub mod plot;
pub mod record;
pub mod rest;
pub mod run;
pub mod scene;
pub mod shapes;
pub mod stage;
pub mod summary;
pub mod tables;

pub use bench::{bench, bench_objects, BenchReport, BenchRun};
pub use error::SimError;
pub use params::{CombineParams, FrictionModelParam, SimulateParams};
pub use shapes::{ShapeRecord, ShapeSet};
pub use stage::{CombineStage, SimulateStage};
