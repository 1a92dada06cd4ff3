//! Batch norm + ReLU + max over each group of P columns, fused, for PointNet's last per-point
//! layer: (C, G·P) → (C, G). ReLU∘affine is monotone per channel, so the pooled value comes from
//! the group's maximum (γ ≥ 0) or minimum (γ < 0) input and the (C, G·P) activation is never
//! stored; its gradient is non-zero only at the selected points, which makes the backward one
//! dense pass instead of the pool scatter, the ReLU mask and the batch-norm passes over it.

use std::sync::{Arc, Mutex};

use candle_core::{CpuStorage, CustomOp3, DType, Layout, Result, Shape, Tensor, WithDType};
use rayon::prelude::*;

use super::{slice, tensor, use_custom, with_data};

#[derive(Default, Clone)]
struct Saved {
    /// Batch mean and biased variance per channel (training), or the running ones (inference).
    mean: Vec<f64>,
    var: Vec<f64>,
    /// Selected column within its group, per output.
    pick: Vec<u32>,
}

struct BnReluMax {
    eps: f64,
    group: usize,
    /// `Some((mean, var))` = inference with these statistics; `None` = batch statistics.
    fixed: Option<(Vec<f64>, Vec<f64>)>,
    saved: Arc<Mutex<Saved>>,
}

fn forward<T: WithDType>(
    x: &[T],
    g: &[T],
    b: &[T],
    n: usize,
    p: usize,
    eps: f64,
    fixed: Option<&(Vec<f64>, Vec<f64>)>,
) -> (Vec<T>, Saved) {
    let c = g.len();
    let groups = n / p;
    let mut y = vec![T::zero(); c * groups];
    let mut pick = vec![0u32; c * groups];
    let mut mean = vec![0f64; c];
    let mut var = vec![0f64; c];
    y.par_chunks_mut(groups)
        .zip(pick.par_chunks_mut(groups))
        .zip(mean.par_iter_mut().zip(var.par_iter_mut()))
        .enumerate()
        .for_each(|(ch, ((yr, pr), (m, v)))| {
            let xr = &x[ch * n..(ch + 1) * n];
            let (mu, s2) = match fixed {
                Some((fm, fv)) => (fm[ch], fv[ch]),
                None => {
                    let mu = xr.iter().map(|a| a.to_f64()).sum::<f64>() / n as f64;
                    (mu, xr.iter().map(|a| (a.to_f64() - mu).powi(2)).sum::<f64>() / n as f64)
                }
            };
            let scale = g[ch].to_f64() / (s2 + eps).sqrt();
            let shift = b[ch].to_f64() - mu * scale;
            let up = scale >= 0.0;
            for k in 0..groups {
                let grp = &xr[k * p..(k + 1) * p];
                let (mut best, mut at) = (grp[0], 0usize);
                for (i, &v) in grp.iter().enumerate().skip(1) {
                    if (up && v > best) || (!up && v < best) {
                        best = v;
                        at = i;
                    }
                }
                yr[k] = T::from_f64((best.to_f64() * scale + shift).max(0.0));
                pr[k] = at as u32;
            }
            *m = mu;
            *v = s2;
        });
    (y, Saved { mean, var, pick })
}

#[allow(clippy::too_many_arguments)]
fn backward<T: WithDType>(x: &[T], g: &[T], y: &[T], dy: &[T], n: usize, p: usize, s: &Saved, eps: f64) -> (Vec<T>, Vec<T>, Vec<T>) {
    let c = g.len();
    let groups = n / p;
    let mut dx = vec![T::zero(); c * n];
    let mut dg = vec![T::zero(); c];
    let mut db = vec![T::zero(); c];
    dx.par_chunks_mut(n).zip(dg.par_iter_mut().zip(db.par_iter_mut())).enumerate().for_each(|(ch, (dxr, (dgo, dbo)))| {
        let xr = &x[ch * n..(ch + 1) * n];
        let (mu, inv) = (s.mean[ch], 1.0 / (s.var[ch] + eps).sqrt());
        // The normalised output's gradient is dy at each group's selected point where the ReLU
        // passed it, and zero elsewhere.
        let (mut sdz, mut sdzx) = (0f64, 0f64);
        for k in 0..groups {
            if y[ch * groups + k] > T::zero() {
                let d = dy[ch * groups + k].to_f64();
                let at = k * p + s.pick[ch * groups + k] as usize;
                sdz += d;
                sdzx += d * (xr[at].to_f64() - mu) * inv;
            }
        }
        let kk = g[ch].to_f64() * inv;
        let a = -kk * inv * sdzx / n as f64;
        let c0 = -kk * sdz / n as f64 - a * mu;
        let (at, ct) = (T::from_f64(a), T::from_f64(c0));
        for (o, &v) in dxr.iter_mut().zip(xr) {
            *o = v * at + ct;
        }
        for k in 0..groups {
            if y[ch * groups + k] > T::zero() {
                let i = k * p + s.pick[ch * groups + k] as usize;
                dxr[i] += T::from_f64(kk * dy[ch * groups + k].to_f64());
            }
        }
        *dgo = T::from_f64(sdzx);
        *dbo = T::from_f64(sdz);
    });
    (dx, dg, db)
}

impl CustomOp3 for BnReluMax {
    fn name(&self) -> &'static str {
        "batch-norm-relu-max"
    }

    fn cpu_fwd(
        &self,
        sx: &CpuStorage,
        lx: &Layout,
        sg: &CpuStorage,
        lg: &Layout,
        sb: &CpuStorage,
        lb: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let (c, n) = lx.shape().dims2()?;
        let p = self.group;
        if p == 0 || n % p != 0 || lg.shape().elem_count() != c || lb.shape().elem_count() != c {
            candle_core::bail!("batch-norm-relu-max: shapes {:?}, {:?}, {:?} with groups of {p}", lx.shape(), lg.shape(), lb.shape());
        }
        macro_rules! run {
            ($t:ty, $wrap:path) => {{
                let (y, s) = forward::<$t>(slice(sx, lx)?, slice(sg, lg)?, slice(sb, lb)?, n, p, self.eps, self.fixed.as_ref());
                *self.saved.lock().expect("saved lock") = s;
                Ok(($wrap(y), Shape::from((c, n / p))))
            }};
        }
        match sx {
            CpuStorage::F32(_) => run!(f32, CpuStorage::F32),
            CpuStorage::F64(_) => run!(f64, CpuStorage::F64),
            _ => candle_core::bail!("batch-norm-relu-max: only f32 and f64"),
        }
    }

    fn bwd(&self, x: &Tensor, g: &Tensor, _b: &Tensor, y: &Tensor, dy: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        if self.fixed.is_some() {
            candle_core::bail!("batch-norm-relu-max: no backward with fixed statistics");
        }
        let (c, n) = x.dims2()?;
        let s = self.saved.lock().expect("saved lock").clone();
        let p = self.group;
        macro_rules! run {
            ($t:ty) => {{
                let (dx, dg, db) = with_data::<$t, _>(x, |x| {
                    with_data::<$t, _>(g, |g| {
                        with_data::<$t, _>(y, |y| with_data::<$t, _>(dy, |dy| backward(x, g, y, dy, n, p, &s, self.eps)))
                    })
                })????;
                (tensor(dx, &[c, n], x)?, tensor(dg, &[c], x)?, tensor(db, &[c], x)?)
            }};
        }
        let (dx, dg, db) = match x.dtype() {
            DType::F32 => run!(f32),
            DType::F64 => run!(f64),
            _ => candle_core::bail!("batch-norm-relu-max: only f32 and f64"),
        };
        Ok((Some(dx), Some(dg), Some(db)))
    }
}

/// Training mode: pooled output (C, G) and the batch mean and variance (C) for the running
/// statistics.
pub fn train(x: &Tensor, gamma: &Tensor, beta: &Tensor, eps: f64, group: usize) -> Result<(Tensor, Tensor, Tensor)> {
    if !use_custom(x) {
        let (y, m, v) = super::bn_relu::plain(x, gamma, beta, eps, true)?;
        return Ok((super::max_pool::plain(&y, group)?, m, v));
    }
    let saved = Arc::new(Mutex::new(Saved::default()));
    let x = x.contiguous()?;
    let y = x.apply_op3(gamma, beta, BnReluMax { eps, group, fixed: None, saved: saved.clone() })?;
    let s = saved.lock().expect("saved lock").clone();
    let c = s.mean.len();
    let mean = Tensor::from_vec(s.mean, c, x.device())?.to_dtype(x.dtype())?;
    let var = Tensor::from_vec(s.var, c, x.device())?.to_dtype(x.dtype())?;
    Ok((y, mean, var))
}

/// Inference with the running statistics (no backward).
pub fn eval(x: &Tensor, gamma: &Tensor, beta: &Tensor, mean: &Tensor, var: &Tensor, eps: f64, group: usize) -> Result<Tensor> {
    if !use_custom(x) {
        let scale = (gamma / (var + eps)?.sqrt()?)?;
        let shift = (beta - (mean * &scale)?)?;
        let y = x.broadcast_mul(&scale.unsqueeze(1)?)?.broadcast_add(&shift.unsqueeze(1)?)?.relu()?;
        return super::max_pool::plain(&y, group);
    }
    let m = mean.to_dtype(DType::F64)?.to_vec1::<f64>()?;
    let v = var.to_dtype(DType::F64)?.to_vec1::<f64>()?;
    let op = BnReluMax { eps, group, fixed: Some((m, v)), saved: Arc::default() };
    x.contiguous()?.apply_op3_no_bwd(&gamma.detach(), &beta.detach(), &op)
}
