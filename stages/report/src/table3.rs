//! Table 3: final-state error of the no-RNN and MLP baselines and LSTM-3 on Combined, measured as
//! the paper did (step models at 25 steps), with the roll-out-to-rest error beside it.

use std::path::PathBuf;

use stage_api::ReportTable;

use crate::aggregate::{evaluation_file, means, means_by, FINAL_STATE, PER_TRAJECTORY};
use crate::error::ReportError;
use crate::long_table::cell;
use crate::paper::paper;

/// The step at which the paper measured its step models' final state: its LSTM-3 number here
/// (4.780 cm / 30.25°) is exactly its Table 2 Combined Multi-25.
pub const PAPER_HORIZON: i64 = 25;

pub fn build(inputs: &[(String, PathBuf)]) -> Result<(ReportTable, String), ReportError> {
    let mut cells = Vec::new();
    let mut counts = Vec::new();
    for (row, dir) in inputs {
        let (n, rest) = means(&evaluation_file(dir, FINAL_STATE)?, &["final_pos_cm", "final_rot_deg"])?;
        let by_horizon = means_by(&evaluation_file(dir, PER_TRAJECTORY)?, "horizon", &["multi_pos_cm", "multi_rot_deg"])?;
        // A step model's state at 25 steps; a model that predicts the rest pose directly (no
        // per-horizon rows) is measured on that prediction.
        let at_25 = match by_horizon.iter().find(|k| k.key == PAPER_HORIZON) {
            Some(k) => [k.means[0], k.means[1]],
            None => [rest[0], rest[1]],
        };
        counts.push(format!("{row} {n}"));
        cells.push(cell("table3", row, "final_pos_cm", at_25[0]));
        cells.push(cell("table3", row, "final_rot_deg", at_25[1]));
        cells.push(cell("table3", row, "rest_pos_cm", rest[0]));
        cells.push(cell("table3", row, "rest_rot_deg", rest[1]));
    }
    let note = format!(
        "final: as the paper measured it — a step model's mean rollout from frame 0 at {PAPER_HORIZON} \
         steps against the truth padded with its rest state (the paper's LSTM-3 value is its Table 2 \
         Combined Multi-25); the no-RNN baseline's directly predicted rest pose. rest (no paper value): \
         step models rolled out until every simulation has come to rest (as many steps as the longest \
         test trajectory, capped), against the simulator's rest state. A row X+ is X trained by \
         lstm3+'s recipe where it applies (README, \"Beyond the report\"), beside the paper's X. \
         Test trajectories: {}.",
        counts.join(", ")
    );
    Ok((ReportTable { name: "table3".into(), title: paper().table3.title.clone(), cells }, note))
}
