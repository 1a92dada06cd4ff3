//! `expectations.md` of a reports folder: the manifest's expectations judged on the folder's own
//! tables, as `check` judges them, so that every verdict, p and Holm value a reader quotes is in a
//! committed file; a run writes it beside its record and `check --record-only` keeps it current.

use std::collections::BTreeMap;
use std::path::Path;

use stage_api::ReportTable;

use crate::commands::check::{judge, markdown};
use crate::manifest::expectations::Expectation;
use crate::manifest::plan::PlannedExpectation;
use crate::manifest::Plan;
use crate::provenance::RunRecord;

/// The file's name in a reports folder.
pub const FILE: &str = "expectations.md";

/// The stem of a published stage's files in a reports folder: its `table` parameter, else its
/// name after the kind (`report/table1` → `table1`), as the stage names its tables.
pub fn table_stem(plan: &Plan, stage: usize) -> &str {
    let name = plan.stages[stage].name.as_str();
    plan.stages[stage].params["table"].as_str().unwrap_or_else(|| name.split_once('/').map_or(name, |(_, short)| short))
}

/// The tables of the record's publishing stages, each read from the folder's `STEM.json`; a stage
/// whose file is missing or is not a table is left out (its expectations then are too).
pub fn tables_in(plan: &Plan, record: &RunRecord, dir: &Path) -> BTreeMap<String, Vec<ReportTable>> {
    let index: BTreeMap<&str, usize> = plan.stages.iter().enumerate().map(|(i, s)| (s.name.as_str(), i)).collect();
    record
        .stages
        .iter()
        .filter_map(|s| index.get(s.stage.as_str()).map(|&i| (s.stage.as_str(), i)))
        .filter(|&(_, i)| crate::registry::offers(plan.stages[i].kind.kind()).publishes_reports)
        .filter_map(|(name, i)| {
            let path = dir.join(format!("{}.json", table_stem(plan, i)));
            let text = crate::regular_file::read_to_string_no_follow(&path, crate::regular_file::RECORD_LIMIT).ok()?;
            let table = serde_json::from_str::<ReportTable>(&text).ok()?;
            Some((name.to_string(), vec![table]))
        })
        .collect()
}

/// The profile's expectations whose every cell is in `tables`, in the manifest's order.
fn answerable<'a>(plan: &'a Plan, tables: &BTreeMap<String, Vec<ReportTable>>) -> Vec<&'a PlannedExpectation> {
    let cells_known = |pe: &PlannedExpectation| match &pe.expectation {
        Expectation::Near { cell, .. } | Expectation::Bound { cell, .. } => tables.contains_key(&cell.stage),
        Expectation::Order { cells, .. } => cells.iter().all(|c| tables.contains_key(&c.stage)),
    };
    plan.expectations.iter().filter(|pe| cells_known(pe)).collect()
}

/// The file's text for the tables of a folder, `None` when no expectation of the profile reads
/// only them (a folder of stages without tables, or a profile without expectations).
pub fn page(plan: &Plan, tables: &BTreeMap<String, Vec<ReportTable>>) -> Option<String> {
    let chosen: Vec<PlannedExpectation> = answerable(plan, tables).into_iter().cloned().collect();
    if chosen.is_empty() {
        return None;
    }
    let judged = judge(&chosen, tables);
    let (lines, tally) = markdown(&judged);
    let stages: Vec<String> = tables.keys().map(|s| format!("`{s}`")).collect();
    let mut text = format!(
        "# Expectations\n\n\
         What `pipeline check --profile {profile}` says of the tables in this folder ({stages}): each expectation of \
         `experiments.yaml` that reads only them, judged on these files' values. An ordering holds when Welch's one-sided \
         test over the seeds' values resolves each neighbouring pair after Holm's correction within its table's orderings \
         (both p values are given). A run writes this file beside its record; `pipeline check --record-only` fails when it \
         is not what the tables give, and `--write-expectations` rewrites it.\n\n",
        profile = plan.profile,
        stages = stages.join(", "),
    );
    for l in lines {
        text.push_str(&l);
        text.push('\n');
    }
    text.push('\n');
    text.push_str(&tally);
    text.push('\n');
    Some(text)
}

/// Whether the folder's file is what its tables give: `None` when no file is called for,
/// `Some(true)` when it is current, `Some(false)` when it is missing or differs.
pub fn current(plan: &Plan, record: &RunRecord, dir: &Path) -> Option<bool> {
    let want = page(plan, &tables_in(plan, record, dir))?;
    let have = crate::regular_file::read_to_string_no_follow(&dir.join(FILE), crate::regular_file::RECORD_LIMIT).ok();
    Some(have.as_deref() == Some(want.as_str()))
}

/// Writes (or removes, when none is called for) the folder's file; whether one was written.
pub fn write(plan: &Plan, record: &RunRecord, dir: &Path) -> std::io::Result<bool> {
    match page(plan, &tables_in(plan, record, dir)) {
        Some(text) => crate::regular_file::write_replacing(&dir.join(FILE), text).map(|()| true),
        None => match std::fs::remove_file(dir.join(FILE)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
            _ => Ok(false),
        },
    }
}
