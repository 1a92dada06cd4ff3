//! Means of an evaluation's per-trajectory and per-step tables, computed with polars and sorted
//! explicitly by their key.

use std::collections::BTreeSet;
use std::fs::File;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::error::ReportError;

pub use stage_api::schema::evaluation::{FINAL_STATE, PER_STEP, PER_TRAJECTORY, STOPPING};

/// Means of some columns for one value of a key column, in the order the columns were asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyedMeans {
    pub key: i64,
    pub count: usize,
    pub means: Vec<Option<f64>>,
}

fn polars_err(path: &Path) -> impl Fn(PolarsError) -> ReportError + '_ {
    move |e| ReportError::Polars { path: path.to_path_buf(), reason: e.to_string() }
}

fn read(path: &Path) -> Result<DataFrame, ReportError> {
    let file = File::open(path).map_err(|e| ReportError::io(path, e))?;
    ParquetReader::new(file).finish().map_err(polars_err(path))
}

/// Means of `columns` of the Parquet file `path` per value of `key`, ascending by key.
///
/// The keys are few (horizons, rollout steps), so each group is a filtered frame and its means are
/// polars' column means: eager polars, without the lazy engine and the async stack it brings.
pub fn means_by(path: &Path, key: &str, columns: &[&str]) -> Result<Vec<KeyedMeans>, ReportError> {
    let df = read(path)?;
    let keys = df.column(key).map_err(polars_err(path))?.cast(&DataType::Int64).map_err(polars_err(path))?;
    let keys = keys.i64().map_err(polars_err(path))?;
    let distinct: BTreeSet<i64> = keys.iter().flatten().collect();
    distinct
        .into_iter()
        .map(|k| {
            let group = df.filter(&keys.equal(k)).map_err(polars_err(path))?;
            let means = column_means(&group, columns, path)?;
            Ok(KeyedMeans { key: k, count: group.height(), means })
        })
        .collect()
}

/// Means of `columns` over all rows of `path` (`None` for a table without rows).
pub fn means(path: &Path, columns: &[&str]) -> Result<(usize, Vec<Option<f64>>), ReportError> {
    let df = read(path)?;
    Ok((df.height(), column_means(&df, columns, path)?))
}

fn column_means(df: &DataFrame, columns: &[&str], path: &Path) -> Result<Vec<Option<f64>>, ReportError> {
    columns
        .iter()
        .map(|c| {
            let col = df.column(c).map_err(polars_err(path))?.cast(&DataType::Float64).map_err(polars_err(path))?;
            Ok(col.f64().map_err(polars_err(path))?.mean())
        })
        .collect()
}

/// The evaluation table `file` of an evaluation folder, which must exist.
pub fn evaluation_file(dir: &Path, file: &str) -> Result<PathBuf, ReportError> {
    let path = dir.join(file);
    if path.is_file() {
        Ok(path)
    } else {
        Err(ReportError::Input(format!("{} is missing: is {} an `evaluate` artifact?", path.display(), dir.display())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stage_api::Table;

    #[test]
    fn grouped_means_are_sorted_by_key() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        Table::new()
            .i64("horizon", vec![25, 15, 40, 15, 25])
            .f64("a", vec![1.0, 2.0, 3.0, 4.0, 5.0])
            .f64("b", vec![0.0, 0.0, 1.0, 1.0, 1.0])
            .write_parquet(&path)
            .unwrap();
        let m = means_by(&path, "horizon", &["a", "b"]).unwrap();
        let keys: Vec<i64> = m.iter().map(|k| k.key).collect();
        assert_eq!(keys, vec![15, 25, 40]);
        assert_eq!(m[0].means, vec![Some(3.0), Some(0.5)]);
        assert_eq!(m[1].means, vec![Some(3.0), Some(0.5)]);
        assert_eq!((m[2].count, m[2].means[0]), (1, Some(3.0)));
        let (rows, all) = means(&path, &["a"]).unwrap();
        assert_eq!((rows, all), (5, vec![Some(3.0)]));
    }

    #[test]
    fn an_empty_table_has_no_means_and_a_missing_column_names_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.parquet");
        Table::new().f64("a", vec![]).write_parquet(&path).unwrap();
        assert_eq!(means(&path, &["a"]).unwrap(), (0, vec![None]));
        let e = means(&path, &["nope"]).unwrap_err().to_string();
        assert!(e.contains("empty.parquet"), "{e}");
    }
}
