//! PointNet's whole per-point trunk — the shared layers (linear + batch norm + ReLU at every
//! point) and the pooled feature layer (`feature_max`) — as one op: clouds (3, G·P) → features
//! (C, G). As a chain of ops, candle would allocate, zero and add a gradient buffer for every
//! (C, G·P) activation between them; inside one op each layer's gradient is written once and
//! handed straight to the layer below, and the clouds (which need none) get no gradient at all.

use std::sync::{Arc, Mutex};

use candle_core::{CpuStorage, CustomOp3, DType, Device, Layout, Result, Shape, Tensor, WithDType};

use super::bn_relu::Stats;
use super::feature_max::{self, Dims};
use super::linear_bn;
use super::{slice, stat_tensor, tensor, use_custom, with_all, with_data};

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
        for l in 0..last {
            let (k, c) = (self.widths[l], self.widths[l + 1]);
            let (wl, gbl) = (&w[wo[l]..wo[l + 1]], &gb[go[l]..go[l + 1]]);
            let fixed = self.fixed.as_ref().map(|f| &f[l]);
            let layer = |h: &[T]| linear_bn::forward_slices(h, wl, gbl, (k, n, c), self.eps, true, fixed);
            let (z, a, stats) = match layers.last() {
                None => layer(x),
                Some(below) => with_data::<T, _>(&below.a, layer)?,
            };
            let z = if fixed.is_none() { Some(Tensor::from_vec(z, (c, n), &dev)?) } else { None };
            layers.push(Layer { z, a: Tensor::from_vec(a, (c, n), &dev)?, stats });
        }
        let d = Dims { k: self.widths[last], n, c: self.widths[last + 1], p: self.group };
        let fixed = self.fixed.as_ref().map(|f| (f[last].mean.clone(), f[last].var.clone()));
        let (wf, gbf) = (&w[wo[last]..], &gb[go[last]..]);
        let (y, feature) = match layers.last() {
            None => feature_max::forward(x, wf, gbf, d, self.eps, fixed.as_ref())?,
            Some(below) => with_data::<T, _>(&below.a, |a| feature_max::forward(a, wf, gbf, d, self.eps, fixed.as_ref()))??,
        };
        Ok((y, Saved { layers, feature }))
    }

    #[allow(clippy::too_many_arguments)]
    fn backward<T: WithDType>(&self, x: &[T], w: &[T], gb: &[T], y: &[T], dy: &[T], s: &Saved, n: usize) -> Result<(Vec<T>, Vec<T>)> {
        let (wo, go) = self.offsets();
        let last = self.widths.len() - 2;
        let (mut dw, mut dgb) = (vec![T::zero(); w.len()], vec![T::zero(); gb.len()]);
        let (Some(hc), Some(gram_w)) = (&s.feature.hc, &s.feature.gram_w) else {
            candle_core::bail!("point trunk: no backward with fixed statistics");
        };
        let d = Dims { k: self.widths[last], n, c: self.widths[last + 1], p: self.group };
        let (mut da, dwf, dgbf) = with_all::<T, _>(&[hc, gram_w], |t| {
            feature_max::backward(t[0], t[1], &w[wo[last]..], &gb[go[last]..], y, dy, &s.feature, self.eps, d)
        })?;
        dw[wo[last]..].copy_from_slice(&dwf);
        dgb[go[last]..].copy_from_slice(&dgbf);
        for l in (0..last).rev() {
            let (k, c) = (self.widths[l], self.widths[l + 1]);
            let layer = &s.layers[l];
            let z = layer.z.as_ref().expect("training forward saves z");
            let (wl, gbl) = (&w[wo[l]..wo[l + 1]], &gb[go[l]..go[l + 1]]);
            // The layer's input is the layer below's output, or the clouds (which need no gradient).
            let back = |h: &[T]| {
                with_all::<T, _>(&[z, &layer.a], |t| {
                    linear_bn::backward_slices((h, wl, gbl), (t[0], t[1], &da), (k, n, c), &layer.stats, self.eps, true, l > 0)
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
        macro_rules! run {
            ($t:ty, $wrap:path) => {{
                let (y, s) = self.forward::<$t>(slice(sx, lx)?, slice(sw, lw)?, slice(sgb, lgb)?, n)?;
                *self.saved.lock().expect("saved lock") = s;
                Ok(($wrap(y), Shape::from((c, n / p))))
            }};
        }
        match sx {
            CpuStorage::F32(_) => run!(f32, CpuStorage::F32),
            CpuStorage::F64(_) => run!(f64, CpuStorage::F64),
            _ => candle_core::bail!("point trunk: only f32 and f64"),
        }
    }

    fn bwd(&self, x: &Tensor, w: &Tensor, gb: &Tensor, y: &Tensor, dy: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let s = self.saved.lock().expect("saved lock").clone();
        let n = x.dim(1)?;
        macro_rules! run {
            ($t:ty) => {{
                let (dw, dgb) = with_all::<$t, _>(&[x, w, gb, y, dy], |t| {
                    let &[x, w, gb, y, dy] = t else { unreachable!("five tensors") };
                    self.backward(x, w, gb, y, dy, &s, n)
                })??;
                (tensor(dw, w.dims(), w)?, tensor(dgb, gb.dims(), gb)?)
            }};
        }
        let (dw, dgb) = match x.dtype() {
            DType::F32 => run!(f32),
            DType::F64 => run!(f64),
            _ => candle_core::bail!("point trunk: only f32 and f64"),
        };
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
pub fn trunk(x: &Tensor, layers: &[TrunkLayer<'_>], eps: f64, group: usize, running: Option<&[(Tensor, Tensor)]>) -> Result<(Tensor, Vec<(Tensor, Tensor)>)> {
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
    let fixed = running
        .map(|r| {
            r.iter()
                .map(|(m, v)| Ok(Stats { mean: m.to_dtype(DType::F64)?.to_vec1()?, var: v.to_dtype(DType::F64)?.to_vec1()? }))
                .collect::<Result<Vec<_>>>()
        })
        .transpose()?;
    let inference = fixed.is_some();
    let saved = Arc::new(Mutex::new(Saved::default()));
    let op = PointTrunk { widths, eps, group, fixed, saved: saved.clone() };
    let x = x.contiguous()?;
    if inference {
        return Ok((x.apply_op3_no_bwd(&w.detach(), &gb.detach(), &op)?, Vec::new()));
    }
    let y = x.apply_op3(&w, &gb, op)?;
    let s = saved.lock().expect("saved lock").clone();
    let to = |mean: &[f64], var: &[f64]| Ok((stat_tensor(mean, &x)?, stat_tensor(var, &x)?));
    let mut stats = s.layers.iter().map(|l| to(&l.stats.mean, &l.stats.var)).collect::<Result<Vec<_>>>()?;
    stats.push(to(&s.feature.mean, &s.feature.var)?);
    Ok((y, stats))
}

/// The same as the chain of per-layer ops (the reference the trunk is checked against, and the
/// non-CPU path).
pub fn plain(x: &Tensor, layers: &[TrunkLayer<'_>], eps: f64, group: usize, running: Option<&[(Tensor, Tensor)]>) -> Result<(Tensor, Vec<(Tensor, Tensor)>)> {
    let last = layers.len() - 1;
    let mut h = x.clone();
    let mut stats = Vec::new();
    for (l, layer) in layers.iter().enumerate() {
        let (k, g, b) = (layer.kernel, layer.gamma, layer.beta);
        h = match (running, l == last) {
            (Some(r), false) => super::linear_bn::eval(&h, k, g, b, &r[l].0, &r[l].1, eps, true)?,
            (Some(r), true) => feature_max::eval(&h, k, g, b, &r[l].0, &r[l].1, eps, group)?,
            (None, last) => {
                let (y, m, v) = if last { feature_max::train(&h, k, g, b, eps, group)? } else { super::linear_bn::train(&h, k, g, b, eps, true)? };
                stats.push((m, v));
                y
            }
        };
    }
    Ok((h, stats))
}
