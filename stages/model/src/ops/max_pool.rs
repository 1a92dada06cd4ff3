//! Max over consecutive groups of the last dimension: (C, G·P) → (C, G), the PointNet pool over
//! each cloud's P points. The backward scatters the gradient to the argmax (kept from the forward),
//! instead of the plain path's comparison mask and full-size broadcasts.

use std::sync::{Arc, Mutex};

use candle_core::{CpuStorage, CustomOp1, DType, Layout, Result, Shape, Tensor, WithDType};
use rayon::prelude::*;

use super::{slice, tensor, use_custom, with_data};

struct MaxPool {
    group: usize,
    /// Index within its group of each output's maximum (first one on ties), from the forward.
    argmax: Arc<Mutex<Vec<u32>>>,
}

fn forward<T: WithDType>(x: &[T], c: usize, n: usize, p: usize) -> (Vec<T>, Vec<u32>) {
    let g = n / p;
    let mut y = vec![T::zero(); c * g];
    let mut arg = vec![0u32; c * g];
    y.par_chunks_mut(g).zip(arg.par_chunks_mut(g)).enumerate().for_each(|(ch, (yr, ar))| {
        let xr = &x[ch * n..(ch + 1) * n];
        for (k, (yo, ao)) in yr.iter_mut().zip(ar.iter_mut()).enumerate() {
            let grp = &xr[k * p..(k + 1) * p];
            let (mut best, mut at) = (grp[0], 0usize);
            for (i, &v) in grp.iter().enumerate().skip(1) {
                if v > best {
                    best = v;
                    at = i;
                }
            }
            *yo = best;
            *ao = at as u32;
        }
    });
    (y, arg)
}

impl CustomOp1 for MaxPool {
    fn name(&self) -> &'static str {
        "group-max-pool"
    }

    fn cpu_fwd(&self, s: &CpuStorage, l: &Layout) -> Result<(CpuStorage, Shape)> {
        let (c, n) = l.shape().dims2()?;
        let p = self.group;
        if p == 0 || n % p != 0 {
            candle_core::bail!("group-max-pool: {n} columns are not groups of {p}");
        }
        let shape = Shape::from((c, n / p));
        let (out, arg) = match s {
            CpuStorage::F32(_) => {
                let (y, a) = forward::<f32>(slice(s, l)?, c, n, p);
                (CpuStorage::F32(y), a)
            }
            CpuStorage::F64(_) => {
                let (y, a) = forward::<f64>(slice(s, l)?, c, n, p);
                (CpuStorage::F64(y), a)
            }
            _ => candle_core::bail!("group-max-pool: only f32 and f64"),
        };
        *self.argmax.lock().expect("argmax lock") = arg;
        Ok((out, shape))
    }

    fn bwd(&self, x: &Tensor, _res: &Tensor, dy: &Tensor) -> Result<Option<Tensor>> {
        let (c, n) = x.dims2()?;
        let p = self.group;
        let g = n / p;
        let arg = self.argmax.lock().expect("argmax lock");
        macro_rules! run {
            ($t:ty) => {{
                let dx = with_data::<$t, _>(dy, |dy| {
                    let mut dx = vec![<$t>::default(); c * n];
                    dx.par_chunks_mut(n).enumerate().for_each(|(ch, row)| {
                        for k in 0..g {
                            row[k * p + arg[ch * g + k] as usize] = dy[ch * g + k];
                        }
                    });
                    dx
                })?;
                tensor(dx, &[c, n], x)?
            }};
        }
        let dx = match x.dtype() {
            DType::F32 => run!(f32),
            DType::F64 => run!(f64),
            _ => candle_core::bail!("group-max-pool: only f32 and f64"),
        };
        Ok(Some(dx))
    }
}

/// Max over each consecutive group of `group` columns of a (C, G·group) tensor.
pub fn group_max(x: &Tensor, group: usize) -> Result<Tensor> {
    if !use_custom(x) {
        return plain(x, group);
    }
    x.contiguous()?.apply_op1(MaxPool { group, argmax: Arc::default() })
}

/// The same with plain candle ops.
pub fn plain(x: &Tensor, group: usize) -> Result<Tensor> {
    let (c, n) = x.dims2()?;
    x.reshape((c, n / group, group))?.max(2)
}
