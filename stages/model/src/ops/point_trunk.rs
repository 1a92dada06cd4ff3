//! PointNet's whole per-point trunk — the shared layers (linear + batch norm + ReLU at every
//! point) and the pooled feature layer (`feature_max`) — as one op: clouds (3, G·P) → features
//! (C, G). As a chain of ops, candle would allocate, zero and add a gradient buffer for every
//! (C, G·P) activation between them; inside one op each layer's gradient is written once and
//! handed straight to the layer below, and the clouds (which need none) get no gradient at all.

use std::sync::{Arc, Mutex};

use candle_core::backend::BackendStorage;
use candle_core::{CpuStorage, CustomOp3, Device, Layout, Result, Shape, Tensor, WithDType};

use super::batch_norm::{BatchNormParams, Norm, Stats};
use super::bn_relu::Rows;
use super::dtype::by_dtype;
use super::feature_max::{self, Dims};
use super::linear_bn::{self, Operands};
use super::{slice, tensor, use_custom, with_all, with_data};

/// One shared per-point layer's saved pre-activation z, output a and batch statistics.
#[derive(Clone)]
struct Layer {
    z: Option<Tensor>,
    a: Tensor,
    stats: Stats,
}

#[derive(Default, Clone)]
struct Saved {
    layers: Vec<Layer>,
    feature: feature_max::Saved,
}

/// The slices the trunk's backward reads: the clouds (3, N), the packed kernels and [γ; β]s, the
/// features (C, G) and their gradient.
#[derive(Clone, Copy)]
struct BackwardSlices<'a, T> {
    x: &'a [T],
    w: &'a [T],
    gb: &'a [T],
    y: &'a [T],
    dy: &'a [T],
}

struct PointTrunk {
    /// Channels in and out of every layer: 3, the shared widths, then the feature width.
    widths: Vec<usize>,
    eps: f64,
    group: usize,
    /// `Some` = inference with these per-layer statistics (mean, var), the feature layer last.
    fixed: Option<Vec<Stats>>,
    saved: Arc<Mutex<Saved>>,
}

impl PointTrunk {
    /// Offsets of layer l's kernel in the packed kernels and of its [γ; β] in the packed γβ.
    fn offsets(&self) -> (Vec<usize>, Vec<usize>) {
        let (mut w, mut gb) = (vec![0], vec![0]);
        for l in 0..self.widths.len() - 1 {
            w.push(w[l] + self.widths[l] * self.widths[l + 1]);
            gb.push(gb[l] + 2 * self.widths[l + 1]);
        }
        (w, gb)
    }

    fn forward<T: WithDType>(&self, x: &[T], w: &[T], gb: &[T], n: usize) -> Result<(Vec<T>, Saved)> {
        let (wo, go) = self.offsets();
        let last = self.widths.len() - 2;
        let mut layers: Vec<Layer> = Vec::with_capacity(last);
        let dev = Device::Cpu;
        let norm = Norm { eps: self.eps, relu: true };
        for l in 0..last {
            let (k, c) = (self.widths[l], self.widths[l + 1]);
            let (wl, gbl) = (&w[wo[l]..wo[l + 1]], &gb[go[l]..go[l + 1]]);
            let fixed = self.fixed.as_ref().map(|f| &f[l]);
            let layer = |h: &[T]| linear_bn::forward_slices(Operands { h, w: wl, gb: gbl }, (k, n, c), norm, fixed);
            let (z, a, stats) = match layers.last() {
                None => layer(x),
                Some(below) => with_data::<T, _>(&below.a, layer)?,
            };
            let z = if fixed.is_none() { Some(Tensor::from_vec(z, (c, n), &dev)?) } else { None };
            layers.push(Layer { z, a: Tensor::from_vec(a, (c, n), &dev)?, stats });
        }
        let d = Dims { k: self.widths[last], n, c: self.widths[last + 1], p: self.group };
        let fixed = self.fixed.as_ref().map(|f| &f[last]);
        let (wf, gbf) = (&w[wo[last]..], &gb[go[last]..]);
        let (y, feature) = match layers.last() {
            None => feature_max::forward(x, wf, gbf, d, self.eps, fixed)?,
            Some(below) => with_data::<T, _>(&below.a, |a| feature_max::forward(a, wf, gbf, d, self.eps, fixed))??,
        };
        Ok((y, Saved { layers, feature }))
    }

    fn backward<T: WithDType>(&self, t: BackwardSlices<'_, T>, s: &Saved, n: usize) -> Result<(Vec<T>, Vec<T>)> {
        let BackwardSlices { x, w, gb, y, dy } = t;
        let (wo, go) = self.offsets();
        let last = self.widths.len() - 2;
        let (mut dw, mut dgb) = (vec![T::zero(); w.len()], vec![T::zero(); gb.len()]);
        let (Some(hc), Some(gram_w)) = (&s.feature.hc, &s.feature.gram_w) else {
            candle_core::bail!("point trunk: no backward with fixed statistics");
        };
        let d = Dims { k: self.widths[last], n, c: self.widths[last + 1], p: self.group };
        let (mut da, dwf, dgbf) = with_all::<T, _>(&[hc, gram_w], |t| {
            let feature = feature_max::BackwardSlices { hc: t[0], gram_w: t[1], w: &w[wo[last]..], gb: &gb[go[last]..], y, dy };
            feature_max::backward(feature, &s.feature, self.eps, d)
        })?;
        dw[wo[last]..].copy_from_slice(&dwf);
        dgb[go[last]..].copy_from_slice(&dgbf);
        let norm = Norm { eps: self.eps, relu: true };
        for l in (0..last).rev() {
            let (k, c) = (self.widths[l], self.widths[l + 1]);
            let layer = &s.layers[l];
            let z = layer.z.as_ref().expect("training forward saves z");
            let (wl, gbl) = (&w[wo[l]..wo[l + 1]], &gb[go[l]..go[l + 1]]);
            // The layer's input is the layer below's output, or the clouds (which need no gradient).
            let back = |h: &[T]| {
                with_all::<T, _>(&[z, &layer.a], |t| {
                    let (op, rows) = (Operands { h, w: wl, gb: gbl }, Rows { x: t[0], y: t[1], dy: &da });
                    linear_bn::backward_slices(op, rows, (k, n, c), &layer.stats, norm, l > 0)
                })
            };
            let (below, dwl, dgbl) = if l == 0 { back(x)? } else { with_data::<T, _>(&s.layers[l - 1].a, back)?? };
            dw[wo[l]..wo[l + 1]].copy_from_slice(&dwl);
            dgb[go[l]..go[l + 1]].copy_from_slice(&dgbl);
            if let Some(below) = below {
                da = below;
            }
        }
        Ok((dw, dgb))
    }
}

impl CustomOp3 for PointTrunk {
    fn name(&self) -> &'static str {
        "point-trunk"
    }

    fn cpu_fwd(
        &self,
        sx: &CpuStorage,
        lx: &Layout,
        sw: &CpuStorage,
        lw: &Layout,
        sgb: &CpuStorage,
        lgb: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let (k, n) = lx.shape().dims2()?;
        let (wo, go) = self.offsets();
        let c = *self.widths.last().expect("at least one layer");
        let p = self.group;
        if k != self.widths[0]
            || lw.shape().elem_count() != *wo.last().expect("offsets")
            || lgb.shape().elem_count() != *go.last().expect("offsets")
            || p == 0
            || n % p != 0
        {
            candle_core::bail!(
                "point trunk of widths {:?}: clouds {:?}, kernels {:?}, γβ {:?}, groups of {p}",
                self.widths,
                lx.shape(),
                lw.shape(),
                lgb.shape()
            );
        }
        by_dtype!(self.name(), sx.dtype(), T => {
            let (y, s) = self.forward::<T>(slice(sx, lx)?, slice(sw, lw)?, slice(sgb, lgb)?, n)?;
            *self.saved.lock().expect("saved lock") = s;
            Ok((T::to_cpu_storage_owned(y), Shape::from((c, n / p))))
        })
    }

    fn bwd(
        &self,
        x: &Tensor,
        w: &Tensor,
        gb: &Tensor,
        y: &Tensor,
        dy: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let s = self.saved.lock().expect("saved lock").clone();
        let n = x.dim(1)?;
        let (dw, dgb) = by_dtype!(self.name(), x.dtype(), T => {
            let (dw, dgb) = with_all::<T, _>(&[x, w, gb, y, dy], |t| {
                let &[x, w, gb, y, dy] = t else { unreachable!("five tensors") };
                self.backward(BackwardSlices { x, w, gb, y, dy }, &s, n)
            })??;
            (tensor(dw, w.dims(), w)?, tensor(dgb, gb.dims(), gb)?)
        });
        // The clouds are data: no gradient.
        Ok((None, Some(dw), Some(dgb)))
    }
}

/// One layer of the trunk: kernel (K, C) and its batch norm's γ, β (C).
pub struct TrunkLayer<'a> {
    pub kernel: &'a Tensor,
    pub gamma: &'a Tensor,
    pub beta: &'a Tensor,
}

/// Clouds `x` (3, G·P) through `layers` (the last one pooled over each cloud's `group` points)
/// → features (C, G). Training mode (`running` = `None`) also returns every layer's batch mean
/// and variance (detached); inference uses `running`'s per-layer (mean, var).
pub fn trunk(
    x: &Tensor,
    layers: &[TrunkLayer<'_>],
    eps: f64,
    group: usize,
    running: Option<&[(Tensor, Tensor)]>,
) -> Result<(Tensor, Vec<(Tensor, Tensor)>)> {
    if layers.is_empty() {
        candle_core::bail!("point trunk: no layers");
    }
    if !use_custom(x) {
        return plain(x, layers, eps, group, running);
    }
    let mut widths = vec![x.dim(0)?];
    widths.extend(layers.iter().map(|l| l.kernel.dim(1)).collect::<Result<Vec<_>>>()?);
    let w = Tensor::cat(&layers.iter().map(|l| l.kernel.flatten_all()).collect::<Result<Vec<_>>>()?, 0)?;
    let gb = Tensor::cat(&layers.iter().flat_map(|l| [l.gamma.clone(), l.beta.clone()]).collect::<Vec<_>>(), 0)?;
    let fixed = running.map(|r| r.iter().map(|(m, v)| Stats::from_tensors(m, v)).collect::<Result<Vec<_>>>()).transpose()?;
    let inference = fixed.is_some();
    let saved = Arc::new(Mutex::new(Saved::default()));
    let op = PointTrunk { widths, eps, group, fixed, saved: saved.clone() };
    let x = x.contiguous()?;
    if inference {
        return Ok((x.apply_op3_no_bwd(&w.detach(), &gb.detach(), &op)?, Vec::new()));
    }
    let y = x.apply_op3(&w, &gb, op)?;
    let s = saved.lock().expect("saved lock");
    let mut stats = s.layers.iter().map(|l| l.stats.to_tensors(&x)).collect::<Result<Vec<_>>>()?;
    stats.push(s.feature.stats.to_tensors(&x)?);
    Ok((y, stats))
}

/// The same as the chain of per-layer ops (the reference the trunk is checked against, and the
/// non-CPU path).
pub fn plain(
    x: &Tensor,
    layers: &[TrunkLayer<'_>],
    eps: f64,
    group: usize,
    running: Option<&[(Tensor, Tensor)]>,
) -> Result<(Tensor, Vec<(Tensor, Tensor)>)> {
    let last = layers.len() - 1;
    let mut h = x.clone();
    let mut stats = Vec::new();
    for (l, layer) in layers.iter().enumerate() {
        let (k, bn) = (layer.kernel, BatchNormParams { gamma: layer.gamma, beta: layer.beta, eps });
        h = match (running, l == last) {
            (Some(r), false) => linear_bn::eval(&h, k, bn, &r[l].0, &r[l].1, true)?,
            (Some(r), true) => feature_max::eval(&h, k, bn, &r[l].0, &r[l].1, group)?,
            (None, last) => {
                let (y, m, v) = if last { feature_max::train(&h, k, bn, group)? } else { linear_bn::train(&h, k, bn, true)? };
                stats.push((m, v));
                y
            }
        };
    }
    Ok((h, stats))
}
