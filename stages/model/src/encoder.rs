//! The shape encoder: PointNet's shared per-point layers (each linear + batch norm + ReLU), a max
//! pool over each cloud's points, then the shape head down to the shape feature (each FC + batch
//! norm + ReLU, so the feature is non-negative, as in the original).
//!
//! Everything is channels-first, (C, clouds·points), so that every reduction is over the
//! contiguous dimension. The per-point layers carry no bias (batch norm cancels it).

use candle_core::Tensor;

use crate::config::ModelConfig;
use crate::layers::{BatchNorm, Linear, Mode};
use crate::ops::point_trunk::{trunk, TrunkLayer};
use crate::param_store::Vb;
use crate::ModelError;

pub struct Encoder {
    points: Vec<(Linear, BatchNorm)>,
    head: Vec<(Linear, BatchNorm)>,
}

impl Encoder {
    pub fn new(cfg: &ModelConfig, vb: Vb) -> Result<Self, ModelError> {
        let mut points = Vec::new();
        let mut c = 3;
        for (i, &w) in cfg.encoder.iter().enumerate() {
            let vb = vb.pp(format!("conv{i}"));
            points.push((Linear::new(c, w, None, vb.pp("linear"))?, BatchNorm::new(w, cfg.bn_eps, vb.pp("bn"))?));
            c = w;
        }
        let mut head = Vec::new();
        for (i, &w) in cfg.head.iter().enumerate() {
            let vb = vb.pp(format!("fc{i}"));
            head.push((Linear::new(c, w, None, vb.pp("linear"))?, BatchNorm::new(w, cfg.bn_eps, vb.pp("bn"))?));
            c = w;
        }
        Ok(Encoder { points, head })
    }

    /// Clouds (N, P, 3), normalised → shape features (N, S).
    pub fn forward(&self, clouds: &Tensor, mode: Mode) -> Result<Tensor, ModelError> {
        let (n, p, _) = clouds.dims3()?;
        // Channels-first (C, N·P): every reduction (batch norm, pool) is over the contiguous dim.
        let x = clouds.reshape((n * p, 3))?.t()?.contiguous()?;
        // The per-point layers and the pool run as one op (see `ops::point_trunk`).
        let layers: Vec<TrunkLayer> =
            self.points.iter().map(|(lin, bn)| TrunkLayer { kernel: &lin.w, gamma: bn.gamma(), beta: bn.beta() }).collect();
        let eps = self.points[0].1.eps();
        let mut f = match mode {
            Mode::Train { bn_decay } => {
                let (f, stats) = trunk(&x, &layers, eps, p, None)?;
                for ((_, bn), (mean, var)) in self.points.iter().zip(&stats) {
                    bn.update_running(mean, var, bn_decay)?;
                }
                f
            }
            Mode::Eval => {
                let running: Vec<(Tensor, Tensor)> = self.points.iter().map(|(_, bn)| bn.running()).collect();
                trunk(&x, &layers, eps, p, Some(&running))?.0
            }
        };
        for (lin, bn) in &self.head {
            f = bn.forward_linear(lin, &f, true, mode)?;
        }
        Ok(f.t()?.contiguous()?)
    }
}
