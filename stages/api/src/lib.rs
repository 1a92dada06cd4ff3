//! What every stage shares: the `Stage` trait and its context, parameter normalisation, seeded
//! random streams, Parquet tables with pinned writer properties, and the column layouts that pass
//! between stages.

pub mod context;
pub mod dynamics;
pub mod error;
pub mod geometry;
pub mod mass;
pub mod params;
pub mod report_table;
pub mod rng;
pub mod rollout_rules;
pub mod schema;
pub mod stage;
pub mod standing;
pub mod state;
pub mod student;
pub mod table;

pub use context::StageContext;
pub use dynamics::{Dynamics, DynamicsKind};
pub use error::StageError;
pub use mass::MassProperties;
pub use params::{normalize_params, ParamError, Params};
pub use report_table::{ReportCell, ReportTable};
pub use rollout_rules::{PoseIntegration, RestRule};
pub use stage::{InputSlot, Stage, TypedStage};
pub use state::State;
pub use table::{Column, ColumnData, Table, TableError};
