//! Vanilla RNN cell: h' = tanh([x, h] W + b) (TensorFlow `BasicRNNCell`).

use candle_core::Tensor;

use super::CellState;
use crate::init::Init;
use crate::ops::matmul::matmul;
use crate::param_store::Vb;
use crate::ModelError;

pub struct RnnCell {
    /// (in + H, H)
    kernel: Tensor,
    bias: Tensor,
    input: usize,
    pub hidden: usize,
}

impl RnnCell {
    pub fn new(input: usize, hidden: usize, vb: Vb) -> Result<Self, ModelError> {
        let kernel = vb.var("kernel", (input + hidden, hidden), Init::Xavier { fan_in: input + hidden, fan_out: hidden })?;
        let bias = vb.var("bias", hidden, Init::ZERO)?;
        Ok(RnnCell { kernel, bias, input, hidden })
    }

    pub fn project(&self, x: &Tensor) -> Result<Tensor, ModelError> {
        Ok(matmul(x, &self.kernel.narrow(0, 0, self.input)?)?.broadcast_add(&self.bias)?)
    }

    pub fn step(&self, xp: &Tensor, state: &CellState) -> Result<CellState, ModelError> {
        let rec = matmul(state.h(), &self.kernel.narrow(0, self.input, self.hidden)?)?;
        Ok(CellState::H((xp + rec)?.tanh()?))
    }
}
