//! A linear layer without bias, batch norm and (optionally) ReLU as one op, channels-first:
//! (K, N) → (C, N). As separate candle ops, every pre-activation gradient is allocated, zeroed
//! and added into a fresh buffer, and the layout of the transposed products is left to candle;
//! here the pre-activation z = Wᵀh and its gradient stay inside the op, and the three products
//! (forward, dW = h dzᵀ, dh = W dz) run on strided views with the batch-norm kernel between them.

use std::sync::{Arc, Mutex};

use candle_core::{CpuStorage, CustomOp3, DType, Device, Layout, Result, Shape, Tensor, WithDType};

use super::bn_relu::{self, Stats};
use super::gemm::{matmul, Mat};
use super::{slice, stat_tensor, tensor, use_custom, with_all};

#[derive(Default, Clone)]
struct Saved {
    /// The pre-activation z = Wᵀh, (C, N), kept for the backward (training only).
    z: Option<Tensor>,
    stats: Stats,
}

struct LinearBn {
    eps: f64,
    relu: bool,
    /// `Some` = inference with these statistics; `None` = batch statistics.
    fixed: Option<Stats>,
    saved: Arc<Mutex<Saved>>,
}

/// The layer's forward on slices, h (K, N) and W (K, C) → (z = Wᵀh, the normalised output, the
/// batch statistics, or `fixed` ones).
#[allow(clippy::too_many_arguments)]
pub(crate) fn forward_slices<T: WithDType>(
    h: &[T],
    w: &[T],
    gb: &[T],
    (k, n, c): (usize, usize, usize),
    eps: f64,
    relu: bool,
    fixed: Option<&Stats>,
) -> (Vec<T>, Vec<T>, Stats) {
    let mut z = vec![T::zero(); c * n];
    matmul(&mut z, n, Mat::rows(w, k, c, c).t(), Mat::rows(h, k, n, n), false, true);
    let (g, b) = gb.split_at(c);
    let (y, stats) = bn_relu::forward(&z, g, b, n, eps, relu, fixed);
    (z, y, stats)
}

/// The layer's backward on slices, from its input h, kernel W, [γ; β], saved z and output y and
/// the output's gradient: (dh, dW, [dγ; dβ]), dh skipped when `with_dh` is false.
#[allow(clippy::too_many_arguments)]
pub(crate) fn backward_slices<T: WithDType>(
    (h, w, gb): (&[T], &[T], &[T]),
    (z, y, dy): (&[T], &[T], &[T]),
    (k, n, c): (usize, usize, usize),
    stats: &Stats,
    eps: f64,
    relu: bool,
    with_dh: bool,
) -> (Option<Vec<T>>, Vec<T>, Vec<T>) {
    let (dz, dg, db) = bn_relu::backward(z, &gb[..c], y, dy, n, stats, eps, relu);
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
        macro_rules! run {
            ($t:ty, $wrap:path) => {{
                let (h, w, gb) = (slice::<$t>(sh, lh)?, slice::<$t>(sw, lw)?, slice::<$t>(sgb, lgb)?);
                let (z, y, stats) = forward_slices(h, w, gb, (k, n, c), self.eps, self.relu, self.fixed.as_ref());
                let z = if self.fixed.is_none() { Some(Tensor::from_vec(z, (c, n), &Device::Cpu)?) } else { None };
                *self.saved.lock().expect("saved lock") = Saved { z, stats };
                Ok(($wrap(y), Shape::from((c, n))))
            }};
        }
        match sh {
            CpuStorage::F32(_) => run!(f32, CpuStorage::F32),
            CpuStorage::F64(_) => run!(f64, CpuStorage::F64),
            _ => candle_core::bail!("linear-batch-norm: only f32 and f64"),
        }
    }

    fn bwd(&self, h: &Tensor, w: &Tensor, gb: &Tensor, y: &Tensor, dy: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let s = self.saved.lock().expect("saved lock").clone();
        let Some(z) = &s.z else {
            candle_core::bail!("linear-batch-norm: no backward with fixed statistics");
        };
        let (k, n) = h.dims2()?;
        let c = w.dim(1)?;
        macro_rules! run {
            ($t:ty) => {{
                let (dh, dw, dgb) = with_all::<$t, _>(&[z, gb, y, dy, h, w], |t| {
                    let &[z, gb, y, dy, h, w] = t else { unreachable!("six tensors") };
                    backward_slices((h, w, gb), (z, y, dy), (k, n, c), &s.stats, self.eps, self.relu, true)
                })?;
                let dh = dh.expect("asked for");
                (tensor(dh, &[k, n], h)?, tensor(dw, &[k, c], h)?, tensor(dgb, &[2, c], h)?)
            }};
        }
        let (dh, dw, dgb) = match h.dtype() {
            DType::F32 => run!(f32),
            DType::F64 => run!(f64),
            _ => candle_core::bail!("linear-batch-norm: only f32 and f64"),
        };
        Ok((Some(dh), Some(dw), Some(dgb)))
    }
}

/// Training mode: h (K, N), kernel w (K, C), gamma, beta (C) → the normalised (and ReLU'd) output
/// (C, N), with the batch mean and (biased) variance of z = Wᵀh per channel (detached).
pub fn train(h: &Tensor, w: &Tensor, gamma: &Tensor, beta: &Tensor, eps: f64, relu: bool) -> Result<(Tensor, Tensor, Tensor)> {
    if !use_custom(h) {
        return plain(h, w, gamma, beta, eps, relu);
    }
    let saved = Arc::new(Mutex::new(Saved::default()));
    let gb = Tensor::stack(&[gamma, beta], 0)?;
    let op = LinearBn { eps, relu, fixed: None, saved: saved.clone() };
    let y = h.contiguous()?.apply_op3(&w.contiguous()?, &gb, op)?;
    let st = saved.lock().expect("saved lock").stats.clone();
    let (mean, var) = (stat_tensor(&st.mean, h)?, stat_tensor(&st.var, h)?);
    Ok((y, mean, var))
}

/// Inference with the running statistics `mean`, `var` (C): no backward.
#[allow(clippy::too_many_arguments)]
pub fn eval(h: &Tensor, w: &Tensor, gamma: &Tensor, beta: &Tensor, mean: &Tensor, var: &Tensor, eps: f64, relu: bool) -> Result<Tensor> {
    if !use_custom(h) {
        return bn_relu::batch_norm_eval(&w.t()?.matmul(h)?, gamma, beta, mean, var, eps, relu);
    }
    let fixed = Stats { mean: mean.to_dtype(DType::F64)?.to_vec1()?, var: var.to_dtype(DType::F64)?.to_vec1()? };
    let op = LinearBn { eps, relu, fixed: Some(fixed), saved: Arc::default() };
    let gb = Tensor::stack(&[gamma.detach(), beta.detach()], 0)?;
    h.contiguous()?.apply_op3_no_bwd(&w.detach().contiguous()?, &gb, &op)
}

/// The same with plain candle ops (reference and non-CPU path).
pub fn plain(h: &Tensor, w: &Tensor, gamma: &Tensor, beta: &Tensor, eps: f64, relu: bool) -> Result<(Tensor, Tensor, Tensor)> {
    bn_relu::plain(&w.t()?.matmul(h)?, gamma, beta, eps, relu)
}
