//! The paper's published numbers (`paper-results.yaml`, embedded), looked up by table, row and
//! our column name.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use serde::Deserialize;

const YAML: &str = include_str!("../paper-results.yaml");

#[derive(Debug, Deserialize)]
pub struct PaperTable {
    pub title: String,
    /// Column names without units, e.g. `multi_25_pos`.
    pub columns: Vec<String>,
    pub rows: BTreeMap<String, Vec<f64>>,
}

#[derive(Debug, Deserialize)]
pub struct PaperFigure5 {
    pub title: String,
    pub claim: String,
    pub last_step_pos_cm_from_original_script: f64,
    pub last_step_rot_deg_from_original_script: f64,
}

#[derive(Debug, Deserialize)]
pub struct Paper {
    pub source: String,
    pub table1: PaperTable,
    pub table2: PaperTable,
    pub table3: PaperTable,
    pub table4: PaperTable,
    pub figure5: PaperFigure5,
}

/// The parsed file (it is part of the binary, so a parse failure is a build defect).
pub fn paper() -> &'static Paper {
    static PAPER: OnceLock<Paper> = OnceLock::new();
    PAPER.get_or_init(|| serde_yaml::from_str(YAML).expect("paper-results.yaml parses"))
}

/// Our column name without its unit suffix, as the paper file names it.
fn strip_unit(column: &str) -> &str {
    ["_cm", "_deg", "_pct"].iter().find_map(|u| column.strip_suffix(u)).unwrap_or(column)
}

impl Paper {
    pub fn table(&self, name: &str) -> Option<&PaperTable> {
        match name {
            "table1" => Some(&self.table1),
            "table2" => Some(&self.table2),
            "table3" => Some(&self.table3),
            "table4" => Some(&self.table4),
            _ => None,
        }
    }

    /// The published value of a cell, if the paper has one. A row `X+` (a variant beyond the
    /// report) is shown beside the paper's `X`, the number it sets out to reach.
    pub fn value(&self, table: &str, row: &str, column: &str) -> Option<f64> {
        let t = self.table(table)?;
        let row = row.strip_suffix('+').unwrap_or(row);
        let i = t.columns.iter().position(|c| c == strip_unit(column))?;
        t.rows.get(row)?.get(i).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_found_by_our_column_names() {
        let p = paper();
        assert_eq!(p.value("table1", "lstm3", "multi_25_pos_cm"), Some(4.497));
        assert_eq!(p.value("table1", "rnn", "single_15_rot_deg"), Some(0.9964));
        assert_eq!(p.value("table2", "trashcans", "multi_15_rot_deg"), Some(11.18));
        assert_eq!(p.value("table3", "no_rnn", "final_pos_cm"), Some(12.95));
        assert_eq!(p.value("table4", "fake", "classified_fake_pct"), Some(86.37));
        assert_eq!(p.value("table1", "lstm3", "multi_avg_25_pos_cm"), None);
        assert_eq!(p.value("table1", "transformer", "multi_25_pos_cm"), None);
        assert_eq!(p.figure5.last_step_pos_cm_from_original_script, 20.9);
    }

    #[test]
    fn every_paper_row_has_one_value_per_column() {
        let p = paper();
        for name in ["table1", "table2", "table3", "table4"] {
            let t = p.table(name).unwrap();
            assert!(t.rows.values().all(|r| r.len() == t.columns.len()), "{name}");
        }
    }
}
