//! Batch norm's per-channel arithmetic, shared by the fused kernels: the batch statistics, the
//! coefficients that normalise a channel, and those its backward derives from two reductions.
//!
//! The kernels differ in how they reduce (over every element, or only at the points a max pool
//! picked) but not in what they make of the sums; that part lives here once, in one operation
//! order, so that every kernel rounds the same way it always has.

use candle_core::{DType, Result, Tensor, WithDType};

use super::gemm::sum_f64;

/// Per-channel batch statistics of one forward pass (mean and biased variance), or the running
/// ones an inference call normalises with.
#[derive(Default, Clone)]
pub(crate) struct Stats {
    pub mean: Vec<f64>,
    pub var: Vec<f64>,
}

impl Stats {
    /// Running statistics (C) as the kernels read them, in f64.
    pub fn from_tensors(mean: &Tensor, var: &Tensor) -> Result<Stats> {
        Ok(Stats { mean: mean.to_dtype(DType::F64)?.to_vec1()?, var: var.to_dtype(DType::F64)?.to_vec1()? })
    }

    /// (mean, var) as (C) tensors on `like`'s device and dtype, detached (for the running
    /// statistics).
    pub fn to_tensors(&self, like: &Tensor) -> Result<(Tensor, Tensor)> {
        let t = |v: &[f64]| Tensor::from_vec(v.to_vec(), v.len(), like.device())?.to_dtype(like.dtype());
        Ok((t(&self.mean)?, t(&self.var)?))
    }
}

/// A batch norm's learned scale γ and offset β (C) and its ε, as the layer ops take them.
#[derive(Clone, Copy)]
pub struct BatchNormParams<'a> {
    pub gamma: &'a Tensor,
    pub beta: &'a Tensor,
    pub eps: f64,
}

impl BatchNormParams<'_> {
    /// [γ; β] stacked (2, C): the kernels take both as one operand, so that one custom op
    /// returns both gradients.
    pub fn gamma_beta(&self) -> Result<Tensor> {
        Tensor::stack(&[self.gamma, self.beta], 0)
    }
}

/// How a slice kernel normalises: with ε, and with a ReLU after it or not.
#[derive(Clone, Copy)]
pub(crate) struct Norm {
    pub eps: f64,
    pub relu: bool,
}

/// 1/√(σ² + ε).
#[inline(always)]
pub(crate) fn inv_std(var: f64, eps: f64) -> f64 {
    1.0 / (var + eps).sqrt()
}

/// Σ (x − μ)² in f64, with independent partial sums so the loop vectorises.
#[inline(always)]
fn sum_sq_dev<T: WithDType>(x: &[T], mu: f64) -> f64 {
    let (chunks, tail) = x.as_chunks::<8>();
    let mut acc = [0f64; 8];
    for ch in chunks {
        for (a, v) in acc.iter_mut().zip(ch) {
            *a += (v.to_f64() - mu).powi(2);
        }
    }
    acc.iter().sum::<f64>() + tail.iter().map(|v| (v.to_f64() - mu).powi(2)).sum::<f64>()
}

/// The mean and biased variance of one channel's `n` values `x`, in two passes (the variance
/// about the mean, not E[x²] − μ², which cancels).
#[inline(always)]
pub(crate) fn channel_stats<T: WithDType>(x: &[T], n: usize) -> (f64, f64) {
    let mu = sum_f64(x) / n as f64;
    (mu, sum_sq_dev(x, mu) / n as f64)
}

/// The affine map batch norm applies to one channel, y = x·scale + shift: scale = γ·inv,
/// shift = β − μ·scale, with inv = 1/√(σ² + ε).
#[inline(always)]
pub(crate) fn affine(gamma: f64, beta: f64, mean: f64, var: f64, eps: f64) -> (f64, f64) {
    let scale = gamma * inv_std(var, eps);
    (scale, beta - mean * scale)
}

/// One channel's backward reductions over the gradient dz reaching the normalised values x̂:
/// Σ dz (which is dβ) and Σ dz·x̂ (which is dγ).
#[derive(Clone, Copy)]
pub(crate) struct Sums {
    pub dz: f64,
    pub dz_xhat: f64,
}

/// The input gradient of one channel as an affine form in its pieces,
/// dx = γ·inv/N · (N·dz − Σdz − x̂·Σ(dz·x̂)) = k·dz + a·(x − μ) + c, with inv = 1/√(σ² + ε).
#[derive(Clone, Copy)]
pub(crate) struct Coefficients {
    /// γ·inv.
    pub k: f64,
    /// −k·inv·Σ(dz·x̂)/N.
    pub a: f64,
    /// −k·Σdz/N.
    pub c: f64,
}

/// The coefficients of dx from γ, inv = 1/√(σ² + ε), the channel's sums and its N values.
#[inline(always)]
pub(crate) fn coefficients(gamma: f64, inv: f64, sums: Sums, n: f64) -> Coefficients {
    let k = gamma * inv;
    Coefficients { k, a: -k * inv * sums.dz_xhat / n, c: -k * sums.dz / n }
}
