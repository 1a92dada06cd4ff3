//! A regenerated table in its three written forms: Markdown for reading, long CSV
//! (`row,column,replicate,ours,sd,n,paper`: the mean over replicates, then each replicate) and
//! the JSON `ReportTable` that `pipeline check` reads.

use std::fmt::Write as _;
use std::path::Path;

use stage_api::{ReportCell, ReportTable};

use crate::error::ReportError;
use crate::paper::paper;

/// A cell of `table` with the paper's value looked up beside ours.
pub fn cell(table: &str, row: &str, column: &str, ours: Option<f64>) -> ReportCell {
    ReportCell::single(row, column, ours, paper().value(table, row, column))
}

/// Rows and columns in the order they first appear among the cells.
fn axes(t: &ReportTable) -> (Vec<&str>, Vec<&str>) {
    let (mut rows, mut cols): (Vec<&str>, Vec<&str>) = (vec![], vec![]);
    for c in &t.cells {
        if !rows.contains(&c.row.as_str()) {
            rows.push(&c.row);
        }
        if !cols.contains(&c.column.as_str()) {
            cols.push(&c.column);
        }
    }
    (rows, cols)
}

/// Four significant digits, for reading.
pub fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// Columns per Markdown table: wider tables are cut into several, one after another, each with
/// the row labels, so that a page can show them.
pub const MD_COLUMNS: usize = 8;

pub fn markdown(t: &ReportTable, note: &str) -> String {
    let (rows, cols) = axes(t);
    let mut s = format!(
        "# {}\n\n{}\n\nEach cell: ours (paper); for a row trained with n > 1 seeds, ours is the mean ± the sample \
         standard deviation over them. — : not available.\n",
        t.title,
        note.trim()
    );
    for group in cols.chunks(MD_COLUMNS) {
        s.push_str("\n| row |");
        for c in group {
            let _ = write!(s, " {c} |");
        }
        s.push_str("\n|---|");
        s.push_str(&"---:|".repeat(group.len()));
        s.push('\n');
        for r in &rows {
            let n = t.cells.iter().filter(|c| c.row == *r).map(|c| c.n()).max().unwrap_or(0);
            if n > 1 {
                let _ = write!(s, "| {r} (n = {n}) |");
            } else {
                let _ = write!(s, "| {r} |");
            }
            for c in group {
                let cell = t.cell(r, c);
                let sd = cell.and_then(|c| c.sd).map(|d| format!(" ± {}", short(d))).unwrap_or_default();
                let ours = cell.and_then(|c| c.ours).map(|v| format!("{}{sd}", short(v))).unwrap_or_else(|| "—".into());
                let paper = cell.and_then(|c| c.paper).map(|p| format!(" ({p})")).unwrap_or_default();
                let _ = write!(s, " {ours}{paper} |");
            }
            s.push('\n');
        }
    }
    s
}

/// Full precision, empty where a value is missing: per cell the aggregate (`replicate` = `mean`)
/// and, for several replicates, one line for each.
pub fn csv(t: &ReportTable) -> String {
    let mut s = String::from("row,column,replicate,ours,sd,n,paper\n");
    let num = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for c in &t.cells {
        let _ = writeln!(s, "{},{},mean,{},{},{},{}", c.row, c.column, num(c.ours), num(c.sd), c.n(), num(c.paper));
        if c.n() > 1 {
            for (r, v) in c.replicates.iter().enumerate() {
                let _ = writeln!(s, "{},{},{r},{v},,1,{}", c.row, c.column, num(c.paper));
            }
        }
    }
    s
}

fn write_file(path: &Path, text: &str) -> Result<(), ReportError> {
    std::fs::write(path, text).map_err(|e| ReportError::io(path, e))
}

/// Writes `<name>.md`, `<name>.csv` and `<name>.json` into `dir`.
pub fn write(dir: &Path, t: &ReportTable, note: &str) -> Result<(), ReportError> {
    write_file(&dir.join(format!("{}.md", t.name)), &markdown(t, note))?;
    write_file(&dir.join(format!("{}.csv", t.name)), &csv(t))?;
    let json = serde_json::to_string_pretty(t).expect("report table serialises");
    write_file(&dir.join(format!("{}.json", t.name)), &(json + "\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> ReportTable {
        ReportTable {
            name: "table3".into(),
            title: "T".into(),
            cells: vec![
                cell("table3", "mlp", "final_pos_cm", Some(7.5)),
                cell("table3", "mlp", "final_rot_deg", None),
                cell("table3", "mine", "final_pos_cm", Some(f64::NAN)),
            ],
        }
    }

    #[test]
    fn csv_is_long_with_paper_values_and_blanks() {
        assert_eq!(
            csv(&table()),
            "row,column,replicate,ours,sd,n,paper\nmlp,final_pos_cm,mean,7.5,,1,8.338\nmlp,final_rot_deg,mean,,,0,39.45\nmine,final_pos_cm,mean,,,0,\n"
        );
    }

    #[test]
    fn wide_tables_are_cut_into_tables_of_at_most_eight_columns() {
        let cells = (0..10).map(|k| cell("table1", "lstm3", &format!("c{k}"), Some(k as f64))).collect();
        let md = markdown(&ReportTable { name: "t".into(), title: "T".into(), cells }, "note");
        assert_eq!(md.matches("| row |").count(), 2, "{md}");
        assert!(md.contains("| row | c0 | c1 | c2 | c3 | c4 | c5 | c6 | c7 |\n") && md.contains("| row | c8 | c9 |\n"), "{md}");
        assert_eq!(md.matches("| lstm3 |").count(), 2, "{md}");
    }

    #[test]
    fn markdown_puts_ours_beside_the_paper() {
        let md = markdown(&table(), "note");
        assert!(md.contains("| row | final_pos_cm | final_rot_deg |"), "{md}");
        assert!(md.contains("| mlp | 7.500 (8.338) | — (39.45) |"), "{md}");
        assert!(md.contains("| mine | — | — |"), "{md}");
    }

    #[test]
    fn replicates_show_their_spread_and_each_value() {
        let t = ReportTable {
            name: "table3".into(),
            title: "T".into(),
            cells: vec![ReportCell::over("mlp", "final_pos_cm", &[Some(7.0), Some(9.0)], Some(8.338))],
        };
        let md = markdown(&t, "note");
        assert!(md.contains("| mlp (n = 2) | 8.000 ± 1.414 (8.338) |"), "{md}");
        assert_eq!(
            csv(&t),
            "row,column,replicate,ours,sd,n,paper\nmlp,final_pos_cm,mean,8,1.4142135623730951,2,8.338\n\
             mlp,final_pos_cm,0,7,,1,8.338\nmlp,final_pos_cm,1,9,,1,8.338\n"
        );
    }

    #[test]
    fn short_keeps_four_significant_digits() {
        assert_eq!(short(4.4971), "4.497");
        assert_eq!(short(300.14), "300.1");
        assert_eq!(short(0.077312), "0.07731");
        assert_eq!(short(12345.6), "12346");
    }
}
