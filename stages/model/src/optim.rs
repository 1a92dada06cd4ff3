//! Adam as TensorFlow implements it (β1 0.9, β2 0.999, ε 1e-8 added to √v, bias correction folded
//! into the step size), with its moments exposed for checkpoints.

use std::collections::{BTreeMap, HashMap};

use candle_core::backprop::GradStore;
use candle_core::{Tensor, Var};
use rayon::prelude::*;

use crate::ops::activation::Activation;
use crate::ops::dtype::by_dtype;
use crate::ops::{simd, use_custom, with_all};

use crate::ModelError;

/// The constants of one update: the moments' decays, ε and the bias-corrected step size.
#[derive(Clone, Copy)]
struct Step {
    beta1: f64,
    beta2: f64,
    eps: f64,
    lr_t: f64,
}

/// One Adam update of a CPU parameter `p` with gradient `g` and moments (`m`, `v`) in a single
/// parallel pass over its elements (candle ops take ten passes, each on one thread): the new
/// parameter, first and second moments.
fn fused<T: Activation>(p: &Tensor, g: &Tensor, (m, v): (&Tensor, &Tensor), step: Step) -> Result<(Tensor, Tensor, Tensor), ModelError> {
    let (b1, b2, eps, lr_t) = (T::from_f64(step.beta1), T::from_f64(step.beta2), T::from_f64(step.eps), T::from_f64(step.lr_t));
    let (one, n) = (T::one(), p.elem_count());
    let (mut np, mut nm, mut nv) = (vec![T::zero(); n], vec![T::zero(); n], vec![T::zero(); n]);
    with_all::<T, _>(&[p, g, m, v], |t| {
        let &[p, g, m, v] = t else { unreachable!("four tensors") };
        const CHUNK: usize = 1 << 14;
        np.par_chunks_mut(CHUNK).zip(nm.par_chunks_mut(CHUNK)).zip(nv.par_chunks_mut(CHUNK)).enumerate().for_each(|(c, ((op, om), ov))| {
            let r = c * CHUNK..c * CHUNK + op.len();
            let (p, g, m, v) = (&p[r.clone()], &g[r.clone()], &m[r.clone()], &v[r]);
            simd::dispatch(
                #[inline(always)]
                || {
                    for k in 0..op.len() {
                        let mk = b1 * m[k] + (one - b1) * g[k];
                        let vk = b2 * v[k] + (one - b2) * g[k] * g[k];
                        om[k] = mk;
                        ov[k] = vk;
                        op[k] = p[k] - lr_t * mk / (vk.sqrt_() + eps);
                    }
                },
            )
        })
    })?;
    let t = |d: Vec<T>| Tensor::from_vec(d, p.shape(), p.device());
    Ok((t(np)?, t(nm)?, t(nv)?))
}

pub struct Adam {
    vars: Vec<(String, Var)>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
    /// Updates done so far.
    pub t: u64,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
}

impl Adam {
    /// Over `vars` (sorted by name).
    pub fn new(vars: Vec<(String, Var)>) -> Result<Self, ModelError> {
        let m = vars.iter().map(|(_, v)| v.zeros_like()).collect::<Result<Vec<_>, _>>()?;
        let v = m.clone();
        Ok(Adam { vars, m, v, t: 0, beta1: 0.9, beta2: 0.999, eps: 1e-8 })
    }

    /// One update at learning rate `lr`. Variables without a gradient (not on the loss's path)
    /// are left alone, as TensorFlow's `minimize` does.
    pub fn step(&mut self, grads: &GradStore, lr: f64) -> Result<(), ModelError> {
        self.t += 1;
        let t = self.t as i32;
        let lr_t = lr * (1.0 - self.beta2.powi(t)).sqrt() / (1.0 - self.beta1.powi(t));
        let step = Step { beta1: self.beta1, beta2: self.beta2, eps: self.eps, lr_t };
        for (i, (_, var)) in self.vars.iter().enumerate() {
            let Some(g) = grads.get(var.as_tensor()) else { continue };
            // Gradients carry the backward graph, which holds the whole step's activations:
            // moments built from them would keep every step's graph alive.
            let g = g.detach();
            if use_custom(&g) {
                let p = var.as_tensor();
                let moments = (&self.m[i], &self.v[i]);
                let (np, nm, nv) = by_dtype!("adam", p.dtype(), T => fused::<T>(p, &g, moments, step)?);
                var.set(&np)?;
                (self.m[i], self.v[i]) = (nm, nv);
                continue;
            }
            let m = ((&self.m[i] * self.beta1)? + (&g * (1.0 - self.beta1))?)?;
            let v = ((&self.v[i] * self.beta2)? + (g.sqr()? * (1.0 - self.beta2))?)?;
            let upd = ((&m * lr_t)? / (v.sqrt()? + self.eps)?)?;
            var.set(&(var.as_tensor() - upd)?)?;
            self.m[i] = m;
            self.v[i] = v;
        }
        Ok(())
    }

    /// Moments by name (`adam.m.<var>`, `adam.v.<var>`), for a checkpoint.
    pub fn state(&self) -> BTreeMap<String, Tensor> {
        let mut out = BTreeMap::new();
        for (i, (name, _)) in self.vars.iter().enumerate() {
            out.insert(format!("adam.m.{name}"), self.m[i].clone());
            out.insert(format!("adam.v.{name}"), self.v[i].clone());
        }
        out
    }

    /// Restores the moments written by `state` and the update count.
    pub fn restore(&mut self, saved: &HashMap<String, Tensor>, t: u64) -> Result<(), ModelError> {
        for (i, (name, var)) in self.vars.iter().enumerate() {
            let get = |k: String| -> Result<Tensor, ModelError> {
                let s = saved.get(&k).ok_or_else(|| ModelError::Input(format!("checkpoint lacks `{k}`")))?;
                Ok(s.to_dtype(var.dtype())?.to_device(var.device())?)
            };
            self.m[i] = get(format!("adam.m.{name}"))?;
            self.v[i] = get(format!("adam.v.{name}"))?;
        }
        self.t = t;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;

    #[test]
    fn first_step_moves_each_weight_by_about_lr_against_its_gradient() {
        let x = Var::new(&[1.0f64, -2.0], &Device::Cpu).unwrap();
        let mut adam = Adam::new(vec![("x".into(), x.clone())]).unwrap();
        // loss = 3·x0 − 0.5·x1 → gradient (3, −0.5); Adam's first step is lr·sign(g) (up to ε).
        let loss = (x.as_tensor() * &Tensor::new(&[3.0f64, -0.5], &Device::Cpu).unwrap()).unwrap().sum_all().unwrap();
        adam.step(&loss.backward().unwrap(), 0.1).unwrap();
        let v = x.as_tensor().to_vec1::<f64>().unwrap();
        assert!((v[0] - 0.9).abs() < 1e-6 && (v[1] + 1.9).abs() < 1e-6, "{v:?}");
    }

    #[test]
    fn the_fused_update_follows_the_formula_over_several_steps() {
        let x0 = [0.5f64, -1.5, 2.0];
        let x = Var::new(&x0, &Device::Cpu).unwrap();
        let mut adam = Adam::new(vec![("x".into(), x.clone())]).unwrap();
        let c = Tensor::new(&[3.0f64, -0.5, 0.25], &Device::Cpu).unwrap();
        let (mut want, mut m, mut v) = (x0, [0.0; 3], [0.0; 3]);
        for t in 1..=3 {
            // loss = Σ c·x²: gradient 2·c·x.
            let loss = (x.as_tensor().sqr().unwrap() * &c).unwrap().sum_all().unwrap();
            adam.step(&loss.backward().unwrap(), 0.01).unwrap();
            let lr_t = 0.01 * (1.0 - 0.999f64.powi(t)).sqrt() / (1.0 - 0.9f64.powi(t));
            for k in 0..3 {
                let g = 2.0 * [3.0, -0.5, 0.25][k] * want[k];
                m[k] = 0.9 * m[k] + 0.1 * g;
                v[k] = 0.999 * v[k] + 0.001 * g * g;
                want[k] -= lr_t * m[k] / (v[k].sqrt() + 1e-8);
            }
        }
        let got = x.as_tensor().to_vec1::<f64>().unwrap();
        for k in 0..3 {
            assert!((got[k] - want[k]).abs() < 1e-14, "{got:?} vs {want:?}");
        }
        let st = adam.state();
        assert!((st["adam.m.x"].to_vec1::<f64>().unwrap()[0] - m[0]).abs() < 1e-14);
    }
}
