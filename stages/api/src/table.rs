//! A small columnar table written to and read from Parquet with pinned writer properties, so the
//! same rows always give the same bytes. Stages build tables column by column.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow::array::{Array, ArrayRef, BooleanArray, Float32Array, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow::datatypes::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};

#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("{path}: {reason}")]
    Io { path: PathBuf, reason: String },
    #[error("{path}: column `{column}` {reason}")]
    Column { path: PathBuf, column: String, reason: String },
    /// The columns are well typed but their contents break the table's rules (a gap in the
    /// frames, a vertex index out of range).
    #[error("{path}: {reason}")]
    Invalid { path: PathBuf, reason: String },
    #[error("table columns have different lengths: `{0}` has {1} rows, `{2}` has {3}")]
    Ragged(String, usize, String, usize),
}

#[derive(Debug, Clone, PartialEq)]
pub enum ColumnData {
    F64(Vec<f64>),
    F32(Vec<f32>),
    I64(Vec<i64>),
    Bool(Vec<bool>),
    Str(Vec<String>),
}

impl ColumnData {
    pub fn len(&self) -> usize {
        match self {
            ColumnData::F64(v) => v.len(),
            ColumnData::F32(v) => v.len(),
            ColumnData::I64(v) => v.len(),
            ColumnData::Bool(v) => v.len(),
            ColumnData::Str(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn to_arrow(&self) -> (DataType, ArrayRef) {
        match self {
            ColumnData::F64(v) => (DataType::Float64, Arc::new(Float64Array::from(v.clone()))),
            ColumnData::F32(v) => (DataType::Float32, Arc::new(Float32Array::from(v.clone()))),
            ColumnData::I64(v) => (DataType::Int64, Arc::new(Int64Array::from(v.clone()))),
            ColumnData::Bool(v) => (DataType::Boolean, Arc::new(BooleanArray::from(v.clone()))),
            ColumnData::Str(v) => (DataType::Utf8, Arc::new(StringArray::from(v.clone()))),
        }
    }
    fn append_arrow(&mut self, a: &dyn Array) -> Option<()> {
        let any = a.as_any();
        match self {
            ColumnData::F64(v) => v.extend(any.downcast_ref::<Float64Array>()?.values().iter()),
            ColumnData::F32(v) => v.extend(any.downcast_ref::<Float32Array>()?.values().iter()),
            ColumnData::I64(v) => v.extend(any.downcast_ref::<Int64Array>()?.values().iter()),
            ColumnData::Bool(v) => v.extend(any.downcast_ref::<BooleanArray>()?.iter().map(|b| b.unwrap_or(false))),
            ColumnData::Str(v) => v.extend(any.downcast_ref::<StringArray>()?.iter().map(|s| s.unwrap_or("").to_string())),
        }
        Some(())
    }
    fn empty_like(dt: &DataType) -> Option<ColumnData> {
        Some(match dt {
            DataType::Float64 => ColumnData::F64(vec![]),
            DataType::Float32 => ColumnData::F32(vec![]),
            DataType::Int64 => ColumnData::I64(vec![]),
            DataType::Boolean => ColumnData::Bool(vec![]),
            DataType::Utf8 => ColumnData::Str(vec![]),
            _ => return None,
        })
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub name: String,
    pub data: ColumnData,
}

/// Named columns of equal length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<Column>,
    /// Where the table was read from, for error messages.
    pub source: PathBuf,
}

impl Table {
    pub fn new() -> Self {
        Table::default()
    }

    /// Appends a column (builder style).
    pub fn with(mut self, name: &str, data: ColumnData) -> Self {
        self.columns.push(Column { name: name.into(), data });
        self
    }
    pub fn f64(self, name: &str, v: Vec<f64>) -> Self {
        self.with(name, ColumnData::F64(v))
    }
    pub fn i64(self, name: &str, v: Vec<i64>) -> Self {
        self.with(name, ColumnData::I64(v))
    }
    pub fn str(self, name: &str, v: Vec<String>) -> Self {
        self.with(name, ColumnData::Str(v))
    }
    pub fn bool(self, name: &str, v: Vec<bool>) -> Self {
        self.with(name, ColumnData::Bool(v))
    }

    pub fn rows(&self) -> usize {
        self.columns.first().map(|c| c.data.len()).unwrap_or(0)
    }

    fn column(&self, name: &str) -> Result<&ColumnData, TableError> {
        self.columns.iter().find(|c| c.name == name).map(|c| &c.data).ok_or_else(|| TableError::Column {
            path: self.source.clone(),
            column: name.into(),
            reason: "is missing".into(),
        })
    }
    fn wrong(&self, name: &str, want: &str) -> TableError {
        TableError::Column { path: self.source.clone(), column: name.into(), reason: format!("is not of type {want}") }
    }
    pub fn get_f64(&self, name: &str) -> Result<&[f64], TableError> {
        match self.column(name)? {
            ColumnData::F64(v) => Ok(v),
            _ => Err(self.wrong(name, "f64")),
        }
    }
    pub fn get_i64(&self, name: &str) -> Result<&[i64], TableError> {
        match self.column(name)? {
            ColumnData::I64(v) => Ok(v),
            _ => Err(self.wrong(name, "i64")),
        }
    }
    pub fn get_bool(&self, name: &str) -> Result<&[bool], TableError> {
        match self.column(name)? {
            ColumnData::Bool(v) => Ok(v),
            _ => Err(self.wrong(name, "bool")),
        }
    }
    pub fn get_str(&self, name: &str) -> Result<&[String], TableError> {
        match self.column(name)? {
            ColumnData::Str(v) => Ok(v),
            _ => Err(self.wrong(name, "string")),
        }
    }

    /// Writes the table as one Parquet file with pinned properties (fixed `created_by`, snappy,
    /// row groups of 64 Ki rows), so identical rows give identical bytes.
    pub fn write_parquet(&self, path: &Path) -> Result<(), TableError> {
        let io = |e: &dyn std::fmt::Display| TableError::Io { path: path.into(), reason: e.to_string() };
        let n = self.rows();
        for c in &self.columns {
            if c.data.len() != n {
                return Err(TableError::Ragged(self.columns[0].name.clone(), n, c.name.clone(), c.data.len()));
            }
        }
        let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = self
            .columns
            .iter()
            .map(|c| {
                let (dt, a) = c.data.to_arrow();
                (Field::new(&c.name, dt, false), a)
            })
            .unzip();
        let schema = Arc::new(Schema::new(fields));
        let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(|e| io(&e))?;
        let props = WriterProperties::builder()
            .set_created_by("pipeline".into())
            .set_writer_version(WriterVersion::PARQUET_1_0)
            .set_compression(Compression::SNAPPY)
            .set_statistics_enabled(EnabledStatistics::Chunk)
            .set_max_row_group_row_count(Some(65_536))
            .build();
        let file = File::create(path).map_err(|e| io(&e))?;
        let mut w = ArrowWriter::try_new(file, schema, Some(props)).map_err(|e| io(&e))?;
        w.write(&batch).map_err(|e| io(&e))?;
        w.close().map_err(|e| io(&e))?;
        Ok(())
    }

    /// Reads a Parquet file written by `write_parquet` (or any file with supported column types).
    pub fn read_parquet(path: &Path) -> Result<Table, TableError> {
        let io = |e: &dyn std::fmt::Display| TableError::Io { path: path.into(), reason: e.to_string() };
        let file = File::open(path).map_err(|e| io(&e))?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| io(&e))?;
        let schema = builder.schema().clone();
        let mut columns = Vec::new();
        for f in schema.fields() {
            let data = ColumnData::empty_like(f.data_type()).ok_or_else(|| TableError::Column {
                path: path.into(),
                column: f.name().clone(),
                reason: format!("has unsupported type {}", f.data_type()),
            })?;
            columns.push(Column { name: f.name().clone(), data });
        }
        for batch in builder.build().map_err(|e| io(&e))? {
            let batch = batch.map_err(|e| io(&e))?;
            for (c, a) in columns.iter_mut().zip(batch.columns()) {
                c.data.append_arrow(a.as_ref()).ok_or_else(|| TableError::Column {
                    path: path.into(),
                    column: c.name.clone(),
                    reason: "changed type between row groups".into(),
                })?;
            }
        }
        Ok(Table { columns, source: path.into() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_identical_bytes() {
        let dir = std::env::temp_dir().join(format!("table-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = Table::new()
            .i64("sim_id", vec![0, 0, 1])
            .str("object_id", vec!["a".into(), "a".into(), "b".into()])
            .f64("x", vec![0.0, 0.5, -1.25])
            .bool("perturbed", vec![false, true, false]);
        let (p1, p2) = (dir.join("a.parquet"), dir.join("b.parquet"));
        t.write_parquet(&p1).unwrap();
        t.write_parquet(&p2).unwrap();
        assert_eq!(std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
        let back = Table::read_parquet(&p1).unwrap();
        assert_eq!(back.get_f64("x").unwrap(), &[0.0, 0.5, -1.25]);
        assert_eq!(back.get_str("object_id").unwrap()[2], "b");
        assert_eq!(back.get_bool("perturbed").unwrap(), &[false, true, false]);
        assert!(back.get_f64("missing").is_err());
        assert!(back.get_f64("sim_id").is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
