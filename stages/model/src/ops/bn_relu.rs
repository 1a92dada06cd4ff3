//! Batch norm over the last (contiguous) dimension of a channels-first (C, N) buffer, optionally
//! fused with the ReLU that follows it: the slice kernels the fused layer ops run between their
//! products (two passes forward, two backward, parallel over channels), and the plain-op versions
//! they are checked against. candle's own batch norm transposes and copies its input, and the
//! plain backward of normalise + ReLU is several full passes.

use candle_core::{Result, Tensor, WithDType};
use rayon::prelude::*;

use super::batch_norm::{affine, channel_stats, coefficients, inv_std, BatchNormParams, Norm, Stats, Sums};
use super::simd;

/// The (C, N) buffers a backward reads: the layer's input x, its output y and the gradient dy
/// reaching that output.
#[derive(Clone, Copy)]
pub(crate) struct Rows<'a, T> {
    pub x: &'a [T],
    pub y: &'a [T],
    pub dy: &'a [T],
}

/// (Σ dy, Σ dy·(x − μ)) over the elements the ReLU passed (y > 0), or all if not `relu`.
#[inline(always)]
fn masked_sums<T: WithDType>(dy: &[T], x: &[T], y: &[T], relu: bool, mu: f64) -> (f64, f64) {
    let term = |d: T, y: T| if !relu || y > T::zero() { d.to_f64() } else { 0.0 };
    let ((d8, dt), (x8, xt), (y8, yt)) = (dy.as_chunks::<8>(), x.as_chunks::<8>(), y.as_chunks::<8>());
    let (mut s, mut sx) = ([0f64; 8], [0f64; 8]);
    for ((d, xv), yv) in d8.iter().zip(x8).zip(y8) {
        for j in 0..8 {
            let dj = term(d[j], yv[j]);
            s[j] += dj;
            sx[j] += dj * (xv[j].to_f64() - mu);
        }
    }
    let (mut s0, mut sx0) = (s.iter().sum::<f64>(), sx.iter().sum::<f64>());
    for ((&d, &xv), &yv) in dt.iter().zip(xt).zip(yt) {
        let dj = term(d, yv);
        s0 += dj;
        sx0 += dj * (xv.to_f64() - mu);
    }
    (s0, sx0)
}

/// Normalises each channel (row of N values) of `x` with γ `g`, β `b` and the batch's statistics
/// or `fixed` ones: the output and the statistics used.
pub(crate) fn forward<T: WithDType>(x: &[T], g: &[T], b: &[T], n: usize, norm: Norm, fixed: Option<&Stats>) -> (Vec<T>, Stats) {
    let Norm { eps, relu } = norm;
    let c = g.len();
    let mut y = vec![T::zero(); c * n];
    let mut mean = vec![0f64; c];
    let mut var = vec![0f64; c];
    y.par_chunks_mut(n).zip(x.par_chunks(n)).zip(mean.par_iter_mut().zip(var.par_iter_mut())).enumerate().for_each(
        |(ch, ((yr, xr), (m, v)))| {
            simd::dispatch(
                #[inline(always)]
                || {
                    let (mu, s2) = match fixed {
                        Some(f) => (f.mean[ch], f.var[ch]),
                        None => channel_stats(xr, n),
                    };
                    let (scale, shift) = affine(g[ch].to_f64(), b[ch].to_f64(), mu, s2, eps);
                    let (scale, shift) = (T::from_f64(scale), T::from_f64(shift));
                    for (o, &a) in yr.iter_mut().zip(xr) {
                        let z = a * scale + shift;
                        *o = if relu && z < T::zero() { T::zero() } else { z };
                    }
                    *m = mu;
                    *v = s2;
                },
            )
        },
    );
    (y, Stats { mean, var })
}

/// The gradients (dx, dγ, dβ) of `forward` in training mode, with its statistics `st` and γ `g`.
pub(crate) fn backward<T: WithDType>(rows: Rows<'_, T>, g: &[T], n: usize, st: &Stats, norm: Norm) -> (Vec<T>, Vec<T>, Vec<T>) {
    let (Rows { x, y, dy }, Norm { eps, relu }) = (rows, norm);
    let c = g.len();
    let mut dx = vec![T::zero(); c * n];
    let mut dg = vec![T::zero(); c];
    let mut db = vec![T::zero(); c];
    dx.par_chunks_mut(n).zip(dg.par_iter_mut().zip(db.par_iter_mut())).enumerate().for_each(|(ch, (dxr, (dgo, dbo)))| {
        simd::dispatch(
            #[inline(always)]
            || {
                let r = ch * n..(ch + 1) * n;
                let (xr, yr, dyr) = (&x[r.clone()], &y[r.clone()], &dy[r]);
                let mu = st.mean[ch];
                let inv = inv_std(st.var[ch], eps);
                let (sdz, sdzx) = masked_sums(dyr, xr, yr, relu, mu);
                let sums = Sums { dz: sdz, dz_xhat: sdzx * inv };
                // dx = k·dz + a·(x − μ) + c, applied as dz·k + x·a + (c − a·μ).
                let co = coefficients(g[ch].to_f64(), inv, sums, n as f64);
                let c0 = co.c - co.a * mu;
                let (kt, at, ct) = (T::from_f64(co.k), T::from_f64(co.a), T::from_f64(c0));
                for ((o, &d), (&xv, &yv)) in dxr.iter_mut().zip(dyr).zip(xr.iter().zip(yr)) {
                    let dz = if !relu || yv > T::zero() { d } else { T::zero() };
                    *o = dz * kt + xv * at + ct;
                }
                *dgo = T::from_f64(sums.dz_xhat);
                *dbo = T::from_f64(sums.dz);
            },
        )
    });
    (dx, dg, db)
}

/// Inference with the running statistics `mean`, `var` (C), with plain ops (the reference for
/// the fused inference kernels and the non-CPU path).
pub fn batch_norm_eval(x: &Tensor, bn: BatchNormParams<'_>, mean: &Tensor, var: &Tensor, relu: bool) -> Result<Tensor> {
    let scale = (bn.gamma / (var + bn.eps)?.sqrt()?)?;
    let shift = (bn.beta - (mean * &scale)?)?;
    let y = x.broadcast_mul(&scale.unsqueeze(1)?)?.broadcast_add(&shift.unsqueeze(1)?)?;
    if relu {
        y.relu()
    } else {
        Ok(y)
    }
}

/// The same with plain candle ops (reference and non-CPU path).
pub fn plain(x: &Tensor, bn: BatchNormParams<'_>, relu: bool) -> Result<(Tensor, Tensor, Tensor)> {
    let mean = x.mean_keepdim(1)?;
    let xc = x.broadcast_sub(&mean)?;
    let var = xc.sqr()?.mean_keepdim(1)?;
    let inv = (var.clone() + bn.eps)?.sqrt()?.recip()?;
    let y = xc.broadcast_mul(&(inv.broadcast_mul(&bn.gamma.unsqueeze(1)?)?))?.broadcast_add(&bn.beta.unsqueeze(1)?)?;
    let y = if relu { y.relu()? } else { y };
    Ok((y, mean.squeeze(1)?.detach(), var.squeeze(1)?.detach()))
}
