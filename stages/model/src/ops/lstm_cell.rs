//! The element-wise part of an LSTM step fused into one kernel: from the gate pre-activations
//! (B, 4H) in TensorFlow's order i, j, f, o and the previous cell state (B, H), the output
//! [h | c] (B, 2H). With plain ops this is ~12 small ops per step and layer forward, and more
//! backward; over 15 steps × 3 layers the op overhead dominates the recurrent module.

use candle_core::backend::BackendStorage;
use candle_core::{CpuStorage, CustomOp2, Layout, Result, Shape, Tensor, WithDType};

use super::activation::Activation;
use super::dtype::by_dtype;
use super::{slice, tensor, use_custom, with_all};

struct LstmGatesOp {
    forget_bias: f64,
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// In the tensor's precision with the same activations as the training kernel (`lstm_layer`), so
/// a rollout's steps compute what training computed; the f64 backward is for the gradient checks.
fn forward<T: Activation>(gates: &[T], c: &[T], b: usize, h: usize, fb: f64) -> Vec<T> {
    let mut out = vec![T::zero(); b * 2 * h];
    let mut act = vec![T::zero(); 4 * h];
    for r in 0..b {
        act.copy_from_slice(&gates[r * 4 * h..(r + 1) * 4 * h]);
        let (i, rest) = act.split_at_mut(h);
        let (j, rest) = rest.split_at_mut(h);
        let (f, o) = rest.split_at_mut(h);
        T::sigmoid_in_place(i, T::zero());
        T::tanh_in_place(j);
        T::sigmoid_in_place(f, T::from_f64(fb));
        T::sigmoid_in_place(o, T::zero());
        let (hr, cr) = out[r * 2 * h..(r + 1) * 2 * h].split_at_mut(h);
        for k in 0..h {
            cr[k] = f[k] * c[r * h + k] + i[k] * j[k];
        }
        hr.copy_from_slice(cr);
        T::tanh_in_place(hr);
        for k in 0..h {
            hr[k] = o[k] * hr[k];
        }
    }
    out
}

/// The slices a step's backward reads: gate pre-activations (B, 4H), the previous cell state
/// (B, H), the output [h | c] (B, 2H) and its gradient.
#[derive(Clone, Copy)]
struct BackwardSlices<'a, T> {
    gates: &'a [T],
    c: &'a [T],
    out: &'a [T],
    dout: &'a [T],
}

/// (d gates, d previous cell) for B rows of H units, with the forget gate's bias `fb`.
fn backward<T: WithDType>(t: BackwardSlices<'_, T>, (b, h): (usize, usize), fb: f64) -> (Vec<T>, Vec<T>) {
    let BackwardSlices { gates, c, out, dout } = t;
    let mut dg = vec![T::zero(); b * 4 * h];
    let mut dc = vec![T::zero(); b * h];
    for r in 0..b {
        let gr = &gates[r * 4 * h..(r + 1) * 4 * h];
        for k in 0..h {
            let i = sigmoid(gr[k].to_f64());
            let j = gr[h + k].to_f64().tanh();
            let f = sigmoid(gr[2 * h + k].to_f64() + fb);
            let o = sigmoid(gr[3 * h + k].to_f64());
            let cn = out[r * 2 * h + h + k].to_f64();
            let tc = cn.tanh();
            let dh = dout[r * 2 * h + k].to_f64();
            let dcn = dout[r * 2 * h + h + k].to_f64() + dh * o * (1.0 - tc * tc);
            let dr = &mut dg[r * 4 * h..(r + 1) * 4 * h];
            dr[k] = T::from_f64(dcn * j * i * (1.0 - i));
            dr[h + k] = T::from_f64(dcn * i * (1.0 - j * j));
            dr[2 * h + k] = T::from_f64(dcn * c[r * h + k].to_f64() * f * (1.0 - f));
            dr[3 * h + k] = T::from_f64(dh * tc * o * (1.0 - o));
            dc[r * h + k] = T::from_f64(dcn * f);
        }
    }
    (dg, dc)
}

impl CustomOp2 for LstmGatesOp {
    fn name(&self) -> &'static str {
        "lstm-cell"
    }

    fn cpu_fwd(&self, sg: &CpuStorage, lg: &Layout, sc: &CpuStorage, lc: &Layout) -> Result<(CpuStorage, Shape)> {
        let (b, g4) = lg.shape().dims2()?;
        let h = g4 / 4;
        if lc.shape().dims2()? != (b, h) || g4 != 4 * h {
            candle_core::bail!("lstm-cell: gates {:?} do not fit state {:?}", lg.shape(), lc.shape());
        }
        let shape = Shape::from((b, 2 * h));
        by_dtype!(self.name(), sg.dtype(), T => {
            Ok((T::to_cpu_storage_owned(forward::<T>(slice(sg, lg)?, slice(sc, lc)?, b, h, self.forget_bias)), shape))
        })
    }

    fn bwd(&self, gates: &Tensor, c: &Tensor, out: &Tensor, dout: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>)> {
        let (b, g4) = gates.dims2()?;
        let h = g4 / 4;
        let (dg, dc) = by_dtype!(self.name(), gates.dtype(), T => {
            let (dg, dc) = with_all::<T, _>(&[gates, c, out, dout], |t| {
                let &[gates, c, out, dout] = t else { unreachable!("four tensors") };
                backward(BackwardSlices { gates, c, out, dout }, (b, h), self.forget_bias)
            })?;
            (tensor(dg, &[b, g4], gates)?, tensor(dc, &[b, h], gates)?)
        });
        Ok((Some(dg), Some(dc)))
    }
}

/// One LSTM step's element-wise part: (h, c) from gate pre-activations and the previous cell.
pub fn lstm_cell(gates: &Tensor, c: &Tensor, forget_bias: f64) -> Result<(Tensor, Tensor)> {
    let h = c.dim(1)?;
    if !use_custom(gates) {
        return plain(gates, c, forget_bias);
    }
    let out = gates.contiguous()?.apply_op2(&c.contiguous()?, LstmGatesOp { forget_bias })?;
    Ok((out.narrow(1, 0, h)?, out.narrow(1, h, h)?))
}

/// The same with plain candle ops.
pub fn plain(gates: &Tensor, c: &Tensor, forget_bias: f64) -> Result<(Tensor, Tensor)> {
    let h = c.dim(1)?;
    let i = candle_nn::ops::sigmoid(&gates.narrow(1, 0, h)?)?;
    let j = gates.narrow(1, h, h)?.tanh()?;
    let f = candle_nn::ops::sigmoid(&(gates.narrow(1, 2 * h, h)? + forget_bias)?)?;
    let o = candle_nn::ops::sigmoid(&gates.narrow(1, 3 * h, h)?)?;
    let cn = ((f * c)? + (i * j)?)?;
    let hn = (o * cn.tanh()?)?;
    Ok((hn, cn))
}
