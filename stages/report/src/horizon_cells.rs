//! Cells of the tables built from per-horizon means (Tables 1 and 2).

use std::path::PathBuf;

use stage_api::ReportCell;

use crate::aggregate::{evaluation_file, means_by, PER_TRAJECTORY};
use crate::error::ReportError;
use crate::long_table::cell;

/// One measure at every horizon: our column is `<prefix>_<horizon>_<unit>`.
pub struct Metric {
    pub prefix: &'static str,
    pub unit: &'static str,
    /// Column of `per_trajectory.parquet`.
    pub source: &'static str,
}

pub const SINGLE: [Metric; 2] = [
    Metric { prefix: "single", unit: "pos_cm", source: "single_pos_cm" },
    Metric { prefix: "single", unit: "rot_deg", source: "single_rot_deg" },
];
pub const MULTI: [Metric; 2] = [
    Metric { prefix: "multi", unit: "pos_cm", source: "multi_pos_cm" },
    Metric { prefix: "multi", unit: "rot_deg", source: "multi_rot_deg" },
];
/// The original code's multi-step number: the mean over all states of the rollout.
pub const MULTI_AVG: [Metric; 2] = [
    Metric { prefix: "multi_avg", unit: "pos_cm", source: "multi_avg_pos_cm" },
    Metric { prefix: "multi_avg", unit: "rot_deg", source: "multi_avg_rot_deg" },
];
/// The original code's single-step position error: per coordinate rather than Euclidean.
pub const SINGLE_COORD: [Metric; 1] = [Metric { prefix: "single_coord", unit: "pos_cm", source: "single_coord_pos_cm" }];

/// A table's cells, and the count of test trajectories behind each row.
pub type CellsAndCounts = (Vec<ReportCell>, Vec<(String, usize)>);

/// Cells for each row (in order), each group of metrics at each horizon, and the number of test
/// trajectories behind each row.
pub fn cells(table: &str, inputs: &[(String, PathBuf)], groups: &[&[Metric]], horizons: &[i64]) -> Result<CellsAndCounts, ReportError> {
    let sources: Vec<&str> = groups.iter().flat_map(|g| g.iter().map(|m| m.source)).collect();
    let mut out = Vec::new();
    let mut counts = Vec::new();
    for (row, dir) in inputs {
        let by_horizon = means_by(&evaluation_file(dir, PER_TRAJECTORY)?, "horizon", &sources)?;
        counts.push((row.clone(), by_horizon.first().map(|k| k.count).unwrap_or(0)));
        for group in groups {
            for &h in horizons {
                let at = by_horizon.iter().find(|k| k.key == h);
                for m in group.iter() {
                    let i = sources.iter().position(|s| *s == m.source).expect("source listed");
                    let ours = at.and_then(|k| k.means[i]);
                    out.push(cell(table, row, &format!("{}_{h}_{}", m.prefix, m.unit), ours));
                }
            }
        }
    }
    Ok((out, counts))
}

/// "rnn 2000, gru 2000" for the notes.
pub fn count_list(counts: &[(String, usize)]) -> String {
    counts.iter().map(|(r, n)| format!("{r} {n}")).collect::<Vec<_>>().join(", ")
}
