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

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReportCell {
    /// e.g. `lstm3`
    pub row: String,
    /// e.g. `multi_25_pos_cm` (the unit is part of the column name)
    pub column: String,
    /// Our value, the mean over replicates; `null` when it could not be computed (e.g. no test
    /// trajectory long enough).
    pub ours: Option<f64>,
    /// The published value, if the paper has one for this cell.
    pub paper: Option<f64>,
    /// The sample standard deviation over replicates (`null` for fewer than two).
    #[serde(default)]
    pub sd: Option<f64>,
    /// The value of each replicate (trained with its own seed), in replicate order; the ones
    /// that could not be computed are left out.
    #[serde(default)]
    pub replicates: Vec<f64>,
}

impl ReportCell {
    /// A cell of one replicate.
    pub fn single(row: &str, column: &str, ours: Option<f64>, paper: Option<f64>) -> Self {
        let ours = ours.filter(|v| v.is_finite());
        ReportCell { row: row.into(), column: column.into(), ours, paper, sd: None, replicates: ours.into_iter().collect() }
    }

    /// The cell over replicates `values` (non-finite ones dropped): their mean and spread.
    pub fn over(row: &str, column: &str, values: &[Option<f64>], paper: Option<f64>) -> Self {
        let v: Vec<f64> = values.iter().flatten().copied().filter(|x| x.is_finite()).collect();
        let n = v.len() as f64;
        let mean = (!v.is_empty()).then(|| v.iter().sum::<f64>() / n);
        let sd = mean.filter(|_| v.len() > 1).map(|m| (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
        ReportCell { row: row.into(), column: column.into(), ours: mean, paper, sd, replicates: v }
    }

    /// Replicates behind the value.
    pub fn n(&self) -> usize {
        self.replicates.len()
    }
}

impl ReportTable {
    /// One table from the same table built once per replicate (`tables[r]` from replicate r,
    /// rows missing from later tables simply have fewer replicates): each cell their mean and
    /// spread, in the first table's order.
    pub fn over_replicates(tables: &[ReportTable]) -> Option<ReportTable> {
        let first = tables.first()?;
        let cells = first
            .cells
            .iter()
            .map(|c| {
                let values: Vec<Option<f64>> = tables.iter().filter_map(|t| t.cell(&c.row, &c.column)).map(|x| x.ours).collect();
                ReportCell::over(&c.row, &c.column, &values, c.paper)
            })
            .collect();
        Some(ReportTable { name: first.name.clone(), title: first.title.clone(), cells })
    }

    pub fn cell(&self, row: &str, column: &str) -> Option<&ReportCell> {
        self.cells.iter().find(|c| c.row == row && c.column == column)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replicates_give_mean_and_sample_spread() {
        let c = ReportCell::over("r", "c", &[Some(1.0), None, Some(3.0), Some(f64::NAN), Some(5.0)], Some(2.0));
        assert_eq!(c.ours, Some(3.0));
        assert_eq!(c.sd, Some(2.0));
        assert_eq!((c.n(), c.replicates.clone()), (3, vec![1.0, 3.0, 5.0]));
        let one = ReportCell::over("r", "c", &[Some(4.0)], None);
        assert_eq!((one.ours, one.sd, one.n()), (Some(4.0), None, 1));
        assert_eq!(ReportCell::over("r", "c", &[None], None).ours, None);
    }

    #[test]
    fn tables_merge_cell_by_cell() {
        let t = |vals: &[(&str, f64)]| ReportTable {
            name: "t".into(),
            title: "T".into(),
            cells: vals.iter().map(|(r, v)| ReportCell::single(r, "x", Some(*v), None)).collect(),
        };
        let m = ReportTable::over_replicates(&[t(&[("a", 1.0), ("b", 10.0)]), t(&[("a", 3.0)])]).unwrap();
        assert_eq!(m.cell("a", "x").unwrap().ours, Some(2.0));
        assert_eq!(m.cell("b", "x").unwrap().n(), 1);
    }

    #[test]
    fn old_tables_without_replicates_still_read() {
        let c: ReportCell = serde_json::from_str(r#"{"row":"a","column":"b","ours":1.5,"paper":null}"#).unwrap();
        assert_eq!((c.ours, c.sd, c.n()), (Some(1.5), None, 0));
    }
}
