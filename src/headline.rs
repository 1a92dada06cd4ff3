//! The headline of the reports' index: the cells a reader looks at first (each model's error at
//! the horizon the paper reports, Table 4's separation), ours beside the paper's, read from the
//! report stages' JSON tables.

use std::fmt::Write;

/// The tables are the report stages' own `ReportTable`s, read back from their JSON.
use stage_api::{ReportCell as CellJson, ReportTable as TableJson};

/// Which rows of a table its headline reads.
type RowFilter = fn(&str) -> bool;

/// The headline columns of each table the report publishes, and the rows they are read from (a
/// table of three classes per model gives its summary in the rows named `all` or `…_all`).
fn headline_columns(table: &str) -> Option<(&'static [&'static str], RowFilter)> {
    let every: fn(&str) -> bool = |_| true;
    match table {
        "table1" | "table2" => Some((&["multi_25_pos_cm", "multi_25_rot_deg"], every)),
        "table3" => Some((&["final_pos_cm", "final_rot_deg"], every)),
        "figure5" => Some((&["step_40_pos_cm", "step_40_rot_deg"], every)),
        "table4" => Some((&["auc", "balanced_accuracy_pct"], |r| r == "all" || r.ends_with("_all"))),
        _ => None,
    }
}

/// Four significant digits, as the report tables print them.
fn sig4(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

fn cell_text(c: &CellJson) -> String {
    let Some(ours) = c.ours else { return "—".into() };
    let mut s = sig4(ours);
    if let Some(sd) = c.sd {
        write!(s, " ± {}", sig4(sd)).unwrap();
    }
    if c.replicates.len() > 1 {
        write!(s, " (n = {})", c.replicates.len()).unwrap();
    }
    s
}

/// The headline section for `tables` (in the index's order), or `None` if none has headline
/// columns.
pub fn section(tables: &[TableJson]) -> Option<String> {
    let mut out = String::new();
    for t in tables {
        let Some((columns, rows)) = headline_columns(&t.name) else { continue };
        if out.is_empty() {
            out.push_str(
                "## Headline\n\nThe cells a reader looks at first, from the tables below: ours (the mean ± the sample standard deviation \
                 over n seeds where a row has several) and the paper's, where it has one. Every other cell, and how each is measured, is in \
                 its table.\n\n",
            );
        }
        writeln!(out, "**{}** ([{}]({}.md))\n", t.title, t.name, t.name).unwrap();
        let mut header = "| row |".to_string();
        let mut rule = "|---|".to_string();
        for c in columns {
            write!(header, " {c} | paper |").unwrap();
            rule.push_str("---:|---:|");
        }
        writeln!(out, "{header}\n{rule}").unwrap();
        let mut order: Vec<&str> = Vec::new();
        for c in &t.cells {
            if rows(&c.row) && !order.contains(&c.row.as_str()) {
                order.push(&c.row);
            }
        }
        for row in order {
            let mut line = format!("| {row} |");
            for col in columns {
                match t.cells.iter().find(|c| c.row == row && c.column == *col) {
                    Some(c) => write!(line, " {} | {} |", cell_text(c), c.paper.map_or("—".into(), sig4)).unwrap(),
                    None => line.push_str(" — | — |"),
                }
            }
            writeln!(out, "{line}").unwrap();
        }
        out.push('\n');
    }
    (!out.is_empty()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(row: &str, column: &str, ours: f64, sd: Option<f64>, n: usize, paper: Option<f64>) -> CellJson {
        CellJson { row: row.into(), column: column.into(), ours: Some(ours), paper, sd, replicates: vec![ours; n] }
    }

    #[test]
    fn the_headline_picks_each_tables_horizon_cells_with_the_papers_beside_them() {
        let t1 = TableJson {
            name: "table1".into(),
            title: "Cylinders".into(),
            cells: vec![
                cell("lstm3", "single_15_pos_cm", 2.0, None, 3, Some(0.08)),
                cell("lstm3", "multi_25_pos_cm", 44.4812, Some(4.149), 3, Some(4.497)),
                cell("lstm3", "multi_25_rot_deg", 64.72, Some(11.23), 3, Some(43.64)),
                cell("physics", "multi_25_pos_cm", 7.019, None, 1, None),
            ],
        };
        let t4 = TableJson {
            name: "table4".into(),
            title: "Anomalies".into(),
            cells: vec![cell("real", "auc", 0.1, None, 1, None), cell("all", "auc", 0.7039, Some(0.01215), 3, Some(0.93))],
        };
        let other =
            TableJson { name: "ablation".into(), title: "Ablation".into(), cells: vec![cell("x", "multi_25_pos_cm", 1.0, None, 1, None)] };
        let s = section(&[t1, t4, other]).unwrap();
        assert!(s.contains("| lstm3 | 44.48 ± 4.149 (n = 3) | 4.497 | 64.72 ± 11.23 (n = 3) | 43.64 |"), "{s}");
        assert!(s.contains("| physics | 7.019 | — | — | — |"), "{s}");
        assert!(s.contains("| all | 0.7039 ± 0.01215 (n = 3) | 0.9300 | — | — |"), "{s}");
        assert!(!s.contains("single_15") && !s.contains("| real |") && !s.contains("Ablation"), "{s}");
        assert!(section(&[]).is_none());
    }
}
