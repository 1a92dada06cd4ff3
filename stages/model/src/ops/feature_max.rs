//! PointNet's last per-point layer — linear (no bias), batch norm, ReLU and the max over each
//! cloud's points — as one op that never forms its (C, N) activation.
//!
//! At the paper's widths this layer (K = 128 → C = 1024 channels at every point) is nine tenths
//! of the encoder's arithmetic, and a plain backward costs twice its forward again. But:
//! - the batch statistics of z = Wᵀh are forms in the input's moments: μ = Wᵀh̄ and
//!   σ² = diag(Wᵀ Σ W), with Σ the K × K covariance of h (K² work per point, not K·C);
//! - the output depends on one point per channel and cloud (ReLU∘affine is monotone), so z is
//!   computed tile by tile (one cloud, 128 channels) and reduced at once to its extreme;
//! - batch norm's gradient with respect to z is k·D + a·(z − μ) + c₀ per channel, with D non-zero
//!   only at the picked points; so dW = h dzᵀ = k·(gathered columns of h) + a·(Σ W)·N and
//!   dh = W dz = (W diag(a) Wᵀ)(h − h̄) + W c₀ + (scattered columns of W): again K² per point.
//!
//! The result is the same function and gradient as linear → batch norm → ReLU → max, to rounding.

use std::sync::{Arc, Mutex};

use candle_core::backend::BackendStorage;
use candle_core::{CpuStorage, CustomOp3, Device, Layout, Result, Shape, Tensor, WithDType};
use rayon::prelude::*;

use super::batch_norm::{coefficients, inv_std, BatchNormParams, Stats, Sums};
use super::dtype::by_dtype;
use super::gemm::{add_transposed, axpy, matmul, sum_f64, transpose, Mat};
use super::{bn_relu, linear_bn_gradients, max_pool, simd, slice, use_custom, with_all, Gradients};

/// Output channels per forward tile: about 2¹⁷ values (channels × P points), at least 512 channels
/// so that the matrix kernel runs on large blocks — measured fastest for P from 64 to 1024.
fn tile_channels(p: usize) -> usize {
    ((1usize << 17) / p.max(1)).clamp(512, 1024)
}

/// What the backward needs from a training forward pass.
#[derive(Default, Clone)]
pub(crate) struct Saved {
    /// The centred input h − h̄, (K, N).
    pub hc: Option<Tensor>,
    /// (h − h̄)(h − h̄)ᵀ W, (K, C).
    pub gram_w: Option<Tensor>,
    /// Batch mean and biased variance per channel.
    pub stats: Stats,
    /// Per (channel, cloud): the picked point within the cloud and z − μ there.
    pick: Vec<u32>,
    centred: Vec<f64>,
}

struct FeatureMax {
    eps: f64,
    group: usize,
    /// `Some` = inference with these statistics; `None` = batch statistics.
    fixed: Option<Stats>,
    saved: Arc<Mutex<Saved>>,
}

/// Sizes of one call: K inputs, N = G·P points, C channels.
#[derive(Clone, Copy)]
pub(crate) struct Dims {
    pub k: usize,
    pub n: usize,
    pub c: usize,
    pub p: usize,
}

impl Dims {
    fn groups(&self) -> usize {
        self.n / self.p
    }
}

/// The first index of the extreme of `row` under `better` (a strict order): the extreme value by
/// a lane-wise fold the compiler vectorises, then its first position.
#[inline(always)]
fn arg_extreme<T: WithDType>(row: &[T], better: impl Fn(T, T) -> bool + Copy) -> usize {
    const LANES: usize = 16;
    let mut lanes = [row[0]; LANES];
    let mut chunks = row.chunks_exact(LANES);
    for ch in &mut chunks {
        for (l, &v) in lanes.iter_mut().zip(ch) {
            *l = if better(v, *l) { v } else { *l };
        }
    }
    let mut best = lanes[0];
    for &v in lanes.iter().skip(1).chain(chunks.remainder()) {
        best = if better(v, best) { v } else { best };
    }
    row.iter().position(|&v| v == best).unwrap_or(0)
}

/// Per (channel, cloud) of `x` (K, N): the point where z = Wᵀx is largest (`scale` ≥ 0) or
/// smallest, and z there; computed tile by tile on the rayon pool.
fn extremes<T: WithDType>(x: &[T], w: &[T], scale: &[f64], d: Dims) -> (Vec<u32>, Vec<f64>) {
    let tile = tile_channels(d.p);
    let (groups, blocks) = (d.groups(), d.c.div_ceil(tile));
    let tiles: Vec<(Vec<u32>, Vec<f64>)> = (0..groups * blocks)
        .into_par_iter()
        .map_init(
            || vec![T::zero(); tile.min(d.c) * d.p],
            |buf, item| {
                let (g, b) = (item / blocks, item % blocks);
                let (c0, cn) = (b * tile, tile.min(d.c - b * tile));
                let tile = &mut buf[..cn * d.p];
                let wt = Mat { data: &w[c0..], rows: cn, cols: d.k, rs: 1, cs: d.c };
                let xg = Mat { data: &x[g * d.p..], rows: d.k, cols: d.p, rs: d.n, cs: 1 };
                matmul(tile, d.p, wt, xg, false, false);
                simd::dispatch(
                    #[inline(always)]
                    || {
                        tile.chunks(d.p)
                            .enumerate()
                            .map(
                                #[inline(always)]
                                |(j, row)| {
                                    let at =
                                        if scale[c0 + j] >= 0.0 { arg_extreme(row, |a, b| a > b) } else { arg_extreme(row, |a, b| a < b) };
                                    (at as u32, row[at].to_f64())
                                },
                            )
                            .unzip()
                    },
                )
            },
        )
        .collect();
    // Tiles are (cloud, channel block); the outputs are laid out (channel, cloud).
    let (mut pick, mut value) = (vec![0u32; d.c * groups], vec![0f64; d.c * groups]);
    for (item, (tp, tv)) in tiles.into_iter().enumerate() {
        let (g, c0) = (item / blocks, (item % blocks) * tile);
        for (j, (p, v)) in tp.into_iter().zip(tv).enumerate() {
            pick[(c0 + j) * groups + g] = p;
            value[(c0 + j) * groups + g] = v;
        }
    }
    (pick, value)
}

/// Training-mode statistics: h − h̄, (h − h̄)(h − h̄)ᵀW, and per channel μ and σ².
#[allow(clippy::type_complexity)]
fn moments<T: WithDType>(h: &[T], w: &[T], d: Dims) -> (Vec<T>, Vec<T>, Vec<f64>, Vec<f64>) {
    let hbar: Vec<f64> = h.par_chunks(d.n).map(|r| sum_f64(r) / d.n as f64).collect();
    let mut hc = vec![T::zero(); d.k * d.n];
    hc.par_chunks_mut(d.n).zip(h.par_chunks(d.n)).zip(hbar.par_iter()).for_each(|((o, r), &m)| {
        let m = T::from_f64(m);
        simd::dispatch(
            #[inline(always)]
            || o.iter_mut().zip(r).for_each(|(o, &v)| *o = v - m),
        );
    });
    let mut gram = vec![T::zero(); d.k * d.k];
    let hcm = Mat::rows(&hc, d.k, d.n, d.n);
    matmul(&mut gram, d.k, hcm, hcm.t(), false, true);
    let mut gram_w = vec![T::zero(); d.k * d.c];
    matmul(&mut gram_w, d.c, Mat::rows(&gram, d.k, d.k, d.k), Mat::rows(w, d.k, d.c, d.c), false, true);
    let (mut mean, mut var) = (vec![0f64; d.c], vec![0f64; d.c]);
    for r in 0..d.k {
        let (wr, gr) = (&w[r * d.c..(r + 1) * d.c], &gram_w[r * d.c..(r + 1) * d.c]);
        for ch in 0..d.c {
            mean[ch] += wr[ch].to_f64() * hbar[r];
            var[ch] += wr[ch].to_f64() * gr[ch].to_f64();
        }
    }
    var.iter_mut().for_each(|v| *v = v.max(0.0) / d.n as f64);
    (hc, gram_w, mean, var)
}

/// The forward on slices: `h` (K, N), `w` (K, C), `gb` [γ; β] (2C) → pooled (C, G) and what the
/// backward needs; with `fixed` statistics (inference) nothing is saved for a backward.
pub(crate) fn forward<T: WithDType>(h: &[T], w: &[T], gb: &[T], d: Dims, eps: f64, fixed: Option<&Stats>) -> Result<(Vec<T>, Saved)> {
    let (gamma, beta) = gb.split_at(d.c);
    let (hc, gram_w, mean, var) = match fixed {
        None => {
            let (hc, gw, m, v) = moments(h, w, d);
            (Some(hc), Some(gw), m, v)
        }
        Some(f) => (None, None, f.mean.clone(), f.var.clone()),
    };
    // γ/√(σ² + ε) in one division, not `batch_norm::affine`'s γ·(1/√(σ² + ε)), which rounds
    // twice: the pooled features keep the rounding they were trained with.
    let scale: Vec<f64> = (0..d.c).map(|ch| gamma[ch].to_f64() / (var[ch] + eps).sqrt()).collect();
    // Training reduces the centred input, so its values are z − μ; inference the raw one.
    let (pick, value) = extremes(hc.as_deref().unwrap_or(h), w, &scale, d);
    let groups = d.groups();
    let y = (0..d.c * groups)
        .map(|i| {
            let ch = i / groups;
            let centred = if hc.is_some() { value[i] } else { value[i] - mean[ch] };
            T::from_f64((centred * scale[ch] + beta[ch].to_f64()).max(0.0))
        })
        .collect();
    let dev = Device::Cpu;
    let saved = Saved {
        hc: hc.map(|v| Tensor::from_vec(v, (d.k, d.n), &dev)).transpose()?,
        gram_w: gram_w.map(|v| Tensor::from_vec(v, (d.k, d.c), &dev)).transpose()?,
        stats: Stats { mean, var },
        pick,
        centred: value,
    };
    Ok((y, saved))
}

/// The slices a backward reads: the saved centred input h − h̄ (K, N) and (h − h̄)(h − h̄)ᵀW
/// (K, C), the kernel W (K, C), [γ; β] (2C), the output y (C, G) and its gradient dy (C, G).
#[derive(Clone, Copy)]
pub(crate) struct BackwardSlices<'a, T> {
    pub hc: &'a [T],
    pub gram_w: &'a [T],
    pub w: &'a [T],
    pub gb: &'a [T],
    pub y: &'a [T],
    pub dy: &'a [T],
}

/// Gradients (dh, dW, [dγ; dβ]) from the output's gradient, with what the forward saved.
pub(crate) fn backward<T: WithDType>(t: BackwardSlices<'_, T>, s: &Saved, eps: f64, d: Dims) -> (Vec<T>, Vec<T>, Vec<T>) {
    let BackwardSlices { hc, gram_w, w, gb, y, dy } = t;
    let groups = d.groups();
    let nf = d.n as f64;
    // D: the gradient at each picked point's normalised value where the ReLU passed it.
    let dd: Vec<f64> = (0..d.c * groups).map(|i| if y[i] > T::zero() { dy[i].to_f64() } else { 0.0 }).collect();
    let (mut kc, mut ac, mut c0) = (vec![0f64; d.c], vec![0f64; d.c], vec![0f64; d.c]);
    let mut dgb = vec![T::zero(); 2 * d.c];
    for ch in 0..d.c {
        let inv = inv_std(s.stats.var[ch], eps);
        let row = ch * groups..(ch + 1) * groups;
        // Only the picked points carry a gradient, and their values are already centred.
        let sums =
            Sums { dz: dd[row.clone()].iter().sum(), dz_xhat: dd[row.clone()].iter().zip(&s.centred[row]).map(|(a, z)| a * z * inv).sum() };
        let co = coefficients(gb[ch].to_f64(), inv, sums, nf);
        (kc[ch], ac[ch], c0[ch]) = (co.k, co.a, co.c);
        dgb[ch] = T::from_f64(sums.dz_xhat);
        dgb[d.c + ch] = T::from_f64(sums.dz);
    }
    let picked = |ch: usize, g: usize| g * d.p + s.pick[ch * groups + g] as usize;

    // dW = k·(h − h̄ at the picks, weighted by D) + a·(h − h̄)(h − h̄)ᵀW. The gather reads whole
    // points, so it runs on the transpose, (N, K).
    let hct = transpose(hc, d.k, d.n);
    let mut gathered = vec![T::zero(); d.c * d.k];
    gathered.par_chunks_mut(d.k).enumerate().for_each(|(ch, out)| {
        simd::dispatch(
            #[inline(always)]
            || {
                for g in 0..groups {
                    let dv = dd[ch * groups + g];
                    if dv != 0.0 {
                        let at = picked(ch, g);
                        axpy(out, T::from_f64(kc[ch] * dv), &hct[at * d.k..(at + 1) * d.k]);
                    }
                }
            },
        )
    });
    let mut dw = transpose(&gathered, d.c, d.k);
    for (i, v) in dw.iter_mut().enumerate() {
        *v += T::from_f64(ac[i % d.c] * gram_w[i].to_f64());
    }
    // dh = (W diag(a) Wᵀ)(h − h̄) + W c₀ + k·D-weighted columns of W at the picks.
    let wa: Vec<T> = w.iter().enumerate().map(|(i, &v)| v * T::from_f64(ac[i % d.c])).collect();
    let mut a = vec![T::zero(); d.k * d.k];
    matmul(&mut a, d.k, Mat::rows(&wa, d.k, d.c, d.c), Mat::rows(w, d.k, d.c, d.c).t(), false, true);
    let mut dh = vec![T::zero(); d.k * d.n];
    matmul(&mut dh, d.n, Mat::rows(&a, d.k, d.k, d.k), Mat::rows(hc, d.k, d.n, d.n), false, true);
    // The scatter, cloud by cloud into points' rows (N, K), then added transposed with W c₀.
    let wk = transpose(w, d.k, d.c);
    let mut scattered = vec![T::zero(); d.n * d.k];
    scattered.par_chunks_mut(d.p * d.k).enumerate().for_each(|(g, out)| {
        simd::dispatch(
            #[inline(always)]
            || {
                for ch in 0..d.c {
                    let dv = dd[ch * groups + g];
                    if dv != 0.0 {
                        let at = s.pick[ch * groups + g] as usize;
                        axpy(&mut out[at * d.k..(at + 1) * d.k], T::from_f64(kc[ch] * dv), &wk[ch * d.k..(ch + 1) * d.k]);
                    }
                }
            },
        )
    });
    let shift: Vec<T> = (0..d.k).map(|r| T::from_f64((0..d.c).map(|ch| w[r * d.c + ch].to_f64() * c0[ch]).sum())).collect();
    add_transposed(&mut dh, &scattered, &shift, d.k, d.n);
    (dh, dw, dgb)
}

impl CustomOp3 for FeatureMax {
    fn name(&self) -> &'static str {
        "linear-batch-norm-relu-max"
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
        let p = self.group;
        if kw != k || lgb.shape().dims2()? != (2, c) || p == 0 || n % p != 0 {
            candle_core::bail!(
                "linear-batch-norm-relu-max: input {:?}, kernel {:?}, γβ {:?}, groups of {p}",
                lh.shape(),
                lw.shape(),
                lgb.shape()
            );
        }
        let d = Dims { k, n, c, p };
        by_dtype!(self.name(), sh.dtype(), T => {
            let (y, s) = forward::<T>(slice(sh, lh)?, slice(sw, lw)?, slice(sgb, lgb)?, d, self.eps, self.fixed.as_ref())?;
            *self.saved.lock().expect("saved lock") = s;
            Ok((T::to_cpu_storage_owned(y), Shape::from((c, n / p))))
        })
    }

    fn bwd(&self, h: &Tensor, w: &Tensor, gb: &Tensor, y: &Tensor, dy: &Tensor) -> Result<Gradients> {
        let s = self.saved.lock().expect("saved lock").clone();
        let (Some(hc), Some(gram_w)) = (&s.hc, &s.gram_w) else {
            candle_core::bail!("linear-batch-norm-relu-max: no backward with fixed statistics");
        };
        let (k, n) = h.dims2()?;
        let c = w.dim(1)?;
        let d = Dims { k, n, c, p: self.group };
        by_dtype!(self.name(), h.dtype(), T => {
            let (dh, dw, dgb) = with_all::<T, _>(&[hc, gram_w, w, gb, y, dy], |t| {
                let &[hc, gram_w, w, gb, y, dy] = t else { unreachable!("six tensors") };
                backward(BackwardSlices { hc, gram_w, w, gb, y, dy }, &s, self.eps, d)
            })?;
            linear_bn_gradients(dh, dw, dgb, (k, n, c), h)
        })
    }
}

/// Training mode: `h` (K, G·P), kernel `w` (K, C) and the batch norm's γ, β (C) → the pooled
/// features (C, G), with the batch mean and (biased) variance of z = Wᵀh per channel (detached,
/// for the running statistics).
pub fn train(h: &Tensor, w: &Tensor, bn: BatchNormParams<'_>, group: usize) -> Result<(Tensor, Tensor, Tensor)> {
    if !use_custom(h) {
        return plain(h, w, bn, group);
    }
    let saved = Arc::new(Mutex::new(Saved::default()));
    let op = FeatureMax { eps: bn.eps, group, fixed: None, saved: saved.clone() };
    let y = h.contiguous()?.apply_op3(&w.contiguous()?, &bn.gamma_beta()?, op)?;
    let (mean, var) = saved.lock().expect("saved lock").stats.to_tensors(h)?;
    Ok((y, mean, var))
}

/// Inference with the running statistics `mean`, `var` (C): no backward.
pub fn eval(h: &Tensor, w: &Tensor, bn: BatchNormParams<'_>, mean: &Tensor, var: &Tensor, group: usize) -> Result<Tensor> {
    if !use_custom(h) {
        let z = w.t()?.matmul(h)?;
        let y = bn_relu::batch_norm_eval(&z, bn, mean, var, true)?;
        return max_pool::plain(&y, group);
    }
    let op = FeatureMax { eps: bn.eps, group, fixed: Some(Stats::from_tensors(mean, var)?), saved: Arc::default() };
    h.contiguous()?.apply_op3_no_bwd(&w.detach().contiguous()?, &bn.gamma_beta()?.detach(), &op)
}

/// The same with plain candle ops: linear, batch norm + ReLU, group max (reference and non-CPU
/// path).
pub fn plain(h: &Tensor, w: &Tensor, bn: BatchNormParams<'_>, group: usize) -> Result<(Tensor, Tensor, Tensor)> {
    let z = w.t()?.matmul(h)?;
    let (y, mean, var) = bn_relu::plain(&z, bn, true)?;
    Ok((max_pool::plain(&y, group)?, mean, var))
}
