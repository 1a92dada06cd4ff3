//! The report's tables and figures regenerated from evaluation artifacts: per-trajectory errors
//! aggregated with polars, figures drawn with plotters, and each number printed beside the
//! paper's.

pub mod ablation;
pub mod aggregate;
pub mod budget;
pub mod draw;
pub mod error;
pub mod figure3;
pub mod figure4;
pub mod figure5;
pub mod first_step;
pub mod horizon_cells;
pub mod long_table;
pub mod outline;
pub mod paper;
pub mod params;
pub mod rollouts;
pub mod stage;
pub mod stopping;
pub mod table1;
pub mod table2;
pub mod table3;
pub mod table4;

pub use params::{ReportParams, Target};

/// Why rotation errors can pass 360°, for the notes of the tables that show them.
pub const ROTATION_NOTE: &str = "Rotation errors are of the unwrapped yaw (total turns counted), so a model \
    whose count of turns is off by one is off by 360° and more.";
pub use stage::ReportStage;
