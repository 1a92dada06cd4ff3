//! Seeded initialisers (candle's CPU initialisers draw from an unseeded thread RNG).

use candle_core::{Device, Shape, Tensor};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::ModelError;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Init {
    Const(f64),
    /// Glorot/Xavier uniform: U(−a, a), a = sqrt(6 / (fan_in + fan_out)).
    Xavier {
        fan_in: usize,
        fan_out: usize,
    },
}

impl Init {
    pub const ZERO: Init = Init::Const(0.0);
    pub const ONE: Init = Init::Const(1.0);

    /// A tensor of this init (as f64; the store converts it).
    pub fn sample(&self, shape: &Shape, rng: &mut ChaCha8Rng, device: &Device) -> Result<Tensor, ModelError> {
        let n = shape.elem_count();
        let values: Vec<f64> = match *self {
            Init::Const(c) => vec![c; n],
            Init::Xavier { fan_in, fan_out } => {
                let a = (6.0 / (fan_in + fan_out) as f64).sqrt();
                (0..n).map(|_| a * (2.0 * rng.random::<f64>() - 1.0)).collect()
            }
        };
        Ok(Tensor::from_vec(values, shape.clone(), device)?)
    }
}
