//! Table 3: final (rest) state error of the no-RNN and MLP baselines and LSTM-3 on Combined.

use std::path::PathBuf;

use stage_api::ReportTable;

use crate::aggregate::{evaluation_file, means, FINAL_STATE};
use crate::error::ReportError;
use crate::long_table::cell;
use crate::paper::paper;

pub fn build(inputs: &[(String, PathBuf)]) -> Result<(ReportTable, String), ReportError> {
    let mut cells = Vec::new();
    let mut counts = Vec::new();
    for (row, dir) in inputs {
        let (n, m) = means(&evaluation_file(dir, FINAL_STATE)?, &["final_pos_cm", "final_rot_deg"])?;
        counts.push(format!("{row} {n}"));
        cells.push(cell("table3", row, "final_pos_cm", m[0]));
        cells.push(cell("table3", row, "final_rot_deg", m[1]));
    }
    let note = format!(
        "Error of the predicted final state against the simulator's rest state on the test objects. \
         Step models roll out their mean trajectory from frame 0 until every simulation has come to \
         rest (as many steps as the longest test trajectory, capped); the no-RNN baseline predicts \
         the rest pose directly. Test trajectories: {}.",
        counts.join(", ")
    );
    Ok((ReportTable { name: "table3".into(), title: paper().table3.title.clone(), cells }, note))
}
