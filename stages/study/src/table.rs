//! A study's table: for each row, the mean rollout's error and the teacher-forced one-step error
//! at the study's horizon, and whether its rollouts stop; replicates merged into mean ± sd.

use std::path::PathBuf;

use stage_api::ReportTable;
use stage_report::error::ReportError;
use stage_report::horizon_cells::{cells, count_list, MULTI, SINGLE};
use stage_report::stopping;

use crate::params::StudyParams;

/// The table of one replicate of every row that has it (`inputs`: row label, evaluation folder).
fn one_replicate(name: &str, p: &StudyParams, inputs: &[(String, PathBuf)]) -> Result<(ReportTable, String), ReportError> {
    let (mut all, counts) = cells(name, inputs, &[&MULTI[..], &SINGLE[..]], &[p.horizon])?;
    for (row, dir) in inputs {
        all.extend(stopping::cells(name, row, dir)?);
    }
    Ok((ReportTable { name: name.into(), title: p.title.clone(), cells: all }, count_list(&counts)))
}

/// The study's table over every replicate, and its note.
pub fn build(name: &str, p: &StudyParams, rows: &[(String, Vec<PathBuf>)]) -> Result<(ReportTable, String), ReportError> {
    let most = rows.iter().map(|(_, d)| d.len()).max().unwrap_or(0);
    let mut tables = Vec::with_capacity(most);
    let mut counts = String::new();
    for r in 0..most {
        let inputs: Vec<(String, PathBuf)> = rows.iter().filter_map(|(l, d)| d.get(r).map(|d| (l.clone(), d.clone()))).collect();
        let (t, c) = one_replicate(name, p, &inputs)?;
        if r == 0 {
            counts = c;
        }
        tables.push(t);
    }
    let table = ReportTable::over_replicates(&tables).ok_or_else(|| ReportError::Input("a study needs an evaluation".into()))?;
    let seeds: Vec<String> = rows.iter().map(|(l, d)| format!("{l} {}", d.len())).collect();
    let h = p.horizon;
    let note = format!(
        "{} multi_{h}: error of the mean rollout's state at {h} steps from frame 0; single_{h}: \
         teacher-forced one-step error over {h} steps. {} Each value is the mean over models trained \
         with different seeds, ± the sample standard deviation where there are several; the \
         figure shows each seed's value and the mean ± sd. Test trajectories: {counts}. Seeds per row: {}.",
        p.caption.trim(),
        stopping::NOTE,
        seeds.join(", ")
    );
    Ok((table, note))
}
