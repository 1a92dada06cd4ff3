//! Random draws from the parameter ranges.

use rand::Rng;

/// Uniform in [lo, hi] (lo itself when the range is empty or a point).
pub fn uniform<R: Rng>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    let u: f64 = rng.random();
    if hi > lo {
        lo + (hi - lo) * u
    } else {
        lo
    }
}

/// Uniform over a `[lo, hi]` range.
pub fn within<R: Rng>(rng: &mut R, range: [f64; 2]) -> f64 {
    uniform(rng, range[0], range[1])
}

/// Log-uniform in [lo, hi], for quantities where ratios matter (aspect).
pub fn log_uniform<R: Rng>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    uniform(rng, lo.ln(), hi.ln()).exp()
}

/// True with probability `p`.
pub fn chance<R: Rng>(rng: &mut R, p: f64) -> bool {
    let u: f64 = rng.random();
    u < p
}
