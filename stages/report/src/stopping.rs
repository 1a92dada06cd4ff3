//! Cells that say whether a model stops: its mean predicted speed and yaw rate late in the rollout
//! of the simulations that came to rest early (evaluate's `stopping.parquet`).

use std::path::Path;

use stage_api::ReportCell;

use crate::aggregate::{evaluation_file, means, STOPPING};
use crate::error::ReportError;
use crate::long_table::cell;

/// `stop_speed_cm_s` and `stop_omega_rad_s` of one row (empty cells for a model that does not
/// step, whose evaluation has no rows).
pub fn cells(table: &str, row: &str, dir: &Path) -> Result<Vec<ReportCell>, ReportError> {
    let (_, m) = means(&evaluation_file(dir, STOPPING)?, &["speed_cm_s", "omega_rad_s"])?;
    Ok(vec![cell(table, row, "stop_speed_cm_s", m[0]), cell(table, row, "stop_omega_rad_s", m[1])])
}

/// The sentence the notes of tables with these cells end with.
pub const NOTE: &str = "stop_speed_cm_s / stop_omega_rad_s (no paper value): the mean rollout's predicted \
    speed and |yaw rate| at step 40, over the test simulations at rest by frame 25 (a model that has \
    learnt to stop predicts 0).";
