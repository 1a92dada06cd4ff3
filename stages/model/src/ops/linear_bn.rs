//! A linear layer without bias, batch norm and (optionally) ReLU as one op, channels-first:
//! (K, N) → (C, N). As separate candle ops, every pre-activation gradient is allocated, zeroed
//! and added into a fresh buffer, and the layout of the transposed products is left to candle;
//! here the pre-activation z = Wᵀh and its gradient stay inside the op, and the three products
//! (forward, dW = h dzᵀ, dh = W dz) run on strided views with the batch-norm kernel between them.

use std::sync::{Arc, Mutex};

use candle_core::backend::BackendStorage;
use candle_core::{CpuStorage, CustomOp3, Device, Layout, Result, Shape, Tensor, WithDType};

use super::batch_norm::{BatchNormParams, Norm, Stats};
use super::bn_relu::{self, Rows};
use super::dtype::by_dtype;
use super::gemm::{matmul, Mat};
use super::{linear_bn_gradients, slice, use_custom, with_all, Gradients};

#[derive(Default, Clone)]
struct Saved {
    /// The pre-activation z = Wᵀh, (C, N), kept for the backward (training only).
    z: Option<Tensor>,
    stats: Stats,
}

struct LinearBn {
    norm: Norm,
    /// `Some` = inference with these statistics; `None` = batch statistics.
    fixed: Option<Stats>,
    saved: Arc<Mutex<Saved>>,
}

/// One layer's operands: its input h (K, N), kernel W (K, C) and [γ; β] (2C).
#[derive(Clone, Copy)]
pub(crate) struct Operands<'a, T> {
    pub h: &'a [T],
    pub w: &'a [T],
    pub gb: &'a [T],
}

/// The layer's forward on slices, (K, N) → (C, N): (z = Wᵀh, the normalised output, the batch
/// statistics, or `fixed` ones).
pub(crate) fn forward_slices<T: WithDType>(
    op: Operands<'_, T>,
    (k, n, c): (usize, usize, usize),
    norm: Norm,
    fixed: Option<&Stats>,
) -> (Vec<T>, Vec<T>, Stats) {
    let Operands { h, w, gb } = op;
    let mut z = vec![T::zero(); c * n];
    matmul(&mut z, n, Mat::rows(w, k, c, c).t(), Mat::rows(h, k, n, n), false, true);
    let (g, b) = gb.split_at(c);
    let (y, stats) = bn_relu::forward(&z, g, b, n, norm, fixed);
    (z, y, stats)
}

/// The layer's backward on slices, from its operands, the batch norm's rows (the saved z as its
/// input, the output y and the output's gradient) and statistics: (dh, dW, [dγ; dβ]), dh skipped
/// when `with_dh` is false.
pub(crate) fn backward_slices<T: WithDType>(
    op: Operands<'_, T>,
    rows: Rows<'_, T>,
    (k, n, c): (usize, usize, usize),
    stats: &Stats,
    norm: Norm,
    with_dh: bool,
) -> (Option<Vec<T>>, Vec<T>, Vec<T>) {
    let Operands { h, w, gb } = op;
    let (dz, dg, db) = bn_relu::backward(rows, &gb[..c], n, stats, norm);
    let dzm = Mat::rows(&dz, c, n, n);
    let mut dw = vec![T::zero(); k * c];
    matmul(&mut dw, c, Mat::rows(h, k, n, n), dzm.t(), false, true);
    let dh = with_dh.then(|| {
        let mut dh = vec![T::zero(); k * n];
        matmul(&mut dh, n, Mat::rows(w, k, c, c), dzm, false, true);
        dh
    });
    (dh, dw, [dg, db].concat())
}

impl CustomOp3 for LinearBn {
    fn name(&self) -> &'static str {
        "linear-batch-norm"
    }

    fn cpu_fwd(
        &self,
        sh: &CpuStorage,
        lh: &Layout,
        sw: &CpuStorage,
        lw: &Layout,
        sgb: &CpuStorage,
        lgb: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let (k, n) = lh.shape().dims2()?;
        let (kw, c) = lw.shape().dims2()?;
        if kw != k || lgb.shape().dims2()? != (2, c) {
            candle_core::bail!("linear-batch-norm: input {:?}, kernel {:?}, γβ {:?}", lh.shape(), lw.shape(), lgb.shape());
        }
        by_dtype!(self.name(), sh.dtype(), T => {
            let op = Operands { h: slice::<T>(sh, lh)?, w: slice(sw, lw)?, gb: slice(sgb, lgb)? };
            let (z, y, stats) = forward_slices(op, (k, n, c), self.norm, self.fixed.as_ref());
            let z = if self.fixed.is_none() { Some(Tensor::from_vec(z, (c, n), &Device::Cpu)?) } else { None };
            *self.saved.lock().expect("saved lock") = Saved { z, stats };
            Ok((T::to_cpu_storage_owned(y), Shape::from((c, n))))
        })
    }

    fn bwd(&self, h: &Tensor, w: &Tensor, gb: &Tensor, y: &Tensor, dy: &Tensor) -> Result<Gradients> {
        let s = self.saved.lock().expect("saved lock").clone();
        let Some(z) = &s.z else {
            candle_core::bail!("linear-batch-norm: no backward with fixed statistics");
        };
        let (k, n) = h.dims2()?;
        let c = w.dim(1)?;
        by_dtype!(self.name(), h.dtype(), T => {
            let (dh, dw, dgb) = with_all::<T, _>(&[z, gb, y, dy, h, w], |t| {
                let &[z, gb, y, dy, h, w] = t else { unreachable!("six tensors") };
                backward_slices(Operands { h, w, gb }, Rows { x: z, y, dy }, (k, n, c), &s.stats, self.norm, true)
            })?;
            linear_bn_gradients(dh.expect("asked for"), dw, dgb, (k, n, c), h)
        })
    }
}

/// Training mode: h (K, N), kernel w (K, C) and the batch norm's γ, β (C) → the normalised (and
/// ReLU'd) output (C, N), with the batch mean and (biased) variance of z = Wᵀh per channel
/// (detached).
pub fn train(h: &Tensor, w: &Tensor, bn: BatchNormParams<'_>, relu: bool) -> Result<(Tensor, Tensor, Tensor)> {
    if !use_custom(h) {
        return plain(h, w, bn, relu);
    }
    let saved = Arc::new(Mutex::new(Saved::default()));
    let op = LinearBn { norm: Norm { eps: bn.eps, relu }, fixed: None, saved: saved.clone() };
    let y = h.contiguous()?.apply_op3(&w.contiguous()?, &bn.gamma_beta()?, op)?;
    let (mean, var) = saved.lock().expect("saved lock").stats.to_tensors(h)?;
    Ok((y, mean, var))
}

/// Inference with the running statistics `mean`, `var` (C): no backward.
pub fn eval(h: &Tensor, w: &Tensor, bn: BatchNormParams<'_>, mean: &Tensor, var: &Tensor, relu: bool) -> Result<Tensor> {
    if !use_custom(h) {
        return bn_relu::batch_norm_eval(&w.t()?.matmul(h)?, bn, mean, var, relu);
    }
    let op = LinearBn { norm: Norm { eps: bn.eps, relu }, fixed: Some(Stats::from_tensors(mean, var)?), saved: Arc::default() };
    h.contiguous()?.apply_op3_no_bwd(&w.detach().contiguous()?, &bn.gamma_beta()?.detach(), &op)
}

/// The same with plain candle ops (reference and non-CPU path).
pub fn plain(h: &Tensor, w: &Tensor, bn: BatchNormParams<'_>, relu: bool) -> Result<(Tensor, Tensor, Tensor)> {
    bn_relu::plain(&w.t()?.matmul(h)?, bn, relu)
}
