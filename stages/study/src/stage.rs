//! The `study` stage: its evaluations grouped into rows, written as `<name>.md/.csv/.json` and a
//! figure `<name>.svg/.png`, where `<name>` is the stage's own (`study/lr_schedule` →
//! `lr_schedule`), so that several studies, and the report's own tables, publish side by side.

use std::path::{Path, PathBuf};

use stage_api::{InputSlot, StageContext, StageError, TypedStage};
use stage_report::draw::render;
use stage_report::error::ReportError;
use stage_report::{figure5, long_table};

use crate::forest::Forest;
use crate::params::{Measure, StudyParams};
use crate::table;

pub struct StudyStage;

const INPUTS: &[InputSlot] = &[InputSlot {
    name: "evaluations",
    many: true,
    kinds: &["evaluate"],
    about: "the evaluations compared, one per entry of `rows`, in the same order",
}];

impl TypedStage for StudyStage {
    const KIND: &'static str = "study";
    const ABOUT: &'static str = "A study beyond the report: rows of evaluations side by side at one horizon, a table and a forest plot";
    const INPUTS: &'static [InputSlot] = INPUTS;
    type Params = StudyParams;
    fn produce(&self, ctx: &StageContext, p: &StudyParams) -> Result<(), StageError> {
        let evaluations = ctx.inputs_of("evaluations");
        let rows = p.rows_of(evaluations).map_err(|reason| StageError::Input { slot: "evaluations".into(), reason })?;
        let name = file_stem(&ctx.name);
        write(&ctx.out_dir, name, p, &rows)?;
        ctx.log(format!("wrote {name} from {} evaluations in {} rows", evaluations.len(), rows.len()));
        Ok(())
    }
}

/// The part of a stage name after its kind: the study's file names.
pub fn file_stem(stage: &str) -> &str {
    stage.split_once('/').map_or(stage, |(_, rest)| rest)
}

/// Writes the study's table and figure into `out`.
pub fn write(out: &Path, name: &str, p: &StudyParams, rows: &[(String, Vec<PathBuf>)]) -> Result<(), ReportError> {
    match p.measure {
        Measure::Horizon => write_horizon(out, name, p, rows),
        Measure::Curve => write_curve(out, name, p, rows),
    }
}

fn write_horizon(out: &Path, name: &str, p: &StudyParams, rows: &[(String, Vec<PathBuf>)]) -> Result<(), ReportError> {
    let (table, note) = table::build(name, p, rows)?;
    let labels: Vec<String> = rows.iter().map(|(l, _)| l.clone()).collect();
    let h = p.horizon;
    let columns = [
        (format!("multi_{h}_pos_cm"), format!("Multi-{h} position error (cm)")),
        (format!("multi_{h}_rot_deg"), format!("Multi-{h} rotation error (°)")),
        (format!("single_{h}_pos_cm"), format!("Single-{h} position error (cm)")),
    ];
    let forest = Forest::of(&table, &p.title, &labels, &columns);
    render(&forest, out, name)?;
    let caption = format!(
        "{note} Figure ([{name}.svg]({name}.svg), [{name}.png]({name}.png)): per row, each seed's value (grey) \
         and the mean ± sd (black); an axis whose values span more than a factor of 20 is logarithmic."
    );
    long_table::write(out, &table, &caption)
}

/// Figure 5's curves, cells and note for the study's rows, under the study's name and title.
fn write_curve(out: &Path, name: &str, p: &StudyParams, rows: &[(String, Vec<PathBuf>)]) -> Result<(), ReportError> {
    let (fig, mut table, note) = figure5::build(rows)?;
    table.name = name.to_string();
    table.title = p.title.clone();
    render(&fig, out, name)?;
    let curve_file = format!("{name}_curve.csv");
    let path = out.join(&curve_file);
    std::fs::write(&path, fig.curve_csv()).map_err(|e| ReportError::io(&path, e))?;
    let note = format!(
        "{} {} Figure ([{name}.svg]({name}.svg), [{name}.png]({name}.png)): the curves as Figure 5 draws them.",
        p.caption.trim(),
        note.replace(figure5::CURVE_FILE, &curve_file)
    );
    long_table::write(out, &table, &note)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_study_is_named_by_its_stage() {
        assert_eq!(file_stem("study/lr_schedule"), "lr_schedule");
        assert_eq!(file_stem("plain"), "plain");
    }
}
