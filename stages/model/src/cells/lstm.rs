//! LSTM cell in TensorFlow's `LSTMCell` layout: gates [i, j, f, o] = [x, h] W + b, forget bias 1
//! added at run time, no peepholes; the element-wise part is the fused `lstm_cell` kernel.

use candle_core::Tensor;

use super::CellState;
use crate::init::Init;
use crate::ops::lstm_cell::lstm_cell;
use crate::ops::lstm_layer::lstm_layer;
use crate::ops::matmul::matmul;
use crate::param_store::Vb;
use crate::ModelError;

pub const FORGET_BIAS: f64 = 1.0;

pub struct LstmCell {
    /// (in + H, 4H)
    kernel: Tensor,
    bias: Tensor,
    input: usize,
    pub hidden: usize,
}

impl LstmCell {
    pub fn new(input: usize, hidden: usize, vb: Vb) -> Result<Self, ModelError> {
        let n = input + hidden;
        Ok(LstmCell {
            kernel: vb.var("kernel", (n, 4 * hidden), Init::Xavier { fan_in: n, fan_out: 4 * hidden })?,
            bias: vb.var("bias", 4 * hidden, Init::ZERO)?,
            input,
            hidden,
        })
    }

    pub fn project(&self, x: &Tensor) -> Result<Tensor, ModelError> {
        Ok(matmul(x, &self.kernel.narrow(0, 0, self.input)?)?.broadcast_add(&self.bias)?)
    }

    /// The whole window from zero states with the fused layer kernel: projections (T, B, 4H) →
    /// hidden states (T, B, H); `None` off the CPU.
    pub fn forward_seq(&self, xp: &Tensor) -> Result<Option<Tensor>, ModelError> {
        Ok(lstm_layer(xp, &self.kernel.narrow(0, self.input, self.hidden)?, FORGET_BIAS)?)
    }

    pub fn step(&self, xp: &Tensor, state: &CellState) -> Result<CellState, ModelError> {
        let CellState::Lstm { h, c } = state else {
            return Err(ModelError::Input("LSTM step given a state without a cell".into()));
        };
        let gates = (xp + matmul(h, &self.kernel.narrow(0, self.input, self.hidden)?)?)?;
        let (h, c) = lstm_cell(&gates, c, FORGET_BIAS)?;
        Ok(CellState::Lstm { h, c })
    }
}
