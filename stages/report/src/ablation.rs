//! The ablation table: Cylinders LSTM-3 Multi-25 for the faithful model and for each improvement
//! beyond the report, added one at a time, and the hybrid's own choices, with whether each stops.

use std::path::PathBuf;

use stage_api::ReportTable;

use crate::error::ReportError;
use crate::horizon_cells::{cells, count_list, MULTI, SINGLE};
use crate::stopping;

pub fn build(inputs: &[(String, PathBuf)]) -> Result<(ReportTable, String), ReportError> {
    let (mut all, counts) = cells("ablation", inputs, &[&MULTI[..], &SINGLE[..]], &[25])?;
    for (row, dir) in inputs {
        all.extend(stopping::cells("ablation", row, dir)?);
    }
    let note = format!(
        "Each row is the faithful LSTM-3 with one change (its row label), all at the same training \
         budget, on the same test cylinders; `lstm3+` has every change, and the rows after it take one \
         back or add one more. The `hybrid` rows are the hybrid (docs/hybrid.md), the same network fed \
         the physics' change but predicting the whole change (`hybrid_features`), and the hybrid's \
         weights rolled out without the rest rule (`hybrid_free`). multi_25: error of the mean rollout's state at 25 steps; single_25: teacher-forced one-step \
         error over 25 steps. {} Test trajectories: {}.",
        stopping::NOTE,
        count_list(&counts)
    );
    Ok((
        ReportTable { name: "ablation".into(), title: "Beyond the report: one change at a time (Cylinders, LSTM-3)".into(), cells: all },
        note,
    ))
}
