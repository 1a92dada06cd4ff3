//! Max over consecutive groups of the last dimension with plain candle ops: (C, G·P) → (C, G),
//! the PointNet pool over each cloud's P points — the reference for the fused kernels and the
//! non-CPU path.

use candle_core::{Result, Tensor};

/// The max over each group of `group` columns of `x` (C, G·group).
pub fn plain(x: &Tensor, group: usize) -> Result<Tensor> {
    let (c, n) = x.dims2()?;
    x.reshape((c, n / group, group))?.max(2)
}
