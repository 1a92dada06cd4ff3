//! Adam as TensorFlow implements it (β1 0.9, β2 0.999, ε 1e-8 added to √v, bias correction folded
//! into the step size), with its moments exposed for checkpoints.

use std::collections::{BTreeMap, HashMap};

use candle_core::backprop::GradStore;
use candle_core::{Tensor, Var};

use crate::ModelError;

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
        for (i, (_, var)) in self.vars.iter().enumerate() {
            let Some(g) = grads.get(var.as_tensor()) else { continue };
            // Gradients carry the backward graph, which holds the whole step's activations:
            // moments built from them would keep every step's graph alive.
            let g = g.detach();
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
}
