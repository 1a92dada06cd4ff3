//! Per-step fully connected module without memory (the MLP baseline, and the body of the no-RNN
//! baseline): `layers` × (FC → batch norm → tanh), channels-first, as the original's `fc` cell.

use candle_core::Tensor;

use crate::layers::{BatchNorm, Linear, Mode};
use crate::param_store::Vb;
use crate::ModelError;

pub struct Mlp {
    layers: Vec<(Linear, BatchNorm)>,
}

impl Mlp {
    pub fn new(input: usize, hidden: usize, layers: usize, bn_eps: f64, vb: Vb) -> Result<Self, ModelError> {
        let layers = (0..layers)
            .map(|l| {
                let vb = vb.pp(format!("fc{l}"));
                let i = if l == 0 { input } else { hidden };
                Ok((Linear::new(i, hidden, None, vb.pp("linear"))?, BatchNorm::new(hidden, bn_eps, vb.pp("bn"))?))
            })
            .collect::<Result<_, ModelError>>()?;
        Ok(Mlp { layers })
    }

    /// (in, N) → (H, N); batch statistics are over all N rows (B·T while training, as originally).
    pub fn forward(&self, x: &Tensor, mode: Mode) -> Result<Tensor, ModelError> {
        let mut x = x.clone();
        for (lin, bn) in &self.layers {
            x = bn.forward_linear(lin, &x, false, mode)?.tanh()?;
        }
        Ok(x)
    }
}
