//! A regenerated table in long form — one cell per (row, column) with our value beside the paper's —
//! as written by report stages (`<name>.json`) and read by `pipeline check`.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportTable {
    /// `table1` … `table4`.
    pub name: String,
    pub title: String,
    pub cells: Vec<ReportCell>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportCell {
    /// e.g. `lstm3`
    pub row: String,
    /// e.g. `multi_25_pos_cm` (the unit is part of the column name)
    pub column: String,
    /// Our value; `null` when it could not be computed (e.g. no test trajectory long enough).
    pub ours: Option<f64>,
    /// The published value, if the paper has one for this cell.
    pub paper: Option<f64>,
}

impl ReportTable {
    pub fn cell(&self, row: &str, column: &str) -> Option<&ReportCell> {
        self.cells.iter().find(|c| c.row == row && c.column == column)
    }
}
