//! Table 1: the four recurrent modules on Cylinders, single- and multi-step errors at 15 and 25
//! steps.

use std::path::PathBuf;

use stage_api::ReportTable;

use crate::error::ReportError;
use crate::horizon_cells::{cells, count_list, MULTI, MULTI_AVG, SINGLE, SINGLE_COORD};
use crate::paper::paper;
use crate::stopping;
use crate::ROTATION_NOTE;

pub fn build(inputs: &[(String, PathBuf)]) -> Result<(ReportTable, String), ReportError> {
    let (mut cells, counts) = cells("table1", inputs, &[&SINGLE[..], &MULTI[..], &MULTI_AVG[..], &SINGLE_COORD[..]], &[15, 25])?;
    for (row, dir) in inputs {
        cells.extend(stopping::cells("table1", row, dir)?);
    }
    let note = format!(
        "Test cylinders (objects never seen in training), every trajectory from frame 0, padded with \
         its rest state. single: true state fed at every step, mean error of the expected next state \
         (position Euclidean). multi: mean trajectory rolled out from frame 0, error of the state at \
         the horizon (the report's definition). multi_avg and single_coord are the original code's \
         measures (mean over all rollout states including t = 0; per-coordinate absolute position \
         error); the paper's numbers are given beside the report's definitions only. Test \
         trajectories: {}. {} {}",
        count_list(&counts),
        stopping::NOTE,
        ROTATION_NOTE
    );
    Ok((ReportTable { name: "table1".into(), title: paper().table1.title.clone(), cells }, note))
}
