//! The `report` stage: one table or figure of the report from evaluation artifacts, our numbers
//! beside the paper's.

use std::path::{Path, PathBuf};

use stage_api::{normalize_params, InputSlot, ParamError, Stage, StageContext, StageError};

use crate::draw::render;
use crate::error::ReportError;
use crate::params::{ReportParams, Target};
use crate::{figure3, figure4, figure5, long_table, table1, table2, table3, table4};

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

impl Stage for ReportStage {
    fn kind(&self) -> &'static str {
        "report"
    }
    fn about(&self) -> &'static str {
        "One table or figure of the report, our numbers beside the paper's"
    }
    fn inputs(&self) -> &'static [InputSlot] {
        INPUTS
    }
    fn params(&self, raw: &serde_json::Map<String, serde_json::Value>) -> Result<serde_json::Value, ParamError> {
        normalize_params::<ReportParams>(raw)
    }
    fn run(&self, ctx: &StageContext) -> Result<(), StageError> {
        let p: ReportParams = ctx.typed_params()?;
        let evaluations = ctx.inputs_of("evaluations");
        if evaluations.len() != p.rows.len() {
            return Err(StageError::Input {
                slot: "evaluations".into(),
                reason: format!(
                    "{} evaluations for {} row labels ({})",
                    evaluations.len(),
                    p.rows.len(),
                    p.rows.join(", ")
                ),
            });
        }
        let inputs: Vec<(String, PathBuf)> = p.rows.iter().cloned().zip(evaluations.iter().cloned()).collect();
        write(&ctx.out_dir, &p, &inputs, ctx.inputs_of("data"))?;
        ctx.log(format!("wrote {} from {} evaluations", p.table.name(), inputs.len()));
        Ok(())
    }
}

fn write_text(path: &Path, text: &str) -> Result<(), ReportError> {
    std::fs::write(path, text).map_err(|e| ReportError::io(path, e))
}

/// Builds and writes the requested table or figure into `out`.
pub fn write(out: &Path, p: &ReportParams, inputs: &[(String, PathBuf)], data: &[PathBuf]) -> Result<(), ReportError> {
    let name = p.table.name();
    let need_data = || {
        if data.is_empty() {
            Err(ReportError::Input(format!("{name} draws meshes: give the evaluated datasets in the `data` slot")))
        } else {
            Ok(())
        }
    };
    match p.table {
        Target::Table1 | Target::Table2 | Target::Table3 | Target::Table4 => {
            let (table, note) = match p.table {
                Target::Table1 => table1::build(inputs)?,
                Target::Table2 => table2::build(inputs)?,
                Target::Table3 => table3::build(inputs)?,
                _ => table4::build(&inputs[0].0, &inputs[0].1)?,
            };
            long_table::write(out, &table, &note)
        }
        Target::Figure3 => {
            need_data()?;
            let (fig, caption) = figure3::build(inputs, data, p.examples)?;
            render(&fig, out, name)?;
            write_text(&out.join(format!("{name}.md")), &caption)
        }
        Target::Figure4 => {
            need_data()?;
            let (fig, caption) = figure4::build(inputs, data, p.examples)?;
            render(&fig, out, name)?;
            write_text(&out.join(format!("{name}.md")), &caption)
        }
        Target::Figure5 => {
            let (fig, table, note) = figure5::build(inputs)?;
            render(&fig, out, name)?;
            long_table::write(out, &table, &note)
        }
    }
}
