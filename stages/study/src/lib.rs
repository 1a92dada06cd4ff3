//! The `study` stage: a question beyond the report asked of several evaluations at once (one row
//! each, replicates merged into mean ± sd), written as a table and a forest plot under its own name.

pub mod forest;
pub mod params;
pub mod stage;
pub mod table;

pub use params::{Measure, StudyParams};
pub use stage::StudyStage;
