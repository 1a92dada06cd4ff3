//! The diagonal Gaussian over state changes: network outputs are 6 means then 6 log standard
//! deviations, and the loss is the negative log-likelihood ½z² + log σ + ½ log 2π per dimension.

use candle_core::{Tensor, D};

use crate::config::STATE_DIMS;
use crate::ModelError;

pub const HALF_LOG_2PI: f64 = 0.918_938_533_204_672_8;

/// Summed NLL of `target` (…, 6) under `params` (…, 12), over every element.
pub fn nll_sum(params: &Tensor, target: &Tensor) -> Result<Tensor, ModelError> {
    beta_nll_sum(params, target, 0.0)
}

/// Summed β-NLL: every element's NLL weighted by σ^2β, the weight held constant in the gradient
/// (β = 0: the plain NLL).
pub fn beta_nll_sum(params: &Tensor, target: &Tensor, beta: f64) -> Result<Tensor, ModelError> {
    let last = params.rank() - 1;
    let mu = params.narrow(last, 0, STATE_DIMS)?;
    let log_sigma = params.narrow(last, STATE_DIMS, STATE_DIMS)?;
    let z = ((target - mu)? * log_sigma.neg()?.exp()?)?;
    let per = (((z.sqr()? * 0.5)? + &log_sigma)? + HALF_LOG_2PI)?;
    let per = if beta == 0.0 { per } else { (per * (log_sigma.detach() * (2.0 * beta))?.exp()?)? };
    Ok(per.flatten_all()?.sum(D::Minus1)?)
}

/// Log-density of one dimension, on the host (f64), for reporting likelihoods.
pub fn log_density(x: f64, mu: f64, log_sigma: f64) -> f64 {
    let z = (x - mu) * (-log_sigma).exp();
    -(0.5 * z * z + log_sigma + HALF_LOG_2PI)
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{Device, Var};

    #[test]
    fn matches_the_closed_form() {
        let dev = Device::Cpu;
        // One row: means 0..6, log σ = ln 2 for all; target = mean + (1, 2, ..., 6)·σ.
        let mut p = vec![0f64; 12];
        let mut t = vec![0f64; 6];
        for d in 0..6 {
            p[d] = d as f64;
            p[6 + d] = 2f64.ln();
            t[d] = d as f64 + 2.0 * (d + 1) as f64;
        }
        let got = nll_sum(&Tensor::new(p.as_slice(), &dev).unwrap(), &Tensor::new(t.as_slice(), &dev).unwrap())
            .unwrap()
            .to_scalar::<f64>()
            .unwrap();
        let want: f64 = (1..=6).map(|k| 0.5 * (k * k) as f64 + 2f64.ln() + HALF_LOG_2PI).sum();
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        assert!((HALF_LOG_2PI - 0.5 * (2.0 * std::f64::consts::PI).ln()).abs() < 1e-15);
        let host: f64 = (0..6).map(|d| -log_density(t[d], p[d], p[6 + d])).sum();
        assert!((host - want).abs() < 1e-12);
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let dev = Device::Cpu;
        let p =
            Var::from_tensor(&Tensor::new(&[[0.3f64, -0.2, 0.1, 0.0, 0.5, -1.0, 0.2, -0.4, 0.1, 0.3, -0.2, 0.05]], &dev).unwrap()).unwrap();
        let t = Tensor::new(&[[0.1f64, 0.4, -0.3, 0.2, 0.2, -0.7]], &dev).unwrap();
        let g = nll_sum(p.as_tensor(), &t).unwrap().backward().unwrap();
        let g = g.get(p.as_tensor()).unwrap().flatten_all().unwrap().to_vec1::<f64>().unwrap();
        let base = p.as_tensor().flatten_all().unwrap().to_vec1::<f64>().unwrap();
        let f = |v: &[f64]| nll_sum(&Tensor::from_slice(v, (1, 12), &dev).unwrap(), &t).unwrap().to_scalar::<f64>().unwrap();
        let mut worst = 0f64;
        for i in 0..12 {
            let (mut a, mut b) = (base.clone(), base.clone());
            a[i] += 1e-6;
            b[i] -= 1e-6;
            let fd = (f(&a) - f(&b)) / 2e-6;
            worst = worst.max((fd - g[i]).abs());
        }
        assert!(worst < 1e-7, "worst gradient error {worst}");
    }

    #[test]
    fn beta_nll_weights_each_term_by_sigma_and_keeps_the_weight_out_of_the_gradient() {
        let dev = Device::Cpu;
        // One dimension per row of interest: mean 0.3, log σ = ln 0.5, target 0.1 in dim 0.
        let mut v = vec![0f64; 12];
        v[0] = 0.3;
        v[6] = 0.5f64.ln();
        let p = Var::from_tensor(&Tensor::from_slice(&v, (1, 12), &dev).unwrap()).unwrap();
        let t = Tensor::new(&[[0.1f64, 0.0, 0.0, 0.0, 0.0, 0.0]], &dev).unwrap();
        let beta = 0.5;
        let loss = beta_nll_sum(p.as_tensor(), &t, beta).unwrap();
        // Dims 1..6 have σ = 1 (weight 1) and zero error; dim 0 has weight σ^2β = 0.5.
        let term0 = 0.5 * (0.2f64 / 0.5).powi(2) + 0.5f64.ln() + HALF_LOG_2PI;
        let want = 0.5 * term0 + 5.0 * HALF_LOG_2PI;
        assert!((loss.to_scalar::<f64>().unwrap() - want).abs() < 1e-12);
        // d/dμ = weight · (μ − y)/σ², the weight not differentiated.
        let g = loss.backward().unwrap();
        let g = g.get(p.as_tensor()).unwrap().flatten_all().unwrap().to_vec1::<f64>().unwrap();
        assert!((g[0] - 0.5 * 0.2 / 0.25).abs() < 1e-12, "{}", g[0]);
        assert!((g[6] - 0.5 * (1.0 - (0.2f64 / 0.5).powi(2))).abs() < 1e-12, "{}", g[6]);
        // β = 0 is the plain NLL.
        let plain = nll_sum(p.as_tensor(), &t).unwrap().to_scalar::<f64>().unwrap();
        assert_eq!(beta_nll_sum(p.as_tensor(), &t, 0.0).unwrap().to_scalar::<f64>().unwrap(), plain);
    }
}
