//! GRU cell in TensorFlow's `GRUCell` layout: gates [r, u] = σ([x, h] W_g + b_g) with b_g
//! initialised to 1, candidate c = tanh([x, r∘h] W_c + b_c), h' = u∘h + (1 − u)∘c.

use candle_core::Tensor;
use candle_nn::ops::sigmoid;

use super::CellState;
use crate::init::Init;
use crate::ops::matmul::matmul;
use crate::param_store::Vb;
use crate::ModelError;

pub struct GruCell {
    /// (in + H, 2H)
    gate_kernel: Tensor,
    gate_bias: Tensor,
    /// (in + H, H)
    cand_kernel: Tensor,
    cand_bias: Tensor,
    input: usize,
    pub hidden: usize,
}

impl GruCell {
    pub fn new(input: usize, hidden: usize, vb: Vb) -> Result<Self, ModelError> {
        let n = input + hidden;
        let g = vb.pp("gates");
        let c = vb.pp("candidate");
        Ok(GruCell {
            gate_kernel: g.var("kernel", (n, 2 * hidden), Init::Xavier { fan_in: n, fan_out: 2 * hidden })?,
            gate_bias: g.var("bias", 2 * hidden, Init::ONE)?,
            cand_kernel: c.var("kernel", (n, hidden), Init::Xavier { fan_in: n, fan_out: hidden })?,
            cand_bias: c.var("bias", hidden, Init::ZERO)?,
            input,
            hidden,
        })
    }

    /// (N, in) → (N, 3H): the input parts of the gates and of the candidate.
    pub fn project(&self, x: &Tensor) -> Result<Tensor, ModelError> {
        let g = matmul(x, &self.gate_kernel.narrow(0, 0, self.input)?)?.broadcast_add(&self.gate_bias)?;
        let c = matmul(x, &self.cand_kernel.narrow(0, 0, self.input)?)?.broadcast_add(&self.cand_bias)?;
        Ok(Tensor::cat(&[g, c], 1)?)
    }

    pub fn step(&self, xp: &Tensor, state: &CellState) -> Result<CellState, ModelError> {
        let (hd, h) = (self.hidden, state.h());
        let g = sigmoid(&(xp.narrow(1, 0, 2 * hd)? + matmul(h, &self.gate_kernel.narrow(0, self.input, hd)?)?)?)?;
        let (r, u) = (g.narrow(1, 0, hd)?, g.narrow(1, hd, hd)?);
        let rh = (r * h)?;
        let c = (xp.narrow(1, 2 * hd, hd)? + matmul(&rh, &self.cand_kernel.narrow(0, self.input, hd)?)?)?.tanh()?;
        // u∘h + (1 − u)∘c = c + u∘(h − c)
        let next = (&c + (u * (h - &c)?)?)?;
        Ok(CellState::H(next))
    }
}
