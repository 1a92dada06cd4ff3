//! The loss curve: one row per step (training loss, validation loss where computed, learning
//! rate), written as `loss.parquet`.

use std::path::Path;

use serde::{Deserialize, Serialize};
use stage_api::{StageError, Table};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LossRow {
    /// 1-based: the row is written after this many updates.
    pub step: usize,
    pub loss: f64,
    /// `None` where no validation was run (NaN in the table).
    pub val_loss: Option<f64>,
    pub lr: f64,
}

pub fn write_parquet(rows: &[LossRow], path: &Path) -> Result<(), StageError> {
    Table::new()
        .i64("step", rows.iter().map(|r| r.step as i64).collect())
        .f64("loss", rows.iter().map(|r| r.loss).collect())
        .f64("val_loss", rows.iter().map(|r| r.val_loss.unwrap_or(f64::NAN)).collect())
        .f64("lr", rows.iter().map(|r| r.lr).collect())
        .write_parquet(path)?;
    Ok(())
}

/// Reads a table written by `write_parquet` (exact: the values round-trip bit for bit).
pub fn read_parquet(path: &Path) -> Result<Vec<LossRow>, StageError> {
    let t = Table::read_parquet(path)?;
    let (step, loss, val, lr) = (t.get_i64("step")?, t.get_f64("loss")?, t.get_f64("val_loss")?, t.get_f64("lr")?);
    Ok((0..t.rows())
        .map(|i| LossRow { step: step[i] as usize, loss: loss[i], val_loss: Some(val[i]).filter(|v| !v.is_nan()), lr: lr[i] })
        .collect())
}
