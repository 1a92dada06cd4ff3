//! The physics baseline: an object's footprint and inertia read off its point cloud, planar
//! Coulomb friction at the footprint's points integrated from the initial state, and the few
//! coefficients of that model fitted on a dataset's training split.

pub mod body;
pub mod data;
pub mod fit;
pub mod model;
pub mod params;
pub mod physics;
pub mod stage;

pub use body::Body;
pub use model::Physics;
pub use physics::{Coefficients, State};
pub use stage::BaselineStage;
