//! A whole LSTM layer over a window as one kernel: from the input projections of every step
//! (T, B, 4H) and the recurrent kernel (H, 4H), the hidden states (T, B, H), with backprop through
//! time in its backward. Step by step, each LSTM step is a handful of graph nodes (and candle
//! accumulates every node's gradient into a fresh zero tensor); here a step is one matmul forward
//! and one backward, and the kernel's gradient is a single matmul over all steps.

use std::sync::{Arc, Mutex};

use candle_core::backend::BackendStorage;
use candle_core::{CpuStorage, CustomOp2, Layout, Result, Shape, Tensor, WithDType};

use super::activation::Activation;
use super::dtype::by_dtype;
use super::gemm::{matmul, Mat};
use super::simd;
use super::{slice, tensor, use_custom, with_all};

#[derive(Default, Clone)]
struct Saved<T> {
    /// Gate activations per step (T, B, 4H): σ(i), tanh(j), σ(f + bias), σ(o).
    acts: Vec<T>,
    /// Cell state and its tanh per step (T, B, H).
    cells: Vec<T>,
    tanh_cells: Vec<T>,
}

struct LstmLayer {
    forget_bias: f64,
    saved32: Arc<Mutex<Saved<f32>>>,
    saved64: Arc<Mutex<Saved<f64>>>,
}

/// A float type the layer runs in, with the slot of the op that holds its saved forward (one
/// per type, since the op's dtype is known only when it runs).
trait Slot: Activation {
    fn saved(op: &LstmLayer) -> &Mutex<Saved<Self>>;
}

impl Slot for f32 {
    fn saved(op: &LstmLayer) -> &Mutex<Saved<f32>> {
        &op.saved32
    }
}

impl Slot for f64 {
    fn saved(op: &LstmLayer) -> &Mutex<Saved<f64>> {
        &op.saved64
    }
}

fn forward<T: Activation>(xp: &[T], w: &[T], t: usize, b: usize, h: usize, fb: f64) -> (Vec<T>, Saved<T>) {
    let g4 = 4 * h;
    let (bh, bg) = (b * h, b * g4);
    let fb = T::from_f64(fb);
    let mut hs = vec![T::zero(); t * bh];
    let mut acts = xp.to_vec();
    let mut cells = vec![T::zero(); t * bh];
    let mut tanh_cells = vec![T::zero(); t * bh];
    let zeros = vec![T::zero(); h];
    for k in 0..t {
        if k > 0 {
            // gates_k += h_{k−1} W, in place.
            let prev = Mat::rows(&hs[(k - 1) * bh..k * bh], b, h, h);
            matmul(&mut acts[k * bg..(k + 1) * bg], g4, prev, Mat::rows(w, h, g4, g4), true, true);
        }
        for r in 0..b {
            let row = (k * b + r) * h;
            let a = &mut acts[(k * b + r) * g4..(k * b + r + 1) * g4];
            let (i, rest) = a.split_at_mut(h);
            let (jj, rest) = rest.split_at_mut(h);
            let (f, o) = rest.split_at_mut(h);
            T::sigmoid_in_place(i, T::zero());
            T::tanh_in_place(jj);
            T::sigmoid_in_place(f, fb);
            T::sigmoid_in_place(o, T::zero());
            let (before, now) = cells.split_at_mut(row);
            let prev = if k > 0 { &before[row - bh..row - bh + h] } else { &zeros[..] };
            for (q, c) in now[..h].iter_mut().enumerate() {
                *c = f[q] * prev[q] + i[q] * jj[q];
            }
            let tc = &mut tanh_cells[row..row + h];
            tc.copy_from_slice(&cells[row..row + h]);
            T::tanh_in_place(tc);
            for q in 0..h {
                hs[row + q] = o[q] * tc[q];
            }
        }
    }
    (hs, Saved { acts, cells, tanh_cells })
}

fn backward<T: Activation>(w: &[T], hs: &[T], dhs: &[T], s: &Saved<T>, t: usize, b: usize, h: usize) -> (Vec<T>, Vec<T>) {
    let g4 = 4 * h;
    let (bh, bg) = (b * h, b * g4);
    let one = T::one();
    let mut dxp = vec![T::zero(); t * bg];
    let mut dh_next = vec![T::zero(); bh];
    let mut dc_next = vec![T::zero(); bh];
    let zeros = vec![T::zero(); h];
    for k in (0..t).rev() {
        for r in 0..b {
            let row = (k * b + r) * h;
            let a = &s.acts[(k * b + r) * g4..(k * b + r + 1) * g4];
            let (i, rest) = a.split_at(h);
            let (jj, rest) = rest.split_at(h);
            let (f, o) = rest.split_at(h);
            let dg = &mut dxp[(k * b + r) * g4..(k * b + r + 1) * g4];
            let (di, rest) = dg.split_at_mut(h);
            let (dj, rest) = rest.split_at_mut(h);
            let (df, dout) = rest.split_at_mut(h);
            let prev = if k > 0 { &s.cells[row - bh..row - bh + h] } else { &zeros[..] };
            let tcs = &s.tanh_cells[row..row + h];
            let dhr = &dhs[row..row + h];
            let (dhn, dcn) = (&dh_next[r * h..(r + 1) * h], &mut dc_next[r * h..(r + 1) * h]);
            simd::dispatch(
                #[inline(always)]
                || {
                    for q in 0..h {
                        let tc = tcs[q];
                        let dh = dhr[q] + dhn[q];
                        let dc = dcn[q] + dh * o[q] * (one - tc * tc);
                        di[q] = dc * jj[q] * i[q] * (one - i[q]);
                        dj[q] = dc * i[q] * (one - jj[q] * jj[q]);
                        df[q] = dc * prev[q] * f[q] * (one - f[q]);
                        dout[q] = dh * tc * o[q] * (one - o[q]);
                        dcn[q] = dc * f[q];
                    }
                },
            );
        }
        if k > 0 {
            // dh_{k−1} = dg_k Wᵀ.
            let dg = Mat::rows(&dxp[k * bg..(k + 1) * bg], b, g4, g4);
            matmul(&mut dh_next, h, dg, Mat::rows(w, h, g4, g4).t(), false, true);
        }
    }
    // dW = Σ_k h_{k−1}ᵀ · dg_k, one product over the steps 1..T (h_{−1} = 0).
    let mut dw = vec![T::zero(); h * g4];
    if t > 1 {
        let rows = (t - 1) * b;
        let hprev = Mat::rows(&hs[..rows * h], rows, h, h);
        matmul(&mut dw, g4, hprev.t(), Mat::rows(&dxp[bg..], rows, g4, g4), false, true);
    }
    (dxp, dw)
}

impl CustomOp2 for LstmLayer {
    fn name(&self) -> &'static str {
        "lstm-layer"
    }

    fn cpu_fwd(&self, sx: &CpuStorage, lx: &Layout, sw: &CpuStorage, lw: &Layout) -> Result<(CpuStorage, Shape)> {
        let (t, b, g4) = lx.shape().dims3()?;
        let (h, g4w) = lw.shape().dims2()?;
        if g4 != 4 * h || g4w != g4 {
            candle_core::bail!("lstm-layer: projections {:?} do not fit kernel {:?}", lx.shape(), lw.shape());
        }
        let shape = Shape::from((t, b, h));
        by_dtype!(self.name(), sx.dtype(), T => {
            let (hs, s) = forward::<T>(slice(sx, lx)?, slice(sw, lw)?, t, b, h, self.forget_bias);
            *T::saved(self).lock().expect("saved lock") = s;
            Ok((T::to_cpu_storage_owned(hs), shape))
        })
    }

    fn bwd(&self, xp: &Tensor, w: &Tensor, hs: &Tensor, dhs: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>)> {
        let (t, b, g4) = xp.dims3()?;
        let h = g4 / 4;
        let (dx, dw) = by_dtype!(self.name(), xp.dtype(), T => {
            let s = T::saved(self).lock().expect("saved lock");
            let (dx, dw) = with_all::<T, _>(&[w, hs, dhs], |d| {
                let &[w, hs, dhs] = d else { unreachable!("three tensors") };
                backward(w, hs, dhs, &s, t, b, h)
            })?;
            (tensor(dx, &[t, b, g4], xp)?, tensor(dw, &[h, g4], xp)?)
        });
        Ok((Some(dx), Some(dw)))
    }
}

/// Hidden states (T, B, H) of an LSTM layer from zero states, given every step's input projection
/// (bias included) `xp` (T, B, 4H) and the recurrent kernel `w` (H, 4H). `None` where the kernel
/// does not apply (not on the CPU): use the step-by-step cell there.
pub fn lstm_layer(xp: &Tensor, w: &Tensor, forget_bias: f64) -> Result<Option<Tensor>> {
    if !use_custom(xp) {
        return Ok(None);
    }
    let op = LstmLayer { forget_bias, saved32: Arc::default(), saved64: Arc::default() };
    Ok(Some(xp.contiguous()?.apply_op2(&w.contiguous()?, op)?))
}
