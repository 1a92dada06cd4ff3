//! Training data: the dataset artifact's tables as simulations with frames and clouds, the
//! window cutting and padding, and the seeded sampling of training batches.

pub mod batch;
pub mod cloud;
pub mod dataset;
pub mod sampler;
pub mod windows;
