//! The whole network: shape encoder, temporal module (recurrent stack or per-step MLP) and the
//! linear output layer to the Gaussian's 12 parameters — or, for the no-RNN baseline, to the rest
//! pose relative to the initial state.

use std::sync::Arc;

use candle_core::{DType, Device, Tensor};

use crate::cells::{CellState, Recurrent};
use crate::config::{ModelConfig, STATE_DIMS};
use crate::encoder::Encoder;
use crate::init::Init;
use crate::layers::{Linear, Mode};
use crate::mlp::Mlp;
use crate::param_store::{ParamStore, Vb};
use crate::ModelError;

pub enum Body {
    Recurrent(Recurrent),
    Mlp(Mlp),
}

pub struct Network {
    pub cfg: ModelConfig,
    pub encoder: Encoder,
    pub body: Body,
    /// H → 12 (means, log σ), or H → 3 for `no_rnn`. Its bias starts at zero, or Xavier-random as
    /// in the original (`ModelConfig::xavier_output_bias`).
    pub out: Linear,
    pub store: Arc<ParamStore>,
}

impl Network {
    pub fn new(cfg: &ModelConfig, vb: Vb, store: Arc<ParamStore>) -> Result<Self, ModelError> {
        let encoder = Encoder::new(cfg, vb.pp("encoder"))?;
        let input = cfg.step_input();
        let body = if cfg.variant.is_recurrent() {
            Body::Recurrent(Recurrent::new(cfg.variant, cfg.layers, input, cfg.hidden, vb.pp("rnn"))?)
        } else {
            Body::Mlp(Mlp::new(input, cfg.hidden, cfg.layers, cfg.bn_eps, vb.pp("mlp"))?)
        };
        let outputs = crate::objective::of(cfg.variant).outputs();
        let bias = if cfg.xavier_output_bias { Init::Xavier { fan_in: 1, fan_out: outputs } } else { Init::ZERO };
        let out = Linear::new(cfg.hidden, outputs, Some(bias), vb.pp("output"))?;
        Ok(Network { cfg: cfg.clone(), encoder, body, out, store })
    }

    /// A fresh network with seeded Xavier initialisation.
    pub fn init(cfg: &ModelConfig, seed: u64, dtype: DType, device: &Device) -> Result<Self, ModelError> {
        let store = ParamStore::new(dtype, device);
        let net = Network::new(cfg, store.root(), store.clone())?;
        store.initialise(seed)?;
        Ok(net)
    }

    /// Shape features (N, S) of normalised clouds (N, P, 3).
    pub fn shape(&self, clouds: &Tensor, mode: Mode) -> Result<Tensor, ModelError> {
        self.encoder.forward(clouds, mode)
    }

    /// Step inputs (T, B, 3 + S): velocities beside the shape feature of each row.
    fn step_inputs(shape: &Tensor, vel: &Tensor) -> Result<Tensor, ModelError> {
        let (t, b, _) = vel.dims3()?;
        let s = shape.unsqueeze(0)?.broadcast_as((t, b, shape.dim(1)?))?;
        Ok(Tensor::cat(&[vel, &s], 2)?)
    }

    /// Teacher-forced Gaussian parameters (T, B, 12) from per-row shape features (B, S) and
    /// normalised velocities (T, B, 3).
    pub fn sequence(&self, shape: &Tensor, vel: &Tensor, mode: Mode) -> Result<Tensor, ModelError> {
        let (t, b, _) = vel.dims3()?;
        let x = Self::step_inputs(shape, vel)?;
        let rows = match &self.body {
            Body::Recurrent(rnn) => {
                let w = self.cfg.warmup;
                let h = if w == 0 {
                    rnn.forward_seq(&x)?
                } else {
                    // Warm-up steps on the first input, their outputs dropped.
                    let first = x.narrow(0, 0, 1)?.broadcast_as((w, b, x.dim(2)?))?;
                    rnn.forward_seq(&Tensor::cat(&[&first, &x], 0)?)?.narrow(0, w, t)?
                };
                self.out.forward_rows(&h.reshape((t * b, h.dim(2)?))?)?
            }
            Body::Mlp(mlp) => {
                let cols = x.reshape((t * b, x.dim(2)?))?.t()?.contiguous()?;
                self.out.forward_cols(&mlp.forward(&cols, mode)?)?.t()?
            }
        };
        Ok(rows.reshape((t, b, 2 * STATE_DIMS))?)
    }

    /// Initial states of the temporal module for `batch` rows (empty for the MLP).
    fn zero_states(&self, batch: usize, like: &Tensor) -> Result<Vec<CellState>, ModelError> {
        match &self.body {
            Body::Recurrent(rnn) => rnn.zero_states(batch, like),
            Body::Mlp(_) => Ok(Vec::new()),
        }
    }

    /// The states the first prediction starts from, for rows with shape features (B, S) and
    /// normalised first velocities (B, 3): zero, advanced by the configured warm-up steps.
    pub fn initial_states(&self, shape: &Tensor, vel: &Tensor) -> Result<Vec<CellState>, ModelError> {
        let mut states = self.zero_states(shape.dim(0)?, shape)?;
        if let Body::Recurrent(rnn) = &self.body {
            let x = Tensor::cat(&[vel, shape], 1)?;
            for _ in 0..self.cfg.warmup {
                rnn.step(&x, &mut states)?;
            }
        }
        Ok(states)
    }

    /// One inference step: Gaussian parameters (B, 12) from shape features (B, S) and normalised
    /// velocities (B, 3), advancing `states`.
    pub fn step(&self, shape: &Tensor, vel: &Tensor, states: &mut [CellState]) -> Result<Tensor, ModelError> {
        let x = Tensor::cat(&[vel, shape], 1)?;
        match &self.body {
            Body::Recurrent(rnn) => self.out.forward_rows(&rnn.step(&x, states)?),
            Body::Mlp(mlp) => Ok(self.out.forward_cols(&mlp.forward(&x.t()?.contiguous()?, Mode::Eval)?)?.t()?),
        }
    }

    /// no_rnn: normalised rest pose change [Δx, Δz, Δyaw] (B, 3) from shape (B, S) and initial
    /// normalised velocities (B, 3).
    pub fn final_pose(&self, shape: &Tensor, vel: &Tensor, mode: Mode) -> Result<Tensor, ModelError> {
        let Body::Mlp(mlp) = &self.body else {
            return Err(ModelError::WrongKind { needed: "no_rnn", actual: self.cfg.variant.name() });
        };
        let x = Tensor::cat(&[vel, shape], 1)?.t()?.contiguous()?;
        Ok(self.out.forward_cols(&mlp.forward(&x, mode)?)?.t()?)
    }
}
