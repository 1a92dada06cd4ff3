//! The two building blocks every part of the network uses: a linear layer (TensorFlow kernel
//! layout, (in, out)) and a batch norm over the last dimension of a channels-first tensor, with
//! running statistics kept as buffers for inference.

use candle_core::{Tensor, Var};

use crate::init::Init;
use crate::ops::batch_norm::BatchNormParams;
use crate::ops::linear_bn;
use crate::ops::matmul::matmul;
use crate::param_store::Vb;
use crate::ModelError;

/// Whether batch norm uses and updates batch statistics (training) or uses the running ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// `bn_decay` is the EMA decay of the running statistics for this step.
    Train {
        bn_decay: f64,
    },
    Eval,
}

pub struct Linear {
    /// (in, out)
    pub w: Tensor,
    /// (out)
    pub b: Option<Tensor>,
}

impl Linear {
    /// Xavier-initialised kernel; `bias` gives the bias initialiser, or `None` for no bias (layers
    /// followed by batch norm, where a bias is cancelled by the mean subtraction).
    pub fn new(input: usize, output: usize, bias: Option<Init>, vb: Vb) -> Result<Self, ModelError> {
        let w = vb.var("kernel", (input, output), Init::Xavier { fan_in: input, fan_out: output })?;
        let b = bias.map(|init| vb.var("bias", output, init)).transpose()?;
        Ok(Linear { w, b })
    }

    /// Rows layout: (N, in) → (N, out).
    pub fn forward_rows(&self, x: &Tensor) -> Result<Tensor, ModelError> {
        let y = matmul(x, &self.w)?;
        Ok(match &self.b {
            Some(b) => y.broadcast_add(b)?,
            None => y,
        })
    }

    /// Channels-first layout: (in, N) → (out, N).
    pub fn forward_cols(&self, x: &Tensor) -> Result<Tensor, ModelError> {
        let y = matmul(&self.w.t()?, x)?;
        Ok(match &self.b {
            Some(b) => y.broadcast_add(&b.unsqueeze(1)?)?,
            None => y,
        })
    }
}

pub struct BatchNorm {
    gamma: Tensor,
    beta: Tensor,
    moving_mean: Var,
    moving_var: Var,
    eps: f64,
}

impl BatchNorm {
    pub fn new(channels: usize, eps: f64, vb: Vb) -> Result<Self, ModelError> {
        Ok(BatchNorm {
            gamma: vb.var("gamma", channels, Init::ONE)?,
            beta: vb.var("beta", channels, Init::ZERO)?,
            moving_mean: vb.buffer("moving_mean", channels, Init::ZERO)?,
            moving_var: vb.buffer("moving_var", channels, Init::ONE)?,
            eps,
        })
    }

    pub fn gamma(&self) -> &Tensor {
        &self.gamma
    }

    pub fn beta(&self) -> &Tensor {
        &self.beta
    }

    pub fn eps(&self) -> f64 {
        self.eps
    }

    /// The running (mean, variance), for inference.
    pub fn running(&self) -> (Tensor, Tensor) {
        (self.moving_mean.as_tensor().clone(), self.moving_var.as_tensor().clone())
    }

    /// Moves the running statistics towards a batch's `mean` and `var` with EMA decay `bn_decay`.
    pub fn update_running(&self, mean: &Tensor, var: &Tensor, bn_decay: f64) -> Result<(), ModelError> {
        let upd = |run: &Var, batch: &Tensor| -> Result<(), ModelError> {
            let next = ((run.as_tensor() * bn_decay)? + (batch * (1.0 - bn_decay))?)?;
            run.set(&next.detach())?;
            Ok(())
        };
        upd(&self.moving_mean, mean)?;
        upd(&self.moving_var, var)
    }

    /// (K, N) → (C, N): `linear` (without bias) to C channels, then this batch norm, with a ReLU
    /// after it if `relu`, as one op. In training mode the running statistics move towards this
    /// batch's (biased) mean and variance, as TensorFlow's batch norm does.
    pub fn forward_linear(&self, linear: &Linear, x: &Tensor, relu: bool, mode: Mode) -> Result<Tensor, ModelError> {
        if linear.b.is_some() {
            return Err(ModelError::Input("a linear layer before batch norm has no bias".into()));
        }
        let bn = BatchNormParams { gamma: &self.gamma, beta: &self.beta, eps: self.eps };
        match mode {
            Mode::Train { bn_decay } => {
                let (y, mean, var) = linear_bn::train(x, &linear.w, bn, relu)?;
                self.update_running(&mean, &var, bn_decay)?;
                Ok(y)
            }
            Mode::Eval => Ok(linear_bn::eval(x, &linear.w, bn, self.moving_mean.as_tensor(), self.moving_var.as_tensor(), relu)?),
        }
    }
}
