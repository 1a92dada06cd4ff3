//! The `report` stage: one table or figure of the report from evaluation artifacts, our numbers
//! beside the paper's.

use std::path::{Path, PathBuf};

use stage_api::{InputSlot, ReportTable, StageContext, StageError, TypedStage};

use crate::draw::render;
use crate::error::ReportError;
use crate::params::{ReportParams, Target};
use crate::{ablation, budget, figure3, figure4, figure5, first_step, long_table, table1, table2, table3, table4};

pub struct ReportStage;

const INPUTS: &[InputSlot] = &[
    InputSlot {
        name: "evaluations",
        many: true,
        kinds: &["evaluate", "anomaly"],
        about: "the evaluations shown, one per entry of `rows`, in the same order",
    },
    InputSlot {
        name: "data",
        many: true,
        kinds: &["simulate", "combine"],
        about: "datasets holding the meshes of the objects drawn (figures 3 and 4 only)",
    },
];

impl TypedStage for ReportStage {
    const KIND: &'static str = "report";
    const ABOUT: &'static str = "One table or figure of the report, our numbers beside the paper's";
    const INPUTS: &'static [InputSlot] = INPUTS;
    type Params = ReportParams;
    fn produce(&self, ctx: &StageContext, p: &ReportParams) -> Result<(), StageError> {
        let evaluations = ctx.inputs_of("evaluations");
        let inputs = p.rows_of(evaluations).map_err(|reason| StageError::Input { slot: "evaluations".into(), reason })?;
        write(&ctx.out_dir, p, &inputs, ctx.inputs_of("data"))?;
        ctx.log(format!("wrote {} from {} evaluations", p.table.name(), evaluations.len()));
        Ok(())
    }
}

fn write_text(path: &Path, text: &str) -> Result<(), ReportError> {
    std::fs::write(path, text).map_err(|e| ReportError::io(path, e))
}

/// Row inputs of replicate `r`: the rows that have one.
fn replicate(inputs: &[(String, Vec<PathBuf>)], r: usize) -> Vec<(String, PathBuf)> {
    inputs.iter().filter_map(|(label, dirs)| dirs.get(r).map(|d| (label.clone(), d.clone()))).collect()
}

/// A table built once per replicate and merged into means with their spread; the note is the
/// first replicate's, with the replicate counts added.
fn over_replicates(
    inputs: &[(String, Vec<PathBuf>)],
    build: impl Fn(&[(String, PathBuf)]) -> Result<(ReportTable, String), ReportError>,
) -> Result<(ReportTable, String), ReportError> {
    let most = inputs.iter().map(|(_, d)| d.len()).max().unwrap_or(0);
    let mut tables = Vec::new();
    let mut note = String::new();
    for r in 0..most {
        let (t, n) = build(&replicate(inputs, r))?;
        if r == 0 {
            note = n;
        }
        tables.push(t);
    }
    let table = ReportTable::over_replicates(&tables).ok_or_else(|| ReportError::Input("no evaluations".into()))?;
    let counts: Vec<String> = inputs.iter().map(|(l, d)| format!("{l} {}", d.len())).collect();
    let note = format!(
        "{note} Each value is the mean over models trained with different seeds, ± the sample standard \
         deviation where there are several (test trajectories counted for the first). Seeds per row: {}.",
        counts.join(", ")
    );
    Ok((table, note))
}

/// Table 4 for every row of `inputs`: the first row's cells as the report names them (`real`,
/// `fake`, `all`), each further row's prefixed with its label (`physics_real`, …), without the
/// paper's values, which are the first model's.
fn table4_rows(inputs: &[(String, Vec<PathBuf>)]) -> Result<(ReportTable, String), ReportError> {
    let mut merged: Option<(ReportTable, String)> = None;
    for row in inputs {
        let (mut t, note) = over_replicates(std::slice::from_ref(row), |i| table4::build(&i[0].0, &i[0].1))?;
        match &mut merged {
            None => merged = Some((t, note)),
            Some((m, n)) => {
                for c in &mut t.cells {
                    c.row = format!("{}_{}", row.0, c.row);
                    c.paper = None;
                }
                m.cells.extend(t.cells);
                n.push_str(&format!(" Rows {}_*: {note}", row.0));
            }
        }
    }
    merged.ok_or_else(|| ReportError::Input("table4 needs an evaluation".into()))
}

/// Builds and writes the requested table or figure into `out`. Each row has one or more
/// replicates; figures 3 and 4 draw the first.
pub fn write(out: &Path, p: &ReportParams, inputs: &[(String, Vec<PathBuf>)], data: &[PathBuf]) -> Result<(), ReportError> {
    let name = p.table.name();
    let need_data = || {
        if data.is_empty() {
            Err(ReportError::Input(format!("{name} draws meshes: give the evaluated datasets in the `data` slot")))
        } else {
            Ok(())
        }
    };
    match p.table {
        Target::Table1 | Target::Table2 | Target::Table3 | Target::Table4 | Target::Ablation | Target::FirstStep => {
            let (table, note) = match p.table {
                Target::Table1 => over_replicates(inputs, table1::build)?,
                Target::Table2 => over_replicates(inputs, table2::build)?,
                Target::Table3 => over_replicates(inputs, table3::build)?,
                Target::Ablation => over_replicates(inputs, ablation::build)?,
                Target::FirstStep => over_replicates(inputs, first_step::build)?,
                _ => table4_rows(inputs)?,
            };
            long_table::write(out, &table, &note)
        }
        Target::Figure3 => {
            need_data()?;
            let (fig, caption) = figure3::build(&replicate(inputs, 0), data, p.examples)?;
            render(&fig, out, name)?;
            write_text(&out.join(format!("{name}.md")), &caption)
        }
        Target::Figure4 => {
            need_data()?;
            let (fig, caption) = figure4::build(&replicate(inputs, 0), data, p.examples)?;
            render(&fig, out, name)?;
            write_text(&out.join(format!("{name}.md")), &caption)
        }
        Target::Budget => {
            let (table, note) = over_replicates(inputs, budget::build)?;
            let (table, fig) = budget::with_fits(table)?;
            render(&fig, out, name)?;
            long_table::write(out, &table, &format!("{note} {}", budget::FIT_NOTE))
        }
        Target::Figure5 => {
            let (fig, table, note) = figure5::build(inputs)?;
            render(&fig, out, name)?;
            write_text(&out.join(figure5::CURVE_FILE), &fig.curve_csv())?;
            long_table::write(out, &table, &note)
        }
    }
}
