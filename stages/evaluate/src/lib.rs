//! Evaluation of trained models on objects never seen in training: single- and multi-step errors,
//! final rest state, error growth over a long rollout, rollouts for figures, and the likelihood
//! classification of real and perturbed trajectories.

pub mod anomaly;
pub mod dataset;
pub mod evaluation;
pub mod first_step;
pub mod metrics;
mod model_loader;
pub mod outputs;
pub mod params;
mod physics;
pub mod stage;
pub mod state;
#[cfg(feature = "model")]
mod trained;

#[cfg(test)]
mod double;
#[cfg(test)]
mod testdata;
#[cfg(all(test, feature = "model"))]
mod trained_tests;

pub use anomaly::params::AnomalyParams;
pub use anomaly::stage::AnomalyStage;
pub use params::EvaluateParams;
pub use stage::EvaluateStage;
