//! The shape encoder: PointNet's shared per-point layers (each linear + batch norm + ReLU), a max
//! pool over each cloud's points, then the shape head down to the shape feature (each FC + batch
//! norm + ReLU, so the feature is non-negative, as in the original).
//!
//! Everything is channels-first, (C, clouds·points), so that every reduction is over the
//! contiguous dimension.

use candle_core::Tensor;

use crate::config::ModelConfig;
use crate::layers::{BatchNorm, Linear, Mode};
use crate::store::Vb;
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
        let mut x = clouds.reshape((n * p, 3))?.t()?.contiguous()?;
        let last = self.points.len() - 1;
        for (lin, bn) in &self.points[..last] {
            x = bn.forward_linear(lin, &x, true, mode)?;
        }
        // The last layer's (C, N·P) activation is only needed through its pool: fused, and never
        // formed (see `ops::feature_max`).
        let (lin, bn) = &self.points[last];
        let mut f = bn.forward_linear_relu_max(lin, &x, p, mode)?;
        for (lin, bn) in &self.head {
            f = bn.forward_linear(lin, &f, true, mode)?;
        }
        Ok(f.t()?.contiguous()?)
    }
}
