//! Table 2: LSTM-3 on Mugs, Trashcans and Combined, multi-step errors at 15 and 25 steps.

use std::path::PathBuf;

use stage_api::ReportTable;

use crate::error::ReportError;
use crate::horizon_cells::{cells, count_list, MULTI, MULTI_AVG};
use crate::paper::paper;
use crate::stopping;
use crate::ROTATION_NOTE;

pub fn build(inputs: &[(String, PathBuf)]) -> Result<(ReportTable, String), ReportError> {
    let (mut cells, counts) = cells("table2", inputs, &[&MULTI[..], &MULTI_AVG[..]], &[15, 25])?;
    for (row, dir) in inputs {
        cells.extend(stopping::cells("table2", row, dir)?);
    }
    let note = format!(
        "LSTM-3 on each dataset's test objects. multi: error of the state at the horizon of the mean \
         rollout from frame 0 (truth padded with the rest state); multi_avg: the original code's mean \
         over all rollout states including t = 0 (no paper value). Test trajectories: {}. {} {}",
        count_list(&counts),
        stopping::NOTE,
        ROTATION_NOTE
    );
    Ok((ReportTable { name: "table2".into(), title: paper().table2.title.clone(), cells }, note))
}
